"""A muscle whose insertion is a MovingPathPoint (x a natural cubic spline of the joint angle,
y linear in it), through the whole pipeline (nmsgen.build).

Independent checks: the path length equals a numpy evaluation of the same geometry (the spline
solved here from its knots with numpy's linear algebra, the lever's rotation written out), and
the moment arm equals −∂L/∂q by central differences of the compiled length.
"""
from __future__ import annotations

import numpy as np
import pytest

import nmsgen

from path_specs import lever_spec

KNOTS_X = [-2.0, -1.0, 0.0, 1.0]
KNOTS_Y = [0.15, 0.18, 0.2, 0.19]
SLOPE, INTERCEPT = 0.01, 0.02
ORIGIN = np.array([0.0, 0.12])

SPEC = lever_spec("moving_lever") + f"""path = [ {{ segment = "bench", position = [{ORIGIN[0]}, {ORIGIN[1]}] }},
  {{ segment = "lever", kind = "moving", coordinate = "pivot", \
x = {{ type = "natural_cubic_spline", x = {KNOTS_X}, y = {KNOTS_Y} }}, \
y = {{ type = "linear", slope = {SLOPE}, intercept = {INTERCEPT} }}, z = {{ type = "constant", value = 0.0 }} }} ]
"""


def natural_spline(xs: list[float], ys: list[float], t: float) -> float:
    """The natural cubic spline through (xs, ys) at xs[0] ≤ t ≤ xs[-1] (second derivatives
    zero at the ends), from the tridiagonal system for the knots' second derivatives."""
    x, y = np.array(xs), np.array(ys)
    h = np.diff(x)
    n = len(x)
    a = np.zeros((n, n))
    b = np.zeros(n)
    a[0, 0] = a[-1, -1] = 1.0
    for i in range(1, n - 1):
        a[i, i - 1], a[i, i], a[i, i + 1] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        b[i] = 6 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    m = np.linalg.solve(a, b)
    i = min(int(np.searchsorted(x, t, side="right")) - 1, n - 2)
    s, e = t - x[i], x[i + 1] - t
    return float(m[i] * e ** 3 / (6 * h[i]) + m[i + 1] * s ** 3 / (6 * h[i])
                 + (y[i] / h[i] - m[i] * h[i] / 6) * e + (y[i + 1] / h[i] - m[i + 1] * h[i] / 6) * s)


def expected_length(q: float) -> float:
    local = np.array([natural_spline(KNOTS_X, KNOTS_Y, q), SLOPE * q + INTERCEPT])
    rotation = np.array([[np.cos(q), -np.sin(q)], [np.sin(q), np.cos(q)]])
    return float(np.linalg.norm(rotation @ local - ORIGIN))


@pytest.fixture(scope="module")
def model():
    return nmsgen.build(nmsgen.parse_spec(SPEC, "moving.toml"), fold_parameters=True)


def length_and_arm(model, q: float) -> tuple[float, float]:
    schema = model.muscle_schema("m")
    out = model.muscle("m", model.state_vector({"pivot": q}, {"pivot": 0.0}))
    return out[schema.path_length], schema.moment_arm_values(out, model.coordinates)[0]


@pytest.mark.parametrize("q", [-1.9, -1.3, -1.0, -0.45, 0.0, 0.3, 0.95])
def test_moving_point_length_matches_numpy_and_moment_arm_is_minus_dl_dq(model, q):
    length, arm = length_and_arm(model, q)
    assert length == pytest.approx(expected_length(q), abs=1e-12)
    h = 1e-6
    derivative = (length_and_arm(model, q + h)[0] - length_and_arm(model, q - h)[0]) / (2 * h)
    assert arm == pytest.approx(-derivative, abs=1e-8)
    numpy_derivative = (expected_length(q + h) - expected_length(q - h)) / (2 * h)
    assert arm == pytest.approx(-numpy_derivative, abs=1e-8)
