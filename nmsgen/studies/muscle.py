"""Examples B1–B3 of Brown & Loeb (2000): isolated-muscle experiments on the ergometer spec.

Everything is computed through the bundled ``ergometer.toml`` (derived, generated, compiled):
the muscle's outputs at chosen states, and simulations with the path velocity and activation
as inputs. Measures and thresholds are fixed here, before any result is looked at:

* curves (Fig. 10.8): FL with and without the compression element, passive stretch, total at
  maximal activation; the series-elastic curve;
* B1 (Fig. 10.6): the whole unit stretched at 1 L0/s, maximal activation switched on at 0.1 s.
  Claim: the fascicles shorten while the whole muscle lengthens — reproduced if the fascicle
  velocity is negative (by more than 0.01 L0/s) at some time while the path lengthens. Second
  claim: lumping the series elasticity into a rigid tendon mispredicts force — reproduced if
  the rigid model's force differs from the compliant one's by more than 10 % of the peak force;
* B2 (Fig. 10.9): shortening FV curves at 0.67–1.0 L0, maximal activation, scaled to the
  isometric force at the same length, passive stretch subtracted, with and without subtracting
  the compression element, over the velocities at which the unit still pulls at every length. Spread = the largest difference between the scaled curves at any
  velocity. Claim: congruent only with the compression element accounted for — reproduced if
  that spread is below 0.02 and the other above 0.05;
* B3 (Fig. 10.11): full FV curves with both passive elements accounted for. Claim: shortening
  halves congruent (spread < 0.02), lengthening halves not (spread > 0.05).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..compiled import CompiledModel
from ..models import bundled_spec
from ..pipeline import build
from ..simulate import simulate
from .figures import new_figure, save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

LENGTHS = (0.67, 0.75, 0.85, 1.0)          # L0, the chapter's range for Figs. 10.9 and 10.11
CONGRUENT, INCONGRUENT = 0.02, 0.05       # spread thresholds (fraction of isometric force)
STRETCH_RATE = 1.0                        # L0/s, B1
ACTIVATION_ON = 0.1                       # s, B1
B1_DURATION = 0.5                         # s


@dataclass(frozen=True)
class Curves:
    lengths: np.ndarray
    active: np.ndarray
    active_with_compression: np.ndarray
    passive_stretch: np.ndarray
    total: np.ndarray
    tendon_lengths: np.ndarray
    tendon_force: np.ndarray


@dataclass(frozen=True)
class StretchResult:
    time: np.ndarray
    path_length: np.ndarray       # m
    fascicle_length: np.ndarray   # m
    fascicle_velocity: np.ndarray  # L0/s
    path_velocity: float           # L0/s
    compliant_force: np.ndarray   # N
    rigid_force: np.ndarray       # N
    shortening: float             # L0, the largest fascicle shortening during the stretch
    most_negative_velocity: float  # L0/s
    force_error: float            # max |rigid − compliant| / max compliant force


@dataclass(frozen=True)
class ForceVelocity:
    velocities: np.ndarray
    lengths: tuple[float, ...]
    naive: np.ndarray             # (lengths, velocities)
    accounted: np.ndarray
    naive_spread: float
    accounted_spread: float
    shortening_spread: float
    lengthening_spread: float


class Ergometer:
    """The ergometer's two muscles evaluated at chosen fascicle lengths and velocities."""

    def __init__(self, model: CompiledModel) -> None:
        self.model = model
        parameters = dict(zip(model.parameters, model.parameter_defaults))
        self.L0 = parameters["rigid.optimal_fascicle_length"]
        self.tendon = parameters["rigid.tendon_length"]
        self.F0 = parameters["rigid.max_isometric_force"]

    def rigid(self, L: float, V: float, activation: float) -> dict[str, float]:
        x = self.model.state_vector(muscle_states={"rigid.path_length": L * self.L0 + self.tendon})
        r = self.model.input_vector({"rigid.path_velocity": V * self.L0, "rigid.activation": activation})
        return self.model.muscle("rigid", x, r)

    def tendon_force(self, L_SE: float) -> float:
        x = self.model.state_vector(muscle_states={"compliant.path_length": self.L0 + L_SE * self.tendon,
                                                   "compliant.fascicle_length": self.L0})
        return self.model.muscle("compliant", x)["tendon_force"]


def curves(ergometer: Ergometer) -> Curves:
    lengths = np.linspace(0.5, 1.45, 96)
    active, with_compression, stretch, total = [], [], [], []
    for L in lengths:
        on = ergometer.rigid(L, 0.0, 1.0)
        active.append(on["force_length"])
        with_compression.append(on["force_length"] + on["thick_filament_compression"] / ergometer.F0)
        stretch.append(on["passive_stretch"] / ergometer.F0)
        total.append(on["force"] / ergometer.F0)
    tendon_lengths = np.linspace(0.9, 1.03, 60)
    tendon = [ergometer.tendon_force(L) / ergometer.F0 for L in tendon_lengths]
    return Curves(lengths, np.array(active), np.array(with_compression), np.array(stretch), np.array(total),
                  tendon_lengths, np.array(tendon))


