"""Proprioceptive sensors of a muscle as SymPy expressions: firing rates (imp/s) that become the
muscle's outputs ``Ia``, ``II``, ``Ib`` in the generated code.

Models (a new one = a function here and its entry in :data:`nmsgen.reflexes.afferents.AFFERENTS`,
from which :data:`SENSORS` is made):

* ``Ia`` (spindle primary), Prochazka's power-law model (Prochazka & Gorassini 1998, J Physiol
  507:277–291: the best fits were power laws of velocity with exponent 0.5–0.6 plus small length
  and EMG-linked fusimotor terms; the coefficients of Prochazka 1999, Prog Brain Res
  123:133–142, "Quantifying proprioception"):
  ``rate = 4.3 sign(v)|v|^0.6 + 2 d + 100 a + 80 + γ`` with v the fascicle velocity (mm/s,
  lengthening positive), d the fascicle's stretch from its resting length (mm), a the muscle's
  activation (α–γ linkage, 0–1), γ the fusimotor bias (an input ``<muscle>.fusimotor``, imp/s);
* ``II`` (spindle secondary, length): ``rate = 13.5 d + 20 a + 80 + γ`` (Prochazka 1999);
* ``Ib`` (Golgi tendon organ, tendon force F in N): the static part of Lin & Crago (2002, Ann
  Biomed Eng 30:54–67; OpenSim's Lin02GolgiTendonOrgan) ``rate = 60 ln(1 + F⁺/4 N)``.

The rates are not clipped at zero (a reflex pathway clips its own drive above its threshold).
Every coefficient is a parameter ``<muscle>.<afferent>_<coefficient>`` with these defaults; the
resting length ``<muscle>.spindle_rest_length`` defaults to the fascicle's initial length. The
coefficients were taken from these sources as usually quoted (cat hindlimb); they are not
fitted to the arm they are used in.
"""
from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Callable, Mapping

import sympy

from ..muscle.assembly import Context, MusculotendonModel
from ..muscle.outputs import Output
from .afferents import AFFERENTS

MM = 1000  # mm per m: Prochazka's coefficients are per mm and per mm/s

#: Default coefficients by afferent: (name, value, unit, LaTeX letter).
COEFFICIENTS: Mapping[str, tuple[tuple[str, float, str], ...]] = MappingProxyType({
    "Ia": (("velocity_gain", 4.3, "k_v"), ("velocity_exponent", 0.6, "p_v"), ("length_gain", 2.0, "k_d"),
           ("activation_gain", 100.0, "k_a"), ("offset", 80.0, "r_0")),
    "II": (("length_gain", 13.5, "k_d"), ("activation_gain", 20.0, "k_a"), ("offset", 80.0, "r_0")),
    "Ib": (("rate_scale", 60.0, "G_1"), ("force_scale", 4.0, "G_2")),
})


@dataclass(frozen=True)
class SensedMuscle:
    """What a sensor reads of one muscle: its fascicle length (m) and velocity (m/s), activation,
    tendon force (N), the spindle's resting length (m, a parameter) and the fusimotor bias
    (imp/s, an input)."""

    name: str
    fascicle_length: sympy.Expr
    fascicle_velocity: sympy.Expr
    activation: sympy.Expr
    force: sympy.Expr
    rest_length: sympy.Expr
    fusimotor: sympy.Expr


SensorModel = Callable[[SensedMuscle, Callable[[str, str, float], sympy.Symbol]], sympy.Expr]


def signed_power(value: sympy.Expr, exponent: sympy.Expr) -> sympy.Expr:
    """``sign(v) |v|^p``, exactly 0 at v = 0."""
    return sympy.Piecewise((value**exponent, value > 0), (-((-value) ** exponent), value < 0), (0, True))


