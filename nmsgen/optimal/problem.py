"""An optimal control problem: its immutable record and the reading and checking of its TOML file.

A problem file names the model spec (a path relative to the problem file), the duration (fixed,
or free between bounds), initial and final conditions, bounds on states and controls, and a
weighted sum of goals::

    model = "../models/chapter_arm.toml"
    duration = 0.6                        # s; or [duration] min = 0.3, max = 1.0 (free)
    controls = ["shoulder.torque", "elbow.torque"]   # default: every torque/force/activation/excitation input
    [mesh]
    intervals = 50
    scheme = "hermite_simpson"            # or "trapezoidal"
    dynamics = "explicit"                 # or "implicit": M(q) u̇ = f(q, u, r) as constraints
    [initial]                             # state names (rad, rad/s, SI muscle states)
    "shoulder.angle" = 1.5708
    [final]                               # also point positions (both ends): "hand.x" (m)
    "elbow.angle" = 1.2
    [bounds]                              # states and controls: [min, max]
    "shoulder.torque" = [-50, 50]
    [[goals]]
    type = "effort"                       # Σ ∫ r² dt over `controls` (default: all controls)
    weight = 1.0

Goal types: ``effort``, ``final_time`` (T, s), ``tracking`` (``file`` a CSV in
``nmsgen simulate``'s format, ``columns`` the states tracked, default the angles found in it:
∫ Σ (x − x_ref(t))² dt), ``end_point`` (``point``, ``target`` = [x, y(, z)] m: |p(T) − target|²),
``passive_torque`` (∫ Σ τ_limit² dt, the joint-limit torques). Tables ``[parameters]`` (name =
value), ``[guess]`` (``kind = "line" | "simulation" | "file"``, ``file``, ``inputs`` constant
controls for the simulation) and ``[solver]`` (``tolerance``, ``max_iterations``, ``hessian =
"exact" | "limited_memory"``, ``print_level``) are optional.

Every problem is refused with one line ``<file>: <field>: <problem>`` (:class:`nmsgen.optimal.problem.ProblemError`);
names are checked against the model by :func:`check_against_model`. The file is TOML data; nothing
in it is evaluated.
"""
from __future__ import annotations

import csv
import io
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Mapping, Union

import numpy as np

from ..compiled import CompiledModel
from ..errors import SpecError

SCHEMES = ("trapezoidal", "hermite_simpson")
DYNAMICS = ("explicit", "implicit")
GUESSES = ("line", "simulation", "file")
HESSIANS = ("exact", "limited_memory")
CONTROL_SUFFIXES = (".torque", ".force", ".activation", ".excitation", ".firing_rate")
MAX_FILE_BYTES = 10_000_000
MAX_INTERVALS = 100_000
_TOP_KEYS = ("model", "duration", "controls", "mesh", "initial", "final", "bounds", "goals",
             "parameters", "guess", "solver", "description", "source")


class ProblemError(SpecError):
    """A problem file (or a problem given in Python) is unreadable or invalid:
    ``"<file>: <field>: <problem>"``."""


@dataclass(frozen=True, kw_only=True)
class EffortGoal:
    """weight · Σ ∫ r_c² dt over ``controls`` (empty: every control of the problem)."""

    weight: float = 1.0
    controls: tuple[str, ...] = ()


@dataclass(frozen=True, kw_only=True)
class FinalTimeGoal:
    """weight · T (s)."""

    weight: float = 1.0


@dataclass(frozen=True, kw_only=True)
class TrackingGoal:
    """weight · ∫ Σ_c (x_c(t) − x_ref,c(t))² dt, the reference linearly interpolated in time."""

    weight: float = 1.0
    file: str = ""
    columns: tuple[str, ...] = ()
    times: tuple[float, ...] = ()
    values: tuple[tuple[float, ...], ...] = ()  # one row per time, one value per column

    def reference(self, t: np.ndarray) -> np.ndarray:
        """The reference at times ``t`` (len(t) × len(columns))."""
        values = np.array(self.values)
        return np.column_stack([np.interp(t, self.times, values[:, k]) for k in range(len(self.columns))])


