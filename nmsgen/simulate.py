"""Stage 5: integrate a compiled model over time, inside CasADi, singly or in batches.

Inputs are piecewise constant. A schedule maps an input name to either a constant or a list of
``(switch_time, value)`` pairs: the input is 0 until the first switch time and then holds each
value from its switch time on, e.g. a 2000 N hand force for 10 ms is
``{"recoil.x": [(0.0, -2000.0), (0.01, 0.0)]}``. Integration intervals are cut at every switch
time, so a switch is never smeared over a step.

Methods (the registry :data:`INTEGRATORS`): ``"cvodes"`` (SUNDIALS CVODES, BDF, error-controlled:
``rtol``, ``atol``) and ``"rk4"`` (classical Runge–Kutta, fixed step at most ``step``; each interval
between output and switch times is divided into equal steps). The whole simulation is one CasADi
function; batches are that function mapped over the batch on ``threads`` threads.
"""
from __future__ import annotations

import atexit
import contextlib
import functools
import io
import math
import os
import re
import sys
import tempfile
import threading
import weakref
from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping, Sequence, Union

import casadi as ca
import numpy as np

from .compiled import CompiledModel
from .errors import ModelError, SimulationError
from .stepping import rk4_step

Schedule = Mapping[str, Union[float, Sequence[tuple[float, float]]]]

_TIME_TOLERANCE = 1e-12

#: Work bounds checked before a simulation starts: stored values (runs × output times × states)
#: and RK4 steps per run (a CasADi ``mapaccum`` stores every step's state).
MAX_OUTPUT_VALUES = 10**7
MAX_RK4_STEPS = 10**7
#: CVODES steps per output interval before it gives up (CV_TOO_MUCH_WORK).
CVODES_MAX_STEPS = 1_000_000
#: Relative tolerances below this (≈ 5 machine epsilons) cannot be met in double precision.
MIN_RTOL = 1e-15
#: Diagnosis thresholds: a muscle force beyond this many F0, a state this many times its scale.
RUNAWAY_FORCE = 100.0
RUNAWAY_STATE = 1e6

#: Simulation functions already built, per model: building CVODES or RK4 loops costs
#: milliseconds, calling them again costs only the integration.
_CACHE: "weakref.WeakKeyDictionary[CompiledModel, dict]" = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class Trajectory:
    """States of one simulation on its output grid: ``states[k]`` is x at ``time[k]``;
    ``inputs[k]`` the inputs r in force at ``time[k]`` (from each switch time on; ``None``: zero).

    The muscles' outputs and the named points' positions over time are computed after the
    integration, each by one CasADi call mapped over the output times (cached per trajectory).
    """

    model: CompiledModel
    time: np.ndarray
    states: np.ndarray
    parameters: np.ndarray | None
    inputs: np.ndarray | None = None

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

    @property
    def input_values(self) -> np.ndarray:
        """The inputs r in force at each output time, shape (T, n_inputs) (zeros if not given)."""
        if self.inputs is None:
            return np.zeros((len(self.time), len(self.model.inputs)))
        return self.inputs

    @functools.cached_property
    def _outputs(self) -> np.ndarray:
        """Every muscle output and point coordinate (rows, :func:`_output_layout`'s order) at every
        output time (columns): one call of one function mapped over the times."""
        function = _output_function(self.model)
        count = len(self.time)
        arguments = [self.states.T, self.input_values.T]
        if self.model.takes_parameters:
            p = self.model.parameter_vector() if self.parameters is None else np.asarray(self.parameters, float)
            arguments.append(np.tile(p[:, None], (1, count)))
        return np.asarray(function.map(count)(*arguments)).reshape(-1, count)

    @functools.cached_property
    def muscle_outputs(self) -> Mapping[str, Mapping[str, np.ndarray]]:
        """Every muscle's outputs (``model.muscles[name]``, SI units; units in
        ``model.muscle_schema(name)``) at every output time: ``muscle_outputs[muscle][output]`` has
        shape (T,). They depend on the inputs (activation inputs): a trajectory without ``inputs``
        takes zero inputs."""
        rows = _output_layout(self.model)
        return MappingProxyType({muscle: MappingProxyType({name: self._outputs[rows[(muscle, name)]]
                                                           for name in names})
                                 for muscle, names in self.model.muscles.items()})

    @functools.cached_property
    def point_paths(self) -> Mapping[str, np.ndarray]:
        """World positions (m) of every named point at every output time, shape (T, 2), or (T, 3)
        in spatial models, by point name."""
        rows = _output_layout(self.model)
        return MappingProxyType({name: self._outputs[rows[("point", name)]].T for name in self.model.points})

    def point_path(self, name: str) -> np.ndarray:
        """World positions (m) of named point ``name`` at every output time, shape (T, 2), or (T, 3)
        in spatial models."""
        if name not in self.model.points:
            raise ModelError(f"model '{self.model.name}' has no point '{name}'; "
                             f"points: {', '.join(self.model.points) or 'none'}")
        return self.point_paths[name]


