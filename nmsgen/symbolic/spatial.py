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
articulated-body algorithm; the named points and the energies by the recursive program of
:mod:`nmsgen.symbolic.point_program` (their readable forms from ``sympy.physics.vector``, also
derived when first read). Trees with transform joints (sliders, custom joints, frame offsets,
locked or coupled coordinates) take the same M, f and u̇ programs over their transform joints
(:class:`nmsgen.symbolic.articulated.TransformJoint`; a coupler whose coordinate drives two
joints leaves them without the articulated-body program: u̇ by ``M⁻¹ f``); their points and
energies come from SymPy's vectors.
"""
from __future__ import annotations

import functools
from types import MappingProxyType
from typing import Callable, Mapping

import sympy
from sympy.physics import mechanics as me

from ..conventions import FORCE_COMPONENTS
from ..errors import ModelError
from ..parameters import ModelSymbol, ParameterTable, subscripted
from ..spec import Joint, Position, Spec, Transform
from .angles import exact_angle
from .articulated import (
    RigidBody,
    spatial_program,
    spatial_recursive_programs,
    spatial_transform_programs,
    spatial_tree,
)
from .coordinates import coordinate_values, exact, transform_amount, transforms_of
from .forces import joint_torque_inputs, muscles_and_generalized_forces
from .model import Deferred, GeneralizedForces, PointKinematics, SymbolicModel, needed_assignments
from .point_program import spatial_point_program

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
        #: The points' velocities, set (in this order) only when the readable forms need them.
        self._velocity_steps: list[Callable[[], object]] = []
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
            self._velocity_steps.append(functools.partial(point.v2pt_theory, self.origins[joint.parent], self.world,
                                                          parent))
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
        self._velocity_steps.append(functools.partial(point.v2pt_theory, self.origins[joint.parent], world, parent))
        # Rates are written as Σ ∂a/∂q_j u_j, so that they stay linear in the speeds (a spline's
        # derivative is a Piecewise of q only) as KanesMethod needs.
        translation, rate = sympy.S.Zero * frame.x, sympy.S.Zero * frame.x
        for transform in transforms_of(joint):
            if transform.kind == "translation":
                amount = self._amount(transform)
                translation += amount * _along(transform.axis, frame)
                rate += self._rate(amount) * _along(transform.axis, frame)
        moved = point.locatenew(f"T_{name}", translation)
        joint_frame = frame
        self._velocity_steps.append(lambda: moved.set_vel(
            world, point.vel(world) + rate + joint_frame.ang_vel_in(world).cross(translation)))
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
            self._velocity_steps.append(functools.partial(origin.v2pt_theory, moved, world, body))
        self.frames[joint.child] = body
        self.origins[joint.child] = origin

    def set_velocities(self) -> None:
        """Set the velocities of the joints' points in SymPy's mechanics (once, from the base out)."""
        while self._velocity_steps:
            self._velocity_steps.pop(0)()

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

    def components(self, place: Position, segment: str, owner: str, quantity: str) -> tuple[sympy.Expr, ...]:
        """A segment-fixed vector's components (m) in its segment's frame; its numbers become
        parameters (zeros stay structural)."""
        zero = sympy.S.Zero
        if place.kind == "distal":
            return self.length(segment), zero, zero
        if place.kind == "axial":
            return self.parameter(owner, quantity, "d", place.x), zero, zero
        x = self.parameter(owner, f"{quantity}_x", "x", place.x)
        y = self.parameter(owner, f"{quantity}_y", "y", place.y)
        return x, y, self.parameter(owner, f"{quantity}_z", "z", place.z) if place.kind == "xyz" else zero

    def vector(self, place: Position, segment: str, owner: str, quantity: str, frame: me.ReferenceFrame):
        """The same vector (:meth:`components`) in SymPy's mechanics, along ``frame``'s axes."""
        return _along(self.components(place, segment, owner, quantity), frame)

    def inertia_matrix(self, segment, mass: sympy.Expr) -> tuple[tuple[sympy.Expr, ...], ...]:
        """A segment's central inertia (kg m²), 3 × 3 in its frame's axes; its numbers parameters."""
        name = segment.name
        zero = sympy.S.Zero
        if isinstance(segment.inertia, tuple):
            keys = ("xx", "yy", "zz", "xy", "yz", "xz")[:len(segment.inertia)]
            values = [self.parameter(name, f"inertia_{k}", f"I_{{{k}}}", v) for k, v in zip(keys, segment.inertia)]
            xx, yy, zz, xy, yz, xz = values + [zero] * (6 - len(values))
            return (xx, xy, xz), (xy, yy, yz), (xz, yz, zz)
        if segment.inertia is not None:
            raise ModelError(f"{self.spec.file}: segments ({name}).inertia: a spatial model needs [Ixx, Iyy, Izz] "
                             "(or the six components), not only Izz")
        # A box of length L and square section w x w, the long axis along x.
        length, width = self.length(name), self.parameter(name, "width", "w", segment.width)
        transverse = mass * (length**2 + width**2) / 12
        return (mass * width**2 / 6, zero, zero), (zero, transverse, zero), (zero, zero, transverse)

    def inertia(self, segment, frame, mass):
        """The same inertia (:meth:`inertia_matrix`) as a SymPy mechanics dyadic in ``frame``."""
        (xx, xy, xz), (_, yy, yz), (_, _, zz) = self.inertia_matrix(segment, mass)
        return me.inertia(frame, xx, yy, zz, xy, yz, xz)

    def bodies(self) -> tuple[tuple[str, RigidBody], ...]:
        """The moving segments and point masses by name, in their frames' coordinates."""
        spec = self.spec
        result = []
        for joint in spec.joints:
            segment = spec.segment(joint.child)
            if segment.massless:
                continue  # no body: its joint carries the massive segments below it
            name = segment.name
            mass = self.parameter(name, "mass", "m", segment.mass)
            com = ((self.length(name) / 2, sympy.S.Zero, sympy.S.Zero) if segment.com is None
                   else self.components(segment.com, name, name, "com"))
            result.append((name, RigidBody(name, mass, com, self.inertia_matrix(segment, mass))))
        for particle in spec.point_masses:
            if spec.segment(particle.segment).fixed:
                continue
            mass = self.parameter(particle.name, "mass", "m", particle.mass)
            position = self.components(particle.position, particle.segment, particle.name, "position")
            result.append((particle.name, RigidBody(particle.segment, mass, position, ((sympy.S.Zero,) * 3,) * 3)))
        return tuple(result)

    def mechanics(self, bodies, named: Mapping[str, tuple[str, tuple]], forces, gravity: sympy.Expr):
        """SymPy mechanics' bodies (``bodies`` of :meth:`bodies`), loads, named points (``named``:
        name → (segment, components)) and potential energy, for the readable forms."""
        world = self.world
        self.set_velocities()
        particles = {p.name for p in self.spec.point_masses}
        mechanics_bodies, loads, potential = [], [], sympy.S.Zero
        for name, body in bodies:
            frame, origin = self.frames[body.frame], self.origins[body.frame]
            centre = origin.locatenew(f"C_{name}", _along(body.com, frame))
            centre.v2pt_theory(origin, world, frame)
            if name in particles:
                mechanics_bodies.append(me.Particle(name, centre, body.mass))
            else:
                (xx, xy, xz), (_, yy, yz), (_, _, zz) = body.inertia
                mechanics_bodies.append(me.RigidBody(name, centre, frame, body.mass,
                                                     (me.inertia(frame, xx, yy, zz, xy, yz, xz), centre)))
            loads.append((centre, -body.mass * gravity * world.y))
            potential += body.mass * gravity * centre.pos_from(self.origin).dot(world.y)
        points = {}
        for name, (segment, components) in named.items():
            frame, origin = self.frames[segment], self.origins[segment]
            point = origin.locatenew(f"N_{name}", _along(components, frame))
            point.v2pt_theory(origin, world, frame)
            points[name] = point
        for point, components in forces:
            loads.append((points[point], components[0] * world.x + components[1] * world.y + components[2] * world.z))
        return tuple(mechanics_bodies), tuple(loads), points, potential

    def model(self) -> SymbolicModel:
        spec, world = self.spec, self.world
        gravity = self.table.symbol("gravity", "g", "", spec.gravity)
        bodies = self.bodies()
        named = {p.name: (p.segment, self.components(p.position, p.segment, p.name, "position")) for p in spec.points}
        force_inputs = []
        for force in spec.forces:
            force_inputs += [ModelSymbol(f"{force.name}.{c}", subscripted("F", force.name, c))
                             for c in SPATIAL_FORCE_COMPONENTS]
        loaded = tuple((force.point, tuple(force_inputs[3 * k:3 * k + 3])) for k, force in enumerate(spec.forces))
        torques = joint_torque_inputs(spec)
        muscles, muscle_forces, generalized, by_muscle, limits = muscles_and_generalized_forces(self, spec, torques)

        @functools.cache
        def mechanics():
            return self.mechanics(bodies, named, loaded, gravity)

        def readable_points() -> Mapping[str, PointKinematics]:
            """Each named point's position, velocity and Jacobian from SymPy's vectors."""
            points = {}
            for name, point in mechanics()[2].items():
                position = sympy.Matrix(point.pos_from(self.origin).to_matrix(world)).applyfunc(self.model_expression)
                velocity = sympy.Matrix(point.vel(world).to_matrix(world)).applyfunc(self.model_expression)
                points[name] = PointKinematics(name, sympy.ImmutableMatrix(position),
                                               sympy.ImmutableMatrix(velocity),
                                               sympy.ImmutableMatrix(position.jacobian(self.q)))
            return MappingProxyType(points)

        def kinetic() -> sympy.Expr:
            return self.model_expression(sum((b.kinetic_energy(world) for b in mechanics()[0]), sympy.S.Zero))

        def potential() -> sympy.Expr:
            return self.model_expression(mechanics()[3])

        @functools.cache
        def kane() -> tuple[sympy.ImmutableMatrix, sympy.ImmutableMatrix]:
            """M and f by SymPy's KanesMethod, f without the generalized forces of forces.py."""
            method = me.KanesMethod(world, q_ind=self._q, u_ind=self._u,
                                    kd_eqs=[q.diff() - u for q, u in zip(self._q, self._u)])
            method.kanes_equations(list(mechanics()[0]), list(mechanics()[1]))
            return (sympy.ImmutableMatrix(method.mass_matrix.applyfunc(self.model_expression)),
                    sympy.ImmutableMatrix(method.forcing.applyfunc(self.model_expression)))

        input_forces = sympy.Matrix(len(torques), 1, torques)
        point_program = None
        if self.rotation_tree:
            # Code generation uses the recursive programs; KanesMethod (slow for big trees) and SymPy's
            # vectors give the readable M, f, points and energies, derived when first read.
            joints, _, _, base, rotation = spatial_tree(self, tuple(force_inputs))
            origin = (exact(spec.base.origin[0]), exact(spec.base.origin[1]), sympy.S.Zero)
            point_program = spatial_point_program(joints, tuple(b for _, b in bodies), named, base, rotation,
                                                  origin, gravity, self.q, self.u)
            for point, components in loaded:
                input_forces += point_program.points[point].jacobian.T * sympy.Matrix(components)
            evaluation, gravity_program, velocity_program = spatial_recursive_programs(
                self, gravity, tuple(generalized), tuple(force_inputs))
            mass_matrix = Deferred(lambda: kane()[0])
            forcing = Deferred(lambda: sympy.ImmutableMatrix(kane()[1] + sympy.Matrix(generalized)))
            # Of the programs of G and C (the recursive programs at zero speeds, without gravity) only
            # what their forcing uses (not their mass matrices).
            by_source = {"gravity": gravity_program.forcing, "velocity_products": velocity_program.forcing,
                         "assignments": needed_assignments(gravity_program.assignments, gravity_program.forcing)
                         + needed_assignments(velocity_program.assignments, velocity_program.forcing)
                         + needed_assignments(point_program.assignments, input_forces)}
            articulated = spatial_program(self, gravity, tuple(generalized), tuple(force_inputs))
            points, kinetic_energy, potential_energy = Deferred(readable_points), Deferred(kinetic), Deferred(potential)
        else:
            # Transform joints (sliders, custom joints, frame offsets, locked or coupled coordinates):
            # the same programs over the tree of transform joints; the ABA unless a coupler makes
            # one coordinate drive two joints (then M⁻¹ f of the recursive M and f). The points and
            # energies from SymPy's vectors (the point program covers rotation trees only).
            points, kinetic_energy, potential_energy = readable_points(), kinetic(), potential()
            for point, components in loaded:
                input_forces += points[point].jacobian.T * sympy.Matrix(components)
            programs = spatial_transform_programs(self, gravity, tuple(generalized), tuple(force_inputs))
            evaluation, articulated = programs.evaluation, programs.articulated
            mass_matrix = Deferred(lambda: kane()[0])
            forcing = Deferred(lambda: sympy.ImmutableMatrix(kane()[1] + sympy.Matrix(generalized)))
            by_source = {"gravity": programs.gravity.forcing, "velocity_products": programs.velocity_products.forcing,
                         "assignments": needed_assignments(programs.gravity.assignments, programs.gravity.forcing)
                         + needed_assignments(programs.velocity_products.assignments,
                                              programs.velocity_products.forcing)}
        forces_by_source = GeneralizedForces(muscles=by_muscle, joint_limits=limits,
                                             inputs=sympy.ImmutableMatrix(input_forces), **by_source)
        return SymbolicModel(
            spec=spec, coordinates=self.q, speeds=self.u,
            inputs=torques + tuple(force_inputs) + tuple(s for m in muscles.values() for s in m.inputs),
            parameters=self.table.parameters(), mass_matrix=mass_matrix, forcing=forcing,
            points=points, bodies=(),
            evaluation=evaluation,
            kinetic_energy=kinetic_energy, potential_energy=potential_energy,
            muscles=MappingProxyType(muscles), muscle_forces=MappingProxyType(muscle_forces),
            muscle_states=tuple(s for m in muscles.values() for s in m.states),
            muscle_state_rates=sympy.ImmutableMatrix([r for m in muscles.values() for r in m.rates]),
            muscle_state_initial=tuple(v for m in muscles.values() for v in m.initial),
            forces_by_source=forces_by_source,
            articulated=articulated,
            point_program=point_program,
        )


