"""Figure helpers shared by the studies: a headless pyplot and saving as PNG and SVG."""
from __future__ import annotations

from pathlib import Path


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, directory: Path, stem: str, dpi: int = 120) -> Path:
    """Write ``<stem>.png`` and ``<stem>.svg`` into ``directory``, close the figure; return the PNG's path."""
    for suffix in ("png", "svg"):
        fig.savefig(directory / f"{stem}.{suffix}", dpi=dpi)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return directory / f"{stem}.png"
