"""A model as MuJoCo MJCF (XML), for MuJoCo's viewer and as a cross-check of the dynamics.

What is written, from the validated spec and the model's parameter values (by name, defaults or
overrides; the numbers that enter nmsgen's dynamics):

* one ``<body>`` per segment, nested as the joint tree, at its joint's location in the parent's
  frame; the fixed base is a body without joints at its origin, turned by its angle about z;
* ``<inertial>`` with the mass, the centre of mass and the full inertia tensor about it
  (``fullinertia="Ixx Iyy Izz Ixy Ixz Iyz"``, MuJoCo's order). A planar segment's inertia is
  nmsgen's Izz (given, or m (L² + w²)/12), and its Ixx and Iyy, which a planar model never
  uses, are written as Izz (so that MuJoCo's triangle inequality holds); a spatial segment given
  only a width is the box of square section nmsgen derives with; a massless segment gets
  :data:`MUJOCO_MASSLESS` (MuJoCo refuses moving bodies lighter than mjMINVAL = 1e-15);
* its joint's transform (a rotational joint's rotations, or a slider's, planar or custom
  joint's ``transforms``): each translation or rotation of a coordinate MJCF writes a joint for
  must be ±q + c of it (MuJoCo's hinge turns, its slide moves, by exactly its joint's value):
  ``slide`` joints along the translation axes (in the joint frame, applied first), then ``hinge``
  joints in the rotation sequence (MuJoCo composes a body's joints in order, each about its axis
  in the frame the previous ones reached — nmsgen's sequence), named as the coordinates, with
  their ranges (``limited``). Constants c, constant transforms, locked coordinates (at their
  initial value: the child welded, no joint) and coordinates coupled to locked ones become fixed
  offsets and turns; a constant turn C before a hinge about n is carried past it as the hinge
  about C n (C R(n, q) = R(C n, q) C), and what is left turns the child's contents. A joint frame
  turned in the parent (``orientation``) is the body's ``quat``; a joint frame offset or turned in
  the child (``child_location``, ``child_orientation``) is written by putting the child's contents
  in the joint frame;
* every coupler between two written joints as ``<equality><joint joint1=dependent
  joint2=independent polycoef="a0 ... a4">`` (its function a polynomial of degree ≤ 4: linear,
  polynomial, a multiple of one; MuJoCo's joint references are 0, so dependent = Σ a_k x^k);
* every point mass as a body welded to its segment, with the mass at its origin and no inertia
  (point masses on the fixed base do not move and are left out, as in nmsgen);
* every named point as a ``<site>``;
* every via-point muscle as a ``<spatial>`` tendon through sites at its via points, and a
  muscle with constant moment arms as a ``<fixed>`` tendon with ``coef = −r`` (nmsgen's
  r = −∂L/∂q); each tendon has a ``<general>`` actuator that pulls with ``F0 · ctrl``
  (``ctrl`` in [0, 1]) — nmsgen's muscle dynamics are not exported. Muscles with polynomial
  moment arms or a prescribed path cannot be tendons in MJCF and are left out with a warning;
* gravity (along −y), contact disabled, capsule geoms from each segment's origin to its distal
  end for display only (no contact, no mass: ``inertiafromgeom="false"``).

Any other transform of a coordinate (a spline, a multiple of one, a slope other than ±1, a
coordinate driving two transforms) and any other coupler (a spline, degree > 4) is refused with
an :class:`ExportError` naming the joint or coupler, the transform and why: MJCF has no joint
whose transform is a nonlinear function of its value, and an approximate export would have other
dynamics.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping
from xml.sax.saxutils import quoteattr

import numpy as np
import sympy

from ..errors import NmsgenError
from ..spec import Position, Spec, ViaPoint
from ..spec.functions import LinearFunction, MultiplierFunction, PolynomialFunction, SplineFunction
from ..symbolic.coordinates import transforms_of
from ..symbolic.functions import function_expression

_AXES = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}


class ExportError(NmsgenError):
    """The model cannot be written in the requested format (the message says what and why)."""


@dataclass(frozen=True)
class MjcfExport:
    """The MJCF ``text`` and the ``warnings`` (one line each: what was left out and why)."""

    text: str
    warnings: tuple[str, ...]


def _number(value: float) -> str:
    return repr(float(value))


def _vector(values) -> str:
    return " ".join(_number(v) for v in values)


class _Values:
    """Parameter values by name, falling back to the spec's number where a value is structural
    (not a parameter of this model)."""

    def __init__(self, spec: Spec, parameters: Mapping[str, float]) -> None:
        self.spec, self.parameters = spec, parameters

    def get(self, name: str, fallback: float) -> float:
        return float(self.parameters.get(name, fallback))

    def length(self, segment: str) -> float:
        return self.get(f"{segment}.length", self.spec.segment(segment).length)

    def position(self, place: Position, segment: str, owner: str, quantity: str) -> tuple[float, float, float]:
        """A segment-fixed position (m) as the derivations read it (see :class:`nmsgen.spec.Position`)."""
        if place.kind == "distal":
            return self.length(segment), 0.0, 0.0
        if place.kind == "axial":
            return self.get(f"{owner}.{quantity}", place.x), 0.0, 0.0
        return (self.get(f"{owner}.{quantity}_x", place.x), self.get(f"{owner}.{quantity}_y", place.y),
                self.get(f"{owner}.{quantity}_z", place.z) if place.kind == "xyz" else 0.0)


def _inertial(spec: Spec, values: _Values, name: str, frame: _ChildFrame) -> str:
    segment = spec.segment(name)
    mass = values.get(f"{name}.mass", segment.mass)
    length = values.length(name)
    com = ((length / 2, 0.0, 0.0) if segment.com is None
           else values.position(segment.com, name, name, "com"))
    if isinstance(segment.inertia, tuple):
        keys = ("xx", "yy", "zz", "xy", "yz", "xz")[:len(segment.inertia)]
        given = dict(zip(keys, (values.get(f"{name}.inertia_{k}", v) for k, v in zip(keys, segment.inertia))))
        tensor = (given["xx"], given["yy"], given["zz"], given.get("xy", 0.0), given.get("xz", 0.0),
                  given.get("yz", 0.0))
    else:
        if segment.inertia is not None:
            izz = values.get(f"{name}.inertia", segment.inertia)
        else:
            width = values.get(f"{name}.width", segment.width)
            izz = mass * (length**2 + width**2) / 12
            if spec.spatial:
                tensor = (mass * width**2 / 6, izz, izz, 0.0, 0.0, 0.0)
        if not spec.spatial:
            tensor = (izz, izz, izz, 0.0, 0.0, 0.0)
        elif segment.inertia is not None:
            raise ExportError(f"segment {name}: a spatial model needs its full inertia, not only Izz")
    ixx, iyy, izz, ixy, ixz, iyz = tensor
    matrix = frame.rotation @ np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) @ frame.rotation.T
    turned = (matrix[0, 0], matrix[1, 1], matrix[2, 2], matrix[0, 1], matrix[0, 2], matrix[1, 2])
    return f'<inertial pos="{_vector(frame.point(com))}" mass="{_number(mass)}" fullinertia="{_vector(turned)}"/>'


@dataclass(frozen=True)
class _ChildFrame:
    """How a segment's own coordinates map into its MJCF body's frame (the joint frame after the
    joint's motion): ``p_body = rotation @ (p - origin)`` (identity without child offsets)."""

    rotation: np.ndarray
    origin: np.ndarray

    def point(self, p) -> tuple[float, float, float]:
        return tuple(self.rotation @ (np.asarray(p, float) - self.origin))


_IDENTITY_FRAME = _ChildFrame(np.eye(3), np.zeros(3))


def _body_fixed_xyz(angles) -> np.ndarray:
    """The rotation matrix of body-fixed X-Y-Z angles (rad): child axes in parent coordinates."""
    matrix = np.eye(3)
    for axis, angle in zip(range(3), angles):
        c, s = math.cos(angle), math.sin(angle)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        turn = np.eye(3)
        turn[i, i], turn[i, j], turn[j, i], turn[j, j] = c, -s, s, c
        matrix = matrix @ turn
    return matrix


def _quaternion(matrix: np.ndarray) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a rotation matrix (Shepperd's method)."""
    m = matrix
    trace = np.trace(m)
    if trace > 0:
        s = 2 * math.sqrt(1 + trace)
        q = (s / 4, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2 * math.sqrt(1 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0] * 4
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i], q[1 + j], q[1 + k] = s / 4, (m[j, i] + m[i, j]) / s, (m[k, i] + m[i, k]) / s
    return tuple(float(v) for v in q)


#: The mass (kg) and principal moments (kg m²) written for a massless segment that has joints:
#: MuJoCo refuses moving bodies below mjMINVAL (1e-15); M then differs by about 1e-14.
MUJOCO_MASSLESS = 1e-14
#: MuJoCo's joint equality is a polynomial of degree at most 4 (``polycoef``).
MAX_COUPLER_DEGREE = 4


def _polynomial(function) -> list[float] | None:
    """The coefficients (constant first) of ``function`` when it is a polynomial, else ``None``."""
    x = sympy.Symbol("x")
    try:
        poly = sympy.Poly(function_expression(function, x), x)
    except sympy.PolynomialError:
        return None
    return [float(c) for c in reversed(poly.all_coeffs())]


def _described(function) -> str:
    """What a function is, in words, for an error message."""
    if isinstance(function, SplineFunction):
        return f"a {function.kind.replace('_', ' ')} spline"
    if isinstance(function, MultiplierFunction):
        return f"a multiple ({function.scale:g}) of {_described(function.function)}"
    if isinstance(function, PolynomialFunction):
        return f"a polynomial of degree {len(function.coefficients) - 1}"
    if isinstance(function, LinearFunction):
        return f"linear (slope {function.slope:g}, intercept {function.intercept:g})"
    return "a constant"


def _value(function, argument: float) -> float:
    return float(function_expression(function, sympy.Float(argument)))


def _limits(coordinate) -> str:
    return (f' limited="true" range="{_vector(coordinate.range)}"' if coordinate.range is not None
            else ' limited="false"')


def _constants(spec: Spec) -> dict[str, float]:
    """The coordinates MJCF writes no joint for, with their values: the locked ones (at their
    initial value) and those coupled to one (the coupler's function of it)."""
    values = {c.name: c.initial_value for c in spec.all_coordinates if c.locked}
    pending = list(spec.couplers)
    while any(c.independent in values for c in pending):
        for coupler in [c for c in pending if c.independent in values]:
            values[coupler.dependent] = _value(coupler.function, values[coupler.independent])
            pending.remove(coupler)
    return values


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """The rotation by ``angle`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


@dataclass(frozen=True)
class _JointMotion:
    """A joint as MJCF: its ``slide`` then ``hinge`` lines, the constant translation (m, in the
    joint frame) and the constant rotation left after the hinges (the child's contents are
    written turned by it: ``p_body = rotation @ p``)."""

    lines: list[str]
    translation: np.ndarray
    rotation: np.ndarray


def _joints(spec: Spec, joint, constants: Mapping[str, float]) -> _JointMotion:
    """The MJCF joints of ``joint``. A transform of a coordinate MJCF has a joint for must be
    ±q + c (a hinge turns, a slide moves, by exactly its joint's value); constants, locked
    coordinates and coordinates coupled to locked ones are folded into fixed offsets and turns.
    Rotations keep their order: a constant turn C before a hinge about n is carried past it as
    the hinge about C n (C R(n, q) = R(C n, q) C)."""
    coordinates = {c.name: c for c in joint.coordinates}
    translation, turn = np.zeros(3), np.eye(3)
    slides, hinges, used = [], [], {}
    for transform in transforms_of(joint):
        axis = np.asarray(transform.axis, float)
        what = f"joint {joint.name}: its {transform.kind} along [{_vector(axis)}]"
        if transform.coordinate is None or transform.coordinate in constants:
            argument = constants.get(transform.coordinate, 0.0)
            amount, slope = _value(transform.function, argument), 0.0
        else:
            coefficients = _polynomial(transform.function)
            if coefficients is None or len(coefficients) > 2 or abs(coefficients[-1]) != 1.0:
                raise ExportError(f"{what} is {_described(transform.function)} of {transform.coordinate}; an MJCF "
                                  f"{'hinge turns' if transform.kind == 'rotation' else 'slide moves'} by exactly "
                                  "its joint's value, so only ±q + constant can be exported")
            if transform.coordinate in used:
                raise ExportError(f"{what} is a second function of {transform.coordinate} (after its "
                                  f"{used[transform.coordinate]}); an MJCF joint drives one hinge or slide, so "
                                  "this joint cannot be exported")
            used[transform.coordinate] = transform.kind
            amount, slope = coefficients[0], coefficients[1]
        if transform.kind == "translation":
            translation = translation + amount * axis
            if slope:
                coordinate = coordinates[transform.coordinate]
                slides.append(f'<joint name={quoteattr(coordinate.name)} type="slide" axis="{_vector(slope * axis)}"'
                              f"{_limits(coordinate)}/>")
            continue
        turn = turn @ _axis_angle(axis, amount)
        if slope:
            coordinate = coordinates[transform.coordinate]
            hinges.append(f'<joint name={quoteattr(coordinate.name)} type="hinge" axis="{_vector(slope * turn @ axis)}"'
                          f"{_limits(coordinate)}/>")
    return _JointMotion(slides + hinges, translation, turn)


def _equalities(spec: Spec, constants: Mapping[str, float]) -> list[str]:
    """Each coupler between two MJCF joints as ``<joint joint1=dependent joint2=independent
    polycoef=...>``: dependent = a0 + a1 x + ... + a4 x⁴ (MuJoCo's reference values are 0: no
    joint has a ``ref``)."""
    lines = []
    for coupler in spec.couplers:
        if coupler.dependent in constants:
            continue
        coefficients = _polynomial(coupler.function)
        if coefficients is None or len(coefficients) > MAX_COUPLER_DEGREE + 1:
            raise ExportError(f"coupler {coupler.name}: {coupler.dependent} is {_described(coupler.function)} of "
                              f"{coupler.independent}; MuJoCo's joint equality is a polynomial of degree at most "
                              f"{MAX_COUPLER_DEGREE}, so it cannot be exported")
        coefficients += [0.0] * (MAX_COUPLER_DEGREE + 1 - len(coefficients))
        lines.append(f'<joint name={quoteattr(coupler.name)} joint1={quoteattr(coupler.dependent)} '
                     f'joint2={quoteattr(coupler.independent)} polycoef="{_vector(coefficients)}" '
                     'solref="0.0001 1" solimp="0.9999 0.9999 0.001"/>')
    return lines


def mjcf_text(spec: Spec, parameters: Mapping[str, float]) -> MjcfExport:
    """The MJCF of ``spec`` with the parameter values ``parameters`` (by name; a number the
    model does not make a parameter is the spec's). See the module's docstring."""
    values = _Values(spec, parameters)
    warnings: list[str] = []
    children: dict[str, list] = {}
    for joint in spec.joints:
        children.setdefault(joint.parent, []).append(joint)
    sites: dict[str, list[str]] = {}
    for point in spec.points:
        position = values.position(point.position, point.segment, point.name, "position")
        sites.setdefault(point.segment, []).append(("site", position, f'<site name={quoteattr(point.name)} pos="{{pos}}"/>'))
    masses: dict[str, list[str]] = {}
    body_names = {s.name for s in spec.segments}
    for particle in spec.point_masses:
        if spec.segment(particle.segment).fixed:
            continue
        if particle.name in body_names:
            raise ExportError(f"point mass {particle.name}: a segment has the same name (MJCF bodies need distinct names)")
        position = values.position(particle.position, particle.segment, particle.name, "position")
        mass = values.get(f"{particle.name}.mass", particle.mass)
        masses.setdefault(particle.segment, []).append(
            ("mass", position, f'<body name={quoteattr(particle.name)} pos="{{pos}}">'
                               f'<inertial pos="0 0 0" mass="{_number(mass)}" diaginertia="0 0 0"/></body>'))
    tendons, actuators, site_names = [], [], {p.name for p in spec.points}
    for muscle in spec.muscles:
        force = values.get(f"{muscle.name}.max_isometric_force", muscle.max_isometric_force)
        if muscle.geometry == "path" and (muscle.wraps or not all(isinstance(v, ViaPoint) for v in muscle.path)):
            warnings.append(f"muscle {muscle.name}: a path with conditional or moving points or a wrap cylinder has "
                            "no MJCF tendon through fixed sites; left out")
            continue
        if muscle.geometry == "path":
            names = []
            for k, via in enumerate(muscle.path):
                name = f"{muscle.name}_via_{k}"
                if name in site_names:
                    raise ExportError(f"muscle {muscle.name}: site name {name} is taken by a named point")
                site_names.add(name)
                position = (values.get(f"{muscle.name}.point_{k}_x", via.x), values.get(f"{muscle.name}.point_{k}_y", via.y),
                            values.get(f"{muscle.name}.point_{k}_z", via.z))
                sites.setdefault(via.segment, []).append(("site", position, f'<site name={quoteattr(name)} pos="{{pos}}"/>'))
                names.append(name)
            body = "".join(f"<site site={quoteattr(n)}/>" for n in names)
            tendons.append(f"<spatial name={quoteattr(muscle.name)}>{body}</spatial>")
        elif muscle.geometry == "constant":
            body = "".join(f'<joint joint={quoteattr(c)} coef="{_number(-values.get(f"{muscle.name}.moment_arm_{c}", r))}"/>'
                           for c, r in muscle.moment_arms)
            tendons.append(f"<fixed name={quoteattr(muscle.name)}>{body}</fixed>")
        else:
            warnings.append(f"muscle {muscle.name} ({muscle.geometry} geometry) has no MJCF tendon; left out")
            continue
        actuators.append(f'<general name={quoteattr(muscle.name)} tendon={quoteattr(muscle.name)} ctrllimited="true" '
                         f'ctrlrange="0 1" gainprm="{_number(-force)}"/>')

    constants = _constants(spec)
    equalities = _equalities(spec, constants)

    def body(name: str, joint, depth: int, parent: _ChildFrame) -> list[str]:
        segment = spec.segment(name)
        indent = "  " * depth
        frame = _IDENTITY_FRAME
        if joint is None:
            placement = (f'pos="{_vector((*segment.origin, 0.0))}" '
                         f'euler="0 0 {_number(segment.angle)}"')
            lines = [f"{indent}<body name={quoteattr(name)} {placement}>"]
            joint_lines = []
        else:
            turn = parent.rotation @ _body_fixed_xyz(getattr(joint, "orientation", (0.0, 0.0, 0.0)))
            motion = _joints(spec, joint, constants)
            joint_lines = motion.lines
            location = values.position(joint.location, joint.parent, joint.name, "location")
            position = np.asarray(parent.point(location)) + turn @ motion.translation
            lines = [f'{indent}<body name={quoteattr(name)} pos="{_vector(position)}" quat="{_vector(_quaternion(turn))}">']
            child_location = getattr(joint, "child_location", None)
            child_turn = _body_fixed_xyz(getattr(joint, "child_orientation", (0.0, 0.0, 0.0))).T
            origin = (np.zeros(3) if child_location is None
                      else np.asarray(values.position(child_location, joint.child, joint.name, "child_location")))
            frame = _ChildFrame(motion.rotation @ child_turn, origin)
        inner = indent + "  "
        lines += [inner + line for line in joint_lines]
        if joint is not None and segment.massless:
            least = _number(MUJOCO_MASSLESS if joint_lines else 0.0)
            lines.append(f'{inner}<inertial pos="0 0 0" mass="{least}" diaginertia="{least} {least} {least}"/>')
        elif joint is not None:
            lines.append(inner + _inertial(spec, values, name, frame))
        length = values.length(name)
        lines.append(f'{inner}<geom type="capsule" fromto="{_vector(frame.point((0, 0, 0)) + frame.point((length, 0, 0)))}" '
                     f'size="{_number(0.02 * length)}"/>')
        for _, place, text in sites.get(name, []) + masses.get(name, []):
            lines.append(inner + text.format(pos=_vector(frame.point(place))))
        for child in children.get(name, []):
            lines += body(child.child, child, depth + 1, frame)
        lines.append(f"{indent}</body>")
        return lines

    gravity = values.get("gravity", spec.gravity)
    lines = [f"<mujoco model={quoteattr(spec.name)}>",
             '  <compiler angle="radian" inertiafromgeom="false" autolimits="false"/>',
             f'  <option gravity="0 {_number(-gravity)} 0"><flag contact="disable"/></option>',
             '  <default><geom contype="0" conaffinity="0" rgba="0.7 0.7 0.7 1"/></default>',
             "  <worldbody>", *body(spec.base.name, None, 2, _IDENTITY_FRAME), "  </worldbody>"]
    if equalities:
        lines += ["  <equality>", *("    " + e for e in equalities), "  </equality>"]
    if tendons:
        lines += ["  <tendon>", *("    " + t for t in tendons), "  </tendon>"]
    if actuators:
        lines += ["  <actuator>", *("    " + a for a in actuators), "  </actuator>"]
    lines.append("</mujoco>")
    if not all(math.isfinite(float(v)) for v in parameters.values()):
        raise ExportError("a parameter value is not finite")
    return MjcfExport("\n".join(lines) + "\n", tuple(warnings))
