"""Running the OpenSim side of a comparison in the user's OpenSim 4.x Python.

The interpreter is ``--opensim-python`` or else ``$NMSGEN_OPENSIM_PYTHON``. The script
(``opensim_scripts/opensim_side.py``, shipped in the package) runs by path as
``python opensim_side.py REQUEST.json ANSWER.json`` in a private temporary working directory
(OpenSim writes ``opensim.log`` into its working directory), with a timeout. Every failure is one
:class:`OpenSimPeerError` naming the option: no interpreter, not executable, no ``opensim`` module,
not OpenSim 4.x, OpenSim failing, hanging or answering something else.
"""
from __future__ import annotations

import json
import os
import subprocess
import tempfile
from importlib import resources
from pathlib import Path

from ..errors import NmsgenError

#: The environment variable read when ``--opensim-python`` is not given.
ENVIRONMENT_VARIABLE = "NMSGEN_OPENSIM_PYTHON"
SCRIPT = "opensim_side.py"


class OpenSimPeerError(NmsgenError):
    """The user's OpenSim Python is missing, unusable or failed (the message names the option)."""


def opensim_python(option: str | None) -> tuple[str, str]:
    """The OpenSim interpreter and how the user gave it (for messages): ``--opensim-python PATH``,
    else ``$NMSGEN_OPENSIM_PYTHON``; an error when neither names an executable file."""
    if option:
        path, label = option, f"--opensim-python {option}"
    elif os.environ.get(ENVIRONMENT_VARIABLE):
        path = os.environ[ENVIRONMENT_VARIABLE]
        label = f"{ENVIRONMENT_VARIABLE}={path} (or give --opensim-python)"
    else:
        raise OpenSimPeerError(f"--opensim-python: not given and {ENVIRONMENT_VARIABLE} is not set; give the "
                               "Python of an OpenSim 4.x installation (e.g. a venv with `pip install opensim`)")
    if not Path(path).is_file() or not os.access(path, os.X_OK):
        raise OpenSimPeerError(f"{label}: not an executable file")
    return path, label


def _last_line(text: str) -> str:
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()]
    return lines[-1] if lines else "no message"


def run_opensim_side(python: str, label: str, request: dict, timeout: float) -> dict:
    """Send ``request`` to the OpenSim side and return its answer (``opensim_version`` checked
    to be 4.x); ``label`` names the option in errors, ``timeout`` is in s."""
    script = resources.files("nmsgen.comparison").joinpath("opensim_scripts", SCRIPT)
    with resources.as_file(script) as script_path, tempfile.TemporaryDirectory(prefix="nmsgen-opensim-") as work:
        request_file, answer_file = Path(work, "request.json"), Path(work, "answer.json")
        request_file.write_text(json.dumps(request), encoding="utf-8")
        try:
            done = subprocess.run([python, str(script_path), str(request_file), str(answer_file)], cwd=work,
                                  capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            raise OpenSimPeerError(f"{label}: OpenSim did not answer within {timeout:g} s (--timeout)") from None
        except OSError as error:
            raise OpenSimPeerError(f"{label}: cannot run it ({error.strerror})") from None
        if done.returncode != 0:
            message = _last_line(done.stderr)
            if "No module named 'opensim'" in done.stderr:
                raise OpenSimPeerError(f"{label}: cannot import opensim ({message}); give the Python of an "
                                       "OpenSim 4.x installation")
            raise OpenSimPeerError(f"{label}: OpenSim failed on {request['model']} (exit {done.returncode}): {message}")
        try:
            answer = json.loads(answer_file.read_text(encoding="utf-8"))
            version = str(answer["opensim_version"])
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise OpenSimPeerError(f"{label}: its answer is not the JSON nmsgen asked for "
                                   f"({type(error).__name__}: {error})") from None
    if not version.startswith("4."):
        raise OpenSimPeerError(f"{label}: OpenSim {version}; nmsgen compares with OpenSim 4.x")
    return answer


__all__ = ["ENVIRONMENT_VARIABLE", "OpenSimPeerError", "opensim_python", "run_opensim_side"]
