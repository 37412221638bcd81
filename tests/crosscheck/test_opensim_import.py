"""OpenSim 4.6 models imported with ``nmsgen import-osim``, built with nmsgen and compared with
OpenSim at random states (the issue's tolerances).

The models are built with OpenSim's API, at test time, by tests/crosscheck/opensim/build_osim_models.py
(in OpenSim's own venv), which also computes OpenSim's reference values. Expected values come
from OpenSim only; the importer and nmsgen never see them.

Which checks need which stream (issue 10): ``arm`` and ``spatial`` use only pin, gimbal and
universal joints, a weld and fixed path points (pass on i10-osim alone). ``planar_base``,
``spline_knee`` and ``coupler`` need the planar, custom and coupler joints (i10-joints);
``spline_knee``'s conditional and moving points need i10-paths. ``wrapped`` and
``wrapped_spatial`` wrap a muscle over a WrapCylinder at the elbow, their elbows sampled over the
whole range so that the wrap is active in some states and not in others (asserted: OpenSim's
length exceeds the straight polyline through the points exactly where it wraps); see
:func:`test_wrapped_paths_match_opensim` for what is compared there. De
Groote forces and the muscle-driven simulation need the de_groote_2016 model (i10-hill). Until a muscle model is
registered as ``de_groote_2016``, path lengths and moment arms are checked on a geometry probe:
the imported paths unchanged, the muscles' other keys replaced by a slack Brown-Scott-Loeb muscle
without tendon (path geometry does not depend on the muscle model).
"""
from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest

import nmsgen
from nmsgen.muscle.registry import registered_models
from nmsgen.osim import import_osim
from nmsgen.spec import parse_spec
from nmsgen.spec.validation import validate_spec
from tests.support.opensim_peer import run_in_opensim

pytestmark = pytest.mark.crosscheck

SCRIPT = Path(__file__).parent / "opensim" / "build_osim_models.py"
MODELS = ("arm", "spatial", "planar_base", "spline_knee", "coupler", "wrapped", "wrapped_spatial", "massless")
WRAPPED = ("wrapped", "wrapped_spatial")
ACCELERATION_RTOL = 1e-9
PATH_TOLERANCE = 1e-9                # m, paths that do not wrap
WRAPPED_TOLERANCE = 1e-6             # m, an active wrap whose end points are at one height along the axis
#: Measured (seed 10, 18 states): where the helical wrap of ``wrapped_spatial`` is active OpenSim's
#: length exceeds nmsgen's shortest path by up to 2.5e-5 m and its moment arms differ from nmsgen's
#: by up to 7.0e-4 m, and from −∂L/∂q of its own length (central differences) by up to 6.2e-4 m.
HELICAL_LENGTH_EXCESS = 5e-5         # m
HELICAL_ARM_DIFFERENCE = 1.5e-3      # m
FORCE_RTOL = 1e-6
ANGLE_TOLERANCE = 1e-5               # rad, the 0.5-s simulation
#: OpenSim's muscle outputs -> nmsgen's (the musculotendon force is the tendon's).
OUTPUTS = {"tendon_force": "force", "fiber_force": "fiber_force"}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    directory = tmp_path_factory.mktemp("osim_models")
    return run_in_opensim(SCRIPT, {"directory": str(directory), "models": list(MODELS), "samples": 6, "seed": 10})


def imported(path: str, skeleton: bool) -> dict:
    return tomllib.loads(import_osim(path, skeleton=skeleton, warn=False).text)


def geometry_probe(data: dict) -> dict:
    """The imported spec with each muscle's non-geometry keys replaced by a slack, tendonless
    Brown-Scott-Loeb muscle, when no ``de_groote_2016`` model is registered."""
    if "de_groote_2016" in registered_models():
        return data
    probe = copy.deepcopy(data)
    probe["muscles"] = [{"name": m["name"], "max_isometric_force": 100.0, "optimal_fascicle_length": 0.3,
                         "max_fascicle_length": 0.45, "tendon": "none", "activation": 0.0, "path": m["path"],
                         **({"wrap": m["wrap"]} if "wrap" in m else {})} for m in data.get("muscles", [])]
    return probe


