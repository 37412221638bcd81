"""Musculotendon assembly: property sets, fiber populations, activation dynamics, geometry, errors."""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen
from nmsgen.errors import ModelError
from nmsgen.muscle.parameter_sets import FIBER_SETS

BASE = """
[model]
name = "unit"
gravity = 0.0

[[segments]]
name = "bench"
fixed = true
length = 0.1

[[segments]]
name = "lever"
length = 0.3
mass = 1.0
width = 0.02

[[joints]]
name = "pivot"
parent = "bench"
child = "lever"
initial_angle_deg = 20

[[muscles]]
name = "m"
origin = "bench"
insertion = "lever"
max_isometric_force = 100.0
optimal_fascicle_length = 0.05
max_fascicle_length = 0.065
initial_fascicle_length = 0.9
moment_arms = { pivot = 0.01 }
"""


def build(extra: str, base: str = BASE):
    return nmsgen.build(nmsgen.parse_spec(base + extra, "unit.toml"))


def state_at(model, angle, speed=0.0):
    x = np.array(model.initial_state)
    x[0], x[1] = angle, speed
    return x


def test_property_set_I_is_a_constant_force():
    model = build('properties = "I"\nactivation = 0.5\n')
    fl = math.exp(-abs((0.9 ** 2.3 - 1) / 1.26) ** 1.62)   # frozen at the initial 0.9 L0
    for angle in (0.1, 0.35, 0.6):
        for speed in (-2.0, 0.0, 3.0):
            assert model.muscle("m", state_at(model, angle, speed))["force"] == pytest.approx(0.5 * 100.0 * fl, rel=1e-12)


def test_property_set_II_ignores_velocity_and_III_does_not():
    two = build('properties = "II"\nactivation = 0.5\n')
    three = build('properties = "III"\nactivation = 0.5\n')
    x_still, x_moving = state_at(two, 0.35), state_at(two, 0.35, 2.0)
    assert two.muscle("m", x_still)["force"] == two.muscle("m", x_moving)["force"]
    # A moving joint changes the fascicle velocity, and so the force, only where FV is on.
    assert three.muscle("m", x_still)["force"] != three.muscle("m", x_moving)["force"]
    assert three.muscle("m", x_moving)["fascicle_velocity"] == pytest.approx(-0.01 * 2.0)


def test_fv_only_set_freezes_force_length_but_keeps_velocity():
    model = build('properties = "FV-only"\nactivation = 0.5\n')
    short, long = model.muscle("m", state_at(model, 0.6)), model.muscle("m", state_at(model, 0.1))
    assert short["force_length"] == long["force_length"]
    assert model.muscle("m", state_at(model, 0.35, 2.0))["force_velocity"] < 1.0


def test_two_fiber_populations_add_by_pcsa_fraction():
    fibers = """
[[muscles.fibers]]
name = "slow"
parameter_set = "feline_slow"
fraction = 0.6
activation = 0.4

[[muscles.fibers]]
name = "fast"
parameter_set = "feline_fast"
fraction = 0.4
activation = 0.9
"""
    model = build('properties = "III"\n' + fibers)
    x = state_at(model, 0.35, 1.0)  # the joint turns towards the flexor: the fascicle shortens
    out = model.muscle("m", x)
    assert out["fascicle_velocity"] < 0
    L = out["fascicle_length"] / 0.05
    V = out["fascicle_velocity"] / 0.05
    expected = 0.0
    for name, fraction, activation in (("feline_slow", 0.6, 0.4), ("feline_fast", 0.4, 0.9)):
        p = FIBER_SETS[name]
        fl = math.exp(-abs((L ** p["beta"] - 1) / p["omega"]) ** p["rho"])
        fv = (p["Vmax"] - V) / (p["Vmax"] + (p["cV0"] + p["cV1"] * L) * V)
        compression = min(p["c2"] * (math.exp(p["k2"] * (L - p["Lr2"])) - 1), 0)
        expected += fraction * activation * (fl * fv + compression)
        assert out[f"force_length.{'slow' if 'slow' in name else 'fast'}"] == pytest.approx(fl, rel=1e-12)
    p = FIBER_SETS["feline_slow"]
    stretch = p["c1"] * p["k1"] * math.log(math.exp((L / 1.3 - p["Lr1"]) / p["k1"]) + 1) + p["eta"] * V
    assert out["force"] == pytest.approx(100.0 * max(expected + stretch, 0), rel=1e-12)


