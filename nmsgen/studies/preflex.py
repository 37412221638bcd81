"""Section 3 of Brown & Loeb (2000): preflexes of a perturbed 3-segment arm with six muscles.

The arm (``preflex_arm.toml``; with tendons and muscle masses ``preflex_arm_tendons.toml``) holds
a 1 kg gun with the forearm horizontal; the gun's recoil, 2000 N for 10 ms, pushes the hand in
one of three directions. Activations are constant (no reflexes). Property sets (rows):
I constant force, II FL (active and passive), III FL + FV, IV III + tendons and muscle masses,
and the extra FV-only set. Activation patterns (columns), each holding the posture exactly:
A minimal biarticular, B minimal monoarticular, C biarticular coactivation, D monoarticular
coactivation, E mono- and biarticular coactivation.

Activation patterns are computed from each model by a static-equilibrium solve: a pattern is a
fixed part plus an unknown multiple s of a direction (A: s on the biarticular flexor; C: 0.70 on
both biarticulars, +s/2 on the flexor and −s/2 on the extensor; ...), and s — the minimal
activation a_min — is what makes the muscles' static joint torques cancel gravity (linear least
squares over the two joints, :func:`nmsgen.analyses.posture.holding_activations`; the residual is
reported). With tendons, each muscle's path length
at the initial posture is then set so that the fascicle sits at 0.9 L0 in equilibrium with its
tendon under that pattern.

Claims of section 3.4 and the measures that judge them (thresholds fixed from the chapter's
wording before any result was looked at) are in :data:`CLAIMS`; d is the hand's distance from
its start at 100 ms.

:func:`run` computes everything into an immutable :class:`PreflexResults`;
:func:`nmsgen.studies.preflex_output.write` writes its report, figures and tables.
"""
from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..analyses.impedance import EndpointImpedance, directions, ellipse
from ..analyses.posture import holding_activations
from ..compiled import CompiledModel
from ..models import bundled_spec
from ..muscle.registry import muscle_model
from ..pipeline import build
from ..simulate import simulate_batch
from ..spec import Spec, load_spec, with_muscle_properties
from .options import Knockout

PATTERNS = ("A", "B", "C", "D", "E")
SETS = ("I", "II", "III", "IV")
EXTRA_SETS = ("FV-only",)
RECOIL_FORCE = 2000.0     # N (chapter)
RECOIL_DURATION = 0.010   # s (chapter)
DURATION, OUTPUT_STEP = 0.100, 0.010
DIRECTIONS = {
    "horizontal": (-1.0, 0.0),
    "45 deg up": (-math.cos(math.pi / 4), -math.sin(math.pi / 4)),
    "45 deg down": (-math.cos(math.pi / 4), math.sin(math.pi / 4)),
}
FLEXORS = ("shoulder_flexor", "elbow_flexor", "biarticular_flexor")
EXTENSORS = ("shoulder_extensor", "elbow_extensor", "biarticular_extensor")
MONO = ("shoulder_flexor", "shoulder_extensor", "elbow_flexor", "elbow_extensor")
BI = ("biarticular_flexor", "biarticular_extensor")
COACTIVATION = 0.70
# Set IV's quasi-static impedance: fascicles in steady motion balance their tendons (nmsgen.analyses.impedance).
TENDON_RULE = "force_balance"

CLAIMS = {
    "rows_I_II": ("Rows I and II are nearly identical and insensitive to activation",
                  "for every pattern and direction |d_II − d_I| ≤ 10 % of d_I, and within each of rows I and II "
                  "the spread of d across patterns ≤ 10 % of its mean"),
    "row_III_stops": ("Row III: the arm slows and stops itself as coactivation rises",
                      "in every direction d(III-C, D, E) ≤ 50 % of d(III-A), and the hand speed at 100 ms ≤ 10 % "
                      "of its peak in III-C, D, E"),
    "row_IV_like_III": ("Row IV: tendons and muscle masses do not significantly alter row III",
                        "for every pattern and direction |d_IV − d_III| ≤ 20 % of d_III"),
    "viscosity_CDE": ("Viscosity is large in rows III and IV under C, D and E",
                      "the mean viscosity (mean eigenvalue of the symmetric part, Jacobian) under each of C, D, E "
                      "≥ 3 × the larger of A's and B's, in rows III and IV"),
    "little_stiffness": ("FL offers little resistance compared with FV",
                         "in rows III and IV under C, D, E the mean restoring force of a 1 cm displacement "
                         "< 25 % of that of a 10 cm/s movement (the chapter's 1:10 scaling)"),
    "holds_still": ("Every pattern holds the arm still without a perturbation",
                    "unperturbed, the hand stays within 1e-6 m of its start for 100 ms in every pattern and set"),
    "fv_only": ("FV-only is almost identical to FL + FV (row III)",
                "for every pattern and direction |d_FV-only − d_III| ≤ 20 % of d_III"),
}


