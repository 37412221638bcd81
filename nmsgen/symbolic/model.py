"""Stage 2: the symbolic model of a validated spec — equations of motion as SymPy expressions.

``SymbolicModel`` holds ``M(q, p)`` and ``f(q, u, r, p)`` separately (``M u̇ = f``), the named
points' position, velocity and Jacobian, and the energies. Every expression renders as LaTeX in
a notebook. Coordinates q are the joint angles (rad), speeds u their rates (rad/s), inputs r
the joint torques (N m) then the point forces' world components (N), parameters p as in
:mod:`nmsgen.parameters`. Conventions: :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Mapping

import numpy as np
import sympy

from . import kane, recursive
from .conventions import FORCE_COMPONENTS, TORQUE_SUFFIX
from .errors import ModelError, SpecError
from .kinematics import Arm, Tree, WorldPoint, jacobian, position, velocity
from .muscle import assembly
from .parameters import ModelSymbol, Parameter, ParameterTable, subscripted
from .spec import Position, Spec, load_spec

if TYPE_CHECKING:
    from .compiled import CompiledModel


@dataclass(frozen=True)
class PointKinematics:
    """A named point's world position (m), velocity (m/s) and Jacobian ∂position/∂q (m/rad)."""

    name: str
    position: sympy.ImmutableMatrix
    velocity: sympy.ImmutableMatrix
    jacobian: sympy.ImmutableMatrix


@dataclass(frozen=True)
class SymbolicModel:
    """The derived equations of one model. Immutable; build it with :func:`derive`.

    ``bodies`` are the moving rigid bodies and particles (mass, central inertia, centre of mass)
    the planar equations were assembled from (empty for spatial models, whose bodies live in
    SymPy's mechanics objects). ``evaluation`` computes the same M and f recursively
    (:mod:`nmsgen.recursive`): it is what code generation emits.

    Muscles (:mod:`nmsgen.muscle.assembly`) enter f as ``r(q) F`` with F a symbol per muscle
    (``muscle_forces`` maps it to its expression), and may add states z (fascicle length and
    velocity of a compliant tendon, activation dynamics) with rates ``muscle_state_rates``; the
    full state is ``x = [q; u; z]``.
    """

    spec: Spec
    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]
    inputs: tuple[sympy.Symbol, ...]
    parameters: tuple[Parameter, ...]
    mass_matrix: sympy.ImmutableMatrix
    forcing: sympy.ImmutableMatrix
    points: Mapping[str, PointKinematics]
    bodies: tuple[kane.Body, ...]
    evaluation: recursive.Program
    kinetic_energy: sympy.Expr
    potential_energy: sympy.Expr
    muscles: Mapping[str, assembly.MusculotendonModel]
    muscle_forces: Mapping[sympy.Symbol, sympy.Expr]
    muscle_states: tuple[sympy.Symbol, ...]
    muscle_state_rates: sympy.ImmutableMatrix
    muscle_state_initial: tuple[float, ...]

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The coordinates' names (a single-axis joint's coordinate is named after the joint)."""
        return tuple(c.name for c in self.spec.coordinates)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.inputs)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters)

    def parameter_defaults(self) -> dict[sympy.Symbol, float]:
        return {p.symbol: p.default for p in self.parameters}

    def initial_state(self) -> tuple[float, ...]:
        """The spec's initial joint angles (rad), zero speeds, then the muscle states' initial values."""
        return (tuple(c.initial_angle for c in self.spec.coordinates) + (0.0,) * len(self.speeds)
                + self.muscle_state_initial)

    def latex(self, expression: sympy.Basic) -> str:
        """LaTeX of any expression of this model (its symbols print in their LaTeX forms)."""
        return sympy.latex(expression)

    def equations_latex(self) -> str:
        """``M(q) \\dot u = f(q, u, r)`` written out."""
        accelerations = sympy.Matrix([ModelSymbol(f"d{s.name}", rf"\dot{{{sympy.latex(s)}}}") for s in self.speeds])
        return rf"{sympy.latex(self.mass_matrix)} {sympy.latex(accelerations)} = {sympy.latex(self.forcing)}"

    def _repr_latex_(self) -> str:
        return f"$${self.equations_latex()}$$"

    def compile(self, fold_parameters: bool = False) -> "CompiledModel":
        """Generate this model's module and build its CasADi functions (stage 3 and 4)."""
        from .codegen import generate_module
        from .compiled import CompiledModel

        return CompiledModel.from_source(generate_module(self), fold_parameters=fold_parameters)


