"""The preflex study (Brown & Loeb 2000, section 3): patterns, simulations, impedance, claims."""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen
from nmsgen.analyses.impedance import EndpointImpedance, directions
from nmsgen.studies import preflex

from conftest import compiled_bundled, preflex_variants


@pytest.fixture(scope="module")
def study():
    variants = preflex_variants()
    return variants, preflex.evaluate_claims(variants)


def closed_form_a_min() -> float:
    """Holding torque 0.9 g N m over one muscle's torque at full activation, r F0 FL(0.9)."""
    fl = math.exp(-abs((0.9 ** 2.30 - 1) / 1.26) ** 1.62)  # feline slow FL at 0.9 L0
    return 0.9 * 9.81 / (0.19 * 1000.0 * fl)


def test_patterns_hold_the_posture_and_follow_the_chapter_definitions(study):
    variants, _ = study
    for name in preflex.SETS + preflex.EXTRA_SETS:
        variant = variants[name]
        a = variant.a_min["A"]
        assert a == pytest.approx(closed_form_a_min(), rel=2e-3)           # about 5 %, as the chapter says
        assert max(variant.residual.values()) < 1e-9                         # static equilibrium, N m
        A, B, C, D, E = (variant.activations[p] for p in "ABCDE")
        assert {m for m, v in A.items() if v > 0} == {"biarticular_flexor"}
        assert {m for m, v in B.items() if v > 0} == {"shoulder_flexor", "elbow_flexor"}
        assert B["shoulder_flexor"] == pytest.approx(B["elbow_flexor"])
        assert C["biarticular_flexor"] == pytest.approx(0.70 + variant.a_min["C"] / 2)
        assert C["biarticular_extensor"] == pytest.approx(0.70 - variant.a_min["C"] / 2)
        for flexor, extensor in (("shoulder_flexor", "shoulder_extensor"), ("elbow_flexor", "elbow_extensor")):
            assert D[flexor] - D[extensor] == pytest.approx(variant.a_min["D"])
            assert D[flexor] + D[extensor] == pytest.approx(1.40)
        assert all(E[m] == pytest.approx(0.35 + variant.a_min["E"] / 4) for m in preflex.FLEXORS)
        assert all(E[m] == pytest.approx(0.35 - variant.a_min["E"] / 4) for m in preflex.EXTENSORS)
        volumes = [preflex.volume(variant.activations[p], variant.model) for p in "CDE"]
        assert volumes == pytest.approx([volumes[0]] * 3, rel=1e-12)          # same activated volume
        for p in "BCDE":
            assert variant.a_min[p] == pytest.approx(a, rel=1e-6)


def test_row_I_equals_a_rigid_body_simulation_with_constant_torques(study):
    variants, _ = study
    skeleton = compiled_bundled("chapter_arm")
    holding = 0.9 * 9.81  # closed form, independent of the muscle code
    for direction, (cx, cy) in preflex.DIRECTIONS.items():
        schedule = {"recoil.x": [(0.0, 2000.0 * cx), (0.01, 0.0)], "recoil.y": [(0.0, 2000.0 * cy), (0.01, 0.0)],
                    "shoulder.torque": holding, "elbow.torque": holding}
        reference = nmsgen.simulate(skeleton, 0.1, 0.01, inputs=schedule, rtol=1e-10, atol=1e-12).point_path("hand")
        for pattern in preflex.PATTERNS:
            assert np.abs(variants["I"].hand[(pattern, direction)] - reference).max() < 1e-6


def test_unperturbed_arm_stays_still_in_every_pattern_and_set(study):
    variants, _ = study
    for name in preflex.SETS + preflex.EXTRA_SETS:
        for pattern in preflex.PATTERNS:
            assert variants[name].still[pattern] <= 1e-6


def test_tendon_version_starts_in_equilibrium_and_runs_every_direction(study):
    variants, _ = study
    variant = variants["IV"]
    x0 = np.array(variant.model.initial_state)
    for pattern in preflex.PATTERNS:
        xdot = variant.model.forward_dynamics(x0, parameters=variant.parameters[pattern])
        assert np.abs(xdot).max() < 1e-6
        residual = variant.model.functions["tendon_equilibrium"](x0, np.zeros(len(variant.model.inputs)),
                                                                  variant.parameters[pattern])
        assert np.abs(np.array(residual)).max() < 1e-8
        for direction in preflex.DIRECTIONS:
            states = variant.states[(pattern, direction)]
            assert states.shape == (11, variant.model.n_states) and np.all(np.isfinite(states))


