"""Preflex design: which holding activation pattern of the six-muscle arm best resists the recoil?

Over the activations a (six muscles, 0 ≤ a ≤ 1) that hold the preflex study's posture (static
equilibrium: every generalized force at the initial state vanishes, the condition the study's
patterns A–E satisfy), minimise

    J(a) = E_k[d_k(a)] + λ V(a),

with d_k the hand's distance from its start 100 ms after the study's recoil (2000 N for 10 ms)
in direction k (the study's measure), E_k the mean over a set of directions (the study's three
gun directions, or directions spread evenly around the circle) and V the activated muscle
volume Σ a F0 L0 / σ in the study's unit (:func:`nmsgen.studies.preflex.volume`: the
monoarticulars' F0·L0/σ; volume ∝ PCSA × L0 = F0 L0 / σ with one specific tension σ for all).

The gradient comes through the 100-ms simulation: for set III a fixed-step RK4 of the compiled
dynamics unrolled in CasADi (one SX step folded over the steps, the recoil switched off at a step
boundary), differentiated exactly by CasADi's algorithmic differentiation; for set IV (too stiff
for an explicit step) CVODES with its sensitivities; IPOPT (limited-memory Hessian) solves over
a. The objective's simulation is checked against the study's own simulations of A–E in the report. With tendons (set IV) each path length follows
a as in the study (fascicle at 0.9 L0 in equilibrium with its tendon), written in CasADi so it is
differentiated too.

:func:`run` sweeps λ (log-spaced, each solve warm-started from the previous one, several starts
at every λ) for sets III and IV and both direction sets, and evaluates patterns A–E with the
same objective; :func:`nmsgen.studies.preflex_design_output.write` writes the report.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
import sympy

from ..analyses.impedance import EndpointImpedance, directions
from ..analyses.posture import static_optimization
from ..compiled import CompiledModel
from ..errors import ModelError
from ..models import bundled_spec
from ..muscle import components
from ..pipeline import build
from ..spec import load_spec, with_muscle_properties
from ..stepping import rk4_step
from . import preflex

MUSCLES = preflex.FLEXORS + preflex.EXTENSORS
DESIGN_SETS = ("III", "IV")
# RK4 step per set (s), or None for CVODES: set IV's junction masses against their fascicles'
# force-velocity damping are too stiff for an explicit step (time constant ~ 1e-4 s at high activation)
STEPS = {"III": 5e-4, "IV": None}
TOLERANCE = 1e-8          # CVODES' relative and absolute tolerance
WEIGHTS = tuple(np.logspace(math.log10(0.02), 0, 5).tolist())   # λ, m of excursion per unit of volume
QUICK_WEIGHTS = (1e-2, 1.0)
STARTS = 3                # starting points at the smallest and largest λ: the warm start and random holding patterns
SEED = 11


def circle(count: int) -> dict[str, tuple[float, float]]:
    """``count`` recoil directions spread evenly around the circle, from the study's horizontal one."""
    return {f"{round(360 * k / count)} deg": (-math.cos(2 * math.pi * k / count), -math.sin(2 * math.pi * k / count))
            for k in range(count)}


@dataclass(frozen=True, eq=False)
class DesignProblem:
    """One property set's design problem over one set of recoil directions (CasADi functions of
    the six activations ``a``, in the order of :data:`MUSCLES`): ``parameters(a)`` the model's
    parameter vector, ``excursions(a)`` d_k (m) per direction, ``holding(a)`` the generalized
    forces at the initial state (N m; zero when held), ``volume_weights`` V = w·a."""

    name: str
    model: CompiledModel
    directions: dict[str, tuple[float, float]]
    parameters: ca.Function
    excursions: ca.Function
    holding: ca.Function
    volume_weights: np.ndarray


