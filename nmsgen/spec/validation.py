"""Validation of a parsed spec into an immutable :class:`~nmsgen.spec.records.Spec`: the
skeleton (model, segments, joints, point masses, named points, forces) here, the muscles in
:mod:`nmsgen.spec.muscles`.

Every error names the file, the field and the problem (:class:`~nmsgen.errors.SpecError`).
Conventions (frames, signs, units): :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

import keyword
import math
import sys
from typing import Any, Callable

from ..conventions import STANDARD_GRAVITY
from .checks import Checker, shown, subfield, type_name
from .joints import (
    FRAME_KEYS,
    TRANSFORM_JOINT_KEYS,
    TRANSFORM_JOINTS,
    coordinate_flags,
    joint_frames,
    transform_joint,
    validate_couplers,
)
from .muscles import check_path_coordinates, validate_muscle
from .records import Coordinate, Joint, JointLimit, NamedPoint, PointForce, PointMass, Position, Segment, Spec
from .reflexes import validate_reflexes

#: Size limits (README, "Limits"): generous for whole-body models, small enough that a hostile
#: spec fails at once instead of deriving for hours.
MAX_SEGMENTS = 200
MAX_ENTRIES = 1000          # point masses, points, forces, muscles (each)

#: Module names a model (and so its generated ``<name>.py``) may not take: it would shadow them.
_RESERVED_MODULES = frozenset(sys.stdlib_module_names) | {
    "casadi", "numpy", "sympy", "scipy", "matplotlib", "nmsgen", "mujoco", "pytest", "setuptools", "pip",
    "generated", "templates", "tests",
}

#: ``claim(name, field)`` records that ``field`` uses ``name``; a name used twice is an error.
Claim = Callable[[str, str], None]


def validate_spec(data: dict, file: str) -> Spec:
    """The :class:`nmsgen.spec.Spec` a parsed TOML document describes (``file`` names it in errors), with
    no ``source_sha256`` (:func:`nmsgen.spec.parse_spec` sets it)."""
    v = Checker(file)
    v.table(data, "", {"model", "segments"}, {"joints", "point_masses", "points", "forces", "muscles", "couplers",
                                               "reflexes"})
    model = v.table(data["model"], "model", {"name"}, {"description", "gravity", "source"})
    name = _model_name(v, model["name"], "model.name")
    description = v.string(model.get("description", ""), "model.description")
    v.string(model.get("source", ""), "model.source")  # text, as every table's source (not stored)
    gravity = v.number(model.get("gravity", STANDARD_GRAVITY), "model.gravity")
    if gravity < 0:
        raise v.fail("model.gravity", f"is a magnitude along -y and must be >= 0, got {gravity:g}")
    gravity = v.quantity(gravity, "model.gravity", "gravity")

    names: dict[str, str] = {}

    def claim(name_: str, field: str) -> None:
        if name_ in names:
            raise v.fail(field, f"name '{name_}' is already used by {names[name_].removesuffix('.name')}")
        names[name_] = field

    for key, limit in (("segments", MAX_SEGMENTS), ("joints", MAX_SEGMENTS), ("point_masses", MAX_ENTRIES),
                       ("points", MAX_ENTRIES), ("forces", MAX_ENTRIES), ("muscles", MAX_ENTRIES)):
        v.count(_entries(v, data, key), key, limit, key.replace("_", " "))
    segments = tuple(_segment(v, item, field, claim) for field, item in _entries(v, data, "segments"))
    if not segments:
        raise v.fail("segments", "a model needs at least one segment")
    fixed = [s for s in segments if s.fixed]
    if len(fixed) != 1:
        raise v.fail(
            "segments", f"exactly one segment must have fixed = true (the base), found {len(fixed)}"
        )
    segment_names = {s.name for s in segments}
    joints = tuple(
        _joint(v, item, field, claim, segment_names) for field, item in _entries(v, data, "joints")
    )
    joints = _tree_order(v, joints, segments)
    every_coordinate = {c.name: c for j in joints for c in j.coordinates}
    couplers = validate_couplers(v, _entries(v, data, "couplers"), every_coordinate, claim)
    point_masses = tuple(
        _point_mass(v, item, field, claim, segment_names)
        for field, item in _entries(v, data, "point_masses")
    )
    points = tuple(
        _named_point(v, item, field, claim, segment_names) for field, item in _entries(v, data, "points")
    )
    _check_massless_segments(v, segments, joints, point_masses)
    point_names = {p.name for p in points}
    forces = tuple(
        _point_force(v, item, field, claim, point_names) for field, item in _entries(v, data, "forces")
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
        held = {c.dependent for c in couplers}  # neither coupled nor locked coordinates are free
        return tuple(c.name for j in joints if (j.name in a) != (j.name in b) for c in j.coordinates
                     if not c.locked and c.name not in held)

    muscles = tuple(
        validate_muscle(v, item, field, claim, segment_names, crossed)
        for field, item in _entries(v, data, "muscles")
    )
    check_path_coordinates(v, _entries(v, data, "muscles"), muscles, {c.name for j in joints for c in j.coordinates})
    if not joints and not muscles:
        raise v.fail("segments", "the model has only its fixed base and nothing moves; add a moving segment "
                                 "and the joint that connects it ([[segments]], [[joints]]), or a muscle")
    reflexes = validate_reflexes(v, _entries(v, data, "reflexes"), muscles)
    spec = Spec(file=file, name=name, description=description, gravity=gravity, segments=segments, joints=joints,
                point_masses=point_masses, points=points, forces=forces, muscles=muscles, couplers=couplers,
                reflexes=reflexes)
    return spec


def _entries(v: Checker, data: dict, key: str) -> list[tuple[str, dict]]:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise v.fail(key, f"must be an array of tables ([[{key}]]), got {type_name(value)}")
    return [(f"{key}[{i}]", item) for i, item in enumerate(value)]


def _model_name(v: Checker, value: Any, field: str) -> str:
    """The model's name, also the generated module's: not a keyword nor a module it would shadow."""
    name = v.identifier(value, field)
    if keyword.iskeyword(name) or keyword.issoftkeyword(name):
        raise v.fail(field, f"'{name}' is a Python keyword; the generated module could not be imported")
    if name in _RESERVED_MODULES:
        raise v.fail(field, f"'{name}' is the name of a Python module; the generated '{name}.py' would "
                            "shadow it (choose another name)")
    return name


def _segment(v: Checker, item: Any, field: str, claim: Claim) -> Segment:
    field = v.labelled(item, field)
    entry = v.table(
        item, field, {"name", "length"},
        {"mass", "width", "com", "inertia", "fixed", "origin", "angle", "angle_deg", "source"},
    )
    name = v.identifier(entry["name"], subfield(field, "name"))
    claim(name, subfield(field, "name"))
    fixed = entry.get("fixed", False)
    if not isinstance(fixed, bool):
        raise v.fail(subfield(field, "fixed"), f"must be true or false, got {type_name(fixed)}")
    length = v.quantity(entry["length"], subfield(field, "length"), "length")
    if not fixed:
        for key in ("origin", "angle", "angle_deg"):
            if key in entry:
                raise v.fail(
                    subfield(field, key), "only the fixed base has a placement; a moving segment is placed by its joint"
                )
        if "mass" not in entry:
            raise v.fail(subfield(field, "mass"), "missing required field (a moving segment needs a mass)")
        if entry["mass"] == 0 and not isinstance(entry["mass"], bool):
            return _massless_segment(v, entry, field, name, length)
        if "width" not in entry and "inertia" not in entry:
            raise v.fail(field, "give 'width' (for I = m (L² + w²)/12) or an explicit 'inertia'")
    mass = v.quantity(entry["mass"], subfield(field, "mass"), "mass") if "mass" in entry else None
    width = v.quantity(entry["width"], subfield(field, "width"), "width") if "width" in entry else None
    inertia = _inertia(v, entry["inertia"], subfield(field, "inertia")) if "inertia" in entry else None
    com = v.position(entry["com"], subfield(field, "com")) if "com" in entry else None
    origin = v.pair(entry["origin"], subfield(field, "origin")) if "origin" in entry else (0.0, 0.0)
    v.coordinates(list(origin), subfield(field, "origin"))
    angle = v.in_radians(entry, field, "angle", item="angle", default=0.0)
    source = v.string(entry.get("source", ""), subfield(field, "source"))
    return Segment(name=name, length=length, mass=mass, width=width, com=com, inertia=inertia, fixed=fixed,
                   origin=origin, angle=angle, source=source)


def _massless_segment(v: Checker, entry: dict, field: str, name: str, length: float) -> Segment:
    """A moving segment of ``mass = 0``: it must have no inertia either (none given, or zeros);
    its ``com`` and ``width`` have nothing to act on and are dropped."""
    if "inertia" in entry:
        value = entry["inertia"]
        numbers = value if isinstance(value, list) else [value]
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) and x == 0 for x in numbers):
            raise v.fail(subfield(field, "inertia"), "a segment of mass 0 is massless and has no inertia either "
                                                     f"(omit 'inertia' or give zeros), got {shown(value)}; give "
                                                     "its mass if it has inertia")
    if "com" in entry:
        v.position(entry["com"], subfield(field, "com"))
    if "width" in entry:
        v.quantity(entry["width"], subfield(field, "width"), "width")
    return Segment(name=name, length=length, mass=0.0, width=None, com=None, inertia=None, fixed=False,
                   origin=(0.0, 0.0), angle=0.0, source=v.string(entry.get("source", ""), subfield(field, "source")))


def _check_massless_segments(v: Checker, segments: tuple[Segment, ...], joints: tuple[Joint, ...],
                             point_masses: tuple[PointMass, ...]) -> None:
    """Each massless segment must carry mass through its subtree (its point masses, or a massive
    segment below it): else the coordinates of its joint move nothing and M is singular."""
    children: dict[str, list[str]] = {}
    for joint in joints:
        children.setdefault(joint.parent, []).append(joint.child)
    carried = {p.segment for p in point_masses} | {s.name for s in segments if not s.fixed and s.mass}

    def carries_mass(segment: str) -> bool:
        return segment in carried or any(carries_mass(child) for child in children.get(segment, ()))

    joint_of = {j.child: j for j in joints}
    for index, segment in enumerate(segments):
        if segment.massless and not carries_mass(segment.name):
            joint = joint_of.get(segment.name)
            moved = (f"the coordinate(s) {', '.join(c.name for c in joint.coordinates)} of joint '{joint.name}' "
                     "would move no mass" if joint else "it moves no mass")
            raise v.fail(f"segments[{index}] ({segment.name}).mass",
                         f"0 (massless), and no segment or point mass below it has mass: {moved} and the mass "
                         "matrix would be singular; give it a mass, or a massive child")


def _inertia(v: Checker, value: Any, field: str) -> float | tuple[float, ...]:
    """Izz (planar), principal (Ixx, Iyy, Izz) or (Ixx, Iyy, Izz, Ixy, Iyz, Ixz), kg m² about the
    centre of mass in the segment's frame."""
    if not isinstance(value, list):
        return v.quantity(value, field, "inertia")
    if len(value) not in (3, 6):
        raise v.fail(field, f"give Izz, [Ixx, Iyy, Izz] or [Ixx, Iyy, Izz, Ixy, Iyz, Ixz], got {len(value)} numbers")
    kinds = ("inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_yz", "inertia_xz")
    numbers = tuple(v.quantity(x, f"{field}[{k}]", kind) for k, (x, kind) in enumerate(zip(value, kinds)))
    xx, yy, zz = numbers[:3]
    if min(xx, yy, zz) <= 0 or xx + yy < zz or yy + zz < xx or zz + xx < yy:
        raise v.fail(field, "the principal moments must be positive and satisfy the triangle inequality "
                            f"(Ixx + Iyy >= Izz, ...), got {xx:g}, {yy:g}, {zz:g}")
    if len(numbers) == 6 and any(numbers[3:]):
        _check_principal_moments(v, numbers, field)
    return numbers


