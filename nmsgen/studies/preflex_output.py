"""Figures, tables and the report of the preflex study (:mod:`nmsgen.studies.preflex`)."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..analyses.impedance import Ellipse
from . import preflex
from .figures import new_figure, save
from .markdown import table
from .preflex import CLAIMS, DIRECTIONS, EXTRA_SETS, PATTERNS, SETS, PreflexResults, Variant

if TYPE_CHECKING:
    from matplotlib.figure import Figure

COLOURS = {"horizontal": "tab:blue", "45 deg up": "tab:green", "45 deg down": "tab:red"}
STIFFNESS_DISPLACEMENT = 0.01  # m: a stiffness ellipse is the restoring force of a 1 cm displacement
VISCOSITY_SPEED = 0.10         # m/s: a viscosity ellipse is the force of a 10 cm/s movement


def hand_paths_figure(variants: dict[str, Variant]) -> Figure:
    """Fig. 10.13A: hand every 10 ms, rows = property sets, columns = patterns."""
    rows = SETS + EXTRA_SETS
    fig = new_figure(figsize=(13, 2.6 * len(rows)))
    axes = fig.subplots(len(rows), len(PATTERNS), sharex=True, sharey=True)
    for i, s in enumerate(rows):
        for j, p in enumerate(PATTERNS):
            axis = axes[i, j]
            for direction in DIRECTIONS:
                hand = variants[s].hand[(p, direction)]
                axis.plot(hand[:, 0], hand[:, 1], ".-", ms=4, lw=0.8, color=COLOURS[direction],
                          label=direction if (i, j) == (0, 0) else None)
            axis.plot(0.45, -0.45, "ko", ms=5)
            axis.set_aspect("equal")
            if i == 0:
                axis.set_title(f"pattern {p}")
            if j == 0:
                axis.set_ylabel(f"set {s}\ny (m)")
            if i == len(rows) - 1:
                axis.set_xlabel("x (m)")
    fig.legend(loc="upper right", fontsize=8, title="gun pointing")
    fig.suptitle("Hand every 10 ms for 100 ms after the recoil (Fig. 10.13A); black dot: start")
    fig.tight_layout(rect=(0, 0, 0.93, 0.97))
    return fig


def figure_hand_paths(variants: dict[str, Variant], directory: Path) -> Path:
    """:func:`hand_paths_figure` as PNG and SVG in ``directory``; the PNG's path."""
    return save(hand_paths_figure(variants), directory, "preflex_fig_10_13A_hand_paths", dpi=110)


def _arm(model, state, parameters):
    hand = model.point("hand", state, parameters)[0]
    upper = math.pi + state[0]
    elbow = np.array([0.45 * math.cos(upper), 0.45 * math.sin(upper)])
    return np.array([[0.0, 0.0], elbow, hand])


def stick_figure(variants: dict[str, Variant]) -> Figure:
    """Fig. 10.13B: whole-arm stick figures of IV-A and IV-E (shoulder at the origin), all on one
    scale, and the horizontal hand position of both against time."""
    variant = variants["IV"]
    fig = new_figure(figsize=(15, 7.5))
    grid = fig.add_gridspec(2, 4, width_ratios=(1, 1, 1, 1.25))
    first = fig.add_subplot(grid[0, 0])
    sticks = {(row, col): first if (row, col) == (0, 0) else fig.add_subplot(grid[row, col], sharex=first, sharey=first)
              for row in range(2) for col in range(len(DIRECTIONS))}
    for row, pattern in enumerate(("A", "E")):
        parameters = variant.parameters[pattern]
        for col, direction in enumerate(DIRECTIONS):
            axis = sticks[(row, col)]
            states = variant.states[(pattern, direction)]
            for k, state in enumerate(states):
                points = _arm(variant.model, state, parameters)
                axis.plot(points[:, 0], points[:, 1], "-o", ms=2, lw=1, color=COLOURS[direction],
                          alpha=0.25 + 0.75 * k / (len(states) - 1))
            axis.set_aspect("equal")
            axis.set_title(f"IV-{pattern}, gun {direction}", fontsize=9)
            axis.set_xlabel("x (m)")
            axis.set_ylabel("y (m)")
    hand_x = fig.add_subplot(grid[:, 3])
    for pattern, style in (("A", "-"), ("E", "--")):
        for direction in DIRECTIONS:
            hand = variant.hand[(pattern, direction)]
            hand_x.plot(np.arange(len(hand)) * preflex.OUTPUT_STEP * 1e3, hand[:, 0], ".", ls=style,
                        color=COLOURS[direction], label=f"IV-{pattern}, gun {direction}")
    hand_x.set_xlabel("time after the recoil (ms)")
    hand_x.set_ylabel("hand x (m)")
    hand_x.set_title("horizontal hand position", fontsize=9)
    hand_x.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2)
    fig.suptitle("Whole arm every 10 ms for 100 ms after the recoil (Fig. 10.13B), set IV; darker = later; "
                 "shoulder at (0, 0); all arm panels on one scale")
    fig.tight_layout()
    return fig


