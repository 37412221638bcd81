"""Endpoint impedance of a compiled model at a named point: stiffness and viscosity, two ways.

Exact matrices: :func:`endpoint_stiffness`, :func:`endpoint_viscosity` (free functions; the maps
from joint space in :mod:`nmsgen.analyses.endpoint_matrices`). The chapter's measuring protocol
and the per-component attribution: methods of :class:`EndpointImpedance`.

Restoring force: the force the model's point exerts on whatever holds or moves it. At zero
acceleration the generalized forces balance, ``0 = f(x) + Jᵀ F_ext``, so the point pushes with
``F = J⁻ᵀ f(x)`` where J is square (as many joint coordinates as point coordinates: 2 in planar
models, 3 in spatial ones; matrices are 2 × 2 or 3 × 3, with ellipses or ellipsoids). Activations
stay constant (reflex-free).

Redundant limbs (more joint coordinates than point coordinates): the coordinates the point does
not fix are free and settle quasi-statically. The exact matrices take the compliance form
``K = (J K_q⁻¹ Jᵀ)⁻¹`` (refused where K_q or C is singular); the protocol displaces the point and
solves for the posture where the generalized forces balance a force at the point alone
(``f = Jᵀ F``), and likewise for movements; the exact viscosity takes the one-sided slopes of the
least-norm joint velocity ``J⁺ v``.

* Stiffness K (N/m), ``F ≈ −K d``: by the chapter's method (Brown & Loeb 2000, section 3.3,
  after Mussa-Ivaldi et al. 1985) — the point displaced by ``displacement`` in evenly spaced
  directions, joint angles from inverse kinematics, zero velocity, restoring force measured,
  K fitted by least squares — and exactly, ``K = −J⁻ᵀ (df/dq) J⁻¹`` by CasADi's automatic
  differentiation (f = 0 at the equilibrium, so the derivative of J⁻ᵀ drops out).
* Viscosity B (N s/m), ``F ≈ −B v``: the point moved through the posture at ``speed`` in evenly
  spaced directions (joint velocities J⁻¹ v), and exactly per direction. The force–velocity
  curve has a kink at zero fascicle velocity, so the exact viscosity depends on which muscles
  lengthen: the Jacobian in direction v̂ is taken at an infinitesimal velocity along v̂, which
  picks each muscle's one-sided slope; an ellipse is then fitted over the directions, with its
  residual.
* Quasi-static measurement with compliant tendons (``tendon_rule``). After a displacement the
  fascicles are re-equilibrated with their tendons at the new posture (zero velocity). A movement
  at constant point velocity moves each path at a constant rate V, and the state probed is that
  of steady motion, by one of two rules:

  - ``"force_balance"`` (default): the junction mass is unaccelerated and stays so. Its
    fascicle length ℓ and velocity v solve ``F_SE(L − ℓ) = F_CE(ℓ, v)`` (force balance) and
    ``d(F_SE − F_CE)/dt = k_SE (V − v) − (∂F_CE/∂ℓ) v = 0`` at zero fascicle acceleration, with
    ``k_SE = dF_SE/d(L − ℓ)``: the fascicle takes the share ``k_SE / (k_SE + ∂F_CE/∂ℓ)`` of the
    path velocity, the tendon lengthens at the rest, and the force transmitted is the tendon's
    (= the fascicle's). This is the state a constant-velocity ramp of the path settles into once
    the junction mass's transient has decayed (to first order: the slow change of v along the
    ramp is neglected); on the preflex arm it matches a direct simulation of the muscle to 0.05 %
    (``tests/analyses/test_impedance_tendon.py``). The exact viscosity differentiates through this state
    (implicit-function derivatives). A slack muscle (an inactive fascicle shortening faster than
    its passive force allows: its force clipped at zero) has no balance; it transmits what is
    left in its tendon (< ``SLACK_FORCE`` F0, :mod:`nmsgen.analyses.steady_motion`).
  - ``"resting_fascicle"`` (the earlier rule): each fascicle keeps its resting length and takes
    the whole path velocity, and its fascicle force is taken as the force transmitted. Fascicle
    and tendon forces then differ by the whole viscous force; it overstates the force change of
    a 10 cm/s movement by 8–11 % on the preflex arm (set IV).

  Both rules give the same state at zero velocity, hence the same stiffness.
* Non-equilibrium states: the impedance is that of a posture the model holds by itself. Each
  measurement warns (:class:`ImpedanceWarning`, naming the joint accelerations and the holding
  force) when the generalized forces at the probed posture do not balance to
  ``EQUILIBRIUM_TOLERANCE`` of the largest force acting, and when a fit's residual exceeds
  ``FIT_RESIDUAL_LIMIT`` (the matrix explains little of the measured forces; a matrix that is
  zero, forces even in the probe, is the reading "no impedance" and does not warn).

Attribution (``stiffness_attribution``, ``viscosity_attribution``): the exact matrices split into
the contribution of gravity, of each muscle's changing moment arms ("geometry", dr/dq · F) and
of each muscle's force components, the factors of the terms its muscle model declares
(:class:`nmsgen.muscle.model.ForceTerm`, by the product rule); for Brown–Scott–Loeb: its active
force-length and force-velocity terms
(F0 a FV dFL and F0 a FL dFV), the thick-filament compression and the passive stretch element;
for viscosity also the velocity products. Chain rule: ``d(rF) = dr F + r (F0 a (FV dFL + FL dFV)
+ dFcompress + dFstretch)``; the parts add up to the total (the force is not clipped at zero at
the posture, and each muscle has one fiber population with a constant activation). With
compliant tendons the derivatives include the fascicles' re-equilibration, so the tendon's
share shows as smaller fascicle-component parts.

Ellipses come from the symmetric part (axes, orientation, area); the antisymmetric part's size
is reported; where the symmetric part is not positive definite the impedance is unstable and
there is no ellipse. ``gravity=False`` removes the gravity term (gravity's contribution to
df/dq) from the Jacobian stiffness.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..compiled import CompiledModel
from ..errors import ModelError
from ..muscle.registry import muscle_model
from .endpoint_matrices import Ellipse, Ellipsoid, directions, ellipse, ellipsoid, endpoint_matrix, endpoint_motion
from .fiber_equilibrium import STATE_SUFFIX as TENDON_FORCE_SUFFIX
from .steady_motion import SteadyMotion, model_function, muscle_outputs

__all__ = ["EndpointImpedance", "Ellipse", "Ellipsoid", "ImpedanceWarning", "Imbalance", "Measurement",
           "directions", "ellipse", "ellipsoid", "endpoint_matrix", "endpoint_motion", "endpoint_stiffness",
           "endpoint_viscosity", "point_limb"]

TENDON_RULES = ("force_balance", "resting_fascicle")
EQUILIBRIUM_TOLERANCE = 1e-3   # largest |generalized force| / largest force acting at a joint
FIT_RESIDUAL_LIMIT = 0.5       # relative RMS residual above which a fitted matrix is flagged
ROUNDING_FORCE = 1e-12         # N m: where no gravity or muscle acts (springs at rest), a smaller force is rounding


class ImpedanceWarning(UserWarning):
    """The probed state or a fit does not support an impedance reading (see the module doc)."""


@dataclass(frozen=True)
class Measurement:
    """Per-direction probes (rows: displacement in m or velocity in m/s) and restoring forces (N),
    the fitted matrix (F ≈ −matrix · probe) and the fit's relative RMS residual."""

    probes: np.ndarray
    forces: np.ndarray
    matrix: np.ndarray
    residual: float


