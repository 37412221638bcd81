"""``export-mjcf`` of locked and coupled coordinates, of transforms ±q + c, constant turns and
massless segments; and what it refuses (splines, scaled coordinates, couplers MuJoCo's quartic
cannot express), each with the joint or coupler, the transform and why.

Loaded back with MuJoCo: a locked model's mass matrix equals nmsgen's to 1e-10; a coupled one's
``Gᵀ M G`` (G from MuJoCo's own equality Jacobian: tests/support/mjcf_checks.py) equals nmsgen's
reduced M to 1e-10, and its accelerations nmsgen's.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from mjcf_checks import reduced_accelerations, reduced_mass_matrix

import nmsgen
from nmsgen.cli import main
from nmsgen.exporters.mjcf import ExportError, mjcf_text

mujoco = pytest.importorskip("mujoco")

BASE = """
[model]
name = "constrained"
[[segments]]
name = "ground"
fixed = true
length = 0.1
[[segments]]
name = "cart"
length = 0.3
mass = 2.0
com = [0.1, 0.02, 0.01]
inertia = [0.01, 0.02, 0.025, 0.001, 0.0, 0.0003]
[[segments]]
name = "pole"
length = 0.5
mass = 0.7
com = [0.25, 0.01, 0.03]
inertia = [0.002, 0.015, 0.016, 0.0, 0.0005, 0.0]
[[joints]]
name = "rail"
parent = "ground"
child = "cart"
location = [0.05, 0.1, 0.0]
{rail}
[[joints]]
name = "hinge"
parent = "cart"
child = "pole"
location = [0.2, 0.0, 0.05]
{hinge}
"""
LINEAR = '{type = "linear", slope = 1, intercept = 0}'
CUSTOM = ('type = "custom"\ncoordinates = [{names}]\n{extra}transforms = [\n'
          '  {{kind = "translation", axis = [0, 1, 0], coordinate = "lift", function = {lift}}},\n'
          '  {{kind = "rotation", axis = [0, 0, 1], coordinate = "yaw", function = {yaw}}},\n'
          '  {{kind = "rotation", axis = [1, 0, 0], function = {{type = "constant", value = 0.35}}}},\n'
          '  {{kind = "rotation", axis = [0.6, 0.8, 0], coordinate = "roll", function = {roll}}}]\n')


def custom(lift=LINEAR, yaw=LINEAR, roll=LINEAR, extra="", planar: bool = False) -> str:
    """A custom joint: a translation (lift), a rotation (yaw), a constant turn, a rotation (roll);
    ``planar``: all in the x-y plane (the fast planar derivation; roll then needs a coupler)."""
    text = CUSTOM.format(names='"lift", "yaw", "roll"', lift=lift, yaw=yaw, roll=roll, extra=extra)
    if planar:
        text = text.replace("axis = [0, 1, 0]", "axis = [0.6, 0.8, 0]").replace("axis = [1, 0, 0]", "axis = [0, 0, 1]")
        text = text.replace("axis = [0.6, 0.8, 0], coordinate = \"roll\"", "axis = [0, 0, 1], coordinate = \"roll\"")
    return text


INTERCEPTS = dict(lift='{type = "linear", slope = -1, intercept = 0.05}', yaw='{type = "polynomial", coefficients = [1, 0.4]}',
                  roll='{type = "multiplier", scale = -1, function = {type = "linear", slope = 1, intercept = 0.2}}')
#: Locked coordinates, intercepts, slopes of −1 and a constant turn inside a joint.
LOCKED = [
    pytest.param('type = "slider"\naxis = [1.0, 0.5, 0.2]\ninitial_value = 0.1\nlocked = true',
                 'type = "spherical"\naxes = ["z", "x", "y"]', id="locked_slider"),
    pytest.param('type = "planar"\ninitial_value = [0.3, 0.1, -0.2]',
                 'type = "spherical"\naxes = ["z", "x", "y"]\ninitial_angle = [0.1, 0.6, -0.2]\n'
                 'locked = [false, true, false]', id="locked_middle_axis"),
    pytest.param('type = "planar"\ninitial_value = [0.3, 0.1, -0.2]\nlocked = [false, true, true]',
                 'orientation = [0.0, 0.3, 0.0]', id="locked_base"),
    pytest.param(custom(planar=True, extra="initial_value = [0.0, 0.0, 0.3]\nlocked = [false, false, true]\n",
                        **INTERCEPTS), "", id="planar_intercepts"),
    pytest.param(custom(extra="orientation = [0.2, -0.1, 0.4]\nchild_orientation = [0.1, 0.3, -0.2]\n", **INTERCEPTS),
                 'type = "universal"\naxes = ["x", "y"]', id="intercepts_and_turns",
                 marks=pytest.mark.crosscheck),   # ~25 s to build
    pytest.param(custom(extra="initial_value = [0.02, 0.3, -0.4]\nlocked = [false, true, false]\n"), "",
                 id="locked_custom"),
]


def spec_of(rail: str, hinge: str):
    return nmsgen.parse_spec(BASE.format(rail=rail, hinge=hinge), "constrained.toml")


def loaded(spec, compiled):
    text = mjcf_text(spec, dict(zip(compiled.parameters, compiled.parameter_defaults))).text
    model = mujoco.MjModel.from_xml_string(text)
    return model, mujoco.MjData(model)


def random_coordinates(compiled, rng) -> dict[str, float]:
    return {name: float(rng.uniform(-0.3, 0.3) if name in compiled.translations else rng.uniform(-1.5, 1.5))
            for name in compiled.coordinates}


def state(compiled, q: dict, u: dict | None = None) -> np.ndarray:
    return compiled.state_vector(q, u or {name: 0.0 for name in q})


@pytest.mark.parametrize("rail, hinge", LOCKED)
def test_locked_and_offset_joints_have_nmsgens_mass_matrix(rail, hinge):
    spec = spec_of(rail, hinge)
    compiled = nmsgen.build(spec)
    model, data = loaded(spec, compiled)
    assert model.nv == compiled.n_coordinates
    assert sorted(model.joint(j).name for j in range(model.njnt)) == sorted(compiled.coordinates)
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = random_coordinates(compiled, rng)
        ours = compiled.mass_matrix(state(compiled, q))
        theirs = reduced_mass_matrix(model, data, q)
        assert np.abs(theirs - ours).max() <= 1e-10 * max(1.0, np.abs(ours).max()), (rail, hinge)


COUPLERS = {
    "linear": '{type = "linear", slope = 0.6, intercept = 0.08}',
    "quartic": '{type = "polynomial", coefficients = [0.05, -0.1, 0.2, 0.7, 0.03]}',
    "scaled_cubic": '{type = "multiplier", scale = 0.5, function = {type = "polynomial", coefficients = [0.3, 0.0, 1.0, 0.1]}}',
}
#: In the plane (fast) for every coupler, in space for one (a cross-check: ~15 s to build).
COUPLED_MODELS = [pytest.param(function, True, id=f"{function}-planar") for function in COUPLERS] + [
    pytest.param("quartic", False, id="quartic-spatial", marks=pytest.mark.crosscheck)]


def coupled(function: str, dependent: str = "roll", independent: str = "yaw") -> str:
    return (f'\n[[couplers]]\nname = "tie"\ndependent = "{dependent}"\nindependent = "{independent}"\n'
            f"function = {function}\n")


@pytest.mark.parametrize("function, planar", COUPLED_MODELS)
def test_couplers_are_joint_equalities_with_nmsgens_reduced_dynamics(function, planar):
    rail = custom(planar=True) if planar else custom(extra="orientation = [0.2, -0.1, 0.4]\n")
    hinge = "" if planar else 'type = "universal"\naxes = ["x", "y"]'
    text = BASE.format(rail=rail, hinge=hinge) + coupled(COUPLERS[function])
    spec = nmsgen.parse_spec(text, "coupled.toml")
    compiled = nmsgen.build(spec)
    model, data = loaded(spec, compiled)
    assert model.neq == 1 and model.nv == compiled.n_coordinates + 1
    rng = np.random.default_rng(2)
    for _ in range(4):
        q = random_coordinates(compiled, rng)
        u = {name: float(rng.uniform(-2, 2)) for name in compiled.coordinates}
        x = state(compiled, q, u)
        ours = compiled.mass_matrix(x)
        assert np.abs(reduced_mass_matrix(model, data, q) - ours).max() <= 1e-10 * max(1.0, np.abs(ours).max())
        theirs = reduced_accelerations(model, data, q, u)
        n = compiled.n_coordinates
        accelerations = compiled.forward_dynamics(x)[n:2 * n]
        assert np.abs(accelerations - theirs).max() <= 1e-6 * max(1.0, np.abs(theirs).max()), (accelerations, theirs)


def test_a_coupler_on_a_locked_coordinate_is_a_constant():
    rail = custom(extra="initial_value = [0.02, 0.3, -0.4]\nlocked = [false, true, false]\n")
    spec = nmsgen.parse_spec(BASE.format(rail=rail, hinge="") + coupled(COUPLERS["linear"]), "coupled.toml")
    compiled = nmsgen.build(spec)
    model, data = loaded(spec, compiled)
    assert model.neq == 0 and sorted(model.joint(j).name for j in range(model.njnt)) == ["hinge", "lift"]
    q = {"lift": 0.1, "hinge": 0.7}
    ours = compiled.mass_matrix(state(compiled, q))
    assert np.abs(reduced_mass_matrix(model, data, q) - ours).max() <= 1e-10 * max(1.0, np.abs(ours).max())


def test_massless_segments_are_written_at_mujocos_least_mass():
    """Two pins through a massless cross (a universal joint): MuJoCo refuses moving bodies below
    mjMINVAL, so the cross gets 1e-14 kg; M stays nmsgen's to 1e-10."""
    text = BASE.replace('name = "cart"\nlength = 0.3\nmass = 2.0\ncom = [0.1, 0.02, 0.01]\n'
                        'inertia = [0.01, 0.02, 0.025, 0.001, 0.0, 0.0003]', 'name = "cart"\nlength = 0.3\nmass = 0')
    spec = nmsgen.parse_spec(text.format(rail="", hinge=f"orientation = [0.0, {math.pi / 2!r}, 0.0]"), "massless.toml")
    compiled = nmsgen.build(spec)
    model, data = loaded(spec, compiled)
    assert model.body("cart").mass[0] == pytest.approx(1e-14)
    rng = np.random.default_rng(4)
    for _ in range(4):
        q = random_coordinates(compiled, rng)
        ours = compiled.mass_matrix(state(compiled, q))
        assert np.abs(reduced_mass_matrix(model, data, q) - ours).max() <= 1e-10 * max(1.0, np.abs(ours).max())


