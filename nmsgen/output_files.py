"""Writing outputs safely: atomically, and never over a file nmsgen did not write.

Every directory nmsgen writes into holds a small manifest, ``.nmsgen-manifest.json``, with the
SHA-256 of each file nmsgen wrote there. A file at an output path may be replaced only if the
manifest lists it with its current digest (nmsgen wrote it and nobody edited it since), if it
already holds exactly the new bytes, or with ``force``. Files are written to a temporary name in
the same directory and renamed into place (``os.replace``), so a reader or a kill never sees half
a file. A whole run (``reproduce``) is written into a temporary sibling directory and moved into
place as one, replacing an older nmsgen run only when that run is complete and unedited.

Temporary directories are named after the writer (``.<name>.nmsgen-new-<host>-<pid>-<random>``,
likewise ``-old-`` and ``.nmsgen-staging-``): one left behind by a writer that was killed
(SIGKILL cannot be caught) is removed by the next write into the same place once that process is
gone (:func:`remove_stale`); a previous run it had moved aside is put back first.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import socket
import sys
import tempfile
from pathlib import Path
from typing import Iterator

from .errors import OutputError
from .version import __version__

MANIFEST = ".nmsgen-manifest.json"


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _note(message: str) -> None:
    print(f"nmsgen: {message}", file=sys.stderr)


def read_manifest(directory: Path) -> dict[str, str]:
    """File name (relative to ``directory``, with ``/``) -> SHA-256 of what nmsgen wrote; empty
    when the directory has no readable manifest."""
    try:
        data = json.loads((directory / MANIFEST).read_text(encoding="utf-8"))
        files = data["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return {}
    return {str(k): str(v) for k, v in files.items()} if isinstance(files, dict) else {}


def _write_manifest(directory: Path, files: dict[str, str]) -> None:
    text = json.dumps({"nmsgen": __version__, "files": dict(sorted(files.items()))}, indent=1) + "\n"
    _replace_atomically(directory / MANIFEST, text.encode("utf-8"))


def _replace_atomically(path: Path, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, flush it to disk, rename it over ``path``."""
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


@contextlib.contextmanager
def _writing(option: str, path: Path) -> Iterator[None]:
    """An operating-system error while writing ``path`` (a read-only or full file system, a
    directory that refuses files) as one :class:`nmsgen.errors.OutputError` naming the option."""
    try:
        yield
    except OSError as error:
        raise OutputError(f"{option} {path}: cannot write ({error.strerror or error})") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def _check_parent(path: Path, option: str) -> None:
    """The directory that will hold ``path`` exists or can be created, and is writable."""
    parent = path.parent
    existing = _nearest_existing(parent)
    if not existing.is_dir():
        raise OutputError(f"{option} {path}: {existing} is not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {path}: cannot write in {existing} (permission denied)")
    try:  # access() passes where a file cannot be made (/proc, for root too): try one, before any work
        tempfile.TemporaryFile(dir=existing).close()
    except OSError as error:
        raise OutputError(f"{option} {path}: cannot write in {existing} ({error.strerror or error})") from None


def owned_by_nmsgen(path: Path) -> bool:
    """``path`` is listed in its directory's manifest with its current contents."""
    recorded = read_manifest(path.parent).get(path.name)
    return recorded is not None and path.is_file() and _digest(path) == recorded


