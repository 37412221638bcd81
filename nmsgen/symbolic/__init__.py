"""Stage 2: the symbolic model of a validated spec — equations of motion as SymPy expressions.

:func:`derive` is the one entry point: it picks a derivation from :data:`DERIVATIONS` by
:func:`nmsgen.symbolic.derivation_kind` and checks the result at the spec's initial state.

* ``planar`` (:mod:`.planar`): Kane's method term by term (:mod:`.kane`, the readable M and f)
  plus the recursive evaluation program (:mod:`.recursive`) code generation emits;
* ``spatial`` (:mod:`.spatial`): SymPy's ``KanesMethod`` for models that leave the x–y plane.

Both build the same record (:mod:`.model`) and take their generalized forces (joint and limit
torques, muscles' r F) from one module (:mod:`.forces`). A new derivation is one module with a
``derive_<kind>(spec) -> SymbolicModel`` function and one entry in :data:`DERIVATIONS`.
"""
from __future__ import annotations

from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

from ..spec import Spec, load_spec
from .massless import check_massless_segments
from .model import PointKinematics, SymbolicModel, check_initial_state
from .planar import derive_planar
from .spatial import derive_spatial

#: The derivations by kind: each takes a validated spec and returns its (unchecked) model.
DERIVATIONS: Mapping[str, Callable[[Spec], SymbolicModel]] = MappingProxyType({
    "planar": derive_planar,
    "spatial": derive_spatial,
})


def derivation_kind(spec: Spec) -> str:
    """The key of :data:`DERIVATIONS` that derives ``spec``: ``"spatial"`` as soon as the model
    leaves the x–y plane (``spec.spatial``), else ``"planar"``."""
    return "spatial" if spec.spatial else "planar"


def derive(spec: Spec) -> SymbolicModel:
    """Derive the equations of motion of ``spec`` by Kane's method (the derivation of
    :func:`nmsgen.symbolic.derivation_kind`).

    The result is checked at the spec's initial state: a singular mass matrix or a non-finite
    derivative raises :class:`~nmsgen.errors.SpecError` naming the likely field (a model with
    massless segments also at random states: :mod:`.massless`)."""
    model = DERIVATIONS[derivation_kind(spec)](spec)
    check_massless_segments(model)
    check_initial_state(model)
    return model


def load(path: str | Path) -> SymbolicModel:
    """Read, validate and derive the model in spec file ``path``."""
    return derive(load_spec(path))


__all__ = ["DERIVATIONS", "PointKinematics", "SymbolicModel", "derivation_kind", "derive", "load"]