REFUSED = [
    (BASE.format(rail=custom(roll='{type = "linear", slope = 2, intercept = 0}'), hinge=""),
     r"joint rail: its rotation along \[0.6 0.8 0.0\] is linear \(slope 2, intercept 0\) of roll; an MJCF hinge "
     r"turns by exactly its joint's value, so only ±q \+ constant can be exported"),
    (BASE.format(rail=custom(lift='{type = "simm_spline", x = [0, 1, 2], y = [0, 0.01, 0.0]}'), hinge=""),
     r"joint rail: its translation along \[0.0 1.0 0.0\] is a simm spline of lift; an MJCF slide moves"),
    (BASE.format(rail=custom(lift='{type = "multiplier", scale = 2, function = {type = "natural_cubic_spline", '
                                  'x = [0, 1, 2], y = [0, 0.01, 0.0]}}'), hinge=""),
     r"joint rail: its translation along \[0.0 1.0 0.0\] is a multiple \(2\) of a natural cubic spline of lift"),
    (BASE.format(rail=custom(), hinge="")
     + coupled('{type = "natural_cubic_spline", x = [-1, 0, 1], y = [0.0, 0.1, 0.0]}'),
     r"coupler tie: roll is a natural cubic spline of yaw; MuJoCo's joint equality is a polynomial of degree at "
     r"most 4, so it cannot be exported"),
    (BASE.format(rail=custom(), hinge="") + coupled('{type = "polynomial", coefficients = [1, 0, 0, 0, 0, 0.1]}'),
     r"coupler tie: roll is a polynomial of degree 5 of yaw"),
]


@pytest.mark.parametrize("text, message", REFUSED)
def test_what_mjcf_cannot_express_is_refused_naming_it(text, message):
    with pytest.raises(ExportError, match=message):
        mjcf_text(nmsgen.parse_spec(text, "refused.toml"), {})


def test_the_command_says_it_in_one_line(tmp_path, capsys):
    spec = tmp_path / "spline.toml"
    spec.write_text(BASE.format(rail=custom(lift='{type = "simm_spline", x = [0, 1, 2], y = [0, 0.01, 0.0]}',
                                            extra="locked = [false, false, true]\n", planar=True), hinge=""))
    assert main(["export-mjcf", str(spec), "-o", str(tmp_path / "m.xml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nmsgen: error: ") and err.count("\n") == 1 and "simm spline of lift" in err
    assert not (tmp_path / "m.xml").exists()
