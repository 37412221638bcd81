"""The muscle-model seam: what a musculotendon model provides, its output schema, the registry.

A muscle model (:class:`MuscleModel`) builds, for one spec muscle in a :class:`Context`, a
:class:`MuscleDynamics`: its pathway (:mod:`.pathways`), fascicle (contractile) force, tendon
force, the static force used for the tendon equilibrium, fascicle kinematics, the states, rates
and inputs it adds, and its own named outputs (each declared with unit and meaning). Its
parameters are made through ``context.parameter(owner, quantity, letter, default)``, which
records the default and the LaTeX letter. :func:`nmsgen.muscle.assembly.build` adds what every
model shares (path, force on the skeleton, moment arms, torques) under the names of
:class:`OutputSchema`.

A spec chooses the model per muscle (``model = "brown_scott_loeb"``, the default). Adding a
model is one module defining it and one call of :func:`nmsgen.muscle.registry.register`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping, Protocol, Sequence

import sympy

from ..errors import NmsgenError
from ..spec_muscles import Muscle
from .pathways import Pathway

# -- the names every muscle's outputs share ----------------------------------------------------

FASCICLE_FORCE = "contractile_force"
TENDON_FORCE = "tendon_force"
PATH_LENGTH = "path_length"
PATH_VELOCITY = "path_velocity"
FASCICLE_LENGTH = "fascicle_length"
FASCICLE_VELOCITY = "fascicle_velocity"
FORCE = "force"
_MOMENT_ARM = "moment_arm"
_TORQUE = "torque"


@dataclass(frozen=True)
class Output:
    """One named muscle output: its ``name`` (the key of ``CompiledModel.muscle``), ``unit`` (SI;
    "" if dimensionless) and ``meaning``."""

    name: str
    unit: str
    meaning: str


def moment_arm_output(coordinate: str) -> Output:
    return Output(f"{_MOMENT_ARM}.{coordinate}", "m", f"moment arm about {coordinate} (r = −∂L/∂q)")


def torque_output(coordinate: str) -> Output:
    return Output(f"{_TORQUE}.{coordinate}", "N m", f"generalized force r F at {coordinate}")


SHARED_OUTPUTS = {
    FASCICLE_FORCE: Output(FASCICLE_FORCE, "N", "fascicle (contractile element) force"),
    TENDON_FORCE: Output(TENDON_FORCE, "N", "tendon force (compliant tendon only)"),
    PATH_LENGTH: Output(PATH_LENGTH, "m", "path length L, origin to insertion"),
    PATH_VELOCITY: Output(PATH_VELOCITY, "m/s", "path velocity dL/dt"),
    FASCICLE_LENGTH: Output(FASCICLE_LENGTH, "m", "fascicle length"),
    FASCICLE_VELOCITY: Output(FASCICLE_VELOCITY, "m/s", "fascicle velocity (shortening negative)"),
    FORCE: Output(FORCE, "N", "tension on the skeleton (the tendon's)"),
}


@dataclass(frozen=True)
class OutputSchema:
    """The outputs of one muscle, in order, and the roles of the shared ones.

    ``moment_arms`` and ``torques`` map each crossed coordinate to its output's name;
    ``components`` are the model's own outputs (force components, activation, ...) by name;
    ``tendon_force`` is ``None`` without a compliant tendon (then ``force`` is the fascicle's).
    """

    outputs: tuple[Output, ...]
    moment_arms: Mapping[str, str]
    torques: Mapping[str, str]
    components: tuple[str, ...]
    tendon_force: str | None
    fascicle_force: str = FASCICLE_FORCE
    force: str = FORCE
    path_length: str = PATH_LENGTH
    path_velocity: str = PATH_VELOCITY
    fascicle_length: str = FASCICLE_LENGTH
    fascicle_velocity: str = FASCICLE_VELOCITY

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.outputs)

    @classmethod
    def of(cls, model_outputs: Sequence[Output], compliant: bool, crossed: Sequence[str]) -> "OutputSchema":
        """The schema of a muscle with the model's own ``model_outputs``, crossing ``crossed``."""
        shared = [FASCICLE_FORCE] + ([TENDON_FORCE] if compliant else []) + [
            PATH_LENGTH, PATH_VELOCITY, FASCICLE_LENGTH, FASCICLE_VELOCITY, FORCE]
        outputs = list(model_outputs) + [SHARED_OUTPUTS[k] for k in shared]
        for coordinate in crossed:
            outputs += [moment_arm_output(coordinate), torque_output(coordinate)]
        return cls(tuple(outputs),
                   MappingProxyType({c: moment_arm_output(c).name for c in crossed}),
                   MappingProxyType({c: torque_output(c).name for c in crossed}),
                   tuple(o.name for o in model_outputs), TENDON_FORCE if compliant else None)

    @classmethod
    def from_names(cls, names: Sequence[str], coordinates: Sequence[str]) -> "OutputSchema":
        """The schema of a compiled muscle from its output names (``CompiledModel.muscles``):
        the shared roles and the crossed coordinates are recognised by their declared names; the
        other outputs are the model's own (units unknown there: "")."""
        crossed = [c for c in coordinates if moment_arm_output(c).name in names]
        shared = set(SHARED_OUTPUTS) | {moment_arm_output(c).name for c in crossed} | {
            torque_output(c).name for c in crossed}
        own = [Output(n, "", "") for n in names if n not in shared]
        schema = cls.of(own, TENDON_FORCE in names, crossed)
        return cls(tuple(next(o for o in schema.outputs if o.name == n) for n in names), schema.moment_arms,
                   schema.torques, schema.components, schema.tendon_force)


# -- what a model provides ---------------------------------------------------------------------

class Context(Protocol):
    """What the symbolic stage provides to build a muscle."""

    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]
    joint_names: tuple[str, ...]

    def parameter(self, owner: str, quantity: str, letter: str, default: float) -> sympy.Symbol: ...
    def symbol(self, name: str, letter: str, owner: str, extra: str = "") -> sympy.Symbol: ...
    def via_point_position(self, segment: str, x: sympy.Expr, y: sympy.Expr, z: sympy.Expr) -> sympy.Matrix: ...
    def joint_index(self, joint: str) -> int: ...
    def initial_angle(self, joint: str) -> float: ...
    def at_initial_state(self, expression: sympy.Expr) -> float: ...