@dataclass(frozen=True, kw_only=True)
class EndPointGoal:
    """weight · |p(T) − target|² (m²) of named point ``point``."""

    weight: float = 1.0
    point: str = ""
    target: tuple[float, ...] = ()


@dataclass(frozen=True, kw_only=True)
class PassiveTorqueGoal:
    """weight · ∫ Σ τ_limit² dt over the joint-limit torques (N² m² s)."""

    weight: float = 1.0


Goal = Union[EffortGoal, FinalTimeGoal, TrackingGoal, EndPointGoal, PassiveTorqueGoal]
GOAL_TYPES = {"effort": EffortGoal, "final_time": FinalTimeGoal, "tracking": TrackingGoal,
              "end_point": EndPointGoal, "passive_torque": PassiveTorqueGoal}


@dataclass(frozen=True, kw_only=True)
class Guess:
    """The initial guess: ``line`` (states from the initial to the final conditions, controls
    zero or ``inputs``), ``simulation`` (a forward simulation under constant ``inputs``) or
    ``file`` (a previous solution directory's ``solution.csv`` and ``controls.csv``, or one CSV)."""

    kind: str = "line"
    file: str | None = None
    inputs: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))


@dataclass(frozen=True, kw_only=True)
class SolverOptions:
    """IPOPT's settings: tolerance (its ``tol`` and constraint violation), iteration limit,
    exact or limited-memory Hessian, print level (0 silent)."""

    tolerance: float = 1e-8
    max_iterations: int = 3000
    hessian: str = "exact"
    print_level: int = 0


@dataclass(frozen=True, kw_only=True)
class OptimalControlProblem:
    """One problem. ``model`` is a spec path (absolute, or as given) — :func:`nmsgen.optimal.solve`
    may also be given a compiled model. ``duration`` is fixed (s) or None with
    ``duration_bounds`` (free). Conditions and bounds are by name: ``<coordinate>.angle`` (rad or
    m), ``<coordinate>.speed``, muscle states, ``<point>.x|y|z`` (conditions only, m) and inputs
    (bounds only)."""

    file: str = "<problem>"
    model: str | None = None
    duration: float | None = 1.0
    duration_bounds: tuple[float, float] | None = None
    intervals: int = 50
    scheme: str = "hermite_simpson"
    dynamics: str = "explicit"
    controls: tuple[str, ...] | None = None
    initial: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    final: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    bounds: Mapping[str, tuple[float, float]] = field(default_factory=lambda: MappingProxyType({}))
    goals: tuple[Goal, ...] = (EffortGoal(),)
    parameters: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    guess: Guess = Guess()
    solver: SolverOptions = SolverOptions()

    def __post_init__(self) -> None:
        check_problem(self)


# -- checks of values (also for problems made in Python) --------------------------------------

def _fail(problem: OptimalControlProblem | str, where: str, message: str) -> ProblemError:
    return ProblemError(problem if isinstance(problem, str) else problem.file, where, message)