def test_first_order_activation_rises_and_falls_exponentially():
    model = build('properties = "III"\nactivation = { type = "first_order", rise_time = 0.02, fall_time = 0.08 }\n')
    schedule = {"m.excitation": [(0.0, 0.8), (0.1, 0.0)]}
    trajectory = nmsgen.simulate(model, 0.2, 0.01, inputs=schedule, rtol=1e-12, atol=1e-12)
    index = model.state_names.index("m.activation")
    for t, a in zip(trajectory.time, trajectory.states[:, index]):
        if t <= 0.1:
            expected = 0.8 * (1 - math.exp(-t / 0.02))
        else:
            expected = 0.8 * (1 - math.exp(-0.1 / 0.02)) * math.exp(-(t - 0.1) / 0.08)
        assert a == pytest.approx(expected, abs=1e-8)


def test_virtual_muscle_activation_reaches_its_steady_state():
    isometric = BASE.split("[[segments]]\nname = \"lever\"")[0] + """
[[muscles]]
name = "m"
prescribed = true
max_isometric_force = 100.0
optimal_fascicle_length = 0.05
max_fascicle_length = 0.065
initial_fascicle_length = 1.0
properties = "III"
parameter_set = "human_slow"
activation = { type = "virtual_muscle" }
"""
    model = nmsgen.build(nmsgen.parse_spec(isometric, "isometric.toml"))
    firing = 0.8  # in units of f0.5
    trajectory = nmsgen.simulate(model, 3.0, 0.5, inputs={"m.firing_rate": firing}, rtol=1e-10, atol=1e-12)
    final = trajectory.states[-1]
    names = model.state_names
    assert final[names.index("m.f_eff")] == pytest.approx(firing, rel=1e-4)
    assert final[names.index("m.L_eff")] == pytest.approx(1.0, abs=1e-3)  # the fascicle stays at L0
    assert final[names.index("m.Y")] == pytest.approx(1.0, abs=1e-6)       # no movement: no yield
    p = FIBER_SETS["human_slow"]
    expected = 1 - math.exp(-(firing / (p["af"] * p["nf0"])) ** p["nf0"])  # n_f = nf0 at L_eff = 1
    assert model.muscle("m", final, model.input_vector({"m.firing_rate": firing}))["activation"] == pytest.approx(
        expected, rel=1e-3)


def test_virtual_muscle_activation_needs_rise_and_fall_constants():
    with pytest.raises(ModelError, match="Virtual Muscle activation needs Tf1"):
        build('activation = { type = "virtual_muscle" }\n')


def test_polynomial_moment_arm_and_its_path_length():
    model = build('activation = 0.2\n', BASE.replace("moment_arms = { pivot = 0.01 }",
                                                   "moment_arm_polynomials = { pivot = [0.01, 0.004, -0.002] }"))
    for angle in (0.0, 0.3, 0.9):
        out = model.muscle("m", state_at(model, angle))
        assert out["moment_arm.pivot"] == pytest.approx(0.01 + 0.004 * angle - 0.002 * angle**2, rel=1e-12)
    q0 = math.radians(20)

    def antiderivative(q):
        return 0.01 * q + 0.002 * q**2 - 0.002 * q**3 / 3

    out = model.muscle("m", state_at(model, 0.9))
    assert out["path_length"] == pytest.approx(0.9 * 0.05 - (antiderivative(0.9) - antiderivative(q0)), rel=1e-12)


def test_compliant_tendon_without_equilibrium_is_a_clear_error():
    with pytest.raises(ModelError, match=r"muscles\[0\] \(m\): no fascicle force"):
        build('properties = "IV"\ntendon_length = 0.1\njunction_mass = 0.01\nactivation = 0.0\n'
              'passive = false\n')


