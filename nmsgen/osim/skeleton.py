"""Bodies, joints, coordinates and coupler constraints of an OpenSim model as spec tables.

====================================  ====================================================
OpenSim                               spec
====================================  ====================================================
Ground                                the fixed base segment ``ground``
Body mass, mass_center, inertia       ``mass``, ``com``, ``inertia = [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]``
[Ixx Iyy Izz Ixy Ixz Iyz]             (about the centre of mass; reordered); a body of mass 0
                                      and no inertia: ``mass = 0`` alone, a massless segment
gravity [0, -g, 0]                    ``model.gravity = g`` (any other direction: an error)
PinJoint                              ``type = "revolute"`` (about the joint frame's z)
SliderJoint                           ``type = "slider"``, ``axis = "x"``
UniversalJoint                        ``type = "universal"``, ``axes = ["x", "y"]``
BallJoint, GimbalJoint                ``type = "spherical"``, ``axes = ["x", "y", "z"]``
PlanarJoint                           ``type = "planar"`` (``[rz, tx, ty]``)
FreeJoint                             ``type = "custom"``: rotations x, y, z, translations x, y, z
CustomJoint                           ``type = "custom"`` with ``transforms``; written as revolute,
                                      universal, spherical, slider or planar when its transforms
                                      are exactly one of those (identity functions about x, y, z)
WeldJoint                             the child merged into the parent: combined mass, centre of
                                      mass and inertia (parallel-axis theorem); its frames, points
                                      and wrap objects re-expressed in the parent's frame
parent/child PhysicalOffsetFrame      ``location``/``orientation``, ``child_location``/``child_orientation``
Coordinate default_value, range       ``initial_angle``/``range`` (rad) or ``initial_value``/``range``
                                      (a range of ±99999.9, OpenSim's "none", gives none)
Coordinate locked, clamped            ``locked``, ``clamped``
CoordinateCouplerConstraint           ``[[couplers]]`` (dependent = scale_factor * f(independent))
====================================  ====================================================

A BallJoint has the same configurations as nmsgen's spherical joint; its OpenSim speeds are the
angular velocity's components (Simbody's Ball mobilizer), nmsgen's the angle rates (noted).
Not imported (listed): default speeds other than 0, prescribed coordinates, other constraints.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .context import ImportContext
from .document import FRAME_TYPES, Component
from .functions import function_element, is_identity, is_zero, spec_function
from .geometry import MassProperties, Placement, angles_xyz, combined, inertia_tensor, spec_inertia

GROUND = "ground"
#: OpenSim writes a range of ±99999.9 for a coordinate without one: no range in the spec.
UNBOUNDED = 99999.0
_AXES = {(1.0, 0.0, 0.0): "x", (0.0, 1.0, 0.0): "y", (0.0, 0.0, 1.0): "z"}

#: Joint types with fixed coordinate roles: (spec type, axes key, coordinate kinds).
_FIXED_JOINTS = {
    "PinJoint": ("revolute", None, ("rotation",)),
    "SliderJoint": ("slider", None, ("translation",)),
    "UniversalJoint": ("universal", ["x", "y"], ("rotation", "rotation")),
    "BallJoint": ("spherical", ["x", "y", "z"], ("rotation",) * 3),
    "GimbalJoint": ("spherical", ["x", "y", "z"], ("rotation",) * 3),
    "PlanarJoint": ("planar", None, ("rotation", "translation", "translation")),
}
JOINT_TYPES = tuple(_FIXED_JOINTS) + ("FreeJoint", "CustomJoint", "WeldJoint")


@dataclass
class SegmentPlace:
    """Where an OpenSim body ended up: its segment and its frame's placement in that segment."""

    segment: str
    placement: Placement


@dataclass
class Skeleton:
    """The skeleton's spec tables, and the maps the muscle import needs."""

    gravity: float
    segments: list[dict]
    joints: list[dict]
    couplers: list[dict]
    places: dict[str, SegmentPlace]     # body component path -> its segment
    coordinates: dict[str, str]         # OpenSim coordinate name -> spec coordinate name


