"""Direct collocation of an optimal control problem into a nonlinear program (CasADi MX over SX).

Time is normalised, t = τ T with τ ∈ [0, 1] on a uniform mesh of N intervals (h = T / N). The
decision variables are the states at every node, the controls at the mesh points, the duration
T if it is free and, with implicit dynamics, the accelerations u̇ at every node.

* Trapezoidal: nodes at the N + 1 mesh points; defects x_{k+1} − x_k − h/2 (F_k + F_{k+1}) = 0;
  integrals by the trapezoidal rule.
* Hermite–Simpson (separated form): nodes at the mesh points and the N midpoints; defects
  x_m − (x_k + x_{k+1})/2 − h/8 (F_k − F_{k+1}) = 0 and x_{k+1} − x_k − h/6 (F_k + 4 F_m + F_{k+1}) = 0;
  the control at a midpoint is the mean of its neighbours (as OpenSim Moco's default); integrals
  by Simpson's rule.

The NLP is an MX graph over one vector w = [vec X; vec U; vec A; T] in which an SX function of
one mesh interval (defects, implicit residuals, each goal's quadrature) is mapped over the N
intervals, so CasADi derives it once for all of them.

Explicit dynamics: F = forward_dynamics(x, r). Implicit: F = [u; A; ż] with the accelerations
A as variables and M(q) A − f(q, u, r) = 0 at every node (no factorisation of M inside the NLP);
muscle-state rates ż come from the model's rate equations (the mechanical part is pruned).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..compiled import CompiledModel
from .problem import (
    EffortGoal,
    EndPointGoal,
    FinalTimeGoal,
    OptimalControlProblem,
    PassiveTorqueGoal,
    ProblemError,
    TrackingGoal,
    controls_of,
)


@dataclass(frozen=True, eq=False)
class Transcription:
    """The NLP ``{x, f, g}`` with its bounds, and how to read a solution vector.

    ``node_times`` are the normalised times τ of the state nodes; ``mesh_nodes`` the indices of
    the mesh points among them. ``unpack(w) -> (T, X, U, A)``: duration (s), states
    (n_states × nodes), controls at the mesh points (n_controls × (N + 1)) and accelerations
    (n_coordinates × nodes; empty for explicit dynamics)."""

    problem: OptimalControlProblem
    model: CompiledModel
    controls: tuple[str, ...]
    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    node_times: np.ndarray
    mesh_nodes: np.ndarray
    unpack: ca.Function
    objective_terms: ca.Function

    @property
    def n_nodes(self) -> int:
        return len(self.node_times)

    def pack(self, duration: float, states: np.ndarray, controls: np.ndarray,
             accelerations: np.ndarray) -> np.ndarray:
        """The NLP vector of these values (the inverse of ``unpack``)."""
        parts = [np.asarray(states).ravel(order="F"), np.asarray(controls).ravel(order="F"),
                 np.asarray(accelerations).ravel(order="F")]
        if self.problem.duration is None:
            parts.append([duration])
        return np.concatenate(parts)


def _call(model: CompiledModel, name: str, parameters, *arguments):
    extra = [parameters] if model.takes_parameters else []
    return model.functions[name](*arguments, *extra)


def quadrature_weights(problem: OptimalControlProblem) -> np.ndarray:
    """Weights w_j (in units of h) with ∫ L dt ≈ h Σ w_j L_j over the nodes."""
    n = problem.intervals
    if problem.scheme == "trapezoidal":
        weights = np.ones(n + 1)
        weights[1:-1] = 2.0
        return weights / 2.0
    weights = np.empty(2 * n + 1)
    weights[0::2] = 2.0
    weights[1::2] = 4.0
    weights[0] = weights[-1] = 1.0
    return weights / 6.0


#: The physical range of a muscle state by the end of its name: an activation in [0, 1] (the
#: activation dynamics keep it there from controls in [0, 1]; outside it a muscle pulls with a
#: negative force, De Groote's time constants change sign below −1/3); a De Groote tendon force in
#: OpenSim's [0, 5] F0 (its inverse tendon curve needs F̃_T > −0.2). Without these bounds a free
#: initial muscle state let the optimizer start from a negative activation.
MUSCLE_STATE_RANGES = {".activation": (0.0, 1.0), ".normalized_tendon_force": (0.0, 5.0)}
#: The least activation of a muscle whose tendon state is its force (De Groote's explicit mode,
#: as OpenSim's): its fiber velocity follows from f_V = (F̃_T / cos α − f_PE) / (a f_L), singular at
#: a = 0; near it the tendon's transient is far faster than any mesh (IPOPT met NaN, the replay
#: drifted). OpenSim's Millard muscle's minimum_activation.
EXPLICIT_TENDON_MINIMUM_ACTIVATION = 0.01


def state_bounds(problem: OptimalControlProblem, model: CompiledModel) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on every state: the problem's, else the joint ranges for the angles and
    :data:`MUSCLE_STATE_RANGES` for the muscle states, else none."""
    low = np.full(model.n_states, -np.inf)
    high = np.full(model.n_states, np.inf)
    for j, joint_range in enumerate(model.joint_ranges):
        if joint_range is not None:
            low[j], high[j] = joint_range
    for k, name in enumerate(model.state_names):
        for suffix, (lo, hi) in MUSCLE_STATE_RANGES.items():
            if k >= 2 * model.n_coordinates and name.endswith(suffix):
                low[k], high[k] = lo, hi
        if name.endswith(".activation") and name[:-len("activation")] + "normalized_tendon_force" in model.state_names:
            low[k] = EXPLICIT_TENDON_MINIMUM_ACTIVATION
    for name, (lo, hi) in problem.bounds.items():
        if name in model.state_names:
            k = model.state_names.index(name)
            low[k], high[k] = lo, hi
    return low, high