def check_file_target(path: str | Path, option: str, force: bool = False, data: bytes | None = None) -> Path:
    """Check, before any work, that nmsgen may write the file ``path`` (given as ``option``);
    return it as a ``Path``. Refuses a directory, a symbolic link, an unwritable directory and a
    file nmsgen did not write (unless ``force``, or the file already holds exactly ``data``)."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{option} {path}: is a directory (give a file name)")
    if path.is_symlink():
        raise OutputError(f"{option} {path}: is a symbolic link; nmsgen does not write through links")
    _check_parent(path, option)
    if data is not None and path.is_file() and path.read_bytes() == data:
        return path
    if path.exists() and not force and not owned_by_nmsgen(path):
        raise OutputError(f"{option} {path}: the file exists and was not written by nmsgen (or was edited "
                          f"since); use --force to overwrite it")
    return path


def write_file(path: str | Path, data: bytes | str, option: str = "-o", force: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically and record it in the directory's manifest; say on
    stderr when an older file is replaced. Raises :class:`nmsgen.errors.OutputError` (see :func:`check_file_target`)."""
    data = data.encode("utf-8") if isinstance(data, str) else data
    path = check_file_target(path, option, force, data)
    existed = path.exists()
    unchanged = existed and path.read_bytes() == data
    with _writing(option, path):
        path.parent.mkdir(parents=True, exist_ok=True)
        if not unchanged:
            _replace_atomically(path, data)
        files = read_manifest(path.parent)
        files[path.name] = hashlib.sha256(data).hexdigest()
        _write_manifest(path.parent, files)
    if unchanged:
        _note(f"{path} is unchanged")
    elif existed:
        _note(f"replaced {path}")
    return path


def publish_files(staging: Path, directory: str | Path, option: str = "-o", force: bool = False) -> list[Path]:
    """Move every file of ``staging`` into ``directory`` (each atomically, after checking all of
    them), record them in its manifest and return their new paths, sorted."""
    directory = Path(directory)
    names = sorted(p.name for p in staging.iterdir() if p.is_file())
    targets = [check_file_target(directory / name, option, force) for name in names]
    with _writing(option, directory):
        directory.mkdir(parents=True, exist_ok=True)
        files = read_manifest(directory)
        for name, target in zip(names, targets):
            existed = target.exists()
            files[name] = _digest(staging / name)
            os.replace(staging / name, target)
            if existed:
                _note(f"replaced {target}")
        _write_manifest(directory, files)
    return targets


@contextlib.contextmanager
def staged_files(directory: str | Path, option: str = "-o", force: bool = False) -> Iterator[Path]:
    """A temporary directory beside ``directory`` to write files into; on success they are
    moved into ``directory`` by :func:`publish_files`; on an error it is removed."""
    directory = Path(directory)
    check_directory_target(directory, option, whole_run=False)
    parent = directory if directory.is_dir() else _nearest_existing(directory.parent)
    remove_stale(parent, "")
    staging = Path(tempfile.mkdtemp(prefix=_temporary_prefix("", "staging"), dir=parent))
    try:
        yield staging
        publish_files(staging, directory, option, force)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _run_problems(directory: Path) -> list[str]:
    """What keeps ``directory`` from being an unedited nmsgen run: files it has that the manifest
    does not list with their contents (and listed files now missing)."""
    recorded = read_manifest(directory)
    present = {p.relative_to(directory).as_posix(): p for p in directory.rglob("*")
               if p.is_file() or p.is_symlink()}
    present.pop(MANIFEST, None)
    problems = [f"{name} (not written by nmsgen)" for name in sorted(present) if name not in recorded]
    problems += [f"{name} (edited)" for name in sorted(present)
                 if name in recorded and (present[name].is_symlink() or _digest(present[name]) != recorded[name])]
    problems += [f"{name} (missing)" for name in sorted(recorded) if name not in present]
    return problems


def _protected(directory: Path) -> bool:
    """The current directory, one of its ancestors, the home directory or the root: never replaced."""
    resolved = directory.resolve()
    cwd = Path.cwd().resolve()
    return resolved == Path.home().resolve() or resolved == Path(resolved.anchor) or resolved in (cwd, *cwd.parents)


def check_directory_target(directory: str | Path, option: str = "-o", whole_run: bool = True,
                           force: bool = False) -> Path:
    """Check, before any work, that nmsgen may write into (``whole_run=False``) or replace
    (``whole_run=True``) the directory ``directory``. A run replaces only an empty directory or a
    complete, unedited nmsgen run, or anything but a protected directory with ``force``."""
    directory = Path(directory)
    if directory.is_symlink():
        raise OutputError(f"{option} {directory}: is a symbolic link; nmsgen does not write through links")
    if directory.exists() and not directory.is_dir():
        raise OutputError(f"{option} {directory}: exists and is not a directory")
    _check_parent(directory / "_", option)
    if whole_run:
        _check_parent(directory, option)  # the run is written beside it, then renamed
    if whole_run and directory.is_dir() and any(directory.iterdir()):
        if _protected(directory):
            raise OutputError(f"{option} {directory}: is the current, home or root directory or one above the "
                              f"current one; give a directory for this run's outputs")
        problems = _run_problems(directory)
        if problems and not force:
            shown = ", ".join(problems[:3]) + (f" and {len(problems) - 3} more" if len(problems) > 3 else "")
            raise OutputError(f"{option} {directory}: the directory holds files that are not an unedited nmsgen "
                              f"run ({shown}); use another directory or --force to replace it")
    return directory


