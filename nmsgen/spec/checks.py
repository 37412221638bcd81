"""Checks of single values of a parsed TOML spec, shared by the skeleton and muscle validation.

A :class:`Checker` knows the file's name; each check returns the value converted (a float, a
name, a :class:`~nmsgen.spec.records.Position`, an angle in rad) or raises a
:class:`~nmsgen.errors.SpecError` that names the file, the field and the problem. Numbers that
are model parameters obey the rules of :data:`nmsgen.parameters.RULES`, in the same words as
``--set``.
"""
from __future__ import annotations

import difflib
import math
import re
import reprlib
from typing import Any, Literal

from ..errors import SpecError
from ..parameters import RULES, check_relations
from .records import Position

#: The longest name a spec may give (README, "Limits"): it becomes part of Python and CasADi names.
MAX_NAME_LENGTH = 64

_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")

_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = 60
_SHORT.maxlist = _SHORT.maxdict = 6
_SHORT.maxlevel = 3

#: What a per-axis list under an angular key must hold, by item (the message when it does not).
_PER_AXIS_ITEMS = {
    "angle": "must list {n} angles, one per axis, got {given}",
    "range": "must list {n} [minimum, maximum] pairs, one per axis",
}


def shown(value: Any) -> str:
    """``repr(value)``, shortened: user input echoed in an error message stays short."""
    return _SHORT.repr(value)


def is_name(text: str) -> bool:
    """A valid name (see :meth:`Checker.identifier`)."""
    return len(text) <= MAX_NAME_LENGTH and _IDENTIFIER.fullmatch(text) is not None and "__" not in text


def subfield(field: str, key: str) -> str:
    """The field ``key`` inside ``field``: ``joints[0] (hip).range``."""
    return f"{field}.{key}" if field else key


def type_name(value: Any) -> str:
    """The TOML type of a parsed value, in words: ``an array``."""
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(value), type(value).__name__)


def _closest(key: str, allowed: set[str]) -> str | None:
    matches = difflib.get_close_matches(key[:MAX_NAME_LENGTH], sorted(allowed), n=1, cutoff=0.6)
    return matches[0] if matches else None