def check_conditions(problem: OptimalControlProblem, model: CompiledModel) -> None:
    """Refuse an initial or final state outside its bounds (a :class:`nmsgen.optimal.problem.ProblemError` naming it)."""
    low, high = state_bounds(problem, model)
    for table, values in (("initial", problem.initial), ("final", problem.final)):
        for name, value in values.items():
            if name in model.state_names:
                k = model.state_names.index(name)
                if not low[k] <= value <= high[k]:
                    origin = ("its bounds" if name in problem.bounds else
                              "the joint's range (widen it in [bounds])" if k < 2 * model.n_coordinates else
                              "the muscle state's physical range")
                    raise ProblemError(problem.file, f"{table}.{name}",
                                       f"{value:g} is outside {origin}, [{low[k]:g}, {high[k]:g}]")


def control_bounds(problem: OptimalControlProblem, model: CompiledModel,
                   controls: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on the controls: the problem's, else [0, 1] for activations and excitations,
    [0, ∞) for firing rates, none for torques."""
    low, high = np.full(len(controls), -np.inf), np.full(len(controls), np.inf)
    for k, name in enumerate(controls):
        if name.endswith((".activation", ".excitation")):
            low[k], high[k] = 0.0, 1.0
        elif name.endswith(".firing_rate"):
            low[k] = 0.0
        if name in problem.bounds:
            low[k], high[k] = problem.bounds[name]
    return low, high


def _inputs_of(model: CompiledModel, controls: tuple[str, ...], c):
    """The model's full input vector with the ``controls`` taken from ``c`` (the others zero)."""
    select = np.zeros((len(model.inputs), len(controls)))
    for k, name in enumerate(controls):
        select[model.inputs.index(name), k] = 1.0
    return ca.mtimes(ca.DM(select), c) if controls else ca.DM.zeros(len(model.inputs))


def initial_equilibrium(problem: OptimalControlProblem, model: CompiledModel, parameters, x0, r0) -> list:
    """Constraints that start each compliant tendon not given in ``[initial]`` in equilibrium with
    its fiber at zero fiber velocity (the model's ``tendon_equilibrium`` residual, N, and a
    Brown–Scott–Loeb fascicle velocity of zero), as the model's initial state and
    :meth:`nmsgen.compiled.CompiledModel.tendon_equilibrium` do (OpenSim Moco's
    ``MocoInitialForceEquilibriumDGFGoal``, as a constraint). Left free, the tendon state starts
    where the fastest transient of the model (a few ms, far shorter than a mesh interval) pays
    best, which no mesh of that interval resolves: the replay then drifts from the solution."""
    free = [k for k, index in enumerate(model.equilibrium_states) if model.state_names[index] not in problem.initial]
    if not free:
        return []
    residual = _call(model, "tendon_equilibrium", parameters, x0, r0)
    constraints = [residual[k] for k in free]
    for k in free:
        index = model.equilibrium_states[k]
        velocity = model.state_names[index].rpartition(".")[0] + ".fascicle_velocity"
        if velocity in model.state_names and velocity not in problem.initial:
            constraints.append(x0[model.state_names.index(velocity)])
    return constraints


def fixed_states(problem: OptimalControlProblem, model: CompiledModel, nodes: int) -> list[tuple[int, float]]:
    """(index in the NLP vector, value) of each state the initial and final conditions fix.

    A condition on a state is a bound with equal ends, not an equality constraint: IPOPT then
    holds the variable at exactly that value (``fixed_variable_treatment`` = make_parameter). As
    a constraint it was met only to rounding, and a speed of ±1e-16 instead of 0 picked either side
    of a kink at zero velocity (Brown–Scott–Loeb's force–velocity curve), so the derivatives
    changed from one iterate to the next and IPOPT wandered (the floating base's Invalid_Number)."""
    nx = model.n_states
    return [(column * nx + model.state_names.index(name), float(value))
            for values, column in ((problem.initial, 0), (problem.final, nodes - 1))
            for name, value in values.items() if name in model.state_names]


def _node_function(problem: OptimalControlProblem, model: CompiledModel, parameters, controls: tuple[str, ...],
                   references: int) -> ca.Function:
    """``node(x, c, a, ref) -> (F, residual, integrands)`` at one node (CasADi SX): the state rate
    F (explicit: forward dynamics; implicit: [u; a; ż]), the implicit residual M(q) a − f (empty
    for explicit dynamics) and one weighted integrand per goal (zero for the non-integral ones).
    ``c`` are the controls, ``ref`` the tracking references at the node."""
    n, nx = model.n_coordinates, model.n_states
    implicit = problem.dynamics == "implicit"
    x, c = ca.SX.sym("x", nx), ca.SX.sym("c", len(controls))
    a, ref = ca.SX.sym("a", n if implicit else 0), ca.SX.sym("ref", references)
    r = _inputs_of(model, controls, c)
    if implicit:
        rates = _call(model, "forward_dynamics", parameters, x, r)[2 * n:] if nx > 2 * n else ca.SX(0, 1)
        F = ca.vertcat(x[n:2 * n], a, rates)
        residual = ca.mtimes(_call(model, "mass_matrix", parameters, x), a) - _call(model, "forcing", parameters, x, r)
    else:
        F = _call(model, "forward_dynamics", parameters, x, r)
        residual = ca.SX(0, 1)
    integrands, used = [], 0
    for goal in problem.goals:
        if isinstance(goal, EffortGoal):
            chosen = [controls.index(name) for name in (goal.controls or controls)]
            integrands.append(goal.weight * ca.sumsqr(c[chosen]) if chosen else ca.SX(0))
        elif isinstance(goal, TrackingGoal):
            rows = [model.state_names.index(name) for name in goal.columns]
            integrands.append(goal.weight * ca.sumsqr(x[rows] - ref[used:used + len(rows)]))
            used += len(rows)
        elif isinstance(goal, PassiveTorqueGoal):
            integrands.append(goal.weight * ca.sumsqr(_call(model, "generalized_forces", parameters, x, r)[3]))
        else:
            integrands.append(ca.SX(0))
    return ca.Function("node", [x, c, a, ref], [F, residual, ca.vertcat(*integrands)])


def _interval_function(problem: OptimalControlProblem, node: ca.Function) -> ca.Function:
    """``interval(x_a, [x_m,] x_b, c_a, c_b, a_a, [a_m,] a_b, ref_a, [ref_m,] ref_b, h) ->
    (constraints, integrals)`` of one mesh interval (CasADi SX): the collocation defects, the
    implicit residuals at its first node (and midpoint), and each goal's quadrature over it."""
    nx, nc = node.size1_in(0), node.size1_in(1)
    na, nr = node.size1_in(2), node.size1_in(3)
    h = ca.SX.sym("h")
    if problem.scheme == "hermite_simpson":
        xa, xm, xb = (ca.SX.sym(f"x_{k}", nx) for k in "amb")
        ca_, cb = ca.SX.sym("c_a", nc), ca.SX.sym("c_b", nc)
        aa, am, ab = (ca.SX.sym(f"a_{k}", na) for k in "amb")
        ra, rm, rb = (ca.SX.sym(f"ref_{k}", nr) for k in "amb")
        Fa, Ra, La = node(xa, ca_, aa, ra)
        Fm, Rm, Lm = node(xm, (ca_ + cb) / 2, am, rm)
        Fb, _, Lb = node(xb, cb, ab, rb)
        constraints = ca.vertcat(xm - (xa + xb) / 2 - h / 8 * (Fa - Fb), xb - xa - h / 6 * (Fa + 4 * Fm + Fb), Ra, Rm)
        return ca.Function("interval", [xa, xm, xb, ca_, cb, aa, am, ab, ra, rm, rb, h],
                           [constraints, h / 6 * (La + 4 * Lm + Lb)])
    xa, xb = ca.SX.sym("x_a", nx), ca.SX.sym("x_b", nx)
    ca_, cb = ca.SX.sym("c_a", nc), ca.SX.sym("c_b", nc)
    aa, ab = ca.SX.sym("a_a", na), ca.SX.sym("a_b", na)
    ra, rb = ca.SX.sym("ref_a", nr), ca.SX.sym("ref_b", nr)
    Fa, Ra, La = node(xa, ca_, aa, ra)
    Fb, _, Lb = node(xb, cb, ab, rb)
    return ca.Function("interval", [xa, xb, ca_, cb, aa, ab, ra, rb, h],
                       [ca.vertcat(xb - xa - h / 2 * (Fa + Fb), Ra), h / 2 * (La + Lb)])


def transcribe(problem: OptimalControlProblem, model: CompiledModel, parameters: np.ndarray) -> Transcription:
    """The NLP of ``problem`` on ``model`` with the parameter vector ``parameters``.

    One SX function per mesh interval (defects, residuals, quadratures) is mapped over the mesh
    in an MX graph, so CasADi derives its derivatives once for all intervals (fast set-up)."""
    controls = controls_of(problem, model)
    n, nx, nc, N = model.n_coordinates, model.n_states, len(controls), problem.intervals
    hermite = problem.scheme == "hermite_simpson"
    nodes = 2 * N + 1 if hermite else N + 1
    implicit = problem.dynamics == "implicit"
    free_time = problem.duration is None
    p = ca.DM(parameters) if model.takes_parameters else None
    na = n if implicit else 0

    sizes = (nx * nodes, nc * (N + 1), na * nodes, 1 if free_time else 0)
    w = ca.MX.sym("w", sum(sizes))
    offsets = np.cumsum((0,) + sizes)
    X = ca.reshape(w[offsets[0]:offsets[1]], nx, nodes)
    U = ca.reshape(w[offsets[1]:offsets[2]], nc, N + 1)
    A = ca.reshape(w[offsets[2]:offsets[3]], na, nodes)
    T = w[offsets[3]] if free_time else ca.MX(problem.duration)
    h = T / N

    tracking = [goal for goal in problem.goals if isinstance(goal, TrackingGoal)]
    references = sum(len(goal.columns) for goal in tracking)
    node_tau = np.linspace(0.0, 1.0, nodes)
    reference = (np.vstack([goal.reference(problem.duration * node_tau).T for goal in tracking])
                 if tracking else np.zeros((0, nodes)))
    node = _node_function(problem, model, p, controls, references)
    interval = _interval_function(problem, node).map(N)
    step = 2 if hermite else 1

    def at(matrix, first: int):  # columns first, first + step, ... of the N intervals
        return matrix[:, first:first + step * (N - 1) + 1:step]

    hs = ca.repmat(h, 1, N)
    if hermite:
        G, integrals = interval(at(X, 0), at(X, 1), at(X, 2), U[:, :N], U[:, 1:], at(A, 0), at(A, 1), at(A, 2),
                                at(reference, 0), at(reference, 1), at(reference, 2), hs)
    else:
        G, integrals = interval(at(X, 0), at(X, 1), U[:, :N], U[:, 1:], at(A, 0), at(A, 1),
                                at(reference, 0), at(reference, 1), hs)
    constraints = [ca.vec(G)]
    if implicit:  # the residual at the last node (the intervals hold the others)
        constraints.append(node(X[:, -1], U[:, -1], A[:, -1], reference[:, -1])[1])
    constraints += initial_equilibrium(problem, model, p, X[:, 0], _inputs_of(model, controls, U[:, 0]))
    for values, column in ((problem.initial, 0), (problem.final, -1)):
        positions = {}  # point -> its position at this end
        for name, value in values.items():
            if name not in model.state_names:  # a state's value is a bound (fixed_states)
                point, axis = name.rsplit(".", 1)
                if point not in positions:
                    positions[point] = _call(model, f"point_{point}", p, X[:, column])[0]
                constraints.append(positions[point]["xyz".index(axis)] - value)
    g = ca.vertcat(*constraints)

    integral_terms = ca.sum2(integrals)
    terms = []
    for k, goal in enumerate(problem.goals):
        if isinstance(goal, FinalTimeGoal):
            terms.append(goal.weight * T)
        elif isinstance(goal, EndPointGoal):
            position = _call(model, f"point_{goal.point}", p, X[:, -1])[0]
            terms.append(goal.weight * ca.sumsqr(position - ca.DM(goal.target)))
        else:
            terms.append(integral_terms[k])
    objective = sum(terms[1:], terms[0])

    xlow, xhigh = state_bounds(problem, model)
    ulow, uhigh = control_bounds(problem, model, controls)
    lbx = np.concatenate([np.tile(xlow, nodes), np.tile(ulow, N + 1), np.full(na * nodes, -np.inf),
                          [problem.duration_bounds[0]] if free_time else []])
    ubx = np.concatenate([np.tile(xhigh, nodes), np.tile(uhigh, N + 1), np.full(na * nodes, np.inf),
                          [problem.duration_bounds[1]] if free_time else []])
    for k, value in fixed_states(problem, model, nodes):
        lbx[k] = ubx[k] = value
    return Transcription(
        problem=problem, model=model, controls=controls, nlp={"x": w, "f": objective, "g": g},
        lbx=lbx, ubx=ubx, lbg=np.zeros(g.numel()), ubg=np.zeros(g.numel()),
        node_times=node_tau, mesh_nodes=np.arange(0, nodes, step),
        unpack=ca.Function("unpack", [w], [T, X, U, A]),
        objective_terms=ca.Function("objective_terms", [w], [ca.vertcat(*terms)]))
