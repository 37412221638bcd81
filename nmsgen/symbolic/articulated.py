"""The forward dynamics in O(N): the articulated-body algorithm as a straight-line SymPy program.

``u̇ = M⁻¹ f`` formed from the mass matrix and an LDLᵀ factorisation costs O(N³); the
articulated-body algorithm (Featherstone 2008, *Rigid Body Dynamics Algorithms*, ch. 7, table 7.1)
gives the same accelerations in O(N), in three passes over the tree of joint frames:

1. outward: each frame's spatial velocity ``v_i = X_i v_λ + S_i u_i`` and velocity-product
   acceleration ``c_i = v_i × S_i u_i``; the bias force ``p_i = v_i ×* I_i v_i − f_ext``;
2. inward: the articulated inertia ``I^A`` and bias ``p^A`` of each subtree, with
   ``U = I^A S``, ``D = Sᵀ U``, ``u = τ − Sᵀ p^A`` and the parent taking
   ``Xᵀ (I^A − U Uᵀ/D) X`` and ``Xᵀ (p^A + I^a c + U u/D)``;
3. outward: ``u̇_i = (u − Uᵀ (X_i a_λ + c_i)) / D``, ``a_i = X_i a_λ + c_i + S_i u̇_i``, gravity
   entering as an upward acceleration of the base.

Everything is in the frames' own coordinates (Plücker transforms ``X = rot(E) xlt(r)``: E the
3 × 3 coordinate rotation parent → child, r the child's origin in the parent), so a chain never
builds an absolute rotation. A joint is one coordinate of a :data:`nmsgen.symbolic.articulated.JOINT_KINDS` kind: its motion
subspace S (6-vector, constant in the child frame) and its transform ``X_J(q)``; a rotation
about a body-fixed axis and a translation along one are the two kinds, and a multi-axis joint is
a sequence of them through massless intermediate frames. Planar trees (z hinges) are the case
whose out-of-plane half is never needed: it is pruned with everything else the accelerations do
not use. Every intermediate is an assignment to a symbol ``<prefix><index>``, as in
:mod:`nmsgen.symbolic.recursive`; the tests check the accelerations against ``M⁻¹ f``.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping

import sympy

from .angles import exact_angle
from .coordinates import coordinate_values, exact, transform_amount, transforms_of
from .recursive import EvaluationProgram

Vector = tuple  # three SymPy expressions
Matrix3 = tuple  # three rows of three SymPy expressions

ZERO = sympy.S.Zero
ZERO_VECTOR: Vector = (ZERO, ZERO, ZERO)
UNIT_AXES: Mapping[str, Vector] = MappingProxyType({
    "x": (sympy.S.One, ZERO, ZERO), "y": (ZERO, sympy.S.One, ZERO), "z": (ZERO, ZERO, sympy.S.One)})


@dataclass(frozen=True)
class Transform:
    """A Plücker coordinate transform parent → child, ``X = rot(E) xlt(r)``: ``rotation`` E maps
    parent coordinates to child coordinates (None: the identity), ``translation`` r (m) is the
    child frame's origin in parent coordinates."""

    rotation: Matrix3 | None
    translation: Vector


@dataclass(frozen=True)
class JointKind:
    """What the algorithm needs of one kind of one-coordinate joint along ``axis`` (a unit vector
    in the child frame, which is also the parent's at q = 0): its motion subspace
    ``(angular, linear)`` and its transform ``X_J(q)``."""

    motion_subspace: Callable[[Vector], tuple[Vector, Vector]]
    transform: Callable[["_Builder", Vector, sympy.Expr], Transform]


@dataclass(frozen=True)
class Joint:
    """One coordinate's joint: it moves ``frame`` relative to ``parent`` (the base's name for the
    root), located at ``location`` (m, parent coordinates) and rotated by ``orientation`` (E of
    the fixed part of the transform, parent → joint frame; None: aligned), then by its own
    motion of ``kind`` about or along ``axis``."""

    frame: str
    parent: str
    coordinate: int
    kind: str
    axis: Vector
    location: Vector
    orientation: Matrix3 | None = None


@dataclass(frozen=True)
class JointMotion:
    """One axis of a transform joint: a rotation about (``kind`` ``"rotation"``) or a translation
    along (``"translation"``) the unit ``axis`` by ``amount`` (rad or m), an expression of at most
    one degree of freedom, the coordinate of index ``coordinate`` (None: a constant). A
    translation's axis is in the joint frame in the parent, a rotation's in the frame the joint's
    previous rotations reached (OpenSim's SpatialTransform)."""

    kind: str
    axis: Vector
    amount: sympy.Expr
    coordinate: int | None


@dataclass(frozen=True)
class TransformJoint:
    """A joint whose child frame is a function of coordinates (sliders, planar bases, custom
    joints, frame offsets, locked and coupled coordinates): the joint frame in the parent
    (``location``, m, parent coordinates; ``orientation``, E parent → joint frame, None: aligned),
    translated by its translations and turned by its rotations in sequence (``motions``), is the
    joint frame in the child (``child_location``, m, child coordinates; ``child_orientation``, E
    child → joint frame)."""

    name: str
    parent: str
    child: str
    location: Vector
    orientation: Matrix3 | None
    motions: tuple[JointMotion, ...]
    child_location: Vector = ZERO_VECTOR
    child_orientation: Matrix3 | None = None


@dataclass(frozen=True)
class RigidBody:
    """A rigid body (or particle: zero ``inertia``) fixed in ``frame``: mass (kg), centre of mass
    ``com`` (m, frame coordinates), ``inertia`` about the centre of mass (kg m², frame axes)."""

    frame: str
    mass: sympy.Expr
    com: Vector
    inertia: Matrix3


@dataclass(frozen=True)
class PointForce:
    """A force with world components ``force`` (N) at ``point`` (m, coordinates of ``frame``)."""

    frame: str
    point: Vector
    force: Vector


@dataclass(frozen=True)
class ArticulatedProgram:
    """Assignments ``(symbol, expression)`` in evaluation order, then the accelerations u̇ (one
    per coordinate, in coordinate order) in their symbols."""

    assignments: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    accelerations: sympy.ImmutableMatrix

    def substituted(self) -> sympy.ImmutableMatrix:
        """The accelerations with every intermediate substituted (for checks on small models)."""
        values: dict[sympy.Symbol, sympy.Expr] = {}
        for symbol, expression in self.assignments:
            values[symbol] = expression.xreplace(values)
        return self.accelerations.xreplace(values)