def _check_principal_moments(v: Checker, numbers: tuple[float, ...], field: str) -> None:
    """A full tensor's principal moments (its eigenvalues) are positive and satisfy the triangle
    inequality, as a rigid body's must (rounding allowed: 1e-9 of the trace)."""
    import numpy as np

    xx, yy, zz, xy, yz, xz = numbers
    moments = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
    slack = 1e-9 * (xx + yy + zz)
    if moments[0] <= 0 or moments[0] + moments[1] < moments[2] - slack:
        raise v.fail(field, "the principal moments (eigenvalues of the tensor) must be positive and satisfy the "
                            "triangle inequality, got " + ", ".join(f"{m:.4g}" for m in moments)
                            + ": check the products of inertia Ixy, Iyz, Ixz")


def _joint(v: Checker, item: Any, field: str, claim: Claim, segment_names: set[str]) -> Joint:
    field = v.labelled(item, field)
    entry = v.table(
        item, field, {"name", "parent", "child"},
        {"type", "axes", "coordinates", "location", "initial_angle", "initial_angle_deg", "range", "range_deg",
         "limit_stiffness", "limit_damping", "limit_transition", "limit_transition_deg", "source"} | FRAME_KEYS | TRANSFORM_JOINT_KEYS,
    )
    name = v.identifier(entry["name"], subfield(field, "name"))
    claim(name, subfield(field, "name"))
    kind = v.string(entry.get("type", "revolute"), subfield(field, "type"))
    counts = {"revolute": 1, "hinge": 1, "universal": 2, "spherical": 3}
    if kind not in counts and kind not in TRANSFORM_JOINTS:
        raise v.fail(subfield(field, "type"), f"unknown joint type '{kind}'; choose from "
                                              f"{', '.join(list(counts) + list(TRANSFORM_JOINTS))}")
    if kind in TRANSFORM_JOINTS:
        if "axes" in entry:
            raise v.fail(subfield(field, "axes"), f"a {kind} joint does not take 'axes'"
                                                  + ("" if kind == "planar" else "; give 'axis'"))
        coordinates, transforms = transform_joint(v, entry, field, name, kind, claim)
        return _joint_record(v, entry, field, name, kind, coordinates, transforms, segment_names)
    for key in sorted(TRANSFORM_JOINT_KEYS - {"coordinates", "range"}):
        if key in entry:
            raise v.fail(subfield(field, key), f"a {kind} joint does not take '{key}' (sliders, planar and custom "
                                               "joints do)")
    if "axes" in entry:
        axes = entry["axes"]
        if not isinstance(axes, list) or any(a not in ("x", "y", "z") for a in axes):
            raise v.fail(subfield(field, "axes"), f"must be a list of \"x\", \"y\", \"z\", got {shown(axes)}")
        for first, second in zip(axes, axes[1:]):
            if first == second:
                raise v.fail(subfield(field, "axes"), f"two consecutive rotations about the same axis "
                             f"({first}, {second}) are one rotation, and the mass matrix would be singular; "
                             "consecutive axes must differ (e.g. [\"z\", \"x\", \"y\"])")
    elif counts[kind] == 1:
        axes = ["z"]
    else:
        raise v.fail(subfield(field, "axes"), f"missing: a {kind} joint needs its {counts[kind]} rotation axes "
                                              "(a body-fixed sequence, e.g. [\"z\", \"x\", \"y\"])")
    if len(axes) != counts[kind]:
        raise v.fail(subfield(field, "axes"), f"a {kind} joint has {counts[kind]} axes, got {len(axes)}")
    n = len(axes)
    if "coordinates" in entry:
        names = entry["coordinates"]
        if not isinstance(names, list) or len(names) != n:
            raise v.fail(subfield(field, "coordinates"), f"must list {n} coordinate names, got {shown(names)}")
        names = [v.identifier(c, f"{subfield(field, 'coordinates')}[{k}]") for k, c in enumerate(names)]
    elif n == 1:
        names = [name]
    else:
        names = [f"{name}_{axis}" if axes.count(axis) == 1 else f"{name}_{axis}{k}" for k, axis in enumerate(axes)]
    for k, coordinate in enumerate(names):
        if coordinate != name:
            claim(coordinate, f"{subfield(field, 'coordinates')}[{k}]")
    # One axis: a number and a [minimum, maximum] pair; several: a list of them, one per axis.
    per_axis = None if n == 1 else n
    initials = v.in_radians(entry, field, "initial_angle", item="angle", per_axis=per_axis, default=0.0)
    ranges = v.in_radians(entry, field, "range", item="range", per_axis=per_axis, default=None)
    if per_axis is None:
        initials, ranges = [initials], [ranges]
    coordinates = []
    locked, clamped = coordinate_flags(v, entry, field, n)
    for k in range(n):
        where = subfield(field, "initial_angle") + (f"[{k}]" if n > 1 else "")
        if ranges[k] is not None and not ranges[k][0] <= initials[k] <= ranges[k][1]:
            raise v.fail(
                where, f"initial angle {math.degrees(initials[k]):g}° lies outside the range of motion "
                       f"[{math.degrees(ranges[k][0]):g}°, {math.degrees(ranges[k][1]):g}°]",
            )
        coordinates.append(Coordinate(name=names[k], axis=axes[k], initial_angle=initials[k], range=ranges[k],
                                      locked=locked[k], clamped=clamped[k]))
    return _joint_record(v, entry, field, name, kind, tuple(coordinates), (), segment_names)