def check_problem(problem: OptimalControlProblem) -> None:
    """Check what needs no model: the duration, mesh, scheme, bounds order, weights, solver."""
    file = problem.file
    if problem.duration is not None:
        if not math.isfinite(problem.duration) or problem.duration <= 0:
            raise _fail(file, "duration", f"must be a positive number of seconds, got {problem.duration:g}")
    else:
        if problem.duration_bounds is None:
            raise _fail(file, "duration", "give a fixed duration or [duration] min and max (free)")
        low, high = problem.duration_bounds
        if not (math.isfinite(low) and math.isfinite(high)) or low <= 0:
            raise _fail(file, "duration.min", f"must be a positive number of seconds, got {low:g}")
        if low >= high:
            raise _fail(file, "duration", f"min ({low:g}) must be less than max ({high:g})")
    if not 1 <= problem.intervals <= MAX_INTERVALS:
        raise _fail(file, "mesh.intervals", f"must be an integer from 1 to {MAX_INTERVALS}, got {problem.intervals}")
    if problem.scheme not in SCHEMES:
        raise _fail(file, "mesh.scheme", f"unknown scheme {problem.scheme!r}; schemes: {', '.join(SCHEMES)}")
    if problem.dynamics not in DYNAMICS:
        raise _fail(file, "mesh.dynamics", f"unknown dynamics {problem.dynamics!r}; choose {' or '.join(DYNAMICS)}")
    for name, (low, high) in problem.bounds.items():
        if math.isnan(low) or math.isnan(high):
            raise _fail(file, f"bounds.{name}", "must be numbers")
        if low > high:
            raise _fail(file, f"bounds.{name}", f"minimum ({low:g}) must not exceed maximum ({high:g})")
    for table, values in (("initial", problem.initial), ("final", problem.final), ("parameters", problem.parameters)):
        for name, value in values.items():
            if not math.isfinite(value):
                raise _fail(file, f"{table}.{name}", f"must be a finite number, got {value:g}")
    if not problem.goals:
        raise _fail(file, "goals", "give at least one goal")
    for k, goal in enumerate(problem.goals):
        if not math.isfinite(goal.weight) or goal.weight < 0:
            raise _fail(file, f"goals[{k}].weight", f"must be a finite number >= 0, got {goal.weight:g}")
        if isinstance(goal, TrackingGoal) and problem.duration is None:
            raise _fail(file, f"goals[{k}]", "tracking needs a fixed duration")
    if problem.guess.kind not in GUESSES:
        raise _fail(file, "guess.kind", f"unknown guess {problem.guess.kind!r}; choose {', '.join(GUESSES)}")
    if problem.guess.kind == "file" and not problem.guess.file:
        raise _fail(file, "guess.file", "a guess of kind 'file' needs the file of a previous solution")
    solver = problem.solver
    if not (math.isfinite(solver.tolerance) and 0 < solver.tolerance < 1):
        raise _fail(file, "solver.tolerance", f"must be in (0, 1), got {solver.tolerance:g}")
    if not 1 <= solver.max_iterations <= 1_000_000:
        raise _fail(file, "solver.max_iterations", f"must be from 1 to 1000000, got {solver.max_iterations}")
    if solver.hessian not in HESSIANS:
        raise _fail(file, "solver.hessian", f"unknown Hessian {solver.hessian!r}; choose {' or '.join(HESSIANS)}")


def default_controls(model: CompiledModel) -> tuple[str, ...]:
    """The model's inputs that are controls by default: joint torques and forces (a slider's, a
    planar base's translations), activations, excitations, firing rates (point forces such as a
    recoil are held at zero). Without a translation's force its momentum is conserved, so that
    zero final speeds of the other coordinates fix its final speed too: a redundant condition
    whose multiplier grows without bound (IPOPT then stalled or stopped at Invalid_Number_Detected)."""
    return tuple(name for name in model.inputs if name.endswith(CONTROL_SUFFIXES))


def controls_of(problem: OptimalControlProblem, model: CompiledModel) -> tuple[str, ...]:
    return problem.controls if problem.controls is not None else default_controls(model)