def _vector(values) -> list[float]:
    return [float(v) + 0.0 for v in values]   # + 0.0: no -0.0 in the spec


def import_skeleton(context: ImportContext) -> Skeleton:
    document = context.document
    model = Component("/", document.model)
    gravity_vector = document.numbers(model, "gravity", 3, [0.0, -9.80665, 0.0])
    if gravity_vector[0] != 0.0 or gravity_vector[2] != 0.0 or gravity_vector[1] > 0.0:
        raise document.fail("<gravity>", f"nmsgen's gravity points along -y; this model's is {gravity_vector} "
                                         "(rotate the model in OpenSim so that gravity is [0, -g, 0])")
    ground = document.components.get("/ground")
    if ground is None:
        raise document.fail("<Model>", "has no <Ground>")
    bodies = document.set_members("BodySet")
    joints = document.set_members("JointSet")
    for component in document.of_kind("Body"):
        if component not in bodies:
            raise document.fail(component, "a Body outside the model's BodySet is not supported")
    mass = {b.path: _mass_properties(context, b) for b in bodies}

    by_child: dict[str, tuple[Component, Component, Placement, Component, Placement]] = {}
    for joint in joints:
        if joint.kind not in JOINT_TYPES:
            raise document.fail(joint, f"{joint.kind} is not supported (nmsgen imports {', '.join(JOINT_TYPES)})")
        parent_body, parent_frame = document.frame_placement(document.socket(joint, "parent_frame", FRAME_TYPES))
        child_body, child_frame = document.frame_placement(document.socket(joint, "child_frame", FRAME_TYPES))
        if child_body.kind == "Ground":
            raise document.fail(joint, "its child frame is on the ground; reverse the joint (parent <-> child) in OpenSim")
        if child_body.path in by_child:
            raise document.fail(joint, f"body {child_body.path} is already the child of "
                                       f"{by_child[child_body.path][0].label} (a closed loop)")
        by_child[child_body.path] = (joint, parent_body, parent_frame, child_body, child_frame)

    context.names[GROUND] = ground.label
    places = {ground.path: SegmentPlace(GROUND, Placement.identity())}
    segment_mass: dict[str, MassProperties] = {}
    sources: dict[str, list[str]] = {GROUND: [ground.label]}
    joint_tables: list[dict] = []
    coordinates: dict[str, str] = {}
    pending = dict(by_child)
    while pending:
        ready = [p for p, (_, parent, *_rest) in pending.items() if parent.path in places]
        if not ready:
            joint = next(iter(pending.values()))[0]
            raise document.fail(joint, "its parent body is not connected to the ground (a loop or a detached chain)")
        for path in ready:
            joint, parent_body, parent_frame, child_body, child_frame = pending.pop(path)
            parent_place = places[parent_body.path]
            joint_in_parent = parent_place.placement.then(parent_frame)
            if joint.kind == "WeldJoint":
                placement = joint_in_parent.then(child_frame.inverse())
                places[child_body.path] = SegmentPlace(parent_place.segment, placement)
                if parent_place.segment == GROUND:
                    context.notes.append(f"{child_body.label} is welded to the ground by {joint.label}: it is part "
                                         "of the fixed base (its mass never moves)")
                else:
                    segment_mass[parent_place.segment] = combined(segment_mass[parent_place.segment],
                                                                   mass[child_body.path].placed(placement))
                sources[parent_place.segment].append(f"{child_body.label} welded by {joint.label}")
                continue
            segment = context.name(child_body.name, child_body.label)
            places[child_body.path] = SegmentPlace(segment, Placement.identity())
            segment_mass[segment] = mass[child_body.path]
            sources[segment] = [child_body.label]
            if joint.kind == "BallJoint":
                context.notes.append(f"{joint.label}: the same configurations as OpenSim's Ball mobilizer, but "
                                     "nmsgen's speeds are the X-Y-Z angle rates, OpenSim's the angular velocity")
            joint_tables.append(_joint_table(context, joint, parent_place.segment, segment, joint_in_parent,
                                             child_frame, coordinates))
    for body in bodies:
        if body.path not in places:
            raise document.fail(body, "is not connected to the ground by any joint")
    segments = [_segment_table(GROUND, None, sources[GROUND], joint_tables)]
    segments += [_segment_table(name, segment_mass[name], sources[name], joint_tables) for name in segment_mass]
    couplers = _couplers(context, coordinates)
    return Skeleton(gravity=-gravity_vector[1], segments=segments, joints=joint_tables, couplers=couplers,
                    places=places, coordinates=coordinates)


