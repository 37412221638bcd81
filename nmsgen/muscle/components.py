"""The Brown–Scott–Loeb muscle components, each a pure function returning a SymPy expression.

Equations: Brown, Scott & Loeb (1996), J Muscle Res Cell Motil 17:219–232, as implemented in
Virtual Muscle (Cheng, Brown & Loeb 2000; Song et al. 2008); discussed in Brown & Loeb (2000),
section 2. ``parameters`` maps the names of :mod:`.parameter_sets` to numbers or symbols.

Units and signs: ``L`` is fascicle length in L0, ``V`` fascicle velocity in L0/s, **shortening
negative**; ``L_SE`` tendon (series-elastic) length in L0T, the length at which the tendon
carries F0; every force is in units of F0.
"""
from __future__ import annotations

from typing import Mapping

import sympy

Parameters = Mapping[str, sympy.Expr | float]


def nonnegative_power(base: sympy.Expr, exponent: sympy.Expr) -> sympy.Expr:
    """``base ** exponent`` for base ≥ 0, written as exactly 0 at base = 0.

    Mathematically the same; it keeps derivatives finite there when the exponent is a symbol
    (∂(b^e)/∂e = ln(b) b^e is 0·∞ at b = 0 for automatic differentiation).
    """
    return sympy.Piecewise((0, sympy.Eq(base, 0)), (base**exponent, True))


def active_force_length(L: sympy.Expr, parameters: Parameters) -> sympy.Expr:
    """FL(L) = exp(−|(L^β − 1)/ω|^ρ); FL(1) = 1, the peak."""
    beta, omega, rho = parameters["beta"], parameters["omega"], parameters["rho"]
    return sympy.exp(-nonnegative_power(sympy.Abs((L**beta - 1) / omega), rho))


def force_velocity(V: sympy.Expr, L: sympy.Expr, parameters: Parameters) -> sympy.Expr:
    """FV(V, L), 1 at V = 0 with a kink there (the two branches' slopes differ).

    Shortening (V ≤ 0): (Vmax − V) / (Vmax + (cV0 + cV1 L) V).
    Lengthening (V > 0): (bV − (aV0 + aV1 L + aV2 L²) V) / (bV + V).
    """
    shortening, lengthening = _force_velocity_branches(V, L, parameters)
    return sympy.Piecewise((shortening, V <= 0), (lengthening, True))


def _force_velocity_branches(V: sympy.Expr, L: sympy.Expr, parameters: Parameters) -> tuple[sympy.Expr, sympy.Expr]:
    p = parameters
    shortening = (p["Vmax"] - V) / (p["Vmax"] + (p["cV0"] + p["cV1"] * L) * V)
    lengthening = (p["bV"] - (p["aV0"] + p["aV1"] * L + p["aV2"] * L**2) * V) / (p["bV"] + V)
    return shortening, lengthening


def force_velocity_slopes(L: sympy.Expr, parameters: Parameters) -> tuple[sympy.Expr, sympy.Expr]:
    """∂FV/∂V at V = 0 from the shortening side and from the lengthening side (per L0/s)."""
    V = sympy.Symbol("V", real=True)
    shortening, lengthening = _force_velocity_branches(V, L, parameters)
    return sympy.diff(shortening, V).subs(V, 0), sympy.diff(lengthening, V).subs(V, 0)


def passive_stretch(L: sympy.Expr, V: sympy.Expr, max_length: sympy.Expr, parameters: Parameters,
                    viscosity: bool = True) -> sympy.Expr:
    """Passive stretch element (chapter PE2, VM PE1), normalised to the maximal in-situ length.

    c1 k1 ln(exp((L / Lmax − Lr1)/k1) + 1) + η V, with ``max_length`` = Lmax/L0; the viscous
    term η V ("little effect on force but crucial for stability") only if ``viscosity``.
    """
    p = parameters
    elastic = p["c1"] * p["k1"] * sympy.log(sympy.exp((L / max_length - p["Lr1"]) / p["k1"]) + 1)
    return elastic + p["eta"] * V if viscosity else elastic


def thick_filament_compression(L: sympy.Expr, parameters: Parameters) -> sympy.Expr:
    """Thick-filament compression element (chapter PE1, VM PE2): min(c2 (exp(k2 (L − Lr2)) − 1), 0).

    Never positive; it resists at short lengths. The assembly multiplies it by activation.
    """
    p = parameters
    return sympy.Min(p["c2"] * (sympy.exp(p["k2"] * (L - p["Lr2"])) - 1), 0, evaluate=False)


def series_elastic_force(L_SE: sympy.Expr, parameters: Parameters) -> sympy.Expr:
    """Tendon + aponeurosis: cT kT ln(exp((L_SE − LrT)/kT) + 1); ≈ 1 (F0) at L_SE = 1 (L0T)."""
    p = parameters
    return p["cT"] * p["kT"] * sympy.log(sympy.exp((L_SE - p["LrT"]) / p["kT"]) + 1)


def series_elastic_length(force: sympy.Expr, parameters: Parameters) -> sympy.Expr:
    """The inverse of :func:`series_elastic_force`: kT ln(exp(F/(cT kT)) − 1) + LrT (F > 0)."""
    p = parameters
    return p["kT"] * sympy.log(sympy.exp(force / (p["cT"] * p["kT"])) - 1) + p["LrT"]


def contractile_force(activations: tuple[sympy.Expr, ...], fractions: tuple[sympy.Expr, ...],
                      fiber_terms: tuple[sympy.Expr, ...], compression: sympy.Expr,
                      stretch: sympy.Expr) -> sympy.Expr:
    """Fascicle force in F0: max(Σ_j w_j Fact_j (FL_j FV_j + Fcompress) + Fstretch, 0).

    Each fiber population j (PCSA fraction w_j) contributes its active term ``fiber_terms[j]``
    (FL·FV, or whatever part of it is switched on) plus the compression element, both scaled by
    its activation; the passive stretch element is shared and not activated. A fascicle pushes
    on nothing: the total is clipped at 0.
    """
    active = sympy.Add(*(w * a * (term + compression) for w, a, term in zip(fractions, activations, fiber_terms)))
    return sympy.Max(active + stretch, 0, evaluate=False)  # unevaluated: SymPy would try to prove signs