def load(path: str | Path) -> SymbolicModel:
    """Read, validate and derive the model in spec file ``path``."""
    return derive(load_spec(path))


#: The initial fascicle lengths a muscle may start at: at least this many L0 and at most this
#: many Lmax. Far outside the force-length curve's working range (about 0.5-1.7 L0) there is
#: no muscle, only a mistake in the spec.
INITIAL_FASCICLE_RANGE = (0.1, 3.0)


def derive(spec: Spec) -> SymbolicModel:
    """Derive the equations of motion of ``spec`` by Kane's method: term by term for planar
    models (:mod:`nmsgen.kane`), with SymPy's ``KanesMethod`` for spatial ones (:mod:`nmsgen.spatial`).

    The result is checked at the spec's initial state: a singular mass matrix or a non-finite
    derivative raises :class:`~nmsgen.errors.SpecError` naming the likely field."""
    if spec.spatial:
        from .spatial import derive_spatial

        model = derive_spatial(spec)
    else:
        model = _Derivation(spec).model()
    check_initial_state(model)
    return model


def _initial_values(model: SymbolicModel) -> dict[sympy.Symbol, sympy.Expr]:
    """Numbers for every symbol at the spec's initial state: default parameters, zero inputs."""
    values = {p.symbol: sympy.Float(p.default) for p in model.parameters}
    states = model.coordinates + model.speeds + model.muscle_states
    values.update({x: sympy.Float(v) for x, v in zip(states, model.initial_state())})
    values.update({r: sympy.S.Zero for r in model.inputs})
    return values


def _number(expression: sympy.Expr, values: dict) -> float:
    try:
        return float(expression.xreplace(values).evalf())
    except (TypeError, ValueError, OverflowError):  # a complex number or an unevaluated function
        return math.nan


def _finite_in_double(expression: sympy.Expr, values: dict) -> bool:
    """Whether ``expression`` and every exponential or non-integer power in it is finite in
    double precision at ``values`` (SymPy's own numbers do not overflow, the generated code's do)."""
    expression = sympy.sympify(expression)
    parts = [a for a in expression.atoms(sympy.exp, sympy.Pow) if not (a.is_Pow and a.exp.is_Integer)]
    return all(math.isfinite(_number(part, values)) for part in [expression] + parts)


def check_initial_state(model: SymbolicModel) -> None:
    """Evaluate the muscle forces, M, f and the muscle-state rates at the initial state (in double
    precision, as the generated code will); raise a :class:`SpecError` naming the likely field
    when one is not finite or M is singular."""
    spec = model.spec
    values = _initial_values(model)
    for index, (symbol, expression) in enumerate(model.muscle_forces.items()):
        if not _finite_in_double(expression, values):
            raise SpecError(spec.file, f"muscles[{index}] ({spec.muscles[index].name})",
                            "the muscle force is not finite at the initial state (it overflows in double precision); "
                            "check its lengths and overrides")
        values[symbol] = sympy.Float(_number(expression, values))
    n = len(model.coordinates)
    mass = np.array([[_number(model.mass_matrix[i, j], values) for j in range(n)] for i in range(n)])
    forcing = np.array([_number(model.forcing[i], values) if _finite_in_double(model.forcing[i], values) else math.nan
                        for i in range(n)])
    if not np.isfinite(mass).all():
        raise SpecError(spec.file, "segments", "the mass matrix is not finite at the initial state; "
                                               "check the masses, inertias and lengths")
    try:
        if n:
            np.linalg.cholesky(mass)  # M is symmetric positive definite, or the tree is degenerate
        accelerations = np.linalg.solve(mass, forcing) if n else forcing
    except np.linalg.LinAlgError:
        raise SpecError(spec.file, "segments", "the mass matrix is singular (not positive definite) at the initial "
                                               "state; check the masses, inertias and joint axes") from None
    for name, value in zip(model.joint_names, accelerations):
        if not math.isfinite(value):
            raise SpecError(spec.file, "joints", f"the acceleration of coordinate '{name}' is not finite at the "
                                                 "initial state; check gravity, joint limits and the muscles crossing it")
    for symbol, rate in zip(model.muscle_states, model.muscle_state_rates):
        if not _finite_in_double(rate, values):
            raise SpecError(spec.file, "muscles", f"the rate of muscle state '{symbol.name}' is not finite at the "
                                                  "initial state; check that muscle's parameters and overrides")


