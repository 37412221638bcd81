"""Optional stage 4b: a compiled model's CasADi functions as C, built with the system compiler.

The C source comes from CasADi's code generator and is compiled into a shared library; the
result is the same :class:`nmsgen.compiled.CompiledModel` with each function replaced by a ``casadi.external``
loaded from the library. Without a C compiler this raises :class:`~nmsgen.errors.ToolchainError`.
POSIX only (``fcntl`` locks, ``O_NOFOLLOW``).

The cache
---------
Libraries are cached in one flat directory, ``$NMSGEN_CACHE`` or ``~/.cache/nmsgen``. An entry
``<name>_<key>`` has four files: ``.c`` (the source, kept for reading; never read back),
``.so`` (the library), ``.so.sha256`` (its SHA-256 in ``sha256sum`` format) and ``.lock``. The
key hashes the source, the flags and :func:`machine_identity` (CPU architecture and the CPU
model and feature flags from ``/proc/cpuinfo``, because of ``-march=native``; the compiler's
path and ``--version``; the casadi version), so a home directory shared between machines keeps
one library per machine.

* Concurrency: an entry is checked, built and loaded while holding an exclusive ``flock`` on its
  ``.lock`` file. A build runs in a fresh private directory inside the cache and its files are
  moved into place with ``os.replace``: no file at an entry's path is ever written in place, and
  a killed build leaves nothing half-written under an entry's name.
* Trust: a new cache directory is created 0700. A cache directory, or an entry's ``.so``,
  ``.so.sha256`` or ``.lock``, that is owned by another user or writable by group or others is
  refused with :class:`~nmsgen.errors.CacheError`, as is a symbolic link at one of those entry
  paths (they are opened with ``O_NOFOLLOW``; the cache directory itself may be a link, and its
  target is checked). A library is loaded only if its SHA-256 equals the recorded one; a
  library without a record, or a truncated or different one, is rebuilt with a
  ``RuntimeWarning``. The ``.c`` is only ever replaced, so a link there is replaced, never
  followed.
* An unusable cache directory (it cannot be created, is not a directory, or cannot be written)
  is a :class:`~nmsgen.errors.CacheError` naming it; there is no silent fallback to another
  directory: set ``NMSGEN_CACHE`` to a private writable one.

Between the digest check and ``dlopen`` the library could be swapped only by the owner of the
private directory (or root), who could as well change nmsgen itself.
"""
from __future__ import annotations

import contextlib
import dataclasses
import errno
import fcntl
import functools
import hashlib
import os
import platform
import re
import shutil
import stat
import subprocess
import tempfile
import warnings
from pathlib import Path
from types import MappingProxyType
from typing import Iterator

import casadi as ca

from .compiled import CompiledModel
from .errors import CacheError, ModelError, ToolchainError

DEFAULT_FLAGS = ("-O3", "-fPIC", "-shared", "-march=native")

# /proc/cpuinfo keys that identify what -march=native compiles for (x86, ARM, POWER, RISC-V);
# clock speed, microcode and bogomips are left out so they do not invalidate the cache.
_CPU_KEYS = frozenset({"vendor_id", "cpu family", "model", "model name", "flags", "Features",
                       "CPU implementer", "CPU architecture", "CPU variant", "CPU part", "cpu", "isa"})
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,199}")
_RECORD = re.compile(r"([0-9a-f]{64})  (\S+)\n?")
_RECORD_LIMIT = 4096  # bytes: a digest record is one short line
_NOT_BUILT = "is not built yet"


def default_cache_directory() -> Path:
    """``$NMSGEN_CACHE`` (if set and not empty) or ``~/.cache/nmsgen``."""
    if os.environ.get("NMSGEN_CACHE"):
        return Path(os.environ["NMSGEN_CACHE"])
    try:
        return Path.home() / ".cache" / "nmsgen"
    except RuntimeError:
        raise CacheError("no home directory for the C cache; set NMSGEN_CACHE to a private directory") from None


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


@functools.lru_cache(maxsize=None)
def cpu_identity() -> str:
    """The CPU architecture and, where ``/proc/cpuinfo`` exists, its model and feature lines."""
    lines = {f"machine: {platform.machine()}", f"processor: {platform.processor()}"}
    try:
        text = Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace")
    except OSError:
        text = ""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() in _CPU_KEYS:
            lines.add(f"{key.strip()}: {value.strip()}")
    return "\n".join(sorted(lines))


