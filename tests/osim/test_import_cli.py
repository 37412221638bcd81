"""``nmsgen import-osim`` on the command line, and the vendored published model."""
from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from osim import osim_text as t

import nmsgen
from nmsgen.cli import main
from nmsgen.osim import OsimImportWarning, import_osim
from nmsgen.spec import parse_spec

from opensim_peer import opensim_python

GAIT = Path(__file__).parent / "data" / "gait10dof18musc.osim"


def test_writes_the_spec_and_warns_once(tmp_path, capsys):
    model = tmp_path / "arm.osim"
    model.write_text(t.arm())
    out = tmp_path / "arm.toml"
    assert main(["import-osim", str(model), "-o", str(out), "--skeleton"]) == 0
    captured = capsys.readouterr()
    assert captured.out.strip() == str(out)
    warnings = [line for line in captured.err.splitlines() if line.startswith("nmsgen: warning:")]
    assert len(warnings) == 1 and "left out by --skeleton: 2 forces" in warnings[0]
    assert tomllib.loads(out.read_text())["model"]["name"] == "test_model"


def test_refuses_a_user_file_without_force(tmp_path, capsys):
    model = tmp_path / "arm.osim"
    model.write_text(t.arm())
    out = tmp_path / "arm.toml"
    out.write_text("# my own spec\n")
    assert main(["import-osim", str(model), "-o", str(out), "--skeleton"]) == 2
    assert "use --force" in capsys.readouterr().err and out.read_text() == "# my own spec\n"
    assert main(["import-osim", str(model), "-o", str(out), "--skeleton", "--force"]) == 0
    assert "[[joints]]" in out.read_text()


def test_bad_file_is_one_error_line(tmp_path, capsys):
    model = tmp_path / "bomb.osim"
    model.write_text('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "b">]><x>&a;</x>')
    assert main(["import-osim", str(model), "-o", str(tmp_path / "x.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"nmsgen: error: {model}: line 1: ")
    assert not (tmp_path / "x.toml").exists()


def test_a_spec_that_would_not_load_is_one_error_line(tmp_path, capsys):
    """A body of 1e300 kg imports (the file is well formed) but the spec breaks a rule: say so at
    import, naming the field, instead of exit 0 and an error at the next command."""
    model = tmp_path / "heavy.osim"
    model.write_text(t.document(t.body("b", mass=1e300), t.joint("PinJoint", "pin", "ground", "b", t.coordinate("q"))))
    out = tmp_path / "heavy.toml"
    assert main(["import-osim", str(model), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"nmsgen: error: {out}: segments[1] (b).mass: mass must be at most")
    assert "the spec is written but does not load" in err
    assert "mass = 1e+300" in out.read_text()   # kept, to be edited


def test_published_model_imports():
    """gait10dof18musc (CC BY 3.0): splines, conditional and moving points, welds, Millard muscles."""
    with pytest.warns(OsimImportWarning, match="minimum_activation"):
        imported = import_osim(GAIT)
    data = tomllib.loads(imported.text)
    assert len(data["muscles"]) == 18
    assert {m["substituted_from"] for m in data["muscles"]} == {"Millard2012EquilibriumMuscle"}
    joints = {j["name"]: j for j in data["joints"]}
    assert joints["ground_pelvis"]["type"] == "planar"
    assert joints["ground_pelvis"]["coordinates"] == ["pelvis_tilt", "pelvis_tx", "pelvis_ty"]
    assert [tr["function"]["type"] for tr in joints["knee_r"]["transforms"]] == ["linear", "simm_spline", "simm_spline"]
    kinds = [p.get("kind", "fixed") for m in data["muscles"] for p in m["path"]]
    assert kinds.count("conditional") == 8 and kinds.count("moving") == 4
    assert [s["name"] for s in data["segments"]] == ["ground", "pelvis", "femur_r", "femur_l", "torso", "tibia_r",
                                                     "tibia_l", "talus_r", "talus_l"]   # calcn and toes welded


@pytest.mark.crosscheck   # slow: derives a 10-coordinate model
def test_published_model_builds_end_to_end():
    imported = import_osim(GAIT, skeleton=True, warn=False)
    compiled = nmsgen.build(parse_spec(imported.text, "gait10dof18musc.toml"))
    assert compiled.n_coordinates == 10


@pytest.mark.crosscheck   # the README's worked example: import, simulate to .sto, compare with OpenSim, animate
def test_worked_example_matches_opensim(tmp_path):
    spec, sto, csv = tmp_path / "gait.toml", tmp_path / "run.sto", tmp_path / "run.csv"
    assert main(["import-osim", str(GAIT), "-o", str(spec), "--skeleton"]) == 0
    start = ["--set", "hip_flexion_r.angle=0.5", "--set", "knee_angle_r.angle=-0.8", "--set", "pelvis_tilt.angle=0.2",
             "--set", "hip_flexion_l.speed=2"]
    run = ["simulate", str(spec), "--duration", "0.3", "--output-step", "0.01", *start]
    assert main([*run, "-o", str(sto), "--format", "sto"]) == 0
    assert main([*run, "-o", str(csv)]) == 0
    assert main(["animate", str(spec), str(csv), "-o", str(tmp_path / "run.html")]) == 0
    report = tmp_path / "compare.md"
    code = main(["compare-opensim", str(GAIT), "--spec", str(spec), "--opensim-python", opensim_python(),
                 "--duration", "0.3", *start, "-o", str(report)])
    text = report.read_text()
    assert code == 0, text
    simulation = text.split("## Forward simulation, 0.3 s (pass)")[1].split("## ")[0]
    assert "From the given (--set) initial state, of the skeleton, all forces removed (18 of its 18 forces are not " \
           "DeGrooteFregly2016Muscles (Millard2012EquilibriumMuscle))." in simulation
    largest = max(float(line.split("|")[2]) for line in simulation.splitlines() if line.startswith("| ") and
                  not line.startswith("| |") and not line.startswith("|---"))
    assert largest <= 1e-6   # measured 1.1e-9 rad (CVODES at 1e-11, OpenSim at accuracy 1e-10)
