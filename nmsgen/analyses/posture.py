"""Posture-holding activations and static optimization: activations that hold a posture still
(static equilibrium) or produce given generalized forces.

At a state with zero joint velocities, the generalized forces are those of gravity (and any
joint limits or constant inputs) plus the muscles' r·F, with F each muscle's fascicle
(contractile) force at rest. A pattern is ``fixed + s · direction`` over the muscles'
``<muscle>.activation`` parameters; :func:`holding_activations` finds the scalar s that makes
the generalized forces vanish, by linear least squares over the coordinates (exact when there
are as many independent conditions as unknowns, i.e. one coordinate). The muscle forces at rest
must be affine in activation (Brown–Scott–Loeb at zero velocity: F = a·F0·FL + passive), so a
single probe of the direction gives the exact slope.

:func:`static_optimization` is the general form: activations ``fixed + D s`` (D: one column
per free direction, by default every muscle free) minimising Σ w_m a_m^p (p = 1, 2, 3) within
bounds, subject to the muscles' static torques equalling what holds the posture (or given
torques). Because the torques are affine in the activations, τ = τ₀ + R a, the constraint is
linear, R D s = b: its solutions are s = s₀ + N z (s₀ the least-squares solution, N a basis of the
null space of R D, both from an SVD), and IPOPT minimises over z (CasADi ``nlpsol``, exact
Hessian; p = 2 is a convex QP, p = 1 an LP). With no null space (a pattern with as many free
directions as independent conditions, or fewer) the answer is s₀ alone. :func:`holding_activations`
is the one-direction case. The residual is measured by evaluating the muscles again at the answer
(by the linear prediction if an activation is outside [0, 1], where the model refuses it).

Units: torques in N m (N for translational coordinates), activations dimensionless (0..1), s in
activation per unit of ``direction``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from ..compiled import CompiledModel
from ..errors import ModelError
from .fiber_equilibrium import FORCE_RANGE, STATE_SUFFIX, equilibrate_tendon_forces, tendon_force_states


@dataclass(frozen=True)
class HoldingActivations:
    """The solved pattern: ``activations = fixed + scale · direction`` and the generalized force
    (N m) the muscles leave unbalanced, largest magnitude over the coordinates (0 when held)."""

    activations: dict[str, float]
    scale: float
    residual: float


def _check_affine(model: CompiledModel, muscle: str) -> None:
    """The fascicle force at a state is affine in activation unless a compliant tendon's state is
    the tendon force itself (De Groote's ``normalized_tendon_force``, handled by
    :func:`_tendon_force_torques` instead); any other such state is refused with its name."""
    for index in model.equilibrium_states:
        state = model.state_names[index]
        if state.rpartition(".")[0] == muscle and not state.endswith((".fascicle_length", STATE_SUFFIX)):
            raise ModelError(f"static optimization: muscle '{muscle}' has a compliant tendon whose state '{state}' "
                             'fixes its force whatever the activation; give it tendon = "rigid"')


def with_activations(model: CompiledModel, state: np.ndarray, activations: Mapping[str, float]
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The state, inputs (others zero) and parameters with each muscle's activation set where its
    model has it: a constant's parameter, an activation-dynamics state or an input."""
    state = np.array(state, dtype=float)
    inputs = np.zeros(len(model.inputs))
    constant = {}
    for muscle, a in activations.items():
        name = f"{muscle}.activation"
        if name in model.parameters:
            constant[name] = a
        elif name in model.state_names:
            state[model.state_names.index(name)] = a
        elif name in model.inputs:
            inputs[model.input_index(name)] = a
        else:
            raise ModelError(f"static optimization: muscle '{muscle}' has no activation (parameter, state or input "
                             f"'{name}') to set")
    return state, inputs, model.parameter_vector(constant)


