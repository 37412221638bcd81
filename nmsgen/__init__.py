"""nmsgen: a symbolic-to-numeric compiler for neuromusculoskeletal models.

Pipeline (:mod:`nmsgen.pipeline`): spec file → :mod:`nmsgen.spec` (validated, immutable) →
:mod:`nmsgen.symbolic` (Kane's method in SymPy) → :mod:`nmsgen.codegen` (a generated Python
module from ``templates/``) → :mod:`nmsgen.compiled` (CasADi functions; C via
:mod:`nmsgen.ccode`) → :mod:`nmsgen.simulate` → analyses and the studies in
:mod:`nmsgen.studies`. Conventions: :mod:`nmsgen.conventions`.

The public API: ``build(spec_or_path)`` runs the pipeline to a compiled model; ``parse_spec``,
``load_spec``, ``derive`` (or ``load`` = derive(load_spec(path))) and ``compile_model`` are its
stages; ``simulate(compiled, duration, output_step, ...)`` integrates. Note that
``nmsgen.simulate`` is that function: import the module's other names with
``from nmsgen.simulate import simulate_batch``.
"""
import importlib
import importlib.util
import sys
import types

from .errors import ModelError, NmsgenError, SpecError, ToolchainError
from .version import __version__

__all__ = [
    "ModelError", "NmsgenError", "SpecError", "ToolchainError",
    "Spec", "load_spec", "parse_spec", "SymbolicModel", "derive", "load",
    "build", "compile_model", "simulate", "__version__",
]

#: The public names that load their module (SymPy, CasADi) on first use, by module: ``import
#: nmsgen`` alone (as ``nmsgen --help`` does) loads neither.
_LAZY_NAMES = {"build": "pipeline", "compile_model": "pipeline", "simulate": "simulate", "Spec": "spec",
               "load_spec": "spec", "parse_spec": "spec", "SymbolicModel": "symbolic", "derive": "symbolic",
               "load": "symbolic"}


def __getattr__(name: str):
    """A public name of :data:`_LAZY_NAMES`, or a submodule (``nmsgen.models``), loaded on first use."""
    if name in _LAZY_NAMES:
        value = getattr(importlib.import_module(f"{__name__}.{_LAZY_NAMES[name]}"), name)
        globals()[name] = value
        return value
    if not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY_NAMES))


class _Package(types.ModuleType):
    """The package module: importing the submodule ``nmsgen.simulate`` binds its name here, as any
    submodule's; ``nmsgen.simulate`` stays the function, as it was when imported eagerly."""

    def __setattr__(self, name: str, value) -> None:
        if name == "simulate" and isinstance(value, types.ModuleType):
            value = value.simulate
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
