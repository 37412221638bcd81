"""Set-IV impedance (compliant tendons, junction masses) against a direct simulation of the muscles.

The quasi-static rule of ``EndpointImpedance`` says which fascicle state a steadily moving path
settles into. The reference here does not use that rule: each muscle of the preflex arm (pattern C)
is rebuilt on an ergometer bench (its path length prescribed, ``prescribed = true``), started in
tendon equilibrium ``V·T`` short of the arm's path length, and driven at the path velocity ``V`` of
the hand movement for ``T`` s with nmsgen's CVODES integration; the tendon force when the path
reaches the arm's length, minus the isometric force there, is the force change of the movement.
Issue 8 (finding 13) measured −129.6 / +162.1 N for the biarticular flexor at 10 cm/s (hand up /
down); the earlier rule gave −139.7 / +179.3 N.

Tolerance for the default rule: it neglects the slow change of the fascicle velocity along the
ramp (second order in the velocity); measured, it is 0.05 N of 130 N (0.04 %). We allow 0.5 %:
ten times that, and a sixteenth of the earlier rule's 8–11 % error.
"""
from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest

import nmsgen
from nmsgen.analyses.impedance import EndpointImpedance, ImpedanceWarning
from nmsgen.errors import ModelError
from nmsgen.models import bundled_spec
from nmsgen.spec import load_spec, parse_spec, with_muscle_properties
from nmsgen.studies import preflex

MUSCLES = preflex.FLEXORS + preflex.EXTENSORS
FOREARM = 0.45   # m (preflex_arm_tendons.toml)
SPEED = 0.10     # m/s, the chapter's movement
TOLERANCE = 0.005


@functools.lru_cache(maxsize=None)
def set_iv():
    return preflex.solve_patterns(nmsgen.build(load_spec(bundled_spec("preflex_arm_tendons"))))


@pytest.fixture(scope="module")
def arm():
    return set_iv().model, set_iv().parameters["C"]


@pytest.fixture(scope="module")
def bench(arm):
    return make_bench(arm)


def make_bench(arm):
    """The arm's six muscles, each on its own prescribed path, same parameters (gravity-free)."""
    model, parameters = arm
    values = {k: float(v) for k, v in zip(model.parameters, parameters)}
    blocks = []
    for m in MUSCLES:
        blocks.append(f'''
[[muscles]]
name = "{m}"
prescribed = true
max_isometric_force = {values[f"{m}.max_isometric_force"]!r}
optimal_fascicle_length = {values[f"{m}.optimal_fascicle_length"]!r}
max_fascicle_length = {values[f"{m}.max_fascicle_length"]!r}
initial_fascicle_length = 0.9
properties = "IV"
tendon_length = {values[f"{m}.tendon_length"]!r}
junction_mass = {values[f"{m}.junction_mass"]!r}
activation = {values[f"{m}.activation"]!r}
parameter_set = "feline_slow"
''')
    text = '[model]\nname = "bench"\ngravity = 0.0\n\n[[segments]]\nname = "bench"\nfixed = true\nlength = 0.1\n'
    return nmsgen.build(parse_spec(text + "".join(blocks)))


def rest(arm):
    """Per muscle at the arm's posture: path length (m), resting fascicle length (m), tendon force (N)."""
    model, parameters = arm
    x = model.tendon_equilibrium(np.array(model.initial_state), parameters=parameters)
    out = {m: model.muscle(m, x, parameters=parameters) for m in MUSCLES}
    return {m: (o["path_length"], o["fascicle_length"], o["tendon_force"]) for m, o in out.items()}


def path_velocities(arm, hand_velocity) -> dict[str, float]:
    """V = −Σ r_j q̇_j (m/s), joint speeds from the hand's point Jacobian."""
    model, parameters = arm
    values = dict(zip(model.parameters, parameters))
    _, _, jacobian = model.point("hand", model.initial_state, parameters)
    speeds = np.linalg.solve(jacobian, hand_velocity)
    return {m: -sum(values.get(f"{m}.{joint}.moment_arm", 0.0) * u for joint, u in zip(model.coordinates, speeds))
            for m in MUSCLES}