def static_muscle_torques(model: CompiledModel, state: np.ndarray, muscles: Sequence[str],
                          activations: Mapping[str, float]) -> np.ndarray:
    """Generalized forces (N m) of ``muscles``' fascicle forces at ``state`` with the given
    activations (the others at their defaults): Σ_m r_m,j · F_m for every coordinate j, where
    r_m,j = −∂L_m/∂q_j (m) and F_m the contractile force (N); activations set by
    :func:`with_activations`."""
    state, inputs, parameters = with_activations(model, state, activations)
    tendons = [m for m in muscles if m in tendon_force_states(model)]
    if tendons:  # the tendon force in equilibrium with the fiber at these activations
        state = equilibrate_tendon_forces(model, state, inputs, parameters, tendons)
    torque = np.zeros(model.n_coordinates)
    for muscle in muscles:
        _check_affine(model, muscle)
        out, schema = model.muscle(muscle, state, inputs, parameters), model.muscle_schema(muscle)
        force = out[schema.tendon_force] if muscle in tendons else out[schema.fascicle_force]
        for j, joint in enumerate(model.coordinates):
            if joint in schema.moment_arms:
                torque[j] += out[schema.moment_arms[joint]] * force
    return torque


@dataclass(frozen=True)
class StaticOptimum:
    """Activations (by muscle) minimising Σ w a^p: the free coordinates ``scales`` (s, one per
    direction), the ``objective`` Σ w a^p, the largest generalized force (N m) the muscles
    leave unbalanced (``residual``, evaluated at the answer) and how it was found (``status``:
    ``"unique"`` when the conditions fix s, ``"outside_bounds"`` when they fix it outside the
    bounds, else IPOPT's return status)."""

    activations: dict[str, float]
    scales: tuple[float, ...]
    objective: float
    residual: float
    status: str


def needed_torques(model: CompiledModel, state: np.ndarray, muscles: Sequence[str]) -> np.ndarray:
    """The generalized forces (N m) ``muscles`` must produce to hold ``state`` still: minus every
    other generalized force (gravity, velocity products, joint limits, the other muscles)."""
    inactive = {m: 0.0 for m in muscles}
    other = model.forcing(*with_activations(model, state, inactive))
    affine = [m for m in muscles if m not in tendon_force_states(model)]
    return -(other - static_muscle_torques(model, state, affine, inactive)
             - _tendon_force_torques(model, state, [m for m in muscles if m not in affine]))


def _tendon_force_torques(model: CompiledModel, state: np.ndarray, muscles: Sequence[str]) -> np.ndarray:
    """Σ r F_T (N m) of muscles whose state is the tendon force, at that state as it is (what
    ``forcing`` includes)."""
    torque = np.zeros(model.n_coordinates)
    for muscle in muscles:
        out, schema = model.muscle(muscle, state), model.muscle_schema(muscle)
        for j, joint in enumerate(model.coordinates):
            if joint in schema.moment_arms:
                torque[j] += out[schema.moment_arms[joint]] * out[schema.tendon_force]
    return torque


