"""What a sweep keeps of each run: a registry of measures (a new one = a function and one entry).

A measure's ``evaluate(model, batch, argument)`` reduces a :class:`nmsgen.simulate.BatchTrajectory`
to an array with one row per run; ``shape(model, times, argument)`` is one row's shape, and
``check(model, argument)`` refuses a bad argument before any work.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from ..compiled import CompiledModel
from ..simulate import BatchTrajectory
from .table import SweepError


@dataclass(frozen=True)
class Measure:
    """One measure: its evaluation, the shape of one run's value, its argument check, what it is."""

    evaluate: Callable[[CompiledModel, BatchTrajectory, str | None], np.ndarray]
    shape: Callable[[CompiledModel, int, str | None], tuple[int, ...]]
    check: Callable[[CompiledModel, str | None], None]
    description: str


def _states(model: CompiledModel, batch: BatchTrajectory, argument: str | None) -> np.ndarray:
    return batch.states


def _check_states(model: CompiledModel, argument: str | None) -> None:
    if argument is not None:
        raise SweepError(f"--measure states: takes no argument, got {argument!r}")


def _excursion(model: CompiledModel, batch: BatchTrajectory, argument: str | None) -> np.ndarray:
    """Distance (m) of point ``argument`` at the last output time from where it started."""
    distances = np.empty(len(batch))
    for run in range(len(batch)):
        parameters = None if batch.parameters is None else batch.parameters[run]
        start = model.point(argument, batch.states[run, 0], parameters)[0]
        end = model.point(argument, batch.states[run, -1], parameters)[0]
        distances[run] = float(np.linalg.norm(end - start))
    return distances


def _check_excursion(model: CompiledModel, argument: str | None) -> None:
    if not argument:
        raise SweepError(f"--measure excursion: name the point, excursion:POINT; points: "
                         f"{', '.join(model.points) or 'none'}")
    if argument not in model.points:
        raise SweepError(f"--measure excursion:{argument or ''}: model '{model.name}' has no point {argument!r}; "
                         f"points: {', '.join(model.points) or 'none'}")


#: The measures by name (``--measure NAME[:ARGUMENT]``).
MEASURES: Mapping[str, Measure] = MappingProxyType({
    "states": Measure(_states, lambda model, times, argument: (times, model.n_states), _check_states,
                      "every state at every output time (runs x times x states, SI)"),
    "excursion": Measure(_excursion, lambda model, times, argument: (), _check_excursion,
                         "excursion:POINT, the point's distance (m) at the end from where it started"),
})


def measure(name: str) -> Measure:
    """The registered measure ``name``, or a :class:`nmsgen.sweeps.table.SweepError` naming them."""
    if name not in MEASURES:
        raise SweepError(f"--measure {name}: unknown measure; choose {' or '.join(map(repr, MEASURES))}")
    return MEASURES[name]
