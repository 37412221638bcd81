"""The evaluation program: M and f computed recursively, as a straight-line SymPy program.

The readable equations (:mod:`nmsgen.symbolic.kane`) are sums over every pair of segments, O(N²) terms
per entry; evaluated as written they cost O(N⁴) operations. For code generation the same M and f
are computed by the planar forms of two classic O(N)–O(N²) recursions (Featherstone 2008,
*Rigid Body Dynamics Algorithms*, ch. 5–6), written as assignments to intermediate symbols so
nothing is expanded:

* the recursive Newton–Euler algorithm with zero joint accelerations gives the bias torques
  (velocity products, gravity as an upward base acceleration, point loads): ``f = τ − bias``;
* the composite-rigid-body algorithm gives M: with a subtree's mass, first moment h̄ and
  inertia Ī about its joint O_j, ``M_jj = Ī_j`` and ``M_ij = Ī_j + (O_j − O_i)·h̄_j`` for an
  ancestor joint i.

Per segment, the rigid body and its point masses are lumped into parameter-only quantities in
the segment's frame (mass, first moment, inertia about the joint), which a folded build reduces
to constants. World vectors are ``R(φ) v`` with φ the segment's absolute angle. The tests check
that the program equals the readable M and f.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from .kane import Body, PointLoad
from .planar_kinematics import BodyVector, Tree


@dataclass(frozen=True)
class EvaluationProgram:
    """Assignments ``(symbol, expression)`` in evaluation order, then M and f in their symbols."""

    assignments: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    mass_matrix: sympy.ImmutableMatrix
    forcing: sympy.ImmutableMatrix

    def substituted(self) -> tuple[sympy.ImmutableMatrix, sympy.ImmutableMatrix]:
        """M and f with every intermediate substituted (for checks on small models)."""
        values: dict[sympy.Symbol, sympy.Expr] = {}
        for symbol, expression in self.assignments:
            values[symbol] = expression.xreplace(values)
        return self.mass_matrix.xreplace(values), self.forcing.xreplace(values)


@dataclass(frozen=True)
class SegmentJoint:
    """What the recursion needs of one moving segment: its parent, its coordinate's index and its joint."""

    segment: str
    parent: str
    coordinate: int
    location: BodyVector  # the segment's joint, in the parent's frame


