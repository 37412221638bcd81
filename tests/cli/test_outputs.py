"""Outputs are written atomically, runs replace only older nmsgen runs, and a user's file is never
overwritten without --force (generate, simulate -o, reproduce -o, the figure commands)."""
from __future__ import annotations

import importlib
import json
import os
from pathlib import Path

import pytest

import nmsgen.studies.zajac_gordon as zajac_gordon
from nmsgen import output_files
from nmsgen.cli import main
from nmsgen.errors import OutputError
from nmsgen.models import bundled_spec
from nmsgen.studies.registry import Study

ARM = str(bundled_spec("chapter_arm"))
ANKLE = str(bundled_spec("ankle_3axis"))


def _snapshot(directory: Path) -> dict[str, bytes]:
    return {p.relative_to(directory).as_posix(): p.read_bytes() for p in sorted(directory.rglob("*")) if p.is_file()}


def _leftovers(parent: Path) -> list[str]:
    """Temporary files or directories nmsgen left beside its outputs."""
    return [p.name for p in parent.rglob(".*") if p.name != output_files.MANIFEST]


# -- atomic files --------------------------------------------------------------------------

def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "run.csv"
    output_files.write_file(path, "old\n")
    monkeypatch.setattr(output_files.os, "replace", lambda *a: (_ for _ in ()).throw(OSError(28, "No space left on device")))
    with pytest.raises(OutputError, match=f"-o {path}: cannot write \\(No space left on device\\)"):
        output_files.write_file(path, "new\n")
    assert path.read_text() == "old\n"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("arguments", [
    ["simulate", ARM, "--duration", "0.1", "--output-step", "0.01", "-o", "{dir}/run.csv"],
    ["generate", ARM, "-o", "{dir}"],
    ["moment-arms", ANKLE, "--muscle", "soleus", "--joint", "flexion", "--points", "3", "-o", "{dir}"],
    ["reproduce", "zajac-gordon", "-o", "{dir}/run"],
], ids=["simulate", "generate", "moment-arms", "reproduce"])
def test_a_directory_that_refuses_files_is_one_error_line(capsys, arguments):
    """/proc passes the permission check (for root, too) but refuses new files: one line, no traceback."""
    if not Path("/proc/self").is_dir():
        pytest.skip("no /proc")
    arguments = [a.format(dir="/proc") for a in arguments]
    assert main(arguments) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("nmsgen: error: -o /proc") and "cannot write" in err, err


def test_the_manifest_records_what_nmsgen_wrote(tmp_path):
    import hashlib

    path = output_files.write_file(tmp_path / "a.txt", "hello\n")
    manifest = json.loads((tmp_path / output_files.MANIFEST).read_text())
    assert manifest["files"] == {"a.txt": hashlib.sha256(b"hello\n").hexdigest()}
    assert output_files.owned_by_nmsgen(path)
    path.write_text("edited\n")
    assert not output_files.owned_by_nmsgen(path)


# -- generate ------------------------------------------------------------------------------

