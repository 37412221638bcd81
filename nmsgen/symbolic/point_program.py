"""Named points' kinematics and the energies as straight-line programs along a tree of joints.

Expanded, a point's Jacobian on a chain of N segments has O(N) terms per entry and N entries, so
a point on every link costs O(N³) terms (and SymPy's common-subexpression elimination over them
dominates code generation). The program computes instead, once per segment from the base out
(Featherstone 2008, ch. 4), the world position ``o_s`` and velocity ``v_s`` of the segment's
joint and its orientation; a point ``p = o_s + R(φ_s) d`` then has velocity
``v_s + ω_s ẑ × R(φ_s) d`` and Jacobian columns ``∂p/∂q_j = ẑ × (p − o_j)`` for each ancestor
joint j at ``o_j``: O(1) operations per entry. The same quantities as
:mod:`nmsgen.symbolic.planar_kinematics`' ``position``, ``velocity`` and ``jacobian``; code
generation emits this program (the tests compare the two), and the energies from the centres of
mass' velocities and heights computed the same way.

:func:`spatial_point_program` is the same along a spatial tree of one-coordinate joints
(:mod:`nmsgen.symbolic.articulated`'s records): each frame's world rotation ``R_s`` (frame →
world coordinates), origin, origin velocity and angular velocity ``ω_s`` from the base out; a
point ``p = o_s + R_s d`` moves with ``v_s + ω_s × R_s d`` and has the Jacobian columns
``a_j × (p − o_j)`` of its ancestor rotations (world axis ``a_j = R_j axis_j``) and ``a_j`` of its
ancestor translations; a body's kinetic energy is ``½ m |v_c|² + ½ ωᵀ I ω`` with ``ω = R_sᵀ ω_s``
in its own axes. The same quantities as SymPy's ``sympy.physics.vector`` gives the spatial
derivation's readable ``points`` and energies (the tests compare them).
"""
from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

import sympy

from .articulated import Joint, Matrix3, RigidBody, Vector, coordinate_rotation
from .kane import Body
from .model import PointKinematics, PointProgram
from .planar_kinematics import Tree, WorldPoint
from .recursive import SegmentJoint