def parameter_map(model: CompiledModel, a: ca.SX) -> ca.SX:
    """The parameter vector as a function of the activations: defaults with each muscle's
    activation replaced and, with tendons, each path length set so that the fascicle (at its
    initial length) is in equilibrium with its tendon, as :func:`nmsgen.studies.preflex.solve_patterns`
    does: L_path = L_fascicle + L0T · F_SE⁻¹(F/F0), F the fascicle force at rest, affine in a."""
    names = model.parameters
    values = model.parameter_vector({f"{m}.activation": 0.0 for m in MUSCLES})
    p = ca.SX(ca.DM(values))
    for k, muscle in enumerate(MUSCLES):
        p[names.index(f"{muscle}.activation")] = a[k]
    if not model.equilibrium_states:
        return p
    x0 = np.array(model.initial_state)
    force = sympy.Symbol("force")
    for k, muscle in enumerate(MUSCLES):
        if model.muscle_models[muscle] != "brown_scott_loeb":
            raise ModelError(f"preflex design: muscle '{muscle}' is not brown_scott_loeb (the tendon rule needs its curve)")
        own = {n.rpartition(".")[2]: v for n, v in zip(names, values) if n.rpartition(".")[0] == muscle}
        schema = model.muscle_schema(muscle)
        rest, active = (model.muscle(muscle, x0, parameters=model.parameter_vector(
            {f"{m}.activation": (level if m == muscle else 0.0) for m in MUSCLES})) for level in (0.0, 1.0))
        inverse = sympy.lambdify(force, components.series_elastic_length(
            force, {g: own[g] for g in ("cT", "kT", "LrT")}), modules=[{"log": ca.log, "exp": ca.exp}])
        fascicle_force = rest[schema.fascicle_force] + a[k] * (active[schema.fascicle_force] - rest[schema.fascicle_force])
        p[names.index(f"{muscle}.path_length")] = (rest[schema.fascicle_length]
                                                   + own["tendon_length"] * inverse(fascicle_force / own["max_isometric_force"]))
    return p


def _simulation(model: CompiledModel, step: float | None) -> ca.Function:
    """``simulate(x0, recoil, p) -> x(100 ms)``: the recoil input held for 10 ms, then zero."""
    x, r, p = ca.SX.sym("x", model.n_states), ca.SX.sym("r", len(model.inputs)), ca.SX.sym("p", len(model.parameters))
    f = model.functions["forward_dynamics"]
    xm, rm, pm = ca.MX.sym("x", model.n_states), ca.MX.sym("r", len(model.inputs)), ca.MX.sym("p", len(model.parameters))
    zero = ca.DM.zeros(len(model.inputs))
    if step is None:
        dae = {"x": x, "p": ca.vertcat(r, p), "ode": f(x, r, p)}
        options = {"abstol": TOLERANCE, "reltol": TOLERANCE, "max_num_steps": 100000}
        forced = ca.integrator("recoil", "cvodes", dae, 0.0, preflex.RECOIL_DURATION, options)
        free = ca.integrator("after", "cvodes", dae, preflex.RECOIL_DURATION, preflex.DURATION, options)
        during = forced(x0=xm, p=ca.vertcat(rm, pm))["xf"]
        return ca.Function("simulate", [xm, rm, pm], [free(x0=during, p=ca.vertcat(zero, pm))["xf"]])
    forced_steps, total_steps = round(preflex.RECOIL_DURATION / step), round(preflex.DURATION / step)
    if abs(forced_steps * step - preflex.RECOIL_DURATION) > 1e-12 or abs(total_steps * step - preflex.DURATION) > 1e-12:
        raise ModelError(f"preflex design: the RK4 step {step:g} s must divide 10 ms and 100 ms")
    rk4 = ca.Function("rk4", [x, r, p], [rk4_step(lambda c, y: f(y, r, p), x, step)])
    forced, free = rk4.fold(forced_steps), rk4.fold(total_steps - forced_steps)
    return ca.Function("simulate", [xm, rm, pm], [free(forced(xm, rm, pm), zero, pm)])


def design_problem(model: CompiledModel, name: str, recoil_directions: dict[str, tuple[float, float]],
                   step: float | None) -> DesignProblem:
    """The design problem of ``model`` (property set ``name``) over ``recoil_directions`` (unit
    vectors of the recoil force), simulated by RK4 with ``step`` (s; must divide 10 ms and 100 ms)
    or, with ``step=None``, by CVODES (:data:`TOLERANCE`; its sensitivities give the gradient)."""
    a = ca.SX.sym("a", len(MUSCLES))
    p_of_a = parameter_map(model, a)
    parameters = ca.Function("parameters", [a], [p_of_a])
    am, cm = ca.MX.sym("a", len(MUSCLES)), ca.MX.sym("c", 2)
    pm = parameters(am)
    x0 = ca.DM(model.initial_state)
    recoil = ca.MX.zeros(len(model.inputs))
    recoil[model.input_index("recoil.x")] = preflex.RECOIL_FORCE * cm[0]
    recoil[model.input_index("recoil.y")] = preflex.RECOIL_FORCE * cm[1]
    end = _simulation(model, step)(x0, recoil, pm)
    hand = model.functions["point_hand"]
    one = ca.Function("excursion", [am, cm], [ca.norm_2(hand(end, pm)[0] - hand(x0, pm)[0])])
    unit = np.array(list(recoil_directions.values())).T
    excursions = ca.Function("excursions", [am], [one.map(unit.shape[1], "thread", 2)(am, ca.DM(unit))])
    holding = ca.Function("holding", [a], [model.functions["forcing"](ca.DM(model.initial_state),
                                                                       ca.DM.zeros(len(model.inputs)), p_of_a)])
    defaults = dict(zip(model.parameters, model.parameter_defaults))
    unit_volume = defaults["shoulder_flexor.max_isometric_force"] * defaults["shoulder_flexor.optimal_fascicle_length"]
    weights = np.array([defaults[f"{m}.max_isometric_force"] * defaults[f"{m}.optimal_fascicle_length"] / unit_volume
                        for m in MUSCLES])
    return DesignProblem(name=name, model=model, directions=dict(recoil_directions), parameters=parameters,
                         excursions=excursions, holding=holding, volume_weights=weights)