def _joint_record(v: Checker, entry: dict, field: str, name: str, kind: str, coordinates: tuple[Coordinate, ...],
                  transforms: tuple, segment_names: set[str]) -> Joint:
    """The joint: its parent and child, frames and limit, around its coordinates and transforms."""
    parent = v.identifier(entry["parent"], subfield(field, "parent"))
    child = v.identifier(entry["child"], subfield(field, "child"))
    for key, value in (("parent", parent), ("child", child)):
        if value not in segment_names:
            raise v.fail(subfield(field, key), f"no segment named '{value}'")
    if parent == child:
        raise v.fail(subfield(field, "child"), "a joint cannot connect a segment to itself")
    location = (
        v.position(entry["location"], subfield(field, "location")) if "location" in entry
        else Position(kind="distal")
    )
    ranges = [c.range for c in coordinates]
    limit = None
    if "limit_stiffness" in entry:
        if any(r is None for r in ranges):
            raise v.fail(subfield(field, "limit_stiffness"), "a joint limit needs a range of motion for every axis")
        transition = _limit_transition(v, entry, field, coordinates)
        limit = JointLimit(
            stiffness=v.quantity(entry["limit_stiffness"], subfield(field, "limit_stiffness"), "limit_stiffness"),
            damping=v.quantity(entry.get("limit_damping", 0.0), subfield(field, "limit_damping"), "limit_damping"),
            transition=v.quantity(transition, subfield(field, "limit_transition_deg"), "limit_transition"),
        )
    elif "limit_damping" in entry or "limit_transition_deg" in entry or "limit_transition" in entry:
        raise v.fail(subfield(field, "limit_stiffness"), "missing: limit_damping and limit_transition_deg need it")
    source = v.string(entry.get("source", ""), subfield(field, "source"))
    return Joint(name=name, parent=parent, child=child, location=location, coordinates=coordinates,
                 limit=limit, source=source, kind=kind, transforms=transforms, **joint_frames(v, entry, field))