class _Builder:
    """Collects assignments; products and sums of atoms stay inline only when trivial."""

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

    def vector(self, v) -> Vector:
        return tuple(self.define(e) for e in v)

    def matrix(self, m) -> Matrix3:
        return tuple(tuple(self.define(e) for e in row) for row in m)

    def symmetric(self, m) -> Matrix3:
        """A symmetric matrix from (at least) its upper triangle, each entry defined once."""
        upper = {(i, j): self.define(m[i][j]) for i in range(3) for j in range(i, 3)}
        return tuple(tuple(upper[(min(i, j), max(i, j))] for j in range(3)) for i in range(3))


# -- 3-vectors and 3 × 3 matrices -------------------------------------------------------------

def _cross(a: Vector, b: Vector) -> Vector:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Vector, b: Vector) -> sympy.Expr:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _add(a: Vector, b: Vector) -> Vector:
    return tuple(x + y for x, y in zip(a, b))


def _scale(k: sympy.Expr, a: Vector) -> Vector:
    return tuple(k * x for x in a)


def _apply(m: Matrix3, v: Vector) -> Vector:
    return tuple(_dot(row, v) for row in m)


def _apply_transpose(m: Matrix3, v: Vector) -> Vector:
    return tuple(m[0][j] * v[0] + m[1][j] * v[1] + m[2][j] * v[2] for j in range(3))


def _product(a: Matrix3, b: Matrix3) -> Matrix3:
    return tuple(tuple(sum((a[i][k] * b[k][j] for k in range(3)), ZERO) for j in range(3)) for i in range(3))


def _transpose(a: Matrix3) -> Matrix3:
    return tuple(tuple(a[j][i] for j in range(3)) for i in range(3))


def _skew(r: Vector) -> Matrix3:
    return ((ZERO, -r[2], r[1]), (r[2], ZERO, -r[0]), (-r[1], r[0], ZERO))


def _sum_matrices(a: Matrix3, b: Matrix3) -> Matrix3:
    return tuple(tuple(a[i][j] + b[i][j] for j in range(3)) for i in range(3))


def coordinate_rotation(axis: Vector, cosine: sympy.Expr, sine: sympy.Expr) -> Matrix3:
    """E of a rotation by the angle (cosine, sine) about the unit ``axis``: the coordinates in the
    rotated frame of a vector given in the original one, ``E = c 1 − s [a]× + (1 − c) a aᵀ``."""
    skew = _skew(axis)
    return tuple(tuple((cosine if i == j else ZERO) - sine * skew[i][j] + (1 - cosine) * axis[i] * axis[j]
                       for j in range(3)) for i in range(3))


def _rotation_transform(build: _Builder, axis: Vector, q: sympy.Expr) -> Transform:
    cosine, sine = build.define(sympy.cos(q)), build.define(sympy.sin(q))
    return Transform(build.matrix(coordinate_rotation(axis, cosine, sine)), ZERO_VECTOR)


def _translation_transform(build: _Builder, axis: Vector, q: sympy.Expr) -> Transform:
    return Transform(None, _scale(q, axis))


#: The one-coordinate joint kinds: a rotation about a body-fixed axis, a translation along one.
JOINT_KINDS: Mapping[str, JointKind] = MappingProxyType({
    "rotation": JointKind(lambda axis: (axis, ZERO_VECTOR), _rotation_transform),
    "translation": JointKind(lambda axis: (ZERO_VECTOR, axis), _translation_transform),
})


# -- spatial vectors and inertias (Featherstone's notation; 6-vectors as pairs of 3-vectors) ----

def _compose(joint: Transform, fixed: Transform) -> Transform:
    """``X_J X_T`` as one transform: rot(E_J) xlt(r_J) rot(E_T) xlt(r_T) = rot(E_J E_T) xlt(E_Tᵀ r_J + r_T)."""
    if fixed.rotation is None:
        return Transform(joint.rotation, _add(joint.translation, fixed.translation))
    rotation = fixed.rotation if joint.rotation is None else _product(joint.rotation, fixed.rotation)
    return Transform(rotation, _add(_apply_transpose(fixed.rotation, joint.translation), fixed.translation))


def _transform_motion(x: Transform, motion: tuple[Vector, Vector]) -> tuple[Vector, Vector]:
    """``X m``: angular ``E w``, linear ``E (v − r × w)``."""
    w, v = motion
    linear = tuple(a - b for a, b in zip(v, _cross(x.translation, w)))
    if x.rotation is None:
        return w, linear
    return _apply(x.rotation, w), _apply(x.rotation, linear)


def _force_to_parent(x: Transform, force: tuple[Vector, Vector]) -> tuple[Vector, Vector]:
    """``Xᵀ f`` (child → parent coordinates): ``f_λ = Eᵀ f``, ``n_λ = Eᵀ n + r × f_λ``."""
    n, f = force
    if x.rotation is not None:
        n, f = _apply_transpose(x.rotation, n), _apply_transpose(x.rotation, f)
    return _add(n, _cross(x.translation, f)), f


def _cross_motion(a: tuple[Vector, Vector], b: tuple[Vector, Vector]) -> tuple[Vector, Vector]:
    """``a × b`` of two motion vectors."""
    return _cross(a[0], b[0]), _add(_cross(a[0], b[1]), _cross(a[1], b[0]))


def _cross_force(a: tuple[Vector, Vector], f: tuple[Vector, Vector]) -> tuple[Vector, Vector]:
    """``a ×* f``: a motion vector acting on a force vector."""
    return _add(_cross(a[0], f[0]), _cross(a[1], f[1])), _cross(a[0], f[1])


@dataclass(frozen=True)
class SpatialInertia:
    """A symmetric 6 × 6 (articulated) inertia ``[[A, B], [Bᵀ, C]]`` about a frame's origin, in its
    coordinates: ``(n, f) = (A w + B v, Bᵀ w + C v)``."""

    angular: Matrix3
    coupling: Matrix3
    linear: Matrix3

    def times(self, m: tuple[Vector, Vector]) -> tuple[Vector, Vector]:
        w, v = m
        return (_add(_apply(self.angular, w), _apply(self.coupling, v)),
                _add(_apply_transpose(self.coupling, w), _apply(self.linear, v)))

    def plus(self, other: "SpatialInertia") -> "SpatialInertia":
        return SpatialInertia(_sum_matrices(self.angular, other.angular), _sum_matrices(self.coupling, other.coupling),
                              _sum_matrices(self.linear, other.linear))


def _zero_inertia() -> SpatialInertia:
    zero = ((ZERO,) * 3,) * 3
    return SpatialInertia(zero, zero, zero)


