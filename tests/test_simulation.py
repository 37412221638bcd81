"""Integration against closed forms: torque pulses, switching exactness, batches, folding."""
from __future__ import annotations


import numpy as np
import pytest

import nmsgen
from nmsgen.errors import ModelError
from nmsgen.simulate import simulate_batch

SINGLE = """
[model]
name = "single"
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

[[points]]
name = "tip"
segment = "link"
position = "distal"
"""

#: Inertia of the link about the pin: m (L² + w²)/12 + m (L/2)².
INERTIA = 2.0 * (0.6**2 + 0.1**2) / 12 + 2.0 * 0.3**2


@pytest.fixture(scope="module")
def single():
    return nmsgen.derive(nmsgen.parse_spec(SINGLE, "single.toml")).compile()


def pulse_angle(t: float, torque: float, duration: float) -> float:
    """Closed form: constant acceleration during the pulse, constant speed after it."""
    alpha = torque / INERTIA
    if t <= duration:
        return 0.5 * alpha * t**2
    return 0.5 * alpha * duration**2 + alpha * duration * (t - duration)


@pytest.mark.parametrize("method", ["cvodes", "rk4"])
def test_torque_pulse_switches_exactly_at_its_boundary(single, method):
    # 3 ms pulse: the switch at 0.003 s falls between output times (every 0.01 s).
    torque, duration = 5.0, 0.003
    trajectory = single.simulate(0.05, 0.01, x0=[0.0, 0.0], inputs={"pin.torque": [(0.0, torque), (duration, 0.0)]},
                                 method=method, rtol=1e-12, atol=1e-12, step=1e-3)
    expected = [pulse_angle(t, torque, duration) for t in trajectory.time]
    np.testing.assert_allclose(trajectory.angles[:, 0], expected, rtol=0, atol=1e-11)
    np.testing.assert_allclose(trajectory.speeds[-1, 0], torque * duration / INERTIA, atol=1e-11)


def test_point_path_follows_the_closed_form(single):
    trajectory = single.simulate(0.04, 0.01, x0=[0.0, 0.0], inputs={"pin.torque": 1.0})
    path = trajectory.point_path("tip")
    angles = [pulse_angle(t, 1.0, 1.0) for t in trajectory.time]
    np.testing.assert_allclose(path[:, 0], 0.1 + 0.6 * np.cos(angles), atol=1e-9)
    np.testing.assert_allclose(path[:, 1], 0.6 * np.sin(angles), atol=1e-9)


def test_parameters_change_without_recompiling(single):
    heavier = single.simulate(0.02, 0.01, x0=[0.0, 0.0], inputs={"pin.torque": 1.0},
                              parameters={"link.mass": 4.0}, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(heavier.angles[-1, 0], 0.5 * (1.0 / (2 * INERTIA)) * 0.02**2, rtol=0, atol=1e-11)


def test_batch_equals_single_runs_and_folded_build_equals_parametric():
    model = nmsgen.derive(nmsgen.parse_spec(_chain(3), "chain.toml"))
    parametric, folded = model.compile(), model.compile(fold_parameters=True)
    rng = np.random.default_rng(3)
    starts = np.array(parametric.initial_state) + rng.uniform(-0.3, 0.3, (5, 6))
    schedules = [{"joint_2.torque": [(0.0, float(v)), (0.05, 0.0)]} for v in rng.uniform(-2, 2, 5)]
    batch = simulate_batch(parametric, 0.2, 0.01, starts, schedules, rtol=1e-10, atol=1e-10)
    for k in range(5):
        single = parametric.simulate(0.2, 0.01, x0=starts[k], inputs=schedules[k], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(batch.states[k], single.states, atol=1e-12)
        again = folded.simulate(0.2, 0.01, x0=starts[k], inputs=schedules[k], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(again.states, single.states, atol=1e-8)
    assert folded.functions["forward_dynamics"].n_instructions() < parametric.functions["forward_dynamics"].n_instructions()


def test_rk4_and_cvodes_agree_on_a_chaotic_chain():
    model = nmsgen.derive(nmsgen.parse_spec(_chain(3), "chain.toml")).compile()
    reference = model.simulate(0.5, 0.05, rtol=1e-12, atol=1e-12)
    rk4 = model.simulate(0.5, 0.05, method="rk4", step=1e-4)
    np.testing.assert_allclose(rk4.states, reference.states, atol=1e-8)


def _chain(links: int) -> str:
    from nmsgen.models import pendulum_chain_spec

    return pendulum_chain_spec(links)


@pytest.mark.parametrize("call, message", [
    (lambda m: m.simulate(0.1, 0.03), "not a whole number of output steps"),
    (lambda m: m.simulate(0.1, 0.01, inputs={"pin.force": 1.0}), "no input 'pin.force'"),
    (lambda m: m.simulate(0.1, 0.01, parameters={"link.weight": 1.0}), "no parameter 'link.weight'"),
    (lambda m: m.simulate(0.1, 0.01, method="euler"), "unknown integration method"),
    (lambda m: m.simulate(0.1, 0.01, inputs={"pin.torque": [(0.05, 1.0), (0.01, 0.0)]}), "switch times must increase"),
    (lambda m: m.point("elbow", [0, 0]), "no point 'elbow'"),
])
def test_bad_requests_are_clear_errors(single, call, message):
    with pytest.raises(ModelError, match=message):
        call(single)


def test_c_code_simulation_equals_the_casadi_one(tmp_path, monkeypatch):
    monkeypatch.setenv("NMSGEN_CACHE", str(tmp_path))
    model = nmsgen.derive(nmsgen.parse_spec(_chain(2), "chain.toml")).compile()
    schedule = {"joint_1.torque": [(0.0, 1.0), (0.025, 0.0)]}
    plain = model.simulate(0.1, 0.01, inputs=schedule, method="rk4", step=1e-3)
    compiled = model.simulate(0.1, 0.01, inputs=schedule, method="rk4", step=1e-3, c_code=True)
    np.testing.assert_allclose(compiled.states, plain.states, rtol=1e-12, atol=1e-13)
    assert list(tmp_path.glob("*.so"))
    with pytest.raises(ModelError, match="needs method='rk4'"):
        model.simulate(0.1, 0.01, c_code=True)
