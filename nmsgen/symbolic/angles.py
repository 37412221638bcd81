"""Exact angles: a base orientation that is a multiple of π stays exact (π/2, not 1.5707...)
in the derived equations, so their cosines and sines simplify."""
from __future__ import annotations

import math
from fractions import Fraction

import sympy


def exact_angle(angle: float) -> sympy.Expr:
    """``angle`` (rad) as an exact multiple of π when it is one (to 1e-12), else a Float."""
    ratio = Fraction(angle / math.pi).limit_denominator(360)
    if abs(float(ratio) * math.pi - angle) < 1e-12:
        return sympy.Rational(ratio.numerator, ratio.denominator) * sympy.pi
    return sympy.Float(angle)
