"""The double-precision evaluation behind the initial-state check
(:class:`nmsgen.symbolic.double_evaluation.DoubleEvaluation`): values against the same formulas in Python floats, each shared subexpression
evaluated once (an expression whose tree has 2⁶⁰ paths returns at once), overflows and complex
values reported as not finite, Piecewise branches chosen by their conditions."""
from __future__ import annotations

import math

import pytest
import sympy

from nmsgen.symbolic.double_evaluation import DoubleEvaluation


def _in_double(expression, values) -> tuple[float, bool]:
    """(value, finite) of ``expression`` at ``values``, as check_initial_state asks them."""
    evaluation = DoubleEvaluation(values)
    return evaluation.value(sympy.sympify(expression)), evaluation.finite(expression)

x, y = sympy.symbols("x y", real=True)


def test_values_equal_python_floats():
    expression = sympy.exp(-x**2 / 2) * sympy.sqrt(1 + y**2) + sympy.tanh(x - y) * sympy.cos(3 * x) + sympy.Abs(y)
    value, finite = _in_double(expression, {x: sympy.Float(0.3), y: sympy.Float(-1.7)})
    expected = math.exp(-0.3**2 / 2) * math.sqrt(1 + 1.7**2) + math.tanh(0.3 + 1.7) * math.cos(0.9) + 1.7
    assert finite and value == pytest.approx(expected, rel=1e-15)


def test_shared_subexpressions_are_evaluated_once():
    expression = x
    for _ in range(60):  # each level uses the previous one twice: 2^60 paths through the tree
        expression = sympy.sin(expression) * sympy.cos(expression) + expression
    expected = 0.2
    for _ in range(60):
        expected = math.sin(expected) * math.cos(expected) + expected
    value, finite = _in_double(expression, {x: sympy.Float(0.2)})
    assert finite and value == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("expression, values", [
    (1 + sympy.exp(x) * y, {x: 800.0, y: 0.0}),                        # exp(800) overflows, even times zero
    (sympy.sqrt(x - 1) * y + 1, {x: 0.5, y: 0.0}),                      # a complex power, even times zero
    ((x**2 + 1) * y / (x**2 + 2), {x: 1e200, y: 1.0}),                 # x² overflows: inf / inf
    (sympy.log(x), {x: 0.0}),
    (x + y, {x: 1.0}),                                                   # y has no value
])
def test_not_finite_in_double(expression, values):
    assert not _in_double(expression, {k: sympy.Float(v) for k, v in values.items()})[1]


def test_piecewise_takes_the_branch_whose_condition_holds():
    expression = sympy.Piecewise((x**2, x < 0), (sympy.sqrt(x), sympy.And(x >= 0, x < 4)), (2 + 0 * x, True))
    for point, expected in ((-3.0, 9.0), (2.25, 1.5), (7.0, 2.0)):
        value, finite = _in_double(expression, {x: sympy.Float(point)})
        assert value == expected
    # sqrt(x) of the untaken branch is complex at x = −3: every fractional power must be finite.
    assert not _in_double(expression, {x: sympy.Float(-3.0)})[1]
    assert _in_double(expression, {x: sympy.Float(2.25)})[1]


def test_other_logical_functions_choose_branches_too():
    expression = sympy.Piecewise((x, sympy.Xor(x > 0, x > 1)), (-x, True))  # Xor: evaluated by SymPy
    assert _in_double(expression, {x: sympy.Float(0.5)}) == (0.5, True)
    assert _in_double(expression, {x: sympy.Float(2.0)}) == (-2.0, True)
