"""The Brown–Scott–Loeb musculotendon model (Brown, Scott & Loeb 1996; Brown & Loeb 2000):
fiber populations, passive elements, tendon and junction mass, as a :class:`~.model.MuscleModel`.

The fascicle:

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

from typing import Mapping

import sympy

from ..parameters import key_letter
from ..spec import Muscle
from . import components
from .activation import FiberState, build_activation
from .model import Context, ForceTerm, InitialStateError, MuscleDynamics
from .outputs import Output
from .parameter_sets import FIBER_SETS, GENERIC_KEYS
from .pathways import build_pathway
from .registry import register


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


class BrownScottLoeb:
    """The Brown–Scott–Loeb model (module doc); registered as ``brown_scott_loeb``."""

    name = "brown_scott_loeb"

    def build(self, muscle: Muscle, context: Context) -> MuscleDynamics:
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

        # Geometry: the initial fascicle length follows from the pathway's initial length.
        initial: dict[str, float] = {}

        def initial_path_length(geometric: float | None) -> float:
            try:
                initial["path"], initial["fascicle"] = initial_lengths(muscle, geometric, generic_numbers,
                                                                       numeric_fibers)
            except ValueError as error:
                raise InitialStateError(str(error)) from None
            return initial["path"]

        pathway = build_pathway(muscle, context, initial_path_length)
        path, path_rate = pathway.length, pathway.rate
        initial_fascicle = initial["fascicle"]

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
        activation_states: list[tuple[sympy.Symbol, sympy.Expr, float]] = []
        inputs: list[sympy.Symbol] = []
        outputs: list[tuple[Output, sympy.Expr]] = []
        for fiber, symbols in zip(muscle.fibers, fiber_symbols):
            dynamics = build_activation(FiberState(fiber, owner(fiber), symbols, L, V,
                                                   initial_fascicle / muscle.optimal_fascicle_length), context)
            inputs += dynamics.inputs
            activation_states += zip(dynamics.states, dynamics.rates, dynamics.initial)
            activations.append(dynamics.activation)
            outputs.append((Output("activation" if single else f"activation.{fiber.name}", "",
                                   f"activation of fibers '{fiber.name}'"), dynamics.activation))

        # Components.
        frozen = context.parameter(name, "frozen_fascicle_length", r"L_{\mathrm{frozen}}",
                                   initial_fascicle / muscle.optimal_fascicle_length) \
            if muscle.force_length == "frozen" else None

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
            outputs.append((Output(f"force_length{suffix}", "", f"active force-length factor FL of '{fiber.name}'"), fl))
            outputs.append((Output(f"force_velocity{suffix}", "", f"force-velocity factor FV of '{fiber.name}'"), fv))
        outputs.append((Output("passive_stretch", "N", "passive stretch element force"), F0 * stretch))
        outputs.append((Output("thick_filament_compression", "N", "thick-filament compression force (activated)"),
                        F0 * compression * sympy.Add(*(w * a for w, a in zip(fractions, activations)))))
        fascicle_states: list[tuple[sympy.Symbol, sympy.Expr, float]] = []
        tendon_force = static = None
        if muscle.tendon == "compliant":
            tendon_force = F0 * components.series_elastic_force((path - fascicle) / tendon_length, generic)
            mass = context.parameter(name, "junction_mass", "m_J", muscle.junction_mass)
            fascicle_states += [(fascicle, fascicle_rate, initial_fascicle),
                                (fascicle_rate, (tendon_force - contractile) / mass, 0.0)]
            static_terms = [fiber_term(symbols, sympy.S.Zero)[2] for symbols in fiber_symbols]
            static_stretch = components.passive_stretch(L, 0, Lmax / L0, generic, viscosity=False) \
                if muscle.passive else 0
            static = F0 * components.contractile_force(tuple(activations), fractions, tuple(static_terms),
                                                       compression, static_stretch)
        entries = fascicle_states + activation_states
        states, rates, initial_values = (tuple(entry[k] for entry in entries) for k in range(3))
        return MuscleDynamics(pathway=pathway, fascicle_length=fascicle, fascicle_velocity=fascicle_rate,
                              fascicle_force=contractile, tendon_force=tendon_force, static_force=static,
                              fascicle_length_state=fascicle_state, states=states, rates=rates,
                              initial=initial_values, inputs=tuple(inputs), outputs=tuple(outputs))

    def force_terms(self) -> tuple[ForceTerm, ...]:
        """a F0 FL FV + compression + stretch (one fiber population; the clip at 0 not active)."""
        return (ForceTerm(("activation", "max_isometric_force"), ("force_length", "force_velocity")),
                ForceTerm((), ("thick_filament_compression",)), ForceTerm((), ("passive_stretch",)))

    def tendon_length(self, force: float, parameters: Mapping[str, float]) -> float:
        """L0T · F_SE⁻¹(force / F0): the inverse series-elastic curve."""
        generic = {k: parameters[k] for k in ("cT", "kT", "LrT")}
        stretch = components.series_elastic_length(force / parameters["max_isometric_force"], generic)
        return float(stretch) * parameters["tendon_length"]


register(BrownScottLoeb())