def muscles_and_generalized_forces(derivation, spec: Spec, torques: tuple[sympy.Expr, ...]):
    """The muscles of ``spec`` built in ``derivation`` (an :class:`nmsgen.muscle.assembly.Context`),
    a force symbol per muscle, and the generalized forces conjugate to the coordinates:
    joint torque + joint-limit torque + Σ r F of the muscles. Shared by both derivations."""
    muscles = {}
    for index, muscle in enumerate(spec.muscles):
        try:
            muscles[muscle.name] = assembly.build(muscle, derivation)
        except (assembly.InitialStateError, KeyError) as error:
            raise ModelError(f"{spec.file}: muscles[{index}] ({muscle.name}): {error.args[0]}") from None
        check_initial_fascicle(spec, index, muscles[muscle.name], derivation)
    forces = {ModelSymbol(f"{name}.force", subscripted("F", name)): m.force for name, m in muscles.items()}
    limits = limit_torques(derivation, spec)
    generalized = [
        torque + limits[i] + sympy.Add(*(m.moment_arms[i] * symbol for symbol, m in zip(forces, muscles.values())))
        for i, torque in enumerate(torques)
    ]
    return muscles, forces, generalized


def check_initial_fascicle(spec: Spec, index: int, model: assembly.MusculotendonModel, derivation) -> None:
    """Refuse a muscle whose fascicle starts outside :data:`INITIAL_FASCICLE_RANGE` (0.1 L0 to
    3 Lmax), saying why (the whole via-point path counted as fascicle, a tendon as long as the path)."""
    muscle = spec.muscles[index]
    at_start = {state: sympy.Float(value) for state, value in zip(model.states, model.initial)}
    fascicle = derivation.at_initial_state(sympy.sympify(model.outputs["fascicle_length"]).xreplace(at_start))
    path = derivation.at_initial_state(sympy.sympify(model.outputs["path_length"]).xreplace(at_start))
    L0, Lmax = muscle.optimal_fascicle_length, muscle.max_fascicle_length
    low, high = INITIAL_FASCICLE_RANGE
    if low * L0 <= fascicle <= high * Lmax:
        return
    problem = (f"at the initial posture the fascicle is {fascicle:.4g} m = {fascicle / L0:.3g} L0, outside the "
               f"plausible {low:g} L0 to {high:g} Lmax ({low * L0:.4g} to {high * Lmax:.4g} m)")
    if muscle.geometry == "path" and muscle.tendon == "none":
        hint = (f"the whole {path:.4g} m via-point path is fascicle (tendon = \"none\"); give tendon = \"rigid\" and "
                f"tendon_length = {path - L0:.4g} m for a fascicle at L0")
    elif muscle.tendon != "none" and fascicle / L0 < low:
        hint = (f"the tendon ({muscle.tendon_length:.4g} m) leaves (almost) nothing of the path ({path:.4g} m) "
                "to the fascicle; shorten it")
    else:
        hint = "check tendon_length, initial_fascicle_length or path_length"
    raise SpecError(spec.file, f"muscles[{index}] ({muscle.name})", f"{problem}: {hint}")


def limit_torques(derivation, spec: Spec) -> list[sympy.Expr]:
    """The passive joint-limit torque of every coordinate (zero where a joint has no limit)."""
    from .joint_limits import limit_torque

    torques = []
    index = 0
    for joint in spec.joints:
        for coordinate in joint.coordinates:
            if joint.limit is None:
                torques.append(sympy.S.Zero)
            else:
                name = coordinate.name
                torques.append(limit_torque(
                    derivation.coordinates[index], derivation.speeds[index],
                    derivation.parameter(name, "range_min", r"q_{\mathrm{min}}", coordinate.range[0]),
                    derivation.parameter(name, "range_max", r"q_{\mathrm{max}}", coordinate.range[1]),
                    derivation.parameter(joint.name, "limit_stiffness", "k", joint.limit.stiffness),
                    derivation.parameter(joint.name, "limit_damping", "c", joint.limit.damping),
                    derivation.parameter(joint.name, "limit_transition", "s", joint.limit.transition)))
            index += 1
    return torques