def spindle_primary(m: SensedMuscle, k: Callable[[str, str, float], sympy.Symbol]) -> sympy.Expr:
    """Ia rate (imp/s), Prochazka's power law (module doc)."""
    c = {name: k(name, letter, value) for name, value, letter in COEFFICIENTS["Ia"]}
    return (c["velocity_gain"] * signed_power(MM * m.fascicle_velocity, c["velocity_exponent"])
            + c["length_gain"] * MM * (m.fascicle_length - m.rest_length)
            + c["activation_gain"] * m.activation + c["offset"] + m.fusimotor)


def spindle_secondary(m: SensedMuscle, k: Callable[[str, str, float], sympy.Symbol]) -> sympy.Expr:
    """II rate (imp/s), linear in stretch (module doc)."""
    c = {name: k(name, letter, value) for name, value, letter in COEFFICIENTS["II"]}
    return (c["length_gain"] * MM * (m.fascicle_length - m.rest_length) + c["activation_gain"] * m.activation
            + c["offset"] + m.fusimotor)


def tendon_organ(m: SensedMuscle, k: Callable[[str, str, float], sympy.Symbol]) -> sympy.Expr:
    """Ib rate (imp/s), Lin & Crago's logarithm of the tendon force (module doc)."""
    c = {name: k(name, letter, value) for name, value, letter in COEFFICIENTS["Ib"]}
    return c["rate_scale"] * sympy.log(1 + sympy.Max(m.force, 0) / c["force_scale"])


_MODELS = {model.__name__: model for model in (spindle_primary, spindle_secondary, tendon_organ)}

#: Sensor models by afferent name (each afferent's ``model`` of :data:`~nmsgen.reflexes.afferents.AFFERENTS`).
SENSORS: Mapping[str, SensorModel] = MappingProxyType({name: _MODELS[a.model] for name, a in AFFERENTS.items()})

#: The output of each afferent: name, unit, meaning.
SENSOR_OUTPUTS: Mapping[str, Output] = MappingProxyType({
    name: Output(name, "imp/s", a.meaning) for name, a in AFFERENTS.items()})


def with_sensors(model: MusculotendonModel, afferents: tuple[str, ...], context: Context) -> MusculotendonModel:
    """``model`` with the firing rates of ``afferents`` (names of :data:`SENSORS`) appended to its
    outputs and, for spindles, the fusimotor bias input ``<muscle>.fusimotor`` (imp/s)."""
    if not afferents:
        return model
    name, outputs = model.name, model.outputs
    initial_length = context.at_initial_state(sympy.sympify(outputs["fascicle_length"]).xreplace(model.initial_values()))
    spindles = [a for a in afferents if not AFFERENTS[a].reads_tendon]
    fusimotor = context.symbol(f"{name}.fusimotor", r"\gamma", name) if spindles else sympy.S.Zero
    sensed = SensedMuscle(name, outputs["fascicle_length"], outputs["fascicle_velocity"],
                          outputs.get("activation", sympy.S.Zero), outputs["force"],
                          context.parameter(name, "spindle_rest_length", r"\ell_{\mathrm{rest}}", initial_length),
                          fusimotor)
    added = {}
    for afferent in afferents:
        def coefficient(quantity: str, letter: str, default: float, afferent: str = afferent) -> sympy.Symbol:
            base, subscript = letter.split("_")
            return context.parameter(name, f"{afferent}_{quantity}", rf"{base}_{{\mathrm{{{afferent}}},{subscript}}}",
                                     default)

        added[SENSOR_OUTPUTS[afferent].name] = SENSORS[afferent](sensed, coefficient)
    schema = model.schema
    extended = type(schema)(schema.outputs + tuple(SENSOR_OUTPUTS[a] for a in afferents), schema.moment_arms,
                            schema.torques, schema.components + tuple(added), schema.tendon_force)
    inputs = model.inputs + ((fusimotor,) if spindles else ())
    return MusculotendonModel(name, model.force, model.moment_arms, model.states, model.rates, model.initial, inputs,
                              {**outputs, **added}, model.equilibrium_residual, model.fascicle_length_state,
                              extended, model.model, model.intermediates)
