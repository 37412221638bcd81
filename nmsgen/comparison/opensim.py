"""nmsgen's build of an OpenSim model against OpenSim, quantity by quantity (the issue's tolerances).

At ``states`` random states (seeded: coordinates uniform in the inner 90 % of their ranges,
clipped to ±3; ±0.5 about the initial value without a range; speeds uniform in [−2, 2] per s):

- skeleton accelerations with all forces removed (gravity kept): |Δu̇ᵢ| / max(‖u̇_OpenSim‖, 1),
  tolerance :data:`ACCELERATION_RTOL`;
- every muscle's path length and its moment arm about every coordinate: |Δ| in m, tolerance
  :data:`PATH_TOLERANCE`, :data:`WRAPPED_PATH_TOLERANCE` where OpenSim has a wrap object active
  (not compared, and listed, where a conditional point's coordinate lies within half of
  :data:`~nmsgen.muscle.pathways.CONDITIONAL_TRANSITION` of its range's end: nmsgen blends the
  point in smoothly there, by design, where OpenSim's length jumps);
- DeGrooteFregly2016Muscles (imported as unsubstituted ``de_groote_2016`` muscles) at a random
  activation (and normalized tendon force, compliant tendon): fiber and tendon force,
  |ΔF| / max(|F_OpenSim|, 1 N), tolerance :data:`FORCE_RTOL`;

and a forward simulation from the spec's initial state (or given coordinates' values and speeds)
for ``duration`` s at zero inputs (zero
excitations): with the muscles when OpenSim's force set is exactly the spec's unsubstituted De
Groote muscles, else of the skeleton with all forces removed; the largest coordinate difference
(rad or m) over the output times, tolerance :data:`SIMULATION_TOLERANCE`. A row reports, per
coordinate or muscle, the state (or time) where the difference is largest relative to its tolerance.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..compiled import CompiledModel
from ..errors import NmsgenError
from ..muscle.pathways import CONDITIONAL_TRANSITION
from ..pipeline import build
from ..simulate import simulate
from ..spec.records import ConditionalPathPoint, Spec

ACCELERATION_RTOL = 1e-9
PATH_TOLERANCE = 1e-9            # m
WRAPPED_PATH_TOLERANCE = 1e-6    # m, where a wrap object is active in OpenSim
FORCE_RTOL = 1e-6
SIMULATION_TOLERANCE = 1e-5      # rad or m
SPEED_RANGE = 2.0                # rad/s or m/s, the sampled speeds' bound
OUTPUT_TIMES = 10                # the simulation is compared at this many times


@dataclass(frozen=True, kw_only=True)
class Row:
    """One coordinate's or muscle's largest difference, where it is, and its tolerance."""

    item: str
    largest: float
    where: str
    tolerance: float

    @property
    def passed(self) -> bool:
        return bool(self.largest <= self.tolerance)


@dataclass(frozen=True, kw_only=True)
class Quantity:
    """A compared quantity: its title, the measure of its differences, rows and a note."""

    title: str
    measure: str
    rows: tuple[Row, ...]
    note: str = ""

    @property
    def passed(self) -> bool:
        return all(row.passed for row in self.rows)


@dataclass(frozen=True, kw_only=True)
class Comparison:
    """A whole comparison: the model, the settings, OpenSim's version, the quantities, notes."""

    model: str
    spec: str
    opensim_version: str
    states: int
    seed: int
    duration: float
    quantities: tuple[Quantity, ...]
    notes: tuple[str, ...]

    @property
    def passed(self) -> bool:
        return all(quantity.passed for quantity in self.quantities)


def skeleton_of(spec: Spec) -> Spec:
    """The spec without its muscles (and the reflexes that drive them): all forces removed."""
    return dataclasses.replace(spec, muscles=(), reflexes=())


def unsubstituted_de_groote(spec: Spec) -> tuple[str, ...]:
    """The spec's De Groote muscles that stand for OpenSim's own DeGrooteFregly2016Muscles."""
    return tuple(m.name for m in spec.muscles
                 if m.model == "de_groote_2016" and m.hill is not None and not m.hill.substituted_from)