@dataclass(frozen=True)
class Patterns:
    """One property set's activation patterns (by pattern letter): the activations, a_min, the
    largest generalized force left at the initial posture (N m) and the parameter vector."""

    model: CompiledModel
    activations: dict[str, dict[str, float]]
    a_min: dict[str, float]
    residual: dict[str, float]
    parameters: dict[str, np.ndarray]


@dataclass(frozen=True)
class Motion:
    """One property set's simulations: hand paths and states by (pattern, direction), (T, 2) and
    (T, n_states), and each pattern's largest unperturbed hand deviation (m)."""

    hand: dict[tuple[str, str], np.ndarray]
    states: dict[tuple[str, str], np.ndarray]
    still: dict[str, float]


@dataclass(frozen=True)
class Variant:
    """One property set's results: its compiled model, patterns, parameter vectors, motions and
    impedance (by pattern; empty for the extra sets)."""

    name: str
    model: CompiledModel
    activations: dict[str, dict[str, float]]
    a_min: dict[str, float]
    residual: dict[str, float]
    parameters: dict[str, np.ndarray]
    hand: dict[tuple[str, str], np.ndarray]      # (pattern, direction) -> (T, 2)
    states: dict[tuple[str, str], np.ndarray]    # (T, n_states)
    still: dict[str, float]                      # pattern -> max deviation (m)
    impedance: dict[str, dict]


@dataclass(frozen=True)
class PreflexResults:
    """The study's results: every property set's :class:`Variant`, timings (s) and, with a
    knockout, the knocked-out study's results and the knockout's description."""

    variants: dict[str, Variant]
    timings: dict[str, float]
    knocked: PreflexResults | None = None
    knockout_description: str = ""


def progress(message: str) -> None:
    """One line of progress on standard error (the study takes tens of seconds)."""
    print(message, file=sys.stderr, flush=True)


def load_models(transform: Callable[[Spec], Spec] | None = None) -> dict[str, CompiledModel]:
    """Derive and compile every property set's model (I, II, III, FV-only from the no-tendon
    spec, IV from the tendon spec); ``transform`` (Spec -> Spec, e.g. a knockout) is applied last."""
    plain = load_spec(bundled_spec("preflex_arm"))
    tendons = load_spec(bundled_spec("preflex_arm_tendons"))
    models = {}
    for name in SETS + EXTRA_SETS:
        spec = tendons if name == "IV" else with_muscle_properties(plain, name)
        if transform is not None:
            spec = transform(spec)
        progress(f"  deriving and compiling property set {name}")
        models[name] = build(spec)
    return models


def _pattern_form(pattern: str) -> tuple[dict[str, float], dict[str, float]]:
    """(fixed part, direction of the unknown a_min) of a pattern."""
    fixed = {m: 0.0 for m in FLEXORS + EXTENSORS}
    direction = dict(fixed)
    if pattern == "A":
        direction["biarticular_flexor"] = 1.0
    elif pattern == "B":
        direction["shoulder_flexor"] = direction["elbow_flexor"] = 1.0
    elif pattern in ("C", "D"):
        muscles = BI if pattern == "C" else MONO
        for m in muscles:
            fixed[m] = COACTIVATION
            direction[m] = 0.5 if m in FLEXORS else -0.5
    else:
        for m in FLEXORS + EXTENSORS:
            fixed[m] = COACTIVATION / 2
            direction[m] = 0.25 if m in FLEXORS else -0.25
    return fixed, direction


