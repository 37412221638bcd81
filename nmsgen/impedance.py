"""Endpoint impedance of a compiled model at a named point: stiffness and viscosity, two ways.

Restoring force: the force the model's point exerts on whatever holds or moves it. At zero
acceleration the generalized forces balance, ``0 = f(x) + Jᵀ F_ext``, so the point pushes with
``F = J⁻ᵀ f(x)`` (planar chains with as many joints as point coordinates, J square). Activations
stay constant (reflex-free).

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
* Quasi-static measurement with compliant tendons: the fascicles are in equilibrium with their
  tendons. After a displacement they are re-equilibrated at the new posture; in steady motion
  the tendon force, hence its length, is constant, so the fascicles take the whole path
  velocity. The force a muscle transmits is then its fascicle (contractile) force, which equals
  the tendon force at equilibrium.

Attribution (``stiffness_attribution``, ``viscosity_attribution``): the exact matrices split into
the contribution of gravity, of each muscle's changing moment arms ("geometry", dr/dq · F) and
of each muscle's force components: its active force-length and force-velocity terms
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
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .compiled import CompiledModel
from .errors import ModelError


@dataclass(frozen=True)
class Ellipse:
    """Of a 2×2 impedance matrix: semi-axes of its symmetric part (largest first, matrix
    units), orientation of the major axis (deg from +x), area (π a b), the antisymmetric part's
    size |K12 − K21|/2, whether the symmetric part is positive definite (``stable``), and whether
    the matrix is zero (no impedance at all, e.g. no viscosity without force–velocity)."""

    axes: tuple[float, float]
    orientation_deg: float
    area: float
    antisymmetric: float
    stable: bool
    zero: bool = False

    def describe(self) -> str:
        if self.zero:
            return "zero"
        text = f"{self.axes[0]:.0f}, {self.axes[1]:.0f}"
        return text if self.stable else text + " (unstable)"


def ellipse(matrix: np.ndarray) -> Ellipse:
    matrix = np.asarray(matrix, float)
    symmetric = 0.5 * (matrix + matrix.T)
    values, vectors = np.linalg.eigh(symmetric)
    order = np.argsort(values)[::-1]
    values, vectors = values[order], vectors[:, order]
    angle = math.degrees(math.atan2(vectors[1, 0], vectors[0, 0])) % 180.0
    zero = bool(np.abs(matrix).max() < 1e-9)
    stable = bool(values.min() > 0) and not zero
    return Ellipse((float(values[0]), float(values[1])), angle,
                   float(math.pi * values[0] * values[1]) if stable else float("nan"),
                   float(abs(matrix[0, 1] - matrix[1, 0]) / 2), stable, zero)


@dataclass(frozen=True)
class Measurement:
    """Per-direction probes (rows: displacement in m or velocity in m/s) and restoring forces (N),
    the fitted matrix (F ≈ −matrix · probe) and the fit's relative RMS residual."""

    probes: np.ndarray
    forces: np.ndarray
    matrix: np.ndarray
    residual: float


def directions(count: int) -> np.ndarray:
    angles = np.arange(count) * 2 * math.pi / count
    return np.stack([np.cos(angles), np.sin(angles)], axis=1)


def _fit(probes: np.ndarray, forces: np.ndarray) -> Measurement:
    solution, *_ = np.linalg.lstsq(probes, -forces, rcond=None)
    matrix = solution.T
    residual = float(np.linalg.norm(forces + probes @ matrix.T) / np.linalg.norm(forces))
    return Measurement(probes, forces, matrix, residual)