def _body_inertia(body: RigidBody) -> SpatialInertia:
    """A rigid body's inertia about its frame's origin: ``[[I_c + m c̃ c̃ᵀ, m c̃], [m c̃ᵀ, m 1]]``."""
    m, c = body.mass, body.com
    square = _dot(c, c)
    angular = tuple(tuple(body.inertia[i][j] + m * ((square if i == j else ZERO) - c[i] * c[j]) for j in range(3))
                    for i in range(3))
    coupling = tuple(tuple(m * e for e in row) for row in _skew(c))
    linear = tuple(tuple(m if i == j else ZERO for j in range(3)) for i in range(3))
    return SpatialInertia(angular, coupling, linear)


def _inertia_to_parent(build: _Builder, x: Transform, inertia: SpatialInertia) -> SpatialInertia:
    """``Xᵀ I X`` with X = rot(E) xlt(r): rotate each block (``Eᵀ · E``), then shift by r:
    ``A − P − Pᵀ − r̃ C r̃``, ``B − (C r̃)ᵀ``, C, with ``P = B r̃``."""
    a, b, c = inertia.angular, inertia.coupling, inertia.linear
    if x.rotation is not None:
        e, et = x.rotation, _transpose(x.rotation)
        a = build.symmetric(_product(et, build.matrix(_product(a, e))))
        b = build.matrix(_product(et, build.matrix(_product(b, e))))
        c = build.symmetric(_product(et, build.matrix(_product(c, e))))
    r = x.translation
    if all(e == 0 for e in r):
        return SpatialInertia(a, b, c)
    skew = _skew(r)
    p = build.matrix(_product(b, skew))
    q = build.matrix(_product(c, skew))
    rcr = _product(skew, q)
    angular = build.symmetric(tuple(tuple(a[i][j] - p[i][j] - p[j][i] - rcr[i][j] for j in range(3))
                                    for i in range(3)))
    coupling = build.matrix(tuple(tuple(b[i][j] - q[j][i] for j in range(3)) for i in range(3)))
    return SpatialInertia(angular, coupling, c)


def _defined_inertia(build: _Builder, inertia: SpatialInertia) -> SpatialInertia:
    return SpatialInertia(build.symmetric(inertia.angular), build.matrix(inertia.coupling),
                          build.symmetric(inertia.linear))


def _six(pair: tuple[Vector, Vector]) -> tuple[sympy.Expr, ...]:
    return tuple(pair[0]) + tuple(pair[1])


def _pair(six) -> tuple[Vector, Vector]:
    return tuple(six[:3]), tuple(six[3:])


def _inertia_entries(inertia: SpatialInertia) -> list[list[sympy.Expr]]:
    """The 6 × 6 matrix of an inertia."""
    a, b, c = inertia.angular, inertia.coupling, inertia.linear
    return [list(a[i]) + list(b[i]) for i in range(3)] + [[b[j][i] for j in range(3)] + list(c[i]) for i in range(3)]


def _from_entries(m) -> SpatialInertia:
    return SpatialInertia(tuple(tuple(m[i][j] for j in range(3)) for i in range(3)),
                          tuple(tuple(m[i][j + 3] for j in range(3)) for i in range(3)),
                          tuple(tuple(m[i + 3][j + 3] for j in range(3)) for i in range(3)))


def _prune(assignments: list, outputs) -> tuple:
    """The assignments the outputs need, in order."""
    needed = set().union(*(sympy.sympify(e).free_symbols for e in outputs)) if outputs else set()
    kept = []
    for symbol, expression in reversed(assignments):
        if symbol in needed:
            kept.append((symbol, expression))
            needed |= expression.free_symbols
    return tuple(reversed(kept))


@dataclass(frozen=True)
class _Frame:
    """One moving frame as the passes see it: its parent, coordinate, transform parent → frame,
    motion subspace, lumped inertia and external spatial force (both in the frame's coordinates).

    A frame of a transform joint (:class:`nmsgen.symbolic.articulated.TransformJoint`) may have no
    coordinate (``subspace`` None: fixed to its parent), and states the joint velocity ``product``
    v_J its velocity-product acceleration is ``v × v_J + bias`` of (``bias`` the joint's
    ``c_J = Ṡ q̇``); without them a frame's joint velocity is ``S u`` and its bias zero."""

    name: str
    parent: str
    coordinate: int | None
    transform: Transform
    subspace: tuple[Vector, Vector] | None
    inertia: SpatialInertia
    external: tuple[Vector, Vector]
    product: tuple[Vector, Vector] | None = None
    bias: tuple[Vector, Vector] | None = None


def program(joints: tuple[Joint, ...], bodies: tuple[RigidBody, ...], loads: tuple[PointForce, ...],
            base: str, base_rotation: Matrix3, gravity: sympy.Expr, generalized_forces: tuple[sympy.Expr, ...],
            coordinates: tuple[sympy.Symbol, ...], speeds: tuple[sympy.Symbol, ...],
            prefix: str = "a") -> ArticulatedProgram:
    """The articulated-body program of a tree in its joints' own frames (``joints`` in topological
    order: a joint's parent frame is ``base`` or moved by an earlier joint).

    ``base_rotation`` is E of the base frame (world → base coordinates); gravity (m/s²) points
    along the world's −y; ``generalized_forces`` are the forces conjugate to the coordinates
    (joint and limit torques, muscles' r F; N m or N); ``loads`` are world-frame point forces."""
    build = _Builder(prefix)
    frames, upward = _local_frames(build, joints, bodies, loads, base, base_rotation, gravity, coordinates,
                                   speeds)
    return _passes(build, frames, base, upward, generalized_forces, speeds)


def _local_frames(build: _Builder, joints, bodies, loads, base: str, base_rotation: Matrix3, gravity: sympy.Expr,
                  coordinates, speeds) -> tuple[tuple["_Frame", ...], tuple[Vector, Vector]]:
    """The frames of ``joints`` (:class:`Joint` or :class:`TransformJoint` records) in their own
    coordinates, and the base's upward acceleration."""
    if joints and isinstance(joints[0], TransformJoint):
        skeleton = [f for joint in joints for f in _transform_joint_frames(build, joint, coordinates, speeds)]
    else:
        skeleton = []
        for joint in joints:
            kind = JOINT_KINDS[joint.kind]
            x = _compose(kind.transform(build, joint.axis, coordinates[joint.coordinate]),
                         Transform(joint.orientation, joint.location))
            skeleton.append(_Frame(joint.frame, joint.parent, joint.coordinate,
                                   Transform(None if x.rotation is None else build.matrix(x.rotation),
                                             build.vector(x.translation)),
                                   JOINT_KINDS[joint.kind].motion_subspace(joint.axis), None, None))
    by_frame = {frame.name: frame for frame in skeleton}
    transform = {frame.name: frame.transform for frame in skeleton}
    inertia = {frame.name: _zero_inertia() for frame in skeleton}
    for body in bodies:
        if body.frame in inertia:
            inertia[body.frame] = inertia[body.frame].plus(_body_inertia(body))
    # World point forces in their frames' coordinates (the orientation only where one is needed).
    orientation: dict[str, Matrix3] = {base: base_rotation}

    def world_to_frame(frame: str) -> Matrix3:
        if frame not in orientation:
            parent = world_to_frame(by_frame[frame].parent)
            rotation = transform[frame].rotation
            orientation[frame] = parent if rotation is None else build.matrix(_product(rotation, parent))
        return orientation[frame]

    external = {frame.name: (ZERO_VECTOR, ZERO_VECTOR) for frame in skeleton}
    for load in loads:
        if load.frame not in external:
            continue  # a force on the fixed base does no work
        force = build.vector(_apply(world_to_frame(load.frame), load.force))
        n, f = external[load.frame]
        external[load.frame] = (_add(n, _cross(load.point, force)), _add(f, force))
    frames = tuple(_Frame(f.name, f.parent, f.coordinate, f.transform, f.subspace, inertia[f.name], external[f.name],
                          f.product, f.bias) for f in skeleton)
    return frames, (ZERO_VECTOR, tuple(_apply(base_rotation, (ZERO, gravity, ZERO))))


