"""Named symbolic parameters: every numeric value of a spec becomes one, with its value as default.

A parameter's name is ``<owner>.<quantity>`` (``upper_arm.mass``, ``hand.x``, ``gravity``); the
same name is used by ``--set``, by :meth:`CompiledModel.parameter_vector` and in the generated
code. Values are SI (see :mod:`nmsgen.conventions`).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy


class ModelSymbol(sympy.Symbol):
    """A real SymPy symbol that prints as its own LaTeX form (``m_{\\mathrm{upper\\_arm}}``)
    while its name stays the model's name (``upper_arm.mass``). Created uncached, so two models
    may render the same name differently."""

    def __new__(cls, name: str, latex: str) -> "ModelSymbol":
        symbol = sympy.Symbol.__xnew__(cls, name, real=True)
        symbol._latex_form = latex
        return symbol

    def __getnewargs_ex__(self):
        return (self.name, self._latex_form), {}

    def _latex(self, printer) -> str:
        return self._latex_form


def subscripted(letter: str, owner: str, extra: str = "") -> str:
    """LaTeX ``letter_{owner}`` with the owner upright and underscores escaped."""
    subscript = owner.replace("_", r"\_")
    return rf"{letter}_{{\mathrm{{{subscript}}}{extra}}}"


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
            latex = subscripted(latex_letter, owner) if owner else latex_letter
            self._parameters[name] = Parameter(name, ModelSymbol(name, latex), latex, float(default))
        return self._parameters[name].symbol

    def parameters(self) -> tuple[Parameter, ...]:
        return tuple(self._parameters.values())
