"""Moment-arm sweeps: a muscle's moment arms about every joint axis it crosses, as one coordinate varies.

Moment arms by the tendon-excursion method, r = −∂L/∂q (m per rad; derived symbolically from
each muscle's path), read from the compiled model's muscle outputs. :func:`sweep` is the general
tool (``nmsgen moment-arms SPEC --muscle NAME --joint NAME``); :func:`dominant_axes` says about
which axis a muscle acts most over its range of motion. Example A2 of the chapter
(:mod:`nmsgen.studies.moment_arms`) uses both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..compiled import CompiledModel
from ..errors import ModelError


@dataclass(frozen=True)
class Sweep:
    """Moment arms (m) of ``muscle`` about each crossed coordinate, as ``coordinate`` varies (rad)."""

    muscle: str
    coordinate: str
    angles: np.ndarray
    moment_arms: dict[str, np.ndarray]


def sweep(model: CompiledModel, muscle: str, coordinate: str, points: int = 61) -> Sweep:
    """Vary ``coordinate`` over its range of motion (±90° from its initial angle if it has none),
    the other coordinates at their initial angles."""
    if muscle not in model.muscles:
        raise ModelError(f"model '{model.name}' has no muscle '{muscle}'; muscles: {', '.join(model.muscles) or 'none'}")
    if coordinate not in model.coordinates:
        raise ModelError(f"model '{model.name}' has no joint coordinate '{coordinate}'; "
                         f"coordinates: {', '.join(model.coordinates)}")
    index = model.coordinates.index(coordinate)
    start = np.array(model.initial_state)
    low, high = model.joint_ranges[index] or (start[index] - math.pi / 2, start[index] + math.pi / 2)
    angles = np.linspace(low, high, points)
    schema = model.muscle_schema(muscle)
    crossed = [c for c in model.coordinates if c in schema.moment_arms]
    if not crossed:
        raise ModelError(f"muscle '{muscle}' crosses no joint")
    arms = {c: np.empty(points) for c in crossed}
    for k, angle in enumerate(angles):
        state = start.copy()
        state[index] = angle
        out = model.muscle(muscle, state)
        for c in crossed:
            arms[c][k] = out[schema.moment_arms[c]]
    return Sweep(muscle, coordinate, angles, arms)


def dominant_axes(model: CompiledModel, muscle: str) -> dict[str, float]:
    """Share of the sampled postures (each coordinate swept over its range) at which each axis
    has the largest moment arm in magnitude."""
    counts: dict[str, int] = {}
    total = 0
    for coordinate in model.coordinates:
        result = sweep(model, muscle, coordinate, 31)
        table = np.abs(np.array([result.moment_arms[c] for c in result.moment_arms]))
        for column in table.T:
            axis = list(result.moment_arms)[int(np.argmax(column))]
            counts[axis] = counts.get(axis, 0) + 1
            total += 1
    return {axis: counts.get(axis, 0) / total for axis in model.coordinates}
