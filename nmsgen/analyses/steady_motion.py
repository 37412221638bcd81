"""The steady motion of compliant fascicles while a limb moves at constant speed, for the endpoint
impedance (:mod:`nmsgen.analyses.impedance`, whose module doc gives the two tendon rules): the
fascicles' (length, velocity) pairs that balance tendon and fascicle force as the paths move, by
damped Newton and, where a tendon is nearly slack, by bracketing; and the same as a CasADi
expression (Newton from the solution) for exact derivatives.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..compiled import CompiledModel
from ..errors import ModelError
from .fiber_equilibrium import STATE_SUFFIX as TENDON_FORCE_SUFFIX
from .fiber_equilibrium import tendon_force_states

STEADY_TOLERANCE = 1e-12       # steady-motion residual: force in F0, fascicle velocity in L0/s
ACCEPTED = 1e-9                # steady-motion residual accepted (same units)
SLACK_FORCE = 1e-6             # F0: tendon force below which a muscle with no balance counts as slack


def model_function(model: CompiledModel, function: str, *arguments, p):
    """The compiled model's CasADi function ``function`` on ``arguments``, and on ``p`` unless the
    build folded its parameters (then ``p`` is ignored: they are the folded ones)."""
    if model.takes_parameters:
        return model.functions[function](*arguments, p)
    return model.functions[function](*arguments)


def muscle_outputs(model: CompiledModel, name: str, x: ca.MX, r: ca.MX, p: ca.MX) -> dict[str, ca.MX]:
    """Muscle ``name``'s outputs (force, lengths, velocities, ...) by output name, as expressions."""
    values = model_function(model, f"muscle_{name}", x, r, p=p)
    return dict(zip(model.muscles[name], values if isinstance(values, (list, tuple)) else [values]))


def compliant_muscles(model: CompiledModel) -> list[tuple[str, int]]:
    """The muscles with a compliant tendon and the index of each one's equilibrium state."""
    names = []
    for index in model.equilibrium_states:
        state = model.muscle_states[index - 2 * model.n_coordinates]
        if not state.endswith(TENDON_FORCE_SUFFIX):  # Brown–Scott–Loeb fascicle (length, velocity)
            names.append((state.rsplit(".", 1)[0], index))
    return names


def _refuse_tendon_force_motion(model: CompiledModel, state: np.ndarray) -> None:
    """Steady motion (viscosity, ``moving``) of a muscle whose tendon state is its force (De
    Groote's): no rule yet; refused with its name (its stiffness, at rest, is measured)."""
    n = model.n_coordinates
    muscles = tendon_force_states(model)
    if muscles and np.any(np.asarray(state, float)[n:2 * n] != 0.0):
        raise ModelError(f"endpoint impedance: muscle '{next(iter(muscles))}' has a compliant tendon whose state is its "
                         "force; its steady motion (viscosity) has no rule yet, only its stiffness at rest is "
                         'measured (or give it tendon = "rigid")')