def state(compiled, sample: dict) -> np.ndarray:
    q = {c: sample["q"][c] for c in compiled.coordinates}
    u = {c: sample["u"][c] for c in compiled.coordinates}
    return compiled.state_vector(q, u)


@pytest.mark.parametrize("name", MODELS)
def test_skeleton_accelerations_match_opensim(reference, name):
    """All forces removed (gravity stays): u̇ equals OpenSim's to 1e-9 relative."""
    entry = reference[name]
    compiled = nmsgen.build(validate_spec(imported(entry["file"], skeleton=True), entry["file"]))
    assert sorted(compiled.coordinates) == sorted(entry["accelerations"][0])
    n = compiled.n_coordinates
    for sample, expected in zip(entry["states"], entry["accelerations"]):
        ours = compiled.forward_dynamics(state(compiled, sample))[n:2 * n]
        theirs = np.array([expected[c] for c in compiled.coordinates])
        assert np.linalg.norm(ours - theirs) <= ACCELERATION_RTOL * max(np.linalg.norm(theirs), 1.0), (ours, theirs)


@pytest.mark.parametrize("name", [m for m in MODELS if m not in WRAPPED])
def test_path_lengths_and_moment_arms_match_opensim(reference, name):
    """Every muscle's path length and moment arm about every coordinate, to 1e-9 m."""
    entry = reference[name]
    tolerance = PATH_TOLERANCE
    compiled = nmsgen.build(validate_spec(geometry_probe(imported(entry["file"], skeleton=False)), entry["file"]))
    for sample, expected in zip(entry["states"], entry["paths"]):
        x = state(compiled, sample)
        for muscle, values in expected.items():
            schema = compiled.muscle_schema(muscle)
            outputs = compiled.muscle(muscle, x)
            assert abs(outputs[schema.path_length] - values["length"]) <= tolerance, muscle
            arms = schema.moment_arm_values(outputs, compiled.coordinates)
            for coordinate, arm in zip(compiled.coordinates, arms):
                assert abs(arm - values["moment_arms"][coordinate]) <= tolerance, (muscle, coordinate)


def _wrapped_comparison(reference, name: str) -> list[tuple[bool, float, float, float, float, float]]:
    """Per state of ``name``'s muscle: (OpenSim's wrap active, OpenSim's length − nmsgen's, nmsgen's
    length − the straight polyline's, the largest moment-arm difference from OpenSim's, the largest
    from −∂L/∂q of OpenSim's length by central differences, and that of OpenSim's own moment arm
    from the same derivative)."""
    entry = reference[name]
    compiled = nmsgen.build(validate_spec(geometry_probe(imported(entry["file"], skeleton=False)), entry["file"]))
    rows = []
    for k, (sample, expected) in enumerate(zip(entry["states"], entry["paths"])):
        values = expected["extensor"]
        schema = compiled.muscle_schema("extensor")
        outputs = compiled.muscle("extensor", state(compiled, sample))
        arms = dict(zip(compiled.coordinates, schema.moment_arm_values(outputs, compiled.coordinates)))
        differences = entry["length_differences"][k]["extensor"]
        rows.append((values["length"] > values["straight_length"] + 1e-9,
                     values["length"] - outputs[schema.path_length], outputs[schema.path_length] - values["straight_length"],
                     max(abs(arms[c] - values["moment_arms"][c]) for c in compiled.coordinates),
                     max(abs(arms[c] - differences[c]) for c in compiled.coordinates),
                     max(abs(values["moment_arms"][c] - differences[c]) for c in compiled.coordinates)))
    return rows


def test_wrapped_paths_match_opensim(reference):
    """A muscle over a WrapCylinder (quadrant -x, the long way round beyond half a turn), end points
    at one height along the axis: OpenSim's path is the exact shortest one, so length and moment
    arms equal nmsgen's to 1e-6 m where the wrap is active (measured: 3e-16 m), 1e-9 m where not."""
    rows = _wrapped_comparison(reference, "wrapped")
    assert sum(active for active, *_ in rows) >= 5 and sum(not active for active, *_ in rows) >= 1
    for active, excess, over_straight, arm, *_ in rows:
        tolerance = WRAPPED_TOLERANCE if active else PATH_TOLERANCE
        assert abs(excess) <= tolerance and arm <= tolerance, (active, excess, arm)
        assert (over_straight > 1e-9) == active


