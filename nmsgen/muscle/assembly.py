"""A musculotendon unit as SymPy expressions: geometry, fiber populations, tendon, states.

Geometry gives the path length L(q) (m) and the moment arms r = −∂L/∂q (m; the tension F pulls
the joint angles towards r's sign: generalized force r F). The fascicle:

* no tendon / rigid tendon: fascicle length ``ℓ = L − L0T`` (``L0T = 0`` without tendon) and
  velocity ``L̇``; no states;
* compliant tendon with a lumped junction mass m (Brown & Loeb 2000 section 3.2.1; He et al.
  1991): states ℓ and v = ℓ̇, ``m v̇ = F_SE − F_CE`` (N), tendon length ``L − ℓ`` (no pennation);
  the force on the skeleton is the tendon's.

Forces (muscle-model units F0, see :mod:`.components`):
``F_CE = F0 max(Σ_j w_j Fact_j (FL_j FV_j + Fcompress) + Fstretch, 0)``, with each component
switched on, off or (force-length) frozen at its initial value as the spec says.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import sympy

from ..errors import NmsgenError
from ..parameters import key_letter
from ..spec import Muscle
from . import activation as activation_models
from . import components
from .parameter_sets import FIBER_SETS, GENERIC_KEYS


class InitialStateError(NmsgenError):
    """No consistent initial fascicle length exists for a muscle (the message names it)."""


class Context(Protocol):
    """What the symbolic stage provides to build a muscle."""

    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]
    joint_names: tuple[str, ...]

    def parameter(self, owner: str, quantity: str, letter: str, default: float) -> sympy.Symbol: ...
    def symbol(self, name: str, letter: str, owner: str, extra: str = "") -> sympy.Symbol: ...
    def via_point_position(self, segment: str, x: sympy.Expr, y: sympy.Expr, z: sympy.Expr) -> sympy.Matrix: ...
    def joint_index(self, joint: str) -> int: ...
    def initial_angle(self, joint: str) -> float: ...
    def at_initial_state(self, expression: sympy.Expr) -> float: ...


@dataclass(frozen=True)
class MusculotendonModel:
    """One muscle's expressions. ``states``/``rates``/``initial`` are the ODE states it adds;
    ``inputs`` the model inputs it reads; ``outputs`` named expressions (SI units: lengths m,
    velocities m/s, forces N; force_length/force_velocity/activation dimensionless), including
    each crossed joint's ``moment_arm.<joint>`` (m) and ``torque.<joint>`` (N m);
    ``equilibrium_residual`` (compliant tendon only) is F_SE − F_CE at zero fascicle velocity (N)."""

    name: str
    force: sympy.Expr
    moment_arms: tuple[sympy.Expr, ...]
    states: tuple[sympy.Symbol, ...]
    rates: tuple[sympy.Expr, ...]
    initial: tuple[float, ...]
    inputs: tuple[sympy.Symbol, ...]
    outputs: dict[str, sympy.Expr]
    equilibrium_residual: sympy.Expr | None
    fascicle_length_state: sympy.Symbol | None


def _isometric_force(length: float, muscle: Muscle, generic: dict[str, float],
                     fibers: list[tuple[dict[str, float], float, float]]) -> float:
    """Fascicle force (F0) at normalised ``length``, zero velocity, the spec's initial activations."""
    stretch = components.passive_stretch(length, 0.0, muscle.max_fascicle_length / muscle.optimal_fascicle_length,
                                         generic, viscosity=False) if muscle.passive else 0.0
    compression = components.thick_filament_compression(length, generic) if muscle.passive else 0.0
    active = sum(w * a * ((components.active_force_length(length, p) if muscle.force_length == "on" else 1.0)
                          + compression) for p, w, a in fibers)
    return float(sympy.Max(active + stretch, 0))