@functools.lru_cache(maxsize=None)
def compiler_identity(compiler: str) -> str:
    """The compiler's resolved path and its ``--version`` output (the path alone if that fails)."""
    path = os.path.realpath(compiler)
    try:
        result = subprocess.run([compiler, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return path
    return f"{path}\n{result.stdout.strip()}"


def machine_identity(compiler: str) -> str:
    """What a library built here depends on besides its source and flags: CPU, compiler, casadi."""
    return f"{cpu_identity()}\n{compiler_identity(compiler)}\ncasadi {ca.__version__}"


def cache_key(source: str, flags: tuple[str, ...], identity: str) -> str:
    """The hex key of a cache entry: SHA-256 of the source, the flags and the machine identity."""
    text = "\0".join([source, " ".join(flags), identity])
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def c_source(functions: dict[str, ca.Function], name: str) -> str:
    """The C source of ``functions`` (deterministic for given functions)."""
    generator = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for key in sorted(functions):
        generator.add(functions[key])
    return generator.dump()


def _shown(path: Path | str) -> str:
    """``path`` for a one-line message (escaped if it holds newlines or other unprintables)."""
    text = str(path)
    return text if text.isprintable() else repr(text)[1:-1]


def _check_trusted(path: Path, status: os.stat_result, what: str) -> None:
    """Refuse ``path`` unless it is owned by this user and not writable by group or others."""
    if status.st_uid != os.geteuid():
        raise CacheError(f"{_shown(path)}: the {what} is owned by uid {status.st_uid}, not by this user "
                         f"(uid {os.geteuid()}); refusing to use it: remove it or set NMSGEN_CACHE")
    if status.st_mode & 0o022:
        raise CacheError(f"{_shown(path)}: the {what} is writable by group or others (mode "
                         f"{stat.S_IMODE(status.st_mode):o}); refusing to use it: run chmod go-w on it")


def trusted_cache_directory(path: str | Path | None = None) -> Path:
    """``path`` (default :func:`default_cache_directory`), created 0700 if missing, checked to be
    a directory owned by this user and not writable by group or others."""
    directory = Path(path) if path is not None else default_cache_directory()
    try:
        directory.mkdir(mode=0o700, parents=True)
    except FileExistsError:
        pass
    except OSError as error:
        raise CacheError(f"{_shown(directory)}: cannot create the C cache directory "
                         f"({error.strerror or error}); set NMSGEN_CACHE to a writable directory") from None
    try:
        status = directory.stat()
    except OSError as error:
        raise CacheError(f"{_shown(directory)}: cannot use the C cache directory ({error.strerror or error})") from None
    if not stat.S_ISDIR(status.st_mode):
        raise CacheError(f"{_shown(directory)}: the C cache path is not a directory; set NMSGEN_CACHE to a directory")
    _check_trusted(directory, status, "C cache directory")
    return directory


def _open_entry(path: Path, flags: int, what: str) -> int | None:
    """A descriptor of the entry file ``path`` (never through a link), checked like the directory;
    ``None`` if it does not exist and ``flags`` do not create it."""
    try:
        descriptor = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, 0o600)
    except FileNotFoundError:
        return None
    except OSError as error:
        if error.errno in (errno.ELOOP, errno.EMLINK):
            raise CacheError(f"{_shown(path)}: the {what} is a symbolic link; nmsgen never follows links "
                             "in its cache: remove it") from None
        raise CacheError(f"{_shown(path)}: cannot open the {what} ({error.strerror or error}); "
                         "set NMSGEN_CACHE to a writable directory") from None
    try:
        status = os.fstat(descriptor)
        if not stat.S_ISREG(status.st_mode):
            raise CacheError(f"{_shown(path)}: the {what} is not a regular file: remove it")
        _check_trusted(path, status, what)
    except BaseException:
        os.close(descriptor)
        raise
    return descriptor


def _file_digest(path: Path) -> str | None:
    """The SHA-256 (hex) of the library at ``path``; ``None`` if there is none."""
    descriptor = _open_entry(path, os.O_RDONLY, "cached library")
    if descriptor is None:
        return None
    digest = hashlib.sha256()
    with os.fdopen(descriptor, "rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _recorded_digest(record: Path, library: Path) -> str | None:
    """The SHA-256 recorded for ``library`` in ``record``; ``None`` if missing or malformed."""
    descriptor = _open_entry(record, os.O_RDONLY, "digest record")
    if descriptor is None:
        return None
    with os.fdopen(descriptor, "rb") as file:
        text = file.read(_RECORD_LIMIT).decode("ascii", errors="replace")
    match = _RECORD.fullmatch(text)
    return match.group(1) if match and match.group(2) == library.name else None


def _library_problem(library: Path, record: Path) -> str | None:
    """Why the cached ``library`` must not be loaded (``None``: it matches its record)."""
    actual = _file_digest(library)
    if actual is None:
        return _NOT_BUILT
    recorded = _recorded_digest(record, library)
    if recorded is None:
        return f"has no valid digest record ({record.name})"
    if recorded != actual:
        return f"does not match its recorded SHA-256 in {record.name} (truncated or replaced)"
    return None


@contextlib.contextmanager
def _entry_lock(path: Path) -> Iterator[None]:
    """Hold an exclusive ``flock`` on the lock file ``path`` (created 0600, never a link)."""
    descriptor = _open_entry(path, os.O_RDWR | os.O_CREAT, "lock file")
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX)
        yield
    finally:
        os.close(descriptor)


def _write_new(path: Path, data: bytes) -> None:
    """Write ``data`` to the new file ``path`` (0600; fails if anything, even a link, is there)."""
    descriptor = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600)
    with os.fdopen(descriptor, "wb") as file:
        file.write(data)


