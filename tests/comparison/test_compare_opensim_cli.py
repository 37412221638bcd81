"""``nmsgen compare-opensim`` without OpenSim: a fake "OpenSim Python" answers the JSON request.

The fake peer is a pendulum's own physics (closed-form accelerations, its own RK4 integration of
(I + m c²) θ̈ = −m g c cos θ), so the passing report is checked against values nmsgen never
computed; perturbed, crashing, hanging and mis-versioned fakes check the verdicts, exit codes
and the one-line errors naming the option. OpenSim itself: tests/crosscheck/test_compare_opensim.py.
"""
from __future__ import annotations

import ast
import re
import sys
from importlib import resources
from pathlib import Path

import pytest
from markdown_it import MarkdownIt

from nmsgen.cli import main

PENDULUM = """
[model]
name = "pendulum"
gravity = 9.81

[[segments]]
name = "base"
fixed = true
length = 0.1

[[segments]]
name = "rod"
length = 0.5
mass = 2.0
inertia = 0.04

[[joints]]
name = "swing"
parent = "base"
child = "rod"
initial_angle_deg = -60.0
range = [-2.5, 0.5]
"""

#: A muscle straight from the base's (0, 0.05) to the rod's (0.3, 0) (pivot at (0.1, 0)): a path only.
LEVER = """
[[muscles]]
name = "lever"
max_isometric_force = 100.0
optimal_fascicle_length = 0.3
max_fascicle_length = 0.45
tendon = "none"
activation = 0.0
path = [ { segment = "base", position = [0.0, 0.05] }, { segment = "rod", position = [0.3, 0.0] } ]
"""

#: The fake peer: answers a pendulum's accelerations and simulation, and its muscle's closed-form
#: path length L(θ) and moment arm −dL/dθ; MODE changes what it does.
FAKE = '''#!{python}
import json, math, sys, time
MODE = {mode!r}
M, C, I, G = 2.0, 0.25, 0.04, 9.81
def acceleration(q):
    return -M * G * C * math.cos(q) / (I + M * C * C)
def lever(q, wrapped):
    dx, dy = 0.1 + 0.3 * math.cos(q), 0.3 * math.sin(q) - 0.05
    length = math.hypot(dx, dy)
    arm = -(dx * -0.3 * math.sin(q) + dy * 0.3 * math.cos(q)) / length
    return {{"lever": {{"length": length + (1e-7 if MODE == "path-off" else 0.0), "moment_arms": {{"swing": arm}},
                       "wrapped": wrapped}}}}
if MODE == "crash":
    sys.exit("Traceback (most recent call last):\\nRuntimeError: SimTK Exception thrown: boom")
if MODE == "no-opensim":
    raise ModuleNotFoundError("No module named 'opensim'")
if MODE == "hang":
    time.sleep(60)
request = json.load(open(sys.argv[2]))
if MODE == "garbage":
    open(sys.argv[3], "w").write("not json")
    sys.exit(0)
if MODE == "old":
    json.dump({{"opensim_version": "3.3-2017"}}, open(sys.argv[3], "w"))
    sys.exit(0)
missing = [n for n in request["coordinates"] if n != "swing"]
if missing:
    json.dump({{"opensim_version": "4.6-fake", "missing_coordinates": missing}}, open(sys.argv[3], "w"))
    sys.exit(0)
offset = 1e-6 if MODE == "off" else 0.0
states = request["states"]
run = request["simulation"]
q, u, t, h, times, values = run["q"]["swing"], run["u"]["swing"], 0.0, 1e-4, [], []
for k in range(1, int(round(run["duration"] / run["step"])) + 1):
    while t < k * run["step"] - 1e-12:
        f = lambda q, u: (u, acceleration(q))
        k1 = f(q, u); k2 = f(q + h / 2 * k1[0], u + h / 2 * k1[1])
        k3 = f(q + h / 2 * k2[0], u + h / 2 * k2[1]); k4 = f(q + h * k3[0], u + h * k3[1])
        q, u, t = (q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                   u + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]), t + h)
    times.append(k * run["step"]); values.append({{"swing": q}})
answer = {{"opensim_version": "4.6-fake", "missing_coordinates": [],
          "accelerations": [{{"swing": acceleration(s["q"]["swing"]) + offset}} for s in states],
          "paths": [lever(s["q"]["swing"], MODE == "path-off" and k == 0) for k, s in enumerate(states)],
          "muscle_forces": [{{}} for s in states],
          "simulation": {{"forces": "none", "reason": "the model has no forces", "times": times, "values": values}}}}
json.dump(answer, open(sys.argv[3], "w"))
'''


