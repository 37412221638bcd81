"""Temporary directories of a writer killed with SIGKILL (which cannot be caught) are removed by
the next write into the same place (nmsgen.output_files.remove_stale), and only those of writers
that are gone: a running writer's, and another host's, are left alone; a previous run that a killed
writer had moved aside is put back."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from nmsgen import output_files

#: Writes a file into a staged run (or staged files) of sys.argv[2], says so, and waits to be killed.
WRITER = """
import sys, time
from pathlib import Path
from nmsgen import output_files

staged = output_files.staged_run if sys.argv[1] == "run" else output_files.staged_files
with staged(sys.argv[2]) as staging:
    (Path(staging) / "half.txt").write_text("half")
    print("writing", flush=True)
    time.sleep(600)
"""


def _killed_writer(kind: str, out: Path) -> int:
    """The pid of a writer killed with SIGKILL while writing into ``out``."""
    process = subprocess.Popen([sys.executable, "-c", WRITER, kind, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline() == "writing\n"
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=60)
    assert process.returncode == -signal.SIGKILL
    return process.pid


def _hidden(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("."))


def test_a_killed_runs_directory_is_removed_by_the_next_run(tmp_path):
    out = tmp_path / "out"
    pid = _killed_writer("run", out)
    [left] = _hidden(tmp_path)
    assert left.startswith(f".out.nmsgen-new-{socket.gethostname()}-{pid}-")
    with output_files.staged_run(out) as staging:
        (staging / "report.md").write_text("done\n")
    assert _hidden(tmp_path) == []
    assert (out / "report.md").read_text() == "done\n"


def test_killed_staged_files_are_removed_by_the_next_write(tmp_path):
    out = tmp_path / "figures"
    out.mkdir()
    _killed_writer("files", out)
    assert [name.split("-")[1] for name in _hidden(out)] == ["staging"]
    with output_files.staged_files(out) as staging:
        (staging / "a.png").write_bytes(b"png")
    assert _hidden(out) == [output_files.MANIFEST]
    assert (out / "a.png").read_bytes() == b"png"


@pytest.mark.parametrize("owner", ["running", "other host", "no pid"])
def test_a_live_or_foreign_writers_directory_is_left(tmp_path, owner):
    name = {"running": f".out.nmsgen-new-{socket.gethostname()}-{os.getpid()}-abcd1234",
            "other host": f".out.nmsgen-new-{socket.gethostname()}x-1-abcd1234",
            "no pid": ".out.nmsgen-new-abcd1234"}[owner]
    (tmp_path / name).mkdir()
    assert output_files.remove_stale(tmp_path, "out") == []
    assert _hidden(tmp_path) == [name]


def test_a_run_moved_aside_by_a_killed_writer_is_put_back(tmp_path, capsys):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    pid = int(dead.stdout)
    aside = tmp_path / f".out.nmsgen-old-{socket.gethostname()}-{pid}-abcd1234"
    (aside / "out").mkdir(parents=True)
    (aside / "out" / "report.md").write_text("previous\n")
    new = tmp_path / f".out.nmsgen-new-{socket.gethostname()}-{pid}-efgh5678"
    new.mkdir()
    assert output_files.remove_stale(tmp_path, "out") == [new, aside]
    assert _hidden(tmp_path) == []
    assert (tmp_path / "out" / "report.md").read_text() == "previous\n"
    assert "restored" in capsys.readouterr().err