@pytest.mark.parametrize("name", ["III", "IV"])
def test_measured_stiffness_converges_to_the_jacobian(study, name):
    variants, _ = study
    variant = variants[name]
    probe = EndpointImpedance(variant.model, "hand", variant.parameters["D"])
    x0 = np.array(variant.model.initial_state)
    exact = probe.stiffness_jacobian(x0)
    errors = [np.abs(probe.stiffness_by_displacement(x0, d).matrix - exact).max() for d in (0.01, 0.005, 0.0025)]
    assert errors[0] < 0.05 * np.abs(exact).max()          # 1 cm: within the curvature error
    assert errors[2] < errors[1] < errors[0]                # and it shrinks with the displacement
    assert errors[2] < 0.3 * errors[0]


@pytest.mark.parametrize("name", ["III", "IV"])
def test_measured_viscosity_converges_to_the_one_sided_jacobian_per_direction(study, name):
    variants, _ = study
    variant = variants[name]
    probe = EndpointImpedance(variant.model, "hand", variant.parameters["E"])
    x0 = np.array(variant.model.initial_state)
    still = probe.restoring_force(probe.equilibrate(x0))
    for direction in directions(8):
        exact = -probe.viscosity_jacobian(x0, direction) @ direction
        errors = []
        for speed in (0.1, 0.01, 0.001):
            measured = (probe.restoring_force(probe.moving(x0, speed * direction)) - still) / speed
            errors.append(np.linalg.norm(measured - exact))
        assert errors[2] < errors[1] < errors[0]
        assert errors[2] < 1e-2 * np.linalg.norm(exact)


def test_exact_stiffness_of_constant_force_is_the_gravity_term_only(study):
    variants, _ = study
    data = variants["I"].impedance["A"]
    assert data["stiffness_ellipse_without_gravity"].zero
    assert data["viscosity_ellipse"].zero


# The claims of section 3.4, with the measures and thresholds of preflex.CLAIMS (fixed before the
# results were seen). Claims our model does not reproduce are strict xfails: they document the
# failure and turn red if the model ever starts to reproduce them.
NOT_REPRODUCED = {
    "rows_I_II": "FL changes the 100 ms hand excursion by up to ~25 % (the excursions are large)",
    "row_III_stops": "III-C (biarticular coactivation) barely slows horizontal recoils; the hand still moves at 100 ms",
    "row_IV_like_III": "tendons change the excursion by up to ~28 % in some pattern/direction",
}


@pytest.mark.parametrize("claim", list(preflex.CLAIMS))
def test_claim(study, claim):
    _, claims = study
    if claim in NOT_REPRODUCED:
        if not claims[claim]["holds"]:
            pytest.xfail(f"not reproduced: {NOT_REPRODUCED[claim]} ({claims[claim]['numbers']})")
        pytest.fail(f"claim now reproduced ({claims[claim]['numbers']}): update NOT_REPRODUCED and the note")
    assert claims[claim]["holds"], claims[claim]["numbers"]


def test_outputs_are_written(study, tmp_path):
    import csv
    import json

    from nmsgen.studies.preflex_output import write

    variants, _ = study
    report = write(preflex.PreflexResults(variants=variants, timings={"total": 1.0}), tmp_path).read_text()
    for claim, _ in preflex.CLAIMS.values():
        assert claim in report
    for stem in ("preflex_fig_10_13A_hand_paths", "preflex_fig_10_13B_stick_figures", "preflex_fig_10_14_impedance",
                 "preflex_operating_points"):
        assert (tmp_path / f"{stem}.png").stat().st_size > 20_000 and (tmp_path / f"{stem}.svg").is_file()
    rows = list(csv.DictReader((tmp_path / "preflex_trajectories.csv").open()))
    assert len(rows) == 5 * 5 * 3 * 11  # sets incl. FV-only x patterns x directions x times
    results = json.loads((tmp_path / "preflex_results.json").read_text())
    assert len(results["impedance"]) == 20
    assert results["patterns"]["III"]["C"]["activated_volume"] == pytest.approx(
        results["patterns"]["III"]["E"]["activated_volume"])