def _mass_properties(context: ImportContext, body: Component) -> MassProperties:
    document = context.document
    mass = document.number(body, "mass", 0.0)
    if mass < 0:
        raise document.fail(body, f"<mass> is negative ({mass:g} kg)")
    com = np.array(document.numbers(body, "mass_center", 3, [0.0, 0.0, 0.0]))
    inertia = inertia_tensor(document.numbers(body, "inertia", 6, [0.0] * 6))
    return MassProperties(mass, com, inertia)


def _segment_table(name: str, mass: MassProperties | None, sources: list[str], joints: list[dict]) -> dict:
    """A segment: its mass properties, and a drawing length (the farthest child joint or twice
    the centre of mass; nmsgen's dynamics do not use it when com and inertia are given)."""
    reach = [float(np.linalg.norm(j["location"])) for j in joints if j["parent"] == name]
    if mass is not None:
        reach.append(2.0 * float(np.linalg.norm(mass.com)))
    length = round(max(reach + [0.0]), 6) or 0.1
    table: dict = {"name": name}
    if mass is None:
        table["fixed"] = True
        table["length"] = length
    else:
        table["length"] = length
        table["mass"] = float(mass.mass)
        if mass.mass > 0 or np.any(mass.inertia):
            table["com"] = _vector(mass.com)
            table["inertia"] = _vector(spec_inertia(mass.inertia))
    table["source"] = "osim: " + " + ".join(sources)
    return table


def _coordinate_values(context: ImportContext, joint: Component, spec_joint: str, kinds: tuple[str, ...] | None,
                       coordinates: dict[str, str]) -> list[dict]:
    """The joint's coordinates: spec name, initial value, range, locked, clamped (SI units)."""
    document = context.document
    found = [c for c in (document.components.get(f"{joint.path}/{node.get('name')}")
                         for node in joint.element.findall("coordinates/Coordinate")) if c is not None]
    if kinds is not None and len(found) != len(kinds):
        raise document.fail(joint, f"a {joint.kind} has {len(kinds)} coordinates, the file lists {len(found)}")
    values = []
    for coordinate in found:
        name = coordinate.name
        spec_name = name if name == spec_joint and len(found) == 1 else context.name(name, coordinate.label)
        coordinates[name] = spec_name
        default = document.number(coordinate, "default_value", 0.0)
        speed = document.number(coordinate, "default_speed_value", 0.0)
        if speed != 0.0:
            context.skip(f"{coordinate.label}: default_speed_value {speed:g} (nmsgen starts at rest; "
                         f"`nmsgen simulate --set {spec_name}.speed={speed:g}` sets it)")
        if document.flag(coordinate, "prescribed", False):
            context.skip(f"{coordinate.label}: prescribed motion (the coordinate is free in nmsgen)")
        bounds = document.numbers(coordinate, "range", 2) if coordinate.element.find("range") is not None else None
        if bounds is not None and max(abs(b) for b in bounds) >= UNBOUNDED:
            bounds = None
        values.append({"name": spec_name, "initial": default, "range": bounds, "locked": document.flag(coordinate, "locked", False),
                       "clamped": document.flag(coordinate, "clamped", False), "label": coordinate.label})
    return values