def _transform_joint_frames(build: _Builder, joint: TransformJoint, coordinates, speeds) -> list[_Frame]:
    """The frames of one transform joint (inertia and external force still empty): one per degree
    of freedom it depends on, at the child frame C, the first carrying the whole transform
    parent → C and the others the identity (massless, chained); none but one fixed frame when
    it has no degree of freedom.

    The motion subspace of coordinate j, in C's coordinates, is ``S_j = Σ_k a_k'(q_j) X_{C←F_k} s_k``
    over the joint's axes k it drives (amount a_k, unit motion s_k of axis k in the frame F_k it
    moves, F the frame after the translations for a translation); the joint velocity
    ``v_J = Σ_k ρ_k w_k`` (``w_k = X_{C←F_k} s_k``, ``ρ_k = a_k' q̇_j``) and, since
    ``d/dt (X_{C←F} m) = −v_{C/F} × X_{C←F} m``, ``c_J = Ṡ q̇ = Σ_k (a_k'' q̇_j² w_k − ρ_k v_{C/F_k} × w_k)``
    with ``v_{C/F_k}`` the velocity of C relative to F_k (the rotations after axis k); the last
    frame carries ``v_J`` and ``c_J``."""
    zero = (ZERO_VECTOR, ZERO_VECTOR)
    rotations = [m for m in joint.motions if m.kind == "rotation"]
    translations = [m for m in joint.motions if m.kind == "translation"]
    # X_{C←B}, B the joint frame in the child: C's axes E_{B←C}ᵀ, its origin −E_{B←C} c (B coordinates).
    e_bc = joint.child_orientation
    offset = joint.child_location if e_bc is None else _apply(e_bc, joint.child_location)
    x = Transform(None if e_bc is None else _transpose(e_bc), tuple(-e for e in offset))
    unit: list[tuple[Vector, Vector]] = []  # w_k, in the order of joint.motions' rotations then translations
    for motion in reversed(rotations):
        unit.append(_pair(build.vector(_six(_transform_motion(x, (motion.axis, ZERO_VECTOR))))))
        e = _rotation_transform(build, motion.axis, motion.amount).rotation
        x = _compose(x, Transform(e, ZERO_VECTOR))
        x = Transform(None if x.rotation is None else build.matrix(x.rotation), build.vector(x.translation))
    unit.reverse()
    for motion in translations:
        unit.append(_pair(build.vector(_six(_transform_motion(x, (ZERO_VECTOR, motion.axis))))))
    moved = ZERO_VECTOR
    for motion in translations:
        moved = _add(moved, _scale(motion.amount, motion.axis))
    whole = _compose(_compose(x, Transform(None, moved)), Transform(joint.orientation, joint.location))
    whole = Transform(None if whole.rotation is None else build.matrix(whole.rotation), build.vector(whole.translation))
    motions = rotations + translations
    slopes, rates, curvature_terms = [], [], []
    for motion in motions:
        if motion.coordinate is None:
            slopes.append(ZERO), rates.append(ZERO), curvature_terms.append(ZERO)
            continue
        q, u = coordinates[motion.coordinate], speeds[motion.coordinate]
        slope = build.define(sympy.diff(motion.amount, q))
        slopes.append(slope)
        rates.append(build.define(slope * u))
        curvature_terms.append(build.define(sympy.diff(motion.amount, q, 2) * u**2))
    order = list(dict.fromkeys(m.coordinate for m in motions if m.coordinate is not None))
    if not order:
        return [_Frame(joint.child, joint.parent, None, whole, None, _zero_inertia(), zero)]
    # v_{C/F_k} is the rotations' velocity after axis k (all of them for a translation).
    rotating, bias = zero, zero
    for k in list(reversed(range(len(rotations)))) + list(range(len(rotations), len(motions))):
        if motions[k].coordinate is None:
            continue
        w, crossed = unit[k], _cross_motion(rotating, unit[k])
        bias = tuple(_add(b, _add(_scale(curvature_terms[k], wk), _scale(-rates[k], ck)))
                     for b, wk, ck in zip(bias, w, crossed))
        if k < len(rotations):
            rotating = tuple(_add(v, _scale(rates[k], wk)) for v, wk in zip(rotating, w))
    joint_velocity = zero
    for k, w in enumerate(unit):
        joint_velocity = tuple(_add(v, _scale(rates[k], wk)) for v, wk in zip(joint_velocity, w))
    frames = []
    for position, coordinate in enumerate(order):
        column = zero
        for k, motion in enumerate(motions):
            if motion.coordinate == coordinate:
                column = tuple(_add(c, _scale(slopes[k], wk)) for c, wk in zip(column, unit[k]))
        last = position == len(order) - 1
        frames.append(_Frame(
            joint.child if last else f"{joint.name}:{position}",
            joint.parent if position == 0 else f"{joint.name}:{position - 1}",
            coordinate, whole if position == 0 else Transform(None, ZERO_VECTOR),
            _pair(build.vector(_six(column))), _zero_inertia(), zero,
            _pair(build.vector(_six(joint_velocity))) if last else zero,
            _pair(build.vector(_six(bias))) if last else None))
    return frames


