"""Muscles, their paths and wrap cylinders as spec ``[[muscles]]`` tables (De Groote et al. 2016).

========================================  ======================================================
OpenSim                                   spec (``model = "de_groote_2016"``, ``curves = "de_groote_2016"``)
========================================  ======================================================
max_isometric_force                       ``max_isometric_force`` (N)
optimal_fiber_length                      ``optimal_fiber_length`` (m)
tendon_slack_length                       ``tendon_slack_length`` (m)
pennation_angle_at_optimal                ``pennation_angle_at_optimal`` (rad)
max_contraction_velocity                  ``max_contraction_velocity`` (optimal fiber lengths / s)
ignore_tendon_compliance                  ``tendon = "rigid"`` if true, else ``"compliant"``
ignore_activation_dynamics                ``activation = {type = "input"}`` if true, else
                                          ``{type = "first_order", initial = default_activation}``
activation_time_constant,                 ``activation_time_constant``, ``deactivation_time_constant`` (s)
deactivation_time_constant
DeGrooteFregly2016Muscle                  ``tendon_strain_at_one_norm_force``,
tendon_strain_at_one_norm_force,          ``passive_fiber_strain_at_one_norm_force``, ``fiber_damping``
passive_fiber_strain_at_one_norm_force,
fiber_damping
Millard2012EquilibriumMuscle              ``substituted_from = "Millard2012EquilibriumMuscle"``; the
TendonForceLengthCurve and                strains at one normalised force of its curves become the two
FiberForceLengthCurve                     strains above, ``fiber_damping`` kept; the curve shapes are
strain_at_one_norm_force                  De Groote's
Thelen2003Muscle                          ``substituted_from = "Thelen2003Muscle"``; the two strains
FmaxTendonStrain, FmaxMuscleStrain        above (same meaning); Thelen's curve shape parameters
                                          (KshapeActive, Af, Flen, ...) are not imported
GeometryPath PathPoint                    ``{segment, position = [x, y, z]}``
ConditionalPathPoint                      ``{segment, x, y, z, kind = "conditional", coordinate, range}``
MovingPathPoint                           ``{segment, kind = "moving", x = {f}, y = {f}, z = {f}, coordinate}``
PathWrap over a WrapCylinder              ``wrap = [{kind = "cylinder", segment, radius, length,
                                          location, orientation, quadrant, between = [i, j]}]``
                                          (0-based points; OpenSim's range -1 -1 is the whole path)
========================================  ======================================================

Values absent from the file take OpenSim 4.6's defaults (the tables below). Other wrap objects
(WrapSphere, WrapEllipsoid, WrapTorus, ...) are skipped with a warning that lists each, and every
other property of a muscle that the file sets is listed as not imported.
"""
from __future__ import annotations

import numpy as np

from .context import ImportContext
from .document import FRAME_TYPES, Component
from .functions import function_element, shifted, spec_function
from .geometry import Placement, angles_xyz
from .skeleton import Skeleton

MUSCLE_TYPES = ("DeGrooteFregly2016Muscle", "Millard2012EquilibriumMuscle", "Thelen2003Muscle")

#: OpenSim 4.6's defaults of the properties read (printed by OpenSim 4.6 for default-constructed muscles).
DEFAULTS = {
    "DeGrooteFregly2016Muscle": {"activation_time_constant": 0.015, "deactivation_time_constant": 0.060,
                                 "default_activation": 0.5, "fiber_damping": 0.0,
                                 "tendon_strain_at_one_norm_force": 0.049,
                                 "passive_fiber_strain_at_one_norm_force": 0.6},
    "Millard2012EquilibriumMuscle": {"activation_time_constant": 0.01, "deactivation_time_constant": 0.04,
                                     "default_activation": 0.05, "fiber_damping": 0.1,
                                     "tendon_strain_at_one_norm_force": 0.049,
                                     "passive_fiber_strain_at_one_norm_force": 0.7},
    "Thelen2003Muscle": {"activation_time_constant": 0.015, "deactivation_time_constant": 0.05,
                         "default_activation": 0.05, "fiber_damping": 0.0,
                         "tendon_strain_at_one_norm_force": 0.04, "passive_fiber_strain_at_one_norm_force": 0.6},
}
_COMMON = {"max_isometric_force": 1000.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2,
           "pennation_angle_at_optimal": 0.0, "max_contraction_velocity": 10.0}
#: Properties read (or harmless: used only by OpenSim's optimisation tools or as initial guesses).
_READ = set(_COMMON) | {"GeometryPath", "appliesForce", "ignore_tendon_compliance", "ignore_activation_dynamics",
                        "activation_time_constant", "deactivation_time_constant", "default_activation",
                        "fiber_damping", "tendon_strain_at_one_norm_force", "passive_fiber_strain_at_one_norm_force",
                        "FmaxTendonStrain", "FmaxMuscleStrain", "optimal_force", "default_fiber_length",
                        "default_normalized_tendon_force", "tendon_compliance_dynamics_mode", "components"}
