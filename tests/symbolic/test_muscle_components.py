"""Muscle components against the published formulas, evaluated here independently.

The reference formulas are Brown, Scott & Loeb (1996) as carried into Virtual Muscle; the numbers
are the feline slow-twitch table (Brown, Cheng & Loeb 1999; VM 3.1.5), typed in here from the
publication, not read from nmsgen. nmsgen's values come through the whole pipeline: the bundled
ergometer spec, derived, generated and compiled.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy

import nmsgen
from nmsgen.muscle import components
from nmsgen.muscle.parameter_sets import FIBER_SETS

from conftest import compiled_bundled

SLOW = dict(beta=2.30, omega=1.26, rho=1.62, Vmax=-4.06, cV0=5.88, cV1=0.0, aV0=-4.70, aV1=8.41, aV2=-5.34,
            bV=0.18, c1=23.0, k1=0.046, Lr1=1.17, eta=0.01, c2=-0.02, k2=-18.7, Lr2=0.79,
            cT=27.8, kT=0.0047, LrT=0.964)
F0, L0, LMAX, L0T = 20.0, 0.038, 0.0494, 0.076  # the ergometer spec's muscle


def published_fl(L):
    return math.exp(-abs((L ** SLOW["beta"] - 1) / SLOW["omega"]) ** SLOW["rho"])


def published_fv(V, L):
    p = SLOW
    if V <= 0:
        return (p["Vmax"] - V) / (p["Vmax"] + (p["cV0"] + p["cV1"] * L) * V)
    return (p["bV"] - (p["aV0"] + p["aV1"] * L + p["aV2"] * L**2) * V) / (p["bV"] + V)


def published_stretch(L, V):
    p = SLOW
    return p["c1"] * p["k1"] * math.log(math.exp((L / (LMAX / L0) - p["Lr1"]) / p["k1"]) + 1) + p["eta"] * V


def published_compression(L):
    return min(SLOW["c2"] * (math.exp(SLOW["k2"] * (L - SLOW["Lr2"])) - 1), 0.0)


def published_tendon(L_SE):
    return SLOW["cT"] * SLOW["kT"] * math.log(math.exp((L_SE - SLOW["LrT"]) / SLOW["kT"]) + 1)


def rigid_outputs(L, V, activation):
    """The ergometer's rigid-tendon muscle at fascicle length L (L0) and velocity V (L0/s)."""
    model = compiled_bundled("ergometer")
    x = model.state_vector(muscle_states={"rigid.path_length": L * L0 + L0T})
    r = model.input_vector({"rigid.path_velocity": V * L0, "rigid.activation": activation})
    return model.muscle("rigid", x, r)


def test_bundled_parameter_table_matches_the_publication():
    table = FIBER_SETS["feline_slow"]
    for key, value in SLOW.items():
        assert table[key] == value, key


@pytest.mark.parametrize("L", [0.6, 0.75, 0.9, 1.0, 1.1, 1.25])
@pytest.mark.parametrize("V", [-3.0, -1.0, -0.2, 0.0, 0.3, 1.5])
def test_compiled_muscle_equals_the_published_formulas(L, V):
    a = 0.7
    out = rigid_outputs(L, V, a)
    assert out["force_length"] == pytest.approx(published_fl(L), rel=1e-12)
    assert out["force_velocity"] == pytest.approx(published_fv(V, L), rel=1e-12)
    assert out["passive_stretch"] == pytest.approx(F0 * published_stretch(L, V), rel=1e-12, abs=1e-14)
    assert out["thick_filament_compression"] == pytest.approx(F0 * a * published_compression(L), rel=1e-12, abs=1e-14)
    total = max(a * (published_fl(L) * published_fv(V, L) + published_compression(L)) + published_stretch(L, V), 0.0)
    assert out["force"] == pytest.approx(F0 * total, rel=1e-12, abs=1e-14)


def test_force_length_peaks_at_one_and_force_velocity_is_one_at_rest():
    assert rigid_outputs(1.0, 0.0, 1.0)["force_length"] == 1.0
    for L in (0.7, 0.9, 1.2):
        assert rigid_outputs(L, 0.0, 1.0)["force_velocity"] == 1.0


def test_force_velocity_is_continuous_at_zero_with_a_kink():
    V = sympy.Symbol("V", real=True)
    for L in (0.7, 1.0, 1.2):
        fv = components.force_velocity(V, L, SLOW)
        assert float(fv.subs(V, -1e-9)) == pytest.approx(1.0, abs=1e-8)
        assert float(fv.subs(V, 1e-9)) == pytest.approx(1.0, abs=1e-7)
        shortening, lengthening = components.force_velocity_slopes(L, SLOW)
        h = 1e-7
        assert float(shortening) == pytest.approx((published_fv(0, L) - published_fv(-h, L)) / h, rel=1e-5)
        assert float(lengthening) == pytest.approx((published_fv(h, L) - published_fv(0, L)) / h, rel=1e-5)
        assert float(shortening) != pytest.approx(float(lengthening), rel=0.1)


