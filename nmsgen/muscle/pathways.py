"""Musculotendon pathways: the path length L(q) of a muscle, its rate and its moment arms.

A pathway gives the path length L (m) between origin and insertion, its rate L̇ (m/s) and the
moment arms r = −∂L/∂q (m; the tension F pulls the joint angles towards r's sign: generalized
force r F), plus any states and inputs it adds. Registered kinds (:data:`PATHWAYS`, chosen by the
spec's geometry, :attr:`nmsgen.spec.Muscle.geometry`):

* ``constant`` — ``L = L_ref − Σ r_j (q_j − q_j0)`` with constant moment arms r_j;
* ``polynomial`` — ``r_j(q) = Σ_k c_k q^k``, so ``L = L_ref − Σ_k c_k (q^{k+1} − q0^{k+1})/(k+1)``;
* ``path`` — straight segments through via points fixed in segments;
* ``prescribed`` — an ergometer: L is a state, its rate L̇ an input; no moment arms.

``L_ref`` is the path length at the initial posture (a parameter). Adding a kind (wrapping
surfaces, say) is one function here and one entry in :data:`PATHWAYS`.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping, Protocol

import sympy

from ..spec import Muscle


class PathContext(Protocol):
    """What the symbolic stage provides to build a pathway (part of :class:`nmsgen.muscle.model.Context`)."""

    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]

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
    and the model ``inputs`` it reads."""

    length: sympy.Expr
    rate: sympy.Expr
    moment_arms: tuple[sympy.Expr, ...]
    states: tuple[sympy.Symbol, ...] = ()
    rates: tuple[sympy.Expr, ...] = ()
    initial: tuple[float, ...] = ()
    inputs: tuple[sympy.Symbol, ...] = ()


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


def via_points(muscle: Muscle, context: PathContext, initial_path_length: InitialPathLength) -> Pathway:
    """Straight segments through via points (positions in their segments' frames, m)."""
    name = muscle.name
    points = [context.via_point_position(
        v.segment, context.parameter(name, f"point_{k}_x", f"x_{k}", v.x),
        context.parameter(name, f"point_{k}_y", f"y_{k}", v.y),
        context.parameter(name, f"point_{k}_z", f"z_{k}", v.z) if v.z else sympy.S.Zero)
        for k, v in enumerate(muscle.path)]
    length = sympy.Add(*(sympy.sqrt(sum((bi - ai) ** 2 for ai, bi in zip(a, b))) for a, b in zip(points, points[1:])))
    initial_path_length(context.at_initial_state(length))
    return _from_length(length, context)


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