#: Excitation bounds at these values are nmsgen's own (excitation in [0, 1]); others are listed.
_CONTROL_BOUNDS = {"min_control": 0.0, "max_control": 1.0}
WRAP_QUADRANTS = ("+x", "-x", "+y", "-y", "all")


def import_muscles(context: ImportContext, skeleton: Skeleton) -> list[dict]:
    """The ``[[muscles]]`` tables; other forces are listed as not imported."""
    document = context.document
    muscles = []
    unread: dict[str, list[str]] = {}
    for force in document.set_members("ForceSet"):
        if force.kind not in MUSCLE_TYPES:
            context.skip(f"{force.label}: only {', '.join(MUSCLE_TYPES)} forces are imported")
            continue
        if not document.flag(force, "appliesForce", True):
            context.skip(f"{force.label}: appliesForce is false")
            continue
        muscles.append(_muscle(context, skeleton, force))
        for node in force.element:
            if node.tag in _CONTROL_BOUNDS and _CONTROL_BOUNDS[node.tag] == document.number(force, node.tag):
                continue
            if node.tag not in _READ:
                unread.setdefault(f"{force.kind} {node.tag}", []).append(force.name)
    grouped: dict[tuple[str, tuple[str, ...]], list[str]] = {}
    for what, names in unread.items():
        kind, prop = what.split(" ")
        grouped.setdefault((kind, tuple(names)), []).append(prop)
    for (kind, names), props in grouped.items():
        context.skip(f"{kind} properties {', '.join(props)} (not parameters of De Groote's model), as set in "
                     f"{len(names)} muscle{'s' if len(names) > 1 else ''}: {', '.join(names)}")
    return muscles


def _value(context: ImportContext, force: Component, key: str, default: float) -> float:
    return context.document.number(force, key, default)


def _muscle(context: ImportContext, skeleton: Skeleton, force: Component) -> dict:
    document = context.document
    defaults = DEFAULTS[force.kind]
    table: dict = {"name": context.name(force.name, force.label), "model": "de_groote_2016"}
    if force.kind != "DeGrooteFregly2016Muscle":
        table["substituted_from"] = force.kind
    for key, default in _COMMON.items():
        table[key] = _value(context, force, key, default)
    table["tendon"] = "rigid" if document.flag(force, "ignore_tendon_compliance", False) else "compliant"
    if force.kind == "Millard2012EquilibriumMuscle":
        tendon = _curve_value(context, force, "TendonForceLengthCurve", defaults["tendon_strain_at_one_norm_force"])
        passive = _curve_value(context, force, "FiberForceLengthCurve",
                               defaults["passive_fiber_strain_at_one_norm_force"])
    elif force.kind == "Thelen2003Muscle":
        tendon = _value(context, force, "FmaxTendonStrain", defaults["tendon_strain_at_one_norm_force"])
        passive = _value(context, force, "FmaxMuscleStrain", defaults["passive_fiber_strain_at_one_norm_force"])
    else:
        tendon = _value(context, force, "tendon_strain_at_one_norm_force", defaults["tendon_strain_at_one_norm_force"])
        passive = _value(context, force, "passive_fiber_strain_at_one_norm_force",
                         defaults["passive_fiber_strain_at_one_norm_force"])
    table["tendon_strain_at_one_norm_force"] = tendon
    table["passive_fiber_strain_at_one_norm_force"] = passive
    table["fiber_damping"] = _value(context, force, "fiber_damping", defaults["fiber_damping"])
    for key in ("activation_time_constant", "deactivation_time_constant"):
        table[key] = _value(context, force, key, defaults[key])
    if document.flag(force, "ignore_activation_dynamics", False):
        table["activation"] = {"type": "input"}
    else:
        table["activation"] = {"type": "first_order",
                               "initial": _value(context, force, "default_activation", defaults["default_activation"])}
    table["curves"] = "de_groote_2016"
    path_component = next((c for c in document.components.values()
                           if c.kind == "GeometryPath" and c.path.startswith(force.path + "/")), None)
    if path_component is None:
        raise document.fail(force, "has no <GeometryPath>")
    points, names = _path(context, skeleton, path_component)
    table["path"] = points
    context.wrapped.clear()
    wraps = _wraps(context, skeleton, force, path_component, len(points))
    if wraps:
        table["wrap"] = wraps
    table["source"] = (f"osim: {force.label}; path points {', '.join(names)}"
                       + (f"; wraps over {', '.join(context.wrapped)}" if wraps else ""))
    return table


def _curve_value(context: ImportContext, force: Component, curve: str, default: float) -> float:
    node = force.element.find(curve)
    if node is None:
        return default
    return context.document.number(context.document.child(force, node), "strain_at_one_norm_force", default)


def _place(context: ImportContext, skeleton: Skeleton, point: Component) -> tuple[str, Placement]:
    frame = context.document.socket(point, "parent_frame", FRAME_TYPES)
    body, in_body = context.document.frame_placement(frame)
    place = skeleton.places[body.path]
    return place.segment, place.placement.then(in_body)


def _coordinate(context: ImportContext, skeleton: Skeleton, point: Component, socket: str) -> str:
    coordinate = context.document.socket(point, socket, ("Coordinate",))
    return skeleton.coordinates[coordinate.name]


