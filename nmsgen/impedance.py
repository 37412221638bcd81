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
        if model.n_coordinates != 2:
            raise ModelError("endpoint impedance needs a planar model with two joints (a square point Jacobian)")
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