def _record_run(staging: Path) -> int:
    """Write the manifest of every file under ``staging``; return how many there are."""
    files = {p.relative_to(staging).as_posix(): _digest(p) for p in sorted(staging.rglob("*"))
             if p.is_file() and p.name != MANIFEST}
    _write_manifest(staging, files)
    return len(files)


@contextlib.contextmanager
def staged_run(directory: str | Path, option: str = "-o", force: bool = False) -> Iterator[Path]:
    """A temporary directory beside ``directory`` for a whole run. On success it replaces
    ``directory`` (an older run is moved aside, then deleted; what is replaced is said on stderr);
    on an error or a kill the old directory is left as it was and the temporary one removed."""
    directory = Path(directory)
    check_directory_target(directory, option, whole_run=True, force=force)
    directory.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(directory.parent, directory.name)
    staging = Path(tempfile.mkdtemp(prefix=_temporary_prefix(directory.name, "new"), dir=directory.parent))
    os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it private; the run is an ordinary directory
    try:
        yield staging
        count = _record_run(staging)
        check_directory_target(directory, option, whole_run=True, force=force)  # again: the run took a while
        _swap_in(staging, directory, count)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _swap_in(staging: Path, directory: Path, count: int) -> None:
    if not directory.exists():
        os.rename(staging, directory)
        return
    old = Path(tempfile.mkdtemp(prefix=_temporary_prefix(directory.name, "old"), dir=directory.parent))
    replaced = sum(1 for p in directory.rglob("*") if p.is_file() and p.name != MANIFEST)
    os.rename(directory, old / directory.name)
    try:
        os.rename(staging, directory)
    except BaseException:
        os.rename(old / directory.name, directory)
        raise
    shutil.rmtree(old, ignore_errors=True)
    if replaced:
        _note(f"replaced the previous run in {directory} ({replaced} files) with this one ({count} files)")


def _temporary_prefix(name: str, kind: str) -> str:
    """The start of the name of this process's temporary directory of ``kind`` for the run directory
    ``name`` (``""`` for staged files); mkdtemp adds a random part."""
    owner = f"{socket.gethostname()}-{os.getpid()}"
    return f".{name}.nmsgen-{kind}-{owner}-" if name else f".nmsgen-{kind}-{owner}-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale(parent: Path, name: str) -> list[Path]:
    """Remove the temporary directories for ``name`` in ``parent`` (``name=""``: staged files)
    left by writers on this host that are no longer running; a previous run moved aside and not
    replaced (the writer was killed between the two renames) is first moved back to
    ``parent / name``. Returns what was removed. Directories of running writers, of other hosts
    and of older nmsgen versions (no pid in the name) are left alone."""
    start = re.escape(f".{name}.") + "nmsgen-(new|old)-" if name else r"\.nmsgen-(staging)-"
    pattern = re.compile(start + re.escape(socket.gethostname()) + r"-(\d+)-[^/]*")
    removed = []
    with contextlib.suppress(OSError):
        for entry in sorted(parent.iterdir()):
            match = pattern.fullmatch(entry.name)
            if not match or not entry.is_dir() or entry.is_symlink() or _alive(int(match.group(2))):
                continue
            moved_aside = entry / name
            if match.group(1) == "old" and name and moved_aside.is_dir() and not (parent / name).exists():
                os.rename(moved_aside, parent / name)
                _note(f"restored {parent / name}, moved aside by a writer that was killed")
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed
