"""Posture-holding activations: the activations that hold a posture still (static equilibrium).

At a state with zero joint velocities, the generalized forces are those of gravity (and any
joint limits or constant inputs) plus the muscles' r·F, with F each muscle's fascicle
(contractile) force at rest. A pattern is ``fixed + s · direction`` over the muscles'
``<muscle>.activation`` parameters; :func:`holding_activations` finds the scalar s that makes
the generalized forces vanish, by linear least squares over the coordinates (exact when there
are as many independent conditions as unknowns, i.e. one coordinate). The muscle forces at rest
must be affine in activation (Brown–Scott–Loeb at zero velocity: F = a·F0·FL + passive), so a
single probe of the direction gives the exact slope.

Units: torques in N m (N for translational coordinates), activations dimensionless (0..1), s in
activation per unit of ``direction``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ..compiled import CompiledModel


@dataclass(frozen=True)
class HoldingActivations:
    """The solved pattern: ``activations = fixed + scale · direction`` and the generalized force
    (N m) the muscles leave unbalanced, largest magnitude over the coordinates (0 when held)."""

    activations: dict[str, float]
    scale: float
    residual: float


def static_muscle_torques(model: CompiledModel, state: np.ndarray, muscles: Sequence[str],
                          activations: Mapping[str, float]) -> np.ndarray:
    """Generalized forces (N m) of ``muscles``' fascicle forces at ``state`` with the given
    activations (the others at their defaults): Σ_m r_m,j · F_m for every coordinate j, where
    r_m,j = −∂L_m/∂q_j (m) and F_m the contractile force (N)."""
    parameters = model.parameter_vector({f"{m}.activation": a for m, a in activations.items()})
    torque = np.zeros(model.n_coordinates)
    for muscle in muscles:
        out, schema = model.muscle(muscle, state, parameters=parameters), model.muscle_schema(muscle)
        for j, joint in enumerate(model.coordinates):
            if joint in schema.moment_arms:
                torque[j] += out[schema.moment_arms[joint]] * out[schema.fascicle_force]
    return torque


def holding_activations(model: CompiledModel, state: np.ndarray, muscles: Sequence[str],
                        fixed: Mapping[str, float], direction: Mapping[str, float],
                        probe: float = 0.1) -> HoldingActivations:
    """The activations ``fixed + s · direction`` (over ``muscles``; keys of ``fixed`` and
    ``direction`` are muscle names) whose muscle torques cancel every other generalized force at
    ``state`` (velocities taken as given, normally zero): the s minimising
    |τ_other + τ_muscles(fixed + s · direction)| in least squares. ``probe`` is the step of s
    used to measure the slope (choose it so that every activation stays in [0, 1])."""
    state = np.asarray(state, dtype=float)
    inactive = {m: 0.0 for m in muscles}
    # Every other generalized force: the forcing minus the muscles' own torques, all inactive.
    other = model.forcing(state, parameters=model.parameter_vector({f"{m}.activation": 0.0 for m in muscles}))
    needed = -(other - static_muscle_torques(model, state, muscles, inactive))
    at_fixed = static_muscle_torques(model, state, muscles, fixed)
    probed = {m: fixed[m] + probe * direction[m] for m in fixed}
    slope = (static_muscle_torques(model, state, muscles, probed) - at_fixed) / probe
    s = float(np.linalg.lstsq(slope[:, None], needed - at_fixed, rcond=None)[0][0])
    activations = {m: fixed[m] + s * direction[m] for m in fixed}
    residual = float(np.abs(at_fixed + s * slope - needed).max())
    return HoldingActivations(activations=activations, scale=s, residual=residual)