def planar_point_program(tree: Tree, joints: tuple[SegmentJoint, ...], points: Mapping[str, WorldPoint],
                         base_origin: tuple[sympy.Expr, sympy.Expr], bodies: tuple[Body, ...], gravity: sympy.Expr,
                         prefix: str = "n") -> PointProgram:
    """The program of ``points`` (each on a segment of ``tree``; ``joints`` in topological order,
    as :mod:`nmsgen.symbolic.recursive` takes them; the fixed base's origin at ``base_origin``, m)
    and of the ``bodies``' energies (gravity ``gravity`` along −y); intermediate symbols
    ``<prefix><index>``."""
    assignments: list[tuple[sympy.Symbol, sympy.Expr]] = []

    def define(expression: sympy.Expr) -> sympy.Expr:
        expression = sympy.sympify(expression)
        if expression.is_Atom:
            return expression
        symbol = sympy.Symbol(f"{prefix}{len(assignments)}", real=True)
        assignments.append((symbol, expression))
        return symbol

    trig: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}

    def rotate(segment: str, x: sympy.Expr, y: sympy.Expr) -> tuple[sympy.Expr, sympy.Expr]:
        if segment not in trig:
            phi = tree.absolute_angle[segment]
            trig[segment] = (define(sympy.cos(phi)), define(sympy.sin(phi)))
        c, s = trig[segment]
        return define(x * c - y * s), define(x * s + y * c)

    needed = {point.segment for point in points.values()} | {body.com.segment for body in bodies}
    for joint in reversed(joints):  # the segments on the way to a point's segment
        if joint.segment in needed:
            needed.add(joint.parent)
    origin: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}
    speed: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}
    joint_origin: dict[int, tuple[sympy.Expr, sympy.Expr]] = {}
    children = {joint.segment for joint in joints}
    for segment in sorted(needed - children):  # the fixed base
        origin[segment], speed[segment] = base_origin, (sympy.S.Zero, sympy.S.Zero)
    for joint in joints:
        s, p = joint.segment, joint.parent
        if s not in needed:
            continue
        arm = rotate(p, joint.location.x, joint.location.y)
        omega = tree.angular_velocity(p)
        origin[s] = (define(origin[p][0] + arm[0]), define(origin[p][1] + arm[1]))
        speed[s] = (define(speed[p][0] - omega * arm[1]), define(speed[p][1] + omega * arm[0]))
        joint_origin[joint.coordinate] = origin[s]
    n = len(tree.speeds)

    def place(point: WorldPoint) -> tuple[tuple, tuple]:
        """The point's world position (assigned) and velocity."""
        s, d = point.segment, point.vectors[-1]
        arm = rotate(s, d.x, d.y)
        omega = tree.angular_velocity(s)
        position = (define(origin[s][0] + arm[0]), define(origin[s][1] + arm[1]))
        return position, (speed[s][0] - omega * arm[1], speed[s][1] + omega * arm[0])

    result: dict[str, PointKinematics] = {}
    for name, point in points.items():
        position, velocity = place(point)
        jacobian = sympy.zeros(2, n)
        for j in tree.ancestors[point.segment]:
            jacobian[0, j] = joint_origin[j][1] - position[1]
            jacobian[1, j] = position[0] - joint_origin[j][0]
        result[name] = PointKinematics(name, sympy.ImmutableMatrix(position), sympy.ImmutableMatrix(velocity),
                                       sympy.ImmutableMatrix(jacobian))
    kinetic, potential = sympy.S.Zero, sympy.S.Zero
    for body in bodies:
        position, velocity = place(body.com)
        vx, vy = define(velocity[0]), define(velocity[1])
        kinetic += body.mass * (vx**2 + vy**2) / 2 + body.inertia * tree.angular_velocity(body.segment) ** 2 / 2
        potential += body.mass * gravity * position[1]
    return PointProgram(tuple(assignments), MappingProxyType(result), kinetic, potential)



def spatial_point_program(joints: tuple[Joint, ...], bodies: tuple[RigidBody, ...],
                          points: Mapping[str, tuple[str, Vector]], base: str, base_rotation: Matrix3,
                          base_origin: Vector, gravity: sympy.Expr, coordinates: tuple[sympy.Symbol, ...],
                          speeds: tuple[sympy.Symbol, ...], prefix: str = "n") -> PointProgram:
    """The program of named ``points`` (name → (frame, position in the frame's coordinates, m)) on
    the tree of ``joints`` (topological order, as :func:`nmsgen.symbolic.articulated.program`
    takes them; rotations and translations) and of the ``bodies``' energies (gravity ``gravity``
    along the world's −y). ``base_rotation`` is E of the fixed base (world → base coordinates),
    ``base_origin`` its origin in the world (m); intermediate symbols ``<prefix><index>``."""
    assignments: list[tuple[sympy.Symbol, sympy.Expr]] = []

    def define(expression: sympy.Expr) -> sympy.Expr:
        expression = sympy.sympify(expression)
        if expression.is_Atom or (expression.is_Mul and len(expression.args) == 2 and expression.args[0] == -1
                                  and expression.args[1].is_Atom):
            return expression
        symbol = sympy.Symbol(f"{prefix}{len(assignments)}", real=True)
        assignments.append((symbol, expression))
        return symbol

    def rotate(rotation: Matrix3, v: Vector) -> Vector:  # R v
        return tuple(define(sum((rotation[i][k] * v[k] for k in range(3)), sympy.S.Zero)) for i in range(3))

    def times_transpose(rotation: Matrix3, e: Matrix3) -> Matrix3:  # R Eᵀ
        return tuple(tuple(define(sum((rotation[i][k] * e[j][k] for k in range(3)), sympy.S.Zero)) for j in range(3))
                     for i in range(3))

    by_frame = {joint.frame: joint for joint in joints}
    needed = {frame for frame, _ in points.values()} | {body.frame for body in bodies}
    for joint in reversed(joints):  # the frames on the way to a point's or a body's frame
        if joint.frame in needed:
            needed.add(joint.parent)
    zero = (sympy.S.Zero,) * 3
    rotation: dict[str, Matrix3] = {base: tuple(zip(*base_rotation))}
    origin: dict[str, Vector] = {base: tuple(sympy.sympify(e) for e in base_origin)}
    velocity: dict[str, Vector] = {base: zero}
    angular: dict[str, Vector] = {base: zero}
    world_axis: dict[str, Vector] = {}
    for joint in joints:
        frame, parent = joint.frame, joint.parent
        if frame not in needed:
            continue
        fixed = rotation[parent] if joint.orientation is None else times_transpose(rotation[parent], joint.orientation)
        arm = rotate(rotation[parent], joint.location)
        omega = angular[parent]
        q, u = coordinates[joint.coordinate], speeds[joint.coordinate]
        if joint.kind == "rotation":
            turn = coordinate_rotation(joint.axis, define(sympy.cos(q)), define(sympy.sin(q)))
            rotation[frame] = times_transpose(fixed, turn)
            axis = world_axis[frame] = rotate(rotation[frame], joint.axis)
            angular[frame] = tuple(define(w + a * u) for w, a in zip(omega, axis))
            slide = zero
        else:  # a translation along the axis of the joint frame
            rotation[frame] = fixed
            axis = world_axis[frame] = rotate(fixed, joint.axis)
            angular[frame] = omega
            arm = tuple(define(r + a * q) for r, a in zip(arm, axis))
            slide = tuple(a * u for a in axis)
        origin[frame] = tuple(define(o + r) for o, r in zip(origin[parent], arm))
        velocity[frame] = tuple(define(v + c + s) for v, c, s in zip(velocity[parent], _cross(omega, arm), slide))

    def place(frame: str, d: Vector) -> tuple[Vector, Vector, Vector]:
        """The world position (assigned), velocity and arm ``R d`` of the point ``d`` of ``frame``."""
        arm = rotate(rotation[frame], d)
        position = tuple(define(o + r) for o, r in zip(origin[frame], arm))
        moving = tuple(v + c for v, c in zip(velocity[frame], _cross(angular[frame], arm)))
        return position, moving, arm

    n = len(speeds)
    result: dict[str, PointKinematics] = {}
    for name, (frame, d) in points.items():
        position, moving, _ = place(frame, d)
        jacobian = sympy.zeros(3, n)
        current = frame
        while current in by_frame:
            joint = by_frame[current]
            axis = world_axis[current]
            column = (_cross(axis, tuple(p - o for p, o in zip(position, origin[current]))) if joint.kind == "rotation"
                      else axis)
            for i in range(3):
                jacobian[i, joint.coordinate] = column[i]
            current = joint.parent
        result[name] = PointKinematics(name, sympy.ImmutableMatrix(position), sympy.ImmutableMatrix(moving),
                                       sympy.ImmutableMatrix(jacobian))
    kinetic, potential = sympy.S.Zero, sympy.S.Zero
    for body in bodies:
        position, moving, _ = place(body.frame, body.com)
        v = tuple(define(e) for e in moving)
        w = tuple(define(sum((rotation[body.frame][k][i] * angular[body.frame][k] for k in range(3)), sympy.S.Zero))
                  for i in range(3))
        spin = sum((body.inertia[i][j] * w[i] * w[j] for i in range(3) for j in range(3)), sympy.S.Zero)
        kinetic += define((body.mass * (v[0]**2 + v[1]**2 + v[2]**2) + spin) / 2)
        potential += body.mass * gravity * position[1]
    return PointProgram(tuple(assignments), MappingProxyType(result), kinetic, potential)


def _cross(a: Vector, b: Vector) -> Vector:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
