"""Stage 5: integrate a compiled model over time, inside CasADi, singly or in batches.

Inputs are piecewise constant. A schedule maps an input name to either a constant or a list of
``(switch_time, value)`` pairs: the input is 0 until the first switch time and then holds each
value from its switch time on, e.g. a 2000 N hand force for 10 ms is
``{"recoil.x": [(0.0, -2000.0), (0.01, 0.0)]}``. Integration intervals are cut at every switch
time, so a switch is never smeared over a step.

Methods: ``"cvodes"`` (SUNDIALS CVODES, BDF, error-controlled: ``rtol``, ``atol``) and ``"rk4"``
(classical Runge–Kutta, fixed step at most ``step``; each interval between output and switch
times is divided into equal steps). The whole simulation is one CasADi function; batches are
that function mapped over the batch on ``threads`` threads.
"""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Mapping, Sequence, Union

import casadi as ca
import numpy as np

from .compiled import CompiledModel
from .errors import ModelError

Schedule = Mapping[str, Union[float, Sequence[tuple[float, float]]]]

_TIME_TOLERANCE = 1e-12

#: Simulation functions already built, per model: building CVODES or RK4 loops costs
#: milliseconds, calling them again costs only the integration.
_CACHE: "weakref.WeakKeyDictionary[CompiledModel, dict]" = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class Trajectory:
    """States of one simulation on its output grid: ``states[k]`` is x at ``time[k]``."""

    model: CompiledModel
    time: np.ndarray
    states: np.ndarray
    parameters: np.ndarray | None

    @property
    def angles(self) -> np.ndarray:
        return self.states[:, : self.model.n_coordinates]

    @property
    def speeds(self) -> np.ndarray:
        n = self.model.n_coordinates
        return self.states[:, n:2 * n]

    @property
    def muscle_states(self) -> np.ndarray:
        """The muscle states (``model.muscle_states``, SI units), shape (T, n_muscle_states)."""
        return self.states[:, 2 * self.model.n_coordinates:]

    def point_path(self, name: str) -> np.ndarray:
        """World positions (m) of named point ``name`` at every output time, shape (T, 2), or (T, 3)
        in spatial models."""
        return np.array([self.model.point(name, x, self.parameters)[0] for x in self.states])


def output_times(duration: float, output_step: float) -> np.ndarray:
    """0, output_step, ..., duration (duration must be a whole number of output steps)."""
    if duration <= 0 or output_step <= 0:
        raise ModelError(f"duration and output step must be positive, got {duration} and {output_step}")
    count = round(duration / output_step)
    if abs(count * output_step - duration) > 1e-9 * max(1.0, duration):
        raise ModelError(f"duration {duration} s is not a whole number of output steps of {output_step} s")
    return np.linspace(0.0, duration, count + 1)


def _switch_times(model: CompiledModel, schedule: Schedule | None, duration: float) -> set[float]:
    times: set[float] = set()
    for name, value in (schedule or {}).items():
        model.input_index(name)
        if isinstance(value, (int, float)):
            model.check_input(name, value)
            continue
        previous = -math.inf
        for switch, level in value:
            model.check_input(name, level)
            if switch < previous:
                raise ModelError(f"input '{name}': switch times must increase, got {switch} after {previous}")
            previous = switch
            if 0.0 < switch < duration:
                times.add(float(switch))
    return times


def _input_value(value, start: float, end: float) -> float:
    """Value of one scheduled input on the interval (start, end), which no switch time cuts."""
    if isinstance(value, (int, float)):
        return float(value)
    current = 0.0
    midpoint = 0.5 * (start + end)
    for switch, level in value:
        if switch <= midpoint:
            current = float(level)
    return current


def _grid(outputs: np.ndarray, switches: set[float]) -> np.ndarray:
    points = sorted(set(outputs.tolist()) | switches)
    merged = [points[0]]
    for t in points[1:]:
        if t - merged[-1] > _TIME_TOLERANCE:
            merged.append(t)
    return np.array(merged)


def _input_matrix(model: CompiledModel, schedule: Schedule | None, grid: np.ndarray) -> np.ndarray:
    """Inputs on each grid interval: column k holds r on (grid[k], grid[k+1])."""
    matrix = np.zeros((len(model.inputs), len(grid) - 1))
    for name, value in (schedule or {}).items():
        row = model.input_index(name)
        for k in range(len(grid) - 1):
            matrix[row, k] = _input_value(value, grid[k], grid[k + 1])
    return matrix


def _dae(model: CompiledModel):
    x = ca.MX.sym("x", model.n_states)
    r = ca.MX.sym("r", len(model.inputs))
    dynamics = model.functions["forward_dynamics"]
    if model.takes_parameters:
        p = ca.MX.sym("p", len(model.parameters))
        return x, r, p, dynamics(x, r, p)
    return x, r, None, dynamics(x, r)


