"""Exact maps between generalized (joint-space) and endpoint impedance, and their ellipses.

A named point with Jacobian ``J`` (d × n, m/rad; d = 2 for planar models, 3 for spatial ones)
and a generalized stiffness ``K_q = −df/dq`` (n × n, N m/rad; or a generalized viscosity
``B_q = −df/du``, N m s/rad) give the endpoint matrix (N/m, or N s/m):

* ``n = d`` (J square): ``K = J⁻ᵀ K_q J⁻¹`` — each endpoint displacement fixes the joint
  displacement ``dq = J⁻¹ dx``.
* ``n > d`` (a redundant limb): the compliance form ``K = C⁻¹`` with ``C = J K_q⁻¹ Jᵀ``. It
  assumes the coordinates the point does not fix are free and settle quasi-statically: an
  endpoint force F moves the joints by ``K_q⁻¹ Jᵀ F`` (the limb held only at the point, no
  other constraint, inertia and rates neglected), so ``dq = A dx`` with ``A = K_q⁻¹ Jᵀ K``. It
  needs K_q invertible (every coordinate restrained) and C invertible (the point free to move in
  every direction); otherwise it refuses. ``K = Aᵀ K_q A`` holds as well, so parts of K_q map
  to parts of K that add up to it (the attribution's form).
* ``n < d``: refused (the point cannot be displaced in every direction).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

SINGULAR = 1e12   # condition number above which J, K_q or C counts as singular


def _invertible(matrix: np.ndarray, what: str) -> None:
    if not np.isfinite(matrix).all() or np.linalg.cond(matrix) > SINGULAR:
        raise ModelError(f"endpoint impedance: {what} is singular (condition number > {SINGULAR:g}); "
                         f"there is no endpoint matrix at this posture")


def endpoint_motion(generalized: np.ndarray, jacobian: np.ndarray) -> np.ndarray:
    """The joint displacement per endpoint displacement, ``A`` (n × d, rad/m): ``J⁻¹`` where J is
    square, ``K_q⁻¹ Jᵀ (J K_q⁻¹ Jᵀ)⁻¹`` where the limb is redundant (module doc), for the
    generalized matrix ``generalized`` (K_q or B_q) and point Jacobian ``jacobian``."""
    jacobian = np.asarray(jacobian, float)
    d, n = jacobian.shape
    if n < d:
        raise ModelError(f"endpoint impedance: the point has {d} coordinates but the limb only {n} joint "
                         f"coordinates; it cannot be displaced in every direction")
    if n == d:
        _invertible(jacobian, "the point Jacobian J")
        return np.linalg.inv(jacobian)
    generalized = np.asarray(generalized, float)
    _invertible(generalized, "the generalized matrix K_q (or B_q) of the redundant limb (a coordinate is unrestrained)")
    flexible = np.linalg.solve(generalized, jacobian.T)          # K_q⁻¹ Jᵀ
    compliance = jacobian @ flexible                              # C = J K_q⁻¹ Jᵀ
    _invertible(compliance, "the endpoint compliance C = J K_q⁻¹ Jᵀ")
    return flexible @ np.linalg.inv(compliance)


def endpoint_matrix(generalized: np.ndarray, jacobian: np.ndarray) -> np.ndarray:
    """The endpoint stiffness (or viscosity) of generalized matrix K_q (or B_q) through point
    Jacobian J: ``J⁻ᵀ K_q J⁻¹`` (J square) or ``(J K_q⁻¹ Jᵀ)⁻¹`` (redundant limb; module doc)."""
    generalized = np.asarray(generalized, float)
    jacobian = np.asarray(jacobian, float)
    d, n = jacobian.shape
    if n <= d:
        inverse = endpoint_motion(generalized, jacobian)
        return inverse.T @ generalized @ inverse
    _invertible(generalized, "the generalized matrix K_q (or B_q) of the redundant limb (a coordinate is unrestrained)")
    compliance = jacobian @ np.linalg.solve(generalized, jacobian.T)
    _invertible(compliance, "the endpoint compliance C = J K_q⁻¹ Jᵀ")
    return np.linalg.inv(compliance)


def directions(count: int, dimension: int = 2) -> np.ndarray:
    """``count`` unit vectors (rows): evenly spaced angles from +x in the plane (dimension 2), or a
    Fibonacci lattice on the sphere (dimension 3)."""
    if dimension == 2:
        angles = np.arange(count) * 2 * math.pi / count
        return np.stack([np.cos(angles), np.sin(angles)], axis=1)
    if dimension == 3:
        k = np.arange(count) + 0.5
        z = 1 - 2 * k / count
        azimuth = k * math.pi * (3 - math.sqrt(5))
        ring = np.sqrt(1 - z * z)
        return np.stack([ring * np.cos(azimuth), ring * np.sin(azimuth), z], axis=1)
    raise ModelError(f"directions: dimension {dimension}; choose 2 or 3")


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
    """The :class:`Ellipse` of a 2×2 matrix (a 3×3 one has an :func:`ellipsoid`)."""
    matrix = np.asarray(matrix, float)
    if matrix.shape != (2, 2):
        raise ModelError(f"ellipse: needs a 2×2 matrix, got {matrix.shape}; a 3×3 matrix has an ellipsoid()")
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
class Ellipsoid:
    """Of a 3×3 impedance matrix: semi-axes of its symmetric part (largest first, matrix units),
    their unit directions (rows, in the model frame; each sign fixed so its largest component is
    positive), volume (4/3 π a b c), the antisymmetric part's size (its largest entry), whether
    the symmetric part is positive definite (``stable``), and whether the matrix is zero."""

    axes: tuple[float, float, float]
    directions: tuple[tuple[float, float, float], ...]
    volume: float
    antisymmetric: float
    stable: bool
    zero: bool = False


def ellipsoid(matrix: np.ndarray) -> Ellipsoid:
    """The :class:`Ellipsoid` of a 3×3 matrix."""
    matrix = np.asarray(matrix, float)
    if matrix.shape != (3, 3):
        raise ModelError(f"ellipsoid: needs a 3×3 matrix, got {matrix.shape}")
    symmetric = 0.5 * (matrix + matrix.T)
    values, vectors = np.linalg.eigh(symmetric)
    order = np.argsort(values)[::-1]
    values, vectors = values[order], vectors[:, order].T
    vectors = np.array([v * np.sign(v[np.argmax(np.abs(v))]) for v in vectors])
    zero = bool(np.abs(matrix).max() < 1e-9)
    stable = bool(values.min() > 0) and not zero
    return Ellipsoid(tuple(float(v) for v in values), tuple(tuple(float(c) for c in v) for v in vectors),
                     float(4 / 3 * math.pi * np.prod(values)) if stable else float("nan"),
                     float(np.abs(0.5 * (matrix - matrix.T)).max()), stable, zero)