def recursive_program(joints: tuple[Joint, ...], bodies: tuple[RigidBody, ...], loads: tuple[PointForce, ...],
                      base: str, base_rotation: Matrix3, gravity: sympy.Expr,
                      generalized_forces: tuple[sympy.Expr, ...], coordinates: tuple[sympy.Symbol, ...],
                      speeds: tuple[sympy.Symbol, ...], prefix: str = "s") -> EvaluationProgram:
    """M and f of the same tree (arguments as for :func:`program`) by the spatial forms of the
    composite-rigid-body algorithm and the recursive Newton–Euler algorithm with zero joint
    accelerations (Featherstone 2008, ch. 5–6): ``f = τ − bias``, ``M_ii = Sᵢᵀ Iᶜᵢ Sᵢ`` and, up the
    tree, ``M_ij = S_jᵀ (X…ᵀ Iᶜᵢ Sᵢ)``."""
    build = _Builder(prefix)
    frames, upward = _local_frames(build, joints, bodies, loads, base, base_rotation, gravity, coordinates,
                                   speeds)
    n = len(speeds)
    by_name = {frame.name: frame for frame in frames}
    velocity: dict[str, tuple[Vector, Vector]] = {base: (ZERO_VECTOR, ZERO_VECTOR)}
    acceleration: dict[str, tuple[Vector, Vector]] = {base: upward}
    force: dict[str, tuple[Vector, Vector]] = {}
    inertia = {frame.name: _defined_inertia(build, frame.inertia) for frame in frames}
    for frame in frames:
        joint_velocity = _column_velocity(frame, speeds)
        carried = _transform_motion(frame.transform, velocity[frame.parent])
        v = _pair(build.vector(_six((_add(carried[0], joint_velocity[0]), _add(carried[1], joint_velocity[1])))))
        velocity[frame.name] = v
        bias = _cross_motion(v, joint_velocity if frame.product is None else frame.product)
        if frame.bias is not None:
            bias = (_add(bias[0], frame.bias[0]), _add(bias[1], frame.bias[1]))
        moved = _transform_motion(frame.transform, acceleration[frame.parent])
        a = _pair(build.vector(_six((_add(moved[0], bias[0]), _add(moved[1], bias[1])))))
        acceleration[frame.name] = a
        body = inertia[frame.name]
        inertial = body.times(a)
        gyroscopic = _cross_force(v, body.times(v))
        force[frame.name] = (tuple(x + y - z for x, y, z in zip(inertial[0], gyroscopic[0], frame.external[0])),
                             tuple(x + y - z for x, y, z in zip(inertial[1], gyroscopic[1], frame.external[1])))
    composite = dict(inertia)
    bias_torque: dict[str, sympy.Expr] = {}
    for frame in reversed(frames):
        f = _pair(build.vector(_six(force[frame.name])))
        s = frame.subspace
        if s is not None:
            bias_torque[frame.name] = build.define(_dot(s[0], f[0]) + _dot(s[1], f[1]))
        if frame.parent in force:
            moved = _force_to_parent(frame.transform, f)
            force[frame.parent] = (_add(force[frame.parent][0], moved[0]), _add(force[frame.parent][1], moved[1]))
            reduced = _defined_inertia(build, composite[frame.name])
            composite[frame.parent] = composite[frame.parent].plus(_inertia_to_parent(build, frame.transform, reduced))
    # M = Σ over pairs of frames (one an ancestor of the other) of S_jᵀ (X…ᵀ Iᶜᵢ Sᵢ), added into the
    # entries of their coordinates: a coordinate that drives several joints (a coupler) sums them.
    matrix = sympy.zeros(n, n)
    for frame in frames:
        if frame.subspace is None:
            continue
        column = _pair(build.vector(_six(_defined_inertia(build, composite[frame.name]).times(frame.subspace))))
        s = frame.subspace
        i = frame.coordinate
        matrix[i, i] += build.define(_dot(s[0], column[0]) + _dot(s[1], column[1]))
        current = frame
        while current.parent in by_name:
            column = _pair(build.vector(_six(_force_to_parent(current.transform, column))))
            current = by_name[current.parent]
            s = current.subspace
            if s is None:
                continue
            entry = build.define(_dot(s[0], column[0]) + _dot(s[1], column[1]))
            matrix[i, current.coordinate] += entry
            matrix[current.coordinate, i] += entry
    forcing = list(generalized_forces)
    for frame in frames:
        if frame.subspace is not None:
            forcing[frame.coordinate] -= bias_torque[frame.name]
    outputs = list(matrix) + forcing
    return EvaluationProgram(_prune(build.assignments, outputs), sympy.ImmutableMatrix(matrix),
                             sympy.ImmutableMatrix(n, 1, forcing))


def _column_velocity(frame: _Frame, speeds: tuple[sympy.Expr, ...]) -> tuple[Vector, Vector]:
    """``S u`` of one frame's coordinate (zero for a frame fixed to its parent)."""
    if frame.subspace is None:
        return ZERO_VECTOR, ZERO_VECTOR
    s, u = frame.subspace, speeds[frame.coordinate]
    return _scale(u, s[0]), _scale(u, s[1])


