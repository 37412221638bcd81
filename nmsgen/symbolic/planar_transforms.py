"""The planar derivation of models whose joints are more than z-axis hinges but keep every body
in the x–y plane: sliders along in-plane axes, planar floating bases, custom joints rotating
about z and translating in x–y, joint-frame orientations about z, locked and coupled
coordinates.

Each segment's pose is written out as an absolute angle φ(q) and a world origin o(q) (the joint
frame in the parent, translated by Σ f_k(q) a_k, turned by Σ ±f_k(q), minus the joint frame in
the child); Kane's equations are then assembled from the Jacobians of the bodies' centres of
mass and angles (Kane & Levinson 1985, ch. 6):

* ``M = Σ_k m_k J_kᵀ J_k + I_k w_kᵀ w_k`` with ``J_k = ∂r_k/∂q`` and ``w_k = ∂φ_k/∂q``;
* ``f = τ + Σ_k [−m_k g J_kᵀ ŷ − m_k J_kᵀ (J̇_k u) − I_k w_kᵀ (ẇ_k u)] + Σ J_Pᵀ F_P``.

Speeds are u = q̇ (rad/s or m/s); generalized forces are torques (N m) for rotations and forces
(N) for translations. These are the readable M and f; code generation emits the recursive
programs of the same tree (:func:`nmsgen.symbolic.articulated.planar_transform_programs`: M and f
by CRBA and RNEA, u̇ by the articulated-body algorithm, over transform joints).
Conventions: :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

from types import MappingProxyType

import sympy

from ..conventions import FORCE_COMPONENTS
from ..parameters import ModelSymbol, ParameterTable, subscripted
from ..spec import Position, Spec
from .angles import exact_angle
from .articulated import planar_transform_programs
from .coordinates import coordinate_values, exact, transform_amount, transforms_of
from .forces import joint_torque_inputs, muscles_and_generalized_forces
from .model import GeneralizedForces, PointKinematics, SymbolicModel


def _rotation(angle: sympy.Expr) -> sympy.Matrix:
    c, s = sympy.cos(angle), sympy.sin(angle)
    return sympy.Matrix([[c, -s], [s, c]])


class PlanarTransformDerivation:
    """The derivation of one in-plane spec with transform joints; also its muscles' context."""

    def __init__(self, spec: Spec) -> None:
        self.spec = spec
        self.table = ParameterTable()
        names = [c.name for c in spec.coordinates]
        self.q = tuple(ModelSymbol(f"q_{n}", subscripted("q", n)) for n in names)
        self.u = tuple(ModelSymbol(f"u_{n}", subscripted("u", n)) for n in names)
        values = coordinate_values(spec, self.q)
        base = spec.base
        self.angle: dict[str, sympy.Expr] = {base.name: exact_angle(base.angle)}
        self.origin: dict[str, sympy.Matrix] = {base.name: sympy.Matrix([exact(base.origin[0]),
                                                                          exact(base.origin[1])])}
        for joint in spec.joints:
            parent_angle = self.angle[joint.parent]
            point = self.origin[joint.parent] + _rotation(parent_angle) * self.vector(
                joint.location, joint.parent, joint.name, "location")
            frame_angle = parent_angle + exact_angle(joint.orientation[2])
            translation = sympy.zeros(2, 1)
            for transform in transforms_of(joint):
                amount = transform_amount(transform, values)
                if transform.kind == "translation":
                    translation += amount * sympy.Matrix([exact(transform.axis[0]), exact(transform.axis[1])])
                else:
                    frame_angle += exact(transform.axis[2]) * amount  # a unit vector along ±z
            moved = point + _rotation(parent_angle + exact_angle(joint.orientation[2])) * translation
            angle = frame_angle - exact_angle(joint.child_orientation[2])
            origin = moved
            if joint.child_location is not None:
                origin = moved - _rotation(angle) * self.vector(joint.child_location, joint.child, joint.name,
                                                               "child_location")
            self.angle[joint.child], self.origin[joint.child] = angle, origin

    # -- the context muscles are built in (nmsgen.muscle.assembly.Context) ----------------------

    @property
    def coordinates(self) -> tuple[sympy.Symbol, ...]:
        return self.q

    @property
    def speeds(self) -> tuple[sympy.Symbol, ...]:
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
        return self.spec.coordinates[self.joint_index(coordinate)].initial_value

    def via_point_position(self, segment: str, x: sympy.Expr, y: sympy.Expr, z: sympy.Expr) -> sympy.Matrix:
        return self.world(segment, sympy.Matrix([x, y]))

    def at_initial_state(self, expression: sympy.Expr) -> float:
        values = {p.symbol: p.default for p in self.table.parameters()}
        values.update({q: c.initial_value for q, c in zip(self.q, self.spec.coordinates)})
        return float(expression.xreplace(values))

    # -- geometry -----------------------------------------------------------------------------

    def length(self, segment: str) -> sympy.Symbol:
        return self.parameter(segment, "length", "l", self.spec.segment(segment).length)

    def vector(self, place: Position, segment: str, owner: str, quantity: str) -> sympy.Matrix:
        """A segment-fixed in-plane vector (m), its numbers parameters named as in the spatial
        derivation (an ``[x, y, z]`` position keeps its zero z parameter out: it is in the plane)."""
        if place.kind == "distal":
            return sympy.Matrix([self.length(segment), 0])
        if place.kind == "axial":
            return sympy.Matrix([self.parameter(owner, quantity, "d", place.x), 0])
        return sympy.Matrix([self.parameter(owner, f"{quantity}_x", "x", place.x),
                             self.parameter(owner, f"{quantity}_y", "y", place.y)])

    def world(self, segment: str, vector: sympy.Matrix) -> sympy.Matrix:
        """The world position (m) of a point at ``vector`` in ``segment``'s frame."""
        return self.origin[segment] + _rotation(self.angle[segment]) * vector

    def inertia(self, name: str, mass: sympy.Expr) -> sympy.Expr:
        """The central moment of inertia about z (kg m²): Izz of a tensor (the others do not act
        in plane motion), an explicit Izz, or the plate m (L² + w²)/12."""
        segment = self.spec.segment(name)
        if isinstance(segment.inertia, tuple):
            return self.parameter(name, "inertia_zz", "I_{zz}", segment.inertia[2])
        if segment.inertia is not None:
            return self.parameter(name, "inertia", "I", segment.inertia)
        return mass * (self.length(name) ** 2 + self.parameter(name, "width", "w", segment.width) ** 2) / 12

    # -- the equations ------------------------------------------------------------------------

    def model(self) -> SymbolicModel:
        spec, q, u = self.spec, sympy.Matrix(self.q), sympy.Matrix(self.u)
        n = len(self.q)
        gravity = self.table.symbol("gravity", "g", "", spec.gravity)
        bodies = []  # (mass, inertia, centre, angle)
        for joint in spec.joints:
            name = joint.child
            segment = spec.segment(name)
            if segment.massless:
                continue  # no body: its joint carries the massive segments below it
            mass = self.parameter(name, "mass", "m", segment.mass)
            com = (sympy.Matrix([self.length(name) / 2, 0]) if segment.com is None
                   else self.vector(segment.com, name, name, "com"))
            bodies.append((mass, self.inertia(name, mass), self.world(name, com), self.angle[name]))
        for particle in spec.point_masses:
            if spec.segment(particle.segment).fixed:
                continue
            mass = self.parameter(particle.name, "mass", "m", particle.mass)
            arm = self.vector(particle.position, particle.segment, particle.name, "position")
            bodies.append((mass, sympy.S.Zero, self.world(particle.segment, arm), sympy.S.Zero))
        mass_matrix = sympy.zeros(n, n)
        gravity_force, velocity_products = sympy.zeros(n, 1), sympy.zeros(n, 1)
        kinetic, potential = sympy.S.Zero, sympy.S.Zero
        for mass, inertia, centre, angle in bodies:
            jacobian = centre.jacobian(q)
            spin = sympy.Matrix([[angle]]).jacobian(q)
            mass_matrix += mass * jacobian.T * jacobian + inertia * spin.T * spin
            velocity, omega = jacobian * u, (spin * u)[0]
            gravity_force -= mass * gravity * jacobian.T * sympy.Matrix([0, 1])
            velocity_products -= (mass * jacobian.T * (velocity.jacobian(q) * u)
                                  + inertia * spin.T * sympy.Matrix([[omega]]).jacobian(q) * u)
            kinetic += (mass * (velocity.T * velocity)[0] + inertia * omega**2) / 2
            potential += mass * gravity * centre[1]
        points = {}
        for p in spec.points:
            position = self.world(p.segment, self.vector(p.position, p.segment, p.name, "position"))
            jacobian = position.jacobian(q)
            points[p.name] = PointKinematics(p.name, sympy.ImmutableMatrix(position),
                                             sympy.ImmutableMatrix(jacobian * u), sympy.ImmutableMatrix(jacobian))
        torques = joint_torque_inputs(spec)
        input_forces = sympy.Matrix(n, 1, torques)
        force_inputs = []
        for force in spec.forces:
            components = [ModelSymbol(f"{force.name}.{c}", subscripted("F", force.name, c)) for c in FORCE_COMPONENTS]
            force_inputs += components
            input_forces += points[force.point].jacobian.T * sympy.Matrix(components)
        muscles, muscle_forces, generalized, by_muscle, limits = muscles_and_generalized_forces(self, spec, torques)
        applied = sympy.Matrix(generalized) + input_forces - sympy.Matrix(n, 1, torques)
        forcing = gravity_force + velocity_products + applied
        # What code generation emits: M and f by the recursive programs, u̇ by the articulated-body
        # algorithm over the same tree of transform joints (nmsgen.symbolic.articulated).
        programs = planar_transform_programs(self, gravity, tuple(generalized), tuple(force_inputs))
        return SymbolicModel(
            spec=spec, coordinates=self.q, speeds=self.u,
            inputs=torques + tuple(force_inputs) + tuple(s for m in muscles.values() for s in m.inputs),
            parameters=self.table.parameters(), mass_matrix=sympy.ImmutableMatrix(mass_matrix),
            forcing=sympy.ImmutableMatrix(forcing), points=MappingProxyType(points), bodies=(),
            evaluation=programs.evaluation, articulated=programs.articulated,
            kinetic_energy=kinetic, potential_energy=potential,
            muscles=MappingProxyType(muscles), muscle_forces=MappingProxyType(muscle_forces),
            muscle_states=tuple(s for m in muscles.values() for s in m.states),
            muscle_state_rates=sympy.ImmutableMatrix([r for m in muscles.values() for r in m.rates]),
            muscle_state_initial=tuple(v for m in muscles.values() for v in m.initial),
            forces_by_source=GeneralizedForces(
                gravity=sympy.ImmutableMatrix(gravity_force), velocity_products=sympy.ImmutableMatrix(velocity_products),
                muscles=by_muscle, joint_limits=limits, inputs=sympy.ImmutableMatrix(input_forces)),
        )


def derive_planar_transforms(spec: Spec) -> SymbolicModel:
    """Derive an in-plane model with transform joints (see the module docstring)."""
    return PlanarTransformDerivation(spec).model()