def stretch_with_activation(model: CompiledModel, ergometer: Ergometer) -> StretchResult:
    speed = STRETCH_RATE * ergometer.L0
    inputs = {name: [(0.0, speed)] for name in ("compliant.path_velocity", "rigid.path_velocity")}
    inputs.update({name: [(0.0, 0.0), (ACTIVATION_ON, 1.0)] for name in ("compliant.activation", "rigid.activation")})
    start = model.tendon_equilibrium(model.initial_state)
    trajectory = simulate(model, B1_DURATION, 0.002, x0=start, inputs=inputs, rtol=1e-9, atol=1e-12)
    compliant, rigid = [], []
    for t, x in zip(trajectory.time, trajectory.states):
        on = 1.0 if t >= ACTIVATION_ON else 0.0
        r = model.input_vector({"compliant.path_velocity": speed, "rigid.path_velocity": speed,
                                "compliant.activation": on, "rigid.activation": on})
        compliant.append(model.muscle("compliant", x, r))
        rigid.append(model.muscle("rigid", x, r))
    fascicle = np.array([c["fascicle_length"] for c in compliant])
    velocity = np.array([c["fascicle_velocity"] for c in compliant]) / ergometer.L0
    after = trajectory.time >= ACTIVATION_ON
    peak_before_drop = fascicle[after]
    shortening = float(np.max(np.maximum.accumulate(peak_before_drop) - peak_before_drop)) / ergometer.L0
    forces = np.array([c["force"] for c in compliant])
    rigid_forces = np.array([c["force"] for c in rigid])
    return StretchResult(trajectory.time, np.array([c["path_length"] for c in compliant]), fascicle, velocity,
                         STRETCH_RATE, forces, rigid_forces, shortening, float(velocity[after].min()),
                         float(np.abs(rigid_forces - forces).max() / forces.max()))


def _spread(curves: np.ndarray) -> float:
    return float((curves.max(axis=0) - curves.min(axis=0)).max())


def force_velocity_curves(ergometer: Ergometer) -> ForceVelocity:
    """FV curves at LENGTHS. Only velocities at which the unit still pulls at every length are
    kept: faster shortening leaves the fascicle force clipped at zero (the compression element
    outweighs the active force at short lengths), where an experiment measures nothing."""
    candidates = np.concatenate([np.linspace(-3.5, 0.0, 141), np.linspace(0.025, 1.5, 60)])
    pulls = [all(ergometer.rigid(L, V, 1.0)["force"] > 1e-6 * ergometer.F0 for L in LENGTHS) for V in candidates]
    velocities = candidates[np.array(pulls)]
    naive, accounted = [], []
    for L in LENGTHS:
        isometric = ergometer.rigid(L, 0.0, 1.0)
        row_naive, row_accounted = [], []
        for V in velocities:
            out = ergometer.rigid(L, V, 1.0)
            stretch, compression = out["passive_stretch"], out["thick_filament_compression"]
            row_naive.append((out["force"] - stretch) / (isometric["force"] - isometric["passive_stretch"]))
            row_accounted.append((out["force"] - stretch - compression)
                                 / (isometric["force"] - isometric["passive_stretch"] - isometric["thick_filament_compression"]))
        naive.append(row_naive)
        accounted.append(row_accounted)
    naive, accounted = np.array(naive), np.array(accounted)
    shortening = velocities <= 0
    return ForceVelocity(velocities, LENGTHS, naive, accounted, _spread(naive[:, shortening]),
                         _spread(accounted[:, shortening]), _spread(accounted[:, shortening]),
                         _spread(accounted[:, ~shortening]))


#: One style per length of Figs. 10.9/10.11, wide and solid under narrow and dashed, so curves
#: that coincide (the point of those figures) all stay visible.
LENGTH_STYLES = ({"lw": 4.5, "ls": "-", "alpha": 0.45}, {"lw": 3.0, "ls": "-", "alpha": 0.7},
                 {"lw": 1.8, "ls": "--"}, {"lw": 1.0, "ls": ":", "color": "k"})