class SteadyMotion:
    """The steady motion of ``model``'s compliant fascicles while the limb moves (the tendon rules of
    :mod:`nmsgen.analyses.impedance`), for one parameter and input vector: :meth:`steady_state`
    numerically, :meth:`steady_expression` as a CasADi expression differentiable in the state."""

    def __init__(self, model: CompiledModel, parameters: np.ndarray, inputs: np.ndarray, tendon_rule: str):
        self.model = model
        self.parameters = parameters
        self.inputs = inputs
        self.tendon_rule = tendon_rule
        # What the compiled model's own methods take: the parameters, or None for a folded build.
        self._given = parameters if model.takes_parameters else None
        compliant = [(index, name) for name, index in compliant_muscles(model)]
        #: The compliant muscles and the indices of their fascicle length states (velocity: the next).
        self.names = [name for _, name in compliant]
        self.lengths = [index for index, _ in compliant]
        x = ca.MX.sym("x", model.n_states)
        r = ca.MX.sym("r", len(model.inputs))
        p = ca.MX.sym("p", len(model.parameters))
        if tendon_rule == "resting_fascicle":
            self._steady = ca.Function("steady_state", [x, r, p], [self._whole_path_velocity(x, r, p, compliant)])
        elif compliant:
            self._balance = self._steady_motion_residual(compliant)
            fascicles = ca.MX.sym("fascicles", 2 * len(compliant))
            self._balance_jacobian = ca.Function("steady_motion_jacobian", [fascicles, x, r, p],
                                                 [ca.jacobian(self._balance(fascicles, x, r, p), fascicles)]).expand()
            self._solver = ca.rootfinder("steady_motion", "newton", self._balance,
                                         {"abstol": ACCEPTED, "max_iter": 20, "error_on_fail": False})

    def _whole_path_velocity(self, x: ca.MX, r: ca.MX, p: ca.MX, compliant: list[tuple[int, str]]) -> ca.MX:
        """``"resting_fascicle"``: each compliant fascicle keeps its length and moves with its path."""
        model = self.model
        moving = x
        for index, name in compliant:
            moving = ca.vertcat(moving[:index + 1], muscle_outputs(self.model, name, x, r, p)[model.muscle_schema(name).path_velocity], moving[index + 2:])
        return moving

    def _with_fascicles(self, x: ca.MX, fascicles: ca.MX) -> ca.MX:
        """``x`` with the compliant fascicles' (length, velocity) pairs taken from ``fascicles``."""
        slots = {}
        for k, index in enumerate(self.lengths):
            slots[index], slots[index + 1] = 2 * k, 2 * k + 1
        return ca.vertcat(*[fascicles[slots[i]] if i in slots else x[i] for i in range(self.model.n_states)])

    def _steady_motion_residual(self, compliant: list[tuple[int, str]]) -> ca.Function:
        """Per compliant muscle, scaled: (F_SE − F_CE)/F0 and (v − V k_SE/(k_SE + ∂F_CE/∂ℓ))/L0,
        as a function of the fascicles' (length, velocity) pairs and the state, inputs, parameters."""
        model = self.model
        fascicles = ca.MX.sym("fascicles", 2 * len(compliant))
        x = ca.MX.sym("x", model.n_states)
        r = ca.MX.sym("r", len(model.inputs))
        p = ca.MX.sym("p", len(model.parameters))
        state = self._with_fascicles(x, fascicles)
        values = dict(zip(model.parameters, self.parameters))
        self._scales = {name: (values[f"{name}.max_isometric_force"], values[f"{name}.optimal_fascicle_length"])
                        for _, name in compliant}
        residuals = []
        for k, (_, name) in enumerate(compliant):
            out, schema = muscle_outputs(self.model, name, state, r, p), model.muscle_schema(name)
            tendon, fascicle = out[schema.tendon_force], out[schema.fascicle_force]
            tendon_stiffness = -ca.jacobian(tendon, fascicles)[2 * k]       # dF_SE/d(L − ℓ), N/m
            fascicle_stiffness = ca.jacobian(fascicle, fascicles)[2 * k]    # ∂F_CE/∂ℓ, N/m
            share = tendon_stiffness / (tendon_stiffness + fascicle_stiffness)
            force_scale, length_scale = self._scales[name]
            residuals += [(tendon - fascicle) / force_scale,
                          (fascicles[2 * k + 1] - share * out[schema.path_velocity]) / length_scale]
        return ca.Function("steady_motion", [fascicles, x, r, p], [ca.vertcat(*residuals)]).expand()

    def steady_expression(self, x: ca.MX, solved: np.ndarray) -> ca.MX:
        """State expression ``x`` (speeds may be symbolic) in steady motion, differentiable in x;
        ``solved`` is the numeric steady state at the point of evaluation (:meth:`steady_state`)."""
        if self.tendon_rule == "resting_fascicle":
            return self._steady(x, self.inputs, self.parameters)
        if not self.lengths:
            return x
        # Newton from the solution: no iteration at the point itself, implicit-function derivatives.
        return self._with_fascicles(x, self._solver(self._pairs(solved), x, self.inputs, self.parameters))

    def _pairs(self, state: np.ndarray) -> np.ndarray:
        return np.asarray(state, float)[np.ravel([[i, i + 1] for i in self.lengths])]

    def _solve_steady_motion(self, state: np.ndarray) -> np.ndarray | None:
        """The fascicles' (length, velocity) pairs in steady motion at ``state`` (speeds set, the
        fascicles at rest in it): damped Newton from the resting lengths; a muscle it leaves
        unconverged (a nearly slack tendon, where the forces are exponentially small) by
        bracketing its length. ``None`` if a muscle's bracket cannot be found."""
        guess = self._pairs(state)
        guess[1::2] = self._share_at_rest(state)
        pairs = self._newton(guess, state)
        residual = np.array(self._balance(pairs, state, self.inputs, self.parameters)).ravel()
        unsettled = np.hypot(residual[0::2], residual[1::2]) >= STEADY_TOLERANCE
        if unsettled.any():
            pairs = self._bracket(pairs, state, unsettled)
        return pairs

    def _share_at_rest(self, state: np.ndarray) -> np.ndarray:
        """Fascicle velocities k_SE/(k_SE + ∂F_CE/∂ℓ) · V at the resting fascicle lengths in ``state``."""
        pairs = self._pairs(state)
        pairs[1::2] = 0.0
        residual = np.array(self._balance(pairs, state, self.inputs, self.parameters)).ravel()
        # The velocity residual at v = 0 is −share · V / L0.
        return -residual[1::2] * np.array([self._scales[name][1] for name in self.names])

    def _newton(self, pairs: np.ndarray, state: np.ndarray) -> np.ndarray:
        """Damped Newton on the steady-motion residual, each muscle's step halved until its own
        residual falls (their equations are independent); a muscle whose step needs more than four
        halvings is left where it is (for :meth:`_bracket`). Returns the last iterate."""
        arguments = (state, self.inputs, self.parameters)
        residual = np.array(self._balance(pairs, *arguments)).ravel()
        stalled = np.zeros(len(self.lengths), bool)
        for _ in range(20):
            sizes = np.hypot(residual[0::2], residual[1::2])
            active = (sizes >= STEADY_TOLERANCE) & ~stalled
            if not active.any():
                break
            try:
                step = -np.linalg.solve(np.array(self._balance_jacobian(pairs, *arguments)), residual)
            except np.linalg.LinAlgError:
                break
            scale = np.where(active, 1.0, 0.0)
            for _ in range(5):
                trial = pairs + np.repeat(scale, 2) * step
                value = np.array(self._balance(trial, *arguments)).ravel()
                worse = ~(np.hypot(value[0::2], value[1::2]) < sizes) & (scale > 0)
                if not worse.any():
                    break
                scale[worse] *= 0.5
            scale[worse] = 0.0
            stalled |= worse
            pairs = pairs + np.repeat(scale, 2) * step
            residual = np.array(self._balance(pairs, *arguments)).ravel()
        return pairs

    def _velocities(self, pairs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """At the lengths in ``pairs``: the velocities v = V k_SE/(k_SE + ∂F_CE/∂ℓ) (fixed point from
        the velocities in ``pairs``; ∂F_CE/∂ℓ depends on v only weakly) and the force residuals
        (F_SE − F_CE)/F0 there."""
        pairs = pairs.copy()
        lengths = np.array([self._scales[name][1] for name in self.names])
        for _ in range(8):  # contracts fast; where it does not (at a slack fascicle's clip), no root is near
            residual = np.array(self._balance(pairs, state, self.inputs, self.parameters)).ravel()
            if np.all(np.abs(residual[1::2]) < 0.1 * STEADY_TOLERANCE):
                return pairs, residual[0::2]
            pairs[1::2] -= residual[1::2] * lengths
        return pairs, np.array(self._balance(pairs, state, self.inputs, self.parameters)).ravel()[0::2]

    def _bracket(self, pairs: np.ndarray, state: np.ndarray, which: np.ndarray) -> np.ndarray | None:
        """Bracketing (Illinois false position, every third step a bisection) on the lengths of the
        muscles in ``which``: the force residual falls from positive (taut tendon, short fascicle)
        to negative (slack tendon); the bracket is grown from the resting length outward."""
        rest = self._pairs(state)[0::2]
        paths = np.array([self.model.muscle(name, state, self.inputs, self._given)[self.model.muscle_schema(name).path_length]
                          for name in self.names])

        def force(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            trial = pairs.copy()
            trial[0::2] = np.where(which, lengths, pairs[0::2])
            return self._velocities(trial, state)

        width = 1e-3 * paths
        low, high = rest - width, rest + width
        for _ in range(60):  # grow the bracket until the residual changes sign in it
            (_, at_low), (_, at_high) = force(low), force(high)
            if ((at_low > 0) & (at_high < 0))[which].all():
                break
            width *= 2
            low = np.where(at_low > 0, low, np.maximum(rest - width, 1e-9 * paths))
            high = np.where(at_high < 0, high, np.minimum(rest + width, paths))
        else:
            return None
        side = np.zeros(len(rest))
        for iteration in range(150):
            gap = np.where(which, at_high - at_low, -1.0)
            bisect = iteration % 3 == 2
            secant = 0.5 * (low + high) if bisect else high - at_high * (high - low) / gap
            middle = np.where(which, np.clip(secant, low, high), pairs[0::2])
            trial, at_middle = force(middle)
            if np.all(((np.abs(at_middle) < ACCEPTED) | (high - low < 1e-12 * paths))[which]):
                break
            positive = at_middle > 0
            # Illinois: halve the retained end's value when the same end is kept twice.
            at_high = np.where(positive & (side > 0), 0.5 * at_high, at_high)
            at_low = np.where(~positive & (side < 0), 0.5 * at_low, at_low)
            low, at_low = np.where(positive, middle, low), np.where(positive, at_middle, at_low)
            high, at_high = np.where(positive, high, middle), np.where(positive, at_high, at_middle)
            side = np.where(positive, 1.0, -1.0)
        # No root (a slack muscle: the force residual jumps where the fascicle force reaches its clip
        # at zero): the taut end of the bracket, where the tendon force is what remains.
        unsettled = which & ~(np.abs(at_middle) < ACCEPTED)
        return force(np.where(unsettled, low, middle))[0] if unsettled.any() else trial

    def steady_state(self, state: np.ndarray) -> np.ndarray:
        """``state`` (speeds set) in steady motion; raises ModelError if a fascicle has none."""
        _refuse_tendon_force_motion(self.model, state)
        if self.tendon_rule == "resting_fascicle":
            return np.array(self._steady(state, self.inputs, self.parameters)).ravel()
        if not self.lengths:
            return np.array(state, float)
        pairs = self._solve_steady_motion(state)
        check = np.array(self._balance(pairs, state, self.inputs, self.parameters)).ravel() if pairs is not None \
            else np.full(2 * len(self.names), np.inf)
        steady = np.array(state, float)
        steady[np.ravel([[i, i + 1] for i in self.lengths])] = pairs if pairs is not None else np.nan
        bad = [name for k, name in enumerate(self.names)
               if not (np.hypot(*check[2 * k:2 * k + 2]) < ACCEPTED or self._slack(name, steady, check[2 * k]))]
        if bad:
            raise ModelError(f"no steady motion (tendon force = fascicle force while the path moves) found for "
                             f"{', '.join(bad)} at this state")
        return steady

    def _slack(self, name: str, state: np.ndarray, force_residual: float) -> bool:
        """Whether muscle ``name`` is slack in ``state``: fascicle force clipped at zero, the tendon
        force left below SLACK_FORCE F0 (then it transmits that, and no balance exists)."""
        out = self.model.muscle(name, state, self.inputs, self._given)
        return out[self.model.muscle_schema(name).fascicle_force] == 0.0 and 0.0 <= force_residual < SLACK_FORCE
