"""Stage 2 for spatial models: Kane's method with SymPy's ``KanesMethod`` (sympy.physics.mechanics).

Segments have a full inertia tensor and move in 3-D; a joint rotates its child by a body-fixed
sequence of 1–3 rotations about the x, y or z axes of the frame its previous rotations reached
(hinge, universal, spherical), each rotation one coordinate q with speed u = q̇. Gravity is
along −y, as in planar models (:mod:`nmsgen.conventions`), so a planar model is the special case
of z-axis hinges. Generalized forces conjugate to the coordinates (joint torques, limit torques,
muscles' r F) are added to Kane's forcing directly; gravity and point forces (inputs
``<force>.x, .y, .z``, N, world frame) enter as loads. The result is the same
:class:`~nmsgen.symbolic.model.SymbolicModel` as for planar models, with the readable M and f
from ``KanesMethod`` (derived when first read) and the evaluation programs code generation emits
from :mod:`nmsgen.symbolic.articulated`: M and f by the spatial CRBA and RNEA, u̇ by the
articulated-body algorithm. Trees with transform joints (sliders, custom joints, frame offsets,
locked or coupled coordinates) take the same programs over their transform joints
(:class:`nmsgen.symbolic.articulated.TransformJoint`); a coupler whose coordinate drives two
joints leaves them without the articulated-body program (u̇ by ``M⁻¹ f``).
"""
from __future__ import annotations

import functools
from types import MappingProxyType
from typing import Mapping

import sympy
from sympy.physics import mechanics as me

from ..conventions import FORCE_COMPONENTS
from ..errors import ModelError
from ..parameters import ModelSymbol, ParameterTable, subscripted
from ..spec import Joint, Position, Spec, Transform
from .angles import exact_angle
from .articulated import spatial_program, spatial_recursive_programs, spatial_transform_programs
from .coordinates import coordinate_values, exact, transform_amount, transforms_of
from .forces import joint_torque_inputs, muscles_and_generalized_forces
from .model import Deferred, GeneralizedForces, PointKinematics, SymbolicModel

SPATIAL_FORCE_COMPONENTS = FORCE_COMPONENTS + ("z",)


