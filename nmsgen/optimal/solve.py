"""Solving a transcribed problem with IPOPT (CasADi ``nlpsol``), from an initial guess, and the
forward simulation of the optimal controls.

The guess is a straight line (states from the initial to the final conditions, controls zero or
the guess's constant inputs), a forward simulation under constant controls, or a previous
solution (``solution.csv`` and ``controls.csv`` of an ``nmsgen optimize`` output, interpolated
onto the mesh in normalised time).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from ..compiled import CompiledModel
from ..pipeline import build
from ..simulate import simulate
from .problem import OptimalControlProblem, ProblemError, check_against_model, read_trajectory_csv
from .transcription import Transcription, check_conditions, control_bounds, state_bounds, transcribe


@dataclass(frozen=True, eq=False)
class Solution:
    """An optimal control problem's solution at the collocation nodes.

    ``times`` (s) of the nodes; ``states`` (nodes × states, the model's state order);
    ``controls`` (nodes × controls, named by ``control_names``; at a Hermite–Simpson midpoint
    the mean of its neighbours); ``objective`` and its ``terms`` (one per goal, in order);
    IPOPT's ``status`` text, ``success``, ``iterations``; ``solve_time`` (s, IPOPT) and
    ``build_time`` (s, transcription and solver set-up); ``max_violation`` the largest
    constraint violation (bounds included)."""

    problem: OptimalControlProblem
    model: CompiledModel
    parameters: np.ndarray
    control_names: tuple[str, ...]
    times: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    objective: float
    terms: tuple[float, ...]
    status: str
    success: bool
    iterations: int
    solve_time: float
    build_time: float
    max_violation: float

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def inputs(self) -> np.ndarray:
        """The full input vector of the model at every node (nodes × inputs)."""
        full = np.zeros((len(self.times), len(self.model.inputs)))
        for k, name in enumerate(self.control_names):
            full[:, self.model.inputs.index(name)] = self.controls[:, k]
        return full


def _guess_duration(problem: OptimalControlProblem) -> float:
    if problem.duration is not None:
        return problem.duration
    low, high = problem.duration_bounds
    return 0.5 * (low + high)


def _clip(values: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    return np.minimum(np.maximum(values, low[:, None]), high[:, None])


def _line_guess(transcription: Transcription) -> tuple[np.ndarray, np.ndarray]:
    problem, model = transcription.problem, transcription.model
    start = np.array(model.initial_state, dtype=float)
    for name, value in problem.initial.items():
        if name in model.state_names:
            start[model.state_names.index(name)] = value
    end = start.copy()
    for name, value in problem.final.items():
        if name in model.state_names:
            end[model.state_names.index(name)] = value
    tau = transcription.node_times
    states = start[:, None] + (end - start)[:, None] * tau[None, :]
    controls = np.zeros((len(transcription.controls), problem.intervals + 1))
    for name, value in problem.guess.inputs.items():
        controls[transcription.controls.index(name), :] = value
    return states, controls


def _simulation_guess(transcription: Transcription, parameters: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    problem, model = transcription.problem, transcription.model
    states, controls = _line_guess(transcription)
    duration = _guess_duration(problem)
    trajectory = simulate(model, duration, duration / (transcription.n_nodes - 1), x0=states[:, 0],
                          inputs=dict(problem.guess.inputs), parameters=parameters, rtol=1e-8, atol=1e-8)
    return trajectory.states.T, controls


def _file_guess(transcription: Transcription) -> tuple[np.ndarray, np.ndarray]:
    problem, model = transcription.problem, transcription.model
    path = Path(problem.guess.file)
    solution = path / "solution.csv" if path.is_dir() else path
    header, table = read_trajectory_csv(solution, problem.file, "guess.file")
    states, controls = _line_guess(transcription)
    tau = transcription.node_times
    mesh_tau = tau[transcription.mesh_nodes]
    own = table[:, 0] / table[-1, 0]
    for k, name in enumerate(model.state_names):
        if name in header:
            states[k] = np.interp(tau, own, table[:, 1 + header.index(name)])
    control_file = solution.parent / "controls.csv"
    if control_file.is_file():
        control_header, control_table = read_trajectory_csv(control_file, problem.file, "guess.file")
        times = control_table[:, 0] / control_table[-1, 0]
        for k, name in enumerate(transcription.controls):
            if name in control_header:
                controls[k] = np.interp(mesh_tau, times, control_table[:, 1 + control_header.index(name)])
    return states, controls


def initial_guess(transcription: Transcription, parameters: np.ndarray) -> np.ndarray:
    """The NLP's starting point for the problem's guess kind, clipped to the bounds."""
    problem, model = transcription.problem, transcription.model
    kind = problem.guess.kind
    states, controls = (_line_guess(transcription) if kind == "line" else
                        _simulation_guess(transcription, parameters) if kind == "simulation" else
                        _file_guess(transcription))
    states = _clip(states, *state_bounds(problem, model))
    controls = _clip(controls, *control_bounds(problem, model, transcription.controls))
    duration = _guess_duration(problem)
    accelerations = np.zeros((model.n_coordinates, transcription.n_nodes if problem.dynamics == "implicit" else 0))
    if problem.dynamics == "implicit":
        speeds = states[model.n_coordinates:2 * model.n_coordinates]
        accelerations = np.gradient(speeds, transcription.node_times * duration, axis=1)
    return transcription.pack(duration, states, controls, accelerations)


def solver_options(problem: OptimalControlProblem) -> dict:
    """CasADi/IPOPT options of ``problem.solver``."""
    options = problem.solver
    ipopt = {"tol": options.tolerance, "constr_viol_tol": options.tolerance,
             "max_iter": options.max_iterations, "print_level": options.print_level,
             "hessian_approximation": "exact" if options.hessian == "exact" else "limited-memory"}
    ipopt["sb"] = "yes"  # no banner
    return {"ipopt": ipopt, "print_time": False, "error_on_fail": False}


def solve(problem: OptimalControlProblem, model: CompiledModel | None = None) -> Solution:
    """Solve ``problem`` on ``model`` (default: its spec built with :func:`nmsgen.build`)."""
    if model is None:
        if problem.model is None:
            raise ProblemError(problem.file, "model", "missing: give the model spec's path or a compiled model")
        model = build(problem.model)
    check_against_model(problem, model)
    check_conditions(problem, model)
    parameters = model.parameter_vector(dict(problem.parameters)) if model.takes_parameters else np.zeros(0)
    start = time.perf_counter()
    transcription = transcribe(problem, model, parameters)
    solver = ca.nlpsol("optimal_control", "ipopt", transcription.nlp, solver_options(problem))
    guess = initial_guess(transcription, parameters)
    built = time.perf_counter()
    result = solver(x0=guess, lbx=transcription.lbx, ubx=transcription.ubx,
                    lbg=transcription.lbg, ubg=transcription.ubg)
    solved = time.perf_counter()
    stats = solver.stats()
    w = np.array(result["x"]).ravel()
    g = np.array(result["g"]).ravel()
    violation = max(float(np.max(np.maximum(transcription.lbg - g, g - transcription.ubg), initial=0.0)),
                    float(np.max(np.maximum(transcription.lbx - w, w - transcription.ubx), initial=0.0)))
    duration, X, U, _ = (np.array(v) for v in transcription.unpack(w))
    controls = U
    if problem.scheme == "hermite_simpson":
        controls = np.empty((U.shape[0], transcription.n_nodes))
        controls[:, 0::2] = U
        controls[:, 1::2] = (U[:, :-1] + U[:, 1:]) / 2
    return Solution(
        problem=problem, model=model, parameters=parameters, control_names=transcription.controls,
        times=float(duration.item()) * transcription.node_times, states=X.T, controls=controls.T,
        objective=float(result["f"]), terms=tuple(np.array(transcription.objective_terms(w)).ravel().tolist()),
        status=str(stats["return_status"]), success=bool(stats["success"]), iterations=int(stats["iter_count"]),
        solve_time=solved - built, build_time=built - start, max_violation=violation)


@dataclass(frozen=True)
class Replay:
    """The optimal controls simulated forward from the solution's initial state (CVODES): the
    states at the solution's nodes and the largest difference from the solution per state."""

    states: np.ndarray
    drift: dict[str, float]

    @property
    def largest(self) -> float:
        return max(self.drift.values())


def replay(solution: Solution, substeps: int = 10, rtol: float = 1e-10) -> Replay:
    """Simulate the solution's controls (linear between nodes, sampled piecewise constant at
    ``substeps`` midpoints per node interval) with :func:`nmsgen.simulate` from its first state."""
    model, times = solution.model, solution.times
    fine = np.linspace(0.0, solution.duration, (len(times) - 1) * substeps + 1)
    mids = 0.5 * (fine[:-1] + fine[1:])
    # IPOPT may leave a control outside its bounds by its bound relaxation (~1e-8 relative): an
    # excitation of −1e-9, which the model refuses; the replay drives the controls clipped back.
    low, high = control_bounds(solution.problem, model, solution.control_names)
    controls = np.clip(solution.controls, low, high)
    schedule = {name: [(float(t), float(np.interp(m, times, controls[:, k])))
                       for t, m in zip(fine[:-1], mids)]
                for k, name in enumerate(solution.control_names)}
    trajectory = simulate(model, solution.duration, solution.duration / (len(times) - 1), x0=solution.states[0],
                          inputs=schedule, parameters=solution.parameters if model.takes_parameters else None,
                          rtol=rtol, atol=rtol)
    states = trajectory.states
    drift = {name: float(np.abs(states[:, k] - solution.states[:, k]).max()) for k, name in enumerate(model.state_names)}
    return Replay(states=states, drift=drift)