def sample_states(compiled: CompiledModel, count: int, rng: np.random.Generator) -> list[dict]:
    """``count`` states ``{"q": {...}, "u": {...}}`` within the coordinates' ranges."""
    n = compiled.n_coordinates
    states = []
    for _ in range(count):
        q, u = {}, {}
        for name, bounds, initial in zip(compiled.coordinates, compiled.joint_ranges, compiled.initial_state[:n]):
            low, high = (max(bounds[0], -3.0), min(bounds[1], 3.0)) if bounds else (initial - 0.5, initial + 0.5)
            margin = 0.05 * (high - low) if high > low else 0.0
            q[name] = float(rng.uniform(low + margin, high - margin)) if high > low else float(low)
            u[name] = float(rng.uniform(-SPEED_RANGE, SPEED_RANGE))
        states.append({"q": q, "u": u})
    return states


def _activation(compiled: CompiledModel, muscle: str) -> tuple[str, str] | None:
    """Where the muscle's activation lives: ("state"|"input", name), or None when constant."""
    for kind, names in (("state", compiled.muscle_states), ("input", compiled.inputs)):
        if f"{muscle}.activation" in names:
            return kind, f"{muscle}.activation"
    return None


def sample_muscle_states(compiled: CompiledModel, spec: Spec, muscles: tuple[str, ...], count: int,
                         rng: np.random.Generator) -> list[dict]:
    """Per state, each De Groote muscle's activation (random in [0.05, 1], or its constant) and
    normalized tendon force (random in [0.05, 1]; used for a compliant tendon)."""
    constant = {m.name: m.fibers[0].activation.level for m in spec.muscles}
    out = []
    for _ in range(count):
        entry = {}
        for muscle in muscles:
            given = _activation(compiled, muscle)
            activation = float(rng.uniform(0.05, 1.0))
            entry[muscle] = {"activation": activation if given else constant[muscle],
                             "normalized_tendon_force": float(rng.uniform(0.05, 1.0))}
        out.append(entry)
    return out


def _state_and_inputs(compiled: CompiledModel, sample: dict, muscles: dict) -> tuple[np.ndarray, np.ndarray]:
    muscle_states, inputs = {}, {}
    for muscle, values in muscles.items():
        given = _activation(compiled, muscle)
        if given:
            (muscle_states if given[0] == "state" else inputs)[given[1]] = values["activation"]
        if f"{muscle}.normalized_tendon_force" in compiled.muscle_states:
            muscle_states[f"{muscle}.normalized_tendon_force"] = values["normalized_tendon_force"]
    return (compiled.state_vector(sample["q"], sample["u"], muscle_states), compiled.input_vector(inputs))


def _worst(candidates: list[tuple[float, str, float]], item: str) -> Row:
    """The candidate (difference, where, tolerance) largest relative to its tolerance."""
    difference, where, tolerance = max(candidates, key=lambda c: (c[0] / c[2] if math.isfinite(c[0]) else math.inf))
    return Row(item=item, largest=float(difference) if math.isfinite(difference) else math.inf, where=where,
               tolerance=tolerance)


def compare_accelerations(skeleton: CompiledModel, states: list[dict], theirs: list[dict]) -> Quantity:
    n = skeleton.n_coordinates
    candidates = {c: [] for c in skeleton.coordinates}
    for k, (sample, expected) in enumerate(zip(states, theirs)):
        ours = skeleton.forward_dynamics(skeleton.state_vector(sample["q"], sample["u"]))[n:2 * n]
        reference = np.array([expected[c] for c in skeleton.coordinates])
        scale = max(float(np.linalg.norm(reference)), 1.0)
        for c, a, b in zip(skeleton.coordinates, ours, reference):
            candidates[c].append((abs(a - b) / scale, f"state {k + 1}", ACCELERATION_RTOL))
    return Quantity(title="Skeleton accelerations, all forces removed", measure="relative",
                    rows=tuple(_worst(v, c) for c, v in candidates.items()))


def in_transition(spec: Spec, muscle: str, q: dict) -> str:
    """Why the muscle's path is in a conditional point's smooth transition at ``q`` (its
    coordinate within δ/2 of a range end, where OpenSim's length jumps), or ""."""
    for point in next(m for m in spec.muscles if m.name == muscle).path:
        if isinstance(point, ConditionalPathPoint) and point.coordinate in q:
            half = min(CONDITIONAL_TRANSITION, (point.range[1] - point.range[0]) / 2) / 2
            for end in point.range:
                if abs(q[point.coordinate] - end) < half:
                    return f"{point.coordinate} = {q[point.coordinate]:.6g} within {half:g} of its conditional point's range end {end:g}"
    return ""