def figure_stick(variants: dict[str, Variant], directory: Path) -> Path:
    """:func:`stick_figure` as PNG and SVG in ``directory``; the PNG's path."""
    return save(stick_figure(variants), directory, "preflex_fig_10_13B_stick_figures", dpi=110)


def _ellipse_points(info: Ellipse, scale: float) -> np.ndarray:
    """The ellipse of ``info`` with its axes times ``scale``, as (100, 2) points."""
    angle = math.radians(info.orientation_deg)
    t = np.linspace(0, 2 * math.pi, 100)
    a, b = info.axes[0] * scale, info.axes[1] * scale
    return np.column_stack([a * np.cos(t) * math.cos(angle) - b * np.sin(t) * math.sin(angle),
                            a * np.cos(t) * math.sin(angle) + b * np.sin(t) * math.cos(angle)])


def _nice_floor(value: float) -> float:
    """The largest of 1, 2, 5 × 10^k not above ``value`` (1 for values ≤ 1)."""
    if value <= 1:
        return 1.0
    decade = 10.0 ** math.floor(math.log10(value))
    return max(m * decade for m in (1, 2, 5) if m * decade <= value)


def stiffness_magnification(variants: dict[str, Variant]) -> float:
    """The factor (1, 2, 5 × 10^k) that brings the largest drawn stiffness ellipse (1 cm) up to the
    size of the largest viscosity ellipse (10 cm/s) of Fig. 10.14."""
    def largest(key: str, scale: float) -> float:
        return max((variants[s].impedance[p][key].axes[0] * scale for s in SETS for p in PATTERNS
                    if variants[s].impedance[p][key].stable), default=0.0)

    stiffness = largest("stiffness_ellipse", STIFFNESS_DISPLACEMENT)
    viscosity = largest("viscosity_ellipse", VISCOSITY_SPEED)
    return _nice_floor(viscosity / stiffness) if stiffness > 0 else 1.0


