"""Example A1 of Brown & Loeb (2000): Zajac & Gordon's 2- vs 3-segment standing models.

Claim: a torque from soleus (it crosses the ankle only) extends the ankle in both models, and in
the 3-segment model it also accelerates the knee into extension. We apply a pure ankle
plantarflexor torque at zero velocity and report the accelerations it induces alone (the
difference between the forward dynamics with and without the torque, so gravity and velocity
terms cancel), for postures from upright to crouched.

Signs (see the bundled specs): a positive ankle angle rate is plantarflexion (ankle extension);
the knee angle is measured as flexion, so knee *extension* is a negative knee acceleration.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..compiled import CompiledModel
from ..models import bundled_spec
from ..pipeline import compile_model
from ..symbolic import load
from ..symbolic.chapter_forms import three_segment_form, two_segment_form
from .figures import new_figure, save
from .markdown import table

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: (ankle angle, knee flexion) in degrees, upright to crouched. 90° ankle = shank vertical.
POSTURES_DEG: tuple[tuple[float, float], ...] = ((90, 0), (85, 10), (80, 25), (75, 45), (70, 70), (70, 100))
#: The soleus torque applied (N m, plantarflexion); the accelerations are linear in it.
SOLEUS_TORQUE = 100.0


@dataclass(frozen=True)
class PostureResult:
    ankle_deg: float
    knee_deg: float
    two_segment_ankle: float    # rad/s², + = ankle extension
    three_segment_ankle: float  # rad/s², + = ankle extension
    three_segment_knee: float   # rad/s², − = knee extension

    @property
    def knee_extends(self) -> bool:
        return self.three_segment_knee < 0


def induced_accelerations(model: CompiledModel, state: np.ndarray, torques: dict[str, float]) -> np.ndarray:
    """Joint accelerations (rad/s²) caused by ``torques`` alone at ``state``: the forward dynamics
    with the torques minus without them (exact, since the dynamics are linear in the inputs)."""
    n = model.n_coordinates
    loaded = model.forward_dynamics(state, model.input_vector(torques))
    unloaded = model.forward_dynamics(state, model.input_vector())
    return (loaded - unloaded)[n:]


def soleus_results(two: CompiledModel, three: CompiledModel) -> list[PostureResult]:
    results = []
    for ankle, knee in POSTURES_DEG:
        state2 = np.array([math.radians(ankle), 0.0])
        state3 = np.array([math.radians(ankle), math.radians(knee), 0.0, 0.0])
        a2 = induced_accelerations(two, state2, {"ankle.torque": SOLEUS_TORQUE})
        a3 = induced_accelerations(three, state3, {"ankle.torque": SOLEUS_TORQUE})
        results.append(PostureResult(ankle, knee, float(a2[0]), float(a3[0]), float(a3[1])))
    return results


def posture_figure(three: CompiledModel, results: list[PostureResult]) -> Figure:
    """The postures (3-segment model) and the accelerations the soleus torque induces at each."""
    from matplotlib import colormaps

    fig = new_figure(figsize=(11, 4.6))
    ax_pose, ax_acc = fig.subplots(1, 2, width_ratios=(1, 1.3))
    colours = colormaps["viridis"](np.linspace(0, 0.9, len(results)))
    for colour, result in zip(colours, results):
        state = np.array([math.radians(result.ankle_deg), math.radians(result.knee_deg), 0, 0])
        parameters = three.parameter_vector()
        ankle = parameters[[three.parameters.index("ankle.location_x"), three.parameters.index("ankle.location_y")]]
        length = parameters[three.parameters.index("shank.length")]
        angle = state[0]
        knee = ankle + length * np.array([math.cos(angle), math.sin(angle)])
        head = three.point("head", state)[0]
        xs, ys = zip(ankle, knee, head)
        ax_pose.plot(xs, ys, "-o", color=colour, label=f"ankle {result.ankle_deg:g}°, knee {result.knee_deg:g}°")
    ax_pose.plot([0, 0.26], [0, 0], "k-", lw=4)
    ax_pose.set_aspect("equal")
    ax_pose.set_xlabel("x (m)")
    ax_pose.set_ylabel("y (m)")
    ax_pose.set_title("Postures (3-segment model; foot in black)", fontsize=10)
    ax_pose.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), title="posture")
    labels = [f"{r.ankle_deg:g}/{r.knee_deg:g}" for r in results]
    index = np.arange(len(results))
    width = 0.27
    ax_acc.bar(index - width, [r.two_segment_ankle for r in results], width, label="2-seg: ankle extension")
    ax_acc.bar(index, [r.three_segment_ankle for r in results], width, label="3-seg: ankle extension")
    ax_acc.bar(index + width, [-r.three_segment_knee for r in results], width, label="3-seg: knee extension")
    ax_acc.axhline(0, color="k", lw=0.8)
    ax_acc.set_xticks(index, labels)
    ax_acc.set_xlabel("posture: ankle / knee flexion (deg)")
    ax_acc.set_ylabel(f"acceleration per {SOLEUS_TORQUE:g} N m (rad/s²)")
    ax_acc.set_title("Accelerations induced by an ankle-only (soleus) torque", fontsize=10)
    ax_acc.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _figure(three: CompiledModel, results: list[PostureResult], directory: Path) -> Path:
    """:func:`posture_figure` as ``zajac_gordon.png`` and ``.svg`` in ``directory``."""
    return save(posture_figure(three, results), directory, "zajac_gordon")


def _soleus_table(results: list[PostureResult]) -> list[str]:
    """The induced accelerations (rad/s²) at each posture as a Markdown table."""
    return table(["ankle (deg)", "knee flexion (deg)", "2-seg ankle", "3-seg ankle", "3-seg knee", "knee extends"],
                 [[f"{r.ankle_deg:g}", f"{r.knee_deg:g}", f"{r.two_segment_ankle:+.3f}", f"{r.three_segment_ankle:+.3f}",
                   f"{r.three_segment_knee:+.3f}", "yes" if r.knee_extends else "no"] for r in results])


def _equation_block(latex: str) -> str:
    return f"$$\n{latex}\n$$"


@dataclass(frozen=True)
class ZajacGordonResults:
    """Example A1's results: the derived equations (LaTeX), the residuals of the chapter's forms,
    the soleus accelerations at each posture and the 3-segment model (for the posture figure)."""

    two_segment_latex: str
    three_segment_latex: str
    two_segment_residual: tuple
    two_segment_agrees: bool
    three_segment_residual: tuple
    three_segment_agrees: bool
    typo_residual: tuple
    postures: tuple[PostureResult, ...]
    three_segment: CompiledModel


def run() -> ZajacGordonResults:
    """Derive both models, check them against the chapter's forms, apply the soleus torque."""
    symbolic2 = load(bundled_spec("zajac_gordon_2seg"))
    symbolic3 = load(bundled_spec("zajac_gordon_3seg"))
    form2, form3 = two_segment_form(symbolic2), three_segment_form(symbolic3)
    typo_residual = three_segment_form(symbolic3, typo=True).residual()
    two, three = compile_model(symbolic2), compile_model(symbolic3)
    return ZajacGordonResults(
        two_segment_latex=symbolic2.equations_latex(), three_segment_latex=symbolic3.equations_latex(),
        two_segment_residual=tuple(form2.residual()), two_segment_agrees=form2.agrees(),
        three_segment_residual=tuple(form3.residual()), three_segment_agrees=form3.agrees(),
        typo_residual=tuple(typo_residual), postures=tuple(soleus_results(two, three)), three_segment=three)


