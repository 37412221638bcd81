"""The command line end to end, including clear errors for bad input (no tracebacks)."""
from __future__ import annotations

import csv
import subprocess
import sys

import pytest

from nmsgen.cli import main
from nmsgen.models import bundled_spec

ARM = str(bundled_spec("chapter_arm"))


def test_derive_prints_the_equations(capsys):
    assert main(["derive", ARM]) == 0
    text = capsys.readouterr().out
    assert "M[0,1] =" in text and "f[1] =" in text and "gun.mass=1" in text


def test_derive_latex(capsys):
    assert main(["derive", ARM, "--latex"]) == 0
    assert r"\left[\begin{matrix}" in capsys.readouterr().out


def test_generate_writes_the_module(tmp_path, capsys):
    assert main(["generate", ARM, "-o", str(tmp_path)]) == 0
    assert (tmp_path / "chapter_arm.py").read_text().startswith('"""Compiled dynamics of model')


def test_simulate_writes_a_csv_with_the_recoil(tmp_path, capsys):
    output = tmp_path / "run.csv"
    code = main(["simulate", ARM, "--duration", "0.1", "--output-step", "0.01",
                 "--input", "recoil.x=0:-2000,0.01:0", "--input", "shoulder.torque=8.829",
                 "--input", "elbow.torque=8.829", "--set", "gun.mass=1.0", "-o", str(output)])
    assert code == 0
    rows = list(csv.DictReader(output.open()))
    assert len(rows) == 11
    assert float(rows[0]["hand.x[m]"]) == pytest.approx(0.45)
    assert float(rows[-1]["hand.x[m]"]) < 0.3  # pushed backward by the recoil


def test_simulate_initial_angle_override(tmp_path, capsys):
    output = tmp_path / "run.csv"
    assert main(["simulate", ARM, "--duration", "0.01", "--output-step", "0.01", "--set", "elbow.angle=0.5",
                 "-o", str(output)]) == 0
    rows = list(csv.DictReader(output.open()))
    assert float(rows[0]["elbow.angle[rad]"]) == pytest.approx(0.5)


@pytest.mark.parametrize("arguments, message", [
    (["derive", "missing.toml"], "missing.toml: cannot read the file"),
    (["simulate", ARM, "--duration", "0.1", "--output-step", "0.01", "--set", "arm.mass=2", "-o", "x.csv"],
     "no parameter 'arm.mass'"),
    (["simulate", ARM, "--duration", "0.1", "--output-step", "0.01", "--input", "recoil.z=1", "-o", "x.csv"],
     "no input 'recoil.z'"),
    (["simulate", ARM, "--duration", "0.1", "--output-step", "0.01", "--set", "gun.mass=heavy", "-o", "x.csv"],
     "gun.mass: 'heavy' is not a number"),
])
def test_bad_input_is_one_clear_line(arguments, message, capsys):
    assert main(arguments) == 2
    error = capsys.readouterr().err
    assert message in error
    assert "Traceback" not in error


def test_bad_spec_error_from_the_installed_command(tmp_path):
    spec = tmp_path / "typo.toml"
    spec.write_text(open(ARM).read().replace("mass = 2.0\nsource = \"45 cm x 5 cm, 2 kg (chapter); centre",
                                             "mas = 2.0\nsource = \"45 cm x 5 cm, 2 kg (chapter); centre", 1))
    run = subprocess.run([sys.executable, "-m", "nmsgen.cli", "derive", str(spec)], capture_output=True, text=True)
    assert run.returncode == 2
    assert f"{spec}: segments[1] (upper_arm).mas: unknown key (did you mean 'mass'?)" in run.stderr
    assert "Traceback" not in run.stderr


def test_reproduce_zajac_gordon(tmp_path, capsys):
    assert main(["reproduce", "zajac-gordon", "-o", str(tmp_path)]) == 0
    report = (tmp_path / "zajac_gordon.md").read_text()
    assert "eqs. 10.2–10.3" in report and "**agrees**" in report
    assert (tmp_path / "zajac_gordon.png").stat().st_size > 10_000
    assert (tmp_path / "zajac_gordon.svg").is_file()


def test_induced_accelerations_command(tmp_path, capsys):
    spec = str(bundled_spec("zajac_gordon_3seg_soleus"))
    assert main(["induced-accelerations", spec, "--set", "knee.angle=0.4", "-o", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    soleus = next(line for line in lines if line.startswith("muscle soleus")).split()
    assert float(soleus[2]) > 0 and float(soleus[3]) < 0   # extends the ankle and the knee
    assert (tmp_path / "zajac_gordon_3seg_soleus_induced_accelerations.png").stat().st_size > 5_000


PIN = """
[model]
name = "pin_link"
gravity = 0.0

[[segments]]
name = "base"
length = 0.1
fixed = true

[[segments]]
name = "link"
length = 0.6
mass = 2.0
width = 0.1

[[joints]]
name = "pin"
parent = "base"
child = "link"
range_deg = [0, 10]
"""


@pytest.mark.parametrize("limit, warned", [("", True), ("limit_stiffness = 50.0\n", False)])
def test_simulate_warns_once_when_a_coordinate_without_limit_torque_leaves_its_range(tmp_path, capsys, limit, warned):
    spec = tmp_path / "pin.toml"
    spec.write_text(PIN + limit)
    assert main(["simulate", str(spec), "--duration", "0.5", "--output-step", "0.01", "--set", "pin.angle=0",
                 "--input", "pin.torque=1", "-o", str(tmp_path / "run.csv")]) == 0
    lines = capsys.readouterr().err.splitlines()
    # I = m (L² + w²)/12 + m (L/2)² = 0.24167 kg m²: θ = t²/(2 I) passes 10° at t = 0.2904 s.
    expected = ["nmsgen: warning: pin leaves its range of motion [0, 10] deg at t = 0.3 s (10.67 deg); "
                "it has no limit torque"]
    assert [line for line in lines if "warning" in line] == (expected if warned else [])


def test_an_integrator_failure_is_one_line_without_the_casadi_dump(tmp_path):
    spec = str(bundled_spec("ergometer"))
    run = subprocess.run([sys.executable, "-m", "nmsgen.cli", "simulate", spec, "--duration", "0.5", "--output-step", "0.01",
                          "--input", "compliant.activation=1", "--input", "compliant.path_velocity=-1",
                          "--input", "rigid.path_velocity=-1", "-o", str(tmp_path / "run.csv")],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 2
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("nmsgen: error: the integration (CVODES) failed: CV_CONV_FAILURE")
    assert "path length" in lines[0] and "Input 2 (p)" not in run.stderr
    assert not (tmp_path / "run.csv").exists()


def test_simulate_warns_about_an_input_switch_after_the_end(tmp_path, capsys):
    """--input recoil.x=0:-2000,10:0 (10 s meant as 10 ms) keeps the force on for the whole 0.1-s run: say so."""
    out = tmp_path / "run.csv"
    assert main(["simulate", ARM, "--duration", "0.1", "--output-step", "0.01", "--input", "recoil.x=0:-2000,10:0",
                 "-o", str(out)]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if "--input" in line]
    assert warnings == ["nmsgen: warning: --input recoil.x: its switch at 10 s is at or after the end of the run "
                        "(0.1 s) and has no effect"]
