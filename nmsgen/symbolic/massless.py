"""The check that a model with massless segments still has a non-singular mass matrix.

A segment of ``mass = 0`` (an intermediate frame, e.g. between the two pin joints of a universal
joint) adds no body; its joint's coordinates then move only what lies below it. The spec checks
that something massive does (:mod:`nmsgen.spec.validation`); whether that mass actually moves with
every coordinate is a property of M, evaluated here at the initial state. Where M is singular
there, a few random states (fixed seed: the same spec gives the same verdict) tell a structure
that moves no mass at any state (two hinges about one line through a massless frame) from a
singular pose (two massless links in line, whose start must move).
"""
from __future__ import annotations

import math

import numpy as np
import sympy

from ..errors import SpecError
from .model import SymbolicModel

#: Random states besides the initial one at which M is evaluated.
SAMPLES = 3
#: M counts as singular when its condition number exceeds this (double precision).
SINGULAR_CONDITION = 1e12
#: A coordinate "carries no mass" when its share of M's null vector exceeds this.
NULL_SHARE = 0.2


def _states(model: SymbolicModel) -> list[list[float]]:
    """The initial coordinates, then :data:`SAMPLES` random ones."""
    n = len(model.coordinates)
    initial = list(model.initial_state()[:n])
    ranges = {c.name: c for c in model.spec.coordinates}
    rng = np.random.default_rng(0)
    states = [initial]
    for _ in range(SAMPLES):
        state = []
        for name, value in zip(model.coordinate_names, initial):
            coordinate = ranges.get(name)
            if coordinate is not None and coordinate.range is not None:
                low, high = coordinate.range
            else:
                spread = 0.1 if coordinate is not None and coordinate.kind == "translation" else math.pi
                low, high = value - spread, value + spread
            state.append(float(rng.uniform(low, high)))
        states.append(state)
    return states


def _mass_matrix_at(model: SymbolicModel, coordinates: list[float]) -> np.ndarray:
    values = {p.symbol: sympy.Float(p.default) for p in model.parameters}
    values.update({q: sympy.Float(v) for q, v in zip(model.coordinates, coordinates)})
    values.update({u: sympy.S.Zero for u in model.speeds})
    values.update({z: sympy.Float(v) for z, v in zip(model.muscle_states, model.muscle_state_initial)})
    values.update({r: sympy.S.Zero for r in model.inputs})
    program = model.evaluation
    matrix = program.mass_matrix if program else model.mass_matrix
    for symbol, expression in program.assignments if program else ():
        values[symbol] = sympy.Float(float(expression.xreplace(values).evalf()))
    n = len(model.coordinates)
    return np.array([[float(matrix[i, j].xreplace(values).evalf()) for j in range(n)] for i in range(n)])


def _carrying_nothing(model: SymbolicModel, mass: np.ndarray) -> list[str] | None:
    """The coordinates of M's null vector when M is singular, else ``None``."""
    eigenvalues, vectors = np.linalg.eigh(mass)
    largest = max(abs(eigenvalues[-1]), np.finfo(float).tiny)
    if np.isfinite(eigenvalues).all() and eigenvalues[0] > largest / SINGULAR_CONDITION:
        return None
    share = np.abs(vectors[:, 0]) / np.abs(vectors[:, 0]).max()
    return [name for name, part in zip(model.coordinate_names, share) if part > NULL_SHARE]


def check_massless_segments(model: SymbolicModel) -> None:
    """Raise :class:`~nmsgen.errors.SpecError` naming the coordinates that carry no mass (and the
    massless segments they move) when M is singular at the initial state: at every state (the
    structure moves no mass) or only there (a singular pose, such as two massless links in line);
    nothing to check in a model without massless segments."""
    spec = model.spec
    massless = [s.name for s in spec.segments if s.massless]
    if not massless or not model.coordinates:
        return
    initial, *others = _states(model)
    names = _carrying_nothing(model, _mass_matrix_at(model, initial))
    if names is None:
        return
    owner = {c.name: j for j in spec.joints for c in j.coordinates}
    segments = [s for s in massless if any(owner[c].child == s or owner[c].parent == s
                                           for c in names if c in owner)] or massless
    moved = f"a motion of coordinate(s) {', '.join(names)} moves no mass (only the massless segment(s) " \
            f"{', '.join(segments)}"
    regular = next((state for state in others if _carrying_nothing(model, _mass_matrix_at(model, state)) is None), None)
    if regular is None:
        raise SpecError(spec.file, "segments", f"the mass matrix is singular at every state: {moved}: joint axes "
                                               "through them are aligned, or nothing massive moves with them); give "
                                               "those segments a mass or change the joint axes")
    at = ", ".join(f"{n} = {v:.4g}" for n, v in zip(model.coordinate_names, regular))
    raise SpecError(spec.file, "joints", f"the mass matrix is singular at the initial state, a singular pose: {moved} "
                                         f"in this posture, e.g. links in line), though not at other states ({at}); "
                                         "start from another posture (initial_angle)")


__all__ = ["check_massless_segments"]
