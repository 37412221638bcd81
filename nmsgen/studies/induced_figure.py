"""The figure of :func:`nmsgen.analyses.induced.induced_accelerations` (``nmsgen induced-accelerations -o``).

Quantities of different kinds get their own axes, each on its own scale: the absolute sources
at the state (gravity, velocity products, the inputs, all muscles together, the total; rad/s²),
each muscle at its force at the state (rad/s²), and each muscle per newton of its force
(rad/s² per N). Legends sit below their axes, outside the data.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analyses.induced import InducedAccelerations
from .figures import new_figure, save

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

ABSOLUTE_TITLE = "sources at this state"
MUSCLE_TITLE = "each muscle at its force at this state"
UNIT_TITLE = "each muscle per newton of its force"


def _bars(axis: Axes, coordinates: tuple[str, ...], series: dict[str, np.ndarray], title: str, unit: str) -> None:
    """Grouped bars: one group per coordinate, one bar per series; legend below the axes."""
    index = np.arange(len(coordinates))
    width = 0.8 / len(series)
    for k, (label, values) in enumerate(series.items()):
        axis.bar(index + (k - (len(series) - 1) / 2) * width, values, width, label=label)
    axis.set_xticks(index, coordinates)
    axis.set_xlabel("joint coordinate")
    axis.axhline(0, color="k", lw=0.8)
    axis.set_ylabel(f"induced joint acceleration ({unit})")
    axis.set_title(title, fontsize=10)
    axis.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2 if len(series) > 4 else 1)


def induced_figure(result: InducedAccelerations, title: str = "") -> Figure:
    """Bars of the induced joint accelerations; muscle panels only when the model has muscles."""
    absolute = {"gravity": result.gravity, "velocity products": result.velocity, "inputs": result.inputs}
    if result.muscles:
        absolute["all muscles"] = sum(result.muscles.values(), np.zeros(len(result.coordinates)))
    absolute["total"] = result.total
    panels = [(absolute, ABSOLUTE_TITLE, "rad/s²")]
    if result.muscles:
        panels += [(result.muscles, MUSCLE_TITLE, "rad/s²"), (result.unit_muscles, UNIT_TITLE, "rad/s² per N")]
    fig = new_figure(figsize=(max(6.5, 4.6 * len(panels) + 0.6), 5.2), layout="constrained")
    fig.get_layout_engine().set(w_pad=0.1, h_pad=0.1)   # inches kept clear at the canvas edge
    axes = np.atleast_1d(fig.subplots(1, len(panels)))
    for axis, (series, panel_title, unit) in zip(axes, panels):
        _bars(axis, result.coordinates, series, panel_title, unit)
    if title:
        fig.suptitle(title + (" (each panel on its own scale)" if len(panels) > 1 else ""), fontsize=11)
    return fig


def figure_induced(result: InducedAccelerations, directory: Path, stem: str, title: str = "") -> Path:
    """:func:`induced_figure` written as ``<stem>.png`` and ``.svg`` into ``directory``; the PNG's path."""
    return save(induced_figure(result, title), directory, stem)
