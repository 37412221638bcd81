"""The generalized forces every derivation shares: joint torques, joint-limit torques and the
muscles' r F, one entry per coordinate (N m for a rotation), positive in the direction of
increasing q.

A derivation passes itself as the context muscles are built in (an
:class:`nmsgen.muscle.assembly.Context`, plus ``parameter`` and ``at_initial_state``); gravity,
point forces and velocity products are the derivation's own (they need its kinematics).
"""
from __future__ import annotations

import sympy

from ..conventions import JOINT_FORCE_SUFFIX, TORQUE_SUFFIX
from ..errors import ModelError, SpecError
from ..muscle import assembly
from ..parameters import ModelSymbol, subscripted
from ..reflexes.sensors import with_sensors
from ..spec import Spec
from .joint_limits import limit_torque

#: The initial fascicle lengths a muscle may start at: at least this many L0 and at most this
#: many Lmax. Far outside the force-length curve's working range (about 0.5-1.7 L0) there is
#: no muscle, only a mistake in the spec.
INITIAL_FASCICLE_RANGE = (0.1, 3.0)


def joint_torque_inputs(spec: Spec) -> tuple[sympy.Symbol, ...]:
    """The input generalized force of every degree of freedom, in order: ``<coordinate>.torque``
    (N m) of a rotation, ``<coordinate>.force`` (N) of a translation; + on the child."""
    return tuple(ModelSymbol(f"{c.name}.{TORQUE_SUFFIX}", subscripted(r"\tau", c.name)) if c.kind == "rotation"
                 else ModelSymbol(f"{c.name}.{JOINT_FORCE_SUFFIX}", subscripted("f", c.name))
                 for c in spec.coordinates)


def muscles_and_generalized_forces(derivation, spec: Spec, torques: tuple[sympy.Expr, ...]):
    """The muscles of ``spec`` built in ``derivation`` (an :class:`nmsgen.muscle.assembly.Context`),
    a force symbol per muscle, the generalized forces conjugate to the coordinates (joint torque +
    joint-limit torque + Σ r F of the muscles), and two of their sources: each muscle's r F (an
    n × muscles matrix, one column per muscle) and the joint-limit torques (n × 1). Shared by every
    derivation."""
    muscles = {}
    for index, muscle in enumerate(spec.muscles):
        try:
            muscles[muscle.name] = assembly.build(muscle, derivation)
        except (assembly.InitialStateError, KeyError) as error:
            raise ModelError(f"{spec.file}: muscles[{index}] ({muscle.name}): {error.args[0]}") from None
        check_initial_fascicle(spec, index, muscles[muscle.name], derivation)
        sensed = tuple(dict.fromkeys(r.afferent for r in spec.reflexes if r.muscle == muscle.name))
        muscles[muscle.name] = with_sensors(muscles[muscle.name], sensed, derivation)
    forces = {ModelSymbol(f"{name}.force", subscripted("F", name)): m.force for name, m in muscles.items()}
    limits = limit_torques(derivation, spec)
    n = len(torques)
    by_muscle = sympy.ImmutableMatrix(n, len(muscles), lambda i, k: list(muscles.values())[k].moment_arms[i]
                                      * list(forces)[k])
    generalized = [torque + limits[i] + sympy.Add(*by_muscle.row(i)) for i, torque in enumerate(torques)]
    return muscles, forces, generalized, by_muscle, sympy.ImmutableMatrix(n, 1, limits)


def check_initial_fascicle(spec: Spec, index: int, model: assembly.MusculotendonModel, derivation) -> None:
    """Refuse a muscle whose fascicle starts outside :data:`INITIAL_FASCICLE_RANGE` (0.1 L0 to
    3 Lmax), saying why (the whole via-point path counted as fascicle, a tendon as long as the path)."""
    muscle = spec.muscles[index]
    at_start = model.initial_values()
    fascicle = derivation.at_initial_state(sympy.sympify(model.outputs["fascicle_length"]).xreplace(at_start))
    path = derivation.at_initial_state(sympy.sympify(model.outputs["path_length"]).xreplace(at_start))
    L0, Lmax = muscle.optimal_fascicle_length, muscle.max_fascicle_length
    low, high = INITIAL_FASCICLE_RANGE
    if low * L0 <= fascicle <= high * Lmax:
        return
    problem = (f"at the initial posture the fascicle is {fascicle:.4g} m = {fascicle / L0:.3g} L0, outside the "
               f"plausible {low:g} L0 to {high:g} Lmax ({low * L0:.4g} to {high * Lmax:.4g} m)")
    if muscle.geometry == "path" and muscle.tendon == "none":
        hint = (f"the whole {path:.4g} m via-point path is fascicle (tendon = \"none\"); give tendon = \"rigid\" and "
                f"tendon_length = {path - L0:.4g} m for a fascicle at L0")
    elif muscle.tendon != "none" and fascicle / L0 < low:
        hint = (f"the tendon ({muscle.tendon_length:.4g} m) leaves (almost) nothing of the path ({path:.4g} m) "
                "to the fascicle; shorten it")
    else:
        hint = "check tendon_length, initial_fascicle_length or path_length"
    raise SpecError(spec.file, f"muscles[{index}] ({muscle.name})", f"{problem}: {hint}")


def limit_torques(derivation, spec: Spec) -> list[sympy.Expr]:
    """The passive joint-limit torque (a force, N, for a translation) of every degree of freedom
    (zero where a joint has no limit)."""
    torques = []
    index = 0
    free = {c.name for c in spec.coordinates}
    for joint in spec.joints:
        for coordinate in joint.coordinates:
            if coordinate.name not in free:
                continue
            if joint.limit is None:
                torques.append(sympy.S.Zero)
            else:
                name = coordinate.name
                torques.append(limit_torque(
                    derivation.coordinates[index], derivation.speeds[index],
                    derivation.parameter(name, "range_min", r"q_{\mathrm{min}}", coordinate.range[0]),
                    derivation.parameter(name, "range_max", r"q_{\mathrm{max}}", coordinate.range[1]),
                    derivation.parameter(joint.name, "limit_stiffness", "k", joint.limit.stiffness),
                    derivation.parameter(joint.name, "limit_damping", "c", joint.limit.damping),
                    derivation.parameter(joint.name, "limit_transition", "s", joint.limit.transition)))
            index += 1
    return torques