def ramp(arm, m: str) -> float:
    """Ramp duration (s) that lets muscle m settle at 10 cm/s: the transient decays with a time
    constant of ~0.08 s at pattern C's activations (0.7), more slowly at 5 % (pattern A: a softer
    tendon at the lower force), ~1 s when inactive (tendon near slack)."""
    model, parameters = arm
    return 4.0 if dict(zip(model.parameters, parameters))[f"{m}.activation"] > 0 else 8.0


def direct(arm, bench, velocities: dict[str, float], scale: float = 1.0) -> dict[str, float]:
    """Tendon-force change (N) of each muscle when its ramped path reaches the arm's path length
    (ramps of ``scale`` × :func:`ramp`, all ending together)."""
    start = rest(arm)
    durations = {m: scale * ramp(arm, m) for m in MUSCLES}
    total = max(durations.values())
    x0 = np.zeros(bench.n_states)
    for m in MUSCLES:
        path, fascicle, _ = start[m]
        x0[bench.state_names.index(f"{m}.path_length")] = path - velocities[m] * durations[m]
        x0[bench.state_names.index(f"{m}.fascicle_length")] = fascicle
    x0 = bench.tendon_equilibrium(x0)
    inputs = {f"{m}.path_velocity": [(total - durations[m], velocities[m])] for m in MUSCLES}  # 0 before
    end = nmsgen.simulate(bench, total, total / 8, x0=x0, inputs=inputs, rtol=1e-10, atol=1e-12).states[-1]
    r = np.array([velocities[m] for m in MUSCLES])
    changes = {}
    for m in MUSCLES:
        assert abs(end[bench.state_names.index(f"{m}.path_length")] - start[m][0]) < 1e-12
        changes[m] = bench.muscle(m, end, r)["tendon_force"] - start[m][2]
    return changes


def by_rule(arm, rule: str | None, hand_velocity) -> dict[str, float]:
    """Force change (N) each muscle transmits in the probe's moving state: its tendon force under
    the default rule, its fascicle force under "resting_fascicle" (what that rule transmits)."""
    model, parameters = arm
    probe = EndpointImpedance(model, "hand", parameters) if rule is None else \
        EndpointImpedance(model, "hand", parameters, tendon_rule=rule)
    moving = probe.moving(np.array(model.initial_state), np.asarray(hand_velocity, float))
    key = "contractile_force" if rule == "resting_fascicle" else "tendon_force"
    return {m: model.muscle(m, moving, parameters=parameters)[key] - rest(arm)[m][2] for m in MUSCLES}


UP, DOWN = np.array([0.0, SPEED]), np.array([0.0, -SPEED])


def test_bench_muscles_are_the_arms_muscles(arm, bench):
    # Same muscles: in equilibrium at the arm's path lengths the bench gives the arm's forces.
    x = np.zeros(bench.n_states)
    for m, (path, fascicle, _) in rest(arm).items():
        x[bench.state_names.index(f"{m}.path_length")] = path
        x[bench.state_names.index(f"{m}.fascicle_length")] = fascicle + 1e-3
    x = bench.tendon_equilibrium(x)
    for m, (_, fascicle, force) in rest(arm).items():
        assert bench.muscle(m, x)["tendon_force"] == pytest.approx(force, rel=1e-9, abs=1e-9)
        assert x[bench.state_names.index(f"{m}.fascicle_length")] == pytest.approx(fascicle, rel=1e-9)
    # Path velocity of a vertical hand movement, forearm horizontal, upper arm vertical (closed
    # form): only the forearm turns, q̇_s + q̇_e = v_y / forearm; V = −r (q̇_s + q̇_e).
    r = 0.06333333333333334
    assert path_velocities(arm, UP)["biarticular_flexor"] == pytest.approx(-r * SPEED / FOREARM, rel=1e-9)


def test_direct_simulation_reproduces_the_issue_and_has_settled(arm, bench):
    up, down = (direct(arm, bench, path_velocities(arm, v)) for v in (UP, DOWN))
    assert up["biarticular_flexor"] == pytest.approx(-129.6, abs=0.05)
    assert down["biarticular_flexor"] == pytest.approx(162.1, abs=0.05)
    longer = direct(arm, bench, path_velocities(arm, UP), scale=1.5)  # the transient has decayed
    assert longer["biarticular_flexor"] == pytest.approx(up["biarticular_flexor"], rel=1e-4)


