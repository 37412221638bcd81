"""A musculotendon unit as SymPy expressions: the spec muscle's model (:mod:`.registry`) built in
the symbolic stage's context, with what every model shares.

Each muscle's model (:class:`~.model.MuscleModel`, e.g. :mod:`.brown_scott_loeb`) gives its
pathway, fascicle and tendon forces and states; here they become the force on the skeleton
(the tendon's if compliant, else the fascicle's), the moment arms r = −∂L/∂q (m) and torques
r F (N m), the tendon-equilibrium residual, and the outputs under the names of
:class:`~nmsgen.muscle.outputs.OutputSchema`.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy

from ..spec import Muscle
from .model import Context, InitialStateError
from .outputs import OutputSchema
from .pathways import Intermediate
from .registry import muscle_model

__all__ = ["Context", "InitialStateError", "MusculotendonModel", "build"]


@dataclass(frozen=True)
class MusculotendonModel:
    """One muscle's expressions. ``states``/``rates``/``initial`` are the ODE states it adds;
    ``inputs`` the model inputs it reads; ``outputs`` named expressions in the order and with the
    units of ``schema`` (SI units: lengths m, velocities m/s, forces N; force_length/
    force_velocity/activation dimensionless), including each crossed joint's moment arm (m) and
    torque (N m); ``equilibrium_residual`` (compliant tendon only) is the tendon force minus the
    static fascicle force (zero fascicle velocity, N); ``intermediates`` the named intermediates
    the expressions use (a wrapped path's: :class:`~.pathways.Intermediate`, in evaluation order)."""

    name: str
    force: sympy.Expr
    moment_arms: tuple[sympy.Expr, ...]
    states: tuple[sympy.Symbol, ...]
    rates: tuple[sympy.Expr, ...]
    initial: tuple[float, ...]
    inputs: tuple[sympy.Symbol, ...]
    outputs: dict[str, sympy.Expr]
    equilibrium_residual: sympy.Expr | None
    fascicle_length_state: sympy.Symbol | None
    schema: OutputSchema
    model: str
    intermediates: tuple[Intermediate, ...] = ()

    def initial_values(self) -> dict[sympy.Symbol, sympy.Float]:
        """The states' and the intermediates' values at the initial state."""
        values = {state: sympy.Float(value) for state, value in zip(self.states, self.initial)}
        values.update({i.symbol: sympy.Float(i.initial) for i in self.intermediates})
        return values


def build(muscle: Muscle, context: Context) -> MusculotendonModel:
    """The expressions of ``muscle`` in the model described by ``context``."""
    dynamics = muscle_model(muscle.model).build(muscle, context)
    pathway = dynamics.pathway
    compliant = dynamics.tendon_force is not None
    force = dynamics.tendon_force if compliant else dynamics.fascicle_force
    crossed = [(joint, arm) for joint, arm in zip(context.joint_names, pathway.moment_arms) if arm != 0]
    schema = OutputSchema.of([output for output, _ in dynamics.outputs], compliant, [joint for joint, _ in crossed])
    values = [value for _, value in dynamics.outputs] + [dynamics.fascicle_force]
    values += [dynamics.tendon_force] if compliant else []
    values += [pathway.length, pathway.rate, dynamics.fascicle_length, dynamics.fascicle_velocity, force]
    for _, arm in crossed:
        values += [arm, arm * force]
    residual = dynamics.tendon_force - dynamics.static_force if compliant else None
    return MusculotendonModel(
        muscle.name, force, pathway.moment_arms, pathway.states + dynamics.states,
        pathway.rates + dynamics.rates, pathway.initial + dynamics.initial, pathway.inputs + dynamics.inputs,
        dict(zip(schema.names, values)), residual, dynamics.fascicle_length_state, schema, muscle.model,
        pathway.intermediates)
