"""Stage 4: a compiled model — CasADi functions from a generated module, plus names and defaults.

``CompiledModel`` is immutable (like MuJoCo's mjModel); simulation state is plain NumPy arrays.
Functions (``model.functions[name]``), each a ``casadi.Function``:

* ``forward_dynamics(x, r[, p]) -> xdot`` with ``x = [q; u; z]`` (z: muscle states, if any);
* ``mass_matrix(x[, p]) -> M`` and ``forcing(x, r[, p]) -> f`` (``M u̇ = f``);
* ``energy(x[, p]) -> (kinetic, potential)`` (J);
* ``generalized_forces(x, r[, p]) -> (gravity, velocity_products, muscles, joint_limits, inputs)``:
  f by source (N m per coordinate), ``muscles`` n × (number of muscles), summing to ``forcing``;
* ``point_<name>(x[, p]) -> (position, velocity, jacobian)`` (m, m/s, m/rad).

The ``p`` input is absent when parameters were folded into the expressions at build time.
Units and signs: :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

import types
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from .conventions import VALUE_SUFFIXES
from .errors import ModelError, ValueRuleError
from .muscle.outputs import OutputSchema
from .muscle.registry import DEFAULT_MODEL
from .parameters import RULES, Rule, check_relations, input_rule, parameter_rule

_SPEED = Rule("speed", "rad/s", "any", 1e4)
_MUSCLE_STATE = Rule("muscle state", "", "any", 1e9)


@dataclass(frozen=True)
class ForcesBySource:
    """The forcing f at one state split by source (N m per coordinate, positive in the direction
    of increasing q): ``f = inputs + gravity + velocity_products + Σ muscles + joint_limits``.

    ``gravity`` is G(q), ``velocity_products`` C(q, u) (centripetal and Coriolis), ``muscles``
    each muscle's r(q) F, ``joint_limits`` the passive limit torques, ``inputs`` the joint torques
    plus the point forces through their Jacobians (Jᵀ F). Each was derived as its own expression.
    """

    gravity: np.ndarray
    velocity_products: np.ndarray
    muscles: Mapping[str, np.ndarray]
    joint_limits: np.ndarray
    inputs: np.ndarray

    def total(self) -> np.ndarray:
        """The sum of the sources: the forcing f."""
        return (self.inputs + self.gravity + self.velocity_products + self.joint_limits
                + sum(self.muscles.values(), np.zeros_like(self.gravity)))


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """CasADi functions of one model with the names and defaults needed to call them.

    Compared and hashed by identity, so that derived functions (simulations) can be cached per model.
    """

    name: str
    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    parameters: tuple[str, ...]
    parameter_defaults: tuple[float, ...]
    initial_state: tuple[float, ...]
    joint_ranges: tuple[tuple[float, float] | None, ...]
    points: tuple[str, ...]
    functions: Mapping[str, ca.Function]
    folded_parameters: tuple[float, ...] | None
    muscle_states: tuple[str, ...] = ()
    muscles: Mapping[str, tuple[str, ...]] = field(default_factory=lambda: MappingProxyType({}))
    equilibrium_states: tuple[int, ...] = ()
    muscle_models: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    #: The coordinates that are distances (m, state ``<name>.position``); the others are angles.
    translations: tuple[str, ...] = ()
    #: Each muscle's output units, in the order of ``muscles`` (SI; "" if dimensionless).
    muscle_units: Mapping[str, tuple[str, ...]] = field(default_factory=lambda: MappingProxyType({}))
    #: The coordinates clamped to their ranges (OpenSim's ``clamped``): an initial value outside
    #: the range is refused by ``simulate``; nothing is clamped during a run.
    clamped: tuple[str, ...] = ()

    @classmethod
    def from_module(cls, module: types.ModuleType, fold_parameters: bool | Sequence[float] = False
                    ) -> "CompiledModel":
        """Build from a generated module (an imported ``generated/<model>.py``).

        ``fold_parameters`` may be ``True`` (fold the defaults) or a full parameter vector.
        """
        folded: tuple[float, ...] | None = None
        if fold_parameters is True:
            folded = tuple(module.PARAMETER_DEFAULTS)
        elif fold_parameters is not False:
            folded = tuple(float(v) for v in fold_parameters)
        functions = module.build_functions(folded)
        model = cls(
            name=module.NAME,
            coordinates=tuple(module.COORDINATES),
            inputs=tuple(module.INPUTS),
            parameters=tuple(module.PARAMETERS),
            parameter_defaults=tuple(module.PARAMETER_DEFAULTS),
            initial_state=tuple(module.INITIAL_STATE),
            joint_ranges=tuple(module.JOINT_RANGES),
            points=tuple(module.POINTS),
            functions=MappingProxyType(dict(functions)),
            folded_parameters=folded,
            muscle_states=tuple(module.MUSCLE_STATES),
            muscles=MappingProxyType({k: tuple(v) for k, v in module.MUSCLES.items()}),
            equilibrium_states=tuple(module.EQUILIBRIUM_STATES),
            muscle_models=MappingProxyType({name: getattr(module, "MUSCLE_MODELS", {}).get(name, DEFAULT_MODEL)
                                            for name in module.MUSCLES}),
            translations=tuple(getattr(module, "TRANSLATIONS", ())),
            muscle_units=MappingProxyType({k: tuple(v) for k, v in getattr(module, "MUSCLE_UNITS", {}).items()}),
            clamped=tuple(getattr(module, "CLAMPED", ())),
        )
        if folded is not None:
            model.check_parameter_vector(folded)
        model.check_initial_dynamics()
        return model

    def check_initial_dynamics(self) -> None:
        """Raise :class:`~nmsgen.errors.ModelError` naming the first state whose derivative is not
        finite at the initial state (default parameters, zero inputs): no simulation could start."""
        rates = self.forward_dynamics(np.array(self.initial_state))
        for name, rate in zip(self.state_names, rates):
            if not np.isfinite(rate):
                raise ModelError(f"model '{self.name}': the derivative of {name} is {rate} at the initial state; "
                                 "check the parameters it depends on (lengths, masses, muscle overrides)")

    @classmethod
    def from_source(cls, source: str, fold_parameters: bool | Sequence[float] = False) -> "CompiledModel":
        """Build from generated module text (as returned by :func:`nmsgen.codegen.generate_module`)."""
        module = types.ModuleType("nmsgen_generated_model")
        exec(compile(source, "<nmsgen generated model>", "exec"), module.__dict__)  # our own generated code
        return cls.from_module(module, fold_parameters)

    # -- sizes and names -------------------------------------------------------------

    @property
    def n_coordinates(self) -> int:
        return len(self.coordinates)

    @property
    def n_states(self) -> int:
        return 2 * len(self.coordinates) + len(self.muscle_states)

    @property
    def state_names(self) -> tuple[str, ...]:
        return (tuple(f"{c}.{self.value_name(c)}" for c in self.coordinates)
                + tuple(f"{c}.speed" for c in self.coordinates)
                + self.muscle_states)

    def value_name(self, coordinate: str) -> str:
        """The state name of a coordinate's value: ``angle`` (rad) or, for a translation,
        ``position`` (m) (:data:`nmsgen.conventions.VALUE_SUFFIXES`)."""
        return VALUE_SUFFIXES["translation" if coordinate in self.translations else "rotation"]

    @property
    def takes_parameters(self) -> bool:
        return self.folded_parameters is None

    def parameter_vector(self, overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """Default parameter values with ``overrides`` (by name) applied, each checked against
        the rule of its quantity (the spec file's rule: a mass > 0, ...); a value that breaks it
        raises :class:`~nmsgen.errors.ValueRuleError` naming the parameter."""
        values = np.array(self.parameter_defaults if self.folded_parameters is None else self.folded_parameters)
        for name, value in (overrides or {}).items():
            if name not in self.parameters:
                raise ModelError(f"model '{self.name}' has no parameter '{name}'; "
                                 f"parameters: {', '.join(self.parameters)}")
            if self.folded_parameters is not None:
                raise ModelError(f"parameter '{name}' was folded into this build; compile without folding to set it")
            values[self.parameters.index(name)] = _checked("parameter", name, value, parameter_rule(name))
        self._check_relations(values)
        return values

    def check_parameter_vector(self, values) -> np.ndarray:
        """``values`` as a float array, after checking its length and every value against the
        rule of its parameter (as :meth:`parameter_vector` checks overrides)."""
        vector = np.asarray(values, dtype=float).ravel()
        if vector.shape != (len(self.parameters),):
            raise ModelError(f"model '{self.name}' has {len(self.parameters)} parameters, got a vector of {vector.size}")
        for name, value in zip(self.parameters, vector.tolist()):
            _checked("parameter", name, value, parameter_rule(name))
        self._check_relations(vector)
        return vector

    def _check_relations(self, values: np.ndarray) -> None:
        broken = check_relations(dict(zip(self.parameters, values.tolist())))
        if broken:
            name, problem = broken
            raise ValueRuleError("parameter", name, float(values[self.parameters.index(name)]), problem)

    def check_input(self, name: str, value: float) -> float:
        """``value`` of input ``name`` as a float, checked against the input's rule (an
        activation or excitation in [0, 1], a firing rate >= 0, everything finite)."""
        self.input_index(name)
        return _checked("input", name, value, input_rule(name))

    def input_vector(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """An input vector r: zero except for ``values`` (by input name)."""
        vector = np.zeros(len(self.inputs))
        for name, value in (values or {}).items():
            vector[self.input_index(name)] = self.check_input(name, value)
        return vector

    def input_index(self, name: str) -> int:
        if name not in self.inputs:
            raise ModelError(f"model '{self.name}' has no input '{name}'; inputs: {', '.join(self.inputs)}")
        return self.inputs.index(name)

    def state_vector(self, angles: Mapping[str, float] | None = None,
                     speeds: Mapping[str, float] | None = None,
                     muscle_states: Mapping[str, float] | None = None) -> np.ndarray:
        """The initial state with some coordinates' values (``angles``: rad, or m for a translation),
        speeds (rad/s or m/s) and muscle states (by their names in ``muscle_states``, SI units)
        replaced."""
        state = np.array(self.initial_state, dtype=float)
        n = self.n_coordinates
        for offset, values, quantity, rule in ((0, angles or {}, "angle", RULES["angle"]),
                                               (n, speeds or {}, "speed", _SPEED)):
            for name, value in values.items():
                if name not in self.coordinates:
                    raise ModelError(f"model '{self.name}' has no joint '{name}'; joints: {', '.join(self.coordinates)}")
                what, check = (("position", RULES["position"]) if offset == 0 and name in self.translations
                               else (quantity, rule))
                state[offset + self.coordinates.index(name)] = _checked("state", f"{name}.{what}", value, check)
        for name, value in (muscle_states or {}).items():
            if name not in self.muscle_states:
                raise ModelError(f"model '{self.name}' has no muscle state '{name}'; "
                                 f"muscle states: {', '.join(self.muscle_states) or 'none'}")
            state[2 * n + self.muscle_states.index(name)] = _checked("state", name, value, _MUSCLE_STATE)
        return state

    # -- evaluation --------------------------------------------------------------------

    def _call(self, function: str, *arguments, parameters=None):
        if function not in self.functions:
            raise ModelError(f"model '{self.name}' has no function '{function}'")
        args = [np.asarray(a, dtype=float) for a in arguments]
        if self.takes_parameters:
            args.append(self.parameter_vector() if parameters is None else np.asarray(parameters, dtype=float))
        elif parameters is not None:
            raise ModelError("this build folded its parameters; it takes none")
        result = self.functions[function](*args)
        if isinstance(result, (list, tuple)):
            return tuple(np.array(r) for r in result)
        return np.array(result)

    def forward_dynamics(self, x, r=None, parameters=None) -> np.ndarray:
        """ẋ = [u; u̇] at state ``x`` with inputs ``r`` (zeros by default)."""
        r = np.zeros(len(self.inputs)) if r is None else r
        return self._call("forward_dynamics", x, r, parameters=parameters).ravel()

    def mass_matrix(self, x, parameters=None) -> np.ndarray:
        return self._call("mass_matrix", x, parameters=parameters)

    def forcing(self, x, r=None, parameters=None) -> np.ndarray:
        r = np.zeros(len(self.inputs)) if r is None else r
        return self._call("forcing", x, r, parameters=parameters).ravel()

    def generalized_forces(self, x, r=None, parameters=None) -> ForcesBySource:
        """The forcing at state ``x`` with inputs ``r`` (zeros by default), by source."""
        r = np.zeros(len(self.inputs)) if r is None else r
        gravity, velocity, muscles, limits, inputs = self._call("generalized_forces", x, r, parameters=parameters)
        by_muscle = {name: np.asarray(muscles[:, k]).ravel() for k, name in enumerate(self.muscles)}
        return ForcesBySource(gravity=gravity.ravel(), velocity_products=velocity.ravel(),
                              muscles=MappingProxyType(by_muscle), joint_limits=limits.ravel(), inputs=inputs.ravel())

    def energy(self, x, parameters=None) -> tuple[float, float]:
        kinetic, potential = self._call("energy", x, parameters=parameters)
        return float(kinetic.item()), float(potential.item())

    def point(self, name: str, x, parameters=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position (m), velocity (m/s) and Jacobian (m/rad) of named point ``name``."""
        if name not in self.points:
            raise ModelError(f"model '{self.name}' has no point '{name}'; points: {', '.join(self.points) or 'none'}")
        position, velocity, jacobian = self._call(f"point_{name}", x, parameters=parameters)
        return position.ravel(), velocity.ravel(), jacobian

    def muscle_schema(self, name: str) -> OutputSchema:
        """The output schema of muscle ``name``: which output is each moment arm, torque, force."""
        self._check_muscle(name)
        return OutputSchema.from_names(self.muscles[name], self.coordinates, self.muscle_units.get(name))

    def _check_muscle(self, name: str) -> None:
        if name not in self.muscles:
            raise ModelError(f"model '{self.name}' has no muscle '{name}'; muscles: {', '.join(self.muscles) or 'none'}")

    def muscle(self, name: str, x, r=None, parameters=None) -> dict[str, float]:
        """Outputs of muscle ``name`` at state ``x`` by name (SI units; :meth:`muscle_schema`)."""
        self._check_muscle(name)
        r = np.zeros(len(self.inputs)) if r is None else r
        values = self._call(f"muscle_{name}", x, r, parameters=parameters)
        return {key: float(np.asarray(v).item()) for key, v in zip(self.muscles[name], values)}

    def tendon_equilibrium(self, x, r=None, parameters=None, tolerance: float = 1e-12) -> np.ndarray:
        """``x`` with every compliant tendon's fascicle length solved for static equilibrium
        (tendon force = fascicle force at zero fascicle velocity) and those velocities zeroed.

        Newton's method (CasADi rootfinder) from the lengths in ``x``; a muscle without
        equilibrium raises :class:`~nmsgen.errors.ModelError` naming it.
        """
        state = np.array(x, dtype=float)
        indices = list(self.equilibrium_states)
        if not indices:
            return state
        for index in indices:
            if self.state_names[index + 1:index + 2] == (f"{self.state_names[index].rpartition('.')[0]}.fascicle_velocity",):
                state[index + 1] = 0.0  # a fascicle velocity state follows its length (Brown–Scott–Loeb)
        r = np.zeros(len(self.inputs)) if r is None else np.asarray(r, float)
        unknown = ca.MX.sym("lengths", len(indices))
        fixed = ca.MX.sym("state", self.n_states)
        full = ca.vertcat(*[unknown[indices.index(i)] if i in indices else fixed[i] for i in range(self.n_states)])
        extra = [self.parameter_vector() if parameters is None else np.asarray(parameters, float)] \
            if self.takes_parameters else []
        residual = self.functions["tendon_equilibrium"](full, r, *extra)
        scale = 1.0 / max(1.0, float(np.abs(np.asarray(self.functions["tendon_equilibrium"](state, r, *extra))).max()))
        problem = ca.Function("equilibrium", [unknown, fixed], [residual * scale])
        # From a slack tendon with the fascicle at L0 the residual is nearly flat, so Newton's full
        # step can leave the domain (a negative fascicle length stretches the tendon until its
        # exp overflows); the line search rejects such trial points and halves the step. Their
        # "Inf detected" warnings are therefore noise; a real failure is caught by the check below.
        solver = ca.rootfinder("tendon_equilibrium", "newton", problem,
                               {"abstol": tolerance, "max_iter": 100, "error_on_fail": False,
                                "show_eval_warnings": False})
        solved = state.copy()
        solved[indices] = np.array(solver(state[indices], state)).ravel()
        check = np.abs(np.asarray(self.functions["tendon_equilibrium"](solved, r, *extra))).ravel()
        bad = [self.muscle_states[i - 2 * self.n_coordinates] for i, c in zip(indices, check)
               if not np.isfinite(c) or c > 1e-6]
        if bad:
            raise ModelError(f"no tendon equilibrium found for {', '.join(bad)} at this state")
        return solved


def _checked(kind: str, name: str, value, rule: Rule) -> float:
    """``value`` as a float if it obeys ``rule``; otherwise a :class:`ValueRuleError` naming it."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{kind} {name}: must be a number, got {value!r:.60}") from None
    problem = rule.problem(number)
    if problem:
        raise ValueRuleError(kind, name, number, problem)
    return number
