"""A trajectory as CSV text with units in the headers (``time[s],elbow.angle[rad],...``), and
its reading back (for ``nmsgen animate``)."""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from ..errors import NmsgenError
from ..units import split_header
from .table import Column, column_matrix

#: The largest CSV ``read_table`` accepts (bytes).
MAX_CSV_BYTES = 500 * 2**20


def csv_text(columns: tuple[Column, ...]) -> str:
    """The CSV text of ``columns``: one header row ``name[unit]``, then one row per output time
    (12 significant digits)."""
    text = io.StringIO(newline="")
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow([c.header for c in columns])
    for row in column_matrix(columns):
        writer.writerow([f"{v:.12g}" for v in row])
    return text.getvalue()


def read_table(path: str | Path, option: str = "CSV") -> dict[str, tuple[str, np.ndarray]]:
    """A CSV written by :func:`csv_text`: column name -> (unit, values). Bad files (unreadable,
    too large, no header with units, a row of the wrong length or a value that is not a number)
    raise :class:`nmsgen.errors.NmsgenError` naming the file, the row and the problem."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_CSV_BYTES:
            raise NmsgenError(f"{option} {path}: {size} bytes, more than {MAX_CSV_BYTES} (not read)")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise NmsgenError(f"{option} {path}: cannot read the file ({error.__class__.__name__})") from None
    rows = list(csv.reader(io.StringIO(text, newline="")))
    if not rows:
        raise NmsgenError(f"{option} {path}: empty file")
    try:
        names = [split_header(h) for h in rows[0]]
    except NmsgenError as error:
        raise NmsgenError(f"{option} {path}: row 1: {error}") from None
    if len({n for n, _ in names}) != len(names):
        raise NmsgenError(f"{option} {path}: row 1: a column name appears twice")
    values = np.empty((len(rows) - 1, len(names)))
    for k, row in enumerate(rows[1:]):
        if len(row) != len(names):
            raise NmsgenError(f"{option} {path}: row {k + 2}: {len(row)} values for {len(names)} columns")
        try:
            values[k] = [float(v) for v in row]
        except ValueError:
            raise NmsgenError(f"{option} {path}: row {k + 2}: a value is not a number") from None
    if not np.all(np.isfinite(values)):
        raise NmsgenError(f"{option} {path}: a value is not finite")
    return {name: (unit, values[:, j]) for j, (name, unit) in enumerate(names)}