class InitialStateError(NmsgenError):
    """No consistent initial fascicle length exists for a muscle (the message names it)."""


@dataclass(frozen=True)
class ForceTerm:
    """One additive term of the fascicle force (N): the product of the muscle's parameters
    ``parameters`` (quantity names, e.g. ``max_isometric_force``) and of its outputs ``factors``.
    Used to attribute force changes to components (product rule)."""

    parameters: tuple[str, ...]
    factors: tuple[str, ...]


@dataclass(frozen=True)
class MuscleDynamics:
    """What a muscle model builds for one muscle (SI units: m, m/s, N).

    ``fascicle_force`` is the contractile element's force; ``tendon_force`` the tendon's (``None``
    with a rigid or no tendon, when the skeleton carries the fascicle force); ``static_force``
    the fascicle force at zero fascicle velocity, for the tendon equilibrium (compliant tendon
    only); ``fascicle_length_state`` the state solved for that equilibrium. ``states``,
    ``rates``, ``initial`` and ``inputs`` are those the model adds beyond the pathway's;
    ``outputs`` its own named outputs with their expressions.
    """

    pathway: Pathway
    fascicle_length: sympy.Expr
    fascicle_velocity: sympy.Expr
    fascicle_force: sympy.Expr
    tendon_force: sympy.Expr | None
    static_force: sympy.Expr | None
    fascicle_length_state: sympy.Symbol | None
    states: tuple[sympy.Symbol, ...]
    rates: tuple[sympy.Expr, ...]
    initial: tuple[float, ...]
    inputs: tuple[sympy.Symbol, ...]
    outputs: tuple[tuple[Output, sympy.Expr], ...] = field(default=())


class MuscleModel(Protocol):
    """A musculotendon model: builds a muscle's dynamics and declares how its fascicle force
    decomposes (``force_terms``, for attribution) and how its tendon stretches."""

    name: str

    def build(self, muscle: Muscle, context: Context) -> MuscleDynamics: ...

    def force_terms(self, muscle_outputs: Sequence[str]) -> tuple[ForceTerm, ...]:
        """The additive terms of the fascicle force, given the muscle's output names."""
        ...

    def tendon_length(self, force: float, parameters: Mapping[str, float]) -> float:
        """Tendon length (m) carrying ``force`` (N > 0), from the muscle's parameter values
        by quantity name (``tendon_length``, ...)."""
        ...
