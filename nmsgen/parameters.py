"""Named symbolic parameters: every numeric value of a spec becomes one, with its value as default.

A parameter's name is ``<owner>.<quantity>`` (``upper_arm.mass``, ``hand.x``, ``gravity``); the
same name is used by ``--set``, by :meth:`CompiledModel.parameter_vector` and in the generated
code. Values are SI (see :mod:`nmsgen.conventions`).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy


@dataclass(frozen=True)
class Parameter:
    """One model parameter: its SymPy symbol, LaTeX form and default value (SI)."""

    name: str
    symbol: sympy.Symbol
    latex: str
    default: float


class ParameterTable:
    """Collects parameters in the order the derivation first uses them (deterministic)."""

    def __init__(self) -> None:
        self._parameters: dict[str, Parameter] = {}

    def symbol(self, name: str, latex_letter: str, owner: str, default: float) -> sympy.Symbol:
        """The symbol of parameter ``name``, created on first use.

        ``latex_letter`` is the quantity's letter (``m``, ``l``, ...), ``owner`` the spec name
        it belongs to, rendered as a subscript.
        """
        if name not in self._parameters:
            subscript = owner.replace("_", r"\_")
            latex = rf"{latex_letter}_{{\mathrm{{{subscript}}}}}" if owner else latex_letter
            self._parameters[name] = Parameter(name, sympy.Symbol(name, real=True), latex, float(default))
        return self._parameters[name].symbol

    def parameters(self) -> tuple[Parameter, ...]:
        return tuple(self._parameters.values())
