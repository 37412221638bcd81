"""Fiber–tendon equilibrium of compliant De Groote muscles (nmsgen.analyses.fiber_equilibrium) and
the static optimization and stiffness built on it, against a closed form.

At the optimal fiber length the curves are known exactly (OpenSim's constants): f_L(1) = 1,
f_PE(1) = (1 − o)/(e⁴ − o) with o = exp(4 (0.2 − 1)/e0), and the tendon curve inverts to
l̃_T = 1 + ln((F + 0.2)/0.2)/kT with kT = ln 6 / ε_T. A path of length
l_Ts l̃_T(F*) + l_opt cos α_opt therefore holds the fiber at l_opt with F̃_T = F* =
(a + f_PE(1)) cos α_opt: the equilibrium found from another tendon force must be F*, the static
torque r F0 F*, and the static optimization for that torque must give back a.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen
from nmsgen.analyses.fiber_equilibrium import equilibrate_tendon_forces
from nmsgen.analyses.impedance import EndpointImpedance
from nmsgen.analyses.posture import static_muscle_torques, static_optimization
from nmsgen.errors import ModelError

F0, L_OPT, SLACK, STRAIN, PASSIVE_STRAIN, ARM = 250.0, 0.08, 0.15, 0.045, 0.55, 0.03


def _closed_form(activation: float, pennation: float) -> tuple[float, float]:
    """(F*, path length) holding the fiber at its optimal length."""
    offset = math.exp(4.0 * (0.2 - 1.0) / PASSIVE_STRAIN)
    passive = (1.0 - offset) / (math.exp(4.0) - offset)
    force = (activation + passive) * math.cos(pennation)
    tendon = SLACK * (1.0 + math.log((force + 0.2) / 0.2) / (math.log(6.0) / STRAIN))
    return force, tendon + L_OPT * math.cos(pennation)


def _spec(activation: float, pennation: float, path: float, constant: bool = False) -> str:
    kind = f"activation = {activation}" if constant else f'activation = {{ type = "first_order", initial = {activation} }}'
    return f"""
[model]
name = "equilibrium_lever"
gravity = 0.0

[[segments]]
name = "ground"
fixed = true
length = 0.2

[[segments]]
name = "arm"
length = 0.3
mass = 1.0
com = 0.15
inertia = 0.01

[[segments]]
name = "fore"
length = 0.25
mass = 0.8
com = 0.12
inertia = 0.006

[[joints]]
name = "shoulder"
parent = "ground"
child = "arm"
location = [0.0, 0.0]
initial_angle = -0.4

[[joints]]
name = "hinge"
parent = "arm"
child = "fore"
location = [0.3, 0.0]
initial_angle = 0.8

[[points]]
name = "tip"
segment = "fore"
position = "distal"

[[muscles]]
name = "m"
model = "de_groote_2016"
origin = "ground"
insertion = "fore"
moment_arms = {{ hinge = {ARM} }}
path_length = {path!r}
max_isometric_force = {F0}
optimal_fiber_length = {L_OPT}
tendon_slack_length = {SLACK}
pennation_angle_at_optimal = {pennation}
tendon_strain_at_one_norm_force = {STRAIN}
passive_fiber_strain_at_one_norm_force = {PASSIVE_STRAIN}
tendon = "compliant"
{kind}
"""


@pytest.mark.parametrize("activation", [0.05, 0.4, 1.0])
@pytest.mark.parametrize("pennation", [0.0, 0.35])
def test_equilibrium_static_torque_and_static_optimization_match_the_closed_form(activation, pennation):
    force, path = _closed_form(activation, pennation)
    model = nmsgen.build(nmsgen.parse_spec(_spec(activation, pennation, path), "equilibrium_lever.toml"))
    names = list(model.state_names)
    x = np.array(model.initial_state)
    x[names.index("m.normalized_tendon_force")] = 0.9   # far from the root
    solved = equilibrate_tendon_forces(model, x)
    assert solved[names.index("m.normalized_tendon_force")] == pytest.approx(force, rel=1e-12)
    assert model.muscle("m", solved)["fascicle_length"] == pytest.approx(L_OPT, rel=1e-10)
    torque = static_muscle_torques(model, x, ["m"], {"m": activation})
    moment_arm = model.muscle("m", solved)["moment_arm.hinge"]
    assert abs(moment_arm) == pytest.approx(ARM, rel=1e-12)
    assert torque[1] == pytest.approx(moment_arm * F0 * force, rel=1e-10) and torque[0] == 0.0
    optimum = static_optimization(model, x, ["m"], torques=list(torque), exponent=2)
    assert optimum.activations["m"] == pytest.approx(activation, abs=1e-8)
    assert optimum.residual < 1e-8


def test_static_optimization_with_a_constant_activation_parameter():
    """The activation a parameter (``activation = 0.4``): the same closed form."""
    force, path = _closed_form(0.4, 0.2)
    model = nmsgen.build(nmsgen.parse_spec(_spec(0.4, 0.2, path, constant=True), "constant.toml"))
    assert "m.activation" in model.parameters
    torque = static_muscle_torques(model, np.array(model.initial_state), ["m"], {"m": 0.4})
    assert torque[1] == pytest.approx(model.muscle("m", model.initial_state)["moment_arm.hinge"] * F0 * force, rel=1e-10)
    optimum = static_optimization(model, np.array(model.initial_state), ["m"], torques=list(torque))
    assert optimum.activations["m"] == pytest.approx(0.4, abs=1e-8)


def test_joint_stiffness_with_the_tendon_re_equilibrated():
    """K = −df/dq with the tendon re-equilibrated at each angle equals central differences of the
    static torque (equilibrium found independently, by bisection, at each angle); the viscosity
    (steady motion) is refused by name."""
    _, path = _closed_form(0.4, 0.2)
    model = nmsgen.build(nmsgen.parse_spec(_spec(0.4, 0.2, path), "stiffness.toml"))
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    base = impedance.equilibrate(np.array(model.initial_state))
    h = 1e-6
    torques = []
    for sign in (1, -1):
        moved = base.copy()
        moved[1] += sign * h
        torques.append(static_muscle_torques(model, moved, ["m"], {"m": 0.4})[1])
    stiffness = impedance.joint_stiffness(base)
    assert stiffness[1, 1] == pytest.approx(-(torques[0] - torques[1]) / (2 * h), rel=1e-6)
    assert stiffness[0, 0] == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ModelError, match=r"muscle 'm' .*steady motion \(viscosity\)"):
        impedance.viscosity_jacobian(base, np.array([1.0, 0.0]))