def compare_paths(compiled: CompiledModel, spec: Spec, muscles: tuple[str, ...], states: list[dict],
                  theirs: list[dict]) -> tuple[Quantity, Quantity, tuple[str, ...]]:
    """Path lengths and moment arms; a muscle at a state where nmsgen's path blends a conditional
    point in (documented: smooth where OpenSim's length jumps) is not compared, and listed."""
    lengths, arms, skipped = {m: [] for m in muscles}, {m: [] for m in muscles}, []
    for k, (sample, expected) in enumerate(zip(states, theirs)):
        x = compiled.state_vector(sample["q"], sample["u"])
        for muscle in muscles:
            values = expected[muscle]
            why = in_transition(spec, muscle, sample["q"])
            if why:
                skipped.append(f"{muscle} at state {k + 1} not compared: {why} (nmsgen's smooth transition; "
                               "OpenSim's length jumps there)")
                continue
            wrapped = bool(values["wrapped"])
            tolerance = WRAPPED_PATH_TOLERANCE if wrapped else PATH_TOLERANCE
            where = f"state {k + 1}" + (" (wrap active)" if wrapped else "")
            schema = compiled.muscle_schema(muscle)
            outputs = compiled.muscle(muscle, x)
            lengths[muscle].append((abs(outputs[schema.path_length] - values["length"]), where, tolerance))
            for c, arm in zip(compiled.coordinates, schema.moment_arm_values(outputs, compiled.coordinates)):
                arms[muscle].append((abs(arm - values["moment_arms"][c]), f"{where}, {c}", tolerance))
    note = "" if muscles else "no muscle of the spec is in the OpenSim model"
    return (Quantity(title="Path lengths", measure="m", note=note,
                     rows=tuple(_worst(v, m) for m, v in lengths.items() if v)),
            Quantity(title="Moment arms", measure="m", note=note, rows=tuple(_worst(v, m) for m, v in arms.items() if v)),
            tuple(skipped))


def compare_forces(compiled: CompiledModel, states: list[dict], muscle_states: list[dict],
                   theirs: list[dict]) -> tuple[Quantity, Quantity]:
    outputs_of = {"fiber_force": "fiber_force", "tendon_force": "force"}
    found = {key: {} for key in outputs_of}
    for k, (sample, given, expected) in enumerate(zip(states, muscle_states, theirs)):
        x, r = _state_and_inputs(compiled, sample, given)
        for muscle, values in expected.items():
            outputs = compiled.muscle(muscle, x, r)
            for key, ours in outputs_of.items():
                scale = max(abs(values[key]), 1.0)
                found[key].setdefault(muscle, []).append((abs(outputs[ours] - values[key]) / scale,
                                                          f"state {k + 1}", FORCE_RTOL))
    note = "" if found["fiber_force"] else "no DeGrooteFregly2016Muscle imported as an unsubstituted de_groote_2016 muscle"
    return tuple(Quantity(title=title, measure="relative", note=note,
                          rows=tuple(_worst(v, m) for m, v in found[key].items()))
                 for key, title in (("fiber_force", "De Groote fiber force"), ("tendon_force", "De Groote tendon force")))


def initial_coordinates(compiled: CompiledModel, initial: Mapping[str, float]) -> tuple[dict, dict]:
    """The simulation's initial coordinates and speeds: the spec's, with ``initial``
    (``{"<coordinate>.angle" | ".position" | ".speed": value}``, rad or m, per s) replaced."""
    n = compiled.n_coordinates
    q = dict(zip(compiled.coordinates, compiled.initial_state[:n]))
    u = dict(zip(compiled.coordinates, compiled.initial_state[n:2 * n]))
    for name, value in initial.items():
        owner, _, quantity = name.rpartition(".")
        if owner in compiled.coordinates and quantity in (compiled.value_name(owner), "speed"):
            (u if quantity == "speed" else q)[owner] = float(value)
        else:
            known = ", ".join(f"{c}.{compiled.value_name(c)}" for c in compiled.coordinates)
            raise NmsgenError(f"--set {name}: not an initial coordinate value or speed of '{compiled.name}' "
                              f"(give COORDINATE.{{angle|position|speed}}: {known}, ...)")
    try:
        compiled.state_vector(q, u)   # the value rules (finite, within bounds)
    except NmsgenError as error:
        raise NmsgenError(f"--set: {error}") from None
    return q, u