def curves_figure(c: Curves) -> Figure:
    """Fig. 10.8: fascicle components against length, and the series-elastic curve."""
    fig = new_figure(figsize=(10, 4.2))
    left, right = fig.subplots(1, 2)
    left.plot(c.lengths, c.active, label="active FL")
    left.plot(c.lengths, c.active_with_compression, "--", label="active FL + thick-filament compression")
    left.plot(c.lengths, c.passive_stretch, label="passive stretch (viscosity off)")
    left.plot(c.lengths, c.total, "k", lw=2, alpha=0.6, label="total, maximal activation (≥ 0)")
    left.set_xlabel("fascicle length (L0)")
    left.set_ylabel("force (F0)")
    left.set_ylim(-0.2, 1.6)
    left.legend(fontsize=8)
    left.set_title("Fascicle components (Fig. 10.8)")
    right.plot(c.tendon_lengths, c.tendon_force, "k")
    right.set_xlabel("series-elastic length (L0T)")
    right.set_ylabel("force (F0)")
    right.set_title("Series elasticity")
    fig.tight_layout()
    return fig


def b1_figure(b1: StretchResult) -> Figure:
    """Fig. 10.6: path and fascicle length changes and the force, compliant vs rigid tendon."""
    fig = new_figure(figsize=(7, 6))
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(b1.time, (b1.path_length - b1.path_length[0]) * 1e3, label="whole musculotendon path")
    top.plot(b1.time, (b1.fascicle_length - b1.fascicle_length[0]) * 1e3, label="fascicle")
    top.axvline(ACTIVATION_ON, color="grey", ls=":")
    top.set_ylabel("length change (mm)")
    top.legend(fontsize=8)
    top.set_title("B1: stretch at 1 L0/s, maximal activation from 0.1 s (dotted) (Fig. 10.6)")
    bottom.plot(b1.time, b1.compliant_force, label="compliant tendon (series elasticity)")
    bottom.plot(b1.time, b1.rigid_force, "--", label="series elasticity lumped (rigid tendon)")
    bottom.axvline(ACTIVATION_ON, color="grey", ls=":")
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("force (N)")
    bottom.legend(fontsize=8)
    fig.tight_layout()
    return fig


def b2_figure(fv: ForceVelocity) -> Figure:
    """Fig. 10.9: shortening FV curves at each length, compression element kept / subtracted."""
    shortening = fv.velocities <= 0
    fig = new_figure(figsize=(10, 4.2))
    left, right = fig.subplots(1, 2, sharey=True)
    for k, L in enumerate(fv.lengths):
        left.plot(fv.velocities[shortening], fv.naive[k, shortening], label=f"{L:g} L0", **LENGTH_STYLES[k])
        right.plot(fv.velocities[shortening], fv.accounted[k, shortening], label=f"{L:g} L0", **LENGTH_STYLES[k])
    left.set_title(f"B2: compression not subtracted (spread {fv.naive_spread:.3f})", fontsize=10)
    right.set_title(f"compression subtracted (spread {fv.accounted_spread:.3f})", fontsize=10)
    for axis in (left, right):
        axis.set_xlabel("fascicle velocity (L0/s)")
        axis.legend(fontsize=8, title="fascicle length")
    left.set_ylabel("force / isometric force at that length")
    fig.tight_layout()
    return fig


def b3_figure(fv: ForceVelocity) -> Figure:
    """Fig. 10.11: full FV curves at each length, both passive elements subtracted."""
    fig = new_figure(figsize=(6.5, 4.5))
    axis = fig.subplots()
    for k, L in enumerate(fv.lengths):
        axis.plot(fv.velocities, fv.accounted[k], label=f"{L:g} L0", **LENGTH_STYLES[k])
    axis.axvline(0, color="grey", lw=0.8)
    axis.set_xlabel("fascicle velocity (L0/s)")
    axis.set_ylabel("force / isometric force")
    axis.set_title("B3: full force-velocity curves, passive elements subtracted (Fig. 10.11)", fontsize=10)
    axis.legend(fontsize=8, title="fascicle length")
    fig.tight_layout()
    return fig


def _figures(c: Curves, b1: StretchResult, fv: ForceVelocity, directory: Path) -> dict[str, Path]:
    return {"curves": save(curves_figure(c), directory, "muscle_curves"),
            "b1": save(b1_figure(b1), directory, "muscle_b1_stretch"),
            "b2": save(b2_figure(fv), directory, "muscle_b2_force_velocity"),
            "b3": save(b3_figure(fv), directory, "muscle_b3_force_velocity")}


def _verdict(holds: bool) -> str:
    return "**reproduced**" if holds else "**not reproduced**"


@dataclass(frozen=True)
class MuscleResults:
    """Examples B1–B3's measurements: the ergometer model, the component curves, the B1 stretch
    and the force–velocity curves of B2/B3."""

    model: CompiledModel
    curves: Curves
    stretch: StretchResult
    force_velocity: ForceVelocity


