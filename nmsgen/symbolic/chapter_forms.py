"""Rewrite derived equations into the textbook forms of Zajac & Gordon (1989), and prove they agree.

Brown & Loeb (2000), example A1 (their eqs. 10.1–10.3), quote Zajac & Gordon's equations for a
standing body with the foot fixed:

* two segments (foot, rest of body), eq. 10.1: ``θ̈ = T / Ĩ`` with Ĩ the body's inertia about
  the ankle;
* three segments (foot, shank = 1, rest of body = 2) in *absolute* segment angles θ1, θ2,
  eqs. 10.2–10.3::

      Ĩ1 = I1 + m1 c1² + m2 l1²,   Ĩ2 = I2 + m2 c2²,   Ĩcs = m2 l1 c2
      θ̈1 = (1/β) [T1/Ĩ1 − Ĩcs cos(θ1 − θ2)/(Ĩ1 Ĩ2) · T2]
      θ̈2 = (1/β) [T2/Ĩ2 − Ĩcs cos(θ1 − θ2)/(Ĩ1 Ĩ2) · T1]
      β  = [Ĩ1 Ĩ2 − Ĩcs² cos²(θ1 − θ2)] / (Ĩ1 Ĩ2)

  (the chapter prints β's denominator as Ĩ1·Ĩ, a typo for Ĩ1·Ĩ2). I_i is segment i's inertia
  about its centre of mass, c_i the distance from its proximal joint to its centre of mass, l1
  the distance from the ankle to the knee, and T1, T2 the net generalized torques on the
  absolute angles (joint torques, gravity and velocity terms).

nmsgen derives in *relative* joint angles q (ankle, knee). With θ1 = φ_foot + q_ankle and
θ2 = θ1 + q_knee, i.e. ``q = A θ + const``, the equations in absolute angles are
``(Aᵀ M A) θ̈ = Aᵀ f``. The proof substitutes the chapter's θ̈ into that and simplifies the
residual to zero — no symbolic inverse of M is formed.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..errors import ModelError
from .model import SymbolicModel


@dataclass(frozen=True)
class ChapterForm:
    """A model's equations in the chapter's notation.

    ``definitions`` maps each chapter symbol (Ĩ1, ...) to its expression in model parameters;
    ``net_torques`` are T in terms of the model's symbols and θ; ``accelerations`` are the
    chapter's θ̈ formulas; ``mass_matrix``/``net_torques`` are the derived equations rewritten
    in absolute angles; ``absolute_angles`` and ``absolute_rates`` the θ and θ̇ symbols.
    """

    definitions: dict[sympy.Symbol, sympy.Expr]
    absolute_angles: tuple[sympy.Symbol, ...]
    absolute_rates: tuple[sympy.Symbol, ...]
    accelerations: tuple[sympy.Expr, ...]
    mass_matrix: sympy.ImmutableMatrix
    net_torques: sympy.ImmutableMatrix

    def residual(self, accelerations: tuple[sympy.Expr, ...] | None = None) -> sympy.ImmutableMatrix:
        """``M_abs θ̈ − T`` with θ̈ the chapter's formulas (or ``accelerations``), simplified."""
        theta_dd = sympy.Matrix(accelerations if accelerations is not None else self.accelerations)
        theta_dd = theta_dd.subs(self.definitions)
        residual = self.mass_matrix * theta_dd - sympy.Matrix(self.net_torques)
        return sympy.ImmutableMatrix([sympy.simplify(sympy.together(r)) for r in residual])

    def agrees(self) -> bool:
        """True when the chapter's equations and the derived ones are identical."""
        return all(r == 0 for r in self.residual())


def _chain(model: SymbolicModel, segments: int) -> list:
    joints = model.spec.joints
    if len(joints) != segments - 1 or len(model.bodies) != segments - 1:
        raise ModelError(
            f"model '{model.name}' is not a {segments}-segment chain with a fixed base "
            f"(it has {len(joints)} joints and {len(model.bodies)} moving bodies)"
        )
    for body in model.bodies:
        arm = body.com.vectors[-1]
        if arm.y != 0:
            raise ModelError(f"segment '{body.name}': the chapter's form needs the centre of mass on the segment axis")
    for previous, joint in zip(joints, joints[1:]):
        if joint.parent != previous.child:
            raise ModelError(f"model '{model.name}' is a tree, not a chain")
    return list(model.bodies)