def test_generate_refuses_to_overwrite_a_hand_edited_module(tmp_path, capsys):
    assert main(["generate", ARM, "-o", str(tmp_path)]) == 0
    module = tmp_path / "chapter_arm.py"
    generated = module.read_text()
    module.write_text(generated + "\n# my fix\n")
    assert main(["generate", ARM, "-o", str(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert f"nmsgen: error: -o {module}: the file exists and was not written by nmsgen (or was edited since)" in error
    assert "--force" in error
    assert module.read_text().endswith("# my fix\n")
    assert main(["generate", ARM, "-o", str(tmp_path), "--force"]) == 0
    assert module.read_text() == generated
    assert f"replaced {module}" in capsys.readouterr().err


def test_generate_replaces_its_own_module_and_says_so(tmp_path, capsys):
    spec = tmp_path / "arm.toml"
    spec.write_text(Path(ARM).read_text(encoding="utf-8"), encoding="utf-8")
    assert main(["generate", str(spec), "-o", str(tmp_path)]) == 0
    assert main(["generate", str(spec), "-o", str(tmp_path)]) == 0
    assert "chapter_arm.py is unchanged" in capsys.readouterr().err
    spec.write_text(spec.read_text().replace("mass = 1.0", "mass = 1.5", 1))   # the gun
    assert main(["generate", str(spec), "-o", str(tmp_path)]) == 0
    assert f"replaced {tmp_path / 'chapter_arm.py'}" in capsys.readouterr().err
    assert "1.5" in (tmp_path / "chapter_arm.py").read_text()


# -- simulate -o ---------------------------------------------------------------------------

def _simulate(output: Path, *options: str) -> int:
    return main(["simulate", ARM, "--duration", "0.02", "--output-step", "0.01", "-o", str(output), *options])


def test_simulate_refuses_a_user_file_before_the_run_and_overwrites_with_force(tmp_path, capsys, monkeypatch):
    output = tmp_path / "data.csv"
    output.write_text("my measurements\n")
    simulation = importlib.import_module("nmsgen.simulate")  # the module (nmsgen.simulate is the function)

    def no_run(*args, **kwargs):
        raise AssertionError("the simulation ran before the output path was checked")

    with monkeypatch.context() as patch:
        patch.setattr(simulation, "simulate", no_run)
        assert _simulate(output) == 2
    assert "the file exists and was not written by nmsgen" in capsys.readouterr().err
    assert output.read_text() == "my measurements\n"
    assert _simulate(output, "--force") == 0
    assert output.read_text().startswith("time[s],shoulder.angle[rad]")


def test_repeated_simulate_replaces_its_own_csv_and_says_so(tmp_path, capsys):
    output = tmp_path / "run.csv"
    assert _simulate(output) == 0
    assert _simulate(output, "--set", "gun.mass=2") == 0
    assert f"nmsgen: replaced {output}" in capsys.readouterr().err
    assert _leftovers(tmp_path) == []


# -- reproduce -o --------------------------------------------------------------------------

def _fake_study(files: dict[str, str]):
    def write(results, directory):
        for name, text in files.items():
            (Path(directory) / name).parent.mkdir(parents=True, exist_ok=True)
            (Path(directory) / name).write_text(text)
        return Path(directory) / "report.md"
    return Study(name="muscle", description="writes the given files", run=lambda: None, write=write)


def test_reproduce_replaces_an_older_run_and_says_what_it_replaced(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    monkeypatch.setattr("nmsgen.cli.studies._study", lambda name: _fake_study({"report.md": "one\n", "a.png": "1", "old.svg": "x"}))
    assert main(["reproduce", "muscle", "-o", str(out)]) == 0
    monkeypatch.setattr("nmsgen.cli.studies._study", lambda name: _fake_study({"report.md": "two\n", "sub/b.png": "2"}))
    assert main(["reproduce", "muscle", "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert f"replaced the previous run in {out} (3 files) with this one (2 files)" in captured.err
    assert f"wrote {out / 'report.md'}" in captured.out
    assert _snapshot(out) == {"report.md": b"two\n", "sub/b.png": b"2",
                              output_files.MANIFEST: (out / output_files.MANIFEST).read_bytes()}
    assert _leftovers(tmp_path) == []
    mask = os.umask(0)
    os.umask(mask)
    assert (out.stat().st_mode & 0o777) == 0o777 & ~mask    # an ordinary directory, not mkdtemp's 0700
    assert ((out / "report.md").stat().st_mode & 0o777) == 0o666 & ~mask


def test_reproduce_refuses_a_directory_with_user_files_unless_forced(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    monkeypatch.setattr("nmsgen.cli.studies._study", lambda name: _fake_study({"report.md": "run\n"}))
    assert main(["reproduce", "muscle", "-o", str(out)]) == 0
    (out / "my_notes.txt").write_text("mine\n")
    assert main(["reproduce", "muscle", "-o", str(out)]) == 2
    assert "my_notes.txt (not written by nmsgen)" in capsys.readouterr().err
    (out / "my_notes.txt").unlink()
    (out / "report.md").write_text("edited\n")
    assert main(["reproduce", "muscle", "-o", str(out)]) == 2
    assert "report.md (edited)" in capsys.readouterr().err
    assert main(["reproduce", "muscle", "-o", str(out), "--force"]) == 0
    assert (out / "report.md").read_text() == "run\n"


def test_a_kill_during_reproduce_leaves_the_previous_run_complete(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    assert main(["reproduce", "zajac-gordon", "-o", str(out)]) == 0
    previous = _snapshot(out)
    assert {"zajac_gordon.md", "zajac_gordon.png", "zajac_gordon.svg"} <= set(previous)

    def killed_while_saving(three, results, directory):
        (Path(directory) / "zajac_gordon.png").write_bytes(b"\x89PNG truncated")
        raise KeyboardInterrupt

    monkeypatch.setattr(zajac_gordon, "_figure", killed_while_saving)
    capsys.readouterr()
    assert main(["reproduce", "zajac-gordon", "-o", str(out)]) == 130   # Ctrl-C: one line, no traceback
    assert capsys.readouterr().err == "nmsgen: interrupted\n"
    assert _snapshot(out) == previous
    assert _leftovers(tmp_path) == []


# -- figures of induced-accelerations and moment-arms -----------------------------------------

def test_figure_commands_write_beside_other_files_and_replace_their_own(tmp_path, capsys):
    (tmp_path / "keep.txt").write_text("mine\n")
    arguments = ["moment-arms", ANKLE, "--muscle", "soleus", "--joint", "flexion", "--points", "5", "-o", str(tmp_path)]
    assert main(arguments) == 0
    png = tmp_path / "ankle_3axis_soleus_flexion_moment_arms.png"
    assert png.stat().st_size > 1000 and png.with_suffix(".svg").is_file()
    assert main(arguments) == 0
    assert f"replaced {png}" in capsys.readouterr().err
    assert (tmp_path / "keep.txt").read_text() == "mine\n"
    png.write_bytes(b"my picture")
    assert main(arguments) == 2
    assert "was not written by nmsgen" in capsys.readouterr().err
    assert png.read_bytes() == b"my picture"
    assert _leftovers(tmp_path) == []


def test_a_symbolic_link_at_an_output_path_is_refused(tmp_path):
    target = tmp_path / "elsewhere.csv"
    target.write_text("x")
    (tmp_path / "run.csv").symlink_to(target)
    with pytest.raises(OutputError, match="is a symbolic link"):
        output_files.write_file(tmp_path / "run.csv", "data", force=True)
    assert target.read_text() == "x"


def test_the_current_directory_is_never_replaced(tmp_path, monkeypatch):
    (tmp_path / "file.txt").write_text("mine")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputError, match="current, home or root"):
        output_files.check_directory_target(".", force=True)
    assert os.listdir(tmp_path) == ["file.txt"]


@pytest.mark.parametrize("signal_number", [15, 9])   # SIGTERM (cleaned up), SIGKILL (cannot be)
def test_a_real_kill_during_reproduce_leaves_the_previous_run(tmp_path, capsys, signal_number):
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "out"
    assert main(["reproduce", "zajac-gordon", "-o", str(out)]) == 0
    previous = _snapshot(out)
    process = subprocess.Popen([sys.executable, "-m", "nmsgen.cli", "reproduce", "zajac-gordon", "-o", str(out)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".out.nmsgen-new-*")) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.01)
    assert process.poll() is None, "the run ended before it could be killed"
    process.send_signal(signal_number)
    process.communicate(timeout=60)
    assert process.returncode in (128 + signal_number, -signal_number)
    assert _snapshot(out) == previous
    if signal_number == signal.SIGTERM:
        assert _leftovers(tmp_path) == []


def test_ctrl_c_during_reproduce_is_one_line_and_leaves_the_previous_run(tmp_path):
    """A real SIGINT (Ctrl-C) while the run is being written: exit 130, one line, no traceback."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "out"
    assert main(["reproduce", "zajac-gordon", "-o", str(out)]) == 0
    previous = _snapshot(out)
    # SIGINT at its default even when the tests run in the background (where the shell ignores it)
    process = subprocess.Popen([sys.executable, "-m", "nmsgen.cli", "reproduce", "zajac-gordon", "-o", str(out)],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".out.nmsgen-new-*")) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.01)
    assert process.poll() is None, "the run ended before it could be interrupted"
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130 and err == "nmsgen: interrupted\n", err
    assert _snapshot(out) == previous
    assert _leftovers(tmp_path) == []
