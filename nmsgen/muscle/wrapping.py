"""Wrapping a muscle path segment over a cylinder, symbolically (SymPy), with OpenSim's rules.

A straight segment from P to Q (m, in the cylinder's frame: its axis is z, its centre the
origin) that would pass through the cylinder of radius R is replaced by the shortest path over
it: the tangent line from P, a helical geodesic on the surface and the tangent line to Q.
Unrolled onto the plane, the three pieces are one straight line, so with t_P = √(ρ_P² − R²)
(ρ the distance from the axis), the arc angle θ between the tangent points and Δz = z_Q − z_P,

    L = √((t_P + R θ + t_Q)² + Δz²).

In the x–y plane the tangent points lie at φ_P ± α_P with α_P = atan2(t_P, R); going
counter-clockwise from P the path leaves at φ_P + α_P and arrives at φ_Q − α_Q, so
θ_ccw = Δφ − α_P − α_Q (Δφ the angle from P to Q about the axis) and θ_cw = −Δφ − α_P − α_Q,
taken in [0, 2π).

When it wraps (OpenSim's WrapCylinder, read in opensim-core's ``WrapCylinder.cpp``):

* never when P or Q is inside the cylinder's radius;
* ``quadrant = "all"``: only when the segment crosses the infinite cylinder (|Δφ| > α_P + α_Q,
  the condition that the line's closest approach to the axis lies between P and Q and nearer
  than R), around the side it crosses;
* a quadrant (``"+x"`` the cylinder's +x half, ...): when either point lies on the allowed side,
  if the segment crosses the cylinder, or if the points lie on opposite sides and the line's
  closest approach to the axis is on the forbidden side; always when both points lie on the
  forbidden side. The direction is OpenSim's choice of tangent points by the side they lie on;
* not when both tangent points lie beyond the cylinder's ends (|z| > length/2).

Each condition is a 0/1 :class:`Step` (a one-comparison CasADi ``if_else``), combined by
arithmetic: L = L_straight + s (L_wrapped − L_straight) with s the product of the conditions;
every term stays finite in every state, and s has derivative 0. Where the
wrap engages without a quadrant the path is tangent to the cylinder, so L and the moment arms
are continuous there; a quadrant can make L jump (as in OpenSim).

In a plane perpendicular to the axis (P and Q at the same z) this is OpenSim's path exactly
(measured: 3e-16 m). With Δz ≠ 0 OpenSim places the tangent points by a plane through P, Q and
an apex, and with one wrap on a path does not iterate them to tangency, so its path is not the
shortest: measured on a tilted cylinder with end points 0.09 m apart along it, its length exceeds
this one by up to 2.5e-5 m and its moment arms differ by up to 7e-4 m (README, "Muscle paths").

A model keeps the intermediates (tangent lengths, angles, arc, conditions) as named assignments
(``define``, :data:`Define`; :mod:`.pathways`), so that its expressions stay small.
"""
from __future__ import annotations

from functools import lru_cache
from typing import Callable, Sequence

import sympy

#: A fraction of R² added under square roots and to denominators that could vanish where no wrap
#: is taken (a point inside the cylinder): keeps every term finite (the length changes by < 1e-15 m).
_SURFACE_FLOOR = 1e-16

#: ``define(quantity, letter, expression)``: a named intermediate equal to ``expression`` (a model
#: symbol whose assignment the caller records, or the expression itself to inline it).
Define = Callable[[str, str, sympy.Expr], sympy.Expr]


class Step(sympy.Function):
    """1 where its argument is > 0, else 0 (a condition as a number, so conditions combine by
    arithmetic: and = product, not = 1 − s). Its derivative is taken as 0 (it only switches).
    Prints as a one-comparison branch (CasADi ``if_else``)."""

    is_real = True

    @classmethod
    def eval(cls, argument: sympy.Expr) -> sympy.Expr | None:
        if argument.is_Number:
            return sympy.S.One if argument > 0 else sympy.S.Zero
        return None

    def fdiff(self, argindex: int = 1) -> sympy.Expr:
        return sympy.S.Zero

    def _eval_conjugate(self) -> sympy.Expr:
        return self     # real: without walking the argument

    def as_real_imag(self, deep: bool = True, **hints) -> tuple[sympy.Expr, sympy.Expr]:
        return self, sympy.S.Zero

    def _eval_derivative(self, symbol: sympy.Symbol) -> sympy.Expr:
        return sympy.S.Zero     # without differentiating the argument (Abs's derivative is slow)

    def _eval_evalf(self, prec: int) -> sympy.Expr:
        value = self.args[0].evalf(prec)
        return (sympy.S.One if value > 0 else sympy.S.Zero) if value.is_Number else self

    def _pythoncode(self, printer) -> str:
        return printer._print(sympy.Piecewise((sympy.S.One, self.args[0] > 0), (sympy.S.Zero, True)))

    def _latex(self, printer) -> str:
        return rf"\theta\left({printer._print(self.args[0])}\right)"