def test_helical_wrap_against_opensim(reference):
    """End points 0.09 m apart along a tilted cylinder's axis: nmsgen takes the exact shortest
    path (the helix, tests/symbolic/test_wrapping.py), OpenSim 4.6 an approximation (its
    WrapCylinder places the tangent points by a plane through the end points and an apex and,
    with one wrap on a path and visualisation off, does not iterate them to tangency). Where the
    wrap is off both equal the straight path to 1e-9 m. Where it is on, OpenSim's path is longer
    than the shortest one (never shorter) by at most :data:`HELICAL_LENGTH_EXCESS`, and OpenSim's
    moment arm (from its path's directions) differs from −∂L/∂q of its own length: nmsgen's
    moment arm is nearer that derivative than OpenSim's own is. Tolerances are the measured
    differences (README, "Muscle paths") with some room, not tuned to pass."""
    rows = _wrapped_comparison(reference, "wrapped_spatial")
    assert sum(active for active, *_ in rows) >= 5 and sum(not active for active, *_ in rows) >= 5
    for active, excess, over_straight, arm, from_length, opensim_from_length in rows:
        if not active:
            assert abs(excess) <= PATH_TOLERANCE and arm <= PATH_TOLERANCE, (excess, arm)
            continue
        assert over_straight > 0 and -1e-12 <= excess <= HELICAL_LENGTH_EXCESS, (over_straight, excess)
        assert arm <= HELICAL_ARM_DIFFERENCE and from_length < opensim_from_length, (arm, from_length,
                                                                                      opensim_from_length)


def _activation_inputs(data: dict) -> dict:
    """The imported arm with every muscle's activation an input (OpenSim's reference sets it)."""
    data = copy.deepcopy(data)
    for muscle in data["muscles"]:
        muscle["activation"] = {"type": "input"}
    return data


def _activation_input(compiled, muscle: str) -> str:
    names = [n for n in compiled.inputs if n.startswith(f"{muscle}.") and n.split(".")[1] in ("activation", "excitation")]
    assert len(names) == 1, compiled.inputs
    return names[0]


def test_de_groote_forces_match_opensim(reference):
    """DeGrooteFregly2016Muscle (rigid tendon) fiber and tendon force at given states, 1e-6 relative."""
    entry = reference["arm"]
    compiled = nmsgen.build(parse_spec(_toml(_activation_inputs(imported(entry["file"], False))), entry["file"]))
    for sample, expected in zip(entry["states"], entry["muscle_forces"]):
        x = state(compiled, sample)
        r = compiled.input_vector({_activation_input(compiled, m): v["activation"] for m, v in expected.items()})
        for muscle, values in expected.items():
            outputs = compiled.muscle(muscle, x, r)
            for theirs, ours in OUTPUTS.items():
                assert outputs[ours] == pytest.approx(values[theirs], rel=FORCE_RTOL), (muscle, theirs)


def test_muscle_driven_simulation_matches_opensim(reference):
    """0.5 s at constant activations: joint angles within 1e-5 rad of OpenSim's."""
    entry = reference["arm"]
    run = entry["simulation"]
    compiled = nmsgen.build(parse_spec(_toml(_activation_inputs(imported(entry["file"], False))), entry["file"]))
    inputs = {_activation_input(compiled, m): a for m, a in run["activations"].items()}
    trajectory = nmsgen.simulate(compiled, 0.5, 0.05, inputs=inputs, rtol=1e-11, atol=1e-11)
    for time, angles in zip(run["times"], run["angles"]):
        k = int(np.argmin(np.abs(trajectory.time - time)))
        assert trajectory.time[k] == pytest.approx(time, abs=1e-12)
        for j, coordinate in enumerate(compiled.coordinates):
            assert abs(trajectory.angles[k, j] - angles[coordinate]) <= ANGLE_TOLERANCE, (time, coordinate)


def _toml(data: dict) -> str:
    from nmsgen.osim import toml_text

    lines = []
    for key, value in data.items():
        if isinstance(value, list):
            for entry in value:
                lines += toml_text.table(key, entry, array=True)
        else:
            lines += toml_text.table(key, value)
    return "\n".join(lines) + "\n"
