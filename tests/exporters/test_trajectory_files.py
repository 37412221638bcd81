"""Trajectory outputs over time and the files of ``nmsgen simulate``: CSV headers with units,
OpenSim storage (.sto, .mot) parsed here by hand and, in the crosscheck, read by OpenSim 4.6."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

import nmsgen
from nmsgen.cli import main
from nmsgen.exporters.table import trajectory_columns
from nmsgen.simulate import simulate

from conftest import bundled_spec
from opensim_peer import run_in_opensim

ARM = str(bundled_spec("chapter_arm"))
READ_STORAGE = Path(__file__).resolve().parents[1] / "crosscheck" / "opensim" / "read_storage.py"


@pytest.fixture(scope="module")
def arm():
    return nmsgen.build(ARM)


@pytest.fixture(scope="module")
def ergometer():
    return nmsgen.build(bundled_spec("ergometer"))


def test_the_trajectory_carries_the_inputs_in_force_at_each_output_time(arm):
    run = simulate(arm, 0.05, 0.01, inputs={"recoil.x": [(0.0, -2000.0), (0.02, 5.0)], "elbow.torque": 3.0},
                   method="rk4", step=1e-3)
    # Each value holds from its switch time on: -2000 N at 0 and 0.01 s, 5 N from 0.02 s.
    np.testing.assert_array_equal(run.input_values[:, arm.input_index("recoil.x")], [-2000, -2000, 5, 5, 5, 5])
    np.testing.assert_array_equal(run.input_values[:, arm.input_index("elbow.torque")], [3.0] * 6)
    np.testing.assert_array_equal(run.input_values[:, arm.input_index("recoil.y")], [0.0] * 6)


def test_muscle_outputs_and_points_over_time_are_the_models_at_each_row(ergometer, arm):
    run = simulate(ergometer, 0.1, 0.01, inputs={"compliant.activation": [(0.0, 0.2), (0.05, 0.9)],
                                                 "compliant.path_velocity": 0.05, "rigid.activation": 0.5})
    for k in (0, 4, 5, 10):
        for muscle in ergometer.muscles:
            expected = ergometer.muscle(muscle, run.states[k], run.input_values[k])
            for name, value in expected.items():
                assert run.muscle_outputs[muscle][name][k] == pytest.approx(value, rel=1e-12, abs=1e-12), (muscle, name)
    # An input activation is the activation output (the column is not repeated); it steps at 0.05 s.
    assert run.muscle_outputs["compliant"]["activation"][[0, 4, 5]] == pytest.approx([0.2, 0.2, 0.9])
    swing = simulate(arm, 0.05, 0.01)
    for k in (0, 5):
        assert swing.point_path("hand")[k] == pytest.approx(arm.point("hand", swing.states[k])[0], abs=1e-14)


def test_every_column_header_carries_its_unit(arm):
    columns = trajectory_columns(simulate(arm, 0.02, 0.01))
    assert [c.header for c in columns] == [
        "time[s]", "shoulder.angle[rad]", "elbow.angle[rad]", "shoulder.speed[rad/s]", "elbow.speed[rad/s]",
        "shoulder.torque[N*m]", "elbow.torque[N*m]", "recoil.x[N]", "recoil.y[N]", "hand.x[m]", "hand.y[m]"]


@pytest.mark.parametrize("model", ["ergometer", "preflex_arm_tendons", "ankle_3axis"])
def test_muscle_columns_carry_the_units_their_quantities_have(model):
    compiled = nmsgen.build(bundled_spec(model))
    headers = [c.header for c in trajectory_columns(simulate(compiled, 0.01, 0.01))]
    assert len(headers) == len(set(headers))
    units = {"force": "N", "tendon_force": "N", "contractile_force": "N", "passive_stretch": "N",
             "thick_filament_compression": "N", "path_length": "m", "fascicle_length": "m", "path_velocity": "m/s",
             "fascicle_velocity": "m/s", "activation": "1", "force_length": "1", "force_velocity": "1",
             "moment_arm": "m", "torque": "N*m", "excitation": "1"}
    for muscle, names in compiled.muscles.items():
        for output in names:
            column = next((h for h in headers if h.startswith(f"{muscle}.{output}[")), None)
            assert column is not None, (muscle, output)
            assert column.endswith(f"[{units[output.split('.')[0]]}]"), column


def _csv(path: Path) -> list[list[str]]:
    with path.open(newline="") as handle:
        return list(csv.reader(handle))


def _storage(path: Path) -> tuple[list[str], dict[str, str], list[str], np.ndarray]:
    """A storage file parsed by its layout: the lines before ``endheader``, its key=value pairs,
    the labels and the rows."""
    lines = path.read_text().split("\n")
    end = lines.index("endheader")
    pairs = dict(line.split("=", 1) for line in lines[:end] if "=" in line)
    rows = np.array([[float(v) for v in line.split("\t")] for line in lines[end + 2:] if line])
    return lines[:end], pairs, lines[end + 1].split("\t"), rows


def _simulate(tmp_path, *extra: str) -> list[str]:
    return ["simulate", ARM, "--duration", "0.05", "--output-step", "0.01", "--input", "recoil.x=0:-2000,0.01:0",
            "--input", "shoulder.torque=8.829", *extra]


def test_sto_and_mot_have_opensims_header_and_the_csvs_values(tmp_path, capsys):
    assert main(_simulate(tmp_path, "-o", str(tmp_path / "run.csv"))) == 0
    assert main(_simulate(tmp_path, "--format", "sto", "-o", str(tmp_path / "run.sto"))) == 0
    table = _csv(tmp_path / "run.csv")
    values = np.array(table[1:], dtype=float)
    header, pairs, labels, rows = _storage(tmp_path / "run.sto")
    assert header == ["chapter_arm", "version=1", "nRows=6", f"nColumns={len(labels)}", "inDegrees=no"]
    assert rows.shape == (int(pairs["nRows"]), int(pairs["nColumns"])) == values.shape
    assert labels[:5] == ["time", "/jointset/shoulder/shoulder/value", "/jointset/elbow/elbow/value",
                          "/jointset/shoulder/shoulder/speed", "/jointset/elbow/elbow/speed"]
    assert labels[5:] == table[0][5:]
    np.testing.assert_array_equal(rows, values)
    header, pairs, labels, angles = _storage(tmp_path / "run.mot")
    assert pairs == {"version": "1", "nRows": "6", "nColumns": "3", "inDegrees": "yes"}
    assert labels == ["time", "shoulder", "elbow"]
    np.testing.assert_allclose(angles[:, 1:], values[:, 1:3] * 180 / math.pi, rtol=1e-11)
    assert angles[0, 1] == pytest.approx(90.0)  # the spec's initial shoulder angle, 90 deg


@pytest.mark.parametrize("extra, message", [
    (["--format", "sto", "-o", "run.csv"], "-o run.csv: --format sto writes NAME.sto (and NAME.mot); give -o NAME.sto"),
    (["-o", "run.sto"], "-o run.sto: a CSV file named .sto; add --format sto for OpenSim storage"),
    (["--format", "sto", "-o", "user.sto"], "-o user.mot: the file exists and was not written by nmsgen"),
])
def test_storage_options_are_checked_before_any_work(extra, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "user.mot").write_text("mine\n")
    monkeypatch.setattr("nmsgen.pipeline.build", lambda *a, **k: pytest.fail("built before checking the options"))
    assert main(_simulate(tmp_path, *extra)) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"nmsgen: error: {message}") and "\n" not in err
    assert (tmp_path / "user.mot").read_text() == "mine\n"


def test_an_unknown_format_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exited:
        main(_simulate(tmp_path, "--format", "mat", "-o", str(tmp_path / "x.mat")))
    assert exited.value.code == 2
    assert "argument --format: invalid choice: 'mat'" in capsys.readouterr().err


@pytest.mark.crosscheck
def test_opensim_reads_the_sto_and_the_mot(tmp_path, capsys):
    spec = str(bundled_spec("preflex_arm_tendons"))
    assert main(["simulate", spec, "--duration", "0.03", "--output-step", "0.01", "--format", "sto",
                 "--input", "recoil.x=0:-2000,0.01:0", "-o", str(tmp_path / "run.sto")]) == 0
    assert main(["simulate", spec, "--duration", "0.03", "--output-step", "0.01",
                 "--input", "recoil.x=0:-2000,0.01:0", "-o", str(tmp_path / "run.csv")]) == 0
    csv_rows = _csv(tmp_path / "run.csv")
    values = np.array(csv_rows[1:], dtype=float)
    files = [str(tmp_path / "run.sto"), str(tmp_path / "run.mot")]
    answer = run_in_opensim(READ_STORAGE, {"files": files})
    sto, mot = answer[files[0]], answer[files[1]]
    _, _, labels, rows = _storage(tmp_path / "run.sto")
    for seen in (sto["table"], sto["storage"]):
        np.testing.assert_allclose(seen["time"], values[:, 0], rtol=0, atol=1e-15)
    assert sto["table"]["labels"] == labels[1:]
    np.testing.assert_allclose(sto["table"]["values"], values[:, 1:], rtol=1e-15, atol=0)
    assert "/forceset/shoulder_flexor/fiber_length" in labels
    column = labels.index("/jointset/elbow/elbow/value")
    np.testing.assert_allclose(sto["storage"]["columns"]["/jointset/elbow/elbow/value"], values[:, column], rtol=1e-15)
    assert not sto["storage"]["in_degrees"] and mot["storage"]["in_degrees"]
    np.testing.assert_allclose(mot["table"]["values"], np.degrees(values[:, 1:3]), rtol=1e-11)
    assert mot["table"]["labels"] == ["shoulder", "elbow"]


@pytest.mark.parametrize("state, unit", [
    ("elbow.angle", "rad"), ("elbow.speed", "rad/s"), ("cart.position", "m"), ("cart.speed", "m/s"),
    ("m.fascicle_length", "m"), ("m.fascicle_velocity", "m/s"), ("m.activation", ""), ("m.f_int", "f0.5"),
    ("m.normalized_tendon_force", ""), ("m.something_new", "?"),
])
def test_state_units_by_quantity(state, unit):
    from nmsgen.units import coordinate_units, state_unit

    names = ("elbow.angle", "cart.position", "elbow.speed", "cart.speed")
    assert coordinate_units(names) == {"cart": "m"}
    assert state_unit(state, coordinate_units(names)) == unit


@pytest.mark.parametrize("name, unit", [("elbow.torque", "N m"), ("cart.force", "N"), ("recoil.x", "N"),
                                        ("m.excitation", ""), ("m.firing_rate", "f0.5"), ("m.path_velocity", "m/s")])
def test_input_units(name, unit):
    from nmsgen.units import input_unit

    assert input_unit(name, ("elbow", "cart")) == unit