def _suggestion(name: str, candidates) -> str:
    import difflib
    close = difflib.get_close_matches(name, list(candidates), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _known(problem: OptimalControlProblem, where: str, name: str, candidates, kind: str) -> None:
    if name not in candidates:
        raise _fail(problem, where, f"the model has no {kind} '{name}'{_suggestion(name, candidates)}; "
                                    f"{kind}s: {', '.join(candidates) or 'none'}")


def point_names(model: CompiledModel) -> tuple[str, ...]:
    """Point coordinates by name, ``<point>.x``, ``.y`` (and ``.z`` for a spatial model)."""
    axes = "xyz" if _spatial(model) else "xy"
    return tuple(f"{point}.{axis}" for point in model.points for axis in axes)


def _spatial(model: CompiledModel) -> bool:
    if not model.points:
        return False
    extra = [model.parameter_vector()] if model.takes_parameters else []
    return int(model.functions[f"point_{model.points[0]}"](np.array(model.initial_state), *extra)[0].numel()) == 3


def check_against_model(problem: OptimalControlProblem, model: CompiledModel) -> None:
    """Check every name of ``problem`` against ``model``: states, points, controls, parameters,
    goals' columns and points; one :class:`nmsgen.optimal.problem.ProblemError` naming the field."""
    states = model.state_names
    controls = controls_of(problem, model)
    for k, name in enumerate(controls):
        _known(problem, f"controls[{k}]", name, model.inputs, "input")
    for name in problem.initial:
        _known(problem, f"initial.{name}", name, states + point_names(model), "state or point coordinate")
    for name in problem.final:
        _known(problem, f"final.{name}", name, states + point_names(model), "state or point coordinate")
    for name in problem.bounds:
        _known(problem, f"bounds.{name}", name, states + controls, "state or control")
    for name in problem.parameters:
        _known(problem, f"parameters.{name}", name, model.parameters, "parameter")
    for name in problem.guess.inputs:
        _known(problem, f"guess.inputs.{name}", name, controls, "control")
    for k, goal in enumerate(problem.goals):
        if isinstance(goal, EffortGoal):
            for j, name in enumerate(goal.controls):
                _known(problem, f"goals[{k}].controls[{j}]", name, controls, "control")
        elif isinstance(goal, TrackingGoal):
            for name in goal.columns:
                _known(problem, f"goals[{k}].columns ({goal.file})", name, states, "state")
        elif isinstance(goal, EndPointGoal):
            _known(problem, f"goals[{k}].point", goal.point, model.points, "point")
            if len(goal.target) != (3 if _spatial(model) else 2):
                raise _fail(problem, f"goals[{k}].target", f"give {3 if _spatial(model) else 2} coordinates (m)")
        elif isinstance(goal, PassiveTorqueGoal) and "generalized_forces" not in model.functions:
            raise _fail(problem, f"goals[{k}]", "the model has no joint-limit torques to minimise")


# -- reading a problem file --------------------------------------------------------------------

class _Reader:
    """Typed access to one TOML table with the problem file's name and the field's path."""

    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, where: str, message: str) -> ProblemError:
        return ProblemError(self.file, where, message)

    def number(self, value, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, f"must be a number, got {_shown(value)}")
        if not math.isfinite(value):
            raise self.fail(where, f"must be finite, got {value}")
        return float(value)

    def integer(self, value, where: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"must be an integer, got {_shown(value)}")
        return value

    def text(self, value, where: str) -> str:
        if not isinstance(value, str):
            raise self.fail(where, f"must be a string, got {_shown(value)}")
        return value

    def table(self, value, where: str) -> dict:
        if not isinstance(value, dict):
            raise self.fail(where, f"must be a table, got {_shown(value)}")
        return value

    def keys(self, table: dict, where: str, allowed) -> None:
        for key in table:
            if key not in allowed:
                prefix = f"{where}." if where else ""
                raise self.fail(f"{prefix}{key}", f"unknown key{_suggestion(key, allowed)}; allowed: {', '.join(allowed)}")

    def numbers(self, table: dict, where: str) -> dict[str, float]:
        return {str(k): self.number(v, f"{where}.{k}") for k, v in self.table(table, where).items()}

    def pair(self, value, where: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(where, f"must be [min, max], got {_shown(value)}")
        return self.number(value[0], where), self.number(value[1], where)

    def names(self, value, where: str) -> tuple[str, ...]:
        if not isinstance(value, list):
            raise self.fail(where, f"must be a list of names, got {_shown(value)}")
        names = tuple(self.text(v, f"{where}[{k}]") for k, v in enumerate(value))
        for k, name in enumerate(names):
            if name in names[:k]:
                raise self.fail(f"{where}[{k}]", f"{name!r} is listed twice")
        return names


def _shown(value) -> str:
    return f"{value!r:.60}"


def read_text(path: Path, what: str, where: str, file: str) -> str:
    """A UTF-8 text file of at most 10 MB, or a :class:`nmsgen.optimal.problem.ProblemError` naming it."""
    try:
        if path.stat().st_size > MAX_FILE_BYTES:
            raise ProblemError(file, where, f"{what} {path} is larger than {MAX_FILE_BYTES} bytes")
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProblemError(file, where, f"{what} {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ProblemError(file, where, f"cannot read {what} {path}: {error}") from None


def read_trajectory_csv(path: Path, file: str, where: str) -> tuple[tuple[str, ...], np.ndarray]:
    """(column names after ``time``, rows) of a CSV in ``nmsgen simulate``'s format: a header
    starting with ``time``, then numbers, times increasing."""
    text = read_text(path, "CSV file", where, file)
    rows = list(csv.reader(io.StringIO(text)))
    names = [_without_unit(c, path, file, where) for c in rows[0]] if rows else []
    if not names or names[0] != "time" or rows[0][0].strip() not in ("time", "time[s]"):
        raise ProblemError(file, where, f"{path}: the first column must be 'time' or 'time[s]' (the format nmsgen "
                                        f"simulate writes)")
    header = tuple(names[1:])
    if len(set(header)) != len(header):
        raise ProblemError(file, where, f"{path}: a column name is repeated")
    data = []
    for number, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header) + 1:
            raise ProblemError(file, where, f"{path}: line {number} has {len(row)} values, the header {len(header) + 1}")
        try:
            values = [float(v) for v in row]
        except ValueError:
            raise ProblemError(file, where, f"{path}: line {number} is not all numbers") from None
        if not all(math.isfinite(v) for v in values):
            raise ProblemError(file, where, f"{path}: line {number} has a value that is not finite")
        data.append(values)
    table = np.array(data, dtype=float).reshape(-1, len(header) + 1)
    if len(table) < 2 or np.any(np.diff(table[:, 0]) <= 0):
        raise ProblemError(file, where, f"{path}: needs at least two rows with increasing times")
    return header, table


def _without_unit(cell: str, path: Path, file: str, where: str) -> str:
    """A header cell ``name`` or ``name[unit]`` (as ``nmsgen simulate`` writes) -> ``name``; the
    values must be SI (rad, m, s, N, ...), as nmsgen writes them: degrees are refused."""
    cell = cell.strip()
    name, bracket, unit = cell.partition("[")
    if bracket and "deg" in unit:
        raise ProblemError(file, where, f"{path}: column {cell!r} is in degrees; give SI units (rad, rad/s) as "
                                        f"nmsgen simulate writes them")
    return name.strip() if bracket and unit.endswith("]") else cell


def _goal(reader: _Reader, item, k: int, base: Path) -> Goal:
    where = f"goals[{k}]"
    item = reader.table(item, where)
    kind = reader.text(item.get("type", ""), f"{where}.type")
    if kind not in GOAL_TYPES:
        raise reader.fail(f"{where}.type", f"unknown goal {kind!r}{_suggestion(kind, GOAL_TYPES)}; "
                                           f"goals: {', '.join(GOAL_TYPES)}")
    allowed = {"effort": ("type", "weight", "controls"), "final_time": ("type", "weight"),
               "tracking": ("type", "weight", "file", "columns"), "end_point": ("type", "weight", "point", "target"),
               "passive_torque": ("type", "weight")}[kind]
    reader.keys(item, where, allowed)
    weight = reader.number(item.get("weight", 1.0), f"{where}.weight")
    if kind == "effort":
        return EffortGoal(weight=weight, controls=reader.names(item.get("controls", []), f"{where}.controls"))
    if kind == "final_time":
        return FinalTimeGoal(weight=weight)
    if kind == "passive_torque":
        return PassiveTorqueGoal(weight=weight)
    if kind == "end_point":
        if "point" not in item or "target" not in item:
            raise reader.fail(where, "an end_point goal needs 'point' and 'target'")
        target = item["target"]
        if not isinstance(target, list) or len(target) not in (2, 3):
            raise reader.fail(f"{where}.target", f"must be [x, y] or [x, y, z] (m), got {_shown(target)}")
        return EndPointGoal(weight=weight, point=reader.text(item["point"], f"{where}.point"),
                            target=tuple(reader.number(v, f"{where}.target") for v in target))
    if "file" not in item:
        raise reader.fail(where, "a tracking goal needs 'file' (a CSV as nmsgen simulate writes)")
    path = base / reader.text(item["file"], f"{where}.file")
    header, table = read_trajectory_csv(path, reader.file, f"{where}.file")
    columns = reader.names(item["columns"], f"{where}.columns") if "columns" in item else \
        tuple(c for c in header if c.endswith(".angle"))
    if not columns:
        raise reader.fail(f"{where}.columns", f"{path} has no '<coordinate>.angle' column to track; name the columns")
    for name in columns:
        if name not in header:
            raise reader.fail(f"{where}.columns", f"{path} has no column '{name}'; columns: {', '.join(header)}")
    picked = table[:, [1 + header.index(c) for c in columns]]
    return TrackingGoal(weight=weight, file=str(path), columns=columns, times=tuple(table[:, 0].tolist()),
                        values=tuple(tuple(row) for row in picked.tolist()))


def parse_problem(text: str, file: str = "<problem>", base: Path | None = None) -> OptimalControlProblem:
    """The problem in TOML ``text`` (``file`` names it in errors; relative paths are taken from
    ``base``, default the current directory)."""
    reader = _Reader(file)
    base = Path(".") if base is None else base
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise reader.fail("", f"not valid TOML: {error}") from None
    reader.keys(data, "", _TOP_KEYS)
    if "model" not in data:
        raise reader.fail("model", "missing: give the model spec's path (relative to the problem file)")
    model = base / reader.text(data["model"], "model")
    if not model.is_file():
        raise reader.fail("model", f"the spec {model} does not exist")
    duration, duration_bounds = None, None
    if "duration" not in data:
        raise reader.fail("duration", "missing: give a number of seconds or a table with min and max")
    if isinstance(data["duration"], dict):
        table = data["duration"]
        reader.keys(table, "duration", ("min", "max"))
        if "min" not in table or "max" not in table:
            raise reader.fail("duration", "a free duration needs min and max (s)")
        duration_bounds = (reader.number(table["min"], "duration.min"), reader.number(table["max"], "duration.max"))
    else:
        duration = reader.number(data["duration"], "duration")
    mesh = reader.table(data.get("mesh", {}), "mesh")
    reader.keys(mesh, "mesh", ("intervals", "scheme", "dynamics"))
    bounds = {str(name): reader.pair(value, f"bounds.{name}")
              for name, value in reader.table(data.get("bounds", {}), "bounds").items()}
    goals = data.get("goals", [{"type": "effort"}])
    if not isinstance(goals, list):
        raise reader.fail("goals", "must be an array of tables ([[goals]])")
    guess_table = reader.table(data.get("guess", {}), "guess")
    reader.keys(guess_table, "guess", ("kind", "file", "inputs"))
    guess_file = guess_table.get("file")
    guess = Guess(kind=reader.text(guess_table.get("kind", "line"), "guess.kind"),
                  file=None if guess_file is None else str(base / reader.text(guess_file, "guess.file")),
                  inputs=MappingProxyType(reader.numbers(guess_table.get("inputs", {}), "guess.inputs")))
    solver_table = reader.table(data.get("solver", {}), "solver")
    reader.keys(solver_table, "solver", ("tolerance", "max_iterations", "hessian", "print_level"))
    solver = SolverOptions(
        tolerance=reader.number(solver_table.get("tolerance", 1e-8), "solver.tolerance"),
        max_iterations=reader.integer(solver_table.get("max_iterations", 3000), "solver.max_iterations"),
        hessian=reader.text(solver_table.get("hessian", "exact"), "solver.hessian"),
        print_level=reader.integer(solver_table.get("print_level", 0), "solver.print_level"))
    return OptimalControlProblem(
        file=file, model=str(model), duration=duration, duration_bounds=duration_bounds,
        intervals=reader.integer(mesh.get("intervals", 50), "mesh.intervals"),
        scheme=reader.text(mesh.get("scheme", "hermite_simpson"), "mesh.scheme"),
        dynamics=reader.text(mesh.get("dynamics", "explicit"), "mesh.dynamics"),
        controls=reader.names(data["controls"], "controls") if "controls" in data else None,
        initial=MappingProxyType(reader.numbers(data.get("initial", {}), "initial")),
        final=MappingProxyType(reader.numbers(data.get("final", {}), "final")),
        bounds=MappingProxyType(bounds),
        goals=tuple(_goal(reader, item, k, base) for k, item in enumerate(goals)),
        parameters=MappingProxyType(reader.numbers(data.get("parameters", {}), "parameters")),
        guess=guess, solver=solver)


def load_problem(path: str | Path) -> OptimalControlProblem:
    """Read and check the problem file ``path`` (paths in it are relative to its directory)."""
    path = Path(path)
    text = read_text(path, "problem file", "", str(path))
    return parse_problem(text, str(path), path.parent)
