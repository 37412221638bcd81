"""Problem files through `nmsgen optimize`: a good one writes its files (and a solution is a guess
for the next run); hostile ones are refused with one line naming the file and the field."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from nmsgen.cli import main

ROTOR = Path(__file__).with_name("rotor.toml")

GOOD = f"""
model = "{ROTOR}"
duration = 1.0
[mesh]
intervals = 10
scheme = "hermite_simpson"
[initial]
"spin.angle" = 0.0
"spin.speed" = 0.0
[final]
"spin.angle" = 1.0
"spin.speed" = 0.0
[bounds]
"spin.torque" = [-5.0, 5.0]
[[goals]]
type = "effort"
"""


def run(tmp_path: Path, text: str, capsys, *extra: str) -> tuple[int, str, str]:
    problem = tmp_path / "problem.toml"
    problem.write_text(text, encoding="utf-8")
    code = main(["optimize", str(problem), "-o", str(tmp_path / "out"), *extra])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_solution_is_a_run_animate_reads(tmp_path, capsys):
    """solution.csv has nmsgen simulate's headers with units, so `nmsgen animate` draws it; its
    controls.csv names the torque's unit."""
    assert run(tmp_path, GOOD, capsys)[0] == 0
    assert (tmp_path / "out" / "controls.csv").read_text().splitlines()[0] == "time[s],spin.torque[N*m]"
    page = tmp_path / "run.html"
    assert main(["animate", str(ROTOR), str(tmp_path / "out" / "solution.csv"), "-o", str(page)]) == 0, \
        capsys.readouterr().err
    assert "wrote" in capsys.readouterr().out and page.read_text().count("<html") == 1


def test_a_problem_file_writes_its_solution_and_a_solution_is_a_guess(tmp_path, capsys):
    code, out, _ = run(tmp_path, GOOD, capsys)
    assert code == 0, out
    summary = json.loads((tmp_path / "out" / "solution.json").read_text())
    assert summary["objective"] == pytest.approx(12 * 0.5**2, rel=1e-7)  # 12 d² I² / T³
    assert summary["mesh"] == {"intervals": 10, "scheme": "hermite_simpson", "dynamics": "explicit", "nodes": 21}
    assert summary["forward_simulation_drift"]["largest"] < 1e-3
    header = (tmp_path / "out" / "solution.csv").read_text().splitlines()[0]
    assert header == "time[s],spin.angle[rad],spin.speed[rad/s],tip.x[m],tip.y[m]"  # the columns of nmsgen simulate
    again = GOOD.replace("[[goals]]", f'[guess]\nkind = "file"\nfile = "{tmp_path / "out"}"\n[[goals]]')
    code, _, _ = run(tmp_path, again, capsys, "--force")
    assert code == 0
    assert json.loads((tmp_path / "out" / "solution.json").read_text())["objective"] == pytest.approx(3.0, rel=1e-7)


def test_a_users_file_is_refused_before_any_work(tmp_path, capsys):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "solution.csv").write_text("mine\n")
    code, out, err = run(tmp_path, GOOD, capsys)
    assert code == 2 and "solution.csv: the file exists and was not written by nmsgen" in err
    assert out == ""  # refused before solving
    assert (tmp_path / "out" / "solution.csv").read_text() == "mine\n"


def test_tracking_a_simulate_csv(tmp_path, capsys):
    """Tracking the closed-form rest-to-rest angle θ = 3s² − 2s³ with a tiny effort weight: the
    optimum follows it."""
    rows = ["time,spin.angle,spin.speed,tip.x,tip.y"]
    for k in range(101):
        s = k / 100
        rows.append(f"{s},{3 * s**2 - 2 * s**3},{6 * s - 6 * s**2},0,0")
    (tmp_path / "reference.csv").write_text("\n".join(rows) + "\n")
    text = GOOD.replace('[[goals]]\ntype = "effort"', '[[goals]]\ntype = "tracking"\nfile = "reference.csv"\n'
                        'weight = 1e4\n[[goals]]\ntype = "effort"\nweight = 1e-6')
    code, out, err = run(tmp_path, text, capsys)
    assert code == 0, err
    lines = (tmp_path / "out" / "solution.csv").read_text().splitlines()[1:]
    for line in lines:
        t, angle = (float(v) for v in line.split(",")[:2])
        assert angle == pytest.approx(3 * t**2 - 2 * t**3, abs=1e-4)


def test_tracking_the_csv_nmsgen_simulate_writes(tmp_path, capsys):
    """The reference is a run of `nmsgen simulate` (headers with units, time[s], spin.angle[rad]):
    a constant torque of 1 N m on I = 0.5 kg m² gives θ = t², which the optimum follows."""
    reference = tmp_path / "run.csv"
    assert main(["simulate", str(ROTOR), "--duration", "1", "--output-step", "0.01", "--input", "spin.torque=1",
                 "-o", str(reference)]) == 0
    assert reference.read_text().startswith("time[s],spin.angle[rad],spin.speed[rad/s],")
    text = (f'model = "{ROTOR}"\nduration = 1.0\n[mesh]\nintervals = 10\n[initial]\n"spin.angle" = 0.0\n'
            '"spin.speed" = 0.0\n[bounds]\n"spin.torque" = [-5.0, 5.0]\n[[goals]]\ntype = "tracking"\n'
            'file = "run.csv"\nweight = 1e4\n[[goals]]\ntype = "effort"\nweight = 1e-6\n')
    code, _, err = run(tmp_path, text, capsys)
    assert code == 0, err
    for line in (tmp_path / "out" / "solution.csv").read_text().splitlines()[1:]:
        t, angle = (float(v) for v in line.split(",")[:2])
        assert angle == pytest.approx(t**2, abs=1e-4)