def solve_patterns(model: CompiledModel) -> Patterns:
    """The activation patterns by static equilibrium (see the module docstring)."""
    x0 = np.array(model.initial_state)
    activations, a_min, residual, vectors = {}, {}, {}, {}
    for pattern in PATTERNS:
        fixed, direction = _pattern_form(pattern)
        # a probe of 0.1 keeps every activation in [0, 1]; the static torques are linear in them
        holding = holding_activations(model, x0, FLEXORS + EXTENSORS, fixed, direction, probe=0.1)
        activations[pattern] = holding.activations
        a_min[pattern] = holding.scale
        overrides = {f"{m}.activation": a for m, a in holding.activations.items()}
        if model.equilibrium_states:
            overrides.update(_tendon_path_lengths(model, holding.activations))
        parameters = model.parameter_vector(overrides)
        vectors[pattern] = parameters
        residual[pattern] = float(np.abs(model.forcing(x0, parameters=parameters)).max())
    return Patterns(model=model, activations=activations, a_min=a_min, residual=residual, parameters=vectors)


def _tendon_path_lengths(model: CompiledModel, activations: dict[str, float]) -> dict[str, float]:
    """Path lengths at the initial posture putting each fascicle at 0.9 L0 in equilibrium with its
    tendon under ``activations``: tendon length from the muscle model (Brown–Scott–Loeb: the
    inverse series-elastic curve)."""
    x0 = np.array(model.initial_state)
    parameters = model.parameter_vector({f"{m}.activation": a for m, a in activations.items()})
    values = dict(zip(model.parameters, parameters))
    lengths = {}
    for muscle in FLEXORS + EXTENSORS:
        out, schema = model.muscle(muscle, x0, parameters=parameters), model.muscle_schema(muscle)
        own = {name.rpartition(".")[2]: value for name, value in values.items() if name.rpartition(".")[0] == muscle}
        tendon = muscle_model(model.muscle_models[muscle]).tendon_length(out[schema.fascicle_force], own)
        lengths[f"{muscle}.path_length"] = out[schema.fascicle_length] + tendon
    return lengths


def volume(activations: dict[str, float], model: CompiledModel) -> float:
    """Activated muscle volume Σ a F0 L0 / σ, in units of the monoarticulars' F0·L0 (volume ∝ PCSA × L0)."""
    values = dict(zip(model.parameters, model.parameter_defaults))
    unit = values["shoulder_flexor.max_isometric_force"] * values["shoulder_flexor.optimal_fascicle_length"]
    return sum(a * values[f"{m}.max_isometric_force"] * values[f"{m}.optimal_fascicle_length"] / unit
               for m, a in activations.items())


def simulate_variant(model: CompiledModel, parameters: dict[str, np.ndarray]) -> Motion:
    """The three recoil directions and the unperturbed run for every pattern (``parameters``: by
    pattern), as one batch."""
    runs, schedules, vectors = [], [], []
    for pattern in PATTERNS:
        for direction, (cx, cy) in list(DIRECTIONS.items()) + [("unperturbed", (0.0, 0.0))]:
            runs.append((pattern, direction))
            schedules.append({"recoil.x": [(0.0, RECOIL_FORCE * cx), (RECOIL_DURATION, 0.0)],
                              "recoil.y": [(0.0, RECOIL_FORCE * cy), (RECOIL_DURATION, 0.0)]})
            vectors.append(parameters[pattern])
    batch = simulate_batch(model, DURATION, OUTPUT_STEP, None, schedules, vectors, rtol=1e-8, atol=1e-10)
    hands, all_states, still = {}, {}, {}
    for k, (pattern, direction) in enumerate(runs):
        states = batch.states[k]
        hand = np.array([model.point("hand", x, vectors[k])[0] for x in states])
        if direction == "unperturbed":
            still[pattern] = float(np.abs(hand - hand[0]).max())
        else:
            hands[(pattern, direction)] = hand
            all_states[(pattern, direction)] = states
    return Motion(hand=hands, states=all_states, still=still)


