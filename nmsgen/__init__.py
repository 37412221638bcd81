"""nmsgen: a symbolic-to-numeric compiler for neuromusculoskeletal models.

Pipeline: spec file → :mod:`nmsgen.spec` (validated, immutable) → :mod:`nmsgen.symbolic_model`
(Kane's method in SymPy) → :mod:`nmsgen.codegen` (a generated Python module from
``templates/``) → :mod:`nmsgen.compiled` (CasADi functions) → :mod:`nmsgen.simulate` and the
studies in :mod:`nmsgen.studies`. Conventions: :mod:`nmsgen.conventions`.
"""
from .errors import ModelError, NmsgenError, SpecError, ToolchainError
from .spec import Spec, load_spec, parse_spec
from .symbolic_model import SymbolicModel, derive, load

__all__ = [
    "ModelError", "NmsgenError", "SpecError", "ToolchainError",
    "Spec", "load_spec", "parse_spec", "SymbolicModel", "derive", "load",
]
__version__ = "0.1.0"