#: Per model: the function of all muscle outputs and point positions, and its row layout.
_OUTPUTS: "weakref.WeakKeyDictionary[CompiledModel, tuple[ca.Function, dict]]" = weakref.WeakKeyDictionary()


def _output_build(model: CompiledModel) -> tuple[ca.Function, dict]:
    """``(x, r[, p]) -> every muscle output and point coordinate`` as one function (one call per
    evaluation instead of one per muscle and point: CasADi's per-call cost dominates), with the
    rows of each: ``(muscle, output) -> row`` and ``("point", name) -> slice``."""
    if model not in _OUTPUTS:
        functions = [model.functions[f"muscle_{m}"] for m in model.muscles] + [
            model.functions[f"point_{p}"] for p in model.points]
        symbol = ca.SX if all(f.is_a("SXFunction") for f in functions) else ca.MX
        x, r = symbol.sym("x", model.n_states), symbol.sym("r", len(model.inputs))
        extra = [symbol.sym("p", len(model.parameters))] if model.takes_parameters else []
        outputs, layout, row = [], {}, 0
        for muscle, names in model.muscles.items():
            values = model.functions[f"muscle_{muscle}"].call([x, r, *extra])
            for name, value in zip(names, values):
                outputs.append(value)
                layout[(muscle, name)] = row
                row += 1
        for point in model.points:
            position = model.functions[f"point_{point}"].call([x, *extra])[0]
            outputs.append(position)
            layout[("point", point)] = slice(row, row + position.shape[0])
            row += position.shape[0]
        output = ca.vertcat(*outputs) if outputs else symbol(0, 1)
        _OUTPUTS[model] = (ca.Function("trajectory_outputs", [x, r, *extra], [output]), layout)
    return _OUTPUTS[model]


def _output_function(model: CompiledModel) -> ca.Function:
    return _output_build(model)[0]


def _output_layout(model: CompiledModel) -> dict:
    return _output_build(model)[1]


def input_history(model: CompiledModel, schedule: Schedule | None, times: np.ndarray) -> np.ndarray:
    """The inputs of ``schedule`` in force at each of ``times`` (each value from its switch time on,
    0 before the first), shape (len(times), n_inputs)."""
    values = np.zeros((len(times), len(model.inputs)))
    for name, value in (schedule or {}).items():
        column = model.input_index(name)
        if isinstance(value, (int, float)):
            values[:, column] = float(value)
            continue
        switches = np.array([float(s) for s, _ in value])
        levels = np.concatenate([[0.0], [float(v) for _, v in value]])
        values[:, column] = levels[np.searchsorted(switches, np.asarray(times) + _TIME_TOLERANCE, side="right")]
    return values


def _finite_positive(name: str, value: float) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or number <= 0:
        raise ModelError(f"{name} must be finite and positive, got {value!r}")
    return number


def check_request(duration: float, output_step: float, n_states: int, runs: int = 1, method: str = "cvodes",
                  rtol: float = 1e-10, atol: float = 1e-10, step: float = 1e-4) -> None:
    """Refuse, before any work, a simulation request whose numbers are not finite and positive,
    whose output would exceed :data:`MAX_OUTPUT_VALUES` values or whose RK4 loop would exceed
    :data:`MAX_RK4_STEPS` steps, or whose tolerances cannot be met. Raises :class:`nmsgen.errors.ModelError`
    naming the argument."""
    duration = _finite_positive("duration", duration)
    output_step = _finite_positive("output_step", output_step)
    settings = integrator(method)
    rows = duration / output_step + 1
    if rows * n_states * runs > MAX_OUTPUT_VALUES:
        raise ModelError(f"output_step {output_step:g} s over duration {duration:g} s gives {rows:.3g} output times "
                         f"x {n_states} states x {runs} runs = {rows * n_states * runs:.3g} values, more than "
                         f"{MAX_OUTPUT_VALUES:.0e}: use a larger output step or a shorter duration")
    settings.check(duration, rtol, atol, step)