def test_resting_fascicle_rule_is_the_issues_earlier_rule(arm):
    assert by_rule(arm, "resting_fascicle", UP)["biarticular_flexor"] == pytest.approx(-139.7, abs=0.05)
    assert by_rule(arm, "resting_fascicle", DOWN)["biarticular_flexor"] == pytest.approx(179.3, abs=0.05)


@pytest.mark.parametrize("hand", [UP, DOWN, SPEED * np.array([0.6, 0.8]), SPEED * np.array([-0.8, 0.6])],
                         ids=["up", "down", "up-right", "up-left"])
def test_default_rule_matches_the_direct_simulation_per_muscle(arm, bench, hand):
    reference = direct(arm, bench, path_velocities(arm, hand))
    default, earlier = by_rule(arm, None, hand), by_rule(arm, "resting_fascicle", hand)
    for m in MUSCLES:
        if abs(reference[m]) < 10.0:
            # Inactive muscles (pattern C activates only the biarticulars): passive forces of a
            # few newtons (a shortening one goes slack and loses its 0.1 N), compared absolutely;
            # the 8-s ramp leaves ~1 mN of transient.
            assert default[m] == pytest.approx(reference[m], abs=0.01)
            continue
        assert default[m] == pytest.approx(reference[m], rel=TOLERANCE)
        assert abs(default[m] - reference[m]) < 0.1 * abs(earlier[m] - reference[m])
        assert abs(earlier[m] - reference[m]) > 0.05 * abs(reference[m])  # the earlier rule: 8–11 % off


def hand_force(arm, changes: dict[str, float]) -> np.ndarray:
    """Restoring-force change at the hand (N) of muscle force changes: J⁻ᵀ Σ r ΔF."""
    model, parameters = arm
    values = dict(zip(model.parameters, parameters))
    torque = np.array([sum(values.get(f"{m}.{joint}.moment_arm", 0.0) * changes[m] for m in MUSCLES)
                       for joint in model.coordinates])
    _, _, jacobian = model.point("hand", model.initial_state, parameters)
    return np.linalg.solve(jacobian.T, torque)


@pytest.mark.parametrize("hand", [UP, SPEED * np.array([-0.8, 0.6])], ids=["up", "up-left"])
def test_measured_viscous_force_matches_the_direct_simulation(arm, bench, hand):
    model, parameters = arm
    x0 = np.array(model.initial_state)
    reference = hand_force(arm, direct(arm, bench, path_velocities(arm, hand)))
    forces = {}
    for rule in ("force_balance", "resting_fascicle"):
        probe = EndpointImpedance(model, "hand", parameters, tendon_rule=rule)
        forces[rule] = probe.restoring_force(probe.moving(x0, hand)) - probe.restoring_force(probe.equilibrate(x0))
    error = np.linalg.norm(forces["force_balance"] - reference)
    assert error < TOLERANCE * np.linalg.norm(reference)
    assert np.linalg.norm(forces["resting_fascicle"] - reference) > 0.05 * np.linalg.norm(reference)


@pytest.mark.parametrize("pattern", ["A", "C"])
def test_exact_viscosity_matches_the_direct_simulation_at_small_speeds(pattern):
    """The one-sided Jacobian is the limit of (force change)/(speed): from direct simulations at
    0.25 and 0.5 mm/s, extrapolated linearly to zero speed (Richardson), in four directions.
    Pattern A (5 % activation, soft tendon) is where the two rules differ most (9–26 %)."""
    arm = set_iv().model, set_iv().parameters[pattern]
    bench = make_bench(arm)
    model, parameters = arm
    x0 = np.array(model.initial_state)
    for direction in (np.array([0.0, 1.0]), np.array([0.0, -1.0]), np.array([-0.8, 0.6]), np.array([0.6, 0.8])):
        # Slow movements load the tendons less, so they settle more slowly: ramps four times longer.
        slopes = [hand_force(arm, direct(arm, bench, path_velocities(arm, s * direction), scale=4.0)) / s
                  for s in (2.5e-4, 5e-4)]
        reference = 2 * slopes[0] - slopes[1]
        default = -EndpointImpedance(model, "hand", parameters).viscosity_jacobian(x0, direction) @ direction
        earlier = -EndpointImpedance(model, "hand", parameters, tendon_rule="resting_fascicle") \
            .viscosity_jacobian(x0, direction) @ direction
        assert np.linalg.norm(default - reference) < TOLERANCE * np.linalg.norm(reference)
        assert np.linalg.norm(earlier - reference) > 0.05 * np.linalg.norm(reference)


