"""Fiber–tendon equilibrium of muscles whose compliant-tendon state is the tendon force itself
(De Groote et al. 2016's ``<muscle>.normalized_tendon_force``, OpenSim's explicit mode).

Such a state fixes the muscle's force whatever the activation: the explicit dynamics choose the
fiber velocity that makes the fiber carry it. A steady state at a given activation a, path
length and zero fiber velocity is the normalized tendon force F̃_T at which the fiber force
along the tendon equals the tendon's:

    F0 F̃_T = F0 (a f_L(l̃_M) + f_PE(l̃_M)) cos α,   l_M = √((L − l_Ts f_T⁻¹(F̃_T))² + h²),

the model's ``tendon_equilibrium`` residual (N), the same equation as OpenSim's
``DeGrooteFregly2016Muscle::computeInitialFiberEquilibrium`` at zero lengthening speed. It is
solved as OpenSim does, by bisection on F̃_T ∈ [0, 5] (:data:`FORCE_RANGE`), then polished by
Newton's method (CasADi ``rootfinder``); :func:`equilibrium_expression` is the same root as a
CasADi expression of the state, inputs and parameters (implicit-function derivatives), for
Jacobians through it.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..compiled import CompiledModel
from ..errors import ModelError

#: The bracket of the normalized tendon force searched (OpenSim's m_minNormTendonForce, m_maxNormTendonForce).
FORCE_RANGE = (0.0, 5.0)
STATE_SUFFIX = ".normalized_tendon_force"


def tendon_force_states(model: CompiledModel) -> dict[str, tuple[int, int]]:
    """Muscle name -> (index of its ``normalized_tendon_force`` state, its row of the model's
    ``tendon_equilibrium`` residual), for every muscle whose tendon state is its force."""
    found = {}
    for row, index in enumerate(model.equilibrium_states):
        name = model.state_names[index]
        if name.endswith(STATE_SUFFIX):
            found[name[:-len(STATE_SUFFIX)]] = (index, row)
    return found


def _arguments(model: CompiledModel, x, r, parameters) -> list:
    return [x, r] + ([parameters] if model.takes_parameters else [])


def _residual_function(model: CompiledModel, muscle: str) -> ca.Function:
    """``(F̃_T, x, r, p) -> residual / F0`` of one muscle, its tendon force taken from F̃_T."""
    index, row = tendon_force_states(model)[muscle]
    force = ca.MX.sym("force")
    x = ca.MX.sym("x", model.n_states)
    r = ca.MX.sym("r", len(model.inputs))
    p = ca.MX.sym("p", len(model.parameters))
    state = ca.vertcat(x[:index], force, x[index + 1:])
    residual = model.functions["tendon_equilibrium"](*_arguments(model, state, r, p))[row]
    scale = p[model.parameters.index(f"{muscle}.max_isometric_force")] if model.takes_parameters else \
        model.folded_parameters[model.parameters.index(f"{muscle}.max_isometric_force")]
    return ca.Function(f"equilibrium_{muscle}", [force, x, r, p], [residual / scale])


def equilibrate_tendon_forces(model: CompiledModel, x: np.ndarray, r: np.ndarray | None = None,
                              parameters: np.ndarray | None = None, muscles=None) -> np.ndarray:
    """``x`` with the normalized tendon force of each muscle in ``muscles`` (default: all of
    :func:`tendon_force_states`) set to its fiber–tendon equilibrium at zero fiber velocity, at
    the activation, posture and parameters given. :class:`~nmsgen.errors.ModelError` names a
    muscle whose residual does not change sign on :data:`FORCE_RANGE`."""
    state = np.array(x, dtype=float)
    r = np.zeros(len(model.inputs)) if r is None else np.asarray(r, float)
    p = (model.parameter_vector() if parameters is None else np.asarray(parameters, float)) \
        if model.takes_parameters else np.zeros(len(model.parameters))
    for muscle in (tendon_force_states(model) if muscles is None else muscles):
        index = tendon_force_states(model)[muscle][0]
        residual = _residual_function(model, muscle)

        def value(force: float) -> float:
            return float(residual(force, state, r, p))

        low, high = FORCE_RANGE
        at_low, at_high = value(low), value(high)
        if not (np.isfinite(at_low) and np.isfinite(at_high)) or at_low * at_high > 0:
            raise ModelError(f"muscle '{muscle}': no normalized tendon force in {FORCE_RANGE} balances the tendon "
                             f"with the fiber at this state (residual {at_low:.3g} and {at_high:.3g} F0 at the ends)")
        for _ in range(60):
            middle = 0.5 * (low + high)
            at_middle = value(middle)
            if (at_middle > 0) == (at_high > 0):
                high, at_high = middle, at_middle
            else:
                low, at_low = middle, at_middle
        newton = ca.rootfinder(f"polish_{muscle}", "newton", ca.Function("g", [residual.mx_in(0), residual.mx_in(1)],
                               [residual(residual.mx_in(0), residual.mx_in(1), r, p)]),
                               {"abstol": 1e-14, "max_iter": 20, "error_on_fail": False})
        polished = float(newton(0.5 * (low + high), state))
        state[index] = polished if low - 1e-9 <= polished <= high + 1e-9 else 0.5 * (low + high)
    return state


def equilibrium_expression(model: CompiledModel, x: ca.MX, r, parameters, solved: np.ndarray, muscles=None) -> ca.MX:
    """The state expression ``x`` with each muscle's normalized tendon force replaced by its
    equilibrium root as a CasADi expression of ``x``, ``r`` and ``parameters`` (Newton from the
    numeric root in ``solved``, so that derivatives are those of the implicit function)."""
    for muscle in (tendon_force_states(model) if muscles is None else muscles):
        index = tendon_force_states(model)[muscle][0]
        residual = _residual_function(model, muscle)
        force, state = ca.MX.sym("force"), ca.MX.sym("x", model.n_states)
        p = ca.MX.sym("p", len(model.parameters))
        rs = ca.MX.sym("r", len(model.inputs))
        root = ca.rootfinder(f"equilibrium_{muscle}", "newton",
                             ca.Function("g", [force, ca.vertcat(state, rs, p)], [residual(force, state, rs, p)]),
                             {"abstol": 1e-14, "max_iter": 20, "error_on_fail": False})
        p_value = parameters if model.takes_parameters else ca.DM.zeros(len(model.parameters))
        value = root(float(solved[index]), ca.vertcat(x, r, p_value))
        x = ca.vertcat(x[:index], value, x[index + 1:])
    return x