def _absolute(model: SymbolicModel, count: int):
    """θ symbols, θ̇ symbols, and the maps q → θ, u → θ̇ (θ_k = φ_base + Σ_{j<=k} q_j)."""
    theta = tuple(sympy.Symbol(f"theta_{k + 1}", real=True) for k in range(count))
    theta_dot = tuple(sympy.Symbol(f"thetadot_{k + 1}", real=True) for k in range(count))
    base_angle = model.spec.base.angle
    base = sympy.nsimplify(base_angle) if base_angle else sympy.S.Zero
    q_map, u_map = {}, {}
    for k in range(count):
        previous = theta[k - 1] if k else base
        previous_rate = theta_dot[k - 1] if k else sympy.S.Zero
        q_map[model.coordinates[k]] = theta[k] - previous
        u_map[model.speeds[k]] = theta_dot[k] - previous_rate
    # A = ∂q/∂θ
    a = sympy.Matrix(count, count, lambda i, j: sympy.diff(q_map[model.coordinates[i]], theta[j]))
    return theta, theta_dot, {**q_map, **u_map}, a


def _in_absolute_angles(model: SymbolicModel, count: int):
    theta, theta_dot, substitution, a = _absolute(model, count)
    mass = (a.T * model.mass_matrix.subs(substitution) * a).applyfunc(lambda e: sympy.simplify(sympy.expand_trig(e)))
    torques = (a.T * model.forcing.subs(substitution)).applyfunc(sympy.expand)
    return theta, theta_dot, sympy.ImmutableMatrix(mass), sympy.ImmutableMatrix(torques)


def two_segment_form(model: SymbolicModel) -> ChapterForm:
    """Eq. 10.1 for a fixed foot and one moving segment: ``θ̈ = T / Ĩ``, Ĩ = I + m c²."""
    (body,) = _chain(model, 2)
    i_tilde = sympy.Symbol("Itilde", positive=True)
    c = body.com.vectors[-1].x
    definitions = {i_tilde: body.inertia + body.mass * c**2}
    theta, theta_dot, mass, torques = _in_absolute_angles(model, 1)
    accelerations = (torques[0] / i_tilde,)
    return ChapterForm(definitions, theta, theta_dot, accelerations, mass, torques)


def three_segment_symbols() -> tuple[sympy.Symbol, ...]:
    """Ĩ1, Ĩ2, Ĩcs as SymPy symbols (LaTeX ``\\tilde{I}_1`` ...)."""
    return (sympy.Symbol("Itilde_1", positive=True), sympy.Symbol("Itilde_2", positive=True),
            sympy.Symbol("Itilde_cs", positive=True))


def three_segment_form(model: SymbolicModel, typo: bool = False) -> ChapterForm:
    """Eqs. 10.2–10.3 for a fixed foot, shank and rest of body (β corrected unless ``typo``).

    With ``typo=True`` β's denominator is the chapter's printed Ĩ1·Ĩ, with Ĩ read as Ĩ1 (the only
    single Ĩ of a chain whose first segment is the shank): the form then disagrees, which shows
    the check can fail.
    """
    shank, body = _chain(model, 3)
    i1, i2, ics = three_segment_symbols()
    c1, c2 = shank.com.vectors[-1].x, body.com.vectors[-1].x
    knee = body.com.vectors[-2]
    if knee.y != 0:
        raise ModelError("the chapter's form needs the knee on the shank's axis")
    l1 = knee.x
    definitions = {
        i1: shank.inertia + shank.mass * c1**2 + body.mass * l1**2,
        i2: body.inertia + body.mass * c2**2,
        ics: body.mass * l1 * c2,
    }
    theta, theta_dot, mass, torques = _in_absolute_angles(model, 2)
    cosine = sympy.cos(theta[0] - theta[1])
    beta = (i1 * i2 - ics**2 * cosine**2) / (i1 * (i1 if typo else i2))
    t1, t2 = torques
    accelerations = (
        (t1 / i1 - ics * cosine / (i1 * i2) * t2) / beta,
        (t2 / i2 - ics * cosine / (i1 * i2) * t1) / beta,
    )
    return ChapterForm(definitions, theta, theta_dot, accelerations, mass, torques)
