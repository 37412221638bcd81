"""Musculotendon pathways: the path length L(q) of a muscle, its rate and its moment arms.

A pathway gives the path length L (m) between origin and insertion, its rate L̇ (m/s) and the
moment arms r = −∂L/∂q (m; the tension F pulls the joint angles towards r's sign: generalized
force r F), plus any states and inputs it adds. Registered kinds (:data:`PATHWAYS`, chosen by the
spec's geometry, :attr:`nmsgen.spec.Muscle.geometry`):

* ``constant`` — ``L = L_ref − Σ r_j (q_j − q_j0)`` with constant moment arms r_j;
* ``polynomial`` — ``r_j(q) = Σ_k c_k q^k``, so ``L = L_ref − Σ_k c_k (q^{k+1} − q0^{k+1})/(k+1)``;
* ``path`` — straight segments through path points: fixed in segments, conditional (part of the
  path only while a coordinate is inside a range, switched smoothly: :func:`conditional_weight`)
  or moving (coordinates functions of a coordinate), over wrapping cylinders
  (:mod:`.wrapping`; its quantities named intermediates, :class:`Intermediate`);
* ``prescribed`` — an ergometer: L is a state, its rate L̇ an input; no moment arms.

``L_ref`` is the path length at the initial posture (a parameter). Adding a kind (wrapping
surfaces, say) is one function here and one entry in :data:`PATHWAYS`.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping, Protocol

import sympy

from ..parameters import upright
from ..spec import Muscle
from ..spec.records import ConditionalPathPoint, MovingPathPoint, PathPoint, WrapCylinder
from .wrapping import rotation_xyz, wrapped_segment


class PathContext(Protocol):
    """What the symbolic stage provides to build a pathway (part of :class:`nmsgen.muscle.model.Context`)."""

    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]
    joint_names: tuple[str, ...]

    def parameter(self, owner: str, quantity: str, letter: str, default: float) -> sympy.Symbol: ...
    def symbol(self, name: str, letter: str, owner: str, extra: str = "") -> sympy.Symbol: ...
    def via_point_position(self, segment: str, x: sympy.Expr, y: sympy.Expr, z: sympy.Expr) -> sympy.Matrix: ...
    def joint_index(self, joint: str) -> int: ...
    def initial_angle(self, joint: str) -> float: ...
    def at_initial_state(self, expression: sympy.Expr) -> float: ...


@dataclass(frozen=True)
class Pathway:
    """Path length ``length`` (m), its rate ``rate`` (m/s), ``moment_arms`` (m, one per
    coordinate, r = −∂L/∂q), the ``states`` it adds with their ``rates`` and ``initial`` values,
    the model ``inputs`` it reads, and the named ``intermediates`` its expressions use (in
    evaluation order: :class:`Intermediate`)."""

    length: sympy.Expr
    rate: sympy.Expr
    moment_arms: tuple[sympy.Expr, ...]
    states: tuple[sympy.Symbol, ...] = ()
    rates: tuple[sympy.Expr, ...] = ()
    initial: tuple[float, ...] = ()
    inputs: tuple[sympy.Symbol, ...] = ()
    intermediates: tuple["Intermediate", ...] = ()


#: ``initial_path_length(geometric)``: the muscle model's path length (m) at the initial posture,
#: given the pathway's own length there (``None`` when the pathway has none of its own).
InitialPathLength = Callable[[float | None], float]
PathwayBuilder = Callable[[Muscle, PathContext, InitialPathLength], Pathway]


def _from_length(length: sympy.Expr, context: PathContext) -> Pathway:
    """A pathway whose length is a function of the coordinates: rate and moment arms by differentiation."""
    gradient = [sympy.diff(length, q) for q in context.coordinates]
    rate = sympy.Add(*(g * u for g, u in zip(gradient, context.speeds)))
    return Pathway(length, rate, tuple(-g for g in gradient))


def constant(muscle: Muscle, context: PathContext, initial_path_length: InitialPathLength) -> Pathway:
    """Constant moment arms (m) per crossed joint."""
    name = muscle.name
    length = context.parameter(name, "path_length", "L", initial_path_length(muscle.path_length))
    for joint, arm in muscle.moment_arms:
        index = context.joint_index(joint)
        r = context.parameter(f"{name}.{joint}", "moment_arm", "r", arm)
        length -= r * (context.coordinates[index] - context.initial_angle(joint))
    return _from_length(length, context)


def polynomial(muscle: Muscle, context: PathContext, initial_path_length: InitialPathLength) -> Pathway:
    """Moment arms polynomial in the joint angle (coefficients in m/rad^k)."""
    name = muscle.name
    length = context.parameter(name, "path_length", "L", initial_path_length(muscle.path_length))
    for joint, coefficients in muscle.polynomials:
        index = context.joint_index(joint)
        q, q0 = context.coordinates[index], context.initial_angle(joint)
        for k, c in enumerate(coefficients):
            ck = context.parameter(f"{name}.{joint}", f"c{k}", f"c_{k}", c)
            length -= ck * (q ** (k + 1) - sympy.Float(q0) ** (k + 1)) / (k + 1)
    return _from_length(length, context)


#: Width (rad, or m for a translational coordinate) of the smooth switch of a conditional path
#: point at each end of its range (at most half the range).
CONDITIONAL_TRANSITION = 0.01


def _smooth_step(t: sympy.Expr) -> sympy.Expr:
    """0 for t ≤ 0, 1 for t ≥ 1, the quintic 10t³ − 15t⁴ + 6t⁵ between (C², flat at both ends)."""
    return sympy.Piecewise((sympy.S.Zero, t <= 0), (sympy.S.One, t >= 1), (t ** 3 * (10 - 15 * t + 6 * t ** 2), True))


def conditional_weight(q: sympy.Expr, low: float, high: float) -> sympy.Expr:
    """How much a conditional path point active for ``low`` ≤ q ≤ ``high`` is part of the path:
    1 inside the range farther than δ/2 from its ends, 0 outside farther than δ/2, a C² quintic
    step across each end (δ = :data:`CONDITIONAL_TRANSITION`, at most half the range)."""
    width = sympy.Float(min(CONDITIONAL_TRANSITION, (high - low) / 2))
    return (_smooth_step((q - sympy.Float(low)) / width + sympy.Rational(1, 2))
            * _smooth_step((sympy.Float(high) - q) / width + sympy.Rational(1, 2)))


def _world(context: PathContext, segment: str, x: sympy.Expr, y: sympy.Expr, z: sympy.Expr) -> sympy.Matrix:
    """A segment-fixed point's world position as a 3-vector (planar models: z = 0)."""
    point = context.via_point_position(segment, x, y, z)
    return point if point.shape[0] == 3 else sympy.Matrix([point[0], point[1], sympy.S.Zero])


