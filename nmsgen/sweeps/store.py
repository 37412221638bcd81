"""A sweep's directory: ``results.zarr`` (the measure per run, the parameter table, the output
times; the spec digest and the request as attributes), ``sweep.json`` (a small manifest) and
``completed/`` (one marker per finished chunk, written atomically after its results, so a killed
sweep resumes where it stopped and never trusts a half-written chunk)."""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..compiled import CompiledModel
from ..simulate import output_times
from ..version import __version__
from .measures import measure
from .request import Sweep
from .table import SweepError

MANIFEST = "sweep.json"
RESULTS = "results.zarr"
COMPLETED = "completed"


def _write_atomically(path: Path, text: str) -> None:
    """``text`` to a temporary file beside ``path``, flushed, then renamed over ``path``."""
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def _marker(directory: Path, start: int, stop: int) -> Path:
    return directory / COMPLETED / f"{start:09d}-{stop:09d}.done"


def manifest(sweep: Sweep, model: CompiledModel) -> dict:
    """The sweep's record in ``sweep.json`` (and the Zarr group's attributes)."""
    return {"nmsgen": __version__, "model": model.name, "spec_file": sweep.spec_file, "spec_digest": sweep.digest,
            "table_digest": sweep.table.digest(), "request_digest": sweep.request_digest(),
            "runs": len(sweep.table), "chunks": len(sweep.chunks), "parameter_names": list(sweep.table.names),
            "state_names": list(model.state_names), "measure_description": measure(sweep.measure).description,
            "settings": sweep.settings()}


def check_directory(directory: Path, sweep: Sweep, force: bool) -> bool:
    """Whether ``directory`` holds this very sweep (to resume); refuses (:class:`nmsgen.sweeps.table.SweepError`, naming
    ``-o``) a directory holding another sweep or other files, unless ``force``."""
    if directory.exists() and not directory.is_dir():
        raise SweepError(f"-o {directory}: exists and is not a directory")
    path = directory / MANIFEST
    if path.exists():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
            same = old["request_digest"] == sweep.request_digest()
        except (OSError, ValueError, KeyError, TypeError):
            old, same = {}, False
        if same:
            return True
        if not force:
            differences = [what for what, key, new in (
                ("spec", "spec_digest", sweep.digest), ("parameter table", "table_digest", sweep.table.digest()))
                if old.get(key) != new] or ["settings"]
            raise SweepError(f"-o {directory}: holds a sweep with another {' and '.join(differences)} "
                             f"(spec digest {str(old.get('spec_digest', '?'))[:12]}); use --force to replace it")
        return False
    if directory.exists() and any(directory.iterdir()) and not force:
        raise SweepError(f"-o {directory}: exists, is not empty and holds no sweep ({MANIFEST}); "
                         f"use --force to write the sweep into it")
    return False


def completed_chunks(directory: str | Path, sweep: Sweep) -> set[tuple[int, int]]:
    """The chunks of ``sweep`` marked completed in ``directory`` (call after :func:`check_directory`)."""
    return {chunk for chunk in sweep.chunks if _marker(Path(directory), *chunk).exists()}


@dataclass(frozen=True)
class Store:
    """An open sweep directory: write a chunk's results and mark it completed."""

    directory: Path
    array: object            # the Zarr array of the measure, runs first

    def write(self, start: int, stop: int, values: np.ndarray) -> None:
        """Store runs ``start`` to ``stop``, then mark the chunk completed (atomically)."""
        self.array[start:stop] = values
        _write_atomically(_marker(self.directory, start, stop), json.dumps({"runs": [start, stop]}) + "\n")


def open_store(directory: str | Path, sweep: Sweep, model: CompiledModel, force: bool = False) -> Store:
    """The sweep's store in ``directory``: reopened when it holds this sweep, else created (after
    :func:`check_directory`; with ``force`` an earlier sweep's results there are removed first)."""
    import zarr

    directory = Path(directory)
    resume = check_directory(directory, sweep, force)
    if resume:
        return Store(directory, zarr.open_group(str(directory / RESULTS), mode="r+")["measure"])
    try:
        return _create_store(directory, sweep, model)
    except OSError as error:  # a read-only or full file system, a directory that refuses files
        raise SweepError(f"-o {directory}: cannot write ({error.strerror or error})") from None


def _create_store(directory: Path, sweep: Sweep, model: CompiledModel) -> Store:
    import zarr

    directory.mkdir(parents=True, exist_ok=True)
    for name in (MANIFEST, RESULTS, COMPLETED):
        path = directory / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        elif path.exists() or path.is_symlink():
            path.unlink()
    record = manifest(sweep, model)
    times = output_times(sweep.duration, sweep.output_step)
    shape = measure(sweep.measure).shape(model, len(times), sweep.argument)
    group = zarr.open_group(str(directory / RESULTS), mode="w")
    results = group.create_array("measure", shape=(len(sweep.table), *shape), chunks=(sweep.chunk_size, *shape),
                                 dtype="f8", fill_value=np.nan)
    table = group.create_array("parameters", shape=sweep.table.values.shape,
                               chunks=(sweep.chunk_size, max(1, len(sweep.table.names))), dtype="f8")
    table[:] = sweep.table.values
    group.create_array("time", shape=times.shape, dtype="f8")[:] = times
    group.attrs.update(record)
    (directory / COMPLETED).mkdir()
    _write_atomically(directory / MANIFEST, json.dumps(record, indent=1, sort_keys=True) + "\n")
    return Store(directory, results)