def fake_python(directory: Path, mode: str = "ok") -> str:
    path = directory / f"fake-opensim-{mode}"
    path.write_text(FAKE.format(python=sys.executable, mode=mode))
    path.chmod(0o755)
    return str(path)


@pytest.fixture
def pendulum(tmp_path):
    spec = tmp_path / "pendulum.toml"
    spec.write_text(PENDULUM)
    model = tmp_path / "pendulum.osim"
    model.write_text("<OpenSimDocument/>")   # read by the peer only (with --spec)
    return spec, model


def compare(pendulum, python: str, *options: str) -> int:
    spec, model = pendulum
    return main(["compare-opensim", str(model), "--spec", str(spec), "--opensim-python", python,
                 "--states", "3", "--duration", "0.2", *options])


def test_a_matching_peer_passes_and_the_report_has_a_table_per_quantity(pendulum, tmp_path, capsys):
    report = tmp_path / "report.md"
    assert compare(pendulum, fake_python(tmp_path), "-o", str(report)) == 0
    out = capsys.readouterr().out
    assert "all comparisons pass" in out and f"wrote {report}" in out
    text = report.read_text()
    tokens = MarkdownIt("commonmark").enable("table").parse(text)
    headings = [tokens[k + 1].content for k, t in enumerate(tokens) if t.type == "heading_open" and t.tag == "h2"]
    assert headings == ["Skeleton accelerations, all forces removed (pass)", "Path lengths (pass)",
                        "Moment arms (pass)", "De Groote fiber force (pass)", "De Groote tendon force (pass)",
                        "Forward simulation, 0.2 s (pass)", "Notes"]
    rows = [line.split("|") for line in text.splitlines() if line.startswith("| swing |")]
    acceleration, simulation = (float(r[2]) for r in rows)
    assert acceleration <= 1e-12        # closed form against nmsgen's derived equations
    assert simulation <= 1e-8           # the fake's RK4 (h = 1e-4 s) against CVODES
    assert "nothing to compare" in text or "No muscle" in text


def report_rows(text: str, title: str) -> list[list[str]]:
    section = text.split(f"## {title}")[1].split("## ")[0]
    return [[cell.strip() for cell in line.split("|")[1:-1]] for line in section.splitlines()
            if line.startswith("| ") and not line.startswith("| |")]


def test_path_lengths_and_moment_arms_against_the_closed_form(pendulum, tmp_path, capsys):
    spec, _ = pendulum
    spec.write_text(PENDULUM + LEVER)
    assert compare(pendulum, fake_python(tmp_path)) == 0
    text = capsys.readouterr().out
    for title in ("Path lengths (pass)", "Moment arms (pass)"):
        ((item, largest, where, tolerance, verdict),) = report_rows(text, title)
        assert (item, tolerance, verdict) == ("lever", "1e-09", "pass") and float(largest) <= 1e-14
    assert "of the skeleton, all forces removed (the model has no forces)" in text


@pytest.mark.parametrize(("states", "verdict", "where"), [("1", "pass", "state 1 (wrap active)"),
                                                          ("3", "FAIL", "state 2")])
def test_a_wrap_active_in_opensim_loosens_the_path_tolerance(pendulum, tmp_path, capsys, states, verdict, where):
    """The fake's lengths are 1e-7 m off, and its wrap is active at state 1 only: 1e-7 ≤ 1e-6 m
    there, > 1e-9 m elsewhere (state 2 is the first such; ties keep the first)."""
    spec, _ = pendulum
    spec.write_text(PENDULUM + LEVER)
    assert compare(pendulum, fake_python(tmp_path, "path-off"), "--states", states) == (0 if verdict == "pass" else 1)
    ((item, largest, found, tolerance, found_verdict),) = report_rows(capsys.readouterr().out, "Path lengths")
    assert (found, found_verdict) == (where, verdict)
    assert float(largest) == pytest.approx(1e-7, rel=1e-6)
    assert tolerance == ("1e-06" if verdict == "pass" else "1e-09")