def test_series_elasticity_carries_f0_at_its_reference_length_and_inverts():
    assert float(components.series_elastic_force(1.0, SLOW)) == pytest.approx(1.0, abs=2e-3)
    assert published_tendon(1.0) == pytest.approx(float(components.series_elastic_force(1.0, SLOW)), rel=1e-14)
    for force in (0.05, 0.3, 1.0, 1.4):
        length = float(components.series_elastic_length(force, SLOW))
        assert float(components.series_elastic_force(length, SLOW)) == pytest.approx(force, rel=1e-12)


def test_compression_never_pulls_and_vanishes_without_activation():
    for L in np.linspace(0.5, 1.4, 19):
        assert float(components.thick_filament_compression(L, SLOW)) <= 0
        assert rigid_outputs(L, 0.0, 0.0)["thick_filament_compression"] == 0.0
    assert rigid_outputs(0.6, 0.0, 1.0)["thick_filament_compression"] < -0.01 * F0


PATH_ARM = """
[model]
name = "path_arm"

[[segments]]
name = "upper"
fixed = true
length = 0.3
angle_deg = -90

[[segments]]
name = "forearm"
length = 0.25
mass = 1.0
width = 0.04

[[segments]]
name = "hand"
length = 0.08
mass = 0.4
width = 0.04

[[joints]]
name = "elbow"
parent = "upper"
child = "forearm"
initial_angle_deg = 60

[[joints]]
name = "wrist"
parent = "forearm"
child = "hand"
initial_angle_deg = 10

[[muscles]]
name = "flexor"
max_isometric_force = 300.0
optimal_fascicle_length = 0.12
max_fascicle_length = 0.16
tendon = "rigid"
tendon_length = 0.1
activation = 0.2
path = [
  { segment = "upper", position = [0.05, 0.03] },
  { segment = "forearm", position = [0.04, 0.02] },
  { segment = "forearm", position = [0.22, 0.015] },
  { segment = "hand", position = [0.03, 0.01] },
]
"""


def test_path_moment_arms_equal_minus_the_path_length_gradient():
    model = nmsgen.build(nmsgen.parse_spec(PATH_ARM, "path_arm.toml"))
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = np.r_[rng.uniform(0.2, 1.8), rng.uniform(-0.6, 0.6), 0.0, 0.0]
        out = model.muscle("flexor", x)
        for index, joint in enumerate(("elbow", "wrist")):
            h = 1e-6
            plus, minus = x.copy(), x.copy()
            plus[index] += h
            minus[index] -= h
            gradient = (model.muscle("flexor", plus)["path_length"] - model.muscle("flexor", minus)["path_length"]) / (2 * h)
            assert out[f"moment_arm.{joint}"] == pytest.approx(-gradient, rel=1e-6, abs=1e-10)
            assert out[f"torque.{joint}"] == pytest.approx(out[f"moment_arm.{joint}"] * out["force"], rel=1e-12)
    # The muscle's torque enters the dynamics: M u' = f includes r F.
    x = np.array([0.8, 0.1, 0.0, 0.0])
    without = model.forcing(x, parameters=model.parameter_vector({"flexor.activation": 0.0}))
    with_muscle = model.forcing(x)
    difference = model.muscle("flexor", x)["force"] - model.muscle(
        "flexor", x, parameters=model.parameter_vector({"flexor.activation": 0.0}))["force"]
    out = model.muscle("flexor", x)
    np.testing.assert_allclose(with_muscle - without, [out["moment_arm.elbow"] * difference,
                                                       out["moment_arm.wrist"] * difference], rtol=1e-10)


ELBOW = """
[model]
name = "elbow"
gravity = 0.0

[[segments]]
name = "upper"
fixed = true
length = 0.3

[[segments]]
name = "forearm"
length = 0.3
mass = 1.5
width = 0.05

[[joints]]
name = "elbow"
parent = "upper"
child = "forearm"
initial_angle_deg = 30

[[muscles]]
name = "flexor"
origin = "upper"
insertion = "forearm"
max_isometric_force = 500.0
optimal_fascicle_length = 0.1
max_fascicle_length = 0.13
path_length = 0.29
tendon = "TENDON"
tendon_length = 0.2
JUNCTION
activation = 0.3
moment_arms = { elbow = 0.02 }
"""


def test_compliant_and_rigid_tendons_give_the_same_isometric_torque_within_the_tendon_strain():
    rigid = nmsgen.build(nmsgen.parse_spec(ELBOW.replace("TENDON", "rigid").replace("JUNCTION", ""), "r.toml"))
    compliant = nmsgen.build(nmsgen.parse_spec(
        ELBOW.replace("TENDON", "compliant").replace("JUNCTION", "junction_mass = 0.05"), "c.toml"))
    x_rigid = np.array(rigid.initial_state)
    x_compliant = compliant.tendon_equilibrium(compliant.initial_state)
    # Equilibrium: the fascicle does not accelerate.
    assert abs(compliant.forward_dynamics(x_compliant)[3]) < 1e-6
    torque_rigid = rigid.muscle("flexor", x_rigid)["torque.elbow"]
    out = compliant.muscle("flexor", x_compliant)
    strain = 1.0 - (out["path_length"] - out["fascicle_length"]) / 0.2  # tendon shorter than L0T: slack
    # FL changes by at most |dFL/dL| <= 1 per L0 over the fascicle-length difference strain * L0T / L0.
    bound = abs(strain) * 0.2 / 0.1
    assert 0 < abs(out["torque.elbow"] - torque_rigid) / torque_rigid <= bound
