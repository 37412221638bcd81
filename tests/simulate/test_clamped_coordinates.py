"""``clamped`` coordinates mean what OpenSim means (Coordinate.cpp: a clamped default value must
lie in the range, ``setValue`` and the AssemblySolver keep it there; forward dynamics does not):
``simulate`` refuses an initial state outside a clamped range instead of clamping it, and a run
is not clamped (the pendulum below swings through the range's edge as energy conservation says)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen
from nmsgen.cli import main
from nmsgen.codegen import generate_module
from nmsgen.errors import ModelError, NmsgenError

SPEC = """
[model]
name = "clamped"
[[segments]]
name = "ground"
length = 0.1
fixed = true
[[segments]]
name = "rod"
length = 0.5
mass = 1.0
width = 0.0
[[joints]]
name = "pivot"
parent = "ground"
child = "rod"
location = [0.0, 0.0]
initial_angle_deg = -80
range_deg = [-90, 0]
{clamped}
"""


def built(clamped: bool = True):
    return nmsgen.build(nmsgen.parse_spec(SPEC.format(clamped=f"clamped = {str(clamped).lower()}"), "clamped.toml"))


def test_the_generated_module_lists_clamped_coordinates_only_when_there_are_some():
    spec = nmsgen.parse_spec(SPEC.format(clamped="clamped = true"), "clamped.toml")
    assert "\nCLAMPED = ('pivot',)" in generate_module(nmsgen.derive(spec))
    assert "CLAMPED" not in generate_module(nmsgen.derive(nmsgen.parse_spec(SPEC.format(clamped=""), "c.toml")))
    assert built().clamped == ("pivot",) and built(False).clamped == ()


@pytest.mark.parametrize("angle", [-1.6, 0.01])
def test_a_start_outside_a_clamped_range_is_refused_not_clamped(angle):
    compiled = built()
    with pytest.raises(ModelError, match=rf"initial state: pivot = {angle:g} rad lies outside its clamped range "
                                         r"\[-1.5708, 0\] rad; nmsgen does not clamp it"):
        nmsgen.simulate(compiled, 0.01, 0.01, x0=[angle, 0.0])
    # Without the flag the same start runs (the range is the range of motion, reported after the run).
    assert built(False) and nmsgen.simulate(built(False), 0.01, 0.01, x0=[angle, 0.0]).states[0, 0] == angle


def test_within_opensims_tolerance_is_inside():
    nmsgen.simulate(built(), 0.01, 0.01, x0=[1e-9, 0.0])


def test_a_run_is_not_clamped():
    """From rest at −80° the rod (a uniform bar: I = m L²/3 about the pivot) swings down through
    the range's −90° edge to −100°, with the speeds energy conservation gives."""
    compiled = built()
    run = nmsgen.simulate(compiled, 0.6, 0.002, rtol=1e-10, atol=1e-10)
    assert run.states[:, 0].min() == pytest.approx(math.radians(-100), abs=1e-4)
    # Energy: ½ (m L²/3) ω² = m g (L/2) (sin(−80°) − sin θ) at every output time, past the edge too.
    angle, speed = run.states[:, 0], run.states[:, 1]
    g = compiled.parameter_defaults[compiled.parameters.index("gravity")]
    expected = 3 * g / 0.5 * (math.sin(math.radians(-80)) - np.sin(angle))
    assert np.abs(speed**2 - expected).max() <= 1e-6 * expected.max()


def test_the_command_refuses_a_clamped_start_in_one_line(tmp_path, capsys):
    spec = tmp_path / "clamped.toml"
    spec.write_text(SPEC.format(clamped="clamped = true"))
    code = main(["simulate", str(spec), "--duration", "0.01", "--output-step", "0.01", "--set", "pivot.angle=0.5",
                 "-o", str(tmp_path / "run.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "pivot = 0.5 rad lies outside its clamped range" in err, err
    assert issubclass(ModelError, NmsgenError)


def test_a_run_leaving_a_clamped_range_says_nothing_clamps_it():
    from nmsgen.simulate import trajectory_warnings

    run = nmsgen.simulate(built(), 0.6, 0.01)
    [line] = [w for w in trajectory_warnings(run) if w.startswith("pivot")]
    assert "leaves its range of motion" in line and "clamped, but nothing clamps it during a run" in line