def output_times(duration: float, output_step: float) -> np.ndarray:
    """0, output_step, ..., duration (duration must be a whole number of output steps)."""
    duration, output_step = _finite_positive("duration", duration), _finite_positive("output_step", output_step)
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
            if not math.isfinite(switch) or switch < 0:
                raise ModelError(f"input '{name}': switch time {switch!r} must be finite and ≥ 0 (s)")
            model.check_input(name, level)
            if switch <= previous:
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
    options = {"abstol": atol, "reltol": rtol, "max_num_steps": CVODES_MAX_STEPS,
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
    step = rk4_step(lambda c, y: dynamics(y, r, *extra), x, h)
    return ca.Function("rk4_step", [x, r, *extra, h], [step])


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


def _check_cvodes(duration: float, rtol: float, atol: float, step: float) -> None:
    rtol, atol = _finite_positive("rtol", rtol), _finite_positive("atol", atol)
    if rtol < MIN_RTOL:
        raise ModelError(f"rtol {rtol:g} is below {MIN_RTOL:g}: double precision cannot meet it")
    if rtol >= 1:
        raise ModelError(f"rtol {rtol:g} must be below 1 (it is relative)")


def _check_rk4(duration: float, rtol: float, atol: float, step: float) -> None:
    step = _finite_positive("step", step)
    steps = math.ceil(duration / step)
    if steps > MAX_RK4_STEPS:
        raise ModelError(f"step {step:g} s over duration {duration:g} s gives {steps:.3g} RK4 steps, more than "
                         f"{MAX_RK4_STEPS:.0e}: use a larger step, or method cvodes")


def _build_cvodes(model: CompiledModel, grid: np.ndarray, breaks: set[float], rtol: float, atol: float,
                  step: float) -> ca.Function:
    return _cvodes_function(model, grid, breaks, rtol, atol)


def _build_rk4(model: CompiledModel, grid: np.ndarray, breaks: set[float], rtol: float, atol: float,
               step: float) -> ca.Function:
    if step <= 0:
        raise ModelError(f"rk4 step must be positive, got {step}")
    return _rk4_function(model, grid, step)


@dataclass(frozen=True)
class Integrator:
    """An integration method. ``build(model, grid, breaks, rtol, atol, step)`` returns the CasADi
    function ``(x0, inputs[, p]) -> states`` on ``grid`` (inputs constant on each interval, a switch
    allowed at each of ``breaks``); ``check(duration, rtol, atol, step)`` refuses its settings before
    any work (:class:`nmsgen.errors.ModelError`); ``c_code`` says whether that function can be
    generated as C; ``description`` is for users."""

    build: Callable[..., ca.Function]
    check: Callable[[float, float, float, float], None]
    c_code: bool
    description: str


#: The integration methods by name (``method=`` of :func:`simulate`, ``--method`` of the CLI). A new
#: method is its build and check functions and one entry here; batches, caching and trajectories
#: work unchanged.
INTEGRATORS: Mapping[str, Integrator] = MappingProxyType({
    "cvodes": Integrator(_build_cvodes, _check_cvodes, c_code=False,
                         description="SUNDIALS CVODES (BDF, error-controlled by rtol and atol), restarted at input switches"),
    "rk4": Integrator(_build_rk4, _check_rk4, c_code=True,
                      description="classical Runge-Kutta, fixed steps no longer than step"),
})


def integrator(method: str) -> Integrator:
    """The registered integration method ``method``, or a :class:`nmsgen.errors.ModelError` naming them."""
    if method not in INTEGRATORS:
        raise ModelError(f"unknown integration method {method!r}; choose {' or '.join(map(repr, INTEGRATORS))}")
    return INTEGRATORS[method]


def simulation_function(model: CompiledModel, grid: np.ndarray, breaks: set[float] = frozenset(),
                        method: str = "cvodes", rtol: float = 1e-10, atol: float = 1e-10, step: float = 1e-4
                        ) -> ca.Function:
    """The CasADi function ``(x0, inputs[, parameters]) -> states`` on ``grid`` (states at every
    grid time, inputs one column per grid interval). ``breaks`` are the grid times at which an
    input may switch."""
    return integrator(method).build(model, grid, breaks, rtol, atol, step)


def simulate(model: CompiledModel, duration: float, output_step: float, x0=None,
             inputs: Schedule | None = None, parameters: Mapping[str, float] | np.ndarray | None = None,
             method: str = "cvodes", rtol: float = 1e-10, atol: float = 1e-10, step: float = 1e-4,
             c_code: bool = False) -> Trajectory:
    """Simulate from ``x0`` (default: the spec's initial state) for ``duration`` seconds; the
    options are those of :func:`nmsgen.simulate.simulate_batch`."""
    batch = simulate_batch(model, duration, output_step, None if x0 is None else np.atleast_2d(x0),
                           None if inputs is None else [inputs],
                           None if parameters is None else [parameters], method, rtol, atol, step, threads=1,
                           c_code=c_code)
    return batch.run(0)


@dataclass(frozen=True)
class BatchTrajectory:
    """States of a batch of simulations: ``states[b, k]`` is x of run b at ``time[k]``."""

    model: CompiledModel
    time: np.ndarray
    states: np.ndarray
    parameters: np.ndarray | None
    inputs: np.ndarray | None = None  # (B, T, n_inputs): the inputs in force at each output time

    def __len__(self) -> int:
        return self.states.shape[0]

    def run(self, index: int) -> Trajectory:
        return Trajectory(self.model, self.time, self.states[index],
                          None if self.parameters is None else self.parameters[index],
                          None if self.inputs is None else self.inputs[index])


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
    check_request(duration, output_step, model.n_states, size, method, rtol, atol, step)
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
    _check_finite("initial state", model.state_names, states0)
    check_clamped(model, states0)
    input_blocks = [_input_matrix(model, s, grid) for s in repeat(schedules)]
    if c_code and not integrator(method).c_code:
        capable = " or ".join(f"method={k!r}" for k, v in INTEGRATORS.items() if v.c_code)
        raise ModelError(f"c_code needs {capable} (CasADi cannot generate C for {method})")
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
        _check_finite("parameter", model.parameters, parameter_matrix)
        arguments.append(parameter_matrix.T)
    elif parameters is not None:
        raise ModelError("this build folded its parameters; compile without folding to vary them")
    failure = _Failure(model, grid, breaks, np.hstack(input_blocks), parameter_matrix, states0, method, rtol, atol, step)
    with _captured_output() as captured:
        try:
            result = np.array(mapped(*arguments))
        except RuntimeError as error:
            failed = str(error) + "\n" + captured.text()
        else:
            failed = None
    if failed is not None:
        raise failure.diagnose(failed)
    captured.replay()
    full = result.reshape(model.n_states, size, len(grid)).transpose(1, 2, 0)
    if not np.all(np.isfinite(full)):
        raise failure.non_finite(full)
    histories = np.array([input_history(model, s, outputs) for s in repeat(schedules)])
    return BatchTrajectory(model, outputs, full[:, columns, :], parameter_matrix, histories)


def _check_finite(what: str, names: Sequence[str], rows: np.ndarray) -> None:
    """Refuse NaN or infinite values in rows of ``what`` (named by ``names``)."""
    bad = np.argwhere(~np.isfinite(rows))
    if len(bad):
        run, column = bad[0]
        where = f" (run {run})" if rows.shape[0] > 1 else ""
        raise ModelError(f"{what} {names[column]} is {rows[run, column]}{where}: it must be finite")


class _Captured:
    """What CasADi and SUNDIALS printed during a ``with _captured_output()`` block: through
    Python's ``sys.stdout``/``sys.stderr`` (CasADi's messages) and to file descriptor 2 (C code);
    complete when the block has ended."""

    def __init__(self) -> None:
        self.out, self.err = io.StringIO(), io.StringIO()
        self.descriptor = ""

    def text(self) -> str:
        return self.out.getvalue() + self.err.getvalue() + self.descriptor

    def replay(self) -> None:
        """Pass what was captured on (a successful run's warnings)."""
        sys.stdout.write(self.out.getvalue())
        sys.stderr.write(self.err.getvalue() + self.descriptor)


#: One capture at a time: the streams it swaps are process-wide; one temporary file, reused.
_CAPTURE_LOCK = threading.RLock()
_CAPTURE_FILES: list = []


def _capture_file():
    if not _CAPTURE_FILES:
        _CAPTURE_FILES.append(tempfile.TemporaryFile())
        atexit.register(_CAPTURE_FILES[0].close)
    return _CAPTURE_FILES[0]


@contextlib.contextmanager
def _captured_output():
    """Capture CasADi's and SUNDIALS' printing for the block (see :class:`_Captured`), so that a
    failure can be read and replaced by one error; call ``replay()`` after the block to keep it."""
    captured = _Captured()
    with _CAPTURE_LOCK:
        stream = _capture_file()
        saved_streams = sys.stdout, sys.stderr
        for handle in saved_streams:
            handle.flush()
        try:
            saved = os.dup(2)
        except OSError:  # no standard error to redirect
            saved = None
        if saved is not None:
            os.dup2(stream.fileno(), 2)
        sys.stdout, sys.stderr = captured.out, captured.err
        try:
            yield captured
        finally:
            sys.stdout, sys.stderr = saved_streams
            if saved is not None:
                os.dup2(saved, 2)
                os.close(saved)
            stream.seek(0)
            captured.descriptor = stream.read().decode("utf-8", "replace")
            stream.seek(0)
            stream.truncate()


_CVODES_CAUSES = {
    "CV_CONV_FAILURE": "the corrector did not converge (the dynamics became singular or non-smooth)",
    "CV_ERR_FAILURE": "the error test failed repeatedly at the smallest step",
    "CV_TOO_MUCH_WORK": "too many steps in one output interval (very stiff or runaway dynamics)",
    "CV_TOO_MUCH_ACC": "the tolerances cannot be met in double precision",
    "CV_FIRST_RHSFUNC_ERR": "the dynamics are not finite at the initial state",
    "CV_RHSFUNC_FAIL": "the dynamics became non-finite",
    "CV_REPTD_RHSFUNC_ERR": "the dynamics became non-finite repeatedly",
    "CV_UNREC_RHSFUNC_ERR": "the dynamics became non-finite",
    "CV_ILL_INPUT": "an invalid integrator input (a tolerance or a state of 0 weight)",
    "CV_LSETUP_FAIL": "the linear solver setup failed (a singular or non-finite Jacobian)",
    "CV_LSOLVE_FAIL": "the linear solver failed (a singular or non-finite Jacobian)",
}


@dataclass(frozen=True)
class _Failure:
    """What a failed simulation needs for its diagnosis: the request, re-run up to the failure."""

    model: CompiledModel
    grid: np.ndarray
    breaks: set[float]
    inputs: np.ndarray          # (n_inputs, runs × intervals)
    parameters: np.ndarray | None
    states0: np.ndarray
    method: str
    rtol: float
    atol: float
    step: float

    def diagnose(self, message: str) -> SimulationError:
        """A :class:`SimulationError` for a CVODES failure whose CasADi message (and captured C
        output) is ``message``: the status, the time reached, the state there and its likely cause."""
        run = 0
        if self.states0.shape[0] > 1:
            run, message = self._failing_run(message)
        status = re.search(r"CV_[A-Z_]+", message)
        status = status.group(0) if status else "an integrator error"
        reached = re.search(r"t = ([-+0-9.eE]+)", message)
        time = 0.0 if status == "CV_FIRST_RHSFUNC_ERR" else float(reached.group(1)) if reached else None
        text = f"the integration (CVODES) failed: {status}, {_CVODES_CAUSES.get(status, 'see the CVODES documentation')}"
        if time is not None:
            text += f", at t = {time:.6g} s"
        if self.states0.shape[0] > 1:
            text += f" (run {run})"
        text += self._describe(run, self._state_before(run, time), message)
        if status in ("CV_TOO_MUCH_ACC", "CV_ILL_INPUT") or self.rtol < 1e-13:
            text += f"; the tolerances (rtol {self.rtol:g}, atol {self.atol:g}) may be too tight"
        return SimulationError(text)

    def non_finite(self, full: np.ndarray) -> SimulationError:
        """A :class:`SimulationError` for states (runs × grid × states) that became NaN or infinite."""
        run, k, column = np.argwhere(~np.isfinite(full))[0]
        text = (f"the integration ({self.method.upper()}) produced non-finite states: {self.model.state_names[column]} is "
                f"{full[run, k, column]} at t = {self.grid[k]:.6g} s")
        if full.shape[0] > 1:
            text += f" (run {run})"
        if self.method == "rk4":
            text += f"; RK4 step {self.step:g} s may be too large for these dynamics (try method cvodes)"
        if k > 0:
            text += self._describe(run, (float(self.grid[k - 1]), full[run, k - 1]), "")
        return SimulationError(text)

    def _run(self, run: int, stop: int) -> np.ndarray:
        """Run ``run`` of the batch alone on the first ``stop`` grid times (raises RuntimeError)."""
        intervals = len(self.grid) - 1
        inputs = self.inputs[:, run * intervals:run * intervals + stop - 1]
        extra = [self.parameters[run]] if self.parameters is not None else []
        grid = self.grid[:stop]
        function = simulation_function(self.model, grid, self.breaks & set(grid.tolist()), self.method,
                                       self.rtol, self.atol, self.step)
        return np.array(function(self.states0[run], inputs, *extra))

    def _failing_run(self, message: str) -> tuple[int, str]:
        """The first run of the batch that fails alone, and its failure message."""
        for run in range(self.states0.shape[0]):
            with _captured_output() as captured:
                try:
                    self._run(run, len(self.grid))
                except RuntimeError as error:
                    failed = str(error)
                else:
                    failed = None
            if failed is not None:
                return run, failed + "\n" + captured.text()
        return 0, message

    def _state_before(self, run: int, time: float | None) -> tuple[float, np.ndarray] | None:
        """``(t, x)`` of run ``run`` at the last grid time before ``time`` (re-integrated; ``None``
        when the time is unknown or that fails too)."""
        if time is None:
            return None
        stop = int(np.searchsorted(self.grid, time, side="left"))
        if stop < 2:
            return 0.0, self.states0[run]
        with _captured_output():
            try:
                states = self._run(run, stop)
            except RuntimeError:
                return None
        return float(self.grid[stop - 1]), states[:, -1]

    def _describe(self, run: int, last: tuple[float, np.ndarray] | None, message: str) -> str:
        """The first non-finite or runaway state and the likely causes at ``last = (time, state)``."""
        model = self.model
        text = ""
        rows = re.findall(r"Inf detected for output ode, at \(row (\d+)|NaN detected for output ode, at \(row (\d+)", message)
        if rows:
            index = int(next(r for r in rows[0] if r))
            if index < model.n_states:
                text += f"; d({model.state_names[index]})/dt became non-finite"
        if last is None:
            return text
        time, state = last
        scale = np.maximum(1.0, np.abs(self.states0[run]))
        runaway = [model.state_names[i] for i in np.nonzero(np.abs(state) > RUNAWAY_STATE * scale)[0]]
        if runaway:
            text += f"; {runaway[0]} ran away ({state[model.state_names.index(runaway[0])]:.3g} at {time:.6g} s)"
        parameters = self.parameters[run] if self.parameters is not None else None
        causes = _likely_causes(model, state, parameters)
        if causes:
            text += f"; at t = {time:.6g} s: " + ", ".join(causes)
        return text


def _parameter(model: CompiledModel, values: np.ndarray | None, name: str) -> float | None:
    if name not in model.parameters:
        return None
    source = values if values is not None else model.folded_parameters
    return float(source[model.parameters.index(name)]) if source is not None else None


def _likely_causes(model: CompiledModel, state: np.ndarray, parameters: np.ndarray | None) -> list[str]:
    """Non-physical muscle states at ``state``: a fascicle or path length ≤ 0, a force beyond
    :data:`RUNAWAY_FORCE` F0 (a junction mass ≤ 0 is refused by the parameter rules before a run)."""
    causes = []
    if not np.all(np.isfinite(state)):
        return causes
    r = np.zeros(len(model.inputs))
    for muscle in model.muscles:
        with _captured_output():
            try:
                values = model.muscle(muscle, state, r, parameters)
            except RuntimeError:
                continue
        for length in ("fascicle_length", "path_length"):
            if length in values and values[length] <= 0:
                causes.append(f"{muscle} {length.replace('_', ' ')} {values[length]:.4g} m ≤ 0")
        force, f0 = values.get("force"), _parameter(model, parameters, f"{muscle}.max_isometric_force")
        if force is not None and f0 and abs(force) > RUNAWAY_FORCE * f0:
            causes.append(f"{muscle} force {force:.4g} N > {RUNAWAY_FORCE:g} F0")
    return causes


#: OpenSim's tolerance on a clamped coordinate's default value (SimTK::SqrtEps).
CLAMP_TOLERANCE = 1.4901161193847656e-08


def check_clamped(model: CompiledModel, states) -> None:
    """Raise :class:`~nmsgen.errors.ModelError` when a clamped coordinate (OpenSim's ``clamped``)
    starts outside its range in any row of ``states`` (runs × states). OpenSim refuses such a
    default value and clamps a value when it is set or the model assembled, but its forward
    dynamics does not enforce the range; nmsgen clamps nothing, so it refuses the start."""
    states = np.atleast_2d(states)
    for name in model.clamped:
        index = model.coordinates.index(name)
        low, high = model.joint_ranges[index]
        outside = np.nonzero((states[:, index] < low - CLAMP_TOLERANCE) | (states[:, index] > high + CLAMP_TOLERANCE))[0]
        if len(outside):
            run = f" (run {outside[0]})" if states.shape[0] > 1 else ""
            unit = "m" if name in model.translations else "rad"
            raise ModelError(f"initial state{run}: {name} = {states[outside[0], index]:g} {unit} lies outside its clamped "
                             f"range [{low:g}, {high:g}] {unit}; nmsgen does not clamp it (OpenSim clamps only when a "
                             "value is set or the model assembled, not in forward dynamics): start inside the range")


def trajectory_warnings(trajectory: Trajectory, inputs: Schedule | None = None,
                        unlimited: Sequence[str] | None = None) -> list[str]:
    """One line per non-physical result of a finished run: each muscle whose fascicle or path
    length reaches ≤ 0 (first time and value, m), and each coordinate in ``unlimited`` (default:
    all with a range) that leaves its range of motion (first time and angle, deg; a translation's
    distance in m)."""
    model, time, states = trajectory.model, trajectory.time, trajectory.states
    lines = []
    for index, name in enumerate(model.coordinates):
        bounds = model.joint_ranges[index]
        if bounds is None or (unlimited is not None and name not in unlimited):
            continue
        outside = np.nonzero((states[:, index] < bounds[0] - 1e-9) | (states[:, index] > bounds[1] + 1e-9))[0]
        if len(outside):
            k = outside[0]
            if name in model.translations:  # a distance (m), its limit a force
                lines.append(f"{name} leaves its range [{bounds[0]:g}, {bounds[1]:g}] m at t = {time[k]:.6g} s "
                             f"({states[k, index]:.4g} m); it has no limit force")
                continue
            lines.append(f"{name} leaves its range of motion [{math.degrees(bounds[0]):g}, {math.degrees(bounds[1]):g}] deg "
                         f"at t = {time[k]:.6g} s ({math.degrees(states[k, index]):.4g} deg); it has no limit torque"
                         + ("; clamped, but nothing clamps it during a run (as in OpenSim's forward dynamics)"
                            if name in model.clamped else ""))
    if not model.muscles:
        return lines
    r = np.column_stack([model.input_vector(_inputs_at(inputs, t)) for t in time])
    extra = [np.tile(np.asarray(trajectory.parameters)[:, None], (1, len(time)))] if model.takes_parameters else []
    for muscle, names in model.muscles.items():
        values = model.functions[f"muscle_{muscle}"].map(len(time))(states.T, r, *extra)
        for length in ("fascicle_length", "path_length"):
            if length not in names:
                continue
            series = np.asarray(values[names.index(length)]).ravel()
            bad = np.nonzero(series <= 0)[0]
            if len(bad):
                k = bad[0]
                lines.append(f"{muscle} {length.replace('_', ' ')} is {series[k]:.4g} m (≤ 0, not physical) at "
                             f"t = {time[k]:.6g} s")
    return lines


def _inputs_at(schedule: Schedule | None, t: float) -> dict[str, float]:
    """The scheduled input values in force at time ``t`` (from each switch time on)."""
    values = {}
    for name, value in (schedule or {}).items():
        if isinstance(value, (int, float)):
            values[name] = float(value)
        else:
            values[name] = next((float(v) for s, v in reversed(list(value)) if s <= t + _TIME_TOLERANCE), 0.0)
    return values