class _Derivation:
    def __init__(self, spec: Spec) -> None:
        self.spec = spec
        self.table = ParameterTable()
        joints = spec.joints
        names = [j.coordinates[0].name for j in joints]  # planar joints have one coordinate each
        self.q = tuple(ModelSymbol(f"q_{n}", subscripted("q", n)) for n in names)
        self.u = tuple(ModelSymbol(f"u_{n}", subscripted("u", n)) for n in names)
        base = spec.base
        angle: dict[str, sympy.Expr] = {base.name: _exact_angle(base.angle)}
        ancestors: dict[str, tuple[int, ...]] = {base.name: ()}
        self.joint_arms: dict[str, tuple[Arm, ...]] = {base.name: ()}
        for index, joint in enumerate(joints):
            angle[joint.child] = angle[joint.parent] + self.q[index]
            ancestors[joint.child] = ancestors[joint.parent] + (index,)
            location = self.position(joint.location, joint.parent, joint.name, "location")
            self.joint_arms[joint.child] = self.joint_arms[joint.parent] + (location,)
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
        return position(self.tree, self.world_point(segment, Arm(segment, x, y)))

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

    def position(self, place: Position, segment: str, owner: str, quantity: str) -> Arm:
        """An arm from ``segment``'s frame origin to ``place``; its numbers become parameters."""
        if place.kind == "distal":
            return Arm(segment, self.length(segment), sympy.S.Zero)
        if place.kind == "axial":
            return Arm(segment, self.parameter(owner, quantity, "d", place.x), sympy.S.Zero)
        return Arm(
            segment,
            self.parameter(owner, f"{quantity}_x", "x", place.x),
            self.parameter(owner, f"{quantity}_y", "y", place.y),
        )

    def world_point(self, segment: str, arm: Arm) -> WorldPoint:
        base = self.spec.base
        origin = (sympy.Float(base.origin[0]) if base.origin[0] else sympy.S.Zero,
                  sympy.Float(base.origin[1]) if base.origin[1] else sympy.S.Zero)
        return WorldPoint(segment, origin, self.joint_arms[segment] + (arm,))

    # -- bodies and loads ----------------------------------------------------------

    def bodies(self) -> tuple[kane.Body, ...]:
        result: list[kane.Body] = []
        for joint in self.spec.joints:
            segment = self.spec.segment(joint.child)
            name = segment.name
            mass = self.parameter(name, "mass", "m", segment.mass)
            length = self.length(name)
            if segment.com is None:
                com = Arm(name, length / 2, sympy.S.Zero)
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
        torques = tuple(ModelSymbol(f"{c.name}.{TORQUE_SUFFIX}", subscripted(r"\tau", c.name)) for c in spec.coordinates)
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
        muscles, muscle_forces, generalized = muscles_and_generalized_forces(self, spec, torques)
        muscle_inputs = tuple(symbol for model in muscles.values() for symbol in model.inputs)
        mass_matrix = kane.mass_matrix(tree, bodies)
        forcing = kane.forcing(tree, bodies, gravity, tuple(loads), tuple(generalized))
        links = tuple(
            recursive.SegmentLinks(j.child, j.parent, index, self.joint_arms[j.child][-1])
            for index, j in enumerate(spec.joints)
        )
        evaluation = recursive.program(tree, links, bodies, tuple(loads), gravity, tuple(generalized))
        points = {
            name: PointKinematics(
                name,
                sympy.ImmutableMatrix(position(tree, frame)),
                sympy.ImmutableMatrix(velocity(tree, frame)),
                sympy.ImmutableMatrix(jacobian(tree, frame)),
            )
            for name, frame in point_frames.items()
        }
        kinetic = sympy.S.Zero
        potential = sympy.S.Zero
        for body in bodies:
            v = velocity(tree, body.com)
            kinetic += body.mass * (v[0] ** 2 + v[1] ** 2) / 2
            kinetic += body.inertia * tree.angular_velocity(body.segment) ** 2 / 2
            potential += body.mass * gravity * position(tree, body.com)[1]
        return SymbolicModel(
            spec=spec,
            coordinates=self.q,
            speeds=self.u,
            inputs=torques + tuple(force_inputs) + muscle_inputs,
            parameters=self.table.parameters(),
            mass_matrix=mass_matrix,
            forcing=forcing,
            points=MappingProxyType(points),
            bodies=bodies,
            evaluation=evaluation,
            kinetic_energy=kinetic,
            potential_energy=potential,
            muscles=MappingProxyType(muscles),
            muscle_forces=MappingProxyType(muscle_forces),
            muscle_states=tuple(s for model in muscles.values() for s in model.states),
            muscle_state_rates=sympy.ImmutableMatrix([r for model in muscles.values() for r in model.rates]),
            muscle_state_initial=tuple(v for model in muscles.values() for v in model.initial),
        )


def _exact_angle(angle: float) -> sympy.Expr:
    """``angle`` (rad) as an exact multiple of π when it is one (to 1e-12), else a Float."""
    ratio = Fraction(angle / math.pi).limit_denominator(360)
    if abs(float(ratio) * math.pi - angle) < 1e-12:
        return sympy.Rational(ratio.numerator, ratio.denominator) * sympy.pi
    return sympy.Float(angle)