def simulation_request(duration: float, muscles: tuple[str, ...], q: dict, u: dict) -> dict:
    return {"duration": duration, "step": duration / OUTPUT_TIMES, "muscles": list(muscles), "q": q, "u": u}


def compare_simulation(compiled: CompiledModel, duration: float, theirs: dict, q: dict, u: dict,
                       start: str = "spec") -> Quantity:
    x0 = compiled.state_vector(q, u)
    x0 = compiled.tendon_equilibrium(x0) if compiled.equilibrium_states else x0
    trajectory = simulate(compiled, duration, duration / OUTPUT_TIMES, x0, rtol=1e-11, atol=1e-11)
    candidates = {c: [] for c in compiled.coordinates}
    for time, values in zip(theirs["times"], theirs["values"]):
        k = int(np.argmin(np.abs(trajectory.time - time)))
        for j, c in enumerate(compiled.coordinates):
            candidates[c].append((abs(trajectory.angles[k, j] - values[c]), f"t = {time:.3g} s", SIMULATION_TOLERANCE))
    origin = "spec's" if start == "spec" else "given (--set)"
    forces = "with its muscles at zero excitation" if theirs["forces"] == "muscles" else \
        f"of the skeleton, all forces removed ({theirs['reason']})"
    return Quantity(title=f"Forward simulation, {duration:g} s", measure="rad or m",
                    rows=tuple(_worst(v, c) for c, v in candidates.items()),
                    note=f"from the {origin} initial state, {forces}")


def compare_with_opensim(model: str | Path, spec: Spec, run_opensim, states: int = 10, seed: int = 0,
                         duration: float = 0.5, spec_label: str = "", notes: tuple[str, ...] = (),
                         initial: Mapping[str, float] | None = None) -> Comparison:
    """Compare ``spec`` (built with nmsgen) with the ``.osim`` file ``model`` in OpenSim;
    ``run_opensim(request) -> answer`` runs the OpenSim side (:func:`nmsgen.comparison.peer.run_opensim_side`);
    ``initial`` replaces coordinates' initial values or speeds of the simulation (``"knee.angle"``)."""
    full = build(spec)
    q0, u0 = initial_coordinates(full, initial or {})
    skeleton = build(skeleton_of(spec)) if spec.muscles else full
    rng = np.random.default_rng(seed)
    samples = sample_states(full, states, rng)
    de_groote = unsubstituted_de_groote(spec)
    muscle_samples = sample_muscle_states(full, spec, de_groote, states, rng)
    answer = run_opensim({"model": str(Path(model).resolve()), "coordinates": list(full.coordinates),
                          "states": samples, "muscle_states": muscle_samples,
                          "simulation": simulation_request(duration, de_groote, q0, u0)})
    if answer.get("missing_coordinates"):
        raise NmsgenError(f"{model}: OpenSim's model has no coordinate {', '.join(answer['missing_coordinates'])} of "
                          f"{spec_label or 'the spec'} (the spec must keep OpenSim's coordinate names)")
    in_opensim = set(answer["paths"][0]) if answer["paths"] else set()
    muscles = tuple(m.name for m in spec.muscles if m.name in in_opensim)
    listed = [f"muscles of the OpenSim model not in the spec (not compared): {', '.join(sorted(in_opensim - set(muscles)))}"
              ] if in_opensim - set(muscles) else []
    listed += [f"muscles of the spec not in the OpenSim model: {', '.join(m.name for m in spec.muscles if m.name not in in_opensim)}"
               ] if set(m.name for m in spec.muscles) - in_opensim else []
    *paths, skipped = compare_paths(full, spec, muscles, samples, answer["paths"])
    forces = compare_forces(full, samples, muscle_samples, answer["muscle_forces"])
    simulated = full if answer["simulation"]["forces"] == "muscles" else skeleton
    quantities = (compare_accelerations(skeleton, samples, answer["accelerations"]), *paths, *forces,
                  compare_simulation(simulated, duration, answer["simulation"], q0, u0, "set" if initial else "spec"))
    return Comparison(model=str(model), spec=spec_label, opensim_version=answer["opensim_version"], states=states,
                      seed=seed, duration=duration, quantities=quantities, notes=(*notes, *listed, *skipped))


__all__ = ["ACCELERATION_RTOL", "FORCE_RTOL", "PATH_TOLERANCE", "SIMULATION_TOLERANCE", "WRAPPED_PATH_TOLERANCE",
           "Comparison", "Quantity", "Row", "compare_with_opensim", "sample_states", "skeleton_of"]
