"""Delay-differential equations integrated exactly: fixed-step RK4 with a history buffer.

A reflex loop makes the rate depend on the state one loop delay τ ago: ``ẋ(t) = f(x(t),
x(t − τ_1), ..., x(t − τ_J), r(t))``. :func:`rk4_delayed` integrates it with the classical RK4
on a grid whose step h divides every delay (τ_j = m_j h, m_j ≥ 1), so ``x(t_n − τ_j)`` and
``x(t_n + h − τ_j)`` are stored step values; the midpoint stages need ``x`` half a step between
two stored values, which the cubic Hermite interpolant of the two values and their derivatives
gives to O(h⁴). The method is therefore of order 4 (``tests/simulate/test_delayed.py`` measures
it on ``x' = −k x(t − τ)`` against its piecewise-polynomial solution). Before t = 0 the history
is constant, ``x(t) = x(0)`` (the model at rest, as the studies start it). The derivative used at
the right end of an interval is that interval's own (with its inputs), so an input switch on a
grid point does not smear the interpolation. No Padé approximation is involved.

:func:`simulate_reflexes` runs a compiled model with the reflex pathways of its spec
(:class:`nmsgen.spec.reflexes.Reflex`): each target's driven input (excitation or firing rate)
is its descending command plus ``Σ gain · max(0, afferent(x(t − delay)) − threshold)``,
excitations clipped to [0, 1] and firing rates at 0; the afferents are the muscles' sensor
outputs (:mod:`nmsgen.reflexes.sensors`). The right-hand side is one CasADi function, mapped
over the batch; the step loop is NumPy.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping, Sequence

import casadi as ca
import numpy as np

from .compiled import CompiledModel
from .errors import ModelError
from .simulate import BatchTrajectory, Schedule, Trajectory, check_request, output_times
from .stepping import rk4_step

#: The most values the history buffer may hold (states and their derivatives at every step of
#: every run; 8 bytes each, twice): about 1.6 GB.
MAX_HISTORY_VALUES = 10**8

#: Inputs a reflex can drive, by suffix, and whether they are excitations (clipped to [0, 1]).
DRIVEN_INPUTS = {"excitation": True, "firing_rate": False}

#: Delayed right-hand side: (interval n, stage fraction c in {0, 1/2, 1}, x, [x(t − τ_j)]) -> ẋ.
DelayedRate = Callable[[int, float, np.ndarray, list], np.ndarray]


def steps_of(duration: float, step: float, what: str) -> int:
    """``duration`` as a whole number of steps ``step``; a :class:`~nmsgen.errors.ModelError`
    naming ``what`` otherwise."""
    count = round(duration / step)
    if count < 1 or abs(count * step - duration) > 1e-9 * max(duration, step):
        raise ModelError(f"{what} ({duration:g} s) must be a whole, positive number of steps of {step:g} s")
    return count


def rk4_delayed(rate: DelayedRate, x0: np.ndarray, lags: Sequence[int], step: float, steps: int,
                switches: Sequence[int] = ()) -> np.ndarray:
    """States at every step, shape (steps + 1, *x0.shape), of ``ẋ = rate(n, c, x, delayed)``
    with ``delayed[j] = x(t − lags[j] step)`` (constant history ``x0`` before t = 0).

    ``switches`` are the intervals at whose start the inputs change (their left neighbours get
    their own right-end derivative for the interpolation)."""
    if any(lag < 1 for lag in lags):
        raise ModelError(f"every delay must be at least one step ({step:g} s), got lags {list(lags)}")
    x0 = np.asarray(x0, dtype=float)
    states = np.empty((steps + 1,) + x0.shape)
    starts = np.empty_like(states)   # derivative at each interval's start (k1)
    ends: dict[int, np.ndarray] = {}  # derivative at an interval's end, where the next one switches inputs
    states[0] = x0
    changed = {s - 1 for s in switches}

    def at(index: int) -> np.ndarray:
        return x0 if index < 0 else states[index]

    def midpoint(index: int) -> np.ndarray:
        """x half a step after step ``index`` (cubic Hermite)."""
        if index < 0:
            return x0
        right = ends.get(index, starts[index + 1])
        return 0.5 * (states[index] + states[index + 1]) + step / 8 * (starts[index] - right)

    def delayed(n: int, c: float) -> list:
        if c == 0.5:
            return [midpoint(n - lag) for lag in lags]
        return [at(n - lag + int(c)) for lag in lags]

    for n in range(steps):
        x = states[n]
        starts[n] = rate(n, 0.0, x, delayed(n, 0.0))  # k1, before the stages that may interpolate with it
        states[n + 1] = rk4_step(lambda c, y: rate(n, c, y, delayed(n, c)), x, step, k1=starts[n])
        if n in changed:
            ends[n] = rate(n, 1.0, states[n + 1], delayed(n, 1.0))
        if not np.all(np.isfinite(states[n + 1])):
            raise ModelError(f"the delayed integration is not finite after t = {(n + 1) * step:g} s; "
                             "use a smaller step (a stiff model) or check the reflex gains")
    return states


def reflex_rate_function(model: CompiledModel, reflexes: Sequence) -> tuple[ca.Function, tuple[float, ...]]:
    """The CasADi function ``(x, x(t − τ_1), ..., x(t − τ_J), r, [p,] gains, thresholds) -> ẋ`` of
    ``model`` with ``reflexes`` (gains and thresholds one per reflex), and the distinct delays
    τ_j (s) in that order."""
    delays = tuple(sorted({r.delay for r in reflexes}))
    n = model.n_states
    x = ca.MX.sym("x", n)
    lagged = [ca.MX.sym(f"x_lag{j}", n) for j in range(len(delays))]
    r = ca.MX.sym("r", len(model.inputs))
    p = [ca.MX.sym("p", len(model.parameters))] if model.takes_parameters else []
    gains, thresholds = ca.MX.sym("gains", len(reflexes)), ca.MX.sym("thresholds", len(reflexes))
    drive: dict[int, ca.MX] = {}
    for i, reflex in enumerate(reflexes):
        outputs = model.muscles.get(reflex.muscle, ())
        if reflex.afferent not in outputs:
            raise ModelError(f"reflex '{reflex.name}': model '{model.name}' has no afferent {reflex.signal} "
                             "(build it from a spec whose reflexes sense it)")
        values = model.functions[f"muscle_{reflex.muscle}"](lagged[delays.index(reflex.delay)], r, *p)
        rate = values[outputs.index(reflex.afferent)]
        index = driven_input(model, reflex.target)
        drive[index] = drive.get(index, 0) + gains[i] * ca.fmax(0, rate - thresholds[i])
    entries = []
    for k, name in enumerate(model.inputs):
        if k in drive:
            total = r[k] + drive[k]
            entries.append(ca.fmin(1, ca.fmax(0, total)) if DRIVEN_INPUTS[name.rpartition(".")[2]]
                           else ca.fmax(0, total))
        else:
            entries.append(r[k])
    xdot = model.functions["forward_dynamics"](x, ca.vertcat(*entries), *p)
    function = ca.Function("reflex_rate", [x, *lagged, r, *p, gains, thresholds], [xdot])
    return function.expand(), delays  # one SX graph: several times faster in CasADi's VM


def driven_input(model: CompiledModel, muscle: str) -> int:
    """The index of the input a reflex onto ``muscle`` drives (its excitation or firing rate)."""
    for suffix in DRIVEN_INPUTS:
        if f"{muscle}.{suffix}" in model.inputs:
            return model.inputs.index(f"{muscle}.{suffix}")
    raise ModelError(f"muscle '{muscle}' of model '{model.name}' has no excitation or firing-rate input "
                     "for a reflex to drive (give it first_order or virtual_muscle activation)")


def _input_columns(model: CompiledModel, schedule: Schedule | None, times: np.ndarray) -> np.ndarray:
    """Inputs on each step interval (one column per interval), from a piecewise-constant
    schedule; a switch must fall on a step."""
    columns = np.zeros((len(model.inputs), len(times) - 1))
    middles = 0.5 * (times[:-1] + times[1:])
    step = times[1] - times[0]
    for name, value in (schedule or {}).items():
        row = model.input_index(name)
        if isinstance(value, (int, float)):
            columns[row] = model.check_input(name, value)
            continue
        for switch, level in value:
            if not math.isfinite(switch) or switch < 0:
                raise ModelError(f"input '{name}': switch time {switch!r} must be finite and ≥ 0 (s)")
            if abs(switch / step - round(switch / step)) > 1e-6:
                raise ModelError(f"input '{name}': switch time {switch:g} s is not a whole number of steps "
                                 f"of {step:g} s (a delayed simulation switches inputs on its steps)")
            columns[row, middles > switch] = model.check_input(name, level)
    return columns


def _per_run(what: str, values, defaults: list[float], size: int) -> np.ndarray:
    """(runs × reflexes) ``values``, or the reflexes' own ``defaults`` on every run."""
    matrix = np.tile(defaults, (size, 1)) if values is None else np.asarray(values, dtype=float)
    if matrix.shape != (size, len(defaults)) or not np.all(np.isfinite(matrix)):
        raise ModelError(f"{what} must be finite, of shape ({size}, {len(defaults)}), got {matrix.shape}")
    return matrix


