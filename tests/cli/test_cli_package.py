"""The command line as a package: ``python -m nmsgen`` and ``python -m nmsgen.cli`` are the
``nmsgen`` command, and listing the commands (or one command's options) loads neither SymPy,
CasADi, matplotlib nor Dask: those wait for the command that needs them."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("sympy", "casadi", "matplotlib", "dask", "scipy")


def test_python_m_nmsgen_is_the_command():
    runs = [subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True)
            for module in ("nmsgen", "nmsgen.cli")]
    assert [run.returncode for run in runs] == [0, 0]
    assert runs[0].stdout == runs[1].stdout
    assert runs[0].stdout.startswith("usage: nmsgen ") and "reproduce" in runs[0].stdout


@pytest.mark.parametrize("argv", [["--help"], ["derive", "--help"], ["generate", "--help"], ["optimize", "--help"],
                                  ["import-osim", "--help"], ["bogus"]])
def test_help_loads_no_heavy_library(argv):
    script = ("import json, sys\nfrom nmsgen.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
              f"print(json.dumps([name for name in {HEAVY!r} if name in sys.modules]))")
    run = subprocess.run([sys.executable, "-c", script, *argv], capture_output=True, text=True)
    assert json.loads(run.stdout.splitlines()[-1]) == []


def test_the_facade_loads_its_names_on_first_use():
    script = ("import json, sys\nimport nmsgen\nbefore = 'sympy' in sys.modules\nimport nmsgen.simulate\n"
              "from nmsgen import build, simulate\n"
              "print(json.dumps([before, callable(nmsgen.simulate), nmsgen.simulate is simulate,"
              " simulate.__module__, build.__module__, nmsgen.models.__name__]))")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert json.loads(run.stdout) == [False, True, True, "nmsgen.simulate", "nmsgen.pipeline", "nmsgen.models"]


def test_version_and_a_top_level_usage_error_name_the_program_once():
    version = subprocess.run([sys.executable, "-m", "nmsgen", "--version"], capture_output=True, text=True)
    pyproject = (Path(__file__).resolve().parents[2] / "pyproject.toml").read_text(encoding="utf-8")
    declared = re.search(r'^version\s*=\s*"([^"]+)"', pyproject, re.MULTILINE)
    assert version.returncode == 0 and version.stdout == f"nmsgen {declared.group(1)}\n"
    missing = subprocess.run([sys.executable, "-m", "nmsgen"], capture_output=True, text=True)
    assert missing.returncode == 2
    assert missing.stderr == "nmsgen: error: the following arguments are required: command (see nmsgen --help)\n"
    wrong = subprocess.run([sys.executable, "-m", "nmsgen", "simulate"], capture_output=True, text=True)
    assert wrong.stderr.startswith("nmsgen: error: nmsgen simulate: the following arguments are required: spec")