def ellipses_figure(variants: dict[str, Variant]) -> Figure:
    """Fig. 10.14: viscosity ellipses (force of a 10 cm/s movement, the chapter's 1:10 scaling) and
    stiffness ellipses (force of a 1 cm displacement, gravity term included) magnified by
    :func:`stiffness_magnification`, with a second scale (top, right) in the stiffness's newtons."""
    magnification = stiffness_magnification(variants)
    fig = new_figure(figsize=(13, 9.8))
    axes = fig.subplots(len(SETS), len(PATTERNS), sharex=True, sharey=True)
    for i, s in enumerate(SETS):
        for j, p in enumerate(PATTERNS):
            axis = axes[i, j]
            data = variants[s].impedance[p]
            for key, scale, colour in (("stiffness_ellipse", STIFFNESS_DISPLACEMENT * magnification, "tab:purple"),
                                       ("viscosity_ellipse", VISCOSITY_SPEED, "tab:orange")):
                if data[key].stable:
                    points = _ellipse_points(data[key], scale)
                    axis.plot(points[:, 0], points[:, 1], color=colour)
            notes = [f"{n} {'zero' if e.zero else 'unstable'}" for n, e in (("stiffness", data["stiffness_ellipse"]),
                                                                             ("viscosity", data["viscosity_ellipse"]))
                     if not e.stable]
            if notes:
                axis.text(0.5, 0.06, ", ".join(notes), transform=axis.transAxes, ha="center", fontsize=7, color="k")
            axis.set_aspect("equal")
            axis.axhline(0, color="0.85", lw=0.6, zorder=0)
            axis.axvline(0, color="0.85", lw=0.6, zorder=0)
            if i == 0:
                axis.set_title(f"pattern {p}")
            if i == 0 and magnification > 1:
                top = axis.secondary_xaxis("top", functions=(lambda f: f / magnification, lambda f: f * magnification))
                top.tick_params(labelsize=7, colors="tab:purple")
                top.set_xlabel("stiffness Fx (N)", color="tab:purple", fontsize=8)
            if j == 0:
                axis.set_ylabel(f"set {s}\nFy (N)")
            if j == len(PATTERNS) - 1 and magnification > 1:
                right = axis.secondary_yaxis("right", functions=(lambda f: f / magnification, lambda f: f * magnification))
                right.tick_params(labelsize=7, colors="tab:purple")
                right.set_ylabel("stiffness Fy (N)", color="tab:purple", fontsize=8)
            if i == len(SETS) - 1:
                axis.set_xlabel("Fx (N)")
    from matplotlib.lines import Line2D

    drawn = f"drawn magnified ×{magnification:g}" if magnification > 1 else "drawn at true size"
    second_scale = " (purple scales, top and right, in its own N)" if magnification > 1 else ""
    fig.legend([Line2D([], [], color="tab:orange"), Line2D([], [], color="tab:purple")],
               ["viscosity: force of a 10 cm/s movement" + (" (black scales, left and bottom)" if second_scale else ""),
                f"stiffness: force of a 1 cm displacement, {drawn}{second_scale}"],
               loc="lower center", ncol=2, fontsize=9)
    fig.suptitle("Endpoint impedance at the initial posture (Fig. 10.14): restoring force (N) of a 10 cm/s movement "
                 f"and of a 1 cm displacement,\nstiffness ellipses {drawn} to compare with viscosity; "
                 "stiffness includes the gravity term; no ellipse = zero, or not positive definite (unstable)",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    return fig


def figure_ellipses(variants: dict[str, Variant], directory: Path) -> Path:
    """:func:`ellipses_figure` as PNG and SVG in ``directory``; the PNG's path."""
    return save(ellipses_figure(variants), directory, "preflex_fig_10_14_impedance", dpi=110)


def operating_points_figure(variants: dict[str, Variant]) -> Figure:
    """Each muscle's fascicle lengths and velocities visited in III-E (gun horizontal), on the
    FL curve and the FV curves at the shortest and longest visited lengths (feline slow-twitch)."""
    from ..muscle import components
    from ..muscle.parameter_sets import FIBER_SETS

    table = FIBER_SETS["feline_slow"]
    variant = variants["III"]
    states = variant.states[("E", "horizontal")]
    parameters = variant.parameters["E"]
    values = dict(zip(variant.model.parameters, parameters))
    fig = new_figure(figsize=(11, 4.2))
    left, right = fig.subplots(1, 2)
    visited = {}
    for muscle in preflex.FLEXORS + preflex.EXTENSORS:
        L0 = values[f"{muscle}.optimal_fascicle_length"]
        outputs = [variant.model.muscle(muscle, x, parameters=parameters) for x in states]
        visited[muscle] = (np.array([o["fascicle_length"] for o in outputs]) / L0,
                           np.array([o["fascicle_velocity"] for o in outputs]) / L0, outputs)
    all_L = np.concatenate([v[0] for v in visited.values()])
    all_V = np.concatenate([v[1] for v in visited.values()])
    lengths = np.linspace(0.3, 1.6, 200)
    left.plot(lengths, [float(components.active_force_length(L, table)) for L in lengths], "k", lw=1)
    velocities = np.linspace(min(-4.0, all_V.min() - 0.2), max(3.0, all_V.max() + 0.2), 300)
    for L, style in ((all_L.min(), ":"), (all_L.max(), "-")):
        right.plot(velocities, [float(components.force_velocity(V, L, table)) for V in velocities], "k", lw=1,
                   ls=style, label=f"FV curve at {L:.2f} L0")
    for muscle, (L, V, outputs) in visited.items():
        line, = left.plot(L, [o["force_length"] for o in outputs], ".", label=muscle)
        right.plot(V, [o["force_velocity"] for o in outputs], ".", color=line.get_color())
    left.set_xlabel("fascicle length (L0)")
    left.set_ylabel("FL (fraction of F0)")
    right.set_xlabel("fascicle velocity (L0/s, shortening < 0)")
    right.set_ylabel("FV (fraction of isometric force)")
    left.legend(fontsize=7, loc="lower left")
    right.legend(fontsize=7, loc="lower right")
    fig.suptitle("Operating points every 10 ms, set III pattern E, gun horizontal; FV depends on length: "
                 "curves at the shortest and longest visited lengths", fontsize=10)
    fig.tight_layout()
    return fig


def figure_operating_points(variants: dict[str, Variant], directory: Path) -> Path:
    """:func:`operating_points_figure` as PNG and SVG in ``directory``; the PNG's path."""
    return save(operating_points_figure(variants), directory, "preflex_operating_points", dpi=110)


def _ellipse_row(info: Ellipse) -> dict:
    return {"major": info.axes[0], "minor": info.axes[1], "orientation_deg": info.orientation_deg,
            "area": None if math.isnan(info.area) else info.area, "antisymmetric": info.antisymmetric,
            "stable": info.stable, "zero": info.zero}


def write_tables(variants: dict[str, Variant], directory: Path) -> list[Path]:
    trajectories = directory / "preflex_trajectories.csv"
    with trajectories.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["set", "pattern", "gun", "time_s", "shoulder_rad", "elbow_rad", "hand_x_m", "hand_y_m"])
        for s in SETS + EXTRA_SETS:
            for (p, direction), hand in variants[s].hand.items():
                states = variants[s].states[(p, direction)]
                for k in range(len(hand)):
                    writer.writerow([s, p, direction, f"{k * preflex.OUTPUT_STEP:.3f}", f"{states[k, 0]:.9f}",
                                     f"{states[k, 1]:.9f}", f"{hand[k, 0]:.9f}", f"{hand[k, 1]:.9f}"])
    impedance = directory / "preflex_impedance.csv"
    records = []
    with impedance.open("w", newline="") as handle:
        writer = csv.writer(handle)
        matrices = ("stiffness_measured", "stiffness_jacobian", "stiffness_jacobian_without_gravity",
                    "viscosity_measured", "viscosity_jacobian_fit")
        writer.writerow(["set", "pattern"] + [f"{m}_{ij}" for m in matrices for ij in ("11", "12", "21", "22")]
                        + ["stiffness_fit_residual", "viscosity_fit_residual", "viscosity_jacobian_fit_residual",
                           "stiffness_stable", "viscosity_stable"])
        for s in SETS:
            for p in PATTERNS:
                data = variants[s].impedance[p]
                row = [s, p]
                record = {"set": s, "pattern": p}
                for m in matrices:
                    value = data[m].matrix if hasattr(data[m], "matrix") else data[m]
                    row += [f"{v:.6g}" for v in np.ravel(value)]
                    record[m] = np.asarray(value).tolist()
                row += [f"{data['stiffness_measured'].residual:.3g}", f"{data['viscosity_measured'].residual:.3g}",
                        f"{data['viscosity_fit_residual']:.3g}", data["stiffness_ellipse"].stable,
                        data["viscosity_ellipse"].stable]
                writer.writerow(row)
                record.update({k: _ellipse_row(data[k]) for k in ("stiffness_ellipse", "stiffness_ellipse_without_gravity",
                                                                   "viscosity_ellipse")})
                records.append(record)
    summary = directory / "preflex_results.json"
    summary.write_text(json.dumps({
        "patterns": {s: {p: {"activations": variants[s].activations[p], "a_min": variants[s].a_min[p],
                             "activated_volume": preflex.volume(variants[s].activations[p], variants[s].model),
                             "equilibrium_residual_Nm": variants[s].residual[p]} for p in PATTERNS}
                     for s in SETS + EXTRA_SETS},
        "hand_displacement_at_100ms_m": {s: {p: {k: preflex.displacement(variants[s], p, k) for k in DIRECTIONS}
                                              for p in PATTERNS} for s in SETS + EXTRA_SETS},
        "unperturbed_max_deviation_m": {s: variants[s].still for s in SETS + EXTRA_SETS},
        "impedance": records,
    }, indent=1))
    return [trajectories, impedance, summary]


def write_report(variants: dict[str, Variant], claims: dict[str, dict], timings: dict[str, float],
                 figures: dict[str, Path], directory: Path) -> Path:
    lines = ["# Preflexes: the perturbed arm (Brown & Loeb 2000, section 3)", "",
             "Models: `preflex_arm.toml` (sets I, II, III, FV-only) and `preflex_arm_tendons.toml` (set IV); "
             "each value's source is in the spec files. Recoil 2000 N for 10 ms at the hand; activations constant; "
             "100 ms simulated (CVODES, rtol 1e-8).", "",
             "## Activation patterns (computed by static equilibrium)", ""]
    rows = []
    for s in SETS + EXTRA_SETS:
        v = variants[s]
        cells = []
        for p in PATTERNS:
            active = {m.replace("_flexor", " fl").replace("_extensor", " ex").replace("biarticular", "bi")
                      .replace("shoulder", "sh").replace("elbow", "el"): a for m, a in v.activations[p].items() if a > 1e-12}
            cells.append(", ".join(f"{m} {a:.4f}" for m, a in active.items()))
        volumes = ", ".join(f"{preflex.volume(v.activations[p], v.model):.3f}" for p in PATTERNS)
        rows.append([s, f"{v.a_min['A']:.4f}", *cells, volumes, f"{max(v.residual.values()):.1e}"])
    lines += table(["set", "a_min", *PATTERNS, "volumes A..E (mono F0·L0)", "max equilibrium residual (N m)"], rows)
    lines += ["", "C, D and E activate the same volume (the chapter's statement), as the table's volumes show.", "",
              "## Claims of section 3.4", ""]
    lines += table(["claim", "measure", "our numbers", "reproduced"],
                   [[claim, measure, claims[key]["numbers"], "yes" if claims[key]["holds"] else "**no**"]
                    for key, (claim, measure) in CLAIMS.items()])
    lines += ["", "Unreproduced claims are reported as they are; no parameter was tuned to make a claim hold.", "",
              "## Hand displacement at 100 ms (cm): gun horizontal / 45° up / 45° down", ""]
    lines += table(["set", *PATTERNS], [
        [s, *("/".join(f"{100 * preflex.displacement(variants[s], p, k):.1f}" for k in DIRECTIONS) for p in PATTERNS)]
        for s in SETS + EXTRA_SETS])
    lines += ["", "## Impedance at the initial posture", "",
              "Stiffness K (N/m) from 1 cm displacements in 24 directions and exactly from the Jacobian (gravity "
              "term included; the table also gives the muscles' part without it); viscosity B (N s/m) from 10 cm/s "
              "movements in 24 directions and from the per-direction one-sided Jacobian (ellipse fit residual given). "
              "With tendons (IV) the measurement is quasi-static: after a displacement the fascicles are "
              "re-equilibrated with their tendons; during a movement each fascicle is in the steady motion of "
              f"tendon rule `{preflex.TENDON_RULE}` (tendon force = fascicle force, the junction mass unaccelerated; "
              "see `nmsgen/analyses/impedance.py`). Axes are the symmetric part's eigenvalues; 'unstable' = not positive definite; "
              "'zero' = no impedance at all (no velocity dependence in sets I and II; no muscle stiffness in set I).", ""]

    def axes(info: Ellipse) -> str:
        return info.describe()

    from ..analyses.impedance import ellipse

    rows = []
    for s in SETS:
        for p in PATTERNS:
            d = variants[s].impedance[p]
            rows.append([f"{s}-{p}", axes(ellipse(d["stiffness_measured"].matrix)), axes(d["stiffness_ellipse"]),
                         axes(d["stiffness_ellipse_without_gravity"]), f"{d['stiffness_ellipse'].antisymmetric:.0f}",
                         axes(ellipse(d["viscosity_measured"].matrix)),
                         f"{axes(d['viscosity_ellipse'])}, {d['viscosity_fit_residual']:.2f}"])
    lines += table(["set-pattern", "K axes (measured fit)", "K axes (Jacobian)", "K axes w/o gravity", "K antisym.",
                    "B axes (measured fit)", "B axes (Jacobian fit, residual)"], rows)
    lines += ["", "## Which muscles and components produce the viscosity", "",
              "Mean over 8 directions of |B_part v̂| (N s/m), the exact one-sided viscosity split by source "
              "(`EndpointImpedance.viscosity_attribution`); components summed over muscles, muscles over components.", ""]
    rows = []
    for s in ("III", "IV"):
        for p in "CDE":
            parts = variants[s].impedance[p]["viscosity_attribution"]
            fv = sum(v for k, v in parts.items() if k.endswith("force_velocity"))
            stretch = sum(v for k, v in parts.items() if k.endswith("passive_stretch"))
            other = sum(v for k, v in parts.items() if not k.endswith(("force_velocity", "passive_stretch")))
            muscles = {}
            for k, v in parts.items():
                if ":" in k:
                    muscles[k.split(":")[0]] = muscles.get(k.split(":")[0], 0.0) + v
            ranked = ", ".join(f"{m} {v:.0f}" for m, v in sorted(muscles.items(), key=lambda item: -item[1]) if v >= 1)
            rows.append([f"{s}-{p}", f"{fv:.0f}", f"{stretch:.1f}", f"{other:.2g}", ranked])
    lines += table(["set-pattern", "force-velocity", "passive stretch (viscous)", "other", "by muscle"], rows)
    lines += ["", "## Figures", ""] + [f"![{name}]({path.name})" for name, path in figures.items()]
    lines += ["", "## Run time", "", ", ".join(f"{k.replace('_', ' ')} {v:.1f} s" for k, v in timings.items()), ""]
    report = directory / "preflex.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report