def impedance_variant(name: str, model: CompiledModel, parameters: dict[str, np.ndarray]) -> dict[str, dict]:
    """Property set ``name``'s impedance at the initial posture under each pattern (``parameters``:
    by pattern): measured and exact stiffness and viscosity, ellipses, and for sets III and IV the
    viscosity by muscle and component."""
    x0 = np.array(model.initial_state)
    impedance = {}
    for pattern in PATTERNS:
        probe = EndpointImpedance(model, "hand", parameters[pattern], tendon_rule=TENDON_RULE)
        stiffness = probe.stiffness_by_displacement(x0, 0.01)
        viscosity = probe.viscosity_by_velocity(x0, 0.10)
        exact_k = probe.stiffness_jacobian(x0)
        no_gravity_k = probe.stiffness_jacobian(x0, gravity=False)
        per_direction = np.array([-(probe.viscosity_jacobian(x0, d) @ (0.10 * d)) for d in directions(24)])
        b_fit = np.linalg.lstsq(0.10 * directions(24), -per_direction, rcond=None)[0].T
        fit_residual = float(np.linalg.norm(per_direction + (0.10 * directions(24)) @ b_fit.T)
                             / np.linalg.norm(per_direction))
        attribution = {}
        if name in ("III", "IV"):
            # Which muscles and components produce the viscosity: mean |B_part v̂| over 8 directions.
            for d in directions(8):
                for part, matrix in probe.viscosity_attribution(x0, d).items():
                    attribution[part] = attribution.get(part, 0.0) + np.linalg.norm(matrix @ d) / 8
        impedance[pattern] = {
            "viscosity_attribution": attribution,
            "stiffness_measured": stiffness, "viscosity_measured": viscosity,
            "stiffness_jacobian": exact_k, "stiffness_jacobian_without_gravity": no_gravity_k,
            "viscosity_per_direction_forces": per_direction, "viscosity_jacobian_fit": b_fit,
            "viscosity_fit_residual": fit_residual,
            "stiffness_ellipse": ellipse(exact_k), "stiffness_ellipse_without_gravity": ellipse(no_gravity_k),
            "viscosity_ellipse": ellipse(b_fit),
        }
    return impedance


def displacement(variant: Variant, pattern: str, direction: str) -> float:
    hand = variant.hand[(pattern, direction)]
    return float(np.linalg.norm(hand[-1] - hand[0]))


def final_speed_ratio(variant: Variant, pattern: str, direction: str) -> float:
    hand = variant.hand[(pattern, direction)]
    speeds = np.linalg.norm(np.diff(hand, axis=0), axis=1) / OUTPUT_STEP
    return float(speeds[-1] / speeds.max())


