"""Passive joint-limit torques: zero inside the range of motion, stiff and damped beyond it.

The usual smooth form (after OpenSim's ``CoordinateLimitForce``): with penetrations
``δ⁺ = s ln(1 + e^{(q − q_max)/s})`` and ``δ⁻ = s ln(1 + e^{(q_min − q)/s})`` (softplus of width s,
the transition), the generalized force is ``k (δ⁻ − δ⁺) − c u (σ⁺ + σ⁻)`` with σ the logistic
onset of each side. Inside the range it is negligible (for q 10 s inside a limit, about
k s · 5e-5); beyond it, it grows like a spring of stiffness k with damping c. Units: k N m/rad,
c N m s/rad, s rad.
"""
from __future__ import annotations

import sympy


def limit_torque(q: sympy.Expr, u: sympy.Expr, minimum: sympy.Expr, maximum: sympy.Expr,
                 stiffness: sympy.Expr, damping: sympy.Expr, transition: sympy.Expr) -> sympy.Expr:
    """The limit torque on one coordinate (N m), positive in the direction of increasing q."""
    above = (q - maximum) / transition
    below = (minimum - q) / transition
    penetration_above = transition * sympy.log(1 + sympy.exp(above))
    penetration_below = transition * sympy.log(1 + sympy.exp(below))
    onset = 1 / (1 + sympy.exp(-above)) + 1 / (1 + sympy.exp(-below))
    return stiffness * (penetration_below - penetration_above) - damping * u * onset