class _Builder:
    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self.assignments: list[tuple[sympy.Symbol, sympy.Expr]] = []

    def define(self, expression: sympy.Expr) -> sympy.Expr:
        expression = sympy.sympify(expression)
        if expression.is_Atom or (expression.is_Mul and len(expression.args) == 2 and expression.args[0] == -1
                                  and expression.args[1].is_Atom):
            return expression
        symbol = sympy.Symbol(f"{self.prefix}{len(self.assignments)}", real=True)
        self.assignments.append((symbol, expression))
        return symbol

    def vector(self, x: sympy.Expr, y: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
        return self.define(x), self.define(y)


def _cross(a: tuple, b: tuple) -> sympy.Expr:
    return a[0] * b[1] - a[1] * b[0]


def _dot(a: tuple, b: tuple) -> sympy.Expr:
    return a[0] * b[0] + a[1] * b[1]


def program(tree: Tree, joints: tuple[SegmentJoint, ...], bodies: tuple[Body, ...], loads: tuple[PointLoad, ...],
            gravity: sympy.Expr, joint_torques: tuple[sympy.Expr, ...], prefix: str = "k") -> EvaluationProgram:
    """The evaluation program of M and f for a planar tree (``joints`` in topological order);
    its intermediate symbols are named ``<prefix><index>``."""
    build = _Builder(prefix)
    n = len(joints)
    # Parameter-only lumped inertial properties of each segment, in its own frame.
    mass = {joint.segment: sympy.S.Zero for joint in joints}
    moment = {joint.segment: [sympy.S.Zero, sympy.S.Zero] for joint in joints}
    inertia = {joint.segment: sympy.S.Zero for joint in joints}
    for body in bodies:
        arm = body.com.vectors[-1]
        mass[body.segment] += body.mass
        moment[body.segment][0] += body.mass * arm.x
        moment[body.segment][1] += body.mass * arm.y
        inertia[body.segment] += body.inertia + body.mass * (arm.x**2 + arm.y**2)
    mass = {s: build.define(v) for s, v in mass.items()}
    moment = {s: build.vector(*v) for s, v in moment.items()}
    inertia = {s: build.define(v) for s, v in inertia.items()}

    def rotate(segment: str, x: sympy.Expr, y: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
        if segment not in trig:  # the fixed base
            phi = tree.absolute_angle[segment]
            c, s = sympy.cos(phi), sympy.sin(phi)
        else:
            c, s = trig[segment]
        return build.vector(x * c - y * s, x * s + y * c)

    # Forward pass: orientation, angular velocity, bias acceleration of each joint origin.
    trig: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}
    omega: dict[str, sympy.Expr] = {}
    acceleration: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}
    location: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}
    first_moment: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}
    for joint in joints:
        s, p = joint.segment, joint.parent
        location[s] = rotate(p, joint.location.x, joint.location.y)
        phi = tree.absolute_angle[s]
        trig[s] = (build.define(sympy.cos(phi)), build.define(sympy.sin(phi)))
        parent_omega = omega.get(p, sympy.S.Zero)
        omega[s] = build.define(parent_omega + tree.speeds[joint.coordinate])
        ax, ay = acceleration.get(p, (sympy.S.Zero, gravity))  # gravity: the base accelerates upward
        if parent_omega != 0:
            square = build.define(parent_omega**2)
            ax, ay = ax - square * location[s][0], ay - square * location[s][1]
        acceleration[s] = build.vector(ax, ay)
        first_moment[s] = rotate(s, *moment[s])

    # Point loads, per segment: world force and its moment about the segment's joint.
    applied_force = {joint.segment: [sympy.S.Zero, sympy.S.Zero] for joint in joints}
    applied_moment = {joint.segment: sympy.S.Zero for joint in joints}
    for load in loads:
        arm = load.point.vectors[-1]
        lever = rotate(arm.segment, arm.x, arm.y)
        applied_force[arm.segment][0] += load.fx
        applied_force[arm.segment][1] += load.fy
        applied_moment[arm.segment] += _cross(lever, (load.fx, load.fy))

    # Backward pass: RNEA forces and moments, CRBA composite mass, first moment and inertia.
    children = {joint.segment: [c for c in joints if c.parent == joint.segment] for joint in joints}
    force: dict[str, tuple] = {}
    bias: dict[str, sympy.Expr] = {}
    composite_mass: dict[str, sympy.Expr] = {}
    composite_moment: dict[str, tuple] = {}
    composite_inertia: dict[str, sympy.Expr] = {}
    for joint in reversed(joints):
        s = joint.segment
        a, h, w2 = acceleration[s], first_moment[s], build.define(omega[s] ** 2)
        fx = mass[s] * a[0] - w2 * h[0] - applied_force[s][0]
        fy = mass[s] * a[1] - w2 * h[1] - applied_force[s][1]
        moment_about_joint = _cross(h, a) - applied_moment[s]
        total_mass, hx, hy = mass[s], h[0], h[1]
        total_inertia = inertia[s]
        for child in children[s]:
            c = child.segment
            ell = location[c]
            fx, fy = fx + force[c][0], fy + force[c][1]
            moment_about_joint += bias[c] + _cross(ell, force[c])
            total_mass += composite_mass[c]
            hx += composite_moment[c][0] + composite_mass[c] * ell[0]
            hy += composite_moment[c][1] + composite_mass[c] * ell[1]
            length_squared = child.location.x**2 + child.location.y**2  # parameter-only
            total_inertia += composite_inertia[c] + 2 * _dot(ell, composite_moment[c]) + composite_mass[c] * length_squared
        force[s] = build.vector(fx, fy)
        bias[s] = build.define(moment_about_joint)
        composite_mass[s] = build.define(total_mass)
        composite_moment[s] = build.vector(hx, hy)
        composite_inertia[s] = build.define(total_inertia)

    matrix = sympy.zeros(n, n)
    by_segment = {joint.segment: joint for joint in joints}
    for joint in joints:
        # M_jj = Ī_j; going up the tree, M_ij = M_(child of i on the path),j + ℓ·h̄_j, since
        # O_j − O_i is the sum of the joint locations ℓ along the path.
        j = joint.coordinate
        matrix[j, j] = composite_inertia[joint.segment]
        current = joint
        entry = composite_inertia[joint.segment]
        while current.parent in by_segment:
            entry = build.define(entry + _dot(location[current.segment], composite_moment[joint.segment]))
            current = by_segment[current.parent]
            matrix[current.coordinate, j] = matrix[j, current.coordinate] = entry
    forcing = sympy.Matrix([joint_torques[joint.coordinate] - bias[joint.segment] for joint in joints])
    ordered = sympy.zeros(n, 1)
    for joint, value in zip(joints, forcing):
        ordered[joint.coordinate] = value
    return EvaluationProgram(tuple(build.assignments), sympy.ImmutableMatrix(matrix), sympy.ImmutableMatrix(ordered))


def bias_program(tree: Tree, joints: tuple[SegmentJoint, ...], bodies: tuple[Body, ...], gravity: sympy.Expr,
                 prefix: str) -> EvaluationProgram:
    """The program of ``−bias`` alone (N m): the RNEA with zero joint accelerations, no loads and no
    joint torques, keeping only the assignments it needs (no mass matrix: ``mass_matrix`` is empty).

    With the tree's speeds zero it is the generalized gravity force G(q); with ``gravity`` zero,
    the velocity-product force C(q, u)."""
    n = len(joints)
    full = program(tree, joints, bodies, (), gravity, (sympy.S.Zero,) * n, prefix)
    needed = set().union(*(entry.free_symbols for entry in full.forcing)) if n else set()
    kept = []
    for symbol, expression in reversed(full.assignments):
        if symbol in needed:
            kept.append((symbol, expression))
            needed |= expression.free_symbols
    return EvaluationProgram(tuple(reversed(kept)), sympy.ImmutableMatrix(0, 0, []), full.forcing)
