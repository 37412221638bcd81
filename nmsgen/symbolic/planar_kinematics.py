"""Planar kinematics of a tree of segments joined by revolute joints (SymPy expressions).

A world position is written as a fixed point plus a sum of *body vectors*: vectors ``d`` fixed
in a segment's body frame, rotated by that segment's absolute angle φ, ``r = r0 + Σ R(φ_s) d_s``.
Keeping this structure (instead of expanding sines and cosines into one expression) lets the
equations of motion be assembled from dot products ``d_aᵀ R(φ_b − φ_a) d_b``, which depend only on
the joint angles between the two segments: the compact, textbook form of the equations.
Conventions: :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy


@dataclass(frozen=True)
class BodyVector:
    """A vector ``(x, y)`` fixed in ``segment``'s body frame (m)."""

    segment: str
    x: sympy.Expr
    y: sympy.Expr


@dataclass(frozen=True)
class WorldPoint:
    """A point of the model: ``origin + Σ R(φ_d.segment) (d.x, d.y)`` over its ``vectors`` d, in world coordinates."""

    segment: str
    origin: tuple[sympy.Expr, sympy.Expr]
    vectors: tuple[BodyVector, ...]


@dataclass(frozen=True)
class Tree:
    """The kinematic tree: absolute angle and ancestor coordinates of every segment."""

    absolute_angle: dict[str, sympy.Expr]
    ancestors: dict[str, tuple[int, ...]]   # indices of the coordinates that rotate the segment
    speeds: tuple[sympy.Symbol, ...]

    def angular_velocity(self, segment: str) -> sympy.Expr:
        """ω of ``segment`` (rad/s, counter-clockwise positive)."""
        return sympy.Add(*(self.speeds[i] for i in self.ancestors[segment]))


def relative_dot(tree: Tree, a: BodyVector, b: BodyVector) -> sympy.Expr:
    """``(R(φ_a) d_a) · (R(φ_b) d_b) = d_aᵀ R(φ_b − φ_a) d_b``."""
    theta = tree.absolute_angle[b.segment] - tree.absolute_angle[a.segment]
    return (a.x * b.x + a.y * b.y) * sympy.cos(theta) + (a.y * b.x - a.x * b.y) * sympy.sin(theta)


def relative_cross(tree: Tree, a: BodyVector, b: BodyVector) -> sympy.Expr:
    """``(R(φ_a) J d_a) · (R(φ_b) d_b)`` with J the rotation by +90° (ẑ × ·)."""
    theta = tree.absolute_angle[b.segment] - tree.absolute_angle[a.segment]
    return (a.x * b.y - a.y * b.x) * sympy.cos(theta) + (a.x * b.x + a.y * b.y) * sympy.sin(theta)


def rotated(tree: Tree, vector: BodyVector) -> sympy.Matrix:
    """``R(φ) d`` in world components."""
    phi = tree.absolute_angle[vector.segment]
    c, s = sympy.cos(phi), sympy.sin(phi)
    return sympy.Matrix([vector.x * c - vector.y * s, vector.x * s + vector.y * c])


def rotated_perpendicular(tree: Tree, vector: BodyVector) -> sympy.Matrix:
    """``R(φ) J d``: the velocity of the vector's tip per unit angular velocity of its segment."""
    phi = tree.absolute_angle[vector.segment]
    c, s = sympy.cos(phi), sympy.sin(phi)
    return sympy.Matrix([-vector.y * c - vector.x * s, -vector.y * s + vector.x * c])


def position(tree: Tree, point: WorldPoint) -> sympy.Matrix:
    """World position (m)."""
    result = sympy.Matrix(point.origin)
    for vector in point.vectors:
        result += rotated(tree, vector)
    return result


def jacobian(tree: Tree, point: WorldPoint) -> sympy.Matrix:
    """∂(position)/∂q, a 2 × n matrix; column j is also the partial velocity ∂v/∂u_j."""
    columns = [sympy.zeros(2, 1) for _ in tree.speeds]
    for vector in point.vectors:
        perpendicular = rotated_perpendicular(tree, vector)
        for j in tree.ancestors[vector.segment]:
            columns[j] += perpendicular
    return sympy.Matrix.hstack(*columns) if columns else sympy.zeros(2, 0)


def velocity(tree: Tree, point: WorldPoint) -> sympy.Matrix:
    """World velocity (m/s), ``Σ ω_s R(φ_s) J d_s``."""
    result = sympy.zeros(2, 1)
    for vector in point.vectors:
        result += tree.angular_velocity(vector.segment) * rotated_perpendicular(tree, vector)
    return result