def _passes(build: _Builder, frames: tuple[_Frame, ...], base: str, base_acceleration: tuple[Vector, Vector],
            generalized_forces: tuple[sympy.Expr, ...], speeds: tuple[sympy.Symbol, ...]) -> ArticulatedProgram:
    """The three passes of the algorithm over ``frames`` (topological order); the base moves with
    ``base_acceleration`` (gravity as an upward acceleration), not with any velocity."""
    velocity: dict[str, tuple[Vector, Vector]] = {}
    bias_acceleration: dict[str, tuple[Vector, Vector]] = {}
    for frame in frames:
        joint_velocity = _column_velocity(frame, speeds)
        product = joint_velocity if frame.product is None else frame.product
        if frame.parent in velocity:
            carried = _transform_motion(frame.transform, velocity[frame.parent])
            velocity[frame.name] = _pair(build.vector(_six((_add(carried[0], joint_velocity[0]),
                                                            _add(carried[1], joint_velocity[1])))))
            bias = _cross_motion(velocity[frame.name], product)
            if frame.bias is not None:
                bias = (_add(bias[0], frame.bias[0]), _add(bias[1], frame.bias[1]))
            bias_acceleration[frame.name] = _pair(build.vector(_six(bias)))
        else:  # the base does not move: v = S u and c = v × S u = 0 (plus a transform joint's c_J)
            velocity[frame.name] = _pair(build.vector(_six(joint_velocity)))
            bias_acceleration[frame.name] = ((ZERO_VECTOR, ZERO_VECTOR) if frame.bias is None
                                             else _pair(build.vector(_six(frame.bias))))

    # Bias forces v ×* I v − f_ext of the bodies alone.
    articulated = {frame.name: _defined_inertia(build, frame.inertia) for frame in frames}
    articulated_bias: dict[str, tuple[Vector, Vector]] = {}
    for frame in frames:
        v = velocity[frame.name]
        n, f = _cross_force(v, articulated[frame.name].times(v))
        articulated_bias[frame.name] = _pair(build.vector(_six(
            (tuple(a - b for a, b in zip(n, frame.external[0])), tuple(a - b for a, b in zip(f, frame.external[1]))))))

    # Inward pass: articulated inertias and biases.
    column: dict[str, tuple[Vector, Vector]] = {}
    inverse_pivot: dict[str, sympy.Expr] = {}
    remainder: dict[str, sympy.Expr] = {}
    for frame in reversed(frames):
        name = frame.name
        inertia_a = _defined_inertia(build, articulated[name])
        bias_a = _pair(build.vector(_six(articulated_bias[name])))
        s = frame.subspace
        if s is None:  # fixed to its parent: the whole inertia and bias move on, I^A c added
            if frame.parent in articulated:
                c6 = _six(bias_acceleration[name])
                entries = _inertia_entries(inertia_a)
                pushed = tuple(_six(bias_a)[i] + sum((entries[i][j] * c6[j] for j in range(6)), ZERO)
                               for i in range(6))
                parent = frame.parent
                articulated[parent] = articulated[parent].plus(_inertia_to_parent(build, frame.transform, inertia_a))
                moved = _force_to_parent(frame.transform, _pair(build.vector(pushed)))
                articulated_bias[parent] = (_add(articulated_bias[parent][0], moved[0]),
                                            _add(articulated_bias[parent][1], moved[1]))
            continue
        u_column = _pair(build.vector(_six(inertia_a.times(s))))
        pivot = build.define(_dot(s[0], u_column[0]) + _dot(s[1], u_column[1]))
        inverse = build.define(1 / pivot)
        torque = build.define(generalized_forces[frame.coordinate] - _dot(s[0], bias_a[0]) - _dot(s[1], bias_a[1]))
        column[name], inverse_pivot[name], remainder[name] = u_column, inverse, torque
        if frame.parent not in articulated:
            continue
        u6 = _six(u_column)
        scaled = build.vector(tuple(e * inverse for e in u6))
        entries = _inertia_entries(inertia_a)
        # I^a = I^A − U Uᵀ / D; the rows and columns along a unit-axis S vanish exactly.
        along = [k for k, e in enumerate(_six(s)) if e != 0]
        unit_axis = len(along) == 1 and _six(s)[along[0]] == 1
        reduced = [[ZERO if unit_axis and along[0] in (i, j) else entries[i][j] - u6[i] * scaled[j]
                    for j in range(6)] for i in range(6)]
        reduced_inertia = _defined_inertia(build, _from_entries(reduced))
        c6 = _six(bias_acceleration[name])
        pushed = tuple(_six(bias_a)[i] + sum((reduced[i][j] * c6[j] for j in range(6)), ZERO) + scaled[i] * torque
                       for i in range(6))
        parent = frame.parent
        articulated[parent] = articulated[parent].plus(_inertia_to_parent(build, frame.transform, reduced_inertia))
        moved = _force_to_parent(frame.transform, _pair(build.vector(pushed)))
        articulated_bias[parent] = (_add(articulated_bias[parent][0], moved[0]),
                                    _add(articulated_bias[parent][1], moved[1]))

    # Outward pass: accelerations.
    acceleration: dict[str, tuple[Vector, Vector]] = {base: base_acceleration}
    result = [ZERO] * len(speeds)
    for frame in frames:
        name = frame.name
        carried = _transform_motion(frame.transform, acceleration[frame.parent])
        a_prime = _pair(build.vector(_six((_add(carried[0], bias_acceleration[name][0]),
                                           _add(carried[1], bias_acceleration[name][1])))))
        if frame.subspace is None:
            acceleration[name] = a_prime
            continue
        u_column = column[name]
        qdd = build.define((remainder[name] - _dot(u_column[0], a_prime[0]) - _dot(u_column[1], a_prime[1]))
                           * inverse_pivot[name])
        result[frame.coordinate] = qdd
        s = frame.subspace
        acceleration[name] = _pair(build.vector(_six((_add(a_prime[0], _scale(qdd, s[0])),
                                                      _add(a_prime[1], _scale(qdd, s[1]))))))
    return ArticulatedProgram(_prune(build.assignments, result), sympy.ImmutableMatrix(len(result), 1, result))


# -- the derivations' trees ------------------------------------------------------------------


def planar_program(derivation, joints, bodies, loads, gravity: sympy.Expr,
                   generalized_forces: tuple[sympy.Expr, ...]) -> ArticulatedProgram:
    """The program of a planar derivation (:class:`nmsgen.symbolic.planar.PlanarDerivation`): z
    hinges at the ``joints``' locations (:class:`nmsgen.symbolic.recursive.SegmentJoint`), its
    bodies and point loads (:mod:`nmsgen.symbolic.kane`).

    The frames sit at the joints with world-aligned axes (Featherstone's algorithm holds in any
    coordinates): a parent → child transform is the translation by the joint's location rotated
    by the parent's absolute angle, gravity and point forces need no rotation, and a segment's
    inertia differs from its own-frame one only in the rotated first moment. Only the in-plane
    half of each spatial quantity (ω_z, v_x, v_y) is formed."""
    build = _Builder("a")
    tree = derivation.tree
    trig: dict[str, tuple[sympy.Expr, sympy.Expr]] = {}

    def rotated(segment: str, x: sympy.Expr, y: sympy.Expr) -> Vector:
        if segment not in trig:
            angle = tree.absolute_angle[segment]
            trig[segment] = (build.define(sympy.cos(angle)), build.define(sympy.sin(angle)))
        c, s = trig[segment]
        return (build.define(x * c - y * s), build.define(x * s + y * c), ZERO)

    mass = {j.segment: ZERO for j in joints}
    moment = {j.segment: [ZERO, ZERO] for j in joints}
    rotational = {j.segment: ZERO for j in joints}
    for body in bodies:
        arm = body.com.vectors[-1]
        mass[body.segment] += body.mass
        moment[body.segment][0] += body.mass * arm.x
        moment[body.segment][1] += body.mass * arm.y
        rotational[body.segment] += body.inertia + body.mass * (arm.x**2 + arm.y**2)
    external = {j.segment: (ZERO_VECTOR, ZERO_VECTOR) for j in joints}
    for load in loads:
        arm = load.point.vectors[-1]
        if arm.segment not in external:
            continue  # a force on the fixed base does no work
        force = (load.fx, load.fy, ZERO)
        n, f = external[arm.segment]
        external[arm.segment] = (_add(n, _cross(rotated(arm.segment, arm.x, arm.y), force)), _add(f, force))
    frames = []
    for joint in joints:
        segment = joint.segment
        m = build.define(mass[segment])
        h = rotated(segment, build.define(moment[segment][0]), build.define(moment[segment][1]))
        # [[A, B], [Bᵀ, C]] at the joint, world axes, in-plane entries only: A_zz, B = [h]×'s z row, C = m 1.
        angular = ((ZERO, ZERO, ZERO), (ZERO, ZERO, ZERO), (ZERO, ZERO, build.define(rotational[segment])))
        coupling = ((ZERO, ZERO, ZERO), (ZERO, ZERO, ZERO), (-h[1], h[0], ZERO))
        linear = ((m, ZERO, ZERO), (ZERO, m, ZERO), (ZERO, ZERO, ZERO))
        location = rotated(joint.parent, joint.location.x, joint.location.y)
        frames.append(_Frame(segment, joint.parent, joint.coordinate, Transform(None, location),
                             (UNIT_AXES["z"], ZERO_VECTOR), SpatialInertia(angular, coupling, linear),
                             external[segment]))
    upward = (ZERO_VECTOR, (ZERO, gravity, ZERO))
    return _passes(build, tuple(frames), derivation.spec.base.name, upward, generalized_forces, derivation.speeds)


