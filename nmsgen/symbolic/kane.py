"""Kane's method for planar trees, assembled term by term: ``M(q, p) u̇ = f(q, u, r, p)``.

With generalized speeds ``u = q̇`` (the joint angular velocities), Kane's equations are
``F_i + F*_i = 0`` for every speed ``u_i``, where F_i are the generalized active forces and
F*_i the generalized inertia forces, both formed with the partial velocities ``∂v/∂u_i``
(Kane & Levinson 1985, *Dynamics: Theory and Applications*, ch. 6). For a body k with mass
m_k, central inertia I_k and centre of mass ``r_k = r0 + Σ_a R(φ_a) d_a`` (see
:mod:`nmsgen.symbolic.planar_kinematics`):

* partial velocity of the centre of mass: ``∂v_k/∂u_i = Σ_{a : i rotates a} R(φ_a) J d_a``;
* ``F*_i = −Σ_j M_ij u̇_j + (velocity-product terms)``, with
  ``M_ij = Σ_k m_k ∂v_k/∂u_i · ∂v_k/∂u_j + I_k [i and j rotate k]``;
* the velocity-product part of the centre of mass's acceleration is ``−Σ_b ω_b² R(φ_b) d_b``.

M is returned as a matrix and f as a vector; M is never inverted symbolically. The dot products
are formed pairwise (``d_aᵀ R(φ_b − φ_a) d_b``), so each entry is a short sum of products of
parameters and sines and cosines of joint angles, as a textbook writes it.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from .planar_kinematics import Tree, WorldPoint, relative_cross, relative_dot, rotated_perpendicular


@dataclass(frozen=True)
class Body:
    """A rigid body (or a particle, with ``inertia = 0``): mass (kg), central inertia (kg m²)."""

    name: str
    segment: str
    mass: sympy.Expr
    inertia: sympy.Expr
    com: WorldPoint


@dataclass(frozen=True)
class PointLoad:
    """A force with world components ``(fx, fy)`` (N) applied at ``point``."""

    point: WorldPoint
    fx: sympy.Expr
    fy: sympy.Expr


def mass_matrix(tree: Tree, bodies: tuple[Body, ...]) -> sympy.ImmutableMatrix:
    """The symmetric positive-definite mass matrix M(q, p) (kg m²)."""
    n = len(tree.speeds)
    terms: list[list[list[sympy.Expr]]] = [[[] for _ in range(n)] for _ in range(n)]
    for body in bodies:
        rotating = tree.ancestors[body.segment]
        for i in rotating:
            for j in rotating:
                if j >= i:
                    terms[i][j].append(body.inertia)
        for a in body.com.vectors:
            for b in body.com.vectors:
                product = body.mass * relative_dot(tree, a, b)
                for i in tree.ancestors[a.segment]:
                    for j in tree.ancestors[b.segment]:
                        if j >= i:
                            terms[i][j].append(product)
    matrix = sympy.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            matrix[i, j] = matrix[j, i] = sympy.Add(*terms[i][j])
    return sympy.ImmutableMatrix(matrix)


def forcing(
    tree: Tree,
    bodies: tuple[Body, ...],
    gravity: sympy.Expr,
    loads: tuple[PointLoad, ...],
    joint_torques: tuple[sympy.Expr, ...],
) -> sympy.ImmutableMatrix:
    """The forcing vector f(q, u, r, p) (N m): joint torques, gravity, point loads and the
    velocity-product (centripetal and Coriolis) terms, so that ``M u̇ = f``."""
    n = len(tree.speeds)
    terms: list[list[sympy.Expr]] = [[torque] for torque in joint_torques]
    for body in bodies:
        for a in body.com.vectors:
            perpendicular = rotated_perpendicular(tree, a)
            weight = -gravity * body.mass * perpendicular[1]
            velocity_product = sympy.Add(
                *(tree.angular_velocity(b.segment) ** 2 * relative_cross(tree, a, b) for b in body.com.vectors)
            )
            for i in tree.ancestors[a.segment]:
                terms[i].append(weight)
                terms[i].append(body.mass * velocity_product)
    for load in loads:
        for a in load.point.vectors:
            perpendicular = rotated_perpendicular(tree, a)
            work = load.fx * perpendicular[0] + load.fy * perpendicular[1]
            for i in tree.ancestors[a.segment]:
                terms[i].append(work)
    return sympy.ImmutableMatrix([sympy.Add(*terms[i]) for i in range(n)])