@dataclass(frozen=True)
class Imbalance:
    """How far a posture (zero speeds, fascicles re-equilibrated) is from static equilibrium:
    the joint accelerations it starts with (rad/s²), the force the point pushes with there (N; the
    force needed to hold it), and the largest unbalanced generalized force relative to the largest
    force acting at a joint (|gravity| + Σ |muscle torques|, per joint)."""

    accelerations: np.ndarray
    holding_force: np.ndarray
    relative: float


def _fit(probes: np.ndarray, forces: np.ndarray, what: str) -> Measurement:
    """Least-squares matrix of ``forces ≈ −matrix · probes``; warns when the residual is large."""
    solution, *_ = np.linalg.lstsq(probes, -forces, rcond=None)
    matrix = solution.T
    size = np.linalg.norm(forces)
    residual = float(np.linalg.norm(forces + probes @ matrix.T) / size) if size > 0 else float("nan")
    # A zero matrix (forces even in the probe, e.g. only velocity products without force–velocity)
    # is a reading, "no impedance", not a failed fit.
    if residual > FIT_RESIDUAL_LIMIT and np.linalg.norm(probes @ matrix.T) > 1e-6 * size:
        warnings.warn(f"{what}: the fitted matrix leaves a relative residual of {residual:.4f} "
                      f"(> {FIT_RESIDUAL_LIMIT}): the restoring forces are not a linear impedance of the "
                      f"probe; the matrix is not a stiffness or viscosity of this state", ImpedanceWarning,
                      stacklevel=3)
    return Measurement(probes, forces, matrix, residual)


