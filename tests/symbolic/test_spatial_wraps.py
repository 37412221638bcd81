"""A wrap cylinder in a spatial (3-D) model through the whole pipeline (nmsgen.build): a muscle from
the fixed bench over a tilted cylinder at the elbow to the forearm, the shoulder a universal joint.

Independent checks: the end points are placed with numpy rotation matrices (the joints'
body-fixed sequences, the cylinder's body-fixed X-Y-Z orientation) and the length is the closed
form of the unrolled cylinder, √((t_P + R θ + t_Q)² + Δz²) with t = √(ρ² − R²) and
θ = |Δφ| − acos(R/ρ_P) − acos(R/ρ_Q) (acos forms, not the module's atan2), where the straight
segment crosses the cylinder, else the straight distance; the moment arms are −∂L/∂q by central
differences of the compiled length, and the lengthening speed dL/dt by central differences
along the speeds. The model also simulates and gives the same outputs from C.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen

RADIUS = 0.025
ORIENTATION = (0.3, -0.2, 0.1)        # the cylinder's body-fixed X-Y-Z angles in the upper arm (rad)
CENTRE = np.array([0.3, 0.0, 0.0])    # in the upper arm, at the elbow
ORIGIN = np.array([0.02, 0.06, -0.04])          # on the bench (world)
INSERTION = np.array([0.08, -0.03, 0.05])       # on the forearm



def toml_list(values) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


SPEC = f"""
[model]
name = "spatial_wrap"
gravity = 9.81

[[segments]]
name = "bench"
fixed = true
length = 0.2

[[segments]]
name = "upper"
length = 0.3
mass = 1.5
inertia = [0.004, 0.012, 0.011]

[[segments]]
name = "fore"
length = 0.25
mass = 1.0
inertia = [0.003, 0.008, 0.007]

[[joints]]
name = "shoulder"
type = "universal"
axes = ["x", "z"]
parent = "bench"
child = "upper"
location = [0.0, 0.0, 0.0]
initial_angle = [0.1, -0.3]

[[joints]]
name = "elbow"
parent = "upper"
child = "fore"
location = [0.3, 0.0, 0.0]
initial_angle = 0.8

[[muscles]]
name = "m"
model = "de_groote_2016"
max_isometric_force = 50.0
optimal_fiber_length = 0.1
tendon_slack_length = 0.2
tendon = "rigid"
activation = 0.3
path = [ {{ segment = "bench", position = {toml_list(ORIGIN)} }}, {{ segment = "fore", position = {toml_list(INSERTION)} }} ]
wrap = [ {{ kind = "cylinder", segment = "upper", radius = {RADIUS}, length = 0.3, location = {toml_list(CENTRE)},
           orientation = {toml_list(ORIENTATION)} }} ]
""".replace("\n           orientation", " orientation")


def rotation(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def end_points_in_cylinder(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The origin and the insertion in the cylinder's frame (m), by numpy."""
    upper = rotation("x", q[0]) @ rotation("z", q[1])              # the upper arm's axes in the world
    cylinder = rotation("x", ORIENTATION[0]) @ rotation("y", ORIENTATION[1]) @ rotation("z", ORIENTATION[2])
    centre = upper @ CENTRE
    insertion = upper @ (CENTRE + rotation("z", q[2]) @ INSERTION)  # the elbow is at the cylinder's centre
    axes = upper @ cylinder
    return axes.T @ (ORIGIN - centre), axes.T @ (insertion - centre)


def expected_length(q: np.ndarray) -> tuple[float, bool]:
    """The closed-form length (m) and whether the path wraps (module doc)."""
    p, e = end_points_in_cylinder(q)
    rho_p, rho_e = math.hypot(p[0], p[1]), math.hypot(e[0], e[1])
    turn = math.acos((p[0] * e[0] + p[1] * e[1]) / (rho_p * rho_e))
    spare = turn - math.acos(RADIUS / rho_p) - math.acos(RADIUS / rho_e)
    rise = e[2] - p[2]
    tangent_z = p[2] + rise * math.sqrt(rho_p ** 2 - RADIUS ** 2) / (
        math.sqrt(rho_p ** 2 - RADIUS ** 2) + math.sqrt(rho_e ** 2 - RADIUS ** 2) + RADIUS * max(spare, 0.0))
    assert abs(tangent_z) < 0.15     # on the cylinder (length 0.3) in every sampled state
    if spare <= 0:
        return float(np.linalg.norm(e - p)), False
    unrolled = math.sqrt(rho_p ** 2 - RADIUS ** 2) + math.sqrt(rho_e ** 2 - RADIUS ** 2) + RADIUS * spare
    return math.hypot(unrolled, rise), True


@pytest.fixture(scope="module")
def model():
    return nmsgen.build(nmsgen.parse_spec(SPEC, "spatial_wrap.toml"), fold_parameters=True)


STATES = [np.array([a, b, e]) for a in (-0.4, 0.3) for b in (-0.5, 0.2) for e in (0.2, 1.0, 1.8, 2.6)]


def outputs(model, q: np.ndarray, u: np.ndarray | None = None) -> dict:
    names = model.coordinates
    x = model.state_vector(dict(zip(names, q)), dict(zip(names, np.zeros(3) if u is None else u)))
    return model.muscle("m", x)


def test_the_model_is_spatial_and_the_samples_wrap_and_do_not():
    assert nmsgen.parse_spec(SPEC, "s.toml").spatial
    wraps = [expected_length(q)[1] for q in STATES]
    assert 4 <= sum(wraps) <= len(wraps) - 4


@pytest.mark.parametrize("q", STATES, ids=[f"{q[0]}_{q[1]}_{q[2]}" for q in STATES])
def test_length_is_the_unrolled_helix_and_moment_arms_are_minus_dl_dq(model, q):
    schema = model.muscle_schema("m")
    out = outputs(model, q)
    assert out[schema.path_length] == pytest.approx(expected_length(q)[0], abs=1e-12)
    arms = schema.moment_arm_values(out, model.coordinates)
    h = 1e-6
    for j in range(3):
        step = np.eye(3)[j] * h
        derivative = (outputs(model, q + step)[schema.path_length] - outputs(model, q - step)[schema.path_length]) / (2 * h)
        assert arms[j] == pytest.approx(-derivative, abs=1e-8), model.coordinates[j]


def test_lengthening_speed_is_dl_dt(model):
    schema = model.muscle_schema("m")
    u = np.array([0.7, -1.1, 1.9])
    for q in STATES[::3]:
        h = 1e-6
        derivative = (outputs(model, q + h * u)[schema.path_length] - outputs(model, q - h * u)[schema.path_length]) / (2 * h)
        assert outputs(model, q, u)[schema.path_velocity] == pytest.approx(derivative, abs=1e-8)


def test_it_simulates_and_its_c_code_agrees(model):
    """A short muscle-driven run stays finite; the C library's muscle outputs equal CasADi's."""
    trajectory = nmsgen.simulate(model, 0.05, 0.01)
    assert np.all(np.isfinite(trajectory.angles))
    try:
        from nmsgen.ccode import compile_c
        compiled = compile_c(model)
    except nmsgen.ToolchainError:
        pytest.skip("no C compiler")
    x = model.state_vector(dict(zip(model.coordinates, STATES[5])), {})
    ours, theirs = model.muscle("m", x), compiled.muscle("m", x)
    assert ours["path_length"] > 0
    assert ours.keys() == theirs.keys() and all(abs(ours[k] - theirs[k]) <= 1e-12 * (1 + abs(ours[k])) for k in ours)