def _path(context: ImportContext, skeleton: Skeleton, path: Component) -> tuple[list[dict], list[str]]:
    document = context.document
    points, names = [], []
    nodes = path.element.findall("PathPointSet/objects/*")
    if len(nodes) < 2:
        raise document.fail(path, f"a path needs at least two points, the file has {len(nodes)}")
    for node in nodes:
        point = document.components.get(f"{path.path}/pathpointset/{node.get('name', '')}") or document.child(path, node)
        segment, placement = _place(context, skeleton, point)
        names.append(point.name)
        if point.kind == "MovingPathPoint":
            points.append(_moving(context, skeleton, point, segment, placement))
            continue
        if point.kind not in ("PathPoint", "ConditionalPathPoint"):
            raise document.fail(point, f"{point.kind} is not supported (PathPoint, ConditionalPathPoint, MovingPathPoint)")
        x, y, z = (float(v) + 0.0 for v in placement.point(document.numbers(point, "location", 3)))
        if point.kind == "PathPoint":
            points.append({"segment": segment, "position": [x, y, z]})
        else:
            points.append({"segment": segment, "x": x, "y": y, "z": z, "kind": "conditional",
                           "coordinate": _coordinate(context, skeleton, point, "coordinate"),
                           "range": document.numbers(point, "range", 2)})
    return points, names


def _moving(context: ImportContext, skeleton: Skeleton, point: Component, segment: str, placement: Placement) -> dict:
    document = context.document
    if not np.allclose(placement.rotation, np.eye(3), rtol=0, atol=1e-15):
        raise document.fail(point, "a MovingPathPoint on a frame rotated from its segment (an offset frame or a "
                                   "welded body) is not supported")
    entry: dict = {"segment": segment, "kind": "moving"}
    coordinates = set()
    for k, axis in enumerate("xyz"):
        holder = point.element.find(f"{axis}_location")
        if holder is None:
            raise document.fail(point, f"missing <{axis}_location>")
        holder_component = document.child(point, holder)
        node = function_element(document, holder_component)
        if node is None:
            raise document.fail(holder_component, "holds no function")
        function = shifted(spec_function(document, holder_component, node), float(placement.translation[k]))
        if function is None:
            raise document.fail(holder_component, "a MultiplierFunction on a welded body cannot be shifted")
        entry[axis] = function
        coordinates.add(_coordinate(context, skeleton, point, f"{axis}_coordinate"))
    if len(coordinates) != 1:
        raise document.fail(point, f"x, y and z follow different coordinates ({', '.join(sorted(coordinates))}); "
                                   "nmsgen's moving points follow one")
    entry["coordinate"] = coordinates.pop()
    return entry


def _wraps(context: ImportContext, skeleton: Skeleton, force: Component, path: Component, count: int) -> list[dict]:
    document = context.document
    wraps = []
    for node in path.element.findall("PathWrapSet/objects/PathWrap"):
        wrap = document.child(path, node)
        name = document.text(wrap, "wrap_object")
        objects = [c for c in document.components.values()
                   if c.name == name and "/wrapobjectset/" in c.path and c.kind.startswith("Wrap")]
        if len(objects) != 1:
            raise document.fail(wrap, f"wrap object '{name}' {'is ambiguous' if objects else 'does not exist'}")
        target = objects[0]
        if target.kind != "WrapCylinder":
            context.skip(f"{force.label}: wraps over {target.label}, not imported (nmsgen wraps over cylinders only; "
                         "the path ignores it)")
            continue
        if not document.flag(target, "active", True):
            context.skip(f"{force.label}: {target.label} is inactive in the file")
            continue
        body = document.components[target.path.rsplit("/wrapobjectset/", 1)[0]]
        place = skeleton.places[body.path]
        in_body = Placement.offset(document.numbers(target, "translation", 3, [0.0] * 3),
                                   document.numbers(target, "xyz_body_rotation", 3, [0.0] * 3))
        placed = place.placement.then(in_body)
        quadrant = document.text(target, "quadrant", "all").strip()
        quadrant = {"x": "+x", "y": "+y"}.get(quadrant, quadrant)
        if quadrant not in WRAP_QUADRANTS:
            raise document.fail(target, f"quadrant '{quadrant}' is not one of {', '.join(WRAP_QUADRANTS)}")
        first, last = (int(v) for v in document.numbers(wrap, "range", 2, [-1.0, -1.0]))
        between = [0, count - 1] if first < 1 or last < 1 else [first - 1, min(last, count) - 1]
        wraps.append({"kind": "cylinder", "segment": place.segment,
                      "radius": document.number(target, "radius"), "length": document.number(target, "length", 1.0),
                      "location": [float(v) + 0.0 for v in placed.translation],
                      "orientation": [float(v) + 0.0 for v in angles_xyz(placed.rotation)],
                      "quadrant": quadrant, "between": between})
        context.wrapped.append(target.label)
    return wraps


__all__ = ["DEFAULTS", "MUSCLE_TYPES", "import_muscles"]