def _plain_rotations(joint: Joint, free: Mapping[str, int]) -> bool:
    """A rotational joint (revolute, universal, spherical) with no frame offsets whose every
    coordinate is a degree of freedom (in ``free``: none locked, none coupled to another)."""
    return (all(c.name in free and not c.locked for c in joint.coordinates) and joint.orientation == (0.0, 0.0, 0.0)
            and joint.child_location is None and joint.child_orientation == (0.0, 0.0, 0.0))


def _along(components, frame: me.ReferenceFrame) -> me.Vector:
    """The vector of ``components`` along ``frame``'s axes (whole numbers stay exact)."""
    return sum((_exact(c) * axis for c, axis in zip(components, (frame.x, frame.y, frame.z))), sympy.S.Zero * frame.x)


def _exact(component) -> sympy.Expr:
    return exact(component) if isinstance(component, (int, float)) else component


def _oriented(frame: me.ReferenceFrame, name: str, angles: tuple[float, float, float]) -> me.ReferenceFrame:
    """``frame`` rotated by body-fixed X-Y-Z ``angles`` (rad): OpenSim's frame orientation."""
    if angles == (0.0, 0.0, 0.0):
        return frame
    return frame.orientnew(name, "Body", [exact_angle(a) for a in angles], "XYZ")


def derive_spatial(spec: Spec) -> SymbolicModel:
    """Derive a spatial model (see the module docstring); :func:`nmsgen.symbolic.derive` also
    checks it at its initial state."""
    return SpatialDerivation(spec).model()
