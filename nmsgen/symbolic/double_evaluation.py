"""SymPy expressions evaluated in double precision, as the generated code evaluates them.

:class:`nmsgen.symbolic.double_evaluation.DoubleEvaluation` walks expressions once (shared
subexpressions once, across expressions too), in Python floats: an overflow gives ``inf`` or ``nan`` where SymPy's own
numbers would not overflow, and it reports whether any exponential or non-integer power on the
way was not finite — what :func:`nmsgen.symbolic.model.check_initial_state` asks of the muscle
forces, M and f. Substituting the numbers and calling ``evalf`` costs about the size of the
expression for every such part; this is one pass. Nodes it does not know are evaluated by SymPy
with their arguments' values.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping

import sympy


def _power(base: float, exponent: float) -> float:
    try:
        value = base ** exponent
    except ZeroDivisionError:
        return math.inf
    except OverflowError:
        return math.inf
    return value.real if isinstance(value, complex) and value.imag == 0 else (math.nan if isinstance(value, complex)
                                                                             else value)


def _guarded(function: Callable[[float], float]) -> Callable[..., float]:
    def call(*arguments: float) -> float:
        try:
            return function(*arguments)
        except OverflowError:
            return math.inf
        except (ValueError, ZeroDivisionError):
            return math.nan
    return call


_FUNCTIONS: Mapping[type, Callable[..., float]] = {
    sympy.exp: _guarded(math.exp), sympy.log: _guarded(math.log), sympy.sin: _guarded(math.sin),
    sympy.cos: _guarded(math.cos), sympy.tan: _guarded(math.tan), sympy.tanh: _guarded(math.tanh),
    sympy.sinh: _guarded(math.sinh), sympy.cosh: _guarded(math.cosh), sympy.asin: _guarded(math.asin),
    sympy.acos: _guarded(math.acos), sympy.atan: _guarded(math.atan), sympy.atan2: _guarded(math.atan2),
    sympy.Abs: abs, sympy.sign: lambda x: math.copysign(1.0, x) if x else 0.0,
    sympy.Max: lambda *a: max(a), sympy.Min: lambda *a: min(a),
}
_RELATIONS: Mapping[type, Callable[[float, float], bool]] = {
    sympy.StrictLessThan: lambda a, b: a < b, sympy.LessThan: lambda a, b: a <= b,
    sympy.StrictGreaterThan: lambda a, b: a > b, sympy.GreaterThan: lambda a, b: a >= b,
    sympy.Equality: lambda a, b: a == b, sympy.Unequality: lambda a, b: a != b,
}


class DoubleEvaluation:
    """Values of expressions at ``values`` (symbol → number) in double precision."""

    def __init__(self, values: Mapping[sympy.Basic, float]) -> None:
        self.memo: dict[sympy.Basic, float] = {key: float(value) for key, value in values.items()}
        # Nodes with an exponential or non-integer power below them that is not finite.
        self.overflowed: set[sympy.Basic] = set()

    def assign(self, symbol: sympy.Symbol, value: float) -> None:
        """Give ``symbol`` the number ``value``."""
        self.memo[symbol] = float(value)

    def finite(self, expression: sympy.Basic) -> bool:
        """Whether ``expression`` and every exponential and non-integer power in it is finite."""
        expression = sympy.sympify(expression)
        return math.isfinite(self.value(expression)) and expression not in self.overflowed

    def value(self, node: sympy.Basic) -> float:
        found = self.memo.get(node)
        if found is not None:
            return found
        # Post-order without recursion (expressions are deep).
        stack = [(node, False)]
        while stack:
            current, expanded = stack.pop()
            if current in self.memo:
                continue
            children = self._children(current)
            if not expanded and any(child not in self.memo for child in children):
                stack.append((current, True))
                stack.extend((child, False) for child in children if child not in self.memo)
                continue
            self.memo[current] = self._combine(current, [self.memo[child] for child in children])
            if any(child in self.overflowed for child in children):
                self.overflowed.add(current)
        return self.memo[node]

    @staticmethod
    def _children(node: sympy.Basic) -> tuple:
        if isinstance(node, sympy.Piecewise):
            return tuple(part for pair in node.args for part in pair)
        if node.is_Atom:
            return ()
        return node.args

    def _combine(self, node: sympy.Basic, arguments: list[float]) -> float:
        if node.is_Number or node.is_NumberSymbol:
            try:
                return float(node)
            except TypeError:  # complex infinity
                return math.nan
        if node is sympy.true:
            return 1.0
        if node is sympy.false:
            return 0.0
        if node.is_Add:
            return math.fsum(arguments) if all(math.isfinite(a) for a in arguments) else sum(arguments)
        if node.is_Mul:
            product = 1.0
            for argument in arguments:
                product *= argument
            return product
        if node.is_Pow:
            value = _power(arguments[0], arguments[1])
            if not node.exp.is_Integer and not math.isfinite(value):
                self.overflowed.add(node)
            return value
        if isinstance(node, sympy.Piecewise):  # the first branch whose condition holds (1.0; not NaN)
            for k in range(0, len(arguments), 2):
                if arguments[k + 1] == 1.0:
                    return arguments[k]
            return math.nan
        kind = type(node)
        if kind in _RELATIONS:
            return 1.0 if _RELATIONS[kind](*arguments) else 0.0
        if isinstance(node, sympy.And):
            return 1.0 if all(arguments) else 0.0
        if isinstance(node, sympy.Or):
            return 1.0 if any(arguments) else 0.0
        if isinstance(node, sympy.Not):
            return 0.0 if arguments[0] else 1.0
        if kind in _FUNCTIONS:
            value = float(_FUNCTIONS[kind](*arguments))
            if kind is sympy.exp and not math.isfinite(value):
                self.overflowed.add(node)
            return value
        try:  # anything else: SymPy, with its arguments' values (a logical function gives true or false)
            result = node.func(*(sympy.Float(a) for a in arguments))
            if result is sympy.true or result is sympy.false:
                return 1.0 if result is sympy.true else 0.0
            value = complex(result.evalf())
        except (TypeError, ValueError, OverflowError):
            return math.nan
        return value.real if value.imag == 0 else math.nan