class SpatialDerivation:
    """The derivation of one spatial spec; also the context its muscles are built in."""

    def __init__(self, spec: Spec) -> None:
        self.spec = spec
        self.table = ParameterTable()
        coordinates = spec.coordinates
        self.q = tuple(ModelSymbol(f"q_{c.name}", subscripted("q", c.name)) for c in coordinates)
        self.u = tuple(ModelSymbol(f"u_{c.name}", subscripted("u", c.name)) for c in coordinates)
        self._q = [me.dynamicsymbols(f"q{k}") for k in range(len(coordinates))]
        self._index = {c.name: k for k, c in enumerate(coordinates)}
        self._u = [me.dynamicsymbols(f"u{k}") for k in range(len(coordinates))]
        self.world = me.ReferenceFrame("N")
        self.origin = me.Point("O")
        self.origin.set_vel(self.world, 0)
        base = spec.base
        base_frame = self.world.orientnew("B", "Axis", [exact_angle(base.angle), self.world.z])
        base_origin = self.origin.locatenew("Bo", base.origin[0] * self.world.x + base.origin[1] * self.world.y)
        base_origin.set_vel(self.world, 0)
        self.frames = {base.name: base_frame}
        self.origins = {base.name: base_origin}
        self.values = coordinate_values(spec, self._q)
        #: Every joint a sequence of rotations about its own axes, nothing locked or coupled: the
        #: tree the recursive programs of :mod:`nmsgen.symbolic.articulated` take.
        self.rotation_tree = not spec.couplers and all(
            not j.transforms and _plain_rotations(j, self._index) for j in spec.joints)
        for joint in spec.joints:
            if joint.transforms or not _plain_rotations(joint, self._index):
                self._place_transform_joint(joint)
                continue
            parent = self.frames[joint.parent]
            location = self.vector(joint.location, joint.parent, joint.name, "location", parent)
            point = self.origins[joint.parent].locatenew(f"J_{joint.name}", location)
            point.v2pt_theory(self.origins[joint.parent], self.world, parent)
            frame = parent
            for k, coordinate in enumerate(joint.coordinates):
                axis = getattr(frame, coordinate.axis)
                index = self._index[coordinate.name]
                child = frame.orientnew(f"F_{joint.name}_{k}", "Axis", [self._q[index], axis])
                child.set_ang_vel(frame, self._u[index] * axis)
                frame = child
            self.frames[joint.child] = frame
            self.origins[joint.child] = point
        self._to_model = {**dict(zip(self._q, self.q)), **dict(zip(self._u, self.u)),
                          **{q.diff(): u for q, u in zip(self._q, self.u)}}

    def _place_transform_joint(self, joint: Joint) -> None:
        """The child's frame and origin of a joint with frame offsets, locked or coupled coordinates
        or a spatial transform: the joint frame in the parent (``location``, ``orientation``),
        translated by Σ f_k(q) a_k (axes in that frame), rotated by the body-fixed sequence of
        its rotations, is the joint frame in the child (``child_location``, ``child_orientation``)."""
        world, parent = self.world, self.frames[joint.parent]
        name = joint.name
        frame = _oriented(parent, f"P_{name}", joint.orientation)
        location = self.vector(joint.location, joint.parent, name, "location", parent)
        point = self.origins[joint.parent].locatenew(f"J_{name}", location)
        point.v2pt_theory(self.origins[joint.parent], world, parent)
        # Rates are written as Σ ∂a/∂q_j u_j, so that they stay linear in the speeds (a spline's
        # derivative is a Piecewise of q only) as KanesMethod needs.
        translation, rate = sympy.S.Zero * frame.x, sympy.S.Zero * frame.x
        for transform in transforms_of(joint):
            if transform.kind == "translation":
                amount = self._amount(transform)
                translation += amount * _along(transform.axis, frame)
                rate += self._rate(amount) * _along(transform.axis, frame)
        moved = point.locatenew(f"T_{name}", translation)
        moved.set_vel(world, point.vel(world) + rate + frame.ang_vel_in(world).cross(translation))
        for k, transform in enumerate(t for t in transforms_of(joint) if t.kind == "rotation"):
            amount, axis = self._amount(transform), _along(transform.axis, frame)
            rotated = frame.orientnew(f"F_{name}_{k}", "Axis", [amount, axis])
            rotated.set_ang_vel(frame, self._rate(amount) * axis)
            frame = rotated
        rx, ry, rz = joint.child_orientation
        body = (frame if joint.child_orientation == (0.0, 0.0, 0.0)
                else frame.orientnew(f"B_{name}", "Body", [-exact_angle(rz), -exact_angle(ry), -exact_angle(rx)],
                                     "ZYX"))
        origin = moved
        if joint.child_location is not None:
            offset = self.vector(joint.child_location, joint.child, name, "child_location", body)
            origin = moved.locatenew(f"O_{joint.child}", -offset)
            origin.v2pt_theory(moved, world, body)
        self.frames[joint.child] = body
        self.origins[joint.child] = origin

    def _amount(self, transform: Transform) -> sympy.Expr:
        """The angle (rad) or distance (m) of one transform axis, in SymPy's dynamicsymbols."""
        return transform_amount(transform, self.values)

    def _rate(self, amount: sympy.Expr) -> sympy.Expr:
        """d(amount)/dt = Σ ∂amount/∂q_j u_j (in SymPy's dynamicsymbols)."""
        return sympy.Add(*(amount.diff(q) * u for q, u in zip(self._q, self._u) if amount.has(q)))

    # -- the context muscles are built in (nmsgen.muscle.assembly.Context) -----------------------

    @property
    def coordinates(self):
        return self.q

    @property
    def speeds(self):
        return self.u

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.spec.coordinates)

    def parameter(self, owner: str, quantity: str, letter: str, default: float) -> sympy.Symbol:
        return self.table.symbol(f"{owner}.{quantity}", letter, owner, default)

    def symbol(self, name: str, letter: str, owner: str, extra: str = "") -> sympy.Symbol:
        return ModelSymbol(name, subscripted(letter, owner, extra))

    def joint_index(self, coordinate: str) -> int:
        return list(self.joint_names).index(coordinate)

    def initial_angle(self, coordinate: str) -> float:
        return self.spec.coordinates[self.joint_index(coordinate)].initial_angle

    def model_expression(self, expression) -> sympy.Expr:
        """The expression in the model's own (real) symbols instead of SymPy's dynamicsymbols."""
        return sympy.sympify(expression).xreplace(self._to_model)

    def via_point_position(self, segment: str, x, y, z) -> sympy.Matrix:
        frame = self.frames[segment]
        point = self.origins[segment].locatenew("via", x * frame.x + y * frame.y + z * frame.z)
        return sympy.Matrix(point.pos_from(self.origin).to_matrix(self.world)).applyfunc(self.model_expression)

    def at_initial_state(self, expression: sympy.Expr) -> float:
        values = {p.symbol: p.default for p in self.table.parameters()}
        values.update({q: c.initial_angle for q, c in zip(self.q, self.spec.coordinates)})
        return float(expression.xreplace(values))

    # -- geometry and inertia -------------------------------------------------------------------

    def length(self, segment: str) -> sympy.Symbol:
        return self.parameter(segment, "length", "l", self.spec.segment(segment).length)

    def vector(self, place: Position, segment: str, owner: str, quantity: str, frame: me.ReferenceFrame):
        """A segment-fixed vector (m); its numbers become parameters (zeros stay structural)."""
        if place.kind == "distal":
            return self.length(segment) * frame.x
        if place.kind == "axial":
            return self.parameter(owner, quantity, "d", place.x) * frame.x
        result = self.parameter(owner, f"{quantity}_x", "x", place.x) * frame.x
        result += self.parameter(owner, f"{quantity}_y", "y", place.y) * frame.y
        if place.kind == "xyz":
            result += self.parameter(owner, f"{quantity}_z", "z", place.z) * frame.z
        return result

    def inertia(self, segment, frame, mass):
        name = segment.name
        if isinstance(segment.inertia, tuple):
            keys = ("xx", "yy", "zz", "xy", "yz", "xz")[:len(segment.inertia)]
            values = [self.parameter(name, f"inertia_{k}", f"I_{{{k}}}", v) for k, v in zip(keys, segment.inertia)]
            return me.inertia(frame, *values)
        if segment.inertia is not None:
            raise ModelError(f"{self.spec.file}: segments ({name}).inertia: a spatial model needs [Ixx, Iyy, Izz] "
                             "(or the six components), not only Izz")
        # A box of length L and square section w x w, the long axis along x.
        length, width = self.length(name), self.parameter(name, "width", "w", segment.width)
        transverse = mass * (length**2 + width**2) / 12
        return me.inertia(frame, mass * width**2 / 6, transverse, transverse)

    def model(self) -> SymbolicModel:
        spec, world = self.spec, self.world
        gravity = self.table.symbol("gravity", "g", "", spec.gravity)
        bodies, loads = [], []
        potential = sympy.S.Zero
        for joint in spec.joints:
            segment = spec.segment(joint.child)
            if segment.massless:
                continue  # no body: its joint carries the massive segments below it
            frame, origin = self.frames[segment.name], self.origins[segment.name]
            mass = self.parameter(segment.name, "mass", "m", segment.mass)
            offset = (self.length(segment.name) / 2 * frame.x if segment.com is None
                      else self.vector(segment.com, segment.name, segment.name, "com", frame))
            centre = origin.locatenew(f"C_{segment.name}", offset)
            centre.v2pt_theory(origin, world, frame)
            body = me.RigidBody(segment.name, centre, frame, mass, (self.inertia(segment, frame, mass), centre))
            bodies.append(body)
            loads.append((centre, -mass * gravity * world.y))
            potential += mass * gravity * centre.pos_from(self.origin).dot(world.y)
        for particle in spec.point_masses:
            if spec.segment(particle.segment).fixed:
                continue
            frame, origin = self.frames[particle.segment], self.origins[particle.segment]
            mass = self.parameter(particle.name, "mass", "m", particle.mass)
            point = origin.locatenew(f"P_{particle.name}", self.vector(particle.position, particle.segment,
                                                                       particle.name, "position", frame))
            point.v2pt_theory(origin, world, frame)
            bodies.append(me.Particle(particle.name, point, mass))
            loads.append((point, -mass * gravity * world.y))
            potential += mass * gravity * point.pos_from(self.origin).dot(world.y)
        named = {}
        for p in spec.points:
            frame, origin = self.frames[p.segment], self.origins[p.segment]
            point = origin.locatenew(f"N_{p.name}", self.vector(p.position, p.segment, p.name, "position", frame))
            point.v2pt_theory(origin, world, frame)
            named[p.name] = point
        force_inputs = []
        for force in spec.forces:
            components = [ModelSymbol(f"{force.name}.{c}", subscripted("F", force.name, c))
                          for c in SPATIAL_FORCE_COMPONENTS]
            force_inputs += components
            loads.append((named[force.point], components[0] * world.x + components[1] * world.y
                          + components[2] * world.z))
        torques = joint_torque_inputs(spec)
        muscles, muscle_forces, generalized, by_muscle, limits = muscles_and_generalized_forces(self, spec, torques)
        # The point forces enter as Jᵀ F of their points (positions below).
        points = {}
        for name, point in named.items():
            position = sympy.Matrix(point.pos_from(self.origin).to_matrix(world)).applyfunc(self.model_expression)
            velocity = sympy.Matrix(point.vel(world).to_matrix(world)).applyfunc(self.model_expression)
            points[name] = PointKinematics(name, sympy.ImmutableMatrix(position), sympy.ImmutableMatrix(velocity),
                                           sympy.ImmutableMatrix(position.jacobian(self.q)))
        kinetic = self.model_expression(sum((b.kinetic_energy(world) for b in bodies), sympy.S.Zero))
        input_forces = sympy.Matrix(len(torques), 1, torques)
        for force, start in zip(spec.forces, range(0, len(force_inputs), 3)):
            input_forces += points[force.point].jacobian.T * sympy.Matrix(force_inputs[start:start + 3])

        @functools.cache
        def kane() -> tuple[sympy.ImmutableMatrix, sympy.ImmutableMatrix]:
            """M and f by SymPy's KanesMethod, f without the generalized forces of forces.py."""
            method = me.KanesMethod(world, q_ind=self._q, u_ind=self._u,
                                    kd_eqs=[q.diff() - u for q, u in zip(self._q, self._u)])
            method.kanes_equations(bodies, loads)
            return (sympy.ImmutableMatrix(method.mass_matrix.applyfunc(self.model_expression)),
                    sympy.ImmutableMatrix(method.forcing.applyfunc(self.model_expression)))

        if self.rotation_tree:
            # Code generation uses the recursive programs; KanesMethod (slow for big trees) gives the
            # readable M and f, derived when first read.
            evaluation, gravity_program, velocity_program = spatial_recursive_programs(
                self, gravity, tuple(generalized), tuple(force_inputs))
            mass_matrix = Deferred(lambda: kane()[0])
            forcing = Deferred(lambda: sympy.ImmutableMatrix(kane()[1] + sympy.Matrix(generalized)))
            by_source = {"gravity": gravity_program.forcing, "velocity_products": velocity_program.forcing,
                         "assignments": gravity_program.assignments + velocity_program.assignments}
            articulated = spatial_program(self, gravity, tuple(generalized), tuple(force_inputs))
        else:
            # Transform joints (sliders, custom joints, frame offsets, locked or coupled coordinates):
            # the same programs over the tree of transform joints; the ABA unless a coupler makes
            # one coordinate drive two joints (then M⁻¹ f of the recursive M and f).
            programs = spatial_transform_programs(self, gravity, tuple(generalized), tuple(force_inputs))
            evaluation, articulated = programs.evaluation, programs.articulated
            mass_matrix = Deferred(lambda: kane()[0])
            forcing = Deferred(lambda: sympy.ImmutableMatrix(kane()[1] + sympy.Matrix(generalized)))
            by_source = {"gravity": programs.gravity.forcing, "velocity_products": programs.velocity_products.forcing,
                         "assignments": programs.gravity.assignments + programs.velocity_products.assignments}
        forces_by_source = GeneralizedForces(muscles=by_muscle, joint_limits=limits,
                                             inputs=sympy.ImmutableMatrix(input_forces), **by_source)
        return SymbolicModel(
            spec=spec, coordinates=self.q, speeds=self.u,
            inputs=torques + tuple(force_inputs) + tuple(s for m in muscles.values() for s in m.inputs),
            parameters=self.table.parameters(), mass_matrix=mass_matrix, forcing=forcing,
            points=MappingProxyType(points), bodies=(),
            evaluation=evaluation,
            kinetic_energy=kinetic, potential_energy=self.model_expression(potential),
            muscles=MappingProxyType(muscles), muscle_forces=MappingProxyType(muscle_forces),
            muscle_states=tuple(s for m in muscles.values() for s in m.states),
            muscle_state_rates=sympy.ImmutableMatrix([r for m in muscles.values() for r in m.rates]),
            muscle_state_initial=tuple(v for m in muscles.values() for v in m.initial),
            forces_by_source=forces_by_source,
            articulated=articulated,
        )