def _limit_transition(v: Checker, entry: dict, field: str, coordinates: tuple[Coordinate, ...]) -> float:
    """The width of a joint limit's smooth onset in SI units (rad, or m for a translation):
    ``limit_transition`` (SI) or ``limit_transition_deg``; default 2° (2 mm for translations)."""
    if "limit_transition" in entry and "limit_transition_deg" in entry:
        raise v.fail(subfield(field, "limit_transition"), "give either 'limit_transition' (SI) or "
                                                          "'limit_transition_deg', not both")
    if "limit_transition" in entry:
        return v.positive(entry["limit_transition"], subfield(field, "limit_transition"), "limit transition")
    if "limit_transition_deg" not in entry and all(c.kind == "translation" for c in coordinates):
        return 0.002
    return math.radians(v.positive(entry.get("limit_transition_deg", 2.0), subfield(field, "limit_transition_deg"),
                                   "limit transition"))


def _tree_order(v: Checker, joints: tuple[Joint, ...], segments: tuple[Segment, ...]) -> tuple[Joint, ...]:
    """Check that the joints form a tree rooted at the base; return them parents first."""
    base = next(s.name for s in segments if s.fixed)
    by_child: dict[str, Joint] = {}
    for index, joint in enumerate(joints):
        field = f"joints[{index}] ({joint.name}).child"
        if joint.child == base:
            raise v.fail(field, f"'{base}' is the fixed base and cannot be a joint's child")
        if joint.child in by_child:
            raise v.fail(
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
            raise v.fail(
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
            raise v.fail(
                f"segments[{index}] ({segment.name})", "is not connected to the base by any joint"
            )
    return tuple(ordered)


def _point_mass(v: Checker, item: Any, field: str, claim: Claim, segment_names: set[str]) -> PointMass:
    field = v.labelled(item, field)
    entry = v.table(item, field, {"name", "segment", "mass", "position"}, {"source"})
    name = v.identifier(entry["name"], subfield(field, "name"))
    claim(name, subfield(field, "name"))
    segment = v.identifier(entry["segment"], subfield(field, "segment"))
    if segment not in segment_names:
        raise v.fail(subfield(field, "segment"), f"no segment named '{segment}'")
    mass = v.quantity(entry["mass"], subfield(field, "mass"), "mass")
    position = v.position(entry["position"], subfield(field, "position"))
    return PointMass(name=name, segment=segment, mass=mass, position=position,
                     source=v.string(entry.get("source", ""), subfield(field, "source")))


def _named_point(v: Checker, item: Any, field: str, claim: Claim, segment_names: set[str]) -> NamedPoint:
    field = v.labelled(item, field)
    entry = v.table(item, field, {"name", "segment", "position"}, {"source"})
    name = v.identifier(entry["name"], subfield(field, "name"))
    claim(name, subfield(field, "name"))
    segment = v.identifier(entry["segment"], subfield(field, "segment"))
    if segment not in segment_names:
        raise v.fail(subfield(field, "segment"), f"no segment named '{segment}'")
    position = v.position(entry["position"], subfield(field, "position"))
    return NamedPoint(name=name, segment=segment, position=position,
                      source=v.string(entry.get("source", ""), subfield(field, "source")))


def _point_force(v: Checker, item: Any, field: str, claim: Claim, point_names: set[str]) -> PointForce:
    field = v.labelled(item, field)
    entry = v.table(item, field, {"name", "point"}, {"source"})
    name = v.identifier(entry["name"], subfield(field, "name"))
    claim(name, subfield(field, "name"))
    point = v.identifier(entry["point"], subfield(field, "point"))
    if point not in point_names:
        raise v.fail(subfield(field, "point"), f"no named point '{point}' (declare it under [[points]])")
    return PointForce(name=name, point=point, source=v.string(entry.get("source", ""), subfield(field, "source")))