def _joint_table(context: ImportContext, joint: Component, parent: str, child: str, in_parent: Placement,
                 in_child: Placement, coordinates: dict[str, str]) -> dict:
    name = context.name(joint.name, joint.label)
    table: dict = {"name": name}
    if joint.kind in _FIXED_JOINTS:
        kind, axes, kinds = _FIXED_JOINTS[joint.kind]
        values = _coordinate_values(context, joint, name, kinds, coordinates)
        transforms = None
    else:
        values = _coordinate_values(context, joint, name, None, coordinates)
        kind, axes, kinds, transforms = _custom(context, joint, values)
    table["type"] = kind
    table["parent"] = parent
    table["child"] = child
    if axes is not None:
        table["axes"] = axes
    if kind == "slider":
        table["axis"] = "x" if transforms is None else transforms
        transforms = None
    table["coordinates"] = [v["name"] for v in values]
    table["location"] = _vector(in_parent.translation)
    if not np.allclose(in_parent.rotation, np.eye(3), rtol=0, atol=1e-15):
        table["orientation"] = _vector(angles_xyz(in_parent.rotation))
    if np.any(in_child.translation != 0.0):
        table["child_location"] = _vector(in_child.translation)
    if not np.allclose(in_child.rotation, np.eye(3), rtol=0, atol=1e-15):
        table["child_orientation"] = _vector(angles_xyz(in_child.rotation))
    angular = kind in ("revolute", "universal", "spherical")
    initial_key = "initial_angle" if angular else "initial_value"
    single = len(values) == 1
    table[initial_key] = values[0]["initial"] if single else [v["initial"] for v in values]
    if all(v["range"] is not None for v in values):
        ranges = [v["range"] for v in values]
        table["range"] = ranges[0] if single else ranges
    elif any(v["range"] is not None for v in values):
        context.skip(f"{joint.label}: the ranges of some of its coordinates (others have none)")
    if kind == "custom":
        table["coordinate_kinds"] = list(kinds)
        table["transforms"] = transforms
    for flag in ("locked", "clamped"):
        if any(v[flag] for v in values):
            table[flag] = values[0][flag] if single else [v[flag] for v in values]
    table["source"] = f"osim: {joint.label}"
    return table


def _custom(context: ImportContext, joint: Component, values: list[dict]):
    """(spec type, axes, coordinate kinds, transforms) of a CustomJoint or FreeJoint."""
    document = context.document
    names = {context_name: v["name"] for context_name, v in zip(_osim_names(joint), values)}
    transforms = []
    if joint.kind == "FreeJoint":
        if len(values) != 6:
            raise document.fail(joint, f"a FreeJoint has 6 coordinates, the file lists {len(values)}")
        for k, (kind, axis) in enumerate([("rotation", a) for a in np.eye(3)] + [("translation", a) for a in np.eye(3)]):
            transforms.append({"kind": kind, "axis": _vector(axis), "coordinate": values[k]["name"],
                               "function": {"type": "linear", "slope": 1.0, "intercept": 0.0}})
    else:
        spatial = joint.element.find("SpatialTransform")
        if spatial is None:
            raise document.fail(joint, "a CustomJoint without a <SpatialTransform>")
        for node in spatial.findall("TransformAxis"):
            axis_component = document.child(joint, node)
            kind = "rotation" if (node.get("name") or "").startswith("rotation") else "translation"
            used = (axis_component.element.findtext("coordinates") or "").split()
            function_node = function_element(document, axis_component)
            if function_node is None:
                if used:
                    raise document.fail(axis_component, "names a coordinate but has no function")
                continue
            function = spec_function(document, axis_component, function_node)
            if not used and is_zero(function):
                continue
            if len(used) > 1:
                raise document.fail(axis_component, f"a function of {len(used)} coordinates ({', '.join(used)}) is "
                                                    "not supported; nmsgen's transforms are functions of one coordinate")
            axis = np.array(document.numbers(axis_component, "axis", 3))
            if np.linalg.norm(axis) == 0:
                raise document.fail(axis_component, "<axis> is zero")
            entry = {"kind": kind, "axis": _vector(axis / np.linalg.norm(axis))}
            if used:
                if used[0] not in names:
                    raise document.fail(axis_component, f"coordinate '{used[0]}' is not one of the joint's "
                                                        f"({', '.join(names) or 'none'})")
                entry["coordinate"] = names[used[0]]
            entry["function"] = function
            transforms.append(entry)
    kinds = tuple("rotation" if any(t.get("coordinate") == v["name"] and t["kind"] == "rotation" for t in transforms)
                  else "translation" for v in values)
    simple = _simple_joint(transforms, [v["name"] for v in values])
    if simple is not None:
        kind, axes, order = simple
        values[:] = [next(v for v in values if v["name"] == n) for n in order]
        return kind, axes, tuple(kinds), (transforms[0]["axis"] if kind == "slider" else None)
    return "custom", None, kinds, transforms


