"""Posture-holding activations (nmsgen.analyses.posture) against a closed form: one lever on a
pivot, held against gravity by two antagonists with constant moment arms and pure activation
forces (FL, FV and passive elements off), so F = a F0 and every activation is solvable by hand."""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen
from nmsgen.analyses.posture import holding_activations, static_muscle_torques

MASS, LENGTH, GRAVITY, ANGLE = 0.5, 0.3, 9.81, math.radians(20)   # kg, m, m/s², rad from the horizontal
FLEXOR_ARM, FLEXOR_F0 = 0.02, 100.0       # m (r = −∂L/∂q > 0 raises the lever), N
EXTENSOR_ARM, EXTENSOR_F0 = -0.03, 200.0  # m, N
MUSCLES = ("flexor", "extensor")


def _muscle(name: str, arm: float, force: float) -> str:
    return (f'[[muscles]]\nname = "{name}"\norigin = "bench"\ninsertion = "lever"\nmoment_arms = {{ pivot = {arm!r} }}\n'
            f"initial_fascicle_length = 1.0\nmax_isometric_force = {force!r}\noptimal_fascicle_length = 0.05\n"
            'max_fascicle_length = 0.065\nforce_length = "off"\nforce_velocity = false\npassive = false\n'
            'passive_viscosity = false\ntendon = "none"\nactivation = 0.0\n\n')


SPEC = (f'[model]\nname = "held_lever"\ngravity = {GRAVITY!r}\n\n'
        '[[segments]]\nname = "bench"\nfixed = true\nlength = 0.1\n\n'
        f'[[segments]]\nname = "lever"\nlength = {LENGTH!r}\nmass = {MASS!r}\nwidth = 0.02\n\n'
        f'[[joints]]\nname = "pivot"\nparent = "bench"\nchild = "lever"\ninitial_angle_deg = {math.degrees(ANGLE)!r}\n\n'
        + _muscle("flexor", FLEXOR_ARM, FLEXOR_F0) + _muscle("extensor", EXTENSOR_ARM, EXTENSOR_F0))

#: Gravity's torque about the pivot (N m): the lever's weight at mid-length pulls it down.
GRAVITY_TORQUE = -MASS * GRAVITY * (LENGTH / 2) * math.cos(ANGLE)


@pytest.fixture(scope="module")
def lever():
    model = nmsgen.build(nmsgen.parse_spec(SPEC, "held_lever.toml"))
    return model, np.array(model.initial_state)


def test_muscle_torques_are_moment_arm_times_activation_times_f0(lever):
    model, x = lever
    torque = static_muscle_torques(model, x, MUSCLES, {"flexor": 0.5, "extensor": 0.25})
    assert torque == pytest.approx([FLEXOR_ARM * 0.5 * FLEXOR_F0 + EXTENSOR_ARM * 0.25 * EXTENSOR_F0], abs=1e-12)


def test_flexor_alone_against_gravity_and_a_fixed_extensor(lever):
    model, x = lever
    held = holding_activations(model, x, MUSCLES, {"flexor": 0.0, "extensor": 0.1}, {"flexor": 1.0, "extensor": 0.0})
    # r_f a F0_f + r_e 0.1 F0_e + τ_g = 0
    expected = -(EXTENSOR_ARM * 0.1 * EXTENSOR_F0 + GRAVITY_TORQUE) / (FLEXOR_ARM * FLEXOR_F0)
    assert held.scale == pytest.approx(expected, rel=1e-12)
    assert held.activations == pytest.approx({"flexor": expected, "extensor": 0.1}, rel=1e-12)
    assert held.residual < 1e-12


def test_coactivation_shifted_between_the_antagonists(lever):
    model, x = lever
    held = holding_activations(model, x, MUSCLES, {"flexor": 0.3, "extensor": 0.3}, {"flexor": 0.5, "extensor": -0.5})
    # r_f F0_f (0.3 + s/2) + r_e F0_e (0.3 − s/2) + τ_g = 0
    rf, re = FLEXOR_ARM * FLEXOR_F0, EXTENSOR_ARM * EXTENSOR_F0
    expected = -(0.3 * (rf + re) + GRAVITY_TORQUE) / ((rf - re) / 2)
    assert held.scale == pytest.approx(expected, rel=1e-12)
    assert held.activations["flexor"] == pytest.approx(0.3 + expected / 2, rel=1e-12)
    assert held.activations["extensor"] == pytest.approx(0.3 - expected / 2, rel=1e-12)
    # The held posture does not accelerate (independent check: the forward dynamics).
    parameters = model.parameter_vector({f"{m}.activation": a for m, a in held.activations.items()})
    assert np.abs(model.forward_dynamics(x, parameters=parameters)[1:]).max() < 1e-9
