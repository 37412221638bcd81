"""Named symbolic parameters: every numeric value of a spec becomes one, with its value as default.

A parameter's name is ``<owner>.<quantity>`` (``upper_arm.mass``, ``hand.x``, ``gravity``); the
same name is used by ``--set``, by :meth:`CompiledModel.parameter_vector` and in the generated
code. Values are SI (see :mod:`nmsgen.conventions`). In LaTeX a symbol is its quantity's letter with
one subscript group that names its owner upright (``F_{0,\\mathrm{biceps}}``, ``F_{\\mathrm{hand},x}``):
valid in MathJax and KaTeX, and distinct symbols of a model render distinctly (tests/test_latex.py).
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


#: Parameter keys spelled as Greek letters (``beta`` -> ``\beta``).
GREEK = frozenset({"alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa", "lambda",
                   "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega"})


def upright(text: str) -> str:
    """``text`` as upright LaTeX (``\\mathrm``), its underscores escaped: a spec name in a formula."""
    escaped = text.replace("_", r"\_")
    return rf"\mathrm{{{escaped}}}"


def key_letter(key: str) -> str:
    """LaTeX letter of a parameter key written as an identifier, in Brown & Loeb's notation:
    a Greek name is the Greek letter (``eta``), ``a_word`` is ``a`` with an upright subscript
    (``f_int`` -> ``f_{\\mathrm{int}}``), otherwise the first character carries the rest as its
    subscript (``cV0`` -> ``c_{V0}``, ``Lr1`` -> ``L_{r1}``, ``Vmax`` -> ``V_{\\mathrm{max}}``)."""
    if key in GREEK:
        return "\\" + key
    if "_" in key:
        base, rest = key.split("_", 1)
        return rf"{base}_{{{upright(rest)}}}"
    rest = key[1:]
    if len(rest) > 1 and rest.isalpha() and rest.islower():
        rest = upright(rest)  # a word (Vmax): upright
    return rf"{key[0]}_{{{rest}}}" if rest else key


def split_subscript(letter: str) -> tuple[str, str]:
    """``letter`` as (base, subscript): ``F_0`` -> (``F``, ``0``), ``L_{0T}`` -> (``L``, ``0T``),
    ``\\dot{L}`` -> (``\\dot{L}``, ``""``). Only a subscript at brace depth 0 counts."""
    depth = 0
    for index, char in enumerate(letter):
        depth += {"{": 1, "}": -1}.get(char, 0)
        if char == "_" and depth == 0 and (index == 0 or letter[index - 1] != "\\"):
            base, rest = letter[:index], letter[index + 1:]
            if rest.startswith("{") and rest.endswith("}"):
                rest = rest[1:-1]
            if not base or not rest or "_" in rest.replace("\\_", "") or "^" in rest:
                raise ValueError(f"not a letter with one subscript: {letter!r}")
            return base, rest
    return letter, ""


def subscripted(letter: str, owner: str, extra: str = "") -> str:
    """LaTeX of ``letter`` with the spec name ``owner`` (upright, underscores escaped) and then
    ``extra`` appended to its one subscript group: ``F_0`` of ``rigid`` -> ``F_{0,\\mathrm{rigid}}``,
    ``F`` of ``hand`` with ``x`` -> ``F_{\\mathrm{hand},x}``. Never a double subscript."""
    base, own = split_subscript(letter)
    parts = [part for part in (own, upright(owner) if owner else "", extra) if part]
    return rf"{base}_{{{','.join(parts)}}}" if parts else base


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
