"""The symbolic model's records: ``SymbolicModel`` and ``PointKinematics``, and the check of a
derived model at its initial state.

``SymbolicModel`` holds ``M(q, p)`` and ``f(q, u, r, p)`` separately (``M u̇ = f``), the named
points' position, velocity and Jacobian, and the energies. Every expression renders as LaTeX in
a notebook. Coordinates q are the joint angles (rad), speeds u their rates (rad/s), inputs r
the joint torques (N m) then the point forces' world components (N), parameters p as in
:mod:`nmsgen.parameters`. Conventions: :mod:`nmsgen.conventions`. The derivations that build it
are in :mod:`nmsgen.symbolic` (planar, spatial).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np
import sympy

from ..errors import SpecError
from ..muscle import assembly
from ..parameters import ModelSymbol, Parameter
from ..spec import Spec
from .articulated import ArticulatedProgram
from .double_evaluation import DoubleEvaluation
from .kane import Body
from .recursive import EvaluationProgram


class Deferred:
    """A value a derivation computes only when it is first read: ``Deferred(function)`` as a
    :class:`nmsgen.symbolic.model.SymbolicModel` field (``mass_matrix``, ``forcing``) calls
    ``function()`` once, on first access. The readable Kane forms of big models take long to build and code generation
    does not need them (it emits the recursive programs)."""

    __slots__ = ("function",)

    def __init__(self, function: Callable[[], sympy.ImmutableMatrix]) -> None:
        self.function = function


class _DeferredField:
    """A dataclass field that stores a value or a ``Deferred`` and reads as the value."""

    def __set_name__(self, owner, name: str) -> None:
        self.name = name
        self.slot = f"_{name}_value"

    def __get__(self, instance, owner=None):
        if instance is None:
            raise AttributeError(self.name)  # no default (dataclasses ask the class)
        value = instance.__dict__[self.slot]
        if isinstance(value, Deferred):
            value = value.function()
            instance.__dict__[self.slot] = value
        return value

    def __set__(self, instance, value) -> None:
        instance.__dict__[self.slot] = value


def needed_assignments(assignments: tuple[tuple[sympy.Symbol, sympy.Expr], ...],
                       expressions) -> tuple[tuple[sympy.Symbol, sympy.Expr], ...]:
    """The ``assignments`` (``(symbol, expression)`` in evaluation order) that ``expressions``
    use, directly or through other assignments, in evaluation order."""
    needed = set().union(*(sympy.sympify(e).free_symbols for e in expressions))
    kept = []
    for symbol, expression in reversed(assignments):
        if symbol in needed:
            kept.append((symbol, expression))
            needed |= expression.free_symbols
    return tuple(reversed(kept))


@dataclass(frozen=True)
class PointKinematics:
    """A named point's world position (m), velocity (m/s) and Jacobian ∂position/∂q (m/rad)."""

    name: str
    position: sympy.ImmutableMatrix
    velocity: sympy.ImmutableMatrix
    jacobian: sympy.ImmutableMatrix


@dataclass(frozen=True)
class PointProgram:
    """Assignments ``(symbol, expression)`` in evaluation order, then each named point's
    kinematics (m, m/s, m/rad) and the model's energies in their symbols
    (:mod:`nmsgen.symbolic.point_program` builds it)."""

    assignments: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    points: Mapping[str, PointKinematics]
    kinetic_energy: sympy.Expr    # J
    potential_energy: sympy.Expr  # J, zero at y = 0



@dataclass(frozen=True)
class GeneralizedForces:
    """The forcing f split by source, each derived as its own expression (N m for a rotation, one
    entry per coordinate, positive in the direction of increasing q):
    ``f = inputs + gravity + velocity_products + Σ_columns(muscles) + joint_limits``.

    ``gravity`` is G(q, p) (the bias with zero speeds, no loads and only gravity);
    ``velocity_products`` C(q, u, p) (the bias with zero gravity: centripetal and Coriolis);
    ``muscles`` is n × (number of muscles), column m the muscle's ``r_m(q) F_m`` in its force
    symbol (see ``SymbolicModel.muscle_forces``); ``joint_limits`` the passive limit torques;
    ``inputs`` the joint torques plus each point force through its point's Jacobian, ``Jᵀ F``.
    ``assignments`` are the intermediate symbols the expressions use, in evaluation order (the
    recursive programs; empty for a derivation without them).
    """

    gravity: sympy.ImmutableMatrix
    velocity_products: sympy.ImmutableMatrix
    muscles: sympy.ImmutableMatrix
    joint_limits: sympy.ImmutableMatrix
    inputs: sympy.ImmutableMatrix
    assignments: tuple[tuple[sympy.Symbol, sympy.Expr], ...] = ()

    def substituted(self) -> "GeneralizedForces":
        """The same sources with every intermediate substituted (for checks on small models)."""
        values: dict[sympy.Symbol, sympy.Expr] = {}
        for symbol, expression in self.assignments:
            values[symbol] = expression.xreplace(values)
        return GeneralizedForces(gravity=self.gravity.xreplace(values),
                                 velocity_products=self.velocity_products.xreplace(values),
                                 muscles=self.muscles, joint_limits=self.joint_limits, inputs=self.inputs)