def evaluate_claims(variants: dict[str, Variant]) -> dict[str, dict]:
    d = {(s, p, k): displacement(variants[s], p, k) for s in SETS + EXTRA_SETS for p in PATTERNS for k in DIRECTIONS}
    results = {}

    def relative(a, b):
        return abs(a - b) / b

    worst_I_II = max(relative(d["II", p, k], d["I", p, k]) for p in PATTERNS for k in DIRECTIONS)
    spreads = {s: max((max(d[s, p, k] for p in PATTERNS) - min(d[s, p, k] for p in PATTERNS))
                      / np.mean([d[s, p, k] for p in PATTERNS]) for k in DIRECTIONS) for s in ("I", "II")}
    results["rows_I_II"] = {"holds": worst_I_II <= 0.10 and max(spreads.values()) <= 0.10,
                            "numbers": f"largest |d_II − d_I|/d_I = {100 * worst_I_II:.1f} %; spread across patterns: "
                                       f"row I {100 * spreads['I']:.1f} %, row II {100 * spreads['II']:.1f} %"}
    ratios = {(p, k): d["III", p, k] / d["III", "A", k] for p in "CDE" for k in DIRECTIONS}
    speeds = {(p, k): final_speed_ratio(variants["III"], p, k) for p in "CDE" for k in DIRECTIONS}
    results["row_III_stops"] = {
        "holds": max(ratios.values()) <= 0.5 and max(speeds.values()) <= 0.10,
        "numbers": f"largest d(III-C/D/E)/d(III-A) = {max(ratios.values()):.2f}; largest final/peak hand speed "
                   f"{max(speeds.values()):.2f}"}
    worst_IV = max(relative(d["IV", p, k], d["III", p, k]) for p in PATTERNS for k in DIRECTIONS)
    results["row_IV_like_III"] = {"holds": worst_IV <= 0.20,
                                  "numbers": f"largest |d_IV − d_III|/d_III = {100 * worst_IV:.1f} %"}

    def mean_viscosity(s, p):
        return float(np.mean(variants[s].impedance[p]["viscosity_ellipse"].axes))

    factors = {(s, p): mean_viscosity(s, p) / max(mean_viscosity(s, "A"), mean_viscosity(s, "B"))
               for s in ("III", "IV") for p in "CDE"}
    results["viscosity_CDE"] = {"holds": min(factors.values()) >= 3.0,
                                "numbers": "mean viscosity relative to max(A, B): " + ", ".join(
                                    f"{s}-{p} {v:.1f}×" for (s, p), v in factors.items())}

    def mean_force(measurement):
        return float(np.mean(np.linalg.norm(measurement.forces, axis=1)))

    force_ratio = {(s, p): mean_force(variants[s].impedance[p]["stiffness_measured"])
                   / mean_force(variants[s].impedance[p]["viscosity_measured"]) for s in ("III", "IV") for p in "CDE"}
    results["little_stiffness"] = {"holds": max(force_ratio.values()) < 0.25,
                                   "numbers": "1 cm force / 10 cm/s force: " + ", ".join(
                                       f"{s}-{p} {v:.2f}" for (s, p), v in force_ratio.items())}
    still = max(v for s in SETS + EXTRA_SETS for v in variants[s].still.values())
    results["holds_still"] = {"holds": still <= 1e-6, "numbers": f"largest deviation {still:.1e} m"}
    worst_fv = max(relative(d["FV-only", p, k], d["III", p, k]) for p in PATTERNS for k in DIRECTIONS)
    results["fv_only"] = {"holds": worst_fv <= 0.20, "numbers": f"largest |d_FV − d_III|/d_III = {100 * worst_fv:.1f} %"}
    return results


def _study(transform: Callable[[Spec], Spec] | None) -> PreflexResults:
    """Models, patterns, simulations and impedances of every property set, timed (s)."""
    timings = {}
    begin = start = time.perf_counter()
    models = load_models(transform)
    timings["derive_and_compile"] = time.perf_counter() - start
    start = time.perf_counter()
    patterns = {name: solve_patterns(model) for name, model in models.items()}
    timings["patterns"] = time.perf_counter() - start
    start = time.perf_counter()
    motions = {}
    for name, model in models.items():
        progress(f"  simulating property set {name}: 5 patterns x (3 recoil directions + unperturbed)")
        motions[name] = simulate_variant(model, patterns[name].parameters)
    timings["simulations"] = time.perf_counter() - start
    start = time.perf_counter()
    impedances = {}
    for name in SETS:
        progress(f"  impedance of property set {name}: 5 patterns x 24 directions, measured and exact")
        impedances[name] = impedance_variant(name, models[name], patterns[name].parameters)
    timings["impedance"] = time.perf_counter() - start
    timings["total"] = time.perf_counter() - begin
    variants = {name: Variant(name=name, model=model, activations=patterns[name].activations,
                              a_min=patterns[name].a_min, residual=patterns[name].residual,
                              parameters=patterns[name].parameters, hand=motions[name].hand,
                              states=motions[name].states, still=motions[name].still,
                              impedance=impedances.get(name, {}))
                for name, model in models.items()}
    return PreflexResults(variants=variants, timings=timings)


def run(knockout: Knockout | None = None) -> PreflexResults:
    """The whole study; with a ``knockout``, also the study knocked out (its ``knocked`` results)."""
    baseline = _study(None)
    if knockout is None:
        return baseline
    progress(f"  knockout: {knockout.description}")
    return dataclasses.replace(baseline, knocked=_study(knockout.transform), knockout_description=knockout.description)