def _cvodes_function(model: CompiledModel, grid: np.ndarray, breaks: set[float], rtol: float, atol: float
                     ) -> ca.Function:
    """One CVODES integrator per stretch of constant input: each switch restarts the solver, so
    its step-size history never straddles a discontinuity."""
    x, r, p, xdot = _dae(model)
    dae = {"x": x, "u": r, "ode": xdot}
    if p is not None:
        dae["p"] = p
    options = {"abstol": atol, "reltol": rtol, "max_num_steps": 1_000_000,
               # Expand the right-hand side into one SX graph: no MX call overhead per evaluation, and
               # the Jacobian CVODES factorises is built in SX too (about 2x faster for muscle models).
               "expand": model.functions["forward_dynamics"].is_a("SXFunction")}
    x0 = ca.MX.sym("x0", model.n_states)
    inputs = ca.MX.sym("inputs", len(model.inputs), len(grid) - 1)
    parameters = ca.MX.sym("parameters", len(model.parameters)) if p is not None else None
    cuts = [0] + [k for k in range(1, len(grid) - 1) if grid[k] in breaks] + [len(grid) - 1]
    current, columns = x0, [x0]
    for index, (first, last) in enumerate(zip(cuts, cuts[1:])):
        times = [float(t) for t in grid[first + 1:last + 1]]
        integrator = ca.integrator(f"cvodes_{index}", "cvodes", dae, float(grid[first]), times, options)
        arguments = {"x0": current, "u": inputs[:, first]}
        if parameters is not None:
            arguments["p"] = parameters
        states = integrator(**arguments)["xf"]
        columns.append(states)
        current = states[:, -1]
    symbols = [x0, inputs] + ([parameters] if parameters is not None else [])
    return ca.Function("simulation", symbols, [ca.horzcat(*columns)])


def _rk4_step(model: CompiledModel) -> ca.Function:
    """One classical RK4 step ``(x, r[, p], h) -> x⁺``, flattened into one SX function when the
    model's dynamics are SX (so the step is a single straight-line program)."""
    dynamics = model.functions["forward_dynamics"]
    symbol = ca.SX if dynamics.is_a("SXFunction") else ca.MX
    x = symbol.sym("x", model.n_states)
    r = symbol.sym("r", len(model.inputs))
    h = symbol.sym("h")
    extra = [symbol.sym("p", len(model.parameters))] if model.takes_parameters else []
    k1 = dynamics(x, r, *extra)
    k2 = dynamics(x + h / 2 * k1, r, *extra)
    k3 = dynamics(x + h / 2 * k2, r, *extra)
    k4 = dynamics(x + h * k3, r, *extra)
    return ca.Function("rk4_step", [x, r, *extra, h], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])


def _rk4_function(model: CompiledModel, grid: np.ndarray, step: float) -> ca.Function:
    """Fixed-step RK4 over the grid; runs of equal intervals become one ``mapaccum`` loop."""
    rk4_step = _rk4_step(model)
    x0 = ca.MX.sym("x0", model.n_states)
    inputs = ca.MX.sym("inputs", len(model.inputs), len(grid) - 1)
    parameters = [ca.MX.sym("parameters", len(model.parameters))] if model.takes_parameters else []
    lengths = np.diff(grid)
    counts = [max(1, math.ceil(length / step - 1e-9)) for length in lengths]
    interval_functions: dict[tuple[int, float], ca.Function] = {}

    def interval(count: int, length: float) -> ca.Function:
        """(x, r[, p]) -> x after ``count`` steps of ``length / count``."""
        key = (count, float(length))
        if key not in interval_functions:
            x = ca.MX.sym("x", model.n_states)
            r = ca.MX.sym("r", len(model.inputs))
            p = [ca.MX.sym("p", len(model.parameters))] if parameters else []
            trace = rk4_step.mapaccum(f"steps_{len(interval_functions)}", count)(x, r, *p, length / count)
            interval_functions[key] = ca.Function(f"interval_{len(interval_functions)}", [x, r, *p], [trace[:, -1]])
        return interval_functions[key]

    current, columns, k = x0, [x0], 0
    while k < len(lengths):
        run = k
        while run + 1 < len(lengths) and counts[run + 1] == counts[k] and abs(lengths[run + 1] - lengths[k]) < _TIME_TOLERANCE:
            run += 1
        size = run - k + 1
        loop = interval(counts[k], lengths[k]).mapaccum(f"intervals_{k}", size)
        states = loop(current, inputs[:, k:run + 1], *parameters)
        columns.append(states)
        current = states[:, -1]
        k = run + 1
    return ca.Function("simulation", [x0, inputs, *parameters], [ca.horzcat(*columns)])


def simulation_function(model: CompiledModel, grid: np.ndarray, breaks: set[float] = frozenset(),
                        method: str = "cvodes", rtol: float = 1e-10, atol: float = 1e-10, step: float = 1e-4
                        ) -> ca.Function:
    """The CasADi function ``(x0, inputs[, parameters]) -> states`` on ``grid`` (states at every
    grid time, inputs one column per grid interval). ``breaks`` are the grid times at which an
    input may switch."""
    if method == "cvodes":
        return _cvodes_function(model, grid, breaks, rtol, atol)
    if method == "rk4":
        if step <= 0:
            raise ModelError(f"rk4 step must be positive, got {step}")
        return _rk4_function(model, grid, step)
    raise ModelError(f"unknown integration method '{method}'; choose 'cvodes' or 'rk4'")


