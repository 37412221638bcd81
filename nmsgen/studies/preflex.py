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
squares over the two joints; the residual is reported). With tendons, each muscle's path length
at the initial posture is then set so that the fascicle sits at 0.9 L0 in equilibrium with its
tendon under that pattern.

Claims of section 3.4 and the measures that judge them (thresholds fixed from the chapter's
wording before any result was looked at) are in :data:`CLAIMS`; d is the hand's distance from
its start at 100 ms.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ..compiled import CompiledModel
from ..impedance import EndpointImpedance, directions, ellipse
from ..models import bundled_spec
from ..muscle.registry import muscle_model
from ..simulate import simulate_batch
from ..spec import load_spec, with_muscle_properties
from ..symbolic_model import derive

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
# Set IV's quasi-static impedance: fascicles in steady motion balance their tendons (nmsgen.impedance).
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


@dataclass
class Variant:
    """One property set: its compiled model, patterns, parameter vectors and results."""

    name: str
    model: CompiledModel
    activations: dict[str, dict[str, float]] = field(default_factory=dict)
    a_min: dict[str, float] = field(default_factory=dict)
    residual: dict[str, float] = field(default_factory=dict)
    parameters: dict[str, np.ndarray] = field(default_factory=dict)
    hand: dict[tuple[str, str], np.ndarray] = field(default_factory=dict)       # (pattern, direction) -> (T, 2)
    states: dict[tuple[str, str], np.ndarray] = field(default_factory=dict)   # (T, n_states)
    still: dict[str, float] = field(default_factory=dict)                       # pattern -> max deviation (m)
    impedance: dict[str, dict] = field(default_factory=dict)


def _progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def load_variants(transform=None) -> dict[str, Variant]:
    """Derive and compile every property set's model (I, II, III, FV-only from the no-tendon
    spec, IV from the tendon spec); ``transform`` (Spec -> Spec, e.g. a knockout) is applied last."""
    plain = load_spec(bundled_spec("preflex_arm"))
    tendons = load_spec(bundled_spec("preflex_arm_tendons"))
    variants = {}
    for name in SETS + EXTRA_SETS:
        spec = tendons if name == "IV" else with_muscle_properties(plain, name)
        if transform is not None:
            spec = transform(spec)
        _progress(f"  deriving and compiling property set {name}")
        variants[name] = Variant(name, derive(spec).compile())
    return variants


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


def _static_torques(model: CompiledModel, x: np.ndarray, activations: dict[str, float],
                    base: dict[str, float]) -> np.ndarray:
    """Joint torques of the muscles' fascicle forces at rest (N m)."""
    parameters = model.parameter_vector({**base, **{f"{m}.activation": a for m, a in activations.items()}})
    torque = np.zeros(model.n_coordinates)
    for muscle in FLEXORS + EXTENSORS:
        out, schema = model.muscle(muscle, x, parameters=parameters), model.muscle_schema(muscle)
        for j, joint in enumerate(model.coordinates):
            if joint in schema.moment_arms:
                torque[j] += out[schema.moment_arms[joint]] * out[schema.fascicle_force]
    return torque


def solve_patterns(variant: Variant) -> None:
    """The activation patterns by static equilibrium (see the module docstring)."""
    model = variant.model
    x0 = np.array(model.initial_state)
    gravity_only = model.parameter_vector({f"{m}.activation": 0.0 for m in FLEXORS + EXTENSORS})
    zero = {m: 0.0 for m in FLEXORS + EXTENSORS}
    # Gravity's generalized force: the forcing minus the muscles' own torques, all inactive.
    needed = -(model.forcing(x0, parameters=gravity_only) - _static_torques(model, x0, zero, {}))
    for pattern in PATTERNS:
        fixed, direction = _pattern_form(pattern)
        at_fixed = _static_torques(model, x0, fixed, {})
        step = 0.1  # a probe that keeps every activation in [0, 1]; the static torques are linear in them
        slope = (_static_torques(model, x0, {m: fixed[m] + step * direction[m] for m in fixed}, {}) - at_fixed) / step
        s = float(np.linalg.lstsq(slope[:, None], needed - at_fixed, rcond=None)[0][0])
        activations = {m: fixed[m] + s * direction[m] for m in fixed}
        variant.activations[pattern] = activations
        variant.a_min[pattern] = s
        overrides = {f"{m}.activation": a for m, a in activations.items()}
        if model.equilibrium_states:
            overrides.update(_tendon_path_lengths(model, activations))
        parameters = model.parameter_vector(overrides)
        variant.parameters[pattern] = parameters
        variant.residual[pattern] = float(np.abs(model.forcing(x0, parameters=parameters)).max())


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


