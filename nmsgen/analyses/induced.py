"""Induced accelerations: what each force alone accelerates, at one state of a compiled model.

Zajac & Gordon (1989) ask what a muscle's force does to every joint, not only those it crosses
(Brown & Loeb 2000, example A1). With ``M(q) q̈ = f`` and f split into its sources,
``f = Σ_m r_m(q) F_m + G(q) + C(q, u) + B r`` (muscle forces, gravity, velocity products, the
model's inputs: joint torques and point forces; each derived as its own expression,
:meth:`nmsgen.compiled.CompiledModel.generalized_forces`), each source's induced acceleration is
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
    """Joint accelerations (rad/s²) by source; ``points[name][source]`` are point accelerations.

    ``velocity`` holds the velocity products and the passive joint-limit torques (both act without
    muscles, gravity or inputs)."""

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
    parameters = model.parameter_vector() if parameters is None and model.takes_parameters else parameters
    mass = model.mass_matrix(x, parameters)
    sources = model.generalized_forces(x, r, parameters)
    unit = {}
    for name in model.muscles:
        out, schema = model.muscle(name, x, r, parameters), model.muscle_schema(name)
        unit[name] = np.linalg.solve(mass, np.array(schema.moment_arm_values(out, model.coordinates)))
    muscle_forces = dict(sources.muscles)
    gravity_force = sources.gravity
    # The passive joint limits act with the velocity products (both depend on the state only).
    velocity_force = sources.velocity_products + sources.joint_limits
    input_force = sources.inputs
    total_force = sources.total()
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