def test_a_muscle_only_opensim_has_is_listed(pendulum, tmp_path, capsys):
    assert compare(pendulum, fake_python(tmp_path)) == 0
    out = capsys.readouterr().out
    assert "- muscles of the OpenSim model not in the spec (not compared): lever" in out
    assert "No muscle of the spec is in the OpenSim model." in out


@pytest.mark.parametrize("states", ["1", "4"])
def test_a_difference_beyond_the_tolerance_fails_with_exit_code_1(pendulum, tmp_path, capsys, states):
    """The fake adds 1e-6 rad/s² to every acceleration: relative 1e-6/max(|u̇|, 1) > 1e-9, with
    |u̇| ≤ m g c / (I + m c²) = 29.7 rad/s²."""
    assert compare(pendulum, fake_python(tmp_path, "off"), "--states", states) == 1
    out = capsys.readouterr().out
    assert "**a comparison fails**" in out
    row = next(line for line in out.splitlines() if line.startswith("| swing |"))
    assert 1e-6 / 29.8 <= float(row.split("|")[2]) <= 1e-6
    assert "FAIL" in row


def test_the_simulation_starts_where_set_puts_it(pendulum, tmp_path, capsys):
    """The fake integrates from the state it is sent; nmsgen from the same --set state."""
    assert compare(pendulum, fake_python(tmp_path), "--set", "swing.angle=-1.2", "--set", "swing.speed=0.5") == 0
    out = capsys.readouterr().out
    assert "From the given (--set) initial state, of the skeleton, all forces removed (the model has no forces)." in out


@pytest.mark.parametrize(("assignment", "message"), [
    ("swing.angle=x", "--set swing.angle: 'x' is not a finite number"),
    ("swing.angle", "--set swing.angle: expected COORDINATE.angle=VALUE"),
    ("swing.position=0.1", "--set swing.position: not an initial coordinate value or speed of 'pendulum'"),
    ("rod.mass=3", "--set rod.mass: not an initial coordinate value or speed"),
    ("swing.speed=inf", "--set swing.speed: 'inf' is not a finite number"),
])
def test_a_bad_set_is_one_error(pendulum, tmp_path, capsys, assignment, message):
    assert compare(pendulum, fake_python(tmp_path), "--set", assignment) == 2
    assert message in capsys.readouterr().err


def test_a_name_set_twice_is_refused(pendulum, tmp_path, capsys):
    assert compare(pendulum, fake_python(tmp_path), "--set", "swing.angle=0", "--set", "swing.angle=1") == 2
    assert "--set swing.angle: given twice" in capsys.readouterr().err


def test_the_option_names_the_peer_from_the_environment(pendulum, tmp_path, monkeypatch, capsys):
    spec, model = pendulum
    monkeypatch.setenv("NMSGEN_OPENSIM_PYTHON", fake_python(tmp_path))
    assert main(["compare-opensim", str(model), "--spec", str(spec), "--states", "2", "--duration", "0.1"]) == 0
    monkeypatch.setenv("NMSGEN_OPENSIM_PYTHON", fake_python(tmp_path, "crash"))
    assert main(["compare-opensim", str(model), "--spec", str(spec), "--states", "2"]) == 2
    error = capsys.readouterr().err
    assert "NMSGEN_OPENSIM_PYTHON=" in error and "--opensim-python" in error


@pytest.mark.parametrize(("mode", "message"), [
    ("crash", "OpenSim failed on .*pendulum.osim \\(exit 1\\): RuntimeError: SimTK Exception thrown: boom"),
    ("no-opensim", "cannot import opensim"),
    ("garbage", "its answer is not the JSON nmsgen asked for"),
    ("old", "OpenSim 3.3-2017; nmsgen compares with OpenSim 4.x"),
    ("hang", "OpenSim did not answer within 1 s \\(--timeout\\)"),
])
def test_a_broken_peer_is_one_error_naming_the_option(pendulum, tmp_path, capsys, mode, message):
    python = fake_python(tmp_path, mode)
    assert compare(pendulum, python, "--timeout", "1", "-o", str(tmp_path / "r.md")) == 2
    error = capsys.readouterr().err
    assert len(error.strip().splitlines()) == 1
    assert error.startswith(f"nmsgen: error: --opensim-python {python}: ")
    assert re.search(message, error), error
    assert not (tmp_path / "r.md").exists()