def _point(context: PathContext, name: str, k: int, point: PathPoint) -> sympy.Matrix:
    """The world position (m) of path point ``k``: fixed coordinates are parameters, a moving
    point's are its functions of its coordinate."""
    if isinstance(point, MovingPathPoint):
        # Imported here: nmsgen.symbolic's __init__ loads the derivations, which load the muscle models.
        from ..symbolic.functions import function_expression

        q = context.coordinates[context.joint_index(point.coordinate)]
        return _world(context, point.segment, *(function_expression(f, q) for f in (point.x, point.y, point.z)))
    return _world(context, point.segment, context.parameter(name, f"point_{k}_x", f"x_{k}", point.x),
                  context.parameter(name, f"point_{k}_y", f"y_{k}", point.y),
                  context.parameter(name, f"point_{k}_z", f"z_{k}", point.z) if point.z else sympy.S.Zero)


def _cylinder_frame(context: PathContext, wrap: WrapCylinder) -> tuple[sympy.Matrix, sympy.Matrix]:
    """The cylinder's centre (world, m) and its axes (columns: x, y, z in the world)."""
    rotation = rotation_xyz(wrap.orientation)
    location = [sympy.Float(c) if c else sympy.S.Zero for c in wrap.location]
    centre = _world(context, wrap.segment, *location)
    axes = []
    for column in range(3):
        tip = _world(context, wrap.segment, *(c + rotation[i, column] for i, c in enumerate(location)))
        axes.append(tip - centre)
    if all(a == 0 for a in axes[2][:2]) and axes[2][2] == 0:      # a planar model: the axis is the z axis
        axes[2] = sympy.Matrix([0, 0, 1])
    return centre, sympy.Matrix.hstack(*axes)