def _build(compiler: str, flags: tuple[str, ...], source: str, directory: Path, stem: str) -> None:
    """Compile ``source`` in a private temporary directory, record the library's SHA-256 and move
    ``<stem>.c``, ``<stem>.so.sha256`` and ``<stem>.so`` into ``directory`` (each by ``os.replace``)."""
    try:
        work = Path(tempfile.mkdtemp(prefix=f".{stem}.", suffix=".build", dir=directory))
    except OSError as error:
        raise CacheError(f"{_shown(directory)}: cannot write to the C cache directory "
                         f"({error.strerror or error}); set NMSGEN_CACHE to a writable directory") from None
    try:
        source_path, library = work / f"{stem}.c", work / f"{stem}.so"
        _write_new(source_path, source.encode("utf-8"))
        command = [compiler, *flags, str(source_path), "-o", str(library), "-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise ToolchainError(f"C compilation failed ({' '.join(command)}):\n{result.stderr[-2000:]}")
        if library.is_file():
            os.chmod(library, 0o700)
        digest = _file_digest(library)
        if digest is None:
            raise ToolchainError(f"C compilation wrote no library ({' '.join(command)})")
        _write_new(work / f"{stem}.so.sha256", f"{digest}  {stem}.so\n".encode("ascii"))
        for suffix in (".c", ".so.sha256", ".so"):
            os.replace(work / f"{stem}{suffix}", directory / f"{stem}{suffix}")
    finally:
        shutil.rmtree(work, ignore_errors=True)


def build_library(functions: dict[str, ca.Function], name: str, cache_directory: str | Path | None = None,
                  flags: tuple[str, ...] = DEFAULT_FLAGS) -> dict[str, ca.Function]:
    """C-compiled equivalents of ``functions`` (each a ``casadi.external``), cached by the hash of
    their source, the flags and the machine (see the module docstring); the keys must be the
    functions' own names. ``name`` must be a C identifier of at most 200 characters."""
    if not _NAME.fullmatch(name):
        raise ModelError(f"library name {name!r} is not a C identifier of at most 200 characters")
    compiler = find_compiler()
    source = c_source(functions, name)
    directory = trusted_cache_directory(cache_directory)
    stem = f"{name}_{cache_key(source, flags, machine_identity(compiler))}"
    library = directory / f"{stem}.so"
    with _entry_lock(directory / f"{stem}.lock"):
        problem = _library_problem(library, directory / f"{stem}.so.sha256")
        if problem is not None:
            if problem != _NOT_BUILT:
                warnings.warn(f"nmsgen: {_shown(library)} {problem}; rebuilding it", RuntimeWarning, stacklevel=2)
            _build(compiler, flags, source, directory, stem)
        return {key: ca.external(function.name(), str(library)) for key, function in functions.items()}


def compile_c(model: CompiledModel, cache_directory: str | Path | None = None,
              flags: tuple[str, ...] = DEFAULT_FLAGS) -> CompiledModel:
    """``model`` with its functions replaced by C-compiled equivalents (cached, see the module docstring)."""
    functions = build_library(dict(model.functions), f"nmsgen_{model.name}", cache_directory, flags)
    return dataclasses.replace(model, functions=MappingProxyType(functions))
