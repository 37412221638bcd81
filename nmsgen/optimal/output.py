"""Writing a solution: ``solution.csv`` (the columns of ``nmsgen simulate``, headers with units:
time, states, point positions), ``controls.csv`` (time and each control, with units), ``solution.json`` (objective and its terms,
solver status, iterations, times, largest constraint violation, mesh, forward-simulation drift)
and ``solution.png`` (states and controls, the forward simulation dashed). Written
atomically through :mod:`nmsgen.output_files` (a user's file is never overwritten without force).
"""
from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from ..output_files import check_file_target, staged_files
from ..units import coordinate_units, header, input_unit, state_unit
from .problem import GOAL_TYPES
from .solve import Replay, Solution

_GOAL_NAMES = {cls: name for name, cls in GOAL_TYPES.items()}
#: The files :func:`write` writes into its directory.
OUTPUT_NAMES = ("controls.csv", "solution.csv", "solution.json", "solution.png")


def _csv(header: list[str], rows: np.ndarray) -> str:
    text = io.StringIO(newline="")
    writer = csv.writer(text)
    writer.writerow(header)
    for row in rows:
        writer.writerow([f"{v:.12g}" for v in row])
    return text.getvalue()


def solution_csv(solution: Solution) -> str:
    """The solution's states in ``nmsgen simulate``'s CSV format."""
    model = solution.model
    units = coordinate_units(model.state_names)
    names = ["time[s]"] + [header(name, state_unit(name, units)) for name in model.state_names]
    columns = [solution.times[:, None], solution.states]
    extra = [solution.parameters] if model.takes_parameters else []
    for point in model.points:
        positions = np.array([np.array(model.functions[f"point_{point}"](x, *extra)[0]).ravel()
                              for x in solution.states])
        names += [header(f"{point}.{axis}", "m") for axis in "xyz"[:positions.shape[1]]]
        columns.append(positions)
    return _csv(names, np.hstack(columns))


def controls_csv(solution: Solution) -> str:
    coordinates = solution.model.coordinates
    names = ["time[s]"] + [header(name, input_unit(name, coordinates)) for name in solution.control_names]
    return _csv(names, np.hstack([solution.times[:, None], solution.controls]))


def summary(solution: Solution, replayed: Replay | None) -> dict:
    """The JSON summary of a solution (SI units)."""
    problem = solution.problem
    return {
        "problem": problem.file, "model": solution.model.name,
        "objective": solution.objective,
        "terms": [{"goal": _GOAL_NAMES[type(goal)], "weight": goal.weight, "value": value}
                  for goal, value in zip(problem.goals, solution.terms)],
        "status": solution.status, "success": solution.success, "iterations": solution.iterations,
        "solve_time_s": solution.solve_time, "build_time_s": solution.build_time,
        "max_constraint_violation": solution.max_violation,
        "duration_s": solution.duration,
        "mesh": {"intervals": problem.intervals, "scheme": problem.scheme, "dynamics": problem.dynamics,
                 "nodes": len(solution.times)},
        "forward_simulation_drift": None if replayed is None else
        {"largest": replayed.largest, "by_state": replayed.drift},
    }


def figure(solution: Solution, replayed: Replay | None):
    """States (top: angles; middle: speeds) and controls (bottom) against time."""
    from matplotlib.figure import Figure

    model, n = solution.model, solution.model.n_coordinates
    fig = Figure(figsize=(7.0, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for k, name in enumerate(model.state_names[:2 * n]):
        ax = axes[0 if k < n else 1]
        (line,) = ax.plot(solution.times, solution.states[:, k], label=name)
        if replayed is not None:
            ax.plot(solution.times, replayed.states[:, k], "--", color=line.get_color(), linewidth=0.8)
    for k, name in enumerate(solution.control_names):
        axes[2].plot(solution.times, solution.controls[:, k], label=name)
    for ax, label in zip(axes, ("angle (rad or m)", "speed (rad/s or m/s)", "control")):
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
    axes[2].set_xlabel("time (s)")
    fig.suptitle(f"{model.name}: objective {solution.objective:.6g} ({solution.status})"
                 + ("" if replayed is None else "; dashed: forward simulation"), fontsize=9)
    return fig


def check_targets(directory: str | Path, force: bool = False) -> None:
    """Refuse, before any work, a directory where :func:`write` may not write its files."""
    for name in OUTPUT_NAMES:
        check_file_target(Path(directory) / name, "-o", force)


def write(solution: Solution, replayed: Replay | None, directory: str | Path, force: bool = False) -> list[Path]:
    """Write the solution's files into ``directory`` (all or none); return their paths."""
    with staged_files(directory, "-o", force) as staging:
        (staging / "solution.csv").write_text(solution_csv(solution), encoding="utf-8")
        (staging / "controls.csv").write_text(controls_csv(solution), encoding="utf-8")
        (staging / "solution.json").write_text(json.dumps(summary(solution, replayed), indent=2) + "\n",
                                               encoding="utf-8")
        figure(solution, replayed).savefig(staging / "solution.png", dpi=120)
    return [Path(directory) / name for name in OUTPUT_NAMES]