def point_limb(model: CompiledModel, point: str, parameters: np.ndarray | None) -> tuple[np.ndarray, int]:
    """The limb of ``point``: the indices of the joint coordinates that move it (nonzero columns of
    its Jacobian at the initial state or 0.1 rad from it; the joints between the root and the
    point's segment), and the point's dimension (2 planar, 3 spatial). Other branches of the tree
    are not part of its impedance: they stay where they are."""
    arguments = parameters if model.takes_parameters else None
    start = np.array(model.initial_state, float)
    moved = start.copy()
    moved[:model.n_coordinates] += 0.1
    columns = [np.abs(model.point(point, x, arguments)[2]).max(axis=0) for x in (start, moved)]
    jacobian = model.point(point, start, arguments)[2]
    return np.flatnonzero((columns[0] > 0) | (columns[1] > 0)), jacobian.shape[0]


def _newton_free(residual, start: np.ndarray, what: str) -> np.ndarray:
    """Newton on ``residual(unknowns) = 0`` with central-difference Jacobians (a redundant limb's
    free coordinates, :meth:`EndpointImpedance.displaced` and :meth:`EndpointImpedance.moving`)."""
    unknowns = np.array(start, float)
    value = residual(unknowns)
    for _ in range(30):
        step = 1e-7 * np.maximum(1.0, np.abs(unknowns))
        jacobian = np.stack([(residual(unknowns + h * e) - residual(unknowns - h * e)) / (2 * h)
                             for h, e in zip(step, np.eye(len(unknowns)))], axis=1)
        change = np.linalg.solve(jacobian, -value)
        unknowns = unknowns + change
        value = residual(unknowns)
        if np.abs(change).max() < 1e-13 * max(1.0, np.abs(unknowns).max()):
            return unknowns
    if np.abs(value).max() > 1e-9 * max(1.0, np.abs(unknowns).max()):
        raise ModelError(f"{what}: the free coordinates of the redundant limb found no quasi-static balance")
    return unknowns


def _check_fascicle_states(model: CompiledModel) -> None:
    """Both tendon rules move a compliant muscle's fascicle length and velocity states (Brown–Scott–
    Loeb's junction mass); a compliant muscle with another equilibrium state (De Groote's normalized
    tendon force) is refused with its name."""
    for index in model.equilibrium_states:
        state = model.state_names[index]
        muscle = state.rpartition(".")[0]
        if state.endswith(TENDON_FORCE_SUFFIX):
            continue  # stiffness only (fiber_equilibrium); steady motion refused by SteadyMotion.steady_state
        if not state.endswith(".fascicle_length") or model.state_names[index + 1:index + 2] != (f"{muscle}.fascicle_velocity",):
            raise ModelError(f"endpoint impedance: muscle '{muscle}' has a compliant tendon whose state is '{state}', "
                             "not a fascicle length and velocity; the quasi-static tendon rules need those "
                             '(give it tendon = "rigid")')


