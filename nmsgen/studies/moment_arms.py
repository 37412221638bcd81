"""Example A2 of Brown & Loeb (2000): multi-axis moment arms (after Young, Scott & Loeb 1993).

Moment arms by the tendon-excursion method, r = −∂L/∂q (derived symbolically from each muscle's
path), one per joint axis, varying with the joint angles. On the bundled ``ankle_3axis.toml``
(geometry chosen to show the effects; no data of the paper are available) the claims and their
measures, fixed before the results were looked at:

1. A muscle classed as an ankle flexor or extensor can have a larger moment arm about another
   axis — reproduced if, over the whole flexion range (other axes neutral), peroneus brevis's
   ab/adduction moment arm is larger in magnitude than its flexion moment arm.
2. An "abductor" whose moment arm shrinks to zero as the joint abducts, strong only when
   returning the joint towards neutral — reproduced if the abductor's ab/adduction moment arm
   falls monotonically in magnitude as the joint abducts from neutral and reaches zero inside
   the range of motion.

The sweeps themselves are the general analysis :mod:`nmsgen.analyses.moment_arms`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analyses.moment_arms import Sweep, dominant_axes, sweep
from ..compiled import CompiledModel
from ..models import bundled_spec
from ..pipeline import build
from .figures import new_figure, save
from .markdown import table

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(frozen=True)
class MuscleAxes:
    """One muscle's moment arms at neutral (m, by coordinate) and dominant-axis shares (0..1)."""

    muscle: str
    neutral_moment_arms: dict[str, float]
    dominant_shares: dict[str, float]


@dataclass(frozen=True)
class MomentArmsResults:
    """Example A2's sweeps, claim measures and per-muscle table (no files)."""

    peroneus: Sweep                 # peroneus brevis vs flexion
    abductor: Sweep                 # abductor vs ab/adduction
    peroneus_ratio: np.ndarray      # |r_adduction| / |r_flexion| of peroneus brevis over flexion
    abducting: np.ndarray           # abductor's ab/adduction moment arm (m), from neutral towards abduction
    zero_angle: float | None        # rad, where it crosses zero (None: not in the range of motion)
    flexor_has_larger_other_axis: bool   # claim 1
    abductor_shrinks_to_zero: bool       # claim 2
    muscles: tuple[MuscleAxes, ...]


def sweep_figure(result: Sweep, title: str) -> Figure:
    """A sweep's moment arms (mm) about every crossed axis against the swept angle (deg)."""
    fig = new_figure(figsize=(6.5, 4))
    axis = fig.subplots()
    for coordinate, arms in result.moment_arms.items():
        axis.plot(np.degrees(result.angles), arms * 1e3, label=f"about {coordinate}")
    axis.axhline(0, color="k", lw=0.8)
    axis.set_xlabel(f"{result.coordinate} angle (deg)")
    axis.set_ylabel("moment arm r = −∂L/∂q (mm)")
    axis.set_title(title, fontsize=10)
    axis.legend(fontsize=8)
    fig.tight_layout()
    return fig


def figure_sweep(result: Sweep, directory: Path, stem: str, title: str) -> Path:
    """:func:`sweep_figure` as ``<stem>.png`` and ``.svg`` in ``directory``; the PNG's path."""
    return save(sweep_figure(result, title), directory, stem)


def _muscle_axes(model: CompiledModel) -> tuple[MuscleAxes, ...]:
    rows = []
    for muscle in model.muscles:
        shares = dominant_axes(model, muscle)
        out, schema = model.muscle(muscle, model.initial_state), model.muscle_schema(muscle)
        arms = dict(zip(model.coordinates, schema.moment_arm_values(out, model.coordinates)))
        rows.append(MuscleAxes(muscle, arms, shares))
    return tuple(rows)