def write(results: ZajacGordonResults, directory: str | Path) -> Path:
    """Write ``zajac_gordon.md`` and its figure into ``directory``; return the report's path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    figure = _figure(results.three_segment, list(results.postures), directory)
    postures = results.postures
    ankle_both = all(r.two_segment_ankle > 0 and r.three_segment_ankle > 0 for r in postures)
    knee_all = all(r.knee_extends for r in postures)
    extends_where = [f"{r.ankle_deg:g}°/{r.knee_deg:g}°" for r in postures if r.knee_extends]
    lines = [
        "# Example A1 — Zajac & Gordon: two vs three segments",
        "",
        "Brown & Loeb (2000), example A1 (eqs. 10.1–10.3, Fig. 10.2), after Zajac & Gordon (1989).",
        "Models: `zajac_gordon_2seg.toml` and `zajac_gordon_3seg.toml` (segment values chosen from",
        "Winter's anthropometric tables; see the spec files).",
        "",
        "## Derived equations (relative joint angles, M u̇ = f)",
        "",
        "Two segments:",
        "",
        _equation_block(results.two_segment_latex),
        "",
        "Three segments:",
        "",
        _equation_block(results.three_segment_latex),
        "",
        "## Check against the chapter's form",
        "",
        "Rewritten in absolute segment angles θ (θ1 = shank, θ2 = rest of body) and with the",
        "chapter's θ̈ substituted into (AᵀMA) θ̈ = Aᵀf, the residual simplifies to:",
        "",
        f"- eq. 10.1 (two segments): `{list(results.two_segment_residual)}` → "
        f"{'**agrees**' if results.two_segment_agrees else '**disagrees**'}",
        f"- eqs. 10.2–10.3 (three segments, β = [Ĩ1Ĩ2 − Ĩcs²cos²(θ1−θ2)]/(Ĩ1Ĩ2)): "
        f"`{list(results.three_segment_residual)}` → {'**agrees**' if results.three_segment_agrees else '**disagrees**'}",
        f"- the same with β's denominator as printed in the chapter (Ĩ1·Ĩ, read as Ĩ1·Ĩ1): residual "
        f"{'zero' if all(r == 0 for r in results.typo_residual) else 'non-zero'} — the printed β is a typo for Ĩ1·Ĩ2.",
        "",
        "## Soleus: an ankle-only plantarflexor torque",
        "",
        f"Accelerations induced by {SOLEUS_TORQUE:g} N m of ankle plantarflexor torque alone, at zero",
        "velocity (rad/s²; ankle + = extension; knee − = extension).",
        "",
        *_soleus_table(list(postures)),
        "",
        "Claim: the torque extends the ankle in both models — "
        + ("**reproduced** at every posture." if ankle_both else "**not reproduced** at every posture."),
        "",
        "Claim: in the 3-segment model it also accelerates the knee into extension — "
        + ("**reproduced** at every posture." if knee_all else
           f"reproduced at {', '.join(extends_where) or 'no posture'}; not at the others "
           "(in the 3-segment equations the knee extends while Ĩ2 + Ĩcs cos(θ1 − θ2) > 0)."),
        "",
        f"![postures and induced accelerations]({figure.name})",
        "",
    ]
    report = directory / "zajac_gordon.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report