def test_a_control_listed_twice_is_refused(tmp_path, capsys):
    """Listed twice, one input became two independent controls that the dynamics summed: a wrong optimum."""
    text = GOOD.replace(f'model = "{ROTOR}"', f'model = "{ROTOR}"\ncontrols = ["spin.torque", "spin.torque"]')
    code, _, err = run(tmp_path, text, capsys)
    assert code == 2 and err.count("\n") == 1
    assert "controls[1]: 'spin.torque' is listed twice" in err
    assert not (tmp_path / "out").exists()


HOSTILE = {
    "unknown coordinate": (GOOD.replace('"spin.angle" = 1.0', '"spinn.angle" = 1.0'),
                           "final.spinn.angle: the model has no state or point coordinate 'spinn.angle' "
                           "(did you mean 'spin.angle'?)"),
    "negative duration": (GOOD.replace("duration = 1.0", "duration = -1.0"),
                          "duration: must be a positive number of seconds, got -1"),
    "reversed bounds": (GOOD.replace("[-5.0, 5.0]", "[5.0, -5.0]"),
                        "bounds.spin.torque: minimum (5) must not exceed maximum (-5)"),
    "missing spec": (GOOD.replace(str(ROTOR), "no_such_spec.toml"), "model: the spec "),
    "no model": (GOOD.replace(f'model = "{ROTOR}"', ""), "model: missing"),
    "unknown key": (GOOD.replace("intervals = 10", "intervalls = 10"),
                    "mesh.intervalls: unknown key (did you mean 'intervals'?)"),
    "unknown scheme": (GOOD.replace('"hermite_simpson"', '"simpson"'), "mesh.scheme: unknown scheme 'simpson'"),
    "free duration reversed": (GOOD.replace("duration = 1.0", "[duration]\nmin = 2.0\nmax = 1.0").replace(
        "[mesh]", "[mesh]", 1), "duration: min (2) must be less than max (1)"),
    "not TOML": (GOOD + "\n[[[", "not valid TOML"),
    "string number": (GOOD.replace("duration = 1.0", 'duration = "1.0"'), "duration: must be a number"),
    "unknown goal": (GOOD.replace('type = "effort"', 'type = "efort"'),
                     "goals[0].type: unknown goal 'efort' (did you mean 'effort'?)"),
    "unknown control": (GOOD.replace("[[goals]]", 'controls = ["spin.force"]\n[[goals]]', 1).replace(
        f'model = "{ROTOR}"', f'controls = ["spin.force"]\nmodel = "{ROTOR}"').replace(
        '[[goals]]\ntype = "effort"', '[[goals]]\ntype = "effort"'), "the model has no input 'spin.force'"),
}


def _hostile(name: str) -> str:
    text, _ = HOSTILE[name]
    if name == "unknown control":  # a top-level key must come before the first table
        text = GOOD.replace(f'model = "{ROTOR}"', f'model = "{ROTOR}"\ncontrols = ["spin.force"]').replace(
            '"spin.torque" = [-5.0, 5.0]', "")
    if name == "free duration reversed":  # a table must come after the top-level keys
        text = GOOD.replace("duration = 1.0\n", "") + "[duration]\nmin = 2.0\nmax = 1.0\n"
    return text


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_problem_is_one_clear_line(tmp_path, capsys, name):
    code, out, err = run(tmp_path, _hostile(name), capsys)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(f"nmsgen: error: {tmp_path / 'problem.toml'}: "), err
    assert HOSTILE[name][1] in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("csv_text, message", [
    ("t,spin.angle\n0,0\n1,1\n", "the first column must be 'time'"),
    ("time[s],spin.angle[deg]\n0,0\n1,1\n", "column 'spin.angle\\[deg\\]' is in degrees; give SI units"),
    ("time,spin.angle\n0,0\n1\n", "line 3 has 1 values, the header 2"),
    ("time,spin.angle\n0,0\n0,1\n", "needs at least two rows with increasing times"),
    ("time,spin.angle\n0,zero\n1,1\n", "line 2 is not all numbers"),
    ("time,elbow.angle\n0,0\n1,1\n", "has no '<coordinate>.angle' column|the model has no state 'elbow.angle'"),
])
def test_tracking_csv_with_wrong_columns_is_one_clear_line(tmp_path, capsys, csv_text, message):
    import re

    (tmp_path / "reference.csv").write_text(csv_text)
    text = GOOD.replace('type = "effort"', 'type = "tracking"\nfile = "reference.csv"')
    code, _, err = run(tmp_path, text, capsys)
    assert code == 2 and err.count("\n") == 1
    assert "goals[0]" in err and re.search(message, err), err