def test_nmsgens_own_python_has_no_opensim(pendulum, capsys):
    """The real shipped script, run by an interpreter without opensim."""
    assert compare(pendulum, sys.executable) == 2
    assert "cannot import opensim (ModuleNotFoundError: No module named 'opensim')" in capsys.readouterr().err


def test_a_missing_or_unusable_interpreter_is_refused(pendulum, tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("NMSGEN_OPENSIM_PYTHON", raising=False)
    spec, model = pendulum
    assert main(["compare-opensim", str(model), "--spec", str(spec)]) == 2
    assert "--opensim-python: not given and NMSGEN_OPENSIM_PYTHON is not set" in capsys.readouterr().err
    plain = tmp_path / "not-executable"
    plain.write_text("#!/bin/sh\n")
    for path in (plain, tmp_path / "absent", tmp_path):
        assert compare(pendulum, str(path)) == 2
        assert f"--opensim-python {path}: not an executable file" in capsys.readouterr().err


@pytest.mark.parametrize(("option", "value", "message"), [
    ("--states", "0", "--states 0: must be between 1 and 1000"),
    ("--states", "1001", "--states 1001: must be between"),
    ("--duration", "0", "--duration 0: must be a number in (0, 100] s"),
    ("--duration", "nan", "--duration nan: must be"),
    ("--duration", "1e9", "--duration 1e+09: must be"),
    ("--seed", "-1", "--seed -1: must be ≥ 0"),
    ("--timeout", "inf", "--timeout inf: must be a finite positive number"),
])
def test_bad_options_are_refused_before_any_work(pendulum, tmp_path, capsys, option, value, message):
    assert compare(pendulum, fake_python(tmp_path, "crash"), option, value) == 2
    assert message in capsys.readouterr().err


def test_the_report_is_not_written_over_a_users_file_without_force(pendulum, tmp_path, capsys):
    report = tmp_path / "report.md"
    report.write_text("my notes\n")
    python = fake_python(tmp_path)
    assert compare(pendulum, python, "-o", str(report)) == 2
    assert "-o" in capsys.readouterr().err and report.read_text() == "my notes\n"
    assert compare(pendulum, python, "-o", str(report), "--force") == 0
    assert report.read_text().startswith("# nmsgen compared with OpenSim")
    assert compare(pendulum, python, "-o", str(report)) == 0      # nmsgen's own, unedited: replaced


def test_a_missing_model_file_is_one_error(tmp_path, capsys):
    assert main(["compare-opensim", str(tmp_path / "none.osim"), "--opensim-python", fake_python(tmp_path)]) == 2
    error = capsys.readouterr().err
    assert "none.osim" in error and "cannot read the file" in error


def test_a_coordinate_opensim_does_not_have_is_one_error(tmp_path, capsys):
    spec = tmp_path / "renamed.toml"
    spec.write_text(PENDULUM.replace('name = "swing"', 'name = "hinge"'))
    model = tmp_path / "m.osim"
    model.write_text("<OpenSimDocument/>")
    assert main(["compare-opensim", str(model), "--spec", str(spec), "--opensim-python", fake_python(tmp_path),
                 "--states", "1"]) == 2
    assert "OpenSim's model has no coordinate hinge" in capsys.readouterr().err


def test_the_opensim_side_is_shipped_and_imports_only_opensim_and_the_standard_library():
    script = resources.files("nmsgen.comparison").joinpath("opensim_scripts", "opensim_side.py")
    tree = ast.parse(script.read_text(encoding="utf-8"))
    imported = {alias.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import)
                for alias in node.names}
    imported |= {node.module.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert imported - set(sys.stdlib_module_names) == {"opensim"}
    assert not (Path(str(script)).parent / "__init__.py").exists()   # data, not a package nmsgen could import
