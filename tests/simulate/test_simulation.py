"""Integration against closed forms: torque pulses, switching exactness, batches, folding."""
from __future__ import annotations

import importlib

import numpy as np
import pytest

import nmsgen
from nmsgen.errors import ModelError, SimulationError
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
    return nmsgen.build(nmsgen.parse_spec(SINGLE, "single.toml"))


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
    trajectory = nmsgen.simulate(single, 0.05, 0.01, x0=[0.0, 0.0], inputs={"pin.torque": [(0.0, torque), (duration, 0.0)]},
                                 method=method, rtol=1e-12, atol=1e-12, step=1e-3)
    expected = [pulse_angle(t, torque, duration) for t in trajectory.time]
    np.testing.assert_allclose(trajectory.angles[:, 0], expected, rtol=0, atol=1e-11)
    np.testing.assert_allclose(trajectory.speeds[-1, 0], torque * duration / INERTIA, atol=1e-11)


def test_point_path_follows_the_closed_form(single):
    trajectory = nmsgen.simulate(single, 0.04, 0.01, x0=[0.0, 0.0], inputs={"pin.torque": 1.0})
    path = trajectory.point_path("tip")
    angles = [pulse_angle(t, 1.0, 1.0) for t in trajectory.time]
    np.testing.assert_allclose(path[:, 0], 0.1 + 0.6 * np.cos(angles), atol=1e-9)
    np.testing.assert_allclose(path[:, 1], 0.6 * np.sin(angles), atol=1e-9)


