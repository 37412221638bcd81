"""Column headers and units of tables of states, inputs and points (the CSV files nmsgen writes
and reads: ``nmsgen simulate``'s trajectories, ``nmsgen optimize``'s solutions, tracking data).

A header is ``name[unit]``: SI units written in ASCII, a product with ``*`` (``N*m``), ``1`` for a
dimensionless quantity. A coordinate's value is ``<coordinate>.angle[rad]`` or, for a translation,
``<coordinate>.position[m]``; its speed that unit per second; muscle states by their quantity
name (:data:`STATE_UNITS`; an unknown one is ``?``); inputs by their rule
(:func:`nmsgen.parameters.input_rule`).
"""
from __future__ import annotations

import re
from typing import Mapping, Sequence

from .errors import ModelError
from .parameters import input_rule

#: The unit of a dimensionless quantity in a header.
DIMENSIONLESS = "1"

#: Units of the muscle states by their last name part (SI; "" dimensionless): path and fascicle
#: kinematics, activation, the Virtual Muscle states (firing rates in f0.5, the lagged length in
#: L0) and a Hill-type muscle's normalised tendon force (in F0).
STATE_UNITS: Mapping[str, str] = {
    "path_length": "m", "path_velocity": "m/s", "fascicle_length": "m", "fascicle_velocity": "m/s",
    "activation": "", "f_int": "f0.5", "f_eff": "f0.5", "L_eff": "L0", "Y": "", "S": "",
    "normalized_tendon_force": "",
}

_HEADER = re.compile(r"^(?P<name>[^\[\]]+)\[(?P<unit>[^\[\]]*)\]$")


def header_unit(unit: str) -> str:
    """``unit`` (SI, as the rules and schemas spell it) as written in a header: ASCII, products
    with ``*``, ``1`` when dimensionless (``"N m"`` -> ``"N*m"``, ``"m/s²"`` -> ``"m/s^2"``)."""
    text = unit.strip().replace("²", "^2").replace("³", "^3").replace(" ", "*")
    return text or DIMENSIONLESS


def header(name: str, unit: str) -> str:
    """The header of a column: ``name[unit]``."""
    return f"{name}[{header_unit(unit)}]"


def split_header(text: str) -> tuple[str, str]:
    """``(name, unit)`` of a header ``name[unit]``; :class:`nmsgen.errors.ModelError` otherwise."""
    match = _HEADER.match(text.strip())
    if not match:
        raise ModelError(f"column header {text!r:.80} is not NAME[UNIT]")
    return match.group("name"), match.group("unit")


def coordinate_units(state_names: Sequence[str]) -> dict[str, str]:
    """``{coordinate: "m"}`` for each translational coordinate, recognised by its value's state
    name ``<coordinate>.position`` (a rotation's is ``<coordinate>.angle``)."""
    return {name[:-len(".position")]: "m" for name in state_names if name.endswith(".position")
            and "." not in name[:-len(".position")]}


def state_unit(name: str, units: Mapping[str, str] | None = None) -> str:
    """The unit of state ``name``: a coordinate's value (``.angle``, rad; ``.position``, m) or
    speed (that unit per s; ``units`` maps a translational coordinate to ``"m"``, see
    :func:`coordinate_units`), or a muscle state by :data:`STATE_UNITS` (``?`` when unknown)."""
    owner, _, quantity = name.rpartition(".")
    if quantity in ("angle", "position", "speed") and owner and "." not in owner:
        base = "m" if quantity == "position" else (units or {}).get(owner, "rad")
        return base if quantity != "speed" else f"{base}/s"
    if quantity in STATE_UNITS:
        return STATE_UNITS[quantity]
    return "?"


def input_unit(name: str, coordinates: Sequence[str]) -> str:
    """The unit of input ``name``: its rule's (:func:`nmsgen.parameters.input_rule`), and N for the
    force ``<coordinate>.force`` that drives a translational coordinate."""
    owner, _, quantity = name.rpartition(".")
    if quantity == "force" and owner in coordinates:
        return "N"
    return input_rule(name).unit