@dataclass(frozen=True)
class Intermediate:
    """A named intermediate of a pathway: ``symbol`` = ``expression`` (in the coordinates, the
    parameters and earlier intermediates), and its value ``initial`` at the initial state."""

    symbol: sympy.Symbol
    expression: sympy.Expr
    initial: float


class _Intermediates:
    """Collects a muscle's intermediates in evaluation order (each evaluated at the initial state)."""

    def __init__(self, context: PathContext, owner: str) -> None:
        self.context, self.owner = context, owner
        self.recorded: list[Intermediate] = []
        self.values: dict[sympy.Symbol, sympy.Expr] = {u: sympy.S.Zero for u in context.speeds}   # at rest

    def define(self, name: str, letter: str, extra: str, expression: sympy.Expr) -> sympy.Symbol:
        symbol = self.context.symbol(f"{self.owner}.{name}", letter, self.owner, extra)
        value = self.context.at_initial_state(sympy.sympify(expression).xreplace(self.values))
        self.recorded.append(Intermediate(symbol, expression, value))
        self.values[symbol] = sympy.Float(value)
        return symbol

    def initial(self, expression: sympy.Expr) -> float:
        return self.context.at_initial_state(sympy.sympify(expression).xreplace(self.values))


def _straight(a: sympy.Matrix, b: sympy.Matrix, context: PathContext) -> tuple[sympy.Expr, list[sympy.Expr]]:
    """The length of the straight segment from ``a`` to ``b`` (world, m) and its gradient with
    respect to the coordinates."""
    length = sympy.sqrt(sum((bi - ai) ** 2 for ai, bi in zip(a, b)))
    return length, [sympy.diff(length, q) for q in context.coordinates]


def _wrapped(a: sympy.Matrix, b: sympy.Matrix, wrap: tuple, tag: str, named: _Intermediates,
             context: PathContext) -> tuple[sympy.Expr, list[sympy.Expr]]:
    """The length of the segment from ``a`` to ``b`` (world, m) over ``wrap`` (its record, centre
    and axes) and its gradient with respect to the coordinates: the end points in the cylinder's
    frame and the wrap's quantities are named intermediates (``<muscle>.<tag>.<quantity>``), and
    the gradient is the chain rule through the end points' coordinates."""
    cylinder, centre, axes = wrap
    local = list(axes.T * (a - centre)) + list(axes.T * (b - centre))
    extra = upright(tag)
    ends = [named.define(f"{tag}.{end}_{axis}", f"{axis}_{end.upper()}", extra, e)
            for (end, axis), e in zip([(e, a) for e in "pq" for a in "xyz"], local)]

    def define(quantity: str, letter: str, expression: sympy.Expr) -> sympy.Symbol:
        return named.define(f"{tag}.{quantity}", letter, extra, expression)

    length, gradient = wrapped_segment(ends[:3], ends[3:], sympy.Float(cylinder.radius), sympy.Float(cylinder.length),
                                       cylinder.quadrant, define)
    chain = [sympy.Add(*(g * sympy.diff(e, q) for g, e in zip(gradient, local))) for q in context.coordinates]
    return length, chain