def mean_excursion(problem: DesignProblem, activations: np.ndarray) -> float:
    """E_k[d_k] (m) under ``activations`` (order of :data:`MUSCLES`)."""
    return float(np.mean(np.array(problem.excursions(activations))))


@dataclass(frozen=True)
class DesignOptimum:
    """One solve: the activations (by muscle), mean excursion (m), volume, objective J, the
    weight λ, IPOPT's status and iterations, the KKT residual (largest |∇J + Jgᵀμ + ν|, with the
    multipliers IPOPT returns), the largest holding force left (N m), which muscles sit on a
    bound (``"0"`` or ``"1"``) and the cap on the volume (∞ on the λ sweep)."""

    weight: float
    activations: dict[str, float]
    excursion: float
    volume: float
    objective: float
    status: str
    iterations: int
    kkt_residual: float
    holding_residual: float
    on_bounds: dict[str, str]
    volume_cap: float = math.inf


@dataclass(frozen=True, eq=False)
class Solver:
    """IPOPT over the activations for one :class:`DesignProblem` (λ a parameter of the NLP), and
    the gradient of J for the KKT check."""

    problem: DesignProblem
    nlp: ca.Function
    gradient: ca.Function


def solver(problem: DesignProblem, tolerance: float = 1e-7, iterations: int = 100) -> Solver:
    """The NLP min E[d] + λ w·a s.t. holding(a) = 0, w·a ≤ V_max, 0 ≤ a ≤ 1, solved by IPOPT with
    a limited-memory Hessian (the exact one through the simulation costs more than it saves)."""
    a, weight = ca.MX.sym("a", len(MUSCLES)), ca.MX.sym("weight")
    objective = ca.sum1(problem.excursions(a).T) / len(problem.directions) + weight * ca.dot(ca.DM(problem.volume_weights), a)
    g = ca.vertcat(problem.holding(a), ca.dot(ca.DM(problem.volume_weights), a))
    nlp = ca.nlpsol(f"preflex_design_{problem.name}", "ipopt", {"x": a, "p": weight, "f": objective, "g": g}, {
        "ipopt": {"print_level": 0, "sb": "yes", "tol": tolerance, "hessian_approximation": "limited-memory",
                  "max_iter": iterations, "bound_relax_factor": 0.0},
        "print_time": False, "error_on_fail": False})
    gradient = ca.Function("gradient", [a, weight], [ca.gradient(objective, a), ca.jacobian(g, a)])
    return Solver(problem=problem, nlp=nlp, gradient=gradient)


def solve(design: Solver, weight: float, start: np.ndarray, volume_cap: float = math.inf) -> DesignOptimum:
    """Minimise J at λ = ``weight`` from ``start`` (activations, order of :data:`MUSCLES`), with
    the activated volume at most ``volume_cap`` (the ε-constraint form of the front)."""
    problem = design.problem
    holds = [0.0] * problem.model.n_coordinates
    result = design.nlp(x0=start, p=weight, lbx=0.0, ubx=1.0, lbg=holds + [0.0], ubg=holds + [volume_cap])
    stats = design.nlp.stats()
    a = np.clip(np.array(result["x"]).ravel(), 0.0, 1.0)
    grad, jac = (np.array(v) for v in design.gradient(a, weight))
    kkt = grad.ravel() + jac.T @ np.array(result["lam_g"]).ravel() + np.array(result["lam_x"]).ravel()
    excursion = mean_excursion(problem, a)
    volume = float(problem.volume_weights @ a)
    bounds = {m: ("0" if v <= 1e-6 else "1") for m, v in zip(MUSCLES, a) if v <= 1e-6 or v >= 1 - 1e-6}
    return DesignOptimum(weight=weight, activations=dict(zip(MUSCLES, a.tolist())), excursion=excursion, volume=volume,
                         objective=excursion + weight * volume, status=str(stats["return_status"]),
                         iterations=int(stats["iter_count"]), kkt_residual=float(np.abs(kkt).max()),
                         holding_residual=float(np.abs(np.array(problem.holding(a))).max()), on_bounds=bounds,
                         volume_cap=volume_cap)