@dataclass(frozen=True)
class SymbolicModel:
    """The derived equations of one model. Immutable; build it with :func:`nmsgen.symbolic.derive`.

    ``bodies`` are the moving rigid bodies and particles (mass, central inertia, centre of mass)
    the planar equations were assembled from (empty for spatial models, whose bodies live in
    SymPy's mechanics objects). ``evaluation``, when a derivation has one, computes the same M and
    f recursively (:mod:`nmsgen.symbolic.recursive`, planar models): code generation emits it, and
    the readable ``mass_matrix`` and ``forcing`` where there is none (spatial models).

    Muscles (:mod:`nmsgen.muscle.assembly`) enter f as ``r(q) F`` with F a symbol per muscle
    (``muscle_forces`` maps it to its expression), and may add states z (fascicle length and
    velocity of a compliant tendon, activation dynamics) with rates ``muscle_state_rates``; the
    full state is ``x = [q; u; z]``. ``forces_by_source`` splits f into gravity, velocity
    products, each muscle's r F, joint limits and inputs
    (:class:`nmsgen.symbolic.model.GeneralizedForces`).

    ``mass_matrix``, ``forcing``, ``points`` and the energies may be given as :class:`nmsgen.symbolic.model.Deferred`: they are
    then derived on first reading. ``point_program``, when a derivation has one, computes the named
    points' kinematics recursively (:mod:`nmsgen.symbolic.point_program`): code generation emits it
    instead of ``points``. ``articulated``, when a derivation has one, is the articulated-body program of
    the accelerations u̇ (:mod:`nmsgen.symbolic.articulated`), O(N) where ``M⁻¹ f`` is O(N³).
    """

    spec: Spec
    coordinates: tuple[sympy.Symbol, ...]
    speeds: tuple[sympy.Symbol, ...]
    inputs: tuple[sympy.Symbol, ...]
    parameters: tuple[Parameter, ...]
    mass_matrix: sympy.ImmutableMatrix = _DeferredField()
    forcing: sympy.ImmutableMatrix = _DeferredField()
    points: Mapping[str, PointKinematics] = _DeferredField()
    bodies: tuple[Body, ...]
    evaluation: EvaluationProgram | None
    kinetic_energy: sympy.Expr = _DeferredField()
    potential_energy: sympy.Expr = _DeferredField()
    muscles: Mapping[str, assembly.MusculotendonModel]
    muscle_forces: Mapping[sympy.Symbol, sympy.Expr]
    muscle_states: tuple[sympy.Symbol, ...]
    muscle_state_rates: sympy.ImmutableMatrix
    muscle_state_initial: tuple[float, ...]
    forces_by_source: GeneralizedForces
    articulated: ArticulatedProgram | None = None
    point_program: PointProgram | None = None

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def coordinate_names(self) -> tuple[str, ...]:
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


def _initial_values(model: SymbolicModel) -> dict[sympy.Symbol, sympy.Expr]:
    """Numbers for every symbol at the spec's initial state: default parameters, zero inputs."""
    values = {p.symbol: sympy.Float(p.default) for p in model.parameters}
    states = model.coordinates + model.speeds + model.muscle_states
    values.update({x: sympy.Float(v) for x, v in zip(states, model.initial_state())})
    values.update({r: sympy.S.Zero for r in model.inputs})
    return values


def check_initial_state(model: SymbolicModel) -> None:
    """Evaluate the muscle forces, M, f and the muscle-state rates at the initial state (in double
    precision, as the generated code will); raise a :class:`nmsgen.errors.SpecError` naming the likely field
    when one is not finite or M is singular."""
    spec = model.spec
    evaluation = DoubleEvaluation(_initial_values(model))
    for muscle in model.muscles.values():   # a muscle path's named intermediates, in evaluation order
        for intermediate in muscle.intermediates:
            evaluation.assign(intermediate.symbol, evaluation.value(intermediate.expression))
    for index, (symbol, expression) in enumerate(model.muscle_forces.items()):
        if not evaluation.finite(expression):
            raise SpecError(spec.file, f"muscles[{index}] ({spec.muscles[index].name})",
                            "the muscle force is not finite at the initial state (it overflows in double precision); "
                            "check its lengths and overrides")
        evaluation.assign(symbol, evaluation.value(expression))
    n = len(model.coordinates)
    # The recursive program where there is one: the same M and f, without deriving Kane's forms.
    program = model.evaluation
    mass_matrix, forcing_vector = (program.mass_matrix, program.forcing) if program else (model.mass_matrix,
                                                                                           model.forcing)
    for symbol, expression in program.assignments if program else ():
        evaluation.assign(symbol, evaluation.value(expression))
    mass = np.array([[evaluation.value(mass_matrix[i, j]) for j in range(n)] for i in range(n)])
    forcing = np.array([evaluation.value(forcing_vector[i]) if evaluation.finite(forcing_vector[i])
                        else math.nan for i in range(n)])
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
    for name, value in zip(model.coordinate_names, accelerations):
        if not math.isfinite(value):
            raise SpecError(spec.file, "joints", f"the acceleration of coordinate '{name}' is not finite at the "
                                                 "initial state; check gravity, joint limits and the muscles crossing it")
    for symbol, rate in zip(model.muscle_states, model.muscle_state_rates):
        if not evaluation.finite(rate):
            raise SpecError(spec.file, "muscles", f"the rate of muscle state '{symbol.name}' is not finite at the "
                                                  "initial state; check that muscle's parameters and overrides")