def spatial_tree(derivation, force_inputs: tuple[sympy.Expr, ...]):
    """The tree of a spatial derivation (:class:`nmsgen.symbolic.spatial.SpatialDerivation`) as
    ``(joints, bodies, loads, base, base_rotation)``: each joint's body-fixed sequence of rotations
    as one-coordinate joints through massless intermediate frames, its segments, point masses and
    point forces (inputs ``force_inputs``, three per force, world frame) in the segments' frames
    (its parameters, already in its table)."""
    spec = derivation.spec
    joints: list[Joint] = []
    index = 0
    for joint in spec.joints:
        parent_frame = derivation.frames[joint.parent]
        location = derivation.vector(joint.location, joint.parent, joint.name, "location", parent_frame)
        parent = joint.parent
        for k, coordinate in enumerate(joint.coordinates):
            last = k == len(joint.coordinates) - 1
            frame = joint.child if last else f"{joint.name}:{k}"
            offset = tuple(location.to_matrix(parent_frame)) if k == 0 else ZERO_VECTOR
            joints.append(Joint(frame, parent, index, "rotation", UNIT_AXES[coordinate.axis], offset))
            parent, index = frame, index + 1
    return (tuple(joints),) + _spatial_bodies_loads_base(derivation, force_inputs)


def _spatial_bodies_loads_base(derivation, force_inputs: tuple[sympy.Expr, ...]):
    """A spatial derivation's bodies, point loads, base name and base rotation (:func:`spatial_tree`)."""
    spec = derivation.spec

    def in_frame(vector, segment: str) -> Vector:
        return tuple(sympy.sympify(vector.to_matrix(derivation.frames[segment])))

    bodies: list[RigidBody] = []
    for joint in spec.joints:
        segment = spec.segment(joint.child)
        if segment.massless:
            continue  # no body: its joint carries the massive segments below it
        frame = derivation.frames[segment.name]
        mass = derivation.parameter(segment.name, "mass", "m", segment.mass)
        com = (derivation.length(segment.name) / 2 * frame.x if segment.com is None
               else derivation.vector(segment.com, segment.name, segment.name, "com", frame))
        bodies.append(RigidBody(segment.name, mass, in_frame(com, segment.name),
                                derivation.inertia_matrix(segment, mass)))
    no_inertia = ((ZERO,) * 3,) * 3
    for particle in spec.point_masses:
        if spec.segment(particle.segment).fixed:
            continue
        frame = derivation.frames[particle.segment]
        mass = derivation.parameter(particle.name, "mass", "m", particle.mass)
        position = derivation.vector(particle.position, particle.segment, particle.name, "position", frame)
        bodies.append(RigidBody(particle.segment, mass, in_frame(position, particle.segment), no_inertia))
    points = {p.name: p for p in spec.points}
    loads = []
    for force, start in zip(spec.forces, range(0, len(force_inputs), 3)):
        point = points[force.point]
        frame = derivation.frames[point.segment]
        position = derivation.vector(point.position, point.segment, point.name, "position", frame)
        loads.append(PointForce(point.segment, in_frame(position, point.segment), tuple(force_inputs[start:start + 3])))
    base = spec.base
    angle = exact_angle(base.angle)
    rotation = coordinate_rotation(UNIT_AXES["z"], sympy.cos(angle), sympy.sin(angle))
    return tuple(bodies), tuple(loads), base.name, rotation


def spatial_program(derivation, gravity: sympy.Expr, generalized_forces: tuple[sympy.Expr, ...],
                    force_inputs: tuple[sympy.Expr, ...]) -> ArticulatedProgram:
    """The articulated-body program of a spatial derivation (its tree: :func:`spatial_tree`)."""
    return program(*spatial_tree(derivation, force_inputs), gravity, generalized_forces, derivation.coordinates,
                   derivation.speeds)


def spatial_recursive_programs(derivation, gravity: sympy.Expr, generalized_forces: tuple[sympy.Expr, ...],
                               force_inputs: tuple[sympy.Expr, ...]):
    """M and f of a spatial derivation (:func:`recursive_program`), and the programs of its
    gravity force G(q) (zero speeds, no loads or joint forces) and velocity products C(q, u) (no
    gravity), whose ``forcing`` is ``−bias``."""
    tree = spatial_tree(derivation, force_inputs)
    joints, bodies, _, base, rotation = tree
    n = len(derivation.coordinates)
    zeros = (ZERO,) * n
    full = recursive_program(*tree, gravity, generalized_forces, derivation.coordinates, derivation.speeds)
    still = recursive_program(joints, bodies, (), base, rotation, gravity, zeros, derivation.coordinates, zeros, "g")
    moving = recursive_program(joints, bodies, (), base, rotation, ZERO, zeros, derivation.coordinates,
                               derivation.speeds, "c")
    return full, still, moving


# -- trees with transform joints ---------------------------------------------------------------


def _body_fixed_xyz(angles: tuple[float, float, float]) -> Matrix3 | None:
    """E (frame → turned frame) of body-fixed X-Y-Z ``angles`` (rad; OpenSim's frame orientation),
    None when all are zero."""
    if tuple(angles) == (0.0, 0.0, 0.0):
        return None
    rotation = None
    for axis, angle in zip("xyz", angles):
        exact_value = exact_angle(angle)
        step = coordinate_rotation(UNIT_AXES[axis], sympy.cos(exact_value), sympy.sin(exact_value))
        rotation = step if rotation is None else _product(step, rotation)
    return rotation