class EndpointImpedance:
    """Impedance of ``model`` at point ``point`` for one parameter vector and input vector."""

    def __init__(self, model: CompiledModel, point: str, parameters: np.ndarray, inputs: np.ndarray | None = None):
        if point not in model.points:
            raise ModelError(f"model '{model.name}' has no point '{point}'")
        if model.n_coordinates != 2 or model.point(point, model.initial_state,
                                                   parameters if model.takes_parameters else None)[2].shape != (2, 2):
            raise ModelError("endpoint impedance needs a planar model with two joint coordinates (a square point Jacobian)")
        if not model.takes_parameters:
            raise ModelError("endpoint impedance needs a build with parameters as inputs (gravity is switched off "
                             "through them); compile without fold_parameters")
        self.model = model
        self.point = point
        self.parameters = np.asarray(parameters, float)
        self.inputs = np.zeros(len(model.inputs)) if inputs is None else np.asarray(inputs, float)
        self._build()

    # -- the quasi-static generalized forces, as a CasADi function ------------------------------

    def _build(self) -> None:
        model = self.model
        n = model.n_coordinates
        x = ca.MX.sym("x", model.n_states)
        r = ca.MX.sym("r", len(model.inputs))
        p = ca.MX.sym("p", len(model.parameters))
        extra = [p] if model.takes_parameters else []
        forces = model.functions["forcing"](x, r, *extra)
        path_velocity = {}
        for name, outputs in model.muscles.items():
            values = model.functions[f"muscle_{name}"](x, r, *extra)
            values = dict(zip(outputs, values if isinstance(values, (list, tuple)) else [values]))
            path_velocity[name] = values["path_velocity"]
            for j, joint in enumerate(model.coordinates):
                if f"torque.{joint}" in values:
                    correction = values[f"moment_arm.{joint}"] * values["contractile_force"] - values[f"torque.{joint}"]
                    forces = forces + ca.vertcat(*[correction if k == j else 0 for k in range(n)])
        self._forcing = ca.Function("quasi_static_forcing", [x, r, p], [forces])
        # Steady motion: each compliant fascicle moves with its whole path.
        compliant = [(index, name) for name, index in self._compliant()]
        moving = x
        for index, name in compliant:
            moving = ca.vertcat(moving[:index + 1], path_velocity[name], moving[index + 2:])
        self._steady = ca.Function("steady_state", [x, r, p], [moving])
        self._lengths = [index for index, _ in compliant]
        if self._lengths:
            residual = model.functions["tendon_equilibrium"](x, r, *extra)
            self._residual = ca.Function("residual", [x, r, p], [residual])

    def _compliant(self) -> list[tuple[str, int]]:
        model = self.model
        names = []
        for index in model.equilibrium_states:
            state = model.muscle_states[index - 2 * model.n_coordinates]
            names.append((state.rsplit(".", 1)[0], index))
        return names

    def forcing(self, x: np.ndarray) -> np.ndarray:
        """Quasi-static generalized forces f(x) (N m)."""
        return np.array(self._forcing(x, self.inputs, self.parameters)).ravel()

    def kinematics(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        position, _, jacobian = self.model.point(self.point, x, self.parameters if self.model.takes_parameters else None)
        return position, jacobian

    def equilibrate(self, x: np.ndarray) -> np.ndarray:
        """Zero speeds, compliant fascicles in equilibrium with their tendons."""
        state = np.array(x, float)
        state[self.model.n_coordinates:2 * self.model.n_coordinates] = 0.0
        if not self._lengths:
            return state
        return self.model.tendon_equilibrium(state, self.inputs, self.parameters if self.model.takes_parameters else None)

    def restoring_force(self, x: np.ndarray) -> np.ndarray:
        _, jacobian = self.kinematics(x)
        return np.linalg.solve(jacobian.T, self.forcing(x))

    def displaced(self, x0: np.ndarray, displacement: np.ndarray) -> np.ndarray:
        """The posture with the point moved by ``displacement`` (m): Newton on the joint angles."""
        target = self.kinematics(x0)[0] + displacement
        state = np.array(x0, float)
        n = self.model.n_coordinates
        for _ in range(50):
            position, jacobian = self.kinematics(state)
            error = position - target
            if np.abs(error).max() < 1e-14:
                break
            state[:n] -= np.linalg.solve(jacobian, error)
        return self.equilibrate(state)

    # -- the chapter's measurements ---------------------------------------------------------------

    def stiffness_by_displacement(self, x0: np.ndarray, displacement: float = 0.01, count: int = 24) -> Measurement:
        probes = displacement * directions(count)
        base = self.equilibrate(x0)
        forces = np.array([self.restoring_force(self.displaced(base, d)) for d in probes])
        return _fit(probes, forces)

    def moving(self, x0: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """State at posture x0 moving with point velocity ``velocity`` (m/s), in steady motion."""
        state = self.equilibrate(x0)
        n = self.model.n_coordinates
        _, jacobian = self.kinematics(state)
        state[n:2 * n] = np.linalg.solve(jacobian, velocity)
        return np.array(self._steady(state, self.inputs, self.parameters)).ravel()

    def viscosity_by_velocity(self, x0: np.ndarray, speed: float = 0.1, count: int = 24) -> Measurement:
        probes = speed * directions(count)
        still = self.restoring_force(self.equilibrate(x0))
        forces = np.array([self.restoring_force(self.moving(x0, v)) - still for v in probes])
        return _fit(probes, forces)

    # -- exact derivatives -------------------------------------------------------------------------

    def stiffness_jacobian(self, x0: np.ndarray, gravity: bool = True) -> np.ndarray:
        """K = −J⁻ᵀ (df/dq) J⁻¹ at the equilibrium x0 (compliant fascicles re-equilibrated)."""
        model = self.model
        n = model.n_coordinates
        parameters = self.parameters.copy()
        if not gravity:
            parameters[model.parameters.index("gravity")] = 0.0
        base = self.equilibrate(x0)
        x = ca.MX.sym("x", model.n_states)
        f = self._forcing(x, self.inputs, parameters)
        angles = list(range(n))
        derivative = ca.Function("dfdx", [x], [ca.jacobian(f, x)])
        full = np.array(derivative(base))
        dfdq = full[:, angles]
        if self._lengths:
            residual = self._residual(x, self.inputs, parameters)
            jacobian = np.array(ca.Function("dRdx", [x], [ca.jacobian(residual, x)])(base))
            dlength = -np.linalg.solve(jacobian[:, self._lengths], jacobian[:, angles])
            dfdq = dfdq + full[:, self._lengths] @ dlength
        _, point_jacobian = self.kinematics(base)
        inverse = np.linalg.inv(point_jacobian)
        return -inverse.T @ dfdq @ inverse

    # -- attribution -----------------------------------------------------------------------------

    def _parts(self, x: ca.MX) -> dict[str, ca.MX]:
        """The quasi-static generalized forces' ingredients as expressions of the state x: gravity,
        velocity products, and per muscle its moment arms and force components."""
        model = self.model
        extra = [self.parameters] if model.takes_parameters else []
        values = dict(zip(model.parameters, self.parameters))
        weightless = self.parameters.copy()
        weightless[model.parameters.index("gravity")] = 0.0
        forcing = model.functions["forcing"]
        zero = np.zeros(len(model.inputs))
        gravity = forcing(x, zero, *extra) - forcing(x, zero, *([weightless] if extra else []))
        velocity_products = forcing(x, zero, *extra) - gravity
        parts = {"gravity": gravity}
        for name, outputs in model.muscles.items():
            if f"{name}.activation" not in values:
                raise ModelError(f"muscle '{name}': attribution needs one fiber population with constant activation")
            out = dict(zip(outputs, model.functions[f"muscle_{name}"](x, zero, *extra)))
            arms = ca.vertcat(*[out.get(f"moment_arm.{joint}", 0) for joint in model.coordinates])
            velocity_products -= arms * out["force"]
            parts[f"{name}.arms"] = arms
            for key in ("force_length", "force_velocity", "thick_filament_compression", "passive_stretch",
                        "contractile_force"):
                parts[f"{name}.{key}"] = out[key]
        parts["velocity products"] = velocity_products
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
            x = self._steady(ca.vertcat(ca.DM(base[:n]), variable, ca.DM(base[2 * n:])), self.inputs, self.parameters)
            _, jacobian = self.kinematics(base)
            point = np.linalg.solve(jacobian, 1e-9 * np.asarray(direction, float) / np.linalg.norm(direction))
        parts = self._parts(x)
        names = list(parts)
        values = ca.Function("parts", [variable], [parts[k] for k in names]).call([point])
        jacobians = [np.array(j) for j in
                     ca.Function("dparts", [variable], [ca.jacobian(parts[k], variable) for k in names]).call([point])]
        if wrt == "q" and self._lengths:
            state = ca.MX.sym("x", model.n_states)
            residual = self._residual(state, self.inputs, self.parameters)
            r_x = np.array(ca.Function("dR", [state], [ca.jacobian(residual, state)])(base))
            dlength = -np.linalg.solve(r_x[:, self._lengths], r_x[:, :n])
            lengths = ca.MX.sym("l", len(self._lengths))
            full = ca.vertcat(*[lengths[self._lengths.index(i)] if i in self._lengths else ca.DM(base[i])
                                for i in range(model.n_states)])
            along = self._parts(full)
            by_length = ca.Function("dparts_dl", [lengths], [ca.jacobian(along[k], lengths) for k in names]).call(
                [base[self._lengths]])
            jacobians = [j + np.array(l) @ dlength for j, l in zip(jacobians, by_length)]
        return {k: (np.array(v).ravel(), j) for k, v, j in zip(names, values, jacobians)}

    def _attribution(self, derivatives: dict[str, tuple[np.ndarray, np.ndarray]], base: np.ndarray
                     ) -> dict[str, np.ndarray]:
        """Per-source derivatives of the generalized forces, mapped to the endpoint: −J⁻ᵀ (·) J⁻¹."""
        values = dict(zip(self.model.parameters, self.parameters))
        parts = {"gravity": derivatives["gravity"][1], "velocity products": derivatives["velocity products"][1]}
        for name in self.model.muscles:
            arms, d_arms = derivatives[f"{name}.arms"]
            arms = arms.reshape(-1, 1)
            scale = values[f"{name}.activation"] * values[f"{name}.max_isometric_force"]
            fl, d_fl = derivatives[f"{name}.force_length"]
            fv, d_fv = derivatives[f"{name}.force_velocity"]
            force = derivatives[f"{name}.contractile_force"][0][0]
            parts[f"{name}: geometry"] = d_arms * force
            parts[f"{name}: force_length"] = arms @ (scale * fv[0] * d_fl)
            parts[f"{name}: force_velocity"] = arms @ (scale * fl[0] * d_fv)
            parts[f"{name}: thick_filament_compression"] = arms @ derivatives[f"{name}.thick_filament_compression"][1]
            parts[f"{name}: passive_stretch"] = arms @ derivatives[f"{name}.passive_stretch"][1]
        _, jacobian = self.kinematics(base)
        inverse = np.linalg.inv(jacobian)
        return {k: -inverse.T @ v @ inverse for k, v in parts.items()}

    def stiffness_attribution(self, x0: np.ndarray) -> dict[str, np.ndarray]:
        """The Jacobian stiffness (N/m) split by source; the parts sum to ``stiffness_jacobian``."""
        base = self.equilibrate(x0)
        return self._attribution(self._derivatives(base, "q"), base)

    def viscosity_attribution(self, x0: np.ndarray, direction: np.ndarray) -> dict[str, np.ndarray]:
        """The one-sided viscosity (N s/m) along ``direction`` split by source; the parts sum to
        ``viscosity_jacobian(x0, direction)``."""
        base = self.equilibrate(x0)
        return self._attribution(self._derivatives(base, "u", direction), base)

    def viscosity_jacobian(self, x0: np.ndarray, direction: np.ndarray, epsilon: float = 1e-9) -> np.ndarray:
        """B along point direction ``direction``: −J⁻ᵀ (df/du) J⁻¹ with the one-sided slopes of
        motion along it (evaluated at an infinitesimal velocity ``epsilon`` m/s)."""
        model = self.model
        n = model.n_coordinates
        base = self.equilibrate(x0)
        _, point_jacobian = self.kinematics(base)
        inverse = np.linalg.inv(point_jacobian)
        speeds = ca.MX.sym("u", n)
        state = ca.vertcat(ca.DM(base[:n]), speeds, ca.DM(base[2 * n:]))
        f = self._forcing(self._steady(state, self.inputs, self.parameters), self.inputs, self.parameters)
        dfdu = ca.Function("dfdu", [speeds], [ca.jacobian(f, speeds)])
        along = inverse @ (epsilon * np.asarray(direction, float) / np.linalg.norm(direction))
        return -inverse.T @ np.array(dfdu(along)) @ inverse