def run() -> MuscleResults:
    """All measurements (no files written)."""
    model = build(bundled_spec("ergometer"))
    ergometer = Ergometer(model)
    return MuscleResults(model=model, curves=curves(ergometer), stretch=stretch_with_activation(model, ergometer),
                         force_velocity=force_velocity_curves(ergometer))


def write(results: MuscleResults, directory: str | Path) -> Path:
    """Write ``muscle.md`` and the figures (PNG, SVG) into ``directory``; return the report."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    c, b1, fv = results.curves, results.stretch, results.force_velocity
    figures = _figures(c, b1, fv, directory)
    shortens = b1.most_negative_velocity < -0.01
    lumping = b1.force_error > 0.10
    b2 = fv.accounted_spread < CONGRUENT and fv.naive_spread > INCONGRUENT
    b3 = fv.shortening_spread < CONGRUENT and fv.lengthening_spread > INCONGRUENT
    peak = c.lengths[np.argmax(c.active)]
    lines = [
        "# Examples B1–B3 — isolated-muscle experiments",
        "",
        "Brown & Loeb (2000), section 2 (Figs. 10.6, 10.8, 10.9, 10.11), after Scott, Brown & Loeb (1996).",
        "Model: `ergometer.toml` — a cat-soleus-like unit (F0 = 20 N, L0 = 38 mm, L0T = 2 L0; sizes chosen),",
        "feline slow-twitch parameters, with a compliant tendon (and junction mass) and with the series",
        "elasticity lumped into a rigid tendon. Measures and thresholds are defined in `nmsgen/studies/muscle.py`.",
        "",
        "## Component curves (Fig. 10.8)",
        "",
        f"Active FL peaks at {peak:.2f} L0 (1 by construction); with the compression element the active force at "
        f"0.6 L0 falls from {np.interp(0.6, c.lengths, c.active):.3f} to {np.interp(0.6, c.lengths, c.active_with_compression):.3f} F0. "
        f"Passive stretch at 1.3 L0 (= Lmax): {np.interp(1.3, c.lengths, c.passive_stretch):.3f} F0. "
        f"Series elasticity at 1 L0T: {np.interp(1.0, c.tendon_lengths, c.tendon_force):.4f} F0.",
        "",
        f"![curves]({figures['curves'].name})",
        "",
        "## B1 — stretch with activation (Fig. 10.6)",
        "",
        f"The whole unit lengthens at {b1.path_velocity:g} L0/s throughout; activation switches to 1 at {ACTIVATION_ON:g} s.",
        f"The fascicle velocity reaches {b1.most_negative_velocity:+.2f} L0/s and the fascicle shortens by up to "
        f"{b1.shortening:.3f} L0 ({b1.shortening * 38:.2f} mm) while the path lengthens.",
        "",
        f"- Claim: the fascicles shorten while the whole muscle lengthens — {_verdict(shortens)} "
        "(threshold: fascicle velocity below −0.01 L0/s during the stretch).",
        f"- Claim: a model that lumps the series elasticity into the fascicles mispredicts force — {_verdict(lumping)}: "
        f"the rigid-tendon force differs by up to {100 * b1.force_error:.0f} % of the peak force (threshold 10 %).",
        "",
        f"![B1]({figures['b1'].name})",
        "",
        "## B2 — shortening force–velocity at several lengths (Fig. 10.9)",
        "",
        f"Lengths {', '.join(f'{L:g}' for L in LENGTHS)} L0, maximal activation, each curve divided by the isometric force at",
        "its length, passive stretch subtracted. Spread = the largest difference between the curves at any velocity.",
        f"Velocities from {fv.velocities.min():.2f} L0/s (faster shortening leaves the force clipped at zero at",
        "0.67 L0, where the compression element outweighs the active force) to 0.",
        "",
        f"- compression element not subtracted: spread {fv.naive_spread:.3f}",
        f"- compression element subtracted: spread {fv.accounted_spread:.3f}",
        f"- Claim: the curves are congruent only when the compression element is accounted for — {_verdict(b2)} "
        f"(thresholds: < {CONGRUENT} congruent, > {INCONGRUENT} not). The congruence is built into the slow-twitch",
        "  parameter set (cV1 = 0: shortening FV independent of length); what the model shows is that the",
        "  compression element alone makes the raw curves diverge at short lengths.",
        "",
        f"![B2]({figures['b2'].name})",
        "",
        "## B3 — the lengthening half depends on length (Fig. 10.11)",
        "",
        f"- shortening halves: spread {fv.shortening_spread:.3f}; lengthening halves: spread {fv.lengthening_spread:.3f}",
        f"- Claim: shortening halves congruent, lengthening halves not — {_verdict(b3)}.",
        "",
        f"![B3]({figures['b3'].name})",
        "",
    ]
    report = directory / "muscle.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return report
