"""MuJoCo's dynamics of an exported model reduced to nmsgen's independent coordinates.

A coupled coordinate is a MuJoCo joint tied to its independent one by an equality constraint. At
a state of the independent joints (by name) the dependent joints are solved from MuJoCo's own
equality residual (Newton on ``efc_pos`` with ``efc_J``), and G = ∂q_all/∂q_independent comes
from the same Jacobian (−J_dep⁻¹ J_ind), so nothing here evaluates nmsgen's coupler functions.
Then ``Gᵀ M G`` is the mass matrix of the independent coordinates and
``Gᵀ M G ü = −Gᵀ (bias + M Ġ u)`` their accelerations (Ġ u by a central difference of G
along the motion).
"""
from __future__ import annotations

import mujoco
import numpy as np


def _equality_rows(model, data) -> tuple[np.ndarray, np.ndarray]:
    mujoco.mj_forward(model, data)
    rows = np.nonzero(np.asarray(data.efc_type) == mujoco.mjtConstraint.mjCNSTR_EQUALITY)[0]
    if not len(rows):
        return np.zeros((0, model.nv)), np.zeros(0)
    jacobian = np.asarray(data.efc_J).reshape(data.nefc, model.nv)
    return jacobian[rows], np.asarray(data.efc_pos)[rows]


def _place(model, data, free: dict[str, float], speeds: dict[str, float] | None = None) -> np.ndarray:
    """Set the independent joints, solve the dependent ones; G (nv × len(free))."""
    names = list(free)
    free_dofs = [model.joint(n).dofadr[0] for n in names]
    others = [j for j in range(model.njnt) if model.joint(j).name not in free]
    dependent_dofs = [model.jnt_dofadr[j] for j in others]
    dependent_q = [model.jnt_qposadr[j] for j in others]
    for name, value in free.items():
        data.qpos[model.joint(name).qposadr[0]] = value
    for _ in range(30):
        jacobian, residual = _equality_rows(model, data)
        if not len(residual) or np.abs(residual).max() < 1e-15:
            break
        step = np.linalg.lstsq(jacobian[:, dependent_dofs], residual, rcond=None)[0]
        data.qpos[dependent_q] -= step
    jacobian, _ = _equality_rows(model, data)
    g = np.zeros((model.nv, len(names)))
    g[free_dofs, range(len(names))] = 1.0
    if len(dependent_dofs):
        g[dependent_dofs] = -np.linalg.solve(jacobian[:, dependent_dofs], jacobian[:, free_dofs])
    if speeds is not None:
        data.qvel[:] = g @ np.array([speeds[n] for n in names])
    mujoco.mj_forward(model, data)
    return g


def reduced_mass_matrix(model, data, free: dict[str, float]) -> np.ndarray:
    """Gᵀ M G at the independent joints' values ``free`` (by name, in that order)."""
    g = _place(model, data, free)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return g.T @ full @ g


def reduced_accelerations(model, data, free: dict[str, float], speeds: dict[str, float],
                          step: float = 1e-6) -> np.ndarray:
    """The independent joints' accelerations, without any actuator or constraint force but the
    couplers' (joint limits do not act: the tree's own dynamics, as nmsgen's with zero inputs)."""
    u = np.array([speeds[n] for n in free])
    ahead = _place(model, data, {n: q + step * v for (n, q), v in zip(free.items(), u)})
    behind = _place(model, data, {n: q - step * v for (n, q), v in zip(free.items(), u)})
    g_dot_u = (ahead - behind) @ u / (2 * step)
    g = _place(model, data, free, speeds)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    return np.linalg.solve(g.T @ full @ g, -g.T @ (np.asarray(data.qfrc_bias) + full @ g_dot_u))