class Checker:
    """Checks the values of one parsed TOML document; every check raises a :class:`nmsgen.errors.SpecError`."""

    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, field: str, problem: str) -> SpecError:
        return SpecError(self.file, field, problem)

    def labelled(self, item: Any, field: str) -> str:
        """``field`` with the entry's name, when it has a valid one: ``joints[1] (knee)``."""
        name = item.get("name") if isinstance(item, dict) else None
        return f"{field} ({name})" if isinstance(name, str) and is_name(name) else field

    def table(self, value: Any, field: str, required: set[str], optional: set[str]) -> dict:
        if not isinstance(value, dict):
            raise self.fail(field, f"must be a table, got {type_name(value)}")
        allowed = required | optional
        for key in value:
            if key not in allowed:
                hint = _closest(key, allowed)
                raise self.fail(
                    subfield(field, key if is_name(key) else shown(key)),
                    "unknown key" + (f" (did you mean '{hint}'?)" if hint else "")
                    + f"; allowed: {', '.join(sorted(allowed))}",
                )
        for key in sorted(required):
            if key not in value:
                raise self.fail(subfield(field, key), "missing required field")
        return value

    def real(self, value: Any, field: str) -> float:
        """A TOML integer or float as a float (possibly infinite or NaN)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(field, f"must be a number, got {type_name(value)}")
        try:
            return float(value)
        except OverflowError:
            raise self.fail(field, f"must be finite, got an integer of {len(str(abs(value)))} digits") from None

    def number(self, value: Any, field: str) -> float:
        number = self.real(value, field)
        if not math.isfinite(number):
            raise self.fail(field, f"must be finite, got {value}")
        return number

    def quantity(self, value: Any, field: str, kind: str) -> float:
        """A number obeying the rule of ``kind`` (:data:`nmsgen.parameters.RULES`), the same
        rule ``--set`` and parameter vectors are checked with, in the same words."""
        number = self.real(value, field)
        problem = RULES[kind].problem(number)
        if problem:
            raise self.fail(field, problem)
        return number

    def count(self, items: list, field: str, limit: int, what: str) -> None:
        if len(items) > limit:
            raise self.fail(field, f"at most {limit} {what} are allowed, got {len(items)}")

    def positive(self, value: Any, field: str, what: str) -> float:
        number = self.number(value, field)
        if number <= 0.0:
            raise self.fail(field, f"{what} must be positive, got {number:g}")
        return number

    def string(self, value: Any, field: str) -> str:
        if not isinstance(value, str):
            raise self.fail(field, f"must be a string, got {type_name(value)}")
        return value

    def identifier(self, value: Any, field: str) -> str:
        """A name: an ASCII letter, then letters, digits and single underscores, at most
        :data:`MAX_NAME_LENGTH` characters (it becomes part of Python and CasADi names)."""
        name = self.string(value, field)
        if len(name) > MAX_NAME_LENGTH:
            raise self.fail(field, f"{shown(name)} is {len(name)} characters long; a name may have at most "
                                   f"{MAX_NAME_LENGTH}")
        if not is_name(name):
            raise self.fail(field, f"{shown(name)} is not a valid name (an ASCII letter, then letters, digits and "
                                   "single underscores)")
        return name

    def pair(self, value: Any, field: str) -> tuple[float, float]:
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(field, f"must be a list of two numbers ([x, y] or [x, y, z] for a position), got {shown(value)}")
        return self.number(value[0], f"{field}[0]"), self.number(value[1], f"{field}[1]")

    def coordinates(self, value: list, field: str) -> tuple[float, ...]:
        """The components of a position (m), each within the position rule."""
        return tuple(self.quantity(v, f"{field}[{k}]", "position") for k, v in enumerate(value))

    def position(self, value: Any, field: str) -> Position:
        if value == "distal":
            return Position(kind="distal")
        if isinstance(value, str):
            raise self.fail(field, f"the only named position is \"distal\", got {shown(value)}")
        if isinstance(value, list) and len(value) == 3:
            x, y, z = self.coordinates(value, field)
            return Position(kind="xyz", x=x, y=y, z=z)
        if isinstance(value, list):
            self.pair(value, field)
            x, y = self.coordinates(value, field)
            return Position(kind="xy", x=x, y=y)
        return Position(kind="axial", x=self.quantity(value, field, "position"))

    # -- angles: in rad under `key`, or in degrees under `key_deg` --------------------------

    def in_radians(self, entry: dict, field: str, key: str, *, item: Literal["angle", "range"],
                   per_axis: int | None = None, default: Any = None) -> Any:
        """The value of ``entry`` under ``key`` (rad) or ``key_deg`` (degrees), not both, in rad.

        ``item`` is what the value is: one ``"angle"`` (a float) or one ``"range"`` of motion
        (``(minimum, maximum)``); with ``per_axis=n`` the value is a list of n of them, one per
        axis (returned as a list). Without either key: ``default`` (a list of n ``default``).
        """
        if key in entry and f"{key}_deg" in entry:
            raise self.fail(subfield(field, key), f"give either '{key}' (rad) or '{key}_deg', not both")
        read = self.angle_value if item == "angle" else self.range_pair
        for name, scale in ((key, 1.0), (f"{key}_deg", math.pi / 180.0)):
            if name in entry:
                where, value = subfield(field, name), entry[name]
                if per_axis is None:
                    return read(value, where, scale)
                if not isinstance(value, list) or len(value) != per_axis:
                    raise self.fail(where, _PER_AXIS_ITEMS[item].format(n=per_axis, given=shown(value)))
                return [read(v, f"{where}[{k}]", scale) for k, v in enumerate(value)]
        return default if per_axis is None else [default] * per_axis

    def angle_value(self, value: Any, field: str, scale: float) -> float:
        """An angle in the file's unit (``scale`` converts it to rad), in rad, within the angle rule."""
        angle = self.real(value, field) * scale
        problem = RULES["angle"].problem(angle)
        if problem:
            raise self.fail(field, problem)
        return angle

    def range_pair(self, value: Any, field: str, scale: float) -> tuple[float, float]:
        """A range of motion [minimum, maximum] in the file's unit, in rad (``scale`` converts)."""
        lo, hi = self.pair(value, field)
        relation = check_relations({"q.range_min": lo, "q.range_max": hi})
        if relation:
            raise self.fail(field, relation[1])
        for k, angle in enumerate((lo * scale, hi * scale)):
            problem = RULES["angle"].problem(angle)
            if problem:
                raise self.fail(f"{field}[{k}]", problem)
        return lo * scale, hi * scale
