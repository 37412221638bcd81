"""Misuse of the command line: every bad option, value or output path is refused before any work,
with exit code 2 and exactly one line ``nmsgen: error: ...`` naming the option (never a traceback)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from nmsgen.cli import main
from nmsgen.models import bundled_spec

ARM = str(bundled_spec("chapter_arm"))
SOLEUS = str(bundled_spec("zajac_gordon_3seg_soleus"))
ANKLE = str(bundled_spec("ankle_3axis"))


def simulate(*options: str, output: str = "run.csv") -> list[str]:
    return ["simulate", ARM, "--duration", "0.1", "--output-step", "0.01", *options, "-o", output]


def timing(duration: str, output_step: str, *options: str) -> list[str]:
    return ["simulate", ARM, "--duration", duration, "--output-step", output_step, *options, "-o", "run.csv"]


#: (arguments, a fragment the one error line must contain). Relative paths are in a fresh
#: directory holding ``user.csv`` and ``notes/mine.txt`` (a user's files) and ``afile``.
CASES = [
    # numbers of simulate
    (timing("nan", "0.01"), "--duration: nan must be a finite positive number"),
    (timing("inf", "0.01"), "--duration: inf"),
    (timing("-1", "0.01"), "--duration: -1.0"),
    (timing("0", "0.01"), "--duration: 0.0"),
    (timing("0.1", "nan"), "--output-step: nan"),
    (timing("0.1", "-0.01"), "--output-step: -0.01"),
    (timing("0.1", "inf"), "--output-step: inf"),
    (timing("1e4", "1e-6"), "--output-step 1e-06: 1e+10 output rows"),
    (timing("0.1", "0.03"), "not a whole number of output steps"),
    (simulate("--method", "rk4", "--step", "1e-12"), "--step 1e-12: 1e+11 RK4 steps"),
    (simulate("--method", "rk4", "--step", "nan"), "--step: nan"),
    (simulate("--step", "0"), "--step: 0.0"),
    (simulate("--rtol", "-1"), "--rtol: -1.0"),
    (simulate("--rtol", "nan"), "--rtol: nan"),
    (simulate("--rtol", "1e-30"), "--rtol 1e-30: must lie in"),
    (simulate("--rtol", "2"), "--rtol 2: must lie in"),
    (simulate("--atol", "0"), "--atol: 0.0"),
    (simulate("--atol", "inf"), "--atol: inf"),
    # argparse's own errors, on one line too
    (timing("abc", "0.01"), "argument --duration: invalid float value: 'abc'"),
    (["simulate", ARM, "--output-step", "0.01", "-o", "run.csv"], "the following arguments are required: --duration"),
    (simulate("--method", "euler"), "argument --method: invalid choice: 'euler'"),
    (simulate("--frobnicate"), "unrecognized arguments: --frobnicate"),
    ([], "the following arguments are required: command"),
    (["reproduce", "preflexx"], "invalid choice: 'preflexx'"),
    # --input
    (simulate("--input", "recoil.x=nan"), "--input recoil.x: 'nan' is not a finite number"),
    (simulate("--input", "recoil.x=nan:-2000"), "--input recoil.x: 'nan' is not a finite number"),
    (simulate("--input", "recoil.x=0:inf"), "--input recoil.x: 'inf' is not a finite number"),
    (simulate("--input", "recoil.x=0.01:1,0:0"), "--input recoil.x: switch times must increase, got 0.01, 0"),
    (simulate("--input", "recoil.x=-0.1:1"), "--input recoil.x: switch times must be ≥ 0 s, got -0.1"),
    (simulate("--input", "recoil.x=0:1,0:2"), "switch times must increase, got 0, 0"),
    (simulate("--input", "recoil.x=1", "--input", "recoil.x=2"), "--input recoil.x: given twice"),
    (simulate("--input", "recoil.x"), "expected NAME=VALUE, got 'recoil.x'"),
    (simulate("--input", "recoil.x=0:1,abc"), "'abc' is not TIME:VALUE"),
    (simulate("--input", "recoil.z=1"), "no input 'recoil.z' (did you mean 'recoil.y' or 'recoil.x'?)"),
    (simulate("--input", "shoulder.torq=1"), "(did you mean 'shoulder.torque'"),
    # --set
    (simulate("--set", "upper_arm.mass=nan"), "--set upper_arm.mass=nan: mass must be finite, got nan"),
    (simulate("--set", "upper_arm.mass=-inf"), "--set upper_arm.mass=-inf: mass must be finite, got -inf"),
    (simulate("--set", "gun.mass=1", "--set", "gun.mass=2"), "--set gun.mass: given twice"),
    (simulate("--set", "uper_arm.mass=2"), "no parameter 'uper_arm.mass' nor such an initial angle or speed (did you mean 'upper_arm.mass'"),
    (simulate("--set", "elbow.angel=1"), "(did you mean 'elbow.angle'"),
    (simulate("--set", "elbow.angle=nan"), "--set elbow.angle=nan: angle must be finite, got nan"),
    (simulate("--set", "gun.mass"), "expected NAME=VALUE, got 'gun.mass'"),
    (simulate("--set", "zzzz=1"), "has no parameter 'zzzz'"),
    (simulate("--set", "fake\nnmsgen: ok=1"), "--set fake\\nnmsgen: ok: model"),
    (simulate("--input", "x\ry=1"), "--input x\\ry: model"),
    # -o of simulate
    (simulate(output="notes"), "-o notes: is a directory"),
    (simulate(output="user.csv"), "-o user.csv: the file exists and was not written by nmsgen"),
    (simulate(output="afile/run.csv"), "-o afile/run.csv: afile is not a directory"),
    (simulate(output="link.csv"), "-o link.csv: is a symbolic link"),
    # knockouts
    (["reproduce", "zajac-gordon", "--knockout", "passive=false", "-o", "kz"],
     "--knockout: the study 'zajac-gordon' does not take knockouts"),
    (["reproduce", "muscle", "--remove-muscle", "compliant", "-o", "km"],
     "--remove-muscle: the study 'muscle' does not take knockouts"),
    (["reproduce", "moment-arms", "--knockout-muscles", "soleus", "-o", "ka"],
     "--knockout-muscles: the study 'moment-arms' does not take knockouts"),
    (simulate("--knockout-muscles", "soleus"), "--knockout-muscles needs --knockout COMPONENT=VALUE"),
    (simulate("--knockout", "passive=false", "--knockout", "passive=true"),
     "--knockout passive: given twice; give each component once"),
    (["reproduce", "zajac-gordon", "--quick", "-o", "kq"],
     "--quick: the study 'zajac-gordon' does not take a reduced run (--quick) (only preflex-design does)"),
    # -o of reproduce, generate and the figure commands
    (["reproduce", "zajac-gordon", "-o", "afile"], "-o afile: exists and is not a directory"),
    (["reproduce", "zajac-gordon", "-o", "notes"], "-o notes: the directory holds files that are not an unedited nmsgen run (mine.txt"),
    (["reproduce", "zajac-gordon", "-o", "."], "-o .: is the current, home or root directory"),
    (["generate", ARM, "-o", "afile"], "-o afile: exists and is not a directory"),
    (["generate", ARM, "-o", "mine"], "-o mine/chapter_arm.py: the file exists and was not written by nmsgen"),
    (["moment-arms", ANKLE, "--muscle", "soleus", "--joint", "flexion", "--points", "1"], "--points 1: must be between 2"),
    (["moment-arms", ANKLE, "--muscle", "soleus", "--joint", "flexion", "--points", "1000000000"], "--points 1000000000"),
    (["moment-arms", ANKLE, "--muscle", "soleus", "--joint", "flexion", "-o", "afile"], "-o afile: exists and is not a directory"),
    (["induced-accelerations", SOLEUS, "--set", "knee.angle=nan"], "--set knee.angle=nan: angle must be finite, got nan"),
    (["induced-accelerations", SOLEUS, "--set", "kne.angle=0.3"], "(did you mean 'knee.angle'"),
    (["derive", "missing.toml"], "missing.toml: cannot read the file"),
]


@pytest.fixture
def workspace(tmp_path, monkeypatch):
    """A directory with a user's files in it, as the current directory."""
    (tmp_path / "user.csv").write_text("my data\n")
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "mine.txt").write_text("keep me\n")
    (tmp_path / "afile").write_text("a file\n")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "chapter_arm.py").write_text("# my own module\n")
    (tmp_path / "link.csv").symlink_to(tmp_path / "elsewhere.csv")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _one_error_line(stderr: str, fragment: str) -> None:
    lines = stderr.splitlines()
    assert "Traceback" not in stderr
    assert len(lines) == 1, stderr
    assert lines[0].startswith("nmsgen: error: "), stderr
    assert fragment in lines[0]