def test_tendon_equilibrium_that_does_not_exist_names_the_muscle():
    model = build('properties = "IV"\ntendon_length = 0.1\njunction_mass = 0.01\nactivation = 0.3\npassive = false\n')
    x = model.tendon_equilibrium(model.initial_state)
    assert model.muscle("m", x)["force"] > 0
    # Turn the joint until the whole path (0.09 m) is shorter than the tendon's 0.1 m: the
    # tendon's force can only balance the fascicle's at a negative fascicle length.
    short = np.array(model.initial_state)
    short[0] += (model.muscle("m", x)["path_length"] - 0.09) / 0.01
    assert model.muscle("m", short)["path_length"] == pytest.approx(0.09)
    with pytest.raises(ModelError, match="no tendon equilibrium found for m.fascicle_length"):
        model.tendon_equilibrium(short)


def test_virtual_muscle_fast_fibers_sag():
    isometric = BASE.split("[[segments]]\nname = \"lever\"")[0] + """
[[muscles]]
name = "m"
prescribed = true
max_isometric_force = 100.0
optimal_fascicle_length = 0.05
max_fascicle_length = 0.065
initial_fascicle_length = 1.0
properties = "III"
parameter_set = "human_fast"
activation = { type = "virtual_muscle" }
"""
    model = nmsgen.build(nmsgen.parse_spec(isometric, "fast.toml"))
    names = model.state_names
    assert "m.S" in names and "m.Y" not in names          # fast fibers sag, they do not yield
    trajectory = nmsgen.simulate(model, 1.5, 0.5, inputs={"m.firing_rate": 1.5}, rtol=1e-10, atol=1e-12)
    p = FIBER_SETS["human_fast"]
    sag = trajectory.states[:, names.index("m.S")]
    assert sag[-1] == pytest.approx(p["aS2"], rel=1e-4)   # f_eff > 0.1: S relaxes to aS2 (time constant TS)
    effective = trajectory.states[-1, names.index("m.f_eff")]
    expected = 1 - math.exp(-(p["aS2"] * effective / (p["af"] * p["nf0"])) ** p["nf0"])
    out = model.muscle("m", trajectory.states[-1], model.input_vector({"m.firing_rate": 1.5}))
    assert out["activation"] == pytest.approx(expected, rel=1e-9)


def test_a_tendon_longer_than_the_path_is_a_clear_error():
    spec = BASE.replace("initial_fascicle_length = 0.9", "path_length = 0.05") + \
        'tendon = "rigid"\ntendon_length = 0.08\nactivation = 0.2\n'
    with pytest.raises(ModelError, match=r"muscles\[0\] \(m\): the path .* is not longer than the tendon"):
        nmsgen.derive(nmsgen.parse_spec(spec, "unit.toml"))


def test_trajectory_separates_speeds_and_muscle_states():
    model = build('properties = "IV"\ntendon_length = 0.1\njunction_mass = 0.01\nactivation = 0.3\n')
    trajectory = nmsgen.simulate(model, 0.02, 0.01)
    assert trajectory.speeds.shape == (3, 1)
    assert trajectory.muscle_states.shape == (3, 2)
    np.testing.assert_array_equal(trajectory.muscle_states[0], model.initial_state[2:])