def transform_joints(spec, coordinates: tuple[sympy.Symbol, ...], place) -> tuple[TransformJoint, ...]:
    """Every joint of ``spec`` as a :class:`TransformJoint` in the degrees of freedom
    ``coordinates`` (locked coordinates are constants, coupled ones their couplers' functions:
    :func:`nmsgen.symbolic.coordinates.coordinate_values`); ``place(position, segment, owner,
    quantity)`` gives a spec position as a 3-vector (m) in the segment's frame, its numbers the
    derivation's parameters."""
    values = coordinate_values(spec, coordinates)
    joints = []
    for joint in spec.joints:
        motions = []
        for transform in transforms_of(joint):
            amount = sympy.sympify(transform_amount(transform, values))
            driven = [k for k, q in enumerate(coordinates) if amount.has(q)]
            motions.append(JointMotion(transform.kind, tuple(exact(a) for a in transform.axis), amount,
                                       driven[0] if driven else None))
        child_location = (ZERO_VECTOR if joint.child_location is None
                          else place(joint.child_location, joint.child, joint.name, "child_location"))
        joints.append(TransformJoint(joint.name, joint.parent, joint.child,
                                     place(joint.location, joint.parent, joint.name, "location"),
                                     _body_fixed_xyz(joint.orientation), tuple(motions), child_location,
                                     _body_fixed_xyz(joint.child_orientation)))
    return tuple(joints)


def single_joint_coordinates(joints: tuple[TransformJoint, ...]) -> bool:
    """Whether every coordinate drives one joint only: the articulated-body algorithm needs it (a
    coupler across joints makes one coordinate move two places of the tree; such trees take
    ``M⁻¹ f`` from :func:`recursive_program`, which sums the joints' contributions)."""
    owners: dict[int, str] = {}
    for joint in joints:
        for motion in joint.motions:
            if motion.coordinate is not None and owners.setdefault(motion.coordinate, joint.name) != joint.name:
                return False
    return True


@dataclass(frozen=True)
class TransformPrograms:
    """The programs of a tree with transform joints: M and f (``evaluation``), the gravity force
    G(q) and velocity products C(q, u) (their ``forcing`` is ``−bias``), and the articulated-body
    program (None when a coordinate drives several joints: :func:`single_joint_coordinates`)."""

    evaluation: EvaluationProgram
    gravity: EvaluationProgram
    velocity_products: EvaluationProgram
    articulated: ArticulatedProgram | None


def transform_programs(joints: tuple[TransformJoint, ...], bodies: tuple[RigidBody, ...],
                       loads: tuple[PointForce, ...], base: str, base_rotation: Matrix3, gravity: sympy.Expr,
                       generalized_forces: tuple[sympy.Expr, ...], coordinates: tuple[sympy.Symbol, ...],
                       speeds: tuple[sympy.Symbol, ...]) -> TransformPrograms:
    """The recursive programs of a tree of transform joints (arguments as for :func:`program`)."""
    zeros = (ZERO,) * len(coordinates)
    tree = (joints, bodies, loads, base, base_rotation)
    return TransformPrograms(
        recursive_program(*tree, gravity, generalized_forces, coordinates, speeds),
        recursive_program(joints, bodies, (), base, base_rotation, gravity, zeros, coordinates, zeros, "g"),
        recursive_program(joints, bodies, (), base, base_rotation, ZERO, zeros, coordinates, speeds, "c"),
        program(*tree, gravity, generalized_forces, coordinates, speeds) if single_joint_coordinates(joints)
        else None)


def spatial_transform_programs(derivation, gravity: sympy.Expr, generalized_forces: tuple[sympy.Expr, ...],
                               force_inputs: tuple[sympy.Expr, ...]) -> TransformPrograms:
    """The programs of a spatial derivation whose joints are not all plain rotations."""

    def place(position, segment: str, owner: str, quantity: str) -> Vector:
        frame = derivation.frames[segment]
        return tuple(sympy.sympify(derivation.vector(position, segment, owner, quantity, frame).to_matrix(frame)))

    joints = transform_joints(derivation.spec, derivation.coordinates, place)
    return transform_programs(joints, *_spatial_bodies_loads_base(derivation, force_inputs), gravity,
                              generalized_forces, derivation.coordinates, derivation.speeds)


def planar_transform_programs(derivation, gravity: sympy.Expr, generalized_forces: tuple[sympy.Expr, ...],
                              force_inputs: tuple[sympy.Expr, ...]) -> TransformPrograms:
    """The programs of an in-plane derivation with transform joints
    (:class:`nmsgen.symbolic.planar_transforms.PlanarTransformDerivation`): the same tree in 3-D
    with z rotations and in-plane translations, a segment's inertia its Izz (the others do not act
    in plane motion), point forces ``(fx, fy, 0)`` (inputs ``force_inputs``, two per force)."""
    spec = derivation.spec

    def place(position, segment: str, owner: str, quantity: str) -> Vector:
        x, y = derivation.vector(position, segment, owner, quantity)
        return (x, y, ZERO)

    joints = transform_joints(spec, derivation.coordinates, place)
    bodies = []
    for joint in spec.joints:
        segment = spec.segment(joint.child)
        if segment.massless:
            continue  # no body: its joint carries the massive segments below it
        name = segment.name
        mass = derivation.parameter(name, "mass", "m", segment.mass)
        com = ((derivation.length(name) / 2, ZERO, ZERO) if segment.com is None
               else place(segment.com, name, name, "com"))
        inertia = ((ZERO, ZERO, ZERO), (ZERO, ZERO, ZERO), (ZERO, ZERO, derivation.inertia(name, mass)))
        bodies.append(RigidBody(name, mass, com, inertia))
    for particle in spec.point_masses:
        if spec.segment(particle.segment).fixed:
            continue
        mass = derivation.parameter(particle.name, "mass", "m", particle.mass)
        bodies.append(RigidBody(particle.segment, mass,
                                place(particle.position, particle.segment, particle.name, "position"),
                                ((ZERO,) * 3,) * 3))
    points = {p.name: p for p in spec.points}
    loads = []
    for force, start in zip(spec.forces, range(0, len(force_inputs), 2)):
        point = points[force.point]
        loads.append(PointForce(point.segment, place(point.position, point.segment, point.name, "position"),
                                (force_inputs[start], force_inputs[start + 1], ZERO)))
    angle = exact_angle(spec.base.angle)
    rotation = coordinate_rotation(UNIT_AXES["z"], sympy.cos(angle), sympy.sin(angle))
    return transform_programs(joints, tuple(bodies), tuple(loads), spec.base.name, rotation, gravity,
                              generalized_forces, derivation.coordinates, derivation.speeds)
