"""Figure helpers shared by the studies: a figure without pyplot and saving as PNG and SVG."""
from __future__ import annotations

from pathlib import Path


def new_figure(**options):
    """A matplotlib Figure not registered with pyplot (no backend, no global state, nothing to
    close); ``options`` go to :class:`matplotlib.figure.Figure` (figsize, layout, ...). A
    notebook shows it when it is a cell's value (``%matplotlib inline``)."""
    from matplotlib.figure import Figure

    return Figure(**options)


def save(fig, directory: Path, stem: str, dpi: int = 120) -> Path:
    """Write ``<stem>.png`` and ``<stem>.svg`` into ``directory``; return the PNG's path."""
    for suffix in ("png", "svg"):
        fig.savefig(directory / f"{stem}.{suffix}", dpi=dpi)
    return directory / f"{stem}.png"