def _write_study(variants: dict[str, Variant], timings: dict[str, float], directory: Path) -> Path:
    """Figures (PNG and SVG), tables (CSV, JSON) and the report of one run's property sets."""
    directory.mkdir(parents=True, exist_ok=True)
    claims = preflex.evaluate_claims(variants)
    preflex.progress("  writing figures and tables")
    figures = {"Fig. 10.13A": figure_hand_paths(variants, directory), "Fig. 10.13B": figure_stick(variants, directory),
               "Fig. 10.14": figure_ellipses(variants, directory),
               "operating points": figure_operating_points(variants, directory)}
    write_tables(variants, directory)
    return write_report(variants, claims, timings, figures, directory)


def write_knockout_report(baseline: dict[str, Variant], knocked: dict[str, Variant], description: str,
                          directory: Path) -> Path:
    """What the knocked-out component contributes: the study's measures with and without it."""
    lines = [f"# Preflex study: knockout — {description}", "",
             "Hand displacement at 100 ms (cm), baseline → knockout, per gun direction "
             "(horizontal / 45° up / 45° down); the knockout's full report is in `knockout/`.", ""]
    rows = []
    for s in SETS + EXTRA_SETS:
        cells = []
        for p in PATTERNS:
            cells.append(" / ".join(f"{100 * preflex.displacement(baseline[s], p, k):.1f}→"
                                    f"{100 * preflex.displacement(knocked[s], p, k):.1f}" for k in DIRECTIONS))
        rows.append([s, *cells])
    lines += table(["set", *PATTERNS], rows)
    lines += ["", "Mean viscosity and stiffness (mean eigenvalue of the symmetric part, exact), baseline → knockout:", ""]
    rows = []
    for s in SETS:
        for p in PATTERNS:
            b, k = baseline[s].impedance[p], knocked[s].impedance[p]
            def mean(data, key):
                value = float(np.mean(data[key].axes))
                return f"{0.0 if abs(value) < 0.5 else value:.0f}"

            rows.append([f"{s}-{p}", f"{mean(b, 'viscosity_ellipse')} → {mean(k, 'viscosity_ellipse')}",
                         f"{mean(b, 'stiffness_ellipse')} → {mean(k, 'stiffness_ellipse')}",
                         f"{knocked[s].residual[p]:.1e}"])
    lines += table(["set-pattern", "viscosity (N s/m)", "stiffness (N/m)",
                    "posture held (max equilibrium residual, N m)"], rows)
    report = directory / "preflex_knockout.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return report


def write(results: PreflexResults, directory: str | Path) -> Path:
    """Write the report, figures and tables of finished results into ``directory``; with a
    knockout, the knocked-out study's into ``knockout/`` and the comparison (whose path is returned)."""
    directory = Path(directory)
    report = _write_study(results.variants, results.timings, directory)
    if results.knocked is None:
        return report
    _write_study(results.knocked.variants, results.knocked.timings, directory / "knockout")
    return write_knockout_report(results.variants, results.knocked.variants, results.knockout_description, directory)