def static_optimization(model: CompiledModel, state: np.ndarray, muscles: Sequence[str], *,
                        exponent: int = 2, torques: Sequence[float] | None = None,
                        bounds: tuple[float, float] | Mapping[str, tuple[float, float]] = (0.0, 1.0),
                        weights: Mapping[str, float] | None = None, fixed: Mapping[str, float] | None = None,
                        directions: Sequence[Mapping[str, float]] | None = None, probe: float = 0.1,
                        tolerance: float = 1e-12) -> StaticOptimum:
    """Activations of ``muscles`` minimising Σ w_m a_m^p (``exponent`` p = 1, 2 or 3; ``weights``
    w_m default 1) within ``bounds`` (one [min, max] for all or per muscle; min ≥ 0), whose static
    torques at ``state`` hold it still (``torques=None``) or equal ``torques`` (N m per
    coordinate). Activations are ``fixed + Σ_k s_k directions[k]`` (defaults: zero and one
    direction per muscle). ``probe`` is the activation step that measures the torques' slopes."""
    state = np.asarray(state, dtype=float)
    muscles = tuple(muscles)
    if exponent not in (1, 2, 3):
        raise ModelError(f"static optimization: exponent must be 1, 2 or 3, got {exponent!r}")
    base = np.array([(fixed or {}).get(m, 0.0) for m in muscles])
    D = (np.eye(len(muscles)) if directions is None else
         np.array([[direction.get(m, 0.0) for direction in directions] for m in muscles]).reshape(len(muscles), -1))
    w = np.array([(weights or {}).get(m, 1.0) for m in muscles])
    low, high = (np.array([bounds[m][i] if m in bounds else (0.0, 1.0)[i] for m in muscles]) for i in (0, 1)) \
        if isinstance(bounds, Mapping) else (np.full(len(muscles), bounds[0]), np.full(len(muscles), bounds[1]))
    if np.any(low < 0) or np.any(low > high):
        raise ModelError("static optimization: bounds must satisfy 0 <= min <= max")
    needed = needed_torques(model, state, muscles) if torques is None else np.asarray(torques, dtype=float)
    if any(m in tendon_force_states(model) for m in muscles):
        return _static_optimization_in_equilibrium(model, state, muscles, exponent, needed, low, high, w, base, D,
                                                   tolerance)

    def torque(a: np.ndarray) -> np.ndarray:
        return static_muscle_torques(model, state, muscles, dict(zip(muscles, a.tolist())))

    at_base = torque(base)
    slope = np.column_stack([(torque(base + probe * D[:, k]) - at_base) / probe for k in range(D.shape[1])])
    U, sigma, Vt = np.linalg.svd(slope)
    rank = int(np.sum(sigma > 1e-10 * max(1.0, sigma.max(initial=0.0))))
    s0 = np.linalg.lstsq(slope, needed - at_base, rcond=None)[0]
    null = Vt[rank:].T
    status = "unique"
    s = s0
    if null.shape[1]:
        z = ca.SX.sym("z", null.shape[1])
        a = ca.DM(base + D @ s0) + ca.mtimes(ca.DM(D @ null), z)
        solver = ca.nlpsol("static_optimization", "ipopt", {"x": z, "f": ca.dot(ca.DM(w), a ** exponent), "g": a},
                           {"ipopt": {"print_level": 0, "sb": "yes", "tol": tolerance, "bound_relax_factor": 0.0},
                            "print_time": False,
                            "error_on_fail": False})
        result = solver(x0=np.zeros(null.shape[1]), lbg=low, ubg=high)
        status = str(solver.stats()["return_status"])
        s = s0 + null @ np.array(result["x"]).ravel()
    activations = base + D @ s
    if np.any(activations < low - 1e-9) or np.any(activations > high + 1e-9):
        status = "outside_bounds" if status == "unique" else status
    if np.all((activations >= 0.0) & (activations <= 1.0)):
        residual = float(np.abs(torque(activations) - needed).max())
    else:  # the model refuses activations outside [0, 1]: the linear prediction
        residual = float(np.abs(at_base + slope @ s - needed).max())
    return StaticOptimum(activations=dict(zip(muscles, activations.tolist())), scales=tuple(s.tolist()),
                         objective=float(np.sum(w * activations ** exponent)), residual=residual, status=status)


def _symbolic_activations(model: CompiledModel, state: np.ndarray, muscles: Sequence[str], a: ca.MX
                          ) -> tuple[ca.MX, ca.MX, ca.MX]:
    """(x, r, p) with each muscle's activation the entry of ``a`` (as :func:`with_activations`)."""
    x = [ca.MX(v) for v in np.asarray(state, float)]
    r = [ca.MX(0.0) for _ in model.inputs]
    p = [ca.MX(v) for v in model.parameter_vector()]
    for k, muscle in enumerate(muscles):
        name = f"{muscle}.activation"
        slot = (p, model.parameters) if name in model.parameters else (x, model.state_names) \
            if name in model.state_names else (r, model.inputs)
        if name not in slot[1]:
            raise ModelError(f"static optimization: muscle '{muscle}' has no activation (parameter, state or input "
                             f"'{name}') to set")
        slot[0][slot[1].index(name)] = a[k]
    return ca.vertcat(*x), ca.vertcat(*r), ca.vertcat(*p)


