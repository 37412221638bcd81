"""The one RK4 step (nmsgen.stepping.rk4_step) against closed forms: on ẋ = λx a step multiplies x
by the degree-4 Taylor polynomial of e^{λh}; on ẋ = g(t) it is Simpson's rule, exact for cubics
(∫₀ʰ 3t² dt = h³) and not for quartics (Simpson's error −h⁵/120 on ∫₀ʰ t⁴ dt); the same step over
CasADi SX, MX and NumPy gives the same numbers."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from nmsgen.stepping import rk4_step


@given(st.floats(-3.0, 3.0), st.floats(1e-3, 0.5), st.floats(-10.0, 10.0))
def test_a_linear_step_is_the_fourth_order_taylor_polynomial(lam, h, x):
    z = lam * h
    expected = x * (1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)
    assert rk4_step(lambda c, y: lam * y, x, h) == pytest.approx(expected, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("h", [0.1, 0.7, 2.0])
def test_a_time_rate_is_simpsons_rule(h):
    assert rk4_step(lambda c, y: 3 * (c * h) ** 2, 1.0, h) == pytest.approx(1.0 + h**3, rel=1e-14)
    quartic = rk4_step(lambda c, y: (c * h) ** 4, 0.0, h)
    assert quartic - h**5 / 5 == pytest.approx(h**5 / 120, rel=1e-12)


def test_a_given_first_stage_replaces_the_rate_at_the_start():
    calls = []

    def rate(c, y):
        calls.append(c)
        return -y

    assert rk4_step(rate, 2.0, 0.1, k1=-2.0) == rk4_step(lambda c, y: -y, 2.0, 0.1)
    assert calls == [0.5, 0.5, 1.0]


def test_symbolic_and_numeric_steps_agree():
    a = np.array([[0.0, 1.0], [-4.0, -0.3]])
    x0, h = np.array([0.2, -1.0]), 0.05
    numeric = rk4_step(lambda c, y: a @ y, x0, h)
    for symbol in (ca.SX, ca.MX):
        x, step = symbol.sym("x", 2), symbol.sym("h")
        function = ca.Function("step", [x, step], [rk4_step(lambda c, y: ca.mtimes(ca.DM(a), y), x, step)])
        assert np.allclose(np.array(function(x0, h)).ravel(), numeric, rtol=1e-15, atol=1e-15)