def holding_starts(problem: DesignProblem, count: int, seed: int = SEED) -> list[np.ndarray]:
    """``count`` random holding patterns inside the bounds: a random direction in activation
    space scaled until it holds (least squares over the torques' affine map), kept if in [0, 1]."""
    rng = np.random.default_rng(seed)
    zero = np.array(problem.holding(np.zeros(len(MUSCLES)))).ravel()
    slope = np.column_stack([np.array(problem.holding(np.eye(len(MUSCLES))[k] * 0.1)).ravel() - zero
                             for k in range(len(MUSCLES))]) / 0.1
    U, sigma, Vt = np.linalg.svd(slope)
    particular = np.linalg.lstsq(slope, -zero, rcond=None)[0]
    null = Vt[int(np.sum(sigma > 1e-10 * sigma.max())):].T
    starts = []
    while len(starts) < count:
        candidate = particular + null @ rng.uniform(-1.0, 1.0, null.shape[1])
        if np.all(candidate >= 0.0) and np.all(candidate <= 1.0):
            starts.append(candidate)
    return starts


@dataclass(frozen=True)
class Front:
    """One property set's Pareto sweep over one direction set: the best optimum per λ, every
    start's optimum per λ (the spread), patterns A–E on the same objective (mean excursion m,
    volume) and the least E[d] at no more volume than B (A and B's minimal volume) and than E
    (C, D and E's coactivation volume), by pattern letter."""

    name: str
    direction_set: str
    directions: tuple[str, ...]
    best: tuple[DesignOptimum, ...]
    starts: tuple[tuple[DesignOptimum, ...], ...]
    patterns: dict[str, tuple[float, float]]
    equal_volume: dict[str, DesignOptimum]


def sweep(problem: DesignProblem, patterns: dict[str, dict[str, float]], weights: tuple[float, ...],
          starts: int = STARTS) -> Front:
    """Solve J at every λ in ``weights`` (ascending) from the previous λ's optimum (the first from
    pattern E); at the smallest and the largest λ also from ``starts − 1`` random holding patterns
    (the spread of J over them is the test for several local optima); the best is the front's point."""
    design = solver(problem)
    previous = np.array([patterns["E"][m] for m in MUSCLES])
    randoms = iter(holding_starts(problem, 2 * max(starts - 1, 0)))
    best, spread = [], []
    for i, weight in enumerate(weights):
        extra = starts - 1 if i in (0, len(weights) - 1) else 0
        candidates = [previous] + [next(randoms) for _ in range(extra)]
        solved = tuple(solve(design, weight, start) for start in candidates)
        chosen = min((s for s in solved if s.holding_residual < 1e-6), key=lambda s: s.objective, default=solved[0])
        best.append(chosen)
        spread.append(solved)
        previous = np.array([chosen.activations[m] for m in MUSCLES])
    on_axes, equal_volume = {}, {}
    for letter, activations in patterns.items():
        a = np.array([activations[m] for m in MUSCLES])
        on_axes[letter] = (mean_excursion(problem, a), float(problem.volume_weights @ a))
    for letter in ("B", "E"):   # A, B: the minimal volume; C, D, E: the coactivation volume
        a = np.array([patterns[letter][m] for m in MUSCLES])
        equal_volume[letter] = solve(design, 0.0, a, volume_cap=on_axes[letter][1] * (1 + 1e-9))
    return Front(name=problem.name, direction_set="", directions=tuple(problem.directions), best=tuple(best),
                 starts=tuple(spread), patterns=on_axes, equal_volume=equal_volume)


@dataclass(frozen=True)
class Attribution:
    """Endpoint viscosity and stiffness of an optimal pattern, by muscle: mean |B_m v̂| (N s/m)
    and |K_m v̂| (N/m) over 8 directions (:class:`nmsgen.analyses.impedance.EndpointImpedance`)."""

    viscosity: dict[str, float]
    stiffness: dict[str, float]


