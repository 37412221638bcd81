"""A trajectory as a table of named columns, each with its unit (the CSV's and the .sto's columns).

Columns, in order: ``time[s]``; the states (``<coordinate>.angle[rad]``,
``<coordinate>.speed[rad/s]``, a translation's ``<coordinate>.position[m]`` and ``.speed[m/s]``,
the muscle states ``<muscle>.<state>[unit]``); the inputs (``<joint>.torque[N*m]``, ``<force>.x[N]``, ``<muscle>.activation[1]``, ...); every muscle's outputs
(``<muscle>.<output>[unit]``, the units its model's output schema declares); the named points'
world positions (``<point>.x[m]``, ``.y``, and ``.z`` in spatial models). A header is
``name[unit]``: SI units written in ASCII, a product with ``*`` (``N*m``), ``1`` for a
dimensionless quantity. A muscle output that is also a state or an input (a compliant tendon's
fascicle length, an input activation) is not repeated. Units of muscle states are known by their
quantity name (:data:`nmsgen.units.STATE_UNITS`); an unknown one is written ``?``. The header and
unit rules are :mod:`nmsgen.units` (shared with the optimal-control solutions).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import ModelError
from ..simulate import Trajectory
from ..units import coordinate_units, header, input_unit, state_unit


@dataclass(frozen=True)
class Column:
    """One column: the quantity's ``name`` (``elbow.angle``), its ``unit`` as written in the
    header (``rad``) and its ``values`` over time (T,)."""

    name: str
    unit: str
    values: np.ndarray

    @property
    def header(self) -> str:
        return header(self.name, self.unit)


def trajectory_columns(trajectory: Trajectory) -> tuple[Column, ...]:
    """The columns of ``trajectory`` (see the module's docstring)."""
    model = trajectory.model
    units = coordinate_units(model.state_names)
    columns = [Column("time", "s", np.asarray(trajectory.time))]
    columns += [Column(name, state_unit(name, units), trajectory.states[:, k])
                for k, name in enumerate(model.state_names)]
    inputs = trajectory.input_values
    columns += [Column(name, input_unit(name, model.coordinates), inputs[:, k]) for k, name in enumerate(model.inputs)]
    taken = {c.name for c in columns}
    for muscle, values in trajectory.muscle_outputs.items():
        schema = model.muscle_schema(muscle)
        for output in schema.outputs:
            name = f"{muscle}.{output.name}"
            if name not in taken:
                columns.append(Column(name, output.unit, values[output.name]))
                taken.add(name)
    for point, path in trajectory.point_paths.items():
        for axis, values in zip("xyz", path.T):
            name = f"{point}.{axis}"
            if name in taken:
                raise ModelError(f"model '{model.name}': point column {name} is also an input or state column")
            columns.append(Column(name, "m", values))
            taken.add(name)
    return tuple(columns)


def column_matrix(columns: Sequence[Column]) -> np.ndarray:
    """The columns' values side by side, shape (T, number of columns)."""
    return np.column_stack([c.values for c in columns])