def test_compliant_tendon_with_first_order_activation_keeps_each_states_own_rate():
    """Issue 8, finding 3: with a compliant tendon and a first-order activation every state got
    another state's rate (d(fascicle length)/dt was the activation rate, 16.67 /s here)."""
    spec = 'properties = "IV"\ntendon_length = 0.1\njunction_mass = 0.01\n' \
           'activation = { type = "first_order", initial = 0.5, rise_time = 0.03, fall_time = 0.15 }\n'
    model = build(spec)
    names = model.state_names
    x = model.state_vector(muscle_states={"m.activation": 0.5, "m.fascicle_velocity": 0.0})
    x[names.index("m.fascicle_length")] += 0.001  # off the tendon equilibrium: the junction mass accelerates
    rates = model.forward_dynamics(x, model.input_vector({"m.excitation": 1.0}))
    assert rates[names.index("m.fascicle_length")] == 0.0                     # = the fascicle velocity
    assert rates[names.index("m.activation")] == pytest.approx((1.0 - 0.5) / 0.03, rel=1e-12)  # 16.67 /s
    # m v' = F_SE − F_CE, each from the published formulas (feline generic and slow-twitch sets).
    p = FIBER_SETS["feline_slow"]
    L0, L0T, F0, a = 0.05, 0.1, 100.0, 0.5

    def fascicle_force(L):  # at zero velocity: FV = 1, no viscous stretch
        fl = math.exp(-abs((L ** p["beta"] - 1) / p["omega"]) ** p["rho"])
        compression = min(p["c2"] * (math.exp(p["k2"] * (L - p["Lr2"])) - 1), 0)
        stretch = p["c1"] * p["k1"] * math.log(math.exp((L / 1.3 - p["Lr1"]) / p["k1"]) + 1)
        return F0 * max(a * (fl + compression) + stretch, 0)

    def tendon_force(stretch):
        return F0 * p["cT"] * p["kT"] * math.log(math.exp((stretch - p["LrT"]) / p["kT"]) + 1)

    # The initial path: fascicle 0.9 L0 plus the tendon stretched to carry the fascicle's force.
    force0 = fascicle_force(0.9) / F0
    path = 0.9 * L0 + L0T * (p["kT"] * math.log(math.exp(force0 / (p["cT"] * p["kT"])) - 1) + p["LrT"])
    fascicle = 0.9 * L0 + 0.001
    expected = (tendon_force((path - fascicle) / L0T) - fascicle_force(fascicle / L0)) / 0.01
    assert rates[names.index("m.fascicle_velocity")] == pytest.approx(expected, rel=1e-9)


TENDON_LONGER_THAN_PATH = BASE.replace("initial_fascicle_length = 0.9", "path_length = 0.05") + \
    'tendon = "rigid"\ntendon_length = 0.08\nactivation = 0.2\n'


def test_initial_state_error_is_an_nmsgen_error():
    """Issue 8, finding 14: ``InitialStateError`` escaped ``except NmsgenError`` when a caller
    builds a muscle itself (the derivations re-raise it as a ModelError)."""
    from nmsgen.errors import NmsgenError
    from nmsgen.muscle import assembly
    from nmsgen.symbolic.planar import PlanarDerivation

    spec = nmsgen.parse_spec(TENDON_LONGER_THAN_PATH, "unit.toml")
    with pytest.raises(NmsgenError, match="the path .* is not longer than the tendon"):
        assembly.build(spec.muscles[0], PlanarDerivation(spec))


def test_initial_state_error_is_one_line_from_the_command(tmp_path, capsys):
    from nmsgen.cli import main

    spec = tmp_path / "unit.toml"
    spec.write_text(TENDON_LONGER_THAN_PATH, encoding="utf-8")
    assert main(["derive", str(spec)]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and error.startswith(f"nmsgen: error: {spec}: muscles[0] (m): the path ")


def test_virtual_muscle_activation_has_no_initial_value():
    """Found by the feature matrix's initial-state check: a Virtual Muscle activation starts at
    rest (f_int = f_eff = 0), but an ``initial`` was accepted and used for the compliant tendon's
    initial equilibrium, so the run started 75 N out of balance (F0 = 100 N)."""
    from nmsgen.errors import SpecError

    spec = BASE + 'properties = "IV"\ntendon_length = 0.1\njunction_mass = 0.01\nparameter_set = "human_slow"\n' \
                  'activation = { type = "virtual_muscle", initial = 0.8 }\n'
    with pytest.raises(SpecError, match=r"^unit\.toml: muscles\[0\] \(m\)\.activation\.initial: .*Virtual Muscle"):
        nmsgen.parse_spec(spec, "unit.toml")