def via_points(muscle: Muscle, context: PathContext, initial_path_length: InitialPathLength) -> Pathway:
    """Straight segments through path points (positions in their segments' frames, m), over the
    muscle's wrapping cylinders where they apply.

    A conditional point k has a weight w_k(q) (:func:`conditional_weight`; others 1), and
    L = Σ_{a<b} w_a w_b Π_{a<c<b} (1 − w_c) ℓ(a, b), ℓ the length from point a to point b: with
    weights 0 or 1 exactly the segments between consecutive active points, as OpenSim.

    With a wrap cylinder (or a conditional point, or a spline) the path's length, rate and moment
    arms are named intermediates (``<muscle>.path.length``, ``.lengthening_speed``,
    ``.moment_arm.<coordinate>``) defined, with the wrap's own (:func:`~.wrapping.wrapped_segment`),
    in :attr:`Pathway.intermediates`: the muscle model is built on those symbols, and code
    generation assigns them in order."""
    name = muscle.name
    points = [_point(context, name, k, v) for k, v in enumerate(muscle.path)]
    weights = [conditional_weight(context.coordinates[context.joint_index(v.coordinate)], *v.range)
               if isinstance(v, ConditionalPathPoint) else sympy.S.One for v in muscle.path]
    wraps = [(w, *_cylinder_frame(context, w)) for w in muscle.wraps]
    named = _Intermediates(context, name)
    length = sympy.S.Zero
    gradient = [sympy.S.Zero for _ in context.coordinates]
    for a in range(len(points)):
        for b in range(a + 1, len(points)):
            weight = weights[a] * weights[b] * sympy.Mul(*(1 - weights[c] for c in range(a + 1, b)))
            wrap = next((w for w in wraps if w[0].between[0] <= a and b <= w[0].between[1]), None)
            if wrap is None:
                segment, slope = _straight(points[a], points[b], context)
            else:
                segment, slope = _wrapped(points[a], points[b], wrap, f"wrap_{a}_{b}", named, context)
            length += weight * segment
            gradient = [g + weight * s + sympy.diff(weight, q) * segment
                        for g, s, q in zip(gradient, slope, context.coordinates)]
            if weights[b] == 1:
                break
    initial_path_length(named.initial(length))
    rate = sympy.Add(*(g * u for g, u in zip(gradient, context.speeds)))
    arms = tuple(-g for g in gradient)
    if not wraps and not length.has(sympy.Piecewise):
        return Pathway(length, rate, arms)
    length = named.define("path.length", "L", "", length)
    rate = named.define("path.lengthening_speed", r"\dot{L}", "", rate)
    arms = tuple(named.define(f"path.moment_arm.{c}", "r", upright(c), arm) if arm != 0 else arm
                 for c, arm in zip(context.joint_names, arms))
    return Pathway(length, rate, arms, intermediates=tuple(named.recorded))


def prescribed(muscle: Muscle, context: PathContext, initial_path_length: InitialPathLength) -> Pathway:
    """An ergometer: the path length is a state, the path velocity an input (m/s)."""
    name = muscle.name
    start = initial_path_length(muscle.path_length)
    length = context.symbol(f"{name}.path_length", "L", name)
    rate = context.symbol(f"{name}.path_velocity", r"\dot{L}", name)
    return Pathway(length, rate, tuple(sympy.S.Zero for _ in context.coordinates),
                   states=(length,), rates=(rate,), initial=(start,), inputs=(rate,))


#: Pathway kinds by the spec's geometry name.
PATHWAYS: Mapping[str, PathwayBuilder] = MappingProxyType({
    "constant": constant,
    "polynomial": polynomial,
    "path": via_points,
    "prescribed": prescribed,
})


def build_pathway(muscle: Muscle, context: PathContext, initial_path_length: InitialPathLength) -> Pathway:
    """The pathway of ``muscle`` (by its geometry); see :data:`InitialPathLength`."""
    return PATHWAYS[muscle.geometry](muscle, context, initial_path_length)