def _osim_names(joint: Component) -> list[str]:
    return [node.get("name", "") for node in joint.element.findall("coordinates/Coordinate")]


def _simple_joint(transforms: list[dict], names: list[str]):
    """``(type, axes, coordinate order)`` when the transforms are exactly a revolute, universal,
    spherical, slider or planar joint (identity functions about x, y, z), else ``None``."""
    if not transforms or any("coordinate" not in t or not is_identity(t["function"]) for t in transforms):
        return None
    used = [t["coordinate"] for t in transforms]
    if sorted(used) != sorted(names) or len(set(used)) != len(used):
        return None
    letters = [_AXES.get(tuple(t["axis"])) for t in transforms]
    kinds = [t["kind"] for t in transforms]
    if None in letters:
        return None
    if all(k == "rotation" for k in kinds) and all(a != b for a, b in zip(letters, letters[1:])):
        return {1: "revolute", 2: "universal", 3: "spherical"}[len(kinds)], letters, used
    if kinds == ["translation"]:
        return "slider", None, used
    if sorted(zip(kinds, letters)) == [("rotation", "z"), ("translation", "x"), ("translation", "y")]:
        by = {(k, a): t["coordinate"] for k, a, t in zip(kinds, letters, transforms)}
        return "planar", None, [by[("rotation", "z")], by[("translation", "x")], by[("translation", "y")]]
    return None


def _couplers(context: ImportContext, coordinates: dict[str, str]) -> list[dict]:
    document = context.document
    couplers = []
    for constraint in document.set_members("ConstraintSet"):
        enforced = document.flag(constraint, "isEnforced", True) and not document.flag(constraint, "isDisabled", False)
        if constraint.kind != "CoordinateCouplerConstraint":
            context.skip(f"{constraint.label}: constraints other than CoordinateCouplerConstraint are not imported")
            continue
        if not enforced:
            context.skip(f"{constraint.label}: not enforced in the file")
            continue
        independent = document.text(constraint, "independent_coordinate_names").split()
        dependent = document.text(constraint, "dependent_coordinate_name")
        if len(independent) != 1:
            raise document.fail(constraint, f"{len(independent)} independent coordinates; nmsgen couples one")
        for name in independent + [dependent]:
            if name not in coordinates:
                raise document.fail(constraint, f"no coordinate named '{name}'")
        holder = constraint.element.find("coupled_coordinates_function")
        node = None if holder is None else next(iter(holder), None)
        if node is None:
            raise document.fail(constraint, "missing <coupled_coordinates_function>")
        function = spec_function(document, constraint, node)
        scale = document.number(constraint, "scale_factor", 1.0)
        if scale != 1.0:
            function = {"type": "multiplier", "scale": scale, "function": function}
        couplers.append({"name": context.name(constraint.name, constraint.label), "dependent": coordinates[dependent],
                         "independent": coordinates[independent[0]], "function": function,
                         "source": f"osim: {constraint.label}"})
    return couplers