def simulate_variant(variant: Variant) -> None:
    """The three recoil directions and the unperturbed run for every pattern, as one batch."""
    model = variant.model
    runs, schedules, parameters = [], [], []
    for pattern in PATTERNS:
        for direction, (cx, cy) in list(DIRECTIONS.items()) + [("unperturbed", (0.0, 0.0))]:
            runs.append((pattern, direction))
            schedules.append({"recoil.x": [(0.0, RECOIL_FORCE * cx), (RECOIL_DURATION, 0.0)],
                              "recoil.y": [(0.0, RECOIL_FORCE * cy), (RECOIL_DURATION, 0.0)]})
            parameters.append(variant.parameters[pattern])
    batch = simulate_batch(model, DURATION, OUTPUT_STEP, None, schedules, parameters, rtol=1e-8, atol=1e-10)
    for k, (pattern, direction) in enumerate(runs):
        states = batch.states[k]
        hand = np.array([model.point("hand", x, parameters[k])[0] for x in states])
        if direction == "unperturbed":
            variant.still[pattern] = float(np.abs(hand - hand[0]).max())
        else:
            variant.hand[(pattern, direction)] = hand
            variant.states[(pattern, direction)] = states


def impedance_variant(variant: Variant) -> None:
    model = variant.model
    x0 = np.array(model.initial_state)
    for pattern in PATTERNS:
        probe = EndpointImpedance(model, "hand", variant.parameters[pattern], tendon_rule=TENDON_RULE)
        stiffness = probe.stiffness_by_displacement(x0, 0.01)
        viscosity = probe.viscosity_by_velocity(x0, 0.10)
        exact_k = probe.stiffness_jacobian(x0)
        no_gravity_k = probe.stiffness_jacobian(x0, gravity=False)
        per_direction = np.array([-(probe.viscosity_jacobian(x0, d) @ (0.10 * d)) for d in directions(24)])
        b_fit = np.linalg.lstsq(0.10 * directions(24), -per_direction, rcond=None)[0].T
        fit_residual = float(np.linalg.norm(per_direction + (0.10 * directions(24)) @ b_fit.T)
                             / np.linalg.norm(per_direction))
        attribution = {}
        if variant.name in ("III", "IV"):
            # Which muscles and components produce the viscosity: mean |B_part v̂| over 8 directions.
            for d in directions(8):
                for part, matrix in probe.viscosity_attribution(x0, d).items():
                    attribution[part] = attribution.get(part, 0.0) + np.linalg.norm(matrix @ d) / 8
        variant.impedance[pattern] = {
            "viscosity_attribution": attribution,
            "stiffness_measured": stiffness, "viscosity_measured": viscosity,
            "stiffness_jacobian": exact_k, "stiffness_jacobian_without_gravity": no_gravity_k,
            "viscosity_per_direction_forces": per_direction, "viscosity_jacobian_fit": b_fit,
            "viscosity_fit_residual": fit_residual,
            "stiffness_ellipse": ellipse(exact_k), "stiffness_ellipse_without_gravity": ellipse(no_gravity_k),
            "viscosity_ellipse": ellipse(b_fit),
        }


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


def run(transform=None) -> tuple[dict[str, Variant], dict[str, float]]:
    """Everything: models, patterns, simulations and impedances (``transform``: see
    :func:`load_variants`). Returns the variants and timings (s)."""
    timings = {}
    start = time.perf_counter()
    variants = load_variants(transform)
    timings["derive_and_compile"] = time.perf_counter() - start
    start = time.perf_counter()
    for variant in variants.values():
        solve_patterns(variant)
    timings["patterns"] = time.perf_counter() - start
    start = time.perf_counter()
    for name, variant in variants.items():
        _progress(f"  simulating property set {name}: 5 patterns x (3 recoil directions + unperturbed)")
        simulate_variant(variant)
    timings["simulations"] = time.perf_counter() - start
    start = time.perf_counter()
    for name in SETS:
        _progress(f"  impedance of property set {name}: 5 patterns x 24 directions, measured and exact")
        impedance_variant(variants[name])
    timings["impedance"] = time.perf_counter() - start
    return variants, timings