def run() -> MomentArmsResults:
    """The sweeps of ``ankle_3axis.toml`` and the claims' measures (no files written)."""
    model = build(bundled_spec("ankle_3axis"))
    peroneus = sweep(model, "peroneus_brevis", "flexion")
    abductor = sweep(model, "abductor", "adduction")
    ratio = np.abs(peroneus.moment_arms["adduction"]) / np.maximum(np.abs(peroneus.moment_arms["flexion"]), 1e-12)
    claim1 = bool(np.all(ratio > 1))
    neutral = int(np.argmin(np.abs(abductor.angles)))
    abducting = abductor.moment_arms["adduction"][:neutral + 1][::-1]   # from neutral towards abduction (q < 0)
    magnitude = np.abs(abducting)
    crossing = np.nonzero(np.sign(abducting[1:]) != np.sign(abducting[:-1]))[0]
    zero_angle = None
    if len(crossing):
        k = crossing[0]
        angles = abductor.angles[:neutral + 1][::-1]
        zero_angle = float(np.interp(0.0, [abducting[k], abducting[k + 1]], [angles[k], angles[k + 1]])
                           if abducting[k] < abducting[k + 1] else
                           np.interp(0.0, [abducting[k + 1], abducting[k]], [angles[k + 1], angles[k]]))
    before_zero = magnitude[:crossing[0] + 1] if len(crossing) else magnitude
    claim2 = bool(len(crossing) and np.all(np.diff(before_zero) < 0))
    return MomentArmsResults(peroneus=peroneus, abductor=abductor, peroneus_ratio=ratio, abducting=abducting,
                             zero_angle=zero_angle, flexor_has_larger_other_axis=claim1,
                             abductor_shrinks_to_zero=claim2, muscles=_muscle_axes(model))


def write(results: MomentArmsResults, directory: str | Path) -> Path:
    """Write ``moment_arms.md`` and Figs. 10.3/10.4-style sweeps (PNG, SVG) into ``directory``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    peroneus, abductor, ratio, abducting = results.peroneus, results.abductor, results.peroneus_ratio, results.abducting
    claim1, claim2, zero_angle = results.flexor_has_larger_other_axis, results.abductor_shrinks_to_zero, results.zero_angle
    figures = [figure_sweep(peroneus, directory, "moment_arms_fig_10_3_peroneus_brevis",
                            "Peroneus brevis: moment arms about three axes vs flexion (Fig. 10.3)"),
               figure_sweep(abductor, directory, "moment_arms_fig_10_4_abductor",
                            "Abductor: moment arms vs ab/adduction (Fig. 10.4)")]
    rows = []
    for row in results.muscles:
        arms = ", ".join(f"{c} {1e3 * r:+.1f}" for c, r in row.neutral_moment_arms.items())
        rows.append([row.muscle, arms, ", ".join(f"{c} {100 * v:.0f} %" for c, v in row.dominant_shares.items())])
    lines = [
        "# Example A2 — multi-axis moment arms", "",
        "Brown & Loeb (2000), example A2 (Figs. 10.3, 10.4), after Young, Scott & Loeb (1993). Model: "
        "`ankle_3axis.toml`, a three-axis ankle (flexion, ab/adduction, inversion) with four via-point muscles. "
        "**The geometry is chosen to show the chapter's two findings** (no numeric data of the paper are available); "
        "what nmsgen contributes is the exact, symbolic tendon-excursion moment arm r = −∂L/∂q about every axis.", "",
        "## Moment arms at neutral (mm) and dominant axis over the range of motion", "",
        "Dominant axis: share of the sampled postures (each coordinate swept over its range, 31 samples, the others "
        "neutral) at which that axis has the largest |r|.", "",
        *table(["muscle", "moment arms at neutral (mm)", "dominant axis"], rows), "",
        "## Claims", "",
        f"1. A muscle classed as an ankle flexor/extensor can have a larger moment arm about another axis — "
        f"{'**reproduced**' if claim1 else '**not reproduced**'}: over flexion "
        f"{math.degrees(peroneus.angles[0]):.0f}–{math.degrees(peroneus.angles[-1]):.0f}°, peroneus brevis's "
        f"ab/adduction moment arm is {ratio.min():.1f} to {ratio[np.isfinite(ratio)].max():.0f} times its flexion "
        f"moment arm (the flexion moment arm itself changes sign, {1e3 * peroneus.moment_arms['flexion'].min():+.1f} "
        f"to {1e3 * peroneus.moment_arms['flexion'].max():+.1f} mm).",
        f"2. An abductor whose moment arm shrinks to zero as the joint abducts — "
        f"{'**reproduced**' if claim2 else '**not reproduced**'}: its ab/adduction moment arm is "
        f"{1e3 * abducting[0]:+.1f} mm at neutral, falls monotonically in magnitude and crosses zero at "
        + (f"{math.degrees(zero_angle):.1f}° (abduction), inside the range of motion; beyond that it would adduct. "
           "It is strong only when the joint is adducted or near neutral, i.e. when returning it towards neutral."
           if zero_angle is not None else "no angle in the range of motion."),
        "", *[f"![{p.stem}]({p.name})" for p in figures], "",
    ]
    report = directory / "moment_arms.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report
