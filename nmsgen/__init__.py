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
from .errors import ModelError, NmsgenError, SpecError, ToolchainError
from .pipeline import build, compile_model
from .simulate import simulate
from .spec import Spec, load_spec, parse_spec
from .symbolic import SymbolicModel, derive, load
from .version import __version__

__all__ = [
    "ModelError", "NmsgenError", "SpecError", "ToolchainError",
    "Spec", "load_spec", "parse_spec", "SymbolicModel", "derive", "load",
    "build", "compile_model", "simulate", "__version__",
]