def initial_lengths(muscle: Muscle, path_length: float | None, generic: dict[str, float],
                    fibers: list[tuple[dict[str, float], float, float]]) -> tuple[float, float]:
    """(path length, fascicle length) in m at the initial posture.

    ``path_length`` is the geometric length there (``None`` when the spec fixes the fascicle
    length instead). A compliant tendon is in equilibrium: its force equals the fascicle's
    isometric force (Brown & Loeb 2000 section 3.2.1); solved by bisection on the fascicle length.
    """
    L0, tendon = muscle.optimal_fascicle_length, muscle.tendon_length
    if path_length is not None and muscle.tendon != "compliant" and path_length <= tendon:
        raise ValueError(f"the path ({path_length:g} m at the initial posture) is not longer than the tendon "
                         f"({tendon:g} m): the fascicle length would be {path_length - tendon:g} m")
    if path_length is None:
        fascicle = muscle.initial_fascicle_length * L0
        if muscle.tendon != "compliant":
            return fascicle + tendon, fascicle
        force = _isometric_force(muscle.initial_fascicle_length, muscle, generic, fibers)
        if force <= 0:
            raise ValueError("no fascicle force at the initial length, so no tendon equilibrium")
        return fascicle + tendon * float(components.series_elastic_length(force, generic)), fascicle
    if muscle.tendon != "compliant":
        return path_length, path_length - tendon

    def imbalance(fascicle: float) -> float:
        stretch = (path_length - fascicle) / tendon
        return float(components.series_elastic_force(stretch, generic)) - _isometric_force(fascicle / L0, muscle, generic, fibers)

    low, high = 1e-6 * L0, path_length  # imbalance falls from positive (taut tendon) to negative
    if imbalance(low) < 0 or imbalance(high) > 0:
        raise ValueError(f"no fascicle length balances the tendon at path length {path_length:g} m")
    for _ in range(200):
        middle = 0.5 * (low + high)
        if imbalance(middle) > 0:
            low = middle
        else:
            high = middle
    return path_length, 0.5 * (low + high)


