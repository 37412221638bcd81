"""``nmsgen compare-opensim`` as typed, against OpenSim 4.6 (its own venv): the test models that
tests/crosscheck/opensim/build_osim_models.py builds with OpenSim's API, and the published
gait10dof18musc. The verdicts come from OpenSim's own numbers (the command's report); what is
checked here is that each quantity the issue names passes its tolerance, and that a known
difference shows as a failing comparison (exit code 1), not as a pass.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from opensim_peer import opensim_python, run_in_opensim

pytestmark = pytest.mark.crosscheck

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = Path(__file__).parent / "opensim" / "build_osim_models.py"
GAIT = ROOT / "tests" / "osim" / "data" / "gait10dof18musc.osim"
NMSGEN = Path(sys.executable).parent / "nmsgen"
QUANTITIES = ("Skeleton accelerations, all forces removed", "Path lengths", "Moment arms", "De Groote fiber force",
              "De Groote tendon force", "Forward simulation")
#: Muscle-driven simulations of two test models that differ from OpenSim's although every quantity at
#: the sampled states agrees to ~1e-14 and their skeletons' runs to ~1e-10 (measured with 4 states):
#: ``spatial``'s muscle is stretched far past its optimal length at the default pose (tendon force
#: 8.6e5 N, accelerations ~4e5 rad/s², in both engines alike), so its run is ill-conditioned (1e-2 rad
#: after 0.2 s); ``spline_knee``'s knee leaves its range during the run (to 0.59 rad, range max 0.15),
#: outside the compared states (1.3e-4 rad after 0.5 s). Not diagnosed further.
SPATIAL = "its muscle's passive force (8.6e5 N at the default pose) makes the muscle-driven run ill-conditioned"
SPLINE_KNEE = "the muscle-driven run leaves the knee's range, where nothing is compared (1.3e-4 rad after 0.5 s)"


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    directory = tmp_path_factory.mktemp("compare_models")
    names = ["arm", "spatial", "planar_base", "spline_knee", "coupler", "wrapped"]
    answer = run_in_opensim(SCRIPT, {"directory": str(directory), "models": names, "samples": 1, "seed": 1})
    return {name: Path(entry["file"]) for name, entry in answer.items()}


def compare(model: Path, report: Path, *options: str) -> tuple[int, dict[str, str], str]:
    """Run the command as a user types it; its exit code, each quantity's verdict, its output."""
    env = {**os.environ, "NMSGEN_OPENSIM_PYTHON": opensim_python()}
    done = subprocess.run([str(NMSGEN), "compare-opensim", str(model), "-o", str(report), *options],
                          capture_output=True, text=True, env=env, timeout=1800, cwd=report.parent)
    verdicts = {}
    for line in done.stdout.splitlines():
        found = re.match(r"(pass|FAIL)\s+(.+?)(?:, [\d.]+ s)?: ", line)
        if found:
            verdicts[found[2]] = found[1]
    return done.returncode, verdicts, done.stdout + done.stderr


@pytest.mark.parametrize("name", [
    "arm", "planar_base", "coupler", "wrapped",   # wrapped: its WrapCylinder imported, active at some states
    pytest.param("spatial", marks=pytest.mark.xfail(strict=True, reason=SPATIAL)),
    pytest.param("spline_knee", marks=pytest.mark.xfail(strict=True, reason=SPLINE_KNEE)),
])
def test_the_test_models_pass_every_comparison(models, tmp_path, name):
    code, verdicts, output = compare(models[name], tmp_path / f"{name}.md", "--states", "5")
    assert set(verdicts) == set(QUANTITIES), output
    assert code == 0 and set(verdicts.values()) == {"pass"}, output
    assert "all comparisons pass" in output
    if name == "wrapped":
        assert "(wrap active)" in output, output   # the comparison covered states where the muscle wraps


@pytest.mark.parametrize("name", ["spatial", "spline_knee"])
def test_a_known_difference_is_a_failing_simulation_and_exit_code_1(models, tmp_path, name):
    """Everything at the sampled states passes; the simulation fails and the command says so."""
    code, verdicts, output = compare(models[name], tmp_path / f"{name}.md", "--states", "5")
    assert code == 1, output
    assert {q: v for q, v in verdicts.items() if v == "FAIL"} == {"Forward simulation": "FAIL"}, output
    report = (tmp_path / f"{name}.md").read_text()
    assert "**a comparison fails**" in report


def test_the_published_gait_model(tmp_path):
    """gait10dof18musc, imported whole (Millard muscles as De Groote ones: ~45 s to build): the
    skeleton and the muscles' paths against OpenSim; its simulation is of the skeleton (its forces
    are Millard muscles, whose curves nmsgen substitutes)."""
    code, verdicts, output = compare(GAIT, tmp_path / "gait.md", "--states", "3", "--duration", "0.3")
    report = (tmp_path / "gait.md").read_text()
    assert verdicts["Skeleton accelerations, all forces removed"] == "pass", output
    assert verdicts["Forward simulation"] == "pass", output
    assert "of the skeleton, all forces removed (18 of its 18 forces are not DeGrooteFregly2016Muscles" in report
    assert "No DeGrooteFregly2016Muscle imported as an unsubstituted de_groote_2016 muscle." in report
    # seed 0: iliopsoas_l's hip_flexion_l at state 3 is 2.6e-3 rad from its conditional point's range end
    assert "iliopsoas_l at state 3 not compared: hip_flexion_l = -1.56823 within 0.005" in report
    for quantity in ("Path lengths", "Moment arms"):
        rows = [line for line in report.split(f"## {quantity}")[1].split("## ")[0].splitlines() if line.startswith("| ")]
        assert len(rows) == 1 + 18, rows   # the header and one row per muscle
        failing = [row for row in rows[2:] if row.endswith("| FAIL |")]
        assert all("(wrap active)" in row for row in failing), failing   # the wraps are not imported (notes)
    assert code == (1 if "FAIL" in verdicts.values() else 0), output