def _either(a: sympy.Expr, b: sympy.Expr) -> sympy.Expr:
    return a + b - a * b


def _inline(quantity: str, letter: str, expression: sympy.Expr) -> sympy.Expr:
    return expression


def _tangent(rho2: sympy.Expr, radius: sympy.Expr) -> sympy.Expr:
    """The tangent length t = √(ρ² − R²) from a point at squared distance ρ² from the axis."""
    excess = rho2 - radius ** 2
    return sympy.sqrt(Step(excess) * excess + _SURFACE_FLOOR * radius ** 2)


def wrapped_segment(p: Sequence[sympy.Expr], q: Sequence[sympy.Expr], radius: sympy.Expr, length: sympy.Expr,
                    quadrant: str, define: Define = _inline) -> tuple[sympy.Expr, tuple[sympy.Expr, ...]]:
    """The length (m) of the segment from ``p`` to ``q`` (3-vectors in the cylinder's frame, m)
    over a cylinder of ``radius`` and ``length`` (m) whose allowed side is ``quadrant``, and its
    gradient with respect to (p, q) (six components, dimensionless). Intermediates (tangent
    lengths, angles, the arc, the conditions) go through ``define`` (:data:`Define`).

    The gradient of a shortest path with respect to an end point is the unit vector from its
    tangent point to that end (the envelope theorem: the contact points are optimal), so it is
    written down rather than differentiated; it is the exact derivative of the length."""
    px, py, pz = p
    qx, qy, qz = q
    straight = define("straight_length", r"\ell_{s}", sympy.sqrt((qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2))
    rho_p2 = define("rho_p2", r"\rho^{2}_{P}", px ** 2 + py ** 2)
    rho_q2 = define("rho_q2", r"\rho^{2}_{Q}", qx ** 2 + qy ** 2)
    t_p = define("tangent_p", "t_P", _tangent(rho_p2, radius))
    t_q = define("tangent_q", "t_Q", _tangent(rho_q2, radius))
    alpha_p = define("angle_p", r"\alpha_P", sympy.atan2(t_p, radius))
    alpha_q = define("angle_q", r"\alpha_Q", sympy.atan2(t_q, radius))
    turn = define("turn", r"\Delta\varphi", sympy.atan2(px * qy - py * qx, px * qx + py * qy))   # in (−π, π]
    crosses = Step(sympy.Abs(turn) - alpha_p - alpha_q)
    p_a, p_b = _candidates(px, py, t_p, rho_p2, radius, "p", define)
    q_a, q_b = _candidates(qx, qy, t_q, rho_q2, radius, "q", define)
    if quadrant == "all":
        counter_clockwise = Step(turn)
        wraps = crosses
    else:
        counter_clockwise, wraps = _constrained(p, q, quadrant, crosses, (p_a, p_b), (q_a, q_b))
    counter_clockwise = define("counter_clockwise", r"s_{\circlearrowleft}", counter_clockwise)
    # The arc in the chosen direction, taken in (0, 2π]: π + atan2(sin(x − π), cos(x − π)).
    chosen = counter_clockwise * (turn - alpha_p - alpha_q) + (1 - counter_clockwise) * (-turn - alpha_p - alpha_q)
    arc = define("arc", r"\theta", sympy.pi + sympy.atan2(-sympy.sin(chosen), -sympy.cos(chosen)))
    planar = define("unrolled_width", "w", t_p + radius * arc + t_q)
    rise = qz - pz
    wrapped = define("wrapped_length", r"\ell_{w}", sympy.sqrt(planar ** 2 + rise ** 2))
    half = length / 2
    on_cylinder = _either(Step(half - sympy.Abs(pz + rise * t_p / planar)),
                          Step(half - sympy.Abs(pz + rise * (t_p + radius * arc) / planar)))
    outside = Step(rho_p2 - radius ** 2) * Step(rho_q2 - radius ** 2)
    engaged = define("engaged", "s", outside * wraps * on_cylinder)
    # Gradients: of the straight segment, and of the wrapped path (tangent point -> end point).
    along = [(pi - qi) / straight for pi, qi in zip(p, q)]
    straight_gradient = along + [-a for a in along]
    first = [counter_clockwise * a + (1 - counter_clockwise) * b for a, b in zip(p_a, p_b)]
    last = [counter_clockwise * b + (1 - counter_clockwise) * a for a, b in zip(q_a, q_b)]
    wrapped_gradient = ([(c - t) * planar / (t_p * wrapped) for c, t in zip((px, py), first)] + [-rise / wrapped]
                        + [(c - t) * planar / (t_q * wrapped) for c, t in zip((qx, qy), last)] + [rise / wrapped])
    gradient = tuple(define(f"gradient_{end}{axis}", rf"g_{{{end}{axis}}}", s + engaged * (w - s))
                     for (end, axis), s, w in zip([(e, a) for e in "pq" for a in "xyz"], straight_gradient,
                                                  wrapped_gradient))
    return define("length", r"\ell", straight + engaged * (wrapped - straight)), gradient


def _candidates(x: sympy.Expr, y: sympy.Expr, t: sympy.Expr, rho2: sympy.Expr, radius: sympy.Expr, end: str,
                define: Define) -> tuple[tuple, tuple]:
    """The tangent points (x, y) from the point (x, y) at φ + α (counter-clockwise side, OpenSim's
    ``r1a``) and φ − α (``r1b``)."""
    scale = radius / rho2
    a = (scale * (radius * x - t * y), scale * (radius * y + t * x))
    b = (scale * (radius * x + t * y), scale * (radius * y - t * x))
    end_letter = end.upper()
    return (tuple(define(f"tangent_point_{end}_ccw_{axis}", rf"{axis}_{{T{end_letter}+}}", v) for axis, v in zip("xy", a)),
            tuple(define(f"tangent_point_{end}_cw_{axis}", rf"{axis}_{{T{end_letter}-}}", v) for axis, v in zip("xy", b)))


def _constrained(p: Sequence[sympy.Expr], q: Sequence[sympy.Expr], quadrant: str, crosses: sympy.Expr,
                 tangents_p: tuple, tangents_q: tuple) -> tuple[sympy.Expr, sympy.Expr]:
    """OpenSim's wrap with a quadrant: the 0/1 conditions (counter-clockwise, wraps)."""
    axis = 0 if quadrant[1] == "x" else 1
    sign = 1 if quadrant[0] == "+" else -1

    def allowed(value: sympy.Expr) -> sympy.Expr:      # OpenSim's DSIGN(value) == sign (but at 0)
        return Step(sign * value)

    (p_a, p_b), (q_a, q_b) = tangents_p, tangents_q
    # OpenSim's table: counter-clockwise = (r1a, r2b), clockwise = (r1b, r2a); by the tangent
    # points on the allowed side, else by the larger angle between the candidate pairs.
    pa, pb, qa, qb = (allowed(c[axis]) for c in (p_a, p_b, q_a, q_b))
    larger = Step(p_b[0] * q_a[0] + p_b[1] * q_a[1] - p_a[0] * q_b[0] - p_a[1] * q_b[1])
    neither = (1 - qa) * (qb + (1 - qb) * larger)
    counter_clockwise = pa * pb * (1 - qa) + pa * (1 - pb) + (1 - pa) * (1 - pb) * neither
    # When: either point on the allowed side -> it must cross, or pass on the forbidden side
    # with the points on opposite sides; both on the forbidden side -> always.
    dx, dy = q[0] - p[0], q[1] - p[1]
    span = dx ** 2 + dy ** 2 + _SURFACE_FLOOR
    closest = p[axis] - (p[0] * dx + p[1] * dy) / span * (q[axis] - p[axis])
    on_p, on_q = allowed(p[axis]), allowed(q[axis])
    apart = on_p + on_q - 2 * on_p * on_q
    one_allowed = _either(crosses, apart * (1 - allowed(closest)))
    wraps = _either(on_p, on_q) * one_allowed + (1 - on_p) * (1 - on_q)
    return counter_clockwise, wraps


@lru_cache(maxsize=64)
def wrapped_length_function(radius: float, length: float, quadrant: str
                            ) -> tuple[tuple[sympy.Symbol, ...], sympy.Expr, tuple[sympy.Expr, ...]]:
    """The wrapped length as one expression of six symbols (the end points' coordinates in the
    cylinder's frame, m) and its gradient with respect to them, every intermediate inlined (for
    checks; a model keeps them as named assignments)."""
    symbols = sympy.symbols("p_x p_y p_z q_x q_y q_z", real=True, cls=sympy.Dummy)
    value, gradient = wrapped_segment(symbols[:3], symbols[3:], sympy.Float(radius), sympy.Float(length), quadrant)
    return symbols, value, gradient


def rotation_xyz(angles: tuple[float, float, float]) -> sympy.Matrix:
    """The rotation matrix of body-fixed X-Y-Z angles (rad), as OpenSim's PhysicalOffsetFrame
    orientation: columns are the rotated frame's axes in the original frame."""
    rx, ry, rz = (sympy.Float(a) if a else sympy.S.Zero for a in angles)
    return (sympy.rot_axis1(rx).T * sympy.rot_axis2(ry).T * sympy.rot_axis3(rz).T)


__all__ = ["Define", "Step", "rotation_xyz", "wrapped_length_function", "wrapped_segment"]