class EndpointImpedance:
    """Impedance of ``model`` at point ``point`` for one parameter vector and input vector;
    ``tendon_rule`` is the steady motion of compliant fascicles (module doc). Any named point of
    any tree: its limb (:func:`point_limb`, the coordinates that move the point; other branches
    stay put) needs at least as many coordinates as the point has (2 planar, 3 spatial); a
    redundant limb's other coordinates are free and quasi-static (the compliance form)."""

    def __init__(self, model: CompiledModel, point: str, parameters: np.ndarray, inputs: np.ndarray | None = None,
                 tendon_rule: str = "force_balance"):
        if tendon_rule not in TENDON_RULES:
            raise ModelError(f"tendon_rule: unknown rule {tendon_rule!r}; choose one of {', '.join(TENDON_RULES)}")
        if point not in model.points:
            raise ModelError(f"model '{model.name}' has no point '{point}'")
        limb, dimension = point_limb(model, point, parameters)
        if len(limb) < dimension:
            raise ModelError(f"endpoint impedance: point '{point}' has {dimension} coordinates but only {len(limb)} "
                             f"joint coordinates of model '{model.name}' move it; it cannot be displaced in every direction")
        _check_fascicle_states(model)
        if not model.takes_parameters and not np.array_equal(np.asarray(parameters, float), model.folded_parameters):
            raise ModelError("a build with folded parameters measures the impedance of those parameters only; "
                             "pass its folded_parameters (or compile without fold_parameters)")
        self.model = model
        self.point = point
        self.dimension = dimension
        self.limb = limb
        self.redundant = len(limb) > dimension
        self.tendon_rule = tendon_rule
        self.parameters = np.asarray(parameters, float)
        # What the compiled model's own methods take: the parameters, or None for a folded build.
        self._given = self.parameters if model.takes_parameters else None
        self.inputs = np.zeros(len(model.inputs)) if inputs is None else np.asarray(inputs, float)
        self._build()

    # -- the quasi-static generalized forces, as a CasADi function ------------------------------

    def _build(self) -> None:
        model = self.model
        x = ca.MX.sym("x", model.n_states)
        r = ca.MX.sym("r", len(model.inputs))
        p = ca.MX.sym("p", len(model.parameters))
        forces = model_function(self.model, "forcing", x, r, p=p)
        if self.tendon_rule == "resting_fascicle":
            forces = forces + self._fascicle_force_correction(x, r, p)
        self._forcing = ca.Function("quasi_static_forcing", [x, r, p], [forces])
        self._gravity = ca.Function("gravity", [x, p], [model_function(self.model, "generalized_forces", x, ca.MX.zeros(r.shape), p=p)[0]])
        self._motion = SteadyMotion(model, self.parameters, self.inputs, self.tendon_rule)
        # Every compliant tendon's state, re-equilibrated after a displacement (both kinds).
        self._equilibrium = list(model.equilibrium_states)
        if self._equilibrium:
            residual = model_function(self.model, "tendon_equilibrium", x, r, p=p)
            self._residual = ca.Function("residual", [x, r, p], [residual])

    def _fascicle_force_correction(self, x: ca.MX, r: ca.MX, p: ca.MX) -> ca.MX:
        """Generalized forces (N m) replacing each muscle's transmitted force by its fascicle force
        (the ``"resting_fascicle"`` rule; zero for muscles without a compliant tendon)."""
        model = self.model
        n = model.n_coordinates
        correction = ca.MX.zeros(n)
        for name in model.muscles:
            values, schema = muscle_outputs(self.model, name, x, r, p), model.muscle_schema(name)
            for j, joint in enumerate(model.coordinates):
                if joint in schema.torques:
                    torque = values[schema.moment_arms[joint]] * values[schema.fascicle_force] - values[schema.torques[joint]]
                    correction = correction + ca.vertcat(*[torque if k == j else 0 for k in range(n)])
        return correction

    def forcing(self, x: np.ndarray) -> np.ndarray:
        """Quasi-static generalized forces f(x) (N m)."""
        return np.array(self._forcing(x, self.inputs, self.parameters)).ravel()

    def kinematics(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The point's position (m) and its Jacobian (m/rad) over the limb's coordinates (:attr:`limb`)."""
        position, _, jacobian = self.model.point(self.point, x, self._given)
        return position, jacobian[:, self.limb]

    def equilibrate(self, x: np.ndarray) -> np.ndarray:
        """Zero speeds, compliant fascicles in equilibrium with their tendons."""
        state = np.array(x, float)
        state[self.model.n_coordinates:2 * self.model.n_coordinates] = 0.0
        if not self._equilibrium:
            return state
        return self.model.tendon_equilibrium(state, self.inputs, self._given)

    def restoring_force(self, x: np.ndarray) -> np.ndarray:
        """The force F (N) the point exerts, ``Jᵀ F = f(x)`` (least squares for a redundant limb:
        exact where its free coordinates balance, as after :meth:`displaced`)."""
        _, jacobian = self.kinematics(x)
        forces = self.forcing(x)[self.limb]
        if not self.redundant:
            return np.linalg.solve(jacobian.T, forces)
        return np.linalg.lstsq(jacobian.T, forces, rcond=None)[0]

    def displaced(self, x0: np.ndarray, displacement: np.ndarray) -> np.ndarray:
        """The posture with the point moved by ``displacement`` (m): Newton on the joint angles."""
        target = self.kinematics(x0)[0] + displacement
        if self.redundant:
            return self._displaced_free(x0, target)
        state = np.array(x0, float)
        for _ in range(50):
            position, jacobian = self.kinematics(state)
            error = position - target
            if np.abs(error).max() < 1e-14:
                break
            state[self.limb] -= np.linalg.solve(jacobian, error)
        return self.equilibrate(state)

    def _displaced_free(self, x0: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Redundant limb: the posture with the point at ``target`` and the other coordinates free,
        quasi-static (``f(q) = Jᵀ F``: the generalized forces balance a force at the point only)."""
        limb, m = self.limb, len(self.limb)

        def residual(unknowns: np.ndarray) -> np.ndarray:
            state = np.array(x0, float)
            state[limb] = unknowns[:m]
            state = self.equilibrate(state)
            position, jacobian = self.kinematics(state)
            return np.concatenate([position - target, self.forcing(state)[limb] - jacobian.T @ unknowns[m:]])

        start = np.concatenate([np.asarray(x0, float)[limb], self.restoring_force(self.equilibrate(x0))])
        solved = _newton_free(residual, start, "displaced")
        state = np.array(x0, float)
        state[limb] = solved[:m]
        return self.equilibrate(state)

    def _moving_free(self, x0: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Redundant limb: the joint velocities moving the point at ``velocity`` with the other
        coordinates free, quasi-static (the change of f in steady motion balances a force at the point)."""
        limb, m = self.limb, len(self.limb)
        speeds_of_limb = self.model.n_coordinates + limb
        still = self.equilibrate(x0)
        _, jacobian = self.kinematics(still)
        resting = self.forcing(still)[limb]

        def steady(speeds: np.ndarray) -> np.ndarray:
            state = np.array(still)
            state[speeds_of_limb] = speeds
            return self._motion.steady_state(state)

        def residual(unknowns: np.ndarray) -> np.ndarray:
            change = self.forcing(steady(unknowns[:m]))[limb] - resting
            return np.concatenate([jacobian @ unknowns[:m] - velocity, change - jacobian.T @ unknowns[m:]])

        start = np.concatenate([np.linalg.pinv(jacobian) @ velocity, np.zeros(self.dimension)])
        return steady(_newton_free(residual, start, "moving")[:m])

    # -- the chapter's measurements ---------------------------------------------------------------

    def imbalance(self, x0: np.ndarray) -> Imbalance:
        """The static imbalance of posture x0 (see :class:`Imbalance`)."""
        return self._imbalance_at(self.equilibrate(x0))

    def _imbalance_at(self, base: np.ndarray) -> Imbalance:
        model = self.model
        n = model.n_coordinates
        forces = self.forcing(base)
        acting = np.abs(model.generalized_forces(base, self.inputs, self._given).gravity)
        for name in model.muscles:
            out, schema = model.muscle(name, base, self.inputs, self._given), model.muscle_schema(name)
            acting += np.abs(schema.torque_values(out, model.coordinates))
        largest = float(np.abs(forces).max())
        relative = largest / float(acting.max()) if acting.max() > 0 else (math.inf if largest > ROUNDING_FORCE else 0.0)
        accelerations = model.forward_dynamics(base, self.inputs, self._given)[n:2 * n]
        return Imbalance(accelerations, self.restoring_force(base), relative)

    def _probed(self, x0: np.ndarray, what: str) -> np.ndarray:
        """The equilibrated posture x0; warns (ImpedanceWarning) if it is not a static equilibrium."""
        base = self.equilibrate(x0)
        imbalance = self._imbalance_at(base)
        if not imbalance.relative <= EQUILIBRIUM_TOLERANCE:
            accelerations = ", ".join(f"{joint} {value:.4g}" for joint, value in
                                      zip(self.model.coordinates, imbalance.accelerations))
            force = ", ".join(f"{value:.4g}" for value in imbalance.holding_force)
            warnings.warn(f"{what}: the probed state is not in static equilibrium: joint accelerations "
                          f"{accelerations} rad/s², point '{self.point}' pushes with ({force}) N, the unbalanced "
                          f"generalized force is {imbalance.relative:.3g} of the largest force acting "
                          f"(tolerance {EQUILIBRIUM_TOLERANCE:g}); an impedance needs a posture the model holds "
                          f"by itself", ImpedanceWarning, stacklevel=3)
        return base

    def stiffness_by_displacement(self, x0: np.ndarray, displacement: float = 0.01, count: int = 24) -> Measurement:
        """K (N/m) fitted to the restoring forces of ``count`` displacements of ``displacement`` m."""
        probes = displacement * directions(count, self.dimension)
        base = self._probed(x0, "stiffness_by_displacement")
        forces = np.array([self.restoring_force(self.displaced(base, d)) for d in probes])
        return _fit(probes, forces, "stiffness_by_displacement")

    def moving(self, x0: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """State at posture x0 moving with point velocity ``velocity`` (m/s), in steady motion
        (compliant fascicles by ``tendon_rule``)."""
        if self.redundant:
            return self._moving_free(x0, np.asarray(velocity, float))
        state = self.equilibrate(x0)
        n = self.model.n_coordinates
        _, jacobian = self.kinematics(state)
        state[n + self.limb] = np.linalg.solve(jacobian, velocity)
        return self._motion.steady_state(state)

    def viscosity_by_velocity(self, x0: np.ndarray, speed: float = 0.1, count: int = 24) -> Measurement:
        """B (N s/m) fitted to the restoring-force changes of ``count`` movements at ``speed`` m/s."""
        probes = speed * directions(count, self.dimension)
        still = self.restoring_force(self._probed(x0, "viscosity_by_velocity"))
        forces = np.array([self.restoring_force(self.moving(x0, v)) - still for v in probes])
        return _fit(probes, forces, "viscosity_by_velocity")

    # -- exact derivatives -------------------------------------------------------------------------

    def stiffness_jacobian(self, x0: np.ndarray, gravity: bool = True) -> np.ndarray:
        """K = −J⁻ᵀ (df/dq) J⁻¹ at the equilibrium x0 (compliant fascicles re-equilibrated); for
        a redundant limb ``(J K_q⁻¹ Jᵀ)⁻¹`` with ``K_q = −df/dq`` (:mod:`nmsgen.analyses.endpoint_matrices`)."""
        base = self._probed(x0, "stiffness_jacobian")
        _, point_jacobian = self.kinematics(base)
        limb = np.ix_(self.limb, self.limb)
        return endpoint_matrix(self.joint_stiffness(base, gravity=gravity)[limb], point_jacobian)

    def joint_stiffness(self, base: np.ndarray, gravity: bool = True) -> np.ndarray:
        """K_q = −df/dq (N m/rad) at the equilibrated state ``base`` (compliant fascicles
        re-equilibrated along); ``gravity=False`` leaves gravity's part out."""
        model = self.model
        n = model.n_coordinates
        parameters = self.parameters
        x = ca.MX.sym("x", model.n_states)
        f = self._forcing(x, self.inputs, parameters)
        if not gravity:
            f = f - self._gravity(x, parameters)
        angles = list(range(n))
        derivative = ca.Function("dfdx", [x], [ca.jacobian(f, x)])
        full = np.array(derivative(base))
        dfdq = full[:, angles]
        if self._equilibrium:
            residual = self._residual(x, self.inputs, parameters)
            jacobian = np.array(ca.Function("dRdx", [x], [ca.jacobian(residual, x)])(base))
            dlength = -np.linalg.solve(jacobian[:, self._equilibrium], jacobian[:, angles])
            dfdq = dfdq + full[:, self._equilibrium] @ dlength
        return -dfdq

    # -- attribution -----------------------------------------------------------------------------

    def _parts(self, x: ca.MX) -> dict[str, ca.MX]:
        """The quasi-static generalized forces' ingredients as expressions of the state x: gravity,
        velocity products (with the passive joint limits), and per muscle its moment arms and force
        components; each from the model's forces by source (no inputs)."""
        model = self.model
        values = dict(zip(model.parameters, self.parameters))
        zero = np.zeros(len(model.inputs))
        gravity, velocity_products, _, joint_limits, _ = model_function(self.model, "generalized_forces", x, zero, p=self.parameters)
        parts = {"gravity": gravity}
        for name, outputs in model.muscles.items():
            if f"{name}.activation" not in values:
                raise ModelError(f"muscle '{name}': attribution needs one fiber population with constant activation")
            schema = model.muscle_schema(name)
            out = dict(zip(outputs, model_function(self.model, f"muscle_{name}", x, zero, p=self.parameters)))
            arms = ca.vertcat(*schema.moment_arm_values(out, model.coordinates, zero=0))
            parts[f"{name}.arms"] = arms
            for key in [f for term in self._force_terms(name) for f in term.factors] + [schema.fascicle_force]:
                parts[f"{name}.{key}"] = out[key]
        parts["velocity products"] = velocity_products + joint_limits
        return parts

    def _derivatives(self, base: np.ndarray, wrt: str, direction: np.ndarray | None = None
                     ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Value and derivative of each ingredient: d/dq with re-equilibrated fascicles
        (``wrt='q'``), or d/du in steady motion along point ``direction`` (one-sided)."""
        model = self.model
        n = model.n_coordinates
        variable = ca.MX.sym(wrt, n)
        if wrt == "q":
            x = ca.vertcat(variable, ca.DM(base[n:]))
            point = base[:n]
        else:
            _, jacobian = self.kinematics(base)
            point = np.zeros(n)
            point[self.limb] = self._joint_velocity(jacobian, 1e-9 * np.asarray(direction, float) / np.linalg.norm(direction))
            solved = self._motion.steady_state(np.concatenate([base[:n], point, base[2 * n:]]))
            x = self._motion.steady_expression(ca.vertcat(ca.DM(base[:n]), variable, ca.DM(base[2 * n:])), solved)
        parts = self._parts(x)
        names = list(parts)
        values = ca.Function("parts", [variable], [parts[k] for k in names]).call([point])
        jacobians = [np.array(j) for j in
                     ca.Function("dparts", [variable], [ca.jacobian(parts[k], variable) for k in names]).call([point])]
        if wrt == "q" and self._equilibrium:
            state = ca.MX.sym("x", model.n_states)
            residual = self._residual(state, self.inputs, self.parameters)
            r_x = np.array(ca.Function("dR", [state], [ca.jacobian(residual, state)])(base))
            dlength = -np.linalg.solve(r_x[:, self._equilibrium], r_x[:, :n])
            lengths = ca.MX.sym("l", len(self._equilibrium))
            full = ca.vertcat(*[lengths[self._equilibrium.index(i)] if i in self._equilibrium else ca.DM(base[i])
                                for i in range(model.n_states)])
            along = self._parts(full)
            by_length = ca.Function("dparts_dl", [lengths], [ca.jacobian(along[k], lengths) for k in names]).call(
                [base[self._equilibrium]])
            jacobians = [j + np.array(l) @ dlength for j, l in zip(jacobians, by_length)]
        return {k: (np.array(v).ravel(), j) for k, v, j in zip(names, values, jacobians)}

    def _attribution(self, derivatives: dict[str, tuple[np.ndarray, np.ndarray]], base: np.ndarray
                     ) -> dict[str, np.ndarray]:
        """Per-source derivatives of the generalized forces, mapped to the endpoint: −J⁻ᵀ (·) J⁻¹, or
        −Aᵀ (·) A for a redundant limb (A = K_q⁻¹ Jᵀ K of the total; the parts still add up)."""
        values = dict(zip(self.model.parameters, self.parameters))
        parts = {"gravity": derivatives["gravity"][1], "velocity products": derivatives["velocity products"][1]}
        for name in self.model.muscles:
            arms, d_arms = derivatives[f"{name}.arms"]
            arms = arms.reshape(-1, 1)
            force = derivatives[f"{name}.{self.model.muscle_schema(name).fascicle_force}"][0][0]
            parts[f"{name}: geometry"] = d_arms * force
            for term in self._force_terms(name):
                # Product rule: each factor's change times the term's other factors and parameters.
                scale = math.prod(values[f"{name}.{quantity}"] for quantity in term.parameters)
                for factor in term.factors:
                    others = math.prod(derivatives[f"{name}.{f}"][0][0] for f in term.factors if f != factor)
                    change = derivatives[f"{name}.{factor}"][1]
                    parts[f"{name}: {factor}"] = arms @ (scale * others * change)
        _, jacobian = self.kinematics(base)
        parts = {k: v[np.ix_(self.limb, self.limb)] for k, v in parts.items()}
        inverse = endpoint_motion(-sum(parts.values()), jacobian)   # J⁻¹, or A for a redundant limb
        return {k: -inverse.T @ v @ inverse for k, v in parts.items()}

    def _force_terms(self, name: str):
        """The additive terms of muscle ``name``'s fascicle force, as its muscle model declares them."""
        return muscle_model(self.model.muscle_models[name]).force_terms()

    def stiffness_attribution(self, x0: np.ndarray) -> dict[str, np.ndarray]:
        """The Jacobian stiffness (N/m) split by source; the parts sum to ``stiffness_jacobian``."""
        base = self._probed(x0, "stiffness_attribution")
        return self._attribution(self._derivatives(base, "q"), base)

    def viscosity_attribution(self, x0: np.ndarray, direction: np.ndarray) -> dict[str, np.ndarray]:
        """The one-sided viscosity (N s/m) along ``direction`` split by source; the parts sum to
        ``viscosity_jacobian(x0, direction)``."""
        base = self._probed(x0, "viscosity_attribution")
        return self._attribution(self._derivatives(base, "u", direction), base)

    def viscosity_jacobian(self, x0: np.ndarray, direction: np.ndarray, epsilon: float = 1e-9) -> np.ndarray:
        """B along point direction ``direction``: −J⁻ᵀ (df/du) J⁻¹ with the one-sided slopes of
        motion along it (evaluated at an infinitesimal velocity ``epsilon`` m/s)."""
        model = self.model
        n = model.n_coordinates
        base = self._probed(x0, "viscosity_jacobian")
        _, point_jacobian = self.kinematics(base)
        velocity = epsilon * np.asarray(direction, float) / np.linalg.norm(direction)
        along = np.zeros(n)
        along[self.limb] = (np.linalg.pinv(point_jacobian) if self.redundant else np.linalg.inv(point_jacobian)) @ velocity
        solved = self._motion.steady_state(np.concatenate([base[:n], along, base[2 * n:]]))
        speeds = ca.MX.sym("u", n)
        state = ca.vertcat(ca.DM(base[:n]), speeds, ca.DM(base[2 * n:]))
        f = self._forcing(self._motion.steady_expression(state, solved), self.inputs, self.parameters)
        dfdu = ca.Function("dfdu", [speeds], [ca.jacobian(f, speeds)])
        return endpoint_matrix(-np.array(dfdu(along))[np.ix_(self.limb, self.limb)], point_jacobian)

    def _joint_velocity(self, jacobian: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Joint velocities moving the point at ``velocity``: J⁻¹ v, or the least-norm J⁺ v of a
        redundant limb (the direction whose one-sided slopes the exact viscosity takes)."""
        return np.linalg.solve(jacobian, velocity) if not self.redundant else np.linalg.pinv(jacobian) @ velocity


def endpoint_stiffness(model: CompiledModel, point: str, x0: np.ndarray, parameters: np.ndarray, *,
                       inputs: np.ndarray | None = None, gravity: bool = True,
                       tendon_rule: str = "force_balance") -> np.ndarray:
    """The exact endpoint stiffness K (N/m, d × d, ``F ≈ −K dx``) of ``point`` at the equilibrium
    ``x0``: ``J⁻ᵀ K_q J⁻¹``, or ``(J K_q⁻¹ Jᵀ)⁻¹`` for a redundant limb (its other coordinates
    free, quasi-static), with ``K_q = −df/dq`` from CasADi Jacobians."""
    return EndpointImpedance(model, point, parameters, inputs, tendon_rule).stiffness_jacobian(x0, gravity=gravity)


def endpoint_viscosity(model: CompiledModel, point: str, x0: np.ndarray, direction: np.ndarray,
                       parameters: np.ndarray, *, inputs: np.ndarray | None = None,
                       tendon_rule: str = "force_balance") -> np.ndarray:
    """The exact endpoint viscosity B (N s/m, d × d, ``F ≈ −B v``) of ``point`` at ``x0`` for motion
    along ``direction``: the force–velocity curves' one-sided slopes of that motion,
    ``J⁻ᵀ B_q J⁻¹`` or ``(J B_q⁻¹ Jᵀ)⁻¹`` (redundant limb) with ``B_q = −df/du``."""
    return EndpointImpedance(model, point, parameters, inputs, tendon_rule).viscosity_jacobian(x0, direction)
