"""Markdown tables for the study reports, with every cell escaped so no value can split a row."""
from __future__ import annotations

from typing import Iterable, Sequence


def cell(value: object) -> str:
    """``value`` as the text of one table cell: line breaks become spaces, ``\\`` and ``|`` are
    escaped (``|d_II − d_I|`` stays one cell); Markdown emphasis in the value is kept."""
    text = " ".join(str(value).split())
    return text.replace("\\", "\\\\").replace("|", "\\|")


def table(header: Sequence[object], rows: Iterable[Sequence[object]]) -> list[str]:
    """The lines of a (GitHub-flavoured) Markdown table: the header, the rule, one line per row.
    Every row must have as many cells as the header."""
    lines = [_row(header), "|" + "---|" * len(header)]
    for row in rows:
        if len(row) != len(header):
            raise ValueError(f"a table row has {len(row)} cells, its header {len(header)}: {row!r}")
        lines.append(_row(row))
    return lines


def _row(cells: Sequence[object]) -> str:
    return "| " + " | ".join(cell(c) for c in cells) + " |"