def attribution(problem: DesignProblem, activations: dict[str, float]) -> Attribution:
    """Which muscles' viscosity and stiffness a pattern buys (set IV: the study's tendon rule)."""
    model = problem.model
    parameters = np.array(problem.parameters([activations[m] for m in MUSCLES])).ravel()
    probe = EndpointImpedance(model, "hand", parameters, tendon_rule=preflex.TENDON_RULE)
    x0 = np.array(model.initial_state)
    viscosity: dict[str, float] = {}
    stiffness: dict[str, float] = {}
    stiff_parts = probe.stiffness_attribution(x0)
    for d in directions(8):
        for part, matrix in probe.viscosity_attribution(x0, d).items():
            viscosity[part] = viscosity.get(part, 0.0) + float(np.linalg.norm(matrix @ d)) / 8
        for part, matrix in stiff_parts.items():
            stiffness[part] = stiffness.get(part, 0.0) + float(np.linalg.norm(matrix @ d)) / 8
    return Attribution(viscosity=viscosity, stiffness=stiffness)


def minimum_volume(model: CompiledModel) -> float:
    """The least activated volume that holds the posture: static optimization with p = 1 and
    weights F0 L0 (in the study's volume unit)."""
    defaults = dict(zip(model.parameters, model.parameter_defaults))
    unit = defaults["shoulder_flexor.max_isometric_force"] * defaults["shoulder_flexor.optimal_fascicle_length"]
    weights = {m: defaults[f"{m}.max_isometric_force"] * defaults[f"{m}.optimal_fascicle_length"] / unit for m in MUSCLES}
    return static_optimization(model, np.array(model.initial_state), MUSCLES, exponent=1, weights=weights).objective


@dataclass(frozen=True)
class DesignResults:
    """The study: a :class:`Front` per (property set, direction set), the attribution of chosen
    optima, the minimal holding volumes, the check of the objective's simulation against the
    preflex study's (largest |Δd| over A–E and the gun directions, m) and timings (s)."""

    fronts: dict[tuple[str, str], Front]
    attributions: dict[tuple[str, str, str], Attribution]
    minimum_volumes: dict[str, float]
    integration_check: dict[str, float]
    circle_count: int
    weights: tuple[float, ...]
    timings: dict[str, float]


def design_models(sets: tuple[str, ...] = DESIGN_SETS) -> dict[str, CompiledModel]:
    """Sets III (``preflex_arm.toml``) and IV (``preflex_arm_tendons.toml``) of ``sets``, compiled."""
    specs = {"III": lambda: with_muscle_properties(load_spec(bundled_spec("preflex_arm")), "III"),
             "IV": lambda: load_spec(bundled_spec("preflex_arm_tendons"))}
    return {name: build(specs[name]()) for name in sets}


def run(quick: bool = False) -> DesignResults:
    """The whole sweep (``quick``: set III only, two λ, one start, 4 circle directions — for tests)."""
    begin = time.perf_counter()
    weights, starts, count = (QUICK_WEIGHTS, 1, 4) if quick else (WEIGHTS, STARTS, 8)
    sets = ("III",) if quick else DESIGN_SETS
    models = design_models(sets)
    fronts, attributions, minimum, check, timings = {}, {}, {}, {}, {}
    for name in sets:
        model = models[name]
        patterns = preflex.solve_patterns(model)
        minimum[name] = minimum_volume(model)
        for direction_set, chosen in (("gun", preflex.DIRECTIONS), ("circle", circle(count))):
            start = time.perf_counter()
            preflex.progress(f"  preflex design, set {name}, {direction_set} directions: {len(weights)} weights")
            problem = design_problem(model, name, chosen, STEPS[name])
            front = sweep(problem, patterns.activations, weights, starts)
            fronts[(name, direction_set)] = dataclasses.replace(front, direction_set=direction_set)
            timings[f"{name} {direction_set}"] = time.perf_counter() - start
            for label, optimum in (("smallest λ", front.best[0]), ("largest λ", front.best[-1])):
                attributions[(name, direction_set, label)] = attribution(problem, optimum.activations)
            if direction_set == "gun":
                motion = preflex.simulate_variant(model, patterns.parameters)
                ours = {p: np.array(problem.excursions([patterns.activations[p][m] for m in MUSCLES])).ravel()
                       for p in preflex.PATTERNS}
                check[name] = max(abs(ours[p][k] - float(np.linalg.norm(motion.hand[(p, d)][-1] - motion.hand[(p, d)][0])))
                                  for p in preflex.PATTERNS for k, d in enumerate(preflex.DIRECTIONS))
    timings["total"] = time.perf_counter() - begin
    return DesignResults(fronts=fronts, attributions=attributions, minimum_volumes=minimum, integration_check=check,
                         circle_count=count, weights=weights, timings=timings)