def _static_optimization_in_equilibrium(model: CompiledModel, state: np.ndarray, muscles: tuple[str, ...],
                                        exponent: int, needed: np.ndarray, low: np.ndarray, high: np.ndarray,
                                        w: np.ndarray, base: np.ndarray, D: np.ndarray, tolerance: float
                                        ) -> StaticOptimum:
    """:func:`static_optimization` with muscles whose state is the tendon force: their torque is
    not affine in the activation (the fiber length moves with the tendon's stretch), so IPOPT
    solves for the scales s and each such muscle's normalized tendon force together, subject to
    the static torques equalling ``needed`` and every tendon in fiber–tendon equilibrium at zero
    fiber velocity (:mod:`nmsgen.analyses.fiber_equilibrium`)."""
    if not model.takes_parameters:
        raise ModelError("static optimization with compliant De Groote muscles needs a build with parameters "
                         "(not fold_parameters)")
    tendons = {m: index_row for m, index_row in tendon_force_states(model).items() if m in muscles}
    s = ca.MX.sym("s", D.shape[1])
    forces = ca.MX.sym("tendon_forces", len(tendons))
    a = ca.DM(base) + ca.mtimes(ca.DM(D), s)
    x, r, p = _symbolic_activations(model, state, muscles, a)
    for k, (index, _) in enumerate(tendons.values()):
        x = ca.vertcat(x[:index], forces[k], x[index + 1:])
    residual = model.functions["tendon_equilibrium"](x, r, p)
    torque = ca.MX.zeros(model.n_coordinates)
    for muscle in muscles:
        schema = model.muscle_schema(muscle)
        out = dict(zip(model.muscles[muscle], model.functions[f"muscle_{muscle}"](x, r, p)))
        force = out[schema.tendon_force] if muscle in tendons else out[schema.fascicle_force]
        arms = ca.vertcat(*[out[schema.moment_arms[j]] if j in schema.moment_arms else 0 for j in model.coordinates])
        torque = torque + arms * force
    scales = [float(model.parameter_vector()[model.parameters.index(f"{m}.max_isometric_force")]) for m in tendons]
    crossed = [j for j, joint in enumerate(model.coordinates)
               if any(joint in model.muscle_schema(m).moment_arms for m in muscles)]
    mismatch = torque[crossed] - ca.DM(needed[crossed])
    effort = ca.dot(ca.DM(w), a ** exponent)
    exact = len(crossed) <= D.shape[1]   # else the torques in least squares, as the affine case's s0
    g = ca.vertcat(*([mismatch] if exact else []),
                   *[residual[row] / scale for (_, row), scale in zip(tendons.values(), scales)], a)
    count = (len(crossed) if exact else 0) + len(tendons)
    start = np.linalg.lstsq(D, np.clip(0.5 * (low + np.minimum(high, 1.0)), low, high) - base, rcond=None)[0]
    guess = equilibrate_tendon_forces(model, *with_activations(model, state, dict(zip(muscles, base + D @ start))),
                                      list(tendons))
    solver = ca.nlpsol("static_optimization", "ipopt",
                       {"x": ca.vertcat(s, forces), "f": effort if exact else ca.sumsqr(mismatch), "g": g},
                       {"ipopt": {"print_level": 0, "sb": "yes", "tol": tolerance}, "print_time": False,
                        "error_on_fail": False})
    result = solver(x0=np.concatenate([start, [guess[index] for index, _ in tendons.values()]]),
                    lbx=np.concatenate([np.full(D.shape[1], -np.inf), np.full(len(tendons), FORCE_RANGE[0])]),
                    ubx=np.concatenate([np.full(D.shape[1], np.inf), np.full(len(tendons), FORCE_RANGE[1])]),
                    lbg=np.concatenate([np.zeros(count), low]), ubg=np.concatenate([np.zeros(count), high]))
    solution = np.array(result["x"]).ravel()[:D.shape[1]]
    activations = base + D @ solution
    residual_torque = float(np.abs(static_muscle_torques(model, state, muscles, dict(zip(muscles, activations)))
                                   - needed).max())
    return StaticOptimum(activations=dict(zip(muscles, activations.tolist())), scales=tuple(solution.tolist()),
                         objective=float(np.sum(w * activations ** exponent)), residual=residual_torque,
                         status=str(solver.stats()["return_status"]))


def holding_activations(model: CompiledModel, state: np.ndarray, muscles: Sequence[str],
                        fixed: Mapping[str, float], direction: Mapping[str, float],
                        probe: float = 0.1) -> HoldingActivations:
    """The activations ``fixed + s · direction`` (over ``muscles``; keys of ``fixed`` and
    ``direction`` are muscle names) whose muscle torques cancel every other generalized force at
    ``state`` (velocities taken as given, normally zero): the s minimising
    |τ_other + τ_muscles(fixed + s · direction)| in least squares — :func:`static_optimization`
    with one direction. ``probe`` is the step of s used to measure the slope (choose it so that
    every activation stays in [0, 1])."""
    optimum = static_optimization(model, state, muscles, fixed=fixed, directions=[direction], probe=probe,
                                  bounds=(0.0, np.inf))
    return HoldingActivations(activations={m: optimum.activations[m] for m in fixed}, scale=optimum.scales[0],
                              residual=optimum.residual)