@pytest.mark.parametrize("arguments, fragment", CASES, ids=[" ".join(a[:1] + a[2:])[:60] for a, _ in CASES])
def test_misuse_is_one_error_line_with_exit_code_2(workspace, capsys, arguments, fragment):
    before = sorted(p.relative_to(workspace).as_posix() for p in workspace.rglob("*"))
    try:
        code = main(arguments)
    except SystemExit as exit_:  # argparse's errors
        code = exit_.code
    assert code == 2
    _one_error_line(capsys.readouterr().err, fragment)
    after = sorted(p.relative_to(workspace).as_posix() for p in workspace.rglob("*"))
    assert after == before  # nothing written, nothing removed
    assert (workspace / "user.csv").read_text() == "my data\n"


def test_there_are_enough_misuse_cases():
    assert len(CASES) >= 40


def _command() -> list[str]:
    script = Path(sys.executable).parent / "nmsgen"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "nmsgen.cli"]


@pytest.mark.parametrize("arguments, fragment", [
    (timing("nan", "0.01"), "--duration: nan"),
    (simulate("--method", "rk4", "--step", "1e-12"), "RK4 steps"),
    (timing("1e4", "1e-6"), "output rows"),
    (simulate("--input", "recoil.x=nan:-2000"), "'nan' is not a finite number"),
    (simulate(output="notes"), "is a directory"),
    (simulate("--method", "euler"), "invalid choice"),
])
def test_misuse_from_the_installed_command(workspace, arguments, fragment):
    for command in (_command(), [sys.executable, "-m", "nmsgen.cli"]):
        run = subprocess.run(command + arguments, capture_output=True, text=True, cwd=workspace, timeout=120)
        assert run.returncode == 2
        assert run.stdout == ""
        _one_error_line(run.stderr, fragment)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_output_directory_is_refused_before_the_run(workspace, capsys):
    locked = workspace / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        assert main(simulate(output="locked/run.csv")) == 2
        _one_error_line(capsys.readouterr().err, "-o locked/run.csv: cannot write in locked (permission denied)")
    finally:
        locked.chmod(0o700)
