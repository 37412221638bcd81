"""The initial-state check's double-precision evaluator against Python's math on the same formulas,
and its overflow rule: an exponential or non-integer power that is not finite in double precision
makes the expression not finite, even where SymPy's exact numbers (or a later division) would
give a finite value."""
from __future__ import annotations

import math

import pytest
import sympy

from nmsgen.symbolic.double_evaluation import DoubleEvaluation

x, y = sympy.symbols("x y", real=True)


@pytest.mark.parametrize("expression,expected", [
    (x**2 * sympy.sin(y) + sympy.exp(-x) / (1 + y), 1.3**2 * math.sin(-0.4) + math.exp(-1.3) / 0.6),
    (sympy.sqrt(x) * sympy.log(x + 2) - sympy.tanh(y), math.sqrt(1.3) * math.log(3.3) - math.tanh(-0.4)),
    (sympy.Piecewise((x, y > 0), (2 * x + y, True)), 2 * 1.3 - 0.4),
    (sympy.atan2(y, x) + sympy.Abs(y) + sympy.Max(x, y), math.atan2(-0.4, 1.3) + 0.4 + 1.3),
    (x ** sympy.Rational(3, 2) + sympy.pi, 1.3**1.5 + math.pi),
])
def test_values_equal_math(expression, expected):
    evaluation = DoubleEvaluation({x: 1.3, y: -0.4})
    assert evaluation.value(expression) == pytest.approx(expected, rel=1e-15)
    assert evaluation.finite(expression)


def test_an_overflowing_exponential_or_power_is_not_finite():
    evaluation = DoubleEvaluation({x: 800.0, y: 2.0})
    assert not evaluation.finite(1 / (1 + sympy.exp(x)))    # 0 in double, but exp(800) overflowed
    assert not evaluation.finite(sympy.Piecewise((sympy.exp(x), y < 0), (y, True)))  # an untaken branch too
    assert not evaluation.finite(sympy.sqrt(-y))              # complex
    assert not evaluation.finite(y ** (2 * x))                # 2^1600
    assert evaluation.finite(y ** (x / 2)) and evaluation.value(y ** (x / 2)) == 2.0**400
