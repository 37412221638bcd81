"""Optional stage 4b: a compiled model's CasADi functions as C, built with the system compiler.

The C source comes from CasADi's code generator; the shared library is cached under a name
derived from the SHA-256 of that source and the compiler flags, so an unchanged model is
compiled once. The result is the same :class:`CompiledModel` with each function replaced by a
``casadi.external`` loaded from the library. Without a C compiler this raises
:class:`~nmsgen.errors.ToolchainError`.
"""
from __future__ import annotations

import dataclasses
import hashlib
import os
import shutil
import subprocess
from pathlib import Path
from types import MappingProxyType

import casadi as ca

from .compiled import CompiledModel
from .errors import ToolchainError

DEFAULT_FLAGS = ("-O3", "-fPIC", "-shared", "-march=native")


def default_cache_directory() -> Path:
    """``$NMSGEN_CACHE`` or ``~/.cache/nmsgen``."""
    return Path(os.environ.get("NMSGEN_CACHE", Path.home() / ".cache" / "nmsgen"))


def find_compiler() -> str:
    """The C compiler: ``$CC`` or the first of cc, gcc, clang on PATH."""
    candidates = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc", "clang"]
    for candidate in candidates:
        path = shutil.which(candidate)
        if path:
            return path
    raise ToolchainError(
        f"no C compiler found (looked for {', '.join(candidates)}); install gcc or set CC, "
        "or use the model without C code generation"
    )


def c_source(functions: dict[str, ca.Function], name: str) -> str:
    """The C source of ``functions`` (deterministic for given functions)."""
    generator = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for key in sorted(functions):
        generator.add(functions[key])
    return generator.dump()


def build_library(functions: dict[str, ca.Function], name: str, cache_directory: str | Path | None = None,
                  flags: tuple[str, ...] = DEFAULT_FLAGS) -> dict[str, ca.Function]:
    """C-compiled equivalents of ``functions`` (each a ``casadi.external``), cached by the hash of
    their source and the flags; the keys must be the functions' own names."""
    compiler = find_compiler()
    source = c_source(functions, name)
    digest = hashlib.sha256((source + "\0" + " ".join(flags)).encode()).hexdigest()[:20]
    directory = Path(cache_directory) if cache_directory is not None else default_cache_directory()
    directory.mkdir(parents=True, exist_ok=True)
    library = directory / f"{name}_{digest}.so"
    if not library.is_file():
        source_path = directory / f"{name}_{digest}.c"
        source_path.write_text(source, encoding="utf-8")
        partial = library.with_suffix(f".{os.getpid()}.tmp")
        command = [compiler, *flags, str(source_path), "-o", str(partial), "-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise ToolchainError(f"C compilation failed ({' '.join(command)}):\n{result.stderr[-2000:]}")
        partial.replace(library)
    return {key: ca.external(function.name(), str(library)) for key, function in functions.items()}


def compile_c(model: CompiledModel, cache_directory: str | Path | None = None,
              flags: tuple[str, ...] = DEFAULT_FLAGS) -> CompiledModel:
    """``model`` with its functions replaced by C-compiled equivalents (cached by content hash)."""
    functions = build_library(dict(model.functions), f"nmsgen_{model.name}", cache_directory, flags)
    return dataclasses.replace(model, functions=MappingProxyType(functions))