def test_both_rules_share_the_stiffness(arm):
    model, parameters = arm
    x0 = np.array(model.initial_state)
    a = EndpointImpedance(model, "hand", parameters).stiffness_jacobian(x0)
    b = EndpointImpedance(model, "hand", parameters, tendon_rule="resting_fascicle").stiffness_jacobian(x0)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9)


def test_unknown_tendon_rule_is_one_clear_error(arm):
    model, parameters = arm
    with pytest.raises(ModelError, match="tendon_rule: unknown rule 'resting'; choose one of force_balance"):
        EndpointImpedance(model, "hand", parameters, tendon_rule="resting")


# -- non-equilibrium states (issue 8, finding 14) ---------------------------------------------------

@pytest.fixture(scope="module")
def set_iii():
    variant = preflex.solve_patterns(nmsgen.build(with_muscle_properties(load_spec(bundled_spec("preflex_arm")), "III")))
    return variant.model, variant.parameters["C"]


def off_equilibrium(model) -> np.ndarray:
    x = np.array(model.initial_state)
    x[0] += np.radians(20.0)  # the pattern holds 90°/90°; 20° away gravity and muscles do not balance
    return x


def test_impedance_at_a_non_equilibrium_state_warns(set_iii):
    model, parameters = set_iii
    probe = EndpointImpedance(model, "hand", parameters)
    x = off_equilibrium(model)
    # The state really is far from equilibrium: it accelerates (independent check: forward dynamics).
    assert np.abs(model.forward_dynamics(x, parameters=parameters)[2:4]).max() > 1.0
    with pytest.warns(ImpedanceWarning) as caught:
        measured = probe.stiffness_by_displacement(x)
    assert measured.residual > 0.9  # the finding: a fit explaining nothing
    text = [str(w.message) for w in caught]
    assert any("not in static equilibrium" in t and "joint accelerations shoulder" in t and "rad/s²" in t
               for t in text)
    assert any(f"relative residual of {measured.residual:.4f}" in t for t in text)
    for method in (probe.stiffness_jacobian, probe.viscosity_by_velocity):
        with pytest.warns(ImpedanceWarning, match="not in static equilibrium"):
            method(x)
    with pytest.warns(ImpedanceWarning, match="viscosity_jacobian: the probed state is not in static equilibrium"):
        probe.viscosity_jacobian(x, np.array([1.0, 0.0]))


def test_impedance_at_an_equilibrium_state_is_silent(set_iii, arm):
    for model, parameters in (set_iii, arm):
        probe = EndpointImpedance(model, "hand", parameters)
        x0 = np.array(model.initial_state)
        assert probe.imbalance(x0).relative < 1e-9
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            probe.stiffness_by_displacement(x0)
            probe.viscosity_by_velocity(x0, count=8)
            probe.stiffness_jacobian(x0)
            probe.viscosity_jacobian(x0, np.array([0.0, 1.0]))


def test_no_viscosity_is_a_zero_reading_not_a_failed_fit():
    # Set I (constant force): moving forces are only the velocity products, even in the velocity;
    # the fit is zero with residual 1, reported as zero without a warning.
    spec = with_muscle_properties(load_spec(bundled_spec("preflex_arm")), "I")
    variant = preflex.solve_patterns(nmsgen.build(spec))
    probe = EndpointImpedance(variant.model, "hand", variant.parameters["A"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        measured = probe.viscosity_by_velocity(np.array(variant.model.initial_state))
    assert measured.residual > 0.99 and np.abs(measured.matrix).max() < 1e-9