def _plain_rotations(joint: Joint, free: Mapping[str, int]) -> bool:
    """A rotational joint (revolute, universal, spherical) with no frame offsets whose every
    coordinate is a degree of freedom (in ``free``: none locked, none coupled to another)."""
    return (all(c.name in free and not c.locked for c in joint.coordinates) and joint.orientation == (0.0, 0.0, 0.0)
            and joint.child_location is None and joint.child_orientation == (0.0, 0.0, 0.0))


def _along(axis: tuple[float, float, float], frame: me.ReferenceFrame) -> me.Vector:
    """The unit vector of components ``axis`` in ``frame`` (whole numbers stay exact)."""
    return exact(axis[0]) * frame.x + exact(axis[1]) * frame.y + exact(axis[2]) * frame.z


def _oriented(frame: me.ReferenceFrame, name: str, angles: tuple[float, float, float]) -> me.ReferenceFrame:
    """``frame`` rotated by body-fixed X-Y-Z ``angles`` (rad): OpenSim's frame orientation."""
    if angles == (0.0, 0.0, 0.0):
        return frame
    return frame.orientnew(name, "Body", [exact_angle(a) for a in angles], "XYZ")


def derive_spatial(spec: Spec) -> SymbolicModel:
    """Derive a spatial model (see the module docstring); :func:`nmsgen.symbolic.derive` also
    checks it at its initial state."""
    return SpatialDerivation(spec).model()
