"""Conditional path points and a wrap cylinder through the whole pipeline (nmsgen.build), on a
one-joint lever with a De Groote muscle.

Independent checks: away from a conditional point's transitions the length is the polyline
through the active points (numpy); a cylinder about the joint axis gives the closed form
L = t_P + t_Q + R (|Δφ| − α_P − α_Q) (t = √(ρ² − R²), α = acos(R/ρ)) when the straight line
would cross it, else the straight distance; everywhere (transitions included) the moment arm
equals −∂L/∂q by central differences of the compiled length.
"""
from __future__ import annotations

import numpy as np
import pytest

import nmsgen
from nmsgen.muscle.pathways import CONDITIONAL_TRANSITION

from path_specs import lever_spec

BASE = lever_spec("path_lever")
ORIGIN = np.array([0.0, 0.12])
VIA = np.array([0.05, 0.02])
INSERTION = np.array([0.2, 0.03])
RANGE = (-1.2, -0.8)
RADIUS = 0.02
PATHS = {
    "conditional": f"""path = [ {{ segment = "bench", position = [0.0, 0.12] }}, \
{{ segment = "bench", kind = "conditional", coordinate = "pivot", range = [{RANGE[0]}, {RANGE[1]}], \
position = [0.05, 0.02] }}, {{ segment = "lever", position = [0.2, 0.03] }} ]
""",
    "wrap": f"""path = [ {{ segment = "bench", position = [0.0, 0.12] }}, {{ segment = "lever", position = [0.2, 0.03] }} ]
wrap = [ {{ kind = "cylinder", segment = "bench", radius = {RADIUS}, length = 0.2, location = [0.0, 0.0, 0.0] }} ]
""",
}


def insertion(q: float) -> np.ndarray:
    return np.array([[np.cos(q), -np.sin(q)], [np.sin(q), np.cos(q)]]) @ INSERTION


def conditional_length(q: float) -> float:
    end = insertion(q)
    if RANGE[0] < q < RANGE[1]:
        return float(np.linalg.norm(VIA - ORIGIN) + np.linalg.norm(end - VIA))
    return float(np.linalg.norm(end - ORIGIN))


def wrapped_length(q: float) -> float:
    p, e = ORIGIN, insertion(q)
    turn = abs(np.arctan2(p[0] * e[1] - p[1] * e[0], p @ e))
    alphas = np.arccos(RADIUS / np.linalg.norm(p)) + np.arccos(RADIUS / np.linalg.norm(e))
    if turn <= alphas:
        return float(np.linalg.norm(e - p))
    tangents = np.sqrt(p @ p - RADIUS ** 2) + np.sqrt(e @ e - RADIUS ** 2)
    return float(tangents + RADIUS * (turn - alphas))


EXPECTED = {"conditional": conditional_length, "wrap": wrapped_length}


@pytest.fixture(scope="module", params=list(PATHS))
def case(request):
    spec = nmsgen.parse_spec(BASE + PATHS[request.param], f"{request.param}.toml")
    return request.param, nmsgen.build(spec, fold_parameters=True)


def length_and_arm(model, q: float) -> tuple[float, float]:
    schema = model.muscle_schema("m")
    out = model.muscle("m", model.state_vector({"pivot": q}, {"pivot": 0.0}))
    return out[schema.path_length], schema.moment_arm_values(out, model.coordinates)[0]


EDGE = CONDITIONAL_TRANSITION / 2
ANGLES = [-2.5, -1.6, -1.3, RANGE[0] - EDGE / 2, RANGE[0] + EDGE / 3, -1.0, -0.9, RANGE[1] - EDGE / 2, -0.5, 0.3,
          0.8, 1.5, 2.4]


@pytest.mark.parametrize("q", ANGLES)
def test_length_matches_an_independent_evaluation_and_moment_arm_is_minus_dl_dq(case, q):
    kind, model = case
    length, arm = length_and_arm(model, q)
    if kind == "wrap" or min(abs(q - RANGE[0]), abs(q - RANGE[1])) > EDGE:
        assert length == pytest.approx(EXPECTED[kind](q), abs=1e-12)
    h = 1e-7
    derivative = (length_and_arm(model, q + h)[0] - length_and_arm(model, q - h)[0]) / (2 * h)
    assert arm == pytest.approx(-derivative, abs=1e-6)


def test_a_conditional_point_switches_smoothly_between_the_two_paths():
    """Across a transition the length is a blend (1 − w) L_without + w L_with whose weight w rises
    monotonically from 0 to 1 over the documented width."""
    model = nmsgen.build(nmsgen.parse_spec(BASE + PATHS["conditional"], "c.toml"), fold_parameters=True)
    weights = []
    for q in np.linspace(RANGE[0] - EDGE, RANGE[0] + EDGE, 21):
        end = insertion(q)
        without = np.linalg.norm(end - ORIGIN)
        with_point = np.linalg.norm(VIA - ORIGIN) + np.linalg.norm(end - VIA)
        weights.append((length_and_arm(model, q)[0] - without) / (with_point - without))
    assert weights[0] == pytest.approx(0.0, abs=1e-9) and weights[-1] == pytest.approx(1.0, abs=1e-9)
    assert np.all(np.diff(weights) >= -1e-12) and 0.2 < weights[10] < 0.8


def planar_over_circle(p: np.ndarray, e: np.ndarray) -> float:
    """The closed form of a planar segment over the circle of RADIUS at the origin (module doc)."""
    turn = abs(np.arctan2(p[0] * e[1] - p[1] * e[0], p @ e))
    alphas = np.arccos(RADIUS / np.linalg.norm(p)) + np.arccos(RADIUS / np.linalg.norm(e))
    if turn <= alphas:
        return float(np.linalg.norm(e - p))
    return float(np.sqrt(p @ p - RADIUS ** 2) + np.sqrt(e @ e - RADIUS ** 2) + RADIUS * (turn - alphas))


BEYOND = np.array([-0.15, -0.01])     # a third point on the lever: the segment to it crosses the cylinder


@pytest.mark.parametrize("between", [[0, 1], [1, 2], [0, 2]])
def test_a_wrap_applies_only_to_the_segments_between_its_points(between):
    """Three points, a cylinder at the pivot that the second segment always crosses: each segment
    is wrapped exactly when both its points lie in ``between``."""
    text = BASE + (f'path = [ {{ segment = "bench", position = [0.0, 0.12] }}, {{ segment = "lever", position = [0.2, 0.03] }}, '
                   f'{{ segment = "lever", position = [{BEYOND[0]}, {BEYOND[1]}] }} ]\n'
                   f'wrap = [ {{ kind = "cylinder", segment = "bench", radius = {RADIUS}, length = 0.2, '
                   f'between = {between} }} ]\n')
    model = nmsgen.build(nmsgen.parse_spec(text, "between.toml"), fold_parameters=True)
    first, last = between
    assert planar_over_circle(INSERTION, BEYOND) > np.linalg.norm(BEYOND - INSERTION) + 1e-4
    for q in (-2.5, -1.3, 0.3, 1.5):
        points = [ORIGIN, insertion(q), insertion(q) + (BEYOND - INSERTION) @ np.array(
            [[np.cos(q), np.sin(q)], [-np.sin(q), np.cos(q)]])]
        expected = sum(planar_over_circle(a, b) if first <= k and k + 1 <= last else float(np.linalg.norm(b - a))
                       for k, (a, b) in enumerate(zip(points, points[1:])))
        assert length_and_arm(model, q)[0] == pytest.approx(expected, abs=1e-12)
