"""Induced accelerations: what each force alone accelerates, at one state of a compiled model.

Zajac & Gordon (1989) ask what a muscle's force does to every joint, not only those it crosses
(Brown & Loeb 2000, example A1). With ``M(q) q̈ = f`` and f split into its sources,
``f = Σ_m r_m(q) F_m + G(q) + C(q, u) + B r`` (muscle forces, gravity, velocity products, the
model's inputs: joint torques and point forces), each source's induced acceleration is
``M⁻¹ (its part of f)``; the parts sum to the forward dynamics. A muscle's *unit* induced
acceleration is ``M⁻¹ r_m`` per newton of its force. Named points' induced accelerations are
``J q̈`` (m/s², the velocity-product term ``J̇ u`` belongs to the velocity source).
Signs and units: :mod:`nmsgen.conventions`; q̈ in rad/s².
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..compiled import CompiledModel


@dataclass(frozen=True)
class InducedAccelerations:
    """Joint accelerations (rad/s²) by source; ``points[name][source]`` are point accelerations."""

    coordinates: tuple[str, ...]
    muscles: dict[str, np.ndarray]
    unit_muscles: dict[str, np.ndarray]
    gravity: np.ndarray
    velocity: np.ndarray
    inputs: np.ndarray
    total: np.ndarray
    points: dict[str, dict[str, np.ndarray]]

    def sources(self) -> dict[str, np.ndarray]:
        return {**{f"muscle {m}": a for m, a in self.muscles.items()}, "gravity": self.gravity,
                "velocity products": self.velocity, "inputs": self.inputs}


def induced_accelerations(model: CompiledModel, x, r=None, parameters=None) -> InducedAccelerations:
    """Split the forward dynamics at state ``x`` (inputs ``r``) into per-source accelerations."""
    x = np.asarray(x, float)
    r = np.zeros(len(model.inputs)) if r is None else np.asarray(r, float)
    n = model.n_coordinates
    parameters = model.parameter_vector() if parameters is None and model.takes_parameters else parameters
    mass = model.mass_matrix(x, parameters)
    total_force = model.forcing(x, r, parameters)
    muscle_forces, unit = {}, {}
    for name in model.muscles:
        out, schema = model.muscle(name, x, r, parameters), model.muscle_schema(name)
        arms = np.array(schema.moment_arm_values(out, model.coordinates))
        muscle_forces[name] = arms * out[schema.force]
        unit[name] = np.linalg.solve(mass, arms)
    zero_inputs = np.zeros_like(r)
    without_inputs = model.forcing(x, zero_inputs, parameters)
    input_force = total_force - without_inputs
    still = x.copy()
    still[n:2 * n] = 0.0
    if model.takes_parameters and "gravity" in model.parameters:
        weightless = np.array(parameters, float)
        weightless[model.parameters.index("gravity")] = 0.0
        gravity_force = model.forcing(still, zero_inputs, parameters) - model.forcing(still, zero_inputs, weightless)
    else:
        gravity_force = np.zeros(n)
    velocity_force = without_inputs - gravity_force - sum(muscle_forces.values(), np.zeros(n))
    solve = lambda force: np.linalg.solve(mass, force)  # noqa: E731
    muscles = {name: solve(force) for name, force in muscle_forces.items()}
    result = dict(muscles=muscles, gravity=solve(gravity_force), velocity=solve(velocity_force),
                  inputs=solve(input_force), total=solve(total_force))
    points = {}
    for point in model.points:
        jacobian = model.point(point, x, parameters)[2]
        points[point] = {**{f"muscle {m}": jacobian @ a for m, a in muscles.items()},
                         **{k: jacobian @ result[k] for k in ("gravity", "velocity", "inputs", "total")}}
    return InducedAccelerations(tuple(model.coordinates), muscles, unit, result["gravity"], result["velocity"],
                                result["inputs"], result["total"], points)