def simulate(model: CompiledModel, duration: float, output_step: float, x0=None,
             inputs: Schedule | None = None, parameters: Mapping[str, float] | np.ndarray | None = None,
             method: str = "cvodes", rtol: float = 1e-10, atol: float = 1e-10, step: float = 1e-4,
             c_code: bool = False) -> Trajectory:
    """Simulate from ``x0`` (default: the spec's initial state) for ``duration`` seconds; the
    options are those of :func:`simulate_batch`."""
    batch = simulate_batch(model, duration, output_step, None if x0 is None else np.atleast_2d(x0),
                           None if inputs is None else [inputs],
                           None if parameters is None else [parameters], method, rtol, atol, step, threads=1,
                           c_code=c_code)
    return Trajectory(model, batch.time, batch.states[0], None if batch.parameters is None else batch.parameters[0])


@dataclass(frozen=True)
class BatchTrajectory:
    """States of a batch of simulations: ``states[b, k]`` is x of run b at ``time[k]``."""

    model: CompiledModel
    time: np.ndarray
    states: np.ndarray
    parameters: np.ndarray | None

    def __len__(self) -> int:
        return self.states.shape[0]

    def run(self, index: int) -> Trajectory:
        return Trajectory(self.model, self.time, self.states[index],
                          None if self.parameters is None else self.parameters[index])


def simulate_batch(model: CompiledModel, duration: float, output_step: float, x0s=None,
                   inputs: Sequence[Schedule] | None = None,
                   parameters: Sequence[Mapping[str, float] | np.ndarray] | None = None,
                   method: str = "cvodes", rtol: float = 1e-10, atol: float = 1e-10, step: float = 1e-4,
                   threads: int = 2, c_code: bool = False) -> BatchTrajectory:
    """Simulate a batch in one CasADi call mapped over ``threads`` threads.

    ``x0s`` is (B, n_states), ``inputs`` a list of B schedules, ``parameters`` a list of B
    override dicts or parameter vectors; any of them may be ``None`` (defaults) and a length-1
    list is repeated over the batch. With ``c_code`` (RK4 only) the whole simulation loop is
    generated as C, compiled and cached (:mod:`nmsgen.ccode`).
    """
    sizes = {len(a) for a in (x0s, inputs, parameters) if a is not None}
    if len(sizes - {1}) > 1:
        raise ModelError(f"batch inputs have different lengths: {sorted(sizes)}")
    size = max(sizes) if sizes else 1
    outputs = output_times(duration, output_step)
    schedules = list(inputs) if inputs is not None else [None]
    switches: set[float] = set()
    for schedule in schedules:
        switches |= _switch_times(model, schedule, duration)
    grid = _grid(outputs, switches)
    breaks = {t for t in grid.tolist() if any(abs(t - s) <= _TIME_TOLERANCE for s in switches)}
    columns = np.searchsorted(grid, outputs - _TIME_TOLERANCE)

    def repeat(items):
        return items * size if len(items) == 1 else items

    states0 = np.tile(model.initial_state, (size, 1)) if x0s is None else np.asarray(x0s, dtype=float)
    if states0.shape[0] == 1:
        states0 = np.tile(states0, (size, 1))
    if states0.shape[1] != model.n_states:
        raise ModelError(f"initial states need {model.n_states} columns, got {states0.shape[1]}")
    input_blocks = [_input_matrix(model, s, grid) for s in repeat(schedules)]
    if c_code and method != "rk4":
        raise ModelError("c_code needs method='rk4' (CasADi cannot generate C for CVODES)")
    cache = _CACHE.setdefault(model, {})
    key = (tuple(grid.tolist()), tuple(sorted(breaks)), method, rtol, atol, step, c_code)
    if key not in cache:
        function = simulation_function(model, grid, breaks, method, rtol, atol, step)
        if c_code:
            from .ccode import build_library

            function = build_library({"simulation": function}, f"nmsgen_simulation_{model.name}")["simulation"]
        cache[key] = {1: function}
    functions = cache[key]
    mapped_key = (size, max(1, threads))
    if size > 1 and mapped_key not in functions:
        functions[mapped_key] = functions[1].map(size, "thread", max(1, threads))
    mapped = functions[1] if size == 1 else functions[mapped_key]
    arguments = [states0.T, np.hstack(input_blocks)]
    parameter_matrix = None
    if model.takes_parameters:
        items = repeat(list(parameters)) if parameters is not None else [None] * size
        parameter_matrix = np.array([
            model.parameter_vector(item) if item is None or isinstance(item, Mapping) else model.check_parameter_vector(item)
            for item in items
        ])
        arguments.append(parameter_matrix.T)
    elif parameters is not None:
        raise ModelError("this build folded its parameters; compile without folding to vary them")
    result = np.array(mapped(*arguments))
    states = result.reshape(model.n_states, size, len(grid)).transpose(1, 2, 0)[:, columns, :]
    return BatchTrajectory(model, outputs, states, parameter_matrix)
