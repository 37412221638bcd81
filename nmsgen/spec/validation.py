"""Stage 1: read a TOML spec file and validate it into an immutable :class:`Spec`.

The spec is data: values are read with :mod:`tomllib` and checked here; nothing from the file
is ever evaluated. Every error names the file, the field and the problem
(:class:`~nmsgen.errors.SpecError`). Conventions (frames, signs, units): :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

import hashlib
import keyword
import math
import re
import reprlib
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from .conventions import STANDARD_GRAVITY
from .errors import SpecError
from .parameters import RULES, check_relations
from .spec_muscles import Muscle, validate_muscle

_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")

#: Size limits (README, "Limits"): generous for whole-body models, small enough that a hostile
#: spec fails at once instead of deriving for hours.
MAX_FILE_BYTES = 10 * 1024 * 1024
MAX_NAME_LENGTH = 64
MAX_NESTING = 32
MAX_SEGMENTS = 200
MAX_ENTRIES = 1000          # point masses, points, forces, muscles (each)

#: Module names a model (and so its generated ``<name>.py``) may not take: it would shadow them.
_RESERVED_MODULES = frozenset(sys.stdlib_module_names) | {
    "casadi", "numpy", "sympy", "scipy", "matplotlib", "nmsgen", "mujoco", "pytest", "setuptools", "pip",
    "generated", "templates", "tests",
}

_SHORT = reprlib.Repr()
_SHORT.maxstring = _SHORT.maxother = 60
_SHORT.maxlist = _SHORT.maxdict = 6
_SHORT.maxlevel = 3


def shown(value: Any) -> str:
    """``repr(value)``, shortened: user input echoed in an error message stays short."""
    return _SHORT.repr(value)


@dataclass(frozen=True)
class Position:
    """A point fixed in a segment's body frame (m).

    ``kind`` is ``"distal"`` (the segment's far end, ``[length, 0, 0]``, following the length
    parameter), ``"axial"`` (``[x, 0, 0]``), ``"xy"`` (``[x, y, 0]``) or ``"xyz"``.
    """

    kind: Literal["distal", "axial", "xy", "xyz"]
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(frozen=True)
class Segment:
    """A rigid segment. ``com`` and ``inertia`` are ``None`` when the defaults apply."""

    name: str
    length: float
    mass: float | None
    width: float | None
    com: Position | None
    inertia: float | tuple[float, ...] | None   # Izz, or (Ixx, Iyy, Izz), or (Ixx, Iyy, Izz, Ixy, Iyz, Ixz)
    fixed: bool
    origin: tuple[float, float]
    angle: float
    source: str


@dataclass(frozen=True)
class Coordinate:
    """One rotational degree of freedom: a rotation about ``axis`` (``x``, ``y`` or ``z``) of the
    frame reached by the joint's previous rotations (a body-fixed sequence). Angles in rad,
    ``range`` is ``(minimum, maximum)`` or ``None``."""

    name: str
    axis: str
    initial_angle: float
    range: tuple[float, float] | None


@dataclass(frozen=True)
class JointLimit:
    """A passive joint-limit torque, off inside the range of motion and stiff beyond it:
    ``stiffness`` (N m/rad), ``damping`` (N m s/rad), ``transition`` (rad) of the smooth onset."""

    stiffness: float
    damping: float
    transition: float


@dataclass(frozen=True)
class Joint:
    """A joint of 1–3 rotational degrees of freedom (``coordinates``, in sequence)."""

    name: str
    parent: str
    child: str
    location: Position
    coordinates: tuple[Coordinate, ...]
    limit: JointLimit | None
    source: str

    @property
    def axes(self) -> tuple[str, ...]:
        return tuple(c.axis for c in self.coordinates)

    @property
    def initial_angle(self) -> float:
        """The initial angle of a single-axis joint (rad)."""
        return self.coordinates[0].initial_angle

    @property
    def range(self) -> tuple[float, float] | None:
        """The range of motion of a single-axis joint (rad)."""
        return self.coordinates[0].range


@dataclass(frozen=True)
class PointMass:
    """A particle fixed to a segment (kg, position in the segment's frame)."""

    name: str
    segment: str
    mass: float
    position: Position
    source: str


@dataclass(frozen=True)
class NamedPoint:
    """A point whose position, velocity and Jacobian are model outputs."""

    name: str
    segment: str
    position: Position
    source: str


@dataclass(frozen=True)
class PointForce:
    """An external force applied at a named point, an input in world components (N)."""

    name: str
    point: str
    source: str


@dataclass(frozen=True)
class Spec:
    """A validated model description. Joints are in topological order (parents first)."""

    file: str
    name: str
    description: str
    gravity: float
    segments: tuple[Segment, ...]
    joints: tuple[Joint, ...]
    point_masses: tuple[PointMass, ...]
    points: tuple[NamedPoint, ...]
    forces: tuple[PointForce, ...]
    muscles: tuple[Muscle, ...] = ()
    #: SHA-256 (hex) of the TOML text the spec was parsed from (UTF-8), set by :func:`parse_spec`.
    source_sha256: str = ""

    @property
    def coordinates(self) -> tuple[Coordinate, ...]:
        """Every joint's degrees of freedom, joints in topological order."""
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def spatial(self) -> bool:
        """True when the model leaves the x–y plane (a joint axis other than z, a point off the
        plane, or a full inertia tensor)."""
        def off_plane(position: Position | None) -> bool:
            return position is not None and position.kind == "xyz" and position.z != 0.0

        return (any(j.axes != ("z",) or off_plane(j.location) for j in self.joints)
                or any(isinstance(s.inertia, tuple) or off_plane(s.com) for s in self.segments)
                or any(off_plane(p.position) for p in self.point_masses + self.points)
                or any(any(v.z for v in m.path) for m in self.muscles))

    @property
    def base(self) -> Segment:
        return next(s for s in self.segments if s.fixed)

    def segment(self, name: str) -> Segment:
        return next(s for s in self.segments if s.name == name)

    def point(self, name: str) -> NamedPoint:
        return next(p for p in self.points if p.name == name)

    def joint_of(self, segment: str) -> Joint | None:
        """The joint whose child is ``segment`` (``None`` for the base)."""
        return next((j for j in self.joints if j.child == segment), None)


def with_muscle_properties(spec: Spec, preset: str) -> Spec:
    """``spec`` with every muscle switched to the chapter's property set ``preset`` (I, II, III,
    IV, FV-only); the muscles' tendons must already fit it (IV needs tendon values)."""
    from dataclasses import replace

    from .spec_muscles import PROPERTY_SETS

    if preset not in PROPERTY_SETS:
        raise SpecError(spec.file, "muscles", f"unknown property set '{preset}'; choose from {', '.join(PROPERTY_SETS)}")
    switches = PROPERTY_SETS[preset]
    muscles = []
    for muscle in spec.muscles:
        if (switches["tendon"] == "compliant") != (muscle.tendon == "compliant"):
            raise SpecError(spec.file, f"muscles ({muscle.name})",
                            f"property set {preset} needs tendon = \"{switches['tendon']}\", the spec has \"{muscle.tendon}\"")
        muscles.append(replace(muscle, **{k: v for k, v in switches.items() if k != "tendon"}))
    return replace(spec, muscles=tuple(muscles))


#: Muscle components a knockout may change, with the values each accepts.
KNOCKOUT_SWITCHES = {
    "force_length": ("on", "off", "frozen"),
    "force_velocity": (True, False),
    "passive": (True, False),
    "passive_viscosity": (True, False),
    "tendon": ("none", "rigid"),
}


def knockout(spec: Spec, changes: dict[str, object], muscles: tuple[str, ...] | None = None,
             remove: tuple[str, ...] = ()) -> Spec:
    """``spec`` with muscle components switched (``changes``, e.g. ``{"force_velocity": False}``
    or ``{"tendon": "rigid"}``) in ``muscles`` (default: all), and the muscles in ``remove``
    removed — the chapter's way of asking what a component contributes."""
    from dataclasses import replace

    names = {m.name for m in spec.muscles}
    for name in tuple(muscles or ()) + tuple(remove):
        if name not in names:
            raise SpecError(spec.file, "muscles", f"no muscle named '{name}' (muscles: {', '.join(sorted(names))})")
    for key, value in changes.items():
        if key not in KNOCKOUT_SWITCHES:
            raise SpecError(spec.file, "knockout", f"unknown component '{key}'; choose from {', '.join(KNOCKOUT_SWITCHES)}")
        if value not in KNOCKOUT_SWITCHES[key]:
            raise SpecError(spec.file, f"knockout.{key}", f"must be one of {', '.join(map(str, KNOCKOUT_SWITCHES[key]))}, "
                                                          f"got {value!r}")
    chosen = set(muscles) if muscles else names
    result = []
    for muscle in spec.muscles:
        if muscle.name in remove:
            continue
        if muscle.name in chosen:
            update = dict(changes)
            if update.get("tendon") in ("none", "rigid") and muscle.tendon == "compliant":
                update["junction_mass"] = 0.0
            if update.get("tendon") == "none":
                update["tendon_length"] = 0.0
            muscle = replace(muscle, **update)
        result.append(muscle)
    return replace(spec, muscles=tuple(result))


def parse_knockout(text: str) -> tuple[str, object]:
    """``COMPONENT=VALUE`` from the command line: ``force_velocity=false``, ``tendon=rigid``."""
    if "=" not in text:
        raise SpecError("<command line>", "--knockout", f"expected COMPONENT=VALUE, got '{text}'")
    key, value = (part.strip() for part in text.split("=", 1))
    booleans = {"true": True, "false": False, "on": True, "off": False}
    if key in KNOCKOUT_SWITCHES and KNOCKOUT_SWITCHES[key] == (True, False):
        if value.lower() not in booleans:
            raise SpecError("<command line>", f"--knockout {key}", f"must be true or false, got '{value}'")
        return key, booleans[value.lower()]
    return key, value


# --------------------------------------------------------------------------- reading


def load_spec(path: str | Path) -> Spec:
    """Read and validate the spec file at ``path``."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise SpecError(str(path), "", f"cannot read the file ({error.strerror})") from None
    if len(data) > MAX_FILE_BYTES:
        raise SpecError(str(path), "", f"the file is larger than {MAX_FILE_BYTES // 2**20} MB, the limit for a spec")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise SpecError(str(path), "", f"not UTF-8 text (byte 0x{data[error.start]:02x} at offset {error.start})"
                        ) from None
    return parse_spec(text, str(path))


def parse_spec(text: str, file: str = "<string>") -> Spec:
    """Validate spec ``text``; ``file`` is the name used in error messages."""
    if len(text) > MAX_FILE_BYTES:
        raise SpecError(file, "", f"the text is larger than {MAX_FILE_BYTES // 2**20} MB, the limit for a spec")
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, ValueError) as error:  # ValueError: an integer of > 4300 digits
        raise SpecError(file, "", f"not valid TOML: {error}") from None
    except RecursionError:
        raise SpecError(file, "", "not a spec: arrays or tables nested thousands of levels deep") from None
    _check_nesting(data, file)
    from dataclasses import replace

    digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()
    return replace(_Validator(file).spec(data), source_sha256=digest)


def _check_nesting(data: dict, file: str) -> None:
    """Refuse arrays or tables nested deeper than :data:`MAX_NESTING` (no spec needs more than 4)."""
    stack = [(data, 0)]
    while stack:
        value, depth = stack.pop()
        if depth > MAX_NESTING:
            raise SpecError(file, "", f"arrays or tables are nested more than {MAX_NESTING} levels deep")
        children = value.values() if isinstance(value, dict) else value if isinstance(value, list) else ()
        stack.extend((child, depth + 1) for child in children if isinstance(child, (dict, list)))


class _Validator:
    """Checks one parsed TOML document; every check raises a :class:`SpecError`."""

    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, field: str, problem: str) -> SpecError:
        return SpecError(self.file, field, problem)

    # -- generic checks ------------------------------------------------------------

    def labelled(self, item: Any, field: str) -> str:
        """``field`` with the entry's name, when it has a valid one: ``joints[1] (knee)``."""
        name = item.get("name") if isinstance(item, dict) else None
        return f"{field} ({name})" if isinstance(name, str) and _is_name(name) else field

    def table(self, value: Any, field: str, required: set[str], optional: set[str]) -> dict:
        if not isinstance(value, dict):
            raise self.fail(field, f"must be a table, got {_type_name(value)}")
        allowed = required | optional
        for key in value:
            if key not in allowed:
                hint = _closest(key, allowed)
                raise self.fail(
                    _join(field, key if _is_name(key) else shown(key)),
                    "unknown key" + (f" (did you mean '{hint}'?)" if hint else "")
                    + f"; allowed: {', '.join(sorted(allowed))}",
                )
        for key in sorted(required):
            if key not in value:
                raise self.fail(_join(field, key), "missing required field")
        return value

    def real(self, value: Any, field: str) -> float:
        """A TOML integer or float as a float (possibly infinite or NaN)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(field, f"must be a number, got {_type_name(value)}")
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

    def inertia(self, value: Any, field: str) -> float | tuple[float, ...]:
        """Izz (planar), principal (Ixx, Iyy, Izz) or (Ixx, Iyy, Izz, Ixy, Iyz, Ixz), kg m² about the
        centre of mass in the segment's frame."""
        if not isinstance(value, list):
            return self.quantity(value, field, "inertia")
        if len(value) not in (3, 6):
            raise self.fail(field, f"give Izz, [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Iyz, Ixz], got {len(value)} numbers")
        kinds = ("inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_yz", "inertia_xz")
        numbers = tuple(self.quantity(v, f"{field}[{k}]", kind) for k, (v, kind) in enumerate(zip(value, kinds)))
        xx, yy, zz = numbers[:3]
        if min(xx, yy, zz) <= 0 or xx + yy < zz or yy + zz < xx or zz + xx < yy:
            raise self.fail(field, "the principal moments must be positive and satisfy the triangle inequality "
                                   f"(Ixx + Iyy >= Izz, ...), got {xx:g}, {yy:g}, {zz:g}")
        return numbers

    def string(self, value: Any, field: str) -> str:
        if not isinstance(value, str):
            raise self.fail(field, f"must be a string, got {_type_name(value)}")
        return value

    def identifier(self, value: Any, field: str) -> str:
        """A name: an ASCII letter, then letters, digits and single underscores, at most
        :data:`MAX_NAME_LENGTH` characters (it becomes part of Python and CasADi names)."""
        name = self.string(value, field)
        if len(name) > MAX_NAME_LENGTH:
            raise self.fail(field, f"{shown(name)} is {len(name)} characters long; a name may have at most "
                                   f"{MAX_NAME_LENGTH}")
        if not _is_name(name):
            raise self.fail(field, f"{shown(name)} is not a valid name (an ASCII letter, then letters, digits and "
                                   "single underscores)")
        return name

    def model_name(self, value: Any, field: str) -> str:
        """The model's name, also the generated module's: not a keyword nor a module it would shadow."""
        name = self.identifier(value, field)
        if keyword.iskeyword(name) or keyword.issoftkeyword(name):
            raise self.fail(field, f"'{name}' is a Python keyword; the generated module could not be imported")
        if name in _RESERVED_MODULES:
            raise self.fail(field, f"'{name}' is the name of a Python module; the generated '{name}.py' would "
                                   "shadow it (choose another name)")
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
            return Position("distal")
        if isinstance(value, str):
            raise self.fail(field, f"the only named position is \"distal\", got {shown(value)}")
        if isinstance(value, list) and len(value) == 3:
            return Position("xyz", *self.coordinates(value, field))
        if isinstance(value, list):
            self.pair(value, field)
            return Position("xy", *self.coordinates(value, field))
        return Position("axial", self.quantity(value, field, "position"))

    def angle(self, entry: dict, field: str, key: str, default: float | None) -> float | None:
        """An angle given as ``key`` (rad) or ``key_deg`` (degrees), not both."""
        if key in entry and f"{key}_deg" in entry:
            raise self.fail(_join(field, key), f"give either '{key}' (rad) or '{key}_deg', not both")
        if key in entry:
            return self.angle_value(entry[key], _join(field, key), 1.0)
        if f"{key}_deg" in entry:
            return self.angle_value(entry[f"{key}_deg"], _join(field, f"{key}_deg"), math.pi / 180.0)
        return default

    def angle_value(self, value: Any, field: str, scale: float) -> float:
        """An angle in the file's unit (``scale`` converts it to rad), in rad, within the angle rule."""
        angle = self.real(value, field) * scale
        problem = RULES["angle"].problem(angle)
        if problem:
            raise self.fail(field, problem)
        return angle

    def angle_range(self, entry: dict, field: str) -> tuple[float, float] | None:
        if "range" in entry and "range_deg" in entry:
            raise self.fail(_join(field, "range"), "give either 'range' (rad) or 'range_deg', not both")
        for key, scale in (("range", 1.0), ("range_deg", math.pi / 180.0)):
            if key in entry:
                return self.range_pair(entry[key], _join(field, key), scale)
        return None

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

    def entries(self, data: dict, key: str) -> list[tuple[str, dict]]:
        value = data.get(key, [])
        if not isinstance(value, list):
            raise self.fail(key, f"must be an array of tables ([[{key}]]), got {_type_name(value)}")
        return [(f"{key}[{i}]", item) for i, item in enumerate(value)]

    # -- the document --------------------------------------------------------------

    def spec(self, data: dict) -> Spec:
        self.table(data, "", {"model", "segments"}, {"joints", "point_masses", "points", "forces", "muscles"})
        model = self.table(data["model"], "model", {"name"}, {"description", "gravity", "source"})
        name = self.model_name(model["name"], "model.name")
        description = self.string(model.get("description", ""), "model.description")
        gravity = self.number(model.get("gravity", STANDARD_GRAVITY), "model.gravity")
        if gravity < 0:
            raise self.fail("model.gravity", f"is a magnitude along -y and must be >= 0, got {gravity:g}")
        gravity = self.quantity(gravity, "model.gravity", "gravity")

        names: dict[str, str] = {}

        def claim(name_: str, field: str) -> None:
            if name_ in names:
                raise self.fail(field, f"name '{name_}' is already used by {names[name_].removesuffix('.name')}")
            names[name_] = field

        for key, limit in (("segments", MAX_SEGMENTS), ("joints", MAX_SEGMENTS), ("point_masses", MAX_ENTRIES),
                           ("points", MAX_ENTRIES), ("forces", MAX_ENTRIES), ("muscles", MAX_ENTRIES)):
            self.count(self.entries(data, key), key, limit, key.replace("_", " "))
        segments = tuple(self.segment(item, field, claim) for field, item in self.entries(data, "segments"))
        if not segments:
            raise self.fail("segments", "a model needs at least one segment")
        fixed = [s for s in segments if s.fixed]
        if len(fixed) != 1:
            raise self.fail(
                "segments", f"exactly one segment must have fixed = true (the base), found {len(fixed)}"
            )
        segment_names = {s.name for s in segments}
        joints = tuple(
            self.joint(item, field, claim, segment_names) for field, item in self.entries(data, "joints")
        )
        joints = self.tree_order(joints, segments)
        point_masses = tuple(
            self.point_mass(item, field, claim, segment_names)
            for field, item in self.entries(data, "point_masses")
        )
        points = tuple(
            self.named_point(item, field, claim, segment_names) for field, item in self.entries(data, "points")
        )
        point_names = {p.name for p in points}
        forces = tuple(
            self.point_force(item, field, claim, point_names) for field, item in self.entries(data, "forces")
        )
        parent = {j.child: j for j in joints}

        def crossed(origin: str, insertion: str) -> tuple[str, ...]:
            def chain(segment: str) -> list[str]:
                names = []
                while segment in parent:
                    names.append(parent[segment].name)
                    segment = parent[segment].parent
                return names

            a, b = chain(origin), chain(insertion)
            return tuple(c.name for j in joints if (j.name in a) != (j.name in b) for c in j.coordinates)

        muscles = tuple(
            validate_muscle(self, item, field, claim, segment_names, crossed)
            for field, item in self.entries(data, "muscles")
        )
        if not joints and not muscles:
            raise self.fail("segments", "the model has only its fixed base and nothing moves; add a moving segment "
                                        "and the joint that connects it ([[segments]], [[joints]]), or a muscle")
        return Spec(self.file, name, description, gravity, segments, joints, point_masses, points, forces, muscles)

    def segment(self, item: Any, field: str, claim) -> Segment:
        field = self.labelled(item, field)
        entry = self.table(
            item, field, {"name", "length"},
            {"mass", "width", "com", "inertia", "fixed", "origin", "angle", "angle_deg", "source"},
        )
        name = self.identifier(entry["name"], _join(field, "name"))
        claim(name, _join(field, "name"))
        fixed = entry.get("fixed", False)
        if not isinstance(fixed, bool):
            raise self.fail(_join(field, "fixed"), f"must be true or false, got {_type_name(fixed)}")
        length = self.quantity(entry["length"], _join(field, "length"), "length")
        if not fixed:
            for key in ("origin", "angle", "angle_deg"):
                if key in entry:
                    raise self.fail(
                        _join(field, key), "only the fixed base has a placement; a moving segment is placed by its joint"
                    )
            if "mass" not in entry:
                raise self.fail(_join(field, "mass"), "missing required field (a moving segment needs a mass)")
            if "width" not in entry and "inertia" not in entry:
                raise self.fail(field, "give 'width' (for I = m (L² + w²)/12) or an explicit 'inertia'")
        mass = self.quantity(entry["mass"], _join(field, "mass"), "mass") if "mass" in entry else None
        width = self.quantity(entry["width"], _join(field, "width"), "width") if "width" in entry else None
        inertia = self.inertia(entry["inertia"], _join(field, "inertia")) if "inertia" in entry else None
        com = self.position(entry["com"], _join(field, "com")) if "com" in entry else None
        origin = self.pair(entry["origin"], _join(field, "origin")) if "origin" in entry else (0.0, 0.0)
        self.coordinates(list(origin), _join(field, "origin"))
        angle = self.angle(entry, field, "angle", 0.0)
        source = self.string(entry.get("source", ""), _join(field, "source"))
        return Segment(name, length, mass, width, com, inertia, fixed, origin, angle, source)

    def joint(self, item: Any, field: str, claim, segment_names: set[str]) -> Joint:
        field = self.labelled(item, field)
        entry = self.table(
            item, field, {"name", "parent", "child"},
            {"type", "axes", "coordinates", "location", "initial_angle", "initial_angle_deg", "range", "range_deg",
             "limit_stiffness", "limit_damping", "limit_transition_deg", "source"},
        )
        name = self.identifier(entry["name"], _join(field, "name"))
        claim(name, _join(field, "name"))
        kind = self.string(entry.get("type", "revolute"), _join(field, "type"))
        counts = {"revolute": 1, "hinge": 1, "universal": 2, "spherical": 3}
        if kind not in counts:
            raise self.fail(_join(field, "type"), f"unknown joint type '{kind}'; choose from {', '.join(counts)}")
        if "axes" in entry:
            axes = entry["axes"]
            if not isinstance(axes, list) or any(a not in ("x", "y", "z") for a in axes):
                raise self.fail(_join(field, "axes"), f"must be a list of \"x\", \"y\", \"z\", got {shown(axes)}")
            for first, second in zip(axes, axes[1:]):
                if first == second:
                    raise self.fail(_join(field, "axes"), f"two consecutive rotations about the same axis "
                                    f"({first}, {second}) are one rotation, and the mass matrix would be singular; "
                                    "consecutive axes must differ (e.g. [\"z\", \"x\", \"y\"])")
        elif counts[kind] == 1:
            axes = ["z"]
        else:
            raise self.fail(_join(field, "axes"), f"missing: a {kind} joint needs its {counts[kind]} rotation axes "
                                                  "(a body-fixed sequence, e.g. [\"z\", \"x\", \"y\"])")
        if len(axes) != counts[kind]:
            raise self.fail(_join(field, "axes"), f"a {kind} joint has {counts[kind]} axes, got {len(axes)}")
        parent = self.identifier(entry["parent"], _join(field, "parent"))
        child = self.identifier(entry["child"], _join(field, "child"))
        for key, value in (("parent", parent), ("child", child)):
            if value not in segment_names:
                raise self.fail(_join(field, key), f"no segment named '{value}'")
        if parent == child:
            raise self.fail(_join(field, "child"), "a joint cannot connect a segment to itself")
        location = (
            self.position(entry["location"], _join(field, "location")) if "location" in entry else Position("distal")
        )
        n = len(axes)
        if "coordinates" in entry:
            names = entry["coordinates"]
            if not isinstance(names, list) or len(names) != n:
                raise self.fail(_join(field, "coordinates"), f"must list {n} coordinate names, got {shown(names)}")
            names = [self.identifier(c, f"{_join(field, 'coordinates')}[{k}]") for k, c in enumerate(names)]
        elif n == 1:
            names = [name]
        else:
            names = [f"{name}_{axis}" if axes.count(axis) == 1 else f"{name}_{axis}{k}" for k, axis in enumerate(axes)]
        for k, coordinate in enumerate(names):
            if coordinate != name:
                claim(coordinate, f"{_join(field, 'coordinates')}[{k}]")
        initials = self.per_axis_angles(entry, field, n)
        ranges = self.per_axis_ranges(entry, field, n)
        coordinates = []
        for k in range(n):
            where = _join(field, "initial_angle") + (f"[{k}]" if n > 1 else "")
            if ranges[k] is not None and not ranges[k][0] <= initials[k] <= ranges[k][1]:
                raise self.fail(
                    where, f"initial angle {math.degrees(initials[k]):g}° lies outside the range of motion "
                           f"[{math.degrees(ranges[k][0]):g}°, {math.degrees(ranges[k][1]):g}°]",
                )
            coordinates.append(Coordinate(names[k], axes[k], initials[k], ranges[k]))
        limit = None
        if "limit_stiffness" in entry:
            if any(r is None for r in ranges):
                raise self.fail(_join(field, "limit_stiffness"), "a joint limit needs a range of motion for every axis")
            transition = math.radians(self.positive(entry.get("limit_transition_deg", 2.0),
                                                    _join(field, "limit_transition_deg"), "limit transition"))
            limit = JointLimit(
                self.quantity(entry["limit_stiffness"], _join(field, "limit_stiffness"), "limit_stiffness"),
                self.quantity(entry.get("limit_damping", 0.0), _join(field, "limit_damping"), "limit_damping"),
                self.quantity(transition, _join(field, "limit_transition_deg"), "limit_transition"),
            )
        elif "limit_damping" in entry or "limit_transition_deg" in entry:
            raise self.fail(_join(field, "limit_stiffness"), "missing: limit_damping and limit_transition_deg need it")
        source = self.string(entry.get("source", ""), _join(field, "source"))
        return Joint(name, parent, child, location, tuple(coordinates), limit, source)

    def per_axis_angles(self, entry: dict, field: str, n: int) -> list[float]:
        """initial_angle(_deg): a number for one axis, a list of n numbers for several."""
        if n == 1:
            return [self.angle(entry, field, "initial_angle", 0.0)]
        if "initial_angle" in entry and "initial_angle_deg" in entry:
            raise self.fail(_join(field, "initial_angle"), "give either 'initial_angle' (rad) or 'initial_angle_deg', not both")
        for key, scale in (("initial_angle", 1.0), ("initial_angle_deg", math.pi / 180.0)):
            if key in entry:
                values = entry[key]
                if not isinstance(values, list) or len(values) != n:
                    raise self.fail(_join(field, key), f"must list {n} angles, one per axis, got {shown(values)}")
                return [self.angle_value(v, f"{_join(field, key)}[{k}]", scale) for k, v in enumerate(values)]
        return [0.0] * n

    def per_axis_ranges(self, entry: dict, field: str, n: int) -> list[tuple[float, float] | None]:
        if n == 1:
            return [self.angle_range(entry, field)]
        if "range" in entry and "range_deg" in entry:
            raise self.fail(_join(field, "range"), "give either 'range' (rad) or 'range_deg', not both")
        for key, scale in (("range", 1.0), ("range_deg", math.pi / 180.0)):
            if key in entry:
                values = entry[key]
                if not isinstance(values, list) or len(values) != n:
                    raise self.fail(_join(field, key), f"must list {n} [minimum, maximum] pairs, one per axis")
                return [self.range_pair(value, f"{_join(field, key)}[{k}]", scale) for k, value in enumerate(values)]
        return [None] * n

    def tree_order(self, joints: tuple[Joint, ...], segments: tuple[Segment, ...]) -> tuple[Joint, ...]:
        """Check that the joints form a tree rooted at the base; return them parents first."""
        base = next(s.name for s in segments if s.fixed)
        by_child: dict[str, Joint] = {}
        for index, joint in enumerate(joints):
            field = f"joints[{index}] ({joint.name}).child"
            if joint.child == base:
                raise self.fail(field, f"'{base}' is the fixed base and cannot be a joint's child")
            if joint.child in by_child:
                raise self.fail(
                    field, f"segment '{joint.child}' already has a parent joint '{by_child[joint.child].name}'"
                )
            by_child[joint.child] = joint
        ordered: list[Joint] = []
        placed = {base}
        remaining = list(joints)
        while remaining:
            ready = [j for j in remaining if j.parent in placed]
            if not ready:
                joint = remaining[0]
                raise self.fail(
                    f"joints[{joints.index(joint)}] ({joint.name})",
                    f"the joints do not form a tree rooted at the base '{base}': "
                    f"'{joint.parent}' is never connected to the base (a loop or a detached chain)",
                )
            for joint in ready:
                ordered.append(joint)
                placed.add(joint.child)
                remaining.remove(joint)
        for index, segment in enumerate(segments):
            if segment.name not in placed:
                raise self.fail(
                    f"segments[{index}] ({segment.name})", "is not connected to the base by any joint"
                )
        return tuple(ordered)

    def point_mass(self, item: Any, field: str, claim, segment_names: set[str]) -> PointMass:
        field = self.labelled(item, field)
        entry = self.table(item, field, {"name", "segment", "mass", "position"}, {"source"})
        name = self.identifier(entry["name"], _join(field, "name"))
        claim(name, _join(field, "name"))
        segment = self.identifier(entry["segment"], _join(field, "segment"))
        if segment not in segment_names:
            raise self.fail(_join(field, "segment"), f"no segment named '{segment}'")
        mass = self.quantity(entry["mass"], _join(field, "mass"), "mass")
        position = self.position(entry["position"], _join(field, "position"))
        return PointMass(name, segment, mass, position, self.string(entry.get("source", ""), _join(field, "source")))

    def named_point(self, item: Any, field: str, claim, segment_names: set[str]) -> NamedPoint:
        field = self.labelled(item, field)
        entry = self.table(item, field, {"name", "segment", "position"}, {"source"})
        name = self.identifier(entry["name"], _join(field, "name"))
        claim(name, _join(field, "name"))
        segment = self.identifier(entry["segment"], _join(field, "segment"))
        if segment not in segment_names:
            raise self.fail(_join(field, "segment"), f"no segment named '{segment}'")
        position = self.position(entry["position"], _join(field, "position"))
        return NamedPoint(name, segment, position, self.string(entry.get("source", ""), _join(field, "source")))

    def point_force(self, item: Any, field: str, claim, point_names: set[str]) -> PointForce:
        field = self.labelled(item, field)
        entry = self.table(item, field, {"name", "point"}, {"source"})
        name = self.identifier(entry["name"], _join(field, "name"))
        claim(name, _join(field, "name"))
        point = self.identifier(entry["point"], _join(field, "point"))
        if point not in point_names:
            raise self.fail(_join(field, "point"), f"no named point '{point}' (declare it under [[points]])")
        return PointForce(name, point, self.string(entry.get("source", ""), _join(field, "source")))


def _is_name(text: str) -> bool:
    """A valid name (see :meth:`_Validator.identifier`)."""
    return len(text) <= MAX_NAME_LENGTH and _IDENTIFIER.fullmatch(text) is not None and "__" not in text


def _join(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key


def _type_name(value: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(value), type(value).__name__)


def _closest(key: str, allowed: set[str]) -> str | None:
    import difflib

    matches = difflib.get_close_matches(key[:MAX_NAME_LENGTH], sorted(allowed), n=1, cutoff=0.6)
    return matches[0] if matches else None