def build(muscle: Muscle, context: Context) -> MusculotendonModel:
    """The expressions of ``muscle`` in the model described by ``context``."""
    name = muscle.name
    single = len(muscle.fibers) == 1

    def owner(fiber) -> str:
        return name if single else f"{name}.{fiber.name}"

    # Parameters: muscle-level, generic (shared), and per fiber population.
    F0 = context.parameter(name, "max_isometric_force", "F_0", muscle.max_isometric_force)
    L0 = context.parameter(name, "optimal_fascicle_length", "L_0", muscle.optimal_fascicle_length)
    Lmax = context.parameter(name, "max_fascicle_length", r"L_{\mathrm{max}}", muscle.max_fascicle_length)
    first = muscle.fibers[0]
    generic_numbers = {k: float(dict(first.overrides).get(k, FIBER_SETS[first.parameter_set][k])) for k in GENERIC_KEYS}
    generic = {k: context.parameter(name, k, key_letter(k), generic_numbers[k]) for k in GENERIC_KEYS}
    fiber_numbers, fiber_symbols = [], []
    for fiber in muscle.fibers:
        values = dict(FIBER_SETS[fiber.parameter_set], **dict(fiber.overrides))
        own = {k: float(v) for k, v in values.items() if k not in GENERIC_KEYS}
        fiber_numbers.append((own, fiber.fraction, fiber.activation.level))
        symbols = {k: context.parameter(owner(fiber), k, key_letter(k), v) for k, v in own.items()}
        symbols.update(generic)
        fiber_symbols.append(symbols)
    numeric_fibers = [({**generic_numbers, **p}, w, a) for p, w, a in fiber_numbers]

    # Geometry: path length and its rate.
    n = len(context.coordinates)
    # Each source's states as (state, its rate, its initial value), so no state gets another's rate.
    geometry_states: list[tuple[sympy.Symbol, sympy.Expr, float]] = []
    fascicle_states: list[tuple[sympy.Symbol, sympy.Expr, float]] = []
    activation_states: list[tuple[sympy.Symbol, sympy.Expr, float]] = []
    inputs: list[sympy.Symbol] = []
    gradient = [sympy.S.Zero] * n
    if muscle.geometry == "path":
        points = [context.via_point_position(
            v.segment, context.parameter(name, f"point_{k}_x", f"x_{k}", v.x),
            context.parameter(name, f"point_{k}_y", f"y_{k}", v.y),
            context.parameter(name, f"point_{k}_z", f"z_{k}", v.z) if v.z else sympy.S.Zero)
            for k, v in enumerate(muscle.path)]
        path = sympy.Add(*(sympy.sqrt(sum((bi - ai) ** 2 for ai, bi in zip(a, b))) for a, b in zip(points, points[1:])))
        geometric_length = context.at_initial_state(path)
    else:
        geometric_length = muscle.path_length
    try:
        initial_path, initial_fascicle = initial_lengths(muscle, geometric_length, generic_numbers, numeric_fibers)
    except ValueError as error:
        raise InitialStateError(str(error)) from None
    if muscle.geometry == "prescribed":
        path = context.symbol(f"{name}.path_length", "L", name)
        path_rate = context.symbol(f"{name}.path_velocity", r"\dot{L}", name)
        geometry_states.append((path, path_rate, initial_path))
        inputs.append(path_rate)
    elif muscle.geometry == "path":
        gradient = [sympy.diff(path, q) for q in context.coordinates]
    else:
        reference = context.parameter(name, "path_length", "L", initial_path)
        path = reference
        if muscle.geometry == "constant":
            for joint, arm in muscle.moment_arms:
                index = context.joint_index(joint)
                r = context.parameter(f"{name}.{joint}", "moment_arm", "r", arm)
                path -= r * (context.coordinates[index] - context.initial_angle(joint))
        else:
            for joint, coefficients in muscle.polynomials:
                index = context.joint_index(joint)
                q, q0 = context.coordinates[index], context.initial_angle(joint)
                for k, c in enumerate(coefficients):
                    ck = context.parameter(f"{name}.{joint}", f"c{k}", f"c_{k}", c)
                    path -= ck * (q ** (k + 1) - sympy.Float(q0) ** (k + 1)) / (k + 1)
        gradient = [sympy.diff(path, q) for q in context.coordinates]
    if muscle.geometry != "prescribed":
        path_rate = sympy.Add(*(g * u for g, u in zip(gradient, context.speeds)))
    moment_arms = tuple(-g for g in gradient)

    # Fascicle kinematics.
    tendon_length = context.parameter(name, "tendon_length", "L_{0T}", muscle.tendon_length) \
        if muscle.tendon != "none" else sympy.S.Zero
    fascicle_state = None
    if muscle.tendon == "compliant":
        fascicle = context.symbol(f"{name}.fascicle_length", r"\ell", name)
        fascicle_rate = context.symbol(f"{name}.fascicle_velocity", r"\dot{\ell}", name)
        fascicle_state = fascicle
    else:
        fascicle, fascicle_rate = path - tendon_length, path_rate
    L, V = fascicle / L0, fascicle_rate / L0

    # Activation of each population.
    activations: list[sympy.Expr] = []
    outputs: dict[str, sympy.Expr] = {}
    for fiber, symbols, (numbers, _, _) in zip(muscle.fibers, fiber_symbols, fiber_numbers):
        who = owner(fiber)
        kind = fiber.activation.kind
        if kind == "constant":
            a = context.parameter(who, "activation", "a", fiber.activation.level)
        elif kind == "input":
            a = context.symbol(f"{who}.activation", "a", who)
            inputs.append(a)
        elif kind == "first_order":
            excitation = context.symbol(f"{who}.excitation", "e", who)
            state = context.symbol(f"{who}.activation", "a", who)
            model = activation_models.first_order(
                excitation, state, context.parameter(who, "rise_time", r"T_{\mathrm{rise}}", fiber.activation.rise_time),
                context.parameter(who, "fall_time", r"T_{\mathrm{fall}}", fiber.activation.fall_time), fiber.activation.level)
            inputs.append(excitation)
            activation_states += zip(model.states, model.rates, model.initial)
            a = model.activation
        else:
            missing = [k for k in (("Tf1", "Tf2", "Tf3", "Tf4") + (("cY", "VY", "TY") if "cY" in numbers else ("aS1", "aS2", "TS")))
                       if k not in symbols]
            if missing:
                raise KeyError(f"Virtual Muscle activation needs {', '.join(missing)}, "
                               f"which parameter set '{fiber.parameter_set}' lacks; give them under overrides")
            firing = context.symbol(f"{who}.firing_rate", r"f_{\mathrm{env}}", who)
            model = activation_models.virtual_muscle(
                firing, L, V, symbols, lambda state: context.symbol(f"{who}.{state}", key_letter(state), who),
                initial_fascicle / muscle.optimal_fascicle_length, slow="cY" in numbers)
            inputs.append(firing)
            activation_states += zip(model.states, model.rates, model.initial)
            a = model.activation
        activations.append(a)
        outputs[f"activation.{fiber.name}" if not single else "activation"] = a

    # Components.
    frozen = context.parameter(name, "frozen_fascicle_length", r"L_{\mathrm{frozen}}",
                               initial_fascicle / muscle.optimal_fascicle_length) if muscle.force_length == "frozen" else None

    def fiber_term(symbols, at_velocity) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
        if muscle.force_length == "on":
            fl = components.active_force_length(L, symbols)
        elif muscle.force_length == "frozen":
            fl = components.active_force_length(frozen, symbols)
        else:
            fl = sympy.S.One
        fv = components.force_velocity(at_velocity, L, symbols) if muscle.force_velocity else sympy.S.One
        return fl, fv, fl * fv

    compression = components.thick_filament_compression(L, generic) if muscle.passive else sympy.S.Zero
    stretch = components.passive_stretch(L, V, Lmax / L0, generic, viscosity=muscle.passive_viscosity) \
        if muscle.passive else sympy.S.Zero
    terms = [fiber_term(symbols, V) for symbols in fiber_symbols]
    fractions = tuple(sympy.Float(f.fraction) if not single else sympy.S.One for f in muscle.fibers)
    contractile = F0 * components.contractile_force(tuple(activations), fractions, tuple(t[2] for t in terms),
                                                    compression, stretch)
    for fiber, (fl, fv, _) in zip(muscle.fibers, terms):
        suffix = "" if single else f".{fiber.name}"
        outputs[f"force_length{suffix}"] = fl
        outputs[f"force_velocity{suffix}"] = fv
    outputs["passive_stretch"] = F0 * stretch
    outputs["thick_filament_compression"] = F0 * compression * sympy.Add(*(w * a for w, a in zip(fractions, activations)))
    outputs["contractile_force"] = contractile
    residual = None
    if muscle.tendon == "compliant":
        tendon_force = F0 * components.series_elastic_force((path - fascicle) / tendon_length, generic)
        mass = context.parameter(name, "junction_mass", "m_J", muscle.junction_mass)
        fascicle_states += [(fascicle, fascicle_rate, initial_fascicle),
                            (fascicle_rate, (tendon_force - contractile) / mass, 0.0)]
        static_terms = [fiber_term(symbols, sympy.S.Zero)[2] for symbols in fiber_symbols]
        static_stretch = components.passive_stretch(L, 0, Lmax / L0, generic, viscosity=False) if muscle.passive else 0
        static = F0 * components.contractile_force(tuple(activations), fractions, tuple(static_terms), compression,
                                                   static_stretch)
        residual = tendon_force - static
        force = tendon_force
        outputs["tendon_force"] = tendon_force
    else:
        force = contractile
    outputs.update({"path_length": path, "path_velocity": path_rate, "fascicle_length": fascicle,
                    "fascicle_velocity": fascicle_rate, "force": force})
    for joint, arm in zip(context.joint_names, moment_arms):
        if arm != 0:
            outputs[f"moment_arm.{joint}"] = arm
            outputs[f"torque.{joint}"] = arm * force
    entries = geometry_states + fascicle_states + activation_states
    states, rates, initial = (tuple(entry[k] for entry in entries) for k in range(3))
    return MusculotendonModel(name, force, moment_arms, states, rates, initial, tuple(inputs),
                              outputs, residual, fascicle_state)