def simulate_reflexes(model: CompiledModel, reflexes: Sequence, duration: float, output_step: float,
                      x0s=None, inputs: Sequence[Schedule] | None = None,
                      parameters: Sequence[Mapping[str, float] | np.ndarray] | None = None,
                      step: float = 1e-4, gains: np.ndarray | None = None,
                      thresholds: np.ndarray | None = None) -> BatchTrajectory:
    """A batch of simulations of ``model`` with ``reflexes`` (the spec's; delays shared by the
    batch), by :func:`rk4_delayed` with ``step`` (s), which must divide ``output_step``, every
    delay and every input switch time.

    ``x0s``, ``inputs`` and ``parameters`` are as in :func:`nmsgen.simulate.simulate_batch` (a
    target's schedule is its descending command); ``gains`` (runs × reflexes) overrides the
    reflexes' gains per run (zero gains give the reflex-free model exactly), ``thresholds``
    (runs × reflexes, imp/s) their thresholds.
    """
    sizes = {len(a) for a in (x0s, inputs, parameters, gains, thresholds) if a is not None}
    if len(sizes - {1}) > 1:
        raise ModelError(f"batch inputs have different lengths: {sorted(sizes)}")
    size = max(sizes) if sizes else 1
    check_request(duration, output_step, model.n_states, size, "rk4", step=step)
    steps = steps_of(duration, step, "duration")
    if (steps + 1) * model.n_states * size > MAX_HISTORY_VALUES:
        raise ModelError(f"{steps} steps x {model.n_states} states x {size} runs = "
                         f"{(steps + 1) * model.n_states * size:.3g} history values, more than "
                         f"{MAX_HISTORY_VALUES:.0e}: use a larger step, fewer runs or a shorter duration")
    every = steps_of(output_step, step, "output_step")
    lags_of = {r.delay: steps_of(r.delay, step, f"reflex '{r.name}' delay") for r in reflexes}
    function, delays = reflex_rate_function(model, reflexes)
    times = np.linspace(0.0, duration, steps + 1)

    def repeat(items):
        return list(items) * size if len(items) == 1 else list(items)

    states0 = np.tile(model.initial_state, (size, 1)) if x0s is None else np.asarray(x0s, dtype=float)
    if states0.shape[0] == 1:
        states0 = np.tile(states0, (size, 1))
    if states0.shape != (size, model.n_states):
        raise ModelError(f"initial states need shape ({size}, {model.n_states}), got {states0.shape}")
    columns = np.stack([_input_columns(model, s, times) for s in repeat(inputs or [None])], axis=-1)
    extra, parameter_matrix = [], None
    if model.takes_parameters:
        items = repeat(parameters) if parameters is not None else [None] * size
        parameter_matrix = np.array([model.parameter_vector(item) if item is None or isinstance(item, Mapping)
                                     else model.check_parameter_vector(item) for item in items])
        extra = [parameter_matrix.T]
    elif parameters is not None:
        raise ModelError("this build folded its parameters; compile without folding to vary them")
    gain_matrix = _per_run("gains", gains, [r.gain for r in reflexes], size)
    threshold_matrix = _per_run("thresholds", thresholds, [r.threshold for r in reflexes], size)
    mapped = function.map(size, "thread", 2) if size > 1 else function
    switches = [n for n in range(1, steps) if np.any(columns[:, n] != columns[:, n - 1])]

    # Converting NumPy matrices to CasADi costs more than the evaluation: convert the constant
    # arguments once, and each interval's inputs once per distinct interval.
    constant = [ca.DM(a) for a in extra] + [ca.DM(gain_matrix.T), ca.DM(threshold_matrix.T)]
    input_cache: dict[int, ca.DM] = {}

    def rate(n: int, c: float, x: np.ndarray, lagged: list) -> np.ndarray:
        first = max([s for s in switches if s <= n], default=0)
        if first not in input_cache:
            input_cache[first] = ca.DM(columns[:, first])
        return np.asarray(mapped(x, *lagged, input_cache[first], *constant))

    full = rk4_delayed(rate, states0.T, [lags_of[d] for d in delays], step, steps, switches)
    result = full[::every].transpose(2, 0, 1)
    return BatchTrajectory(model, output_times(duration, output_step), result, parameter_matrix)


def simulate_with_reflexes(model: CompiledModel, reflexes: Sequence, duration: float, output_step: float,
                           x0=None, inputs: Schedule | None = None,
                           parameters: Mapping[str, float] | np.ndarray | None = None,
                           step: float = 1e-4) -> Trajectory:
    """One run of :func:`simulate_reflexes` (the command line's ``simulate`` for a spec with
    reflexes)."""
    batch = simulate_reflexes(model, reflexes, duration, output_step, None if x0 is None else np.atleast_2d(x0),
                              None if inputs is None else [inputs], None if parameters is None else [parameters],
                              step=step)
    return batch.run(0)