def test_parameters_change_without_recompiling(single):
    heavier = nmsgen.simulate(single, 0.02, 0.01, x0=[0.0, 0.0], inputs={"pin.torque": 1.0},
                              parameters={"link.mass": 4.0}, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(heavier.angles[-1, 0], 0.5 * (1.0 / (2 * INERTIA)) * 0.02**2, rtol=0, atol=1e-11)


def test_batch_equals_single_runs_and_folded_build_equals_parametric():
    model = nmsgen.derive(nmsgen.parse_spec(_chain(3), "chain.toml"))
    parametric, folded = nmsgen.compile_model(model), nmsgen.compile_model(model, fold_parameters=True)
    rng = np.random.default_rng(3)
    starts = np.array(parametric.initial_state) + rng.uniform(-0.3, 0.3, (5, 6))
    schedules = [{"joint_2.torque": [(0.0, float(v)), (0.05, 0.0)]} for v in rng.uniform(-2, 2, 5)]
    batch = simulate_batch(parametric, 0.2, 0.01, starts, schedules, rtol=1e-10, atol=1e-10)
    for k in range(5):
        single = nmsgen.simulate(parametric, 0.2, 0.01, x0=starts[k], inputs=schedules[k], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(batch.states[k], single.states, atol=1e-12)
        again = nmsgen.simulate(folded, 0.2, 0.01, x0=starts[k], inputs=schedules[k], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(again.states, single.states, atol=1e-8)
    assert folded.functions["forward_dynamics"].n_instructions() < parametric.functions["forward_dynamics"].n_instructions()


def test_rk4_and_cvodes_agree_on_a_chaotic_chain():
    model = nmsgen.build(nmsgen.parse_spec(_chain(3), "chain.toml"))
    reference = nmsgen.simulate(model, 0.5, 0.05, rtol=1e-12, atol=1e-12)
    rk4 = nmsgen.simulate(model, 0.5, 0.05, method="rk4", step=1e-4)
    np.testing.assert_allclose(rk4.states, reference.states, atol=1e-8)


def _chain(links: int) -> str:
    from nmsgen.models import pendulum_chain_spec

    return pendulum_chain_spec(links)


@pytest.mark.parametrize("call, message", [
    (lambda m: nmsgen.simulate(m, 0.1, 0.03), "not a whole number of output steps"),
    (lambda m: nmsgen.simulate(m, 0.1, 0.01, inputs={"pin.force": 1.0}), "no input 'pin.force'"),
    (lambda m: nmsgen.simulate(m, 0.1, 0.01, parameters={"link.weight": 1.0}), "no parameter 'link.weight'"),
    (lambda m: nmsgen.simulate(m, 0.1, 0.01, method="euler"), "unknown integration method"),
    (lambda m: nmsgen.simulate(m, 0.1, 0.01, inputs={"pin.torque": [(0.05, 1.0), (0.01, 0.0)]}), "switch times must increase"),
    (lambda m: m.point("elbow", [0, 0]), "no point 'elbow'"),
])
def test_bad_requests_are_clear_errors(single, call, message):
    with pytest.raises(ModelError, match=message):
        call(single)


def test_c_code_simulation_equals_the_casadi_one(tmp_path, monkeypatch):
    monkeypatch.setenv("NMSGEN_CACHE", str(tmp_path))
    model = nmsgen.build(nmsgen.parse_spec(_chain(2), "chain.toml"))
    schedule = {"joint_1.torque": [(0.0, 1.0), (0.025, 0.0)]}
    plain = nmsgen.simulate(model, 0.1, 0.01, inputs=schedule, method="rk4", step=1e-3)
    compiled = nmsgen.simulate(model, 0.1, 0.01, inputs=schedule, method="rk4", step=1e-3, c_code=True)
    np.testing.assert_allclose(compiled.states, plain.states, rtol=1e-12, atol=1e-13)
    assert list(tmp_path.glob("*.so"))
    with pytest.raises(ModelError, match="needs method='rk4'"):
        nmsgen.simulate(model, 0.1, 0.01, c_code=True)


# -- requests checked before work, failures as one SimulationError ----------------------------

@pytest.fixture(scope="module")
def ergometer():
    from conftest import compiled_bundled

    return compiled_bundled("ergometer")


@pytest.mark.parametrize("options, message", [
    (dict(duration=float("nan")), "duration must be finite and positive, got nan"),
    (dict(output_step=float("inf")), "output_step must be finite and positive, got inf"),
    (dict(duration=1e4, output_step=1e-6), "more than 1e\\+07"),
    (dict(method="rk4", step=1e-12), "1e\\+11 RK4 steps"),
    (dict(rtol=-1.0), "rtol must be finite and positive"),
    (dict(rtol=1e-30), "rtol 1e-30 is below"),
    (dict(atol=0.0), "atol must be finite and positive"),
    (dict(inputs={"pin.torque": [(float("nan"), 1.0)]}), "switch time nan must be finite"),
    (dict(inputs={"pin.torque": [(-0.1, 1.0)]}), "switch time -0.1 must be finite and ≥ 0"),
    (dict(inputs={"pin.torque": [(0.0, float("nan"))]}), "pin.torque = nan: joint torque must be finite, got nan"),
    (dict(inputs={"pin.torque": float("inf")}), "pin.torque = inf: joint torque must be finite, got inf"),
    (dict(inputs={"pin.torque": [(0.0, 1.0), (0.0, 2.0)]}), "switch times must increase"),
    (dict(parameters={"link.mass": float("nan")}), "parameter link.mass = nan: mass must be finite, got nan"),
    (dict(x0=[float("nan"), 0.0]), "initial state pin.angle is nan"),
])
def test_bad_requests_are_refused_before_the_integration(single, options, message):
    options = dict(dict(duration=0.1, output_step=0.01), **options)
    with pytest.raises(ModelError, match=message):
        nmsgen.simulate(single, options.pop("duration"), options.pop("output_step"), **options)


def test_zero_junction_mass_is_refused_before_the_run(ergometer, capfd):
    # m v' = F_SE - F_CE with m = 0 has no solution: the parameter rule refuses it up front.
    with pytest.raises(ModelError) as error:
        nmsgen.simulate(ergometer, 0.1, 0.01, parameters={"compliant.junction_mass": 0.0},
                           inputs={"compliant.activation": 1.0})
    assert str(error.value) == "parameter compliant.junction_mass = 0: junction mass must be positive, got 0"
    assert "CVODES" not in capfd.readouterr().err


def test_a_muscle_driven_through_zero_length_is_a_convergence_failure_with_its_cause(ergometer):
    # Path velocity -1 m/s from path lengths 0.109 m (compliant) and 0.114 m (rigid): both
    # paths reach zero length before 0.115 s; CVODES fails later, when the dynamics break down.
    with pytest.raises(SimulationError) as error:
        nmsgen.simulate(ergometer, 0.5, 0.01, inputs={"compliant.activation": 1.0, "compliant.path_velocity": -1.0,
                                              "rigid.path_velocity": -1.0})
    message = str(error.value)
    assert message.startswith("the integration (CVODES) failed: CV_CONV_FAILURE")
    reached = float(message.split("at t = ")[1].split(" s")[0])
    assert 0.115 < reached < 0.5
    assert "compliant path length" in message and "≤ 0" in message


def test_too_many_steps_is_a_simulation_error(monkeypatch):
    simulation = importlib.import_module("nmsgen.simulate")  # the module (nmsgen.simulate is the function)

    monkeypatch.setattr(simulation, "CVODES_MAX_STEPS", 5)
    fresh = nmsgen.build(nmsgen.parse_spec(SINGLE, "single.toml"))   # no cached integrator
    with pytest.raises(SimulationError, match="CV_TOO_MUCH_WORK, too many steps"):
        nmsgen.simulate(fresh, 1.0, 0.5, x0=[0.0, 0.0], inputs={"pin.torque": 1.0}, rtol=1e-12, atol=1e-12)


def test_an_rk4_blow_up_names_the_first_non_finite_state_and_time(ergometer):
    with pytest.raises(SimulationError) as error:
        nmsgen.simulate(ergometer, 0.5, 0.01, method="rk4", step=1e-3,
                           inputs={"compliant.activation": 1.0, "compliant.path_velocity": -1.0})
    message = str(error.value)
    assert message.startswith("the integration (RK4) produced non-finite states: compliant.")
    assert "RK4 step 0.001 s may be too large" in message
    assert "compliant fascicle length" in message and "≤ 0" in message


def test_nan_parameters_under_rk4_never_give_rows(single):
    with pytest.raises(ModelError, match="link.mass = nan: mass must be finite"):
        nmsgen.simulate(single, 0.1, 0.01, method="rk4", parameters={"link.mass": float("nan")})


def test_warnings_name_each_muscle_length_through_zero_at_its_first_time(ergometer):
    from nmsgen.simulate import trajectory_warnings

    # Rigid tendon: path 0.114 m - t (1 m/s), fascicle = path - 0.076 m tendon: the fascicle
    # reaches 0 at t = 0.038 s (first output 0.04 s, -0.002 m), the path at 0.114 s (0.12 s, -0.006 m).
    schedule = {"rigid.path_velocity": -1.0, "rigid.activation": 1.0}
    trajectory = nmsgen.simulate(ergometer, 0.2, 0.01, inputs=schedule)
    assert trajectory_warnings(trajectory, schedule) == [
        "rigid fascicle length is -0.002 m (≤ 0, not physical) at t = 0.04 s",
        "rigid path length is -0.006 m (≤ 0, not physical) at t = 0.12 s",
    ]


def test_warnings_name_a_coordinate_leaving_its_range(single):
    import math

    from nmsgen.simulate import trajectory_warnings

    ranged = nmsgen.build(nmsgen.parse_spec(SINGLE.replace('child = "link"', 'child = "link"\nrange_deg = [0, 10]'),
                                             "single.toml"))
    # θ = τ t² / (2 I) leaves 10° at t = sqrt(2 I θ / τ) = 0.2904 s (τ = 1 N m): first output 0.30 s.
    exit_time = math.sqrt(2 * INERTIA * math.radians(10) / 1.0)
    assert 0.29 < exit_time < 0.30
    trajectory = nmsgen.simulate(ranged, 0.3, 0.01, x0=[0.0, 0.0], inputs={"pin.torque": 1.0})
    angle = math.degrees(0.5 / INERTIA * 0.30**2)
    assert trajectory_warnings(trajectory) == [
        f"pin leaves its range of motion [0, 10] deg at t = 0.3 s ({angle:.4g} deg); it has no limit torque"]
    assert trajectory_warnings(trajectory, unlimited=()) == []


def test_a_failing_run_of_a_batch_is_named(ergometer):
    calm = {"compliant.activation": 1.0}
    wild = {"compliant.activation": 1.0, "compliant.path_velocity": -1.0}
    with pytest.raises(SimulationError, match=r"non-finite states: compliant\.\S+ is \S+ at t = \S+ s \(run 1\)"):
        simulate_batch(ergometer, 0.1, 0.01, inputs=[calm, wild], method="rk4", step=1e-3)
    with pytest.raises(SimulationError, match=r"CV_CONV_FAILURE.*\(run 1\)"):
        simulate_batch(ergometer, 0.5, 0.01, inputs=[calm, dict(wild, **{"rigid.path_velocity": -1.0})])
