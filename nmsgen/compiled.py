"""Stage 4: a compiled model — CasADi functions from a generated module, plus names and defaults.

``CompiledModel`` is immutable (like MuJoCo's mjModel); simulation state is plain NumPy arrays.
Functions (``model.functions[name]``), each a ``casadi.Function``:

* ``forward_dynamics(x, r[, p]) -> xdot`` with ``x = [q; u]``;
* ``mass_matrix(x[, p]) -> M`` and ``forcing(x, r[, p]) -> f`` (``M u̇ = f``);
* ``energy(x[, p]) -> (kinetic, potential)`` (J);
* ``point_<name>(x[, p]) -> (position, velocity, jacobian)`` (m, m/s, m/rad).

The ``p`` input is absent when parameters were folded into the expressions at build time.
Units and signs: :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

import types
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from .errors import ModelError


@dataclass(frozen=True)
class CompiledModel:
    """CasADi functions of one model with the names and defaults needed to call them."""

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
        return cls(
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
        )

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
        return 2 * len(self.coordinates)

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(f"{c}.angle" for c in self.coordinates) + tuple(f"{c}.speed" for c in self.coordinates)

    @property
    def takes_parameters(self) -> bool:
        return self.folded_parameters is None

    def parameter_vector(self, overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """Default parameter values with ``overrides`` (by name) applied."""
        values = np.array(self.parameter_defaults if self.folded_parameters is None else self.folded_parameters)
        for name, value in (overrides or {}).items():
            if name not in self.parameters:
                raise ModelError(f"model '{self.name}' has no parameter '{name}'; "
                                 f"parameters: {', '.join(self.parameters)}")
            if self.folded_parameters is not None:
                raise ModelError(f"parameter '{name}' was folded into this build; compile without folding to set it")
            values[self.parameters.index(name)] = float(value)
        return values

    def input_vector(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """An input vector r: zero except for ``values`` (by input name)."""
        vector = np.zeros(len(self.inputs))
        for name, value in (values or {}).items():
            vector[self.input_index(name)] = float(value)
        return vector

    def input_index(self, name: str) -> int:
        if name not in self.inputs:
            raise ModelError(f"model '{self.name}' has no input '{name}'; inputs: {', '.join(self.inputs)}")
        return self.inputs.index(name)

    def state_vector(self, angles: Mapping[str, float] | None = None,
                     speeds: Mapping[str, float] | None = None) -> np.ndarray:
        """The initial state with some joint angles (rad) and speeds (rad/s) replaced by name."""
        state = np.array(self.initial_state, dtype=float)
        n = self.n_coordinates
        for offset, values in ((0, angles or {}), (n, speeds or {})):
            for name, value in values.items():
                if name not in self.coordinates:
                    raise ModelError(f"model '{self.name}' has no joint '{name}'; joints: {', '.join(self.coordinates)}")
                state[offset + self.coordinates.index(name)] = float(value)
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

    def energy(self, x, parameters=None) -> tuple[float, float]:
        kinetic, potential = self._call("energy", x, parameters=parameters)
        return float(kinetic.item()), float(potential.item())

    def point(self, name: str, x, parameters=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position (m), velocity (m/s) and Jacobian (m/rad) of named point ``name``."""
        if name not in self.points:
            raise ModelError(f"model '{self.name}' has no point '{name}'; points: {', '.join(self.points) or 'none'}")
        position, velocity, jacobian = self._call(f"point_{name}", x, parameters=parameters)
        return position.ravel(), velocity.ravel(), jacobian

    def simulate(self, duration: float, output_step: float, **options):
        """Integrate; see :func:`nmsgen.simulate.simulate` for the options."""
        from .simulate import simulate

        return simulate(self, duration, output_step, **options)
