"""The planar derivation: Kane's method term by term (:mod:`nmsgen.symbolic.kane`, the readable
M and f) and the recursive evaluation program (:mod:`nmsgen.symbolic.recursive`, what code
generation emits) for a tree of z-axis hinges in the x–y plane.

Positions are sums of segment-fixed vectors (:mod:`nmsgen.symbolic.planar_kinematics`); every
number of the spec becomes a named parameter (:mod:`nmsgen.parameters`); the generalized forces
conjugate to the coordinates come from :mod:`nmsgen.symbolic.forces`. Conventions:
:mod:`nmsgen.conventions`.
"""
from __future__ import annotations

from types import MappingProxyType

import sympy

from ..conventions import FORCE_COMPONENTS
from ..parameters import ModelSymbol, ParameterTable, subscripted
from ..spec import Position, Spec
from . import kane, recursive
from .angles import exact_angle
from .articulated import planar_program
from .forces import joint_torque_inputs, muscles_and_generalized_forces
from .model import Deferred, GeneralizedForces, PointKinematics, SymbolicModel
from .planar_kinematics import BodyVector, Tree, WorldPoint, jacobian, position, velocity
from .planar_transforms import derive_planar_transforms
from .point_program import planar_point_program


class PlanarDerivation:
    """The derivation of one planar spec; also the context its muscles are built in."""

    def __init__(self, spec: Spec) -> None:
        self.spec = spec
        self.table = ParameterTable()
        joints = spec.joints
        names = [j.coordinates[0].name for j in joints]  # planar joints have one coordinate each
        self.q = tuple(ModelSymbol(f"q_{n}", subscripted("q", n)) for n in names)
        self.u = tuple(ModelSymbol(f"u_{n}", subscripted("u", n)) for n in names)
        base = spec.base
        angle: dict[str, sympy.Expr] = {base.name: exact_angle(base.angle)}
        ancestors: dict[str, tuple[int, ...]] = {base.name: ()}
        self.joint_vectors: dict[str, tuple[BodyVector, ...]] = {base.name: ()}
        for index, joint in enumerate(joints):
            angle[joint.child] = angle[joint.parent] + self.q[index]
            ancestors[joint.child] = ancestors[joint.parent] + (index,)
            location = self.position(joint.location, joint.parent, joint.name, "location")
            self.joint_vectors[joint.child] = self.joint_vectors[joint.parent] + (location,)
        self.tree = Tree(angle, ancestors, self.u)

    # -- the context muscles are built in (nmsgen.muscle.assembly.Context) ----------------

    @property
    def coordinates(self) -> tuple[sympy.Symbol, ...]:
        return self.q

    @property
    def speeds(self) -> tuple[sympy.Symbol, ...]:
        return self.u

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.spec.coordinates)

    def symbol(self, name: str, letter: str, owner: str, extra: str = "") -> sympy.Symbol:
        return ModelSymbol(name, subscripted(letter, owner, extra))

    def via_point_position(self, segment: str, x: sympy.Expr, y: sympy.Expr, z: sympy.Expr) -> sympy.Matrix:
        return position(self.tree, self.world_point(segment, BodyVector(segment, x, y)))

    def joint_index(self, coordinate: str) -> int:
        return [c.name for c in self.spec.coordinates].index(coordinate)

    def initial_angle(self, coordinate: str) -> float:
        return self.spec.coordinates[self.joint_index(coordinate)].initial_angle

    def at_initial_state(self, expression: sympy.Expr) -> float:
        values = {p.symbol: p.default for p in self.table.parameters()}
        values.update({q: j.initial_angle for q, j in zip(self.q, self.spec.joints)})
        return float(expression.xreplace(values))

    # -- parameters ----------------------------------------------------------------

    def parameter(self, owner: str, quantity: str, letter: str, default: float) -> sympy.Symbol:
        return self.table.symbol(f"{owner}.{quantity}", letter, owner, default)

    def length(self, segment: str) -> sympy.Symbol:
        return self.parameter(segment, "length", "l", self.spec.segment(segment).length)

    def position(self, place: Position, segment: str, owner: str, quantity: str) -> BodyVector:
        """A vector from ``segment``'s frame origin to ``place``; its numbers become parameters."""
        if place.kind == "distal":
            return BodyVector(segment, self.length(segment), sympy.S.Zero)
        if place.kind == "axial":
            return BodyVector(segment, self.parameter(owner, quantity, "d", place.x), sympy.S.Zero)
        return BodyVector(
            segment,
            self.parameter(owner, f"{quantity}_x", "x", place.x),
            self.parameter(owner, f"{quantity}_y", "y", place.y),
        )

    def base_origin(self) -> tuple[sympy.Expr, sympy.Expr]:
        """The fixed base's origin in the world (m)."""
        base = self.spec.base
        return (sympy.Float(base.origin[0]) if base.origin[0] else sympy.S.Zero,
                sympy.Float(base.origin[1]) if base.origin[1] else sympy.S.Zero)

    def world_point(self, segment: str, vector: BodyVector) -> WorldPoint:
        return WorldPoint(segment, self.base_origin(), self.joint_vectors[segment] + (vector,))

    # -- bodies and loads ----------------------------------------------------------

    def bodies(self) -> tuple[kane.Body, ...]:
        result: list[kane.Body] = []
        for joint in self.spec.joints:
            segment = self.spec.segment(joint.child)
            if segment.massless:
                continue  # no body: its joint carries the massive segments below it
            name = segment.name
            mass = self.parameter(name, "mass", "m", segment.mass)
            length = self.length(name)
            if segment.com is None:
                com = BodyVector(name, length / 2, sympy.S.Zero)
            else:
                com = self.position(segment.com, name, name, "com")
            if segment.inertia is not None:
                inertia = self.parameter(name, "inertia", "I", segment.inertia)
            else:
                width = self.parameter(name, "width", "w", segment.width)
                inertia = mass * (length**2 + width**2) / 12
            result.append(kane.Body(name, name, mass, inertia, self.world_point(name, com)))
        for particle in self.spec.point_masses:
            if self.spec.segment(particle.segment).fixed:
                continue  # a mass on the fixed base does not move: no dynamics
            mass = self.parameter(particle.name, "mass", "m", particle.mass)
            arm = self.position(particle.position, particle.segment, particle.name, "position")
            result.append(kane.Body(particle.name, particle.segment, mass, sympy.S.Zero,
                                    self.world_point(particle.segment, arm)))
        return tuple(result)

    def model(self) -> SymbolicModel:
        spec = self.spec
        bodies = self.bodies()
        gravity = self.table.symbol("gravity", "g", "", spec.gravity)
        torques = joint_torque_inputs(spec)
        point_frames = {
            p.name: self.world_point(p.segment, self.position(p.position, p.segment, p.name, "position"))
            for p in spec.points
        }
        loads: list[kane.PointLoad] = []
        force_inputs: list[sympy.Symbol] = []
        for force in spec.forces:
            fx, fy = (ModelSymbol(f"{force.name}.{c}", subscripted("F", force.name, c))
                      for c in FORCE_COMPONENTS)
            force_inputs += [fx, fy]
            loads.append(kane.PointLoad(point_frames[force.point], fx, fy))
        tree = self.tree
        muscles, muscle_forces, generalized, by_muscle, limits = muscles_and_generalized_forces(self, spec, torques)
        muscle_inputs = tuple(symbol for model in muscles.values() for symbol in model.inputs)
        mass_matrix = Deferred(lambda: kane.mass_matrix(tree, bodies))
        forcing = Deferred(lambda: kane.forcing(tree, bodies, gravity, tuple(loads), tuple(generalized)))
        joints = tuple(
            recursive.SegmentJoint(j.child, j.parent, index, self.joint_vectors[j.child][-1])
            for index, j in enumerate(spec.joints)
        )
        evaluation = recursive.program(tree, joints, bodies, tuple(loads), gravity, tuple(generalized))
        still = Tree(tree.absolute_angle, tree.ancestors, (sympy.S.Zero,) * len(self.u))
        gravity_program = recursive.bias_program(still, joints, bodies, gravity, "g")
        velocity_program = recursive.bias_program(tree, joints, bodies, sympy.S.Zero, "c")
        input_forces = sympy.Matrix(len(torques), 1, torques)
        for load in loads:
            input_forces += jacobian(tree, load.point).T * sympy.Matrix([load.fx, load.fy])
        forces_by_source = GeneralizedForces(
            gravity=gravity_program.forcing, velocity_products=velocity_program.forcing, muscles=by_muscle,
            joint_limits=limits, inputs=sympy.ImmutableMatrix(input_forces),
            assignments=gravity_program.assignments + velocity_program.assignments)
        points = Deferred(lambda: MappingProxyType({
            name: PointKinematics(
                name,
                sympy.ImmutableMatrix(position(tree, frame)),
                sympy.ImmutableMatrix(velocity(tree, frame)),
                sympy.ImmutableMatrix(jacobian(tree, frame)),
            )
            for name, frame in point_frames.items()
        }))

        def kinetic() -> sympy.Expr:
            energy = sympy.S.Zero
            for body in bodies:
                v = velocity(tree, body.com)
                energy += body.mass * (v[0] ** 2 + v[1] ** 2) / 2
                energy += body.inertia * tree.angular_velocity(body.segment) ** 2 / 2
            return energy

        def potential() -> sympy.Expr:
            return sum((body.mass * gravity * position(tree, body.com)[1] for body in bodies), sympy.S.Zero)

        return SymbolicModel(
            spec=spec,
            coordinates=self.q,
            speeds=self.u,
            inputs=torques + tuple(force_inputs) + muscle_inputs,
            parameters=self.table.parameters(),
            mass_matrix=mass_matrix,
            forcing=forcing,
            points=points,
            point_program=planar_point_program(tree, joints, point_frames, self.base_origin(), bodies, gravity),
            bodies=bodies,
            evaluation=evaluation,
            kinetic_energy=Deferred(kinetic),
            potential_energy=Deferred(potential),
            muscles=MappingProxyType(muscles),
            muscle_forces=MappingProxyType(muscle_forces),
            muscle_states=tuple(s for model in muscles.values() for s in model.states),
            muscle_state_rates=sympy.ImmutableMatrix([r for model in muscles.values() for r in model.rates]),
            muscle_state_initial=tuple(v for model in muscles.values() for v in model.initial),
            forces_by_source=forces_by_source,
            articulated=planar_program(self, joints, bodies, tuple(loads), gravity, tuple(generalized)),
        )


def derive_planar(spec: Spec) -> SymbolicModel:
    """Derive a planar model (see the module docstring); :func:`nmsgen.symbolic.derive` also
    checks it at its initial state. A tree of plain z-axis hinges is derived here; in-plane
    sliders, planar bases, custom joints, locked and coupled coordinates by
    :mod:`nmsgen.symbolic.planar_transforms`."""
    if spec.couplers or not all(joint.simple_hinge for joint in spec.joints):
        return derive_planar_transforms(spec)
    return PlanarDerivation(spec).model()
