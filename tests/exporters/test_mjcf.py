"""``nmsgen export-mjcf``: the MJCF loaded back with MuJoCo (an independent rigid-body engine)
has nmsgen's mass matrix at random states (≤ 1e-10) for every bundled model with a skeleton, the
test specs and hypothesis-generated spatial chains; its tendons have the muscles' path lengths
(via points) and moment arms (constant moment arms)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import nmsgen
from nmsgen.cli import main
from nmsgen.exporters.mjcf import ExportError, mjcf_text

from conftest import bundled_spec, compiled_bundled

mujoco = pytest.importorskip("mujoco")

SPECS = Path(__file__).resolve().parents[1] / "specs"
#: Bundled models with a skeleton (ergometer.toml is an isolated muscle on no joint).
SKELETONS = ["ankle_3axis", "chapter_arm", "preflex_arm", "preflex_arm_tendons", "zajac_gordon_2seg",
             "zajac_gordon_3seg", "zajac_gordon_3seg_soleus"]


def loaded(spec, compiled, parameters=None):
    """The exported model loaded by MuJoCo, with its data."""
    values = compiled.parameter_vector(parameters)
    model = mujoco.MjModel.from_xml_string(mjcf_text(spec, dict(zip(compiled.parameters, values))).text)
    return model, mujoco.MjData(model)


def at_state(model, data, compiled, q):
    """Set MuJoCo's qpos to nmsgen's coordinates ``q`` (by joint name), forward; nmsgen's state."""
    for name, value in zip(compiled.coordinates, q):
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_forward(model, data)
    x = np.array(compiled.initial_state)
    x[:compiled.n_coordinates] = q
    return x


def mass_matrix_difference(spec, compiled, seed: int, states: int = 6, parameters=None) -> float:
    """max |M_mujoco − M_nmsgen| / max(1, max |M|) over random states."""
    model, data = loaded(spec, compiled, parameters)
    rng = np.random.default_rng(seed)
    dofs = [model.joint(name).dofadr[0] for name in compiled.coordinates]
    assert model.nv == compiled.n_coordinates
    worst = 0.0
    for _ in range(states):
        x = at_state(model, data, compiled, rng.uniform(-np.pi, np.pi, compiled.n_coordinates))
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, full)
        expected = compiled.mass_matrix(x, compiled.parameter_vector(parameters) if parameters else None)
        worst = max(worst, np.abs(full[np.ix_(dofs, dofs)] - expected).max() / max(1.0, np.abs(expected).max()))
    return worst


@pytest.mark.parametrize("name", SKELETONS)
def test_bundled_models_have_nmsgens_mass_matrix_in_mujoco(name):
    assert mass_matrix_difference(nmsgen.load_spec(bundled_spec(name)), compiled_bundled(name), seed=1) <= 1e-10


@pytest.mark.parametrize("path", sorted(SPECS.glob("*.toml")), ids=lambda p: p.stem)
def test_test_specs_have_nmsgens_mass_matrix_in_mujoco(path):
    spec = nmsgen.load_spec(path)
    assert mass_matrix_difference(spec, nmsgen.build(spec), seed=2) <= 1e-10


def test_parameter_overrides_are_exported():
    spec = nmsgen.load_spec(bundled_spec("chapter_arm"))
    overrides = {"forearm.mass": 3.7, "gun.mass": 2.2, "upper_arm.length": 0.5, "forearm.width": 0.2}
    compiled = compiled_bundled("chapter_arm")
    assert mass_matrix_difference(spec, compiled, seed=3, parameters=overrides) <= 1e-10
    assert mass_matrix_difference(spec, compiled, seed=3, parameters={}) <= 1e-10
    # The overrides matter: the default export has another mass matrix at the same state.
    model, data = loaded(spec, compiled)
    x = at_state(model, data, compiled, [0.3, 1.1])
    full = np.zeros((2, 2))
    mujoco.mj_fullM(model, data, full)
    assert np.abs(full - compiled.mass_matrix(x, compiled.parameter_vector(overrides))).max() > 0.1


def test_via_point_tendons_have_the_muscles_path_lengths():
    spec = nmsgen.load_spec(bundled_spec("ankle_3axis"))
    compiled = compiled_bundled("ankle_3axis")
    model, data = loaded(spec, compiled)
    rng = np.random.default_rng(4)
    assert model.ntendon == len(compiled.muscles) == 4
    for _ in range(6):
        x = at_state(model, data, compiled, rng.uniform(-0.6, 0.6, 3) + np.array(compiled.initial_state[:3]))
        for muscle in compiled.muscles:
            assert data.ten_length[model.tendon(muscle).id] == pytest.approx(
                compiled.muscle(muscle, x)["path_length"], abs=1e-12)


def test_constant_moment_arm_tendons_have_the_muscles_moment_arms():
    spec = nmsgen.load_spec(bundled_spec("preflex_arm"))
    compiled = compiled_bundled("preflex_arm")
    model, data = loaded(spec, compiled)
    q = np.array([0.4, 1.3])
    x = at_state(model, data, compiled, q)
    lengths = data.ten_length.copy()
    for j, coordinate in enumerate(compiled.coordinates):
        at_state(model, data, compiled, q + 0.1 * np.eye(2)[j])
        slopes = (data.ten_length - lengths) / 0.1  # a fixed tendon's length is linear in q
        for muscle in compiled.muscles:
            outputs, schema = compiled.muscle(muscle, x), compiled.muscle_schema(muscle)
            # r = −∂L/∂q, so MuJoCo's ∂L/∂q is −r.
            expected = schema.moment_arm_values(outputs, compiled.coordinates)[j]
            assert -slopes[model.tendon(muscle).id] == pytest.approx(expected, abs=1e-12), (muscle, coordinate)


def test_muscles_without_an_mjcf_tendon_are_listed():
    spec = nmsgen.parse_spec("""
[model]
name = "poly"
[[segments]]
name = "base"
fixed = true
length = 0.1
[[segments]]
name = "link"
length = 0.3
mass = 1.0
width = 0.03
[[joints]]
name = "pin"
parent = "base"
child = "link"
[[muscles]]
name = "flexor"
origin = "base"
insertion = "link"
max_isometric_force = 100.0
optimal_fascicle_length = 0.1
max_fascicle_length = 0.13
initial_fascicle_length = 0.9
activation = 0.1
moment_arm_polynomials = { pin = [0.02, 0.004] }
""", "poly.toml")
    export = mjcf_text(spec, {})
    assert export.warnings == ("muscle flexor (polynomial geometry) has no MJCF tendon; left out",)
    assert "<tendon>" not in export.text and mujoco.MjModel.from_xml_string(export.text).ntendon == 0


@st.composite
def spatial_chains(draw):
    """A random spatial chain: 1–3 moving segments, each on a hinge, universal or spherical joint
    with a random sequence of distinct axes at a random 3-D location, off-axis centres of mass, full inertia
    tensors, a point mass, and a turned, displaced base."""
    number = st.integers(-300, 300).map(lambda v: v / 1000)
    links = draw(st.integers(1, 3))
    text = ['[model]\nname = "chain"\ngravity = 9.81\n',
            f'[[segments]]\nname = "base"\nfixed = true\nlength = 0.2\norigin = [{draw(number)}, {draw(number)}]\n'
            f'angle_deg = {draw(st.integers(-180, 180))}\n']
    for k in range(links):
        # Principal moments that obey the triangle inequality (c between |a − b| and a + b), small products.
        a, b = (draw(st.integers(10, 100)) / 1000 for _ in range(2))
        c = (a + b) * draw(st.integers(85, 99)) / 100
        products = [draw(st.integers(-50, 50)) / 1000 * min(a, b, c) for _ in range(3)]
        inertia = [a, b, c] + products
        text.append(f'[[segments]]\nname = "s{k}"\nlength = {draw(st.integers(100, 600)) / 1000}\n'
                    f'mass = {draw(st.integers(200, 5000)) / 1000}\ncom = [{draw(number)}, {draw(number)}, {draw(number)}]\n'
                    f'inertia = [{", ".join(f"{v:.8f}" for v in inertia)}]\n')
        count = draw(st.integers(1, 3))
        # Distinct axes: a repeated one (x-y-x) is singular at the initial angles, all zero.
        axes = draw(st.permutations("xyz"))[:count]
        kind = {1: "revolute", 2: "universal", 3: "spherical"}[count]
        text.append(f'[[joints]]\nname = "j{k}"\ntype = "{kind}"\naxes = {axes!r}\n'
                    f'parent = "{"base" if k == 0 else f"s{k - 1}"}"\nchild = "s{k}"\n'
                    f'location = [{draw(number)}, {draw(number)}, {draw(number)}]\n'.replace("'", '"'))
    text.append(f'[[point_masses]]\nname = "load"\nsegment = "s{links - 1}"\nmass = {draw(st.integers(100, 2000)) / 1000}\n'
                f'position = [{draw(number)}, {draw(number)}, {draw(number)}]\n')
    return "\n".join(text)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: each example derives a model
@given(text=spatial_chains(), seed=st.integers(0, 1000))
def test_generated_chains_have_nmsgens_mass_matrix_in_mujoco(text, seed):
    spec = nmsgen.parse_spec(text, "chain.toml")
    assert mass_matrix_difference(spec, nmsgen.build(spec), seed, states=3) <= 1e-10


def test_the_command_writes_the_model_and_refuses_a_user_file(tmp_path, capsys):
    output = tmp_path / "model.xml"
    assert main(["export-mjcf", str(bundled_spec("chapter_arm")), "-o", str(output)]) == 0
    model = mujoco.MjModel.from_xml_path(str(output))
    assert {model.joint(k).name for k in range(model.njnt)} == {"shoulder", "elbow"}
    assert model.opt.gravity.tolist() == [0.0, -9.81, 0.0] and model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    user = tmp_path / "mine.xml"
    user.write_text("<mujoco/>")
    assert main(["export-mjcf", str(bundled_spec("chapter_arm")), "-o", str(user)]) == 2
    assert "-o " + str(user) + ": the file exists and was not written by nmsgen" in capsys.readouterr().err
    assert user.read_text() == "<mujoco/>"
    assert main(["export-mjcf", str(bundled_spec("chapter_arm")), "-o", str(user), "--force"]) == 0


def test_a_bad_spec_is_one_error_line(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text("[model]\nname = 3\n")
    assert main(["export-mjcf", str(spec), "-o", str(tmp_path / "m.xml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nmsgen: error: ") and err.count("\n") == 1
    assert issubclass(ExportError, nmsgen.errors.NmsgenError)


# -- sliders, planar bases and custom joints (the shared issue-10 joint schema) -----------------

_TRANSFORM_BASE = """
[model]
name = "transforms"
[[segments]]
name = "ground"
fixed = true
length = 0.1
[[segments]]
name = "cart"
length = 0.3
mass = 2.0
com = [0.1, 0.02, 0.0]
inertia = [0.01, 0.02, 0.025, 0.001, 0.0, 0.0]
[[segments]]
name = "pole"
length = 0.5
mass = 0.7
com = [0.25, 0.0, 0.03]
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
TRANSFORM_JOINTS = {
    "slider": ('type = "slider"\naxis = [1.0, 0.5, 0.2]\ninitial_value = 0.1', 'axes = ["z", "x"]\ntype = "universal"'),
    "planar": ('type = "planar"\ninitial_value = [0.3, 0.1, -0.2]', ""),
    "custom": ('type = "custom"\ncoordinates = ["lift", "yaw", "roll"]\norientation = [0.2, -0.1, 0.4]\n'
               'child_location = [0.03, -0.02, 0.01]\nchild_orientation = [0.1, 0.3, -0.2]\n'
               'transforms = [{kind = "translation", axis = [0, 1, 0], coordinate = "lift", function = {type = "linear", slope = 1, intercept = 0}},\n'
               '              {kind = "translation", axis = [1, 0, 0], function = {type = "constant", value = 0.05}},\n'
               '              {kind = "rotation", axis = [0, 0, 1], coordinate = "yaw", function = {type = "linear", slope = 1, intercept = 0}},\n'
               '              {kind = "rotation", axis = [0.6, 0.8, 0], coordinate = "roll", function = {type = "linear", slope = 1, intercept = 0}}]',
               'orientation = [0.0, 0.3, 0.0]'),
}


def _transform_spec(rail: str, hinge: str):
    """The spec of a cart on a transform joint with a pole; a skip while the spec stage has no
    transform joints (before the issue-10 joints are merged: its Joint record has no transforms)."""
    import dataclasses

    from nmsgen.spec import Joint

    if "transforms" not in {f.name for f in dataclasses.fields(Joint)}:
        pytest.skip("this spec stage has no slider, planar or custom joints yet")
    return nmsgen.parse_spec(_TRANSFORM_BASE.format(rail=rail, hinge=hinge), "transforms.toml")


@pytest.mark.parametrize("kind", TRANSFORM_JOINTS)
def test_transform_joints_have_nmsgens_mass_matrix_in_mujoco(kind):
    spec = _transform_spec(*TRANSFORM_JOINTS[kind])
    assert mass_matrix_difference(spec, nmsgen.build(spec), seed=5) <= 1e-10


def test_a_spline_joint_is_refused_with_its_name():
    rail = ('type = "custom"\ncoordinates = ["knee"]\ntransforms = [{kind = "rotation", axis = [0, 0, 1], '
            'coordinate = "knee", function = {type = "linear", slope = 1, intercept = 0}}, {kind = "translation", '
            'axis = [1, 0, 0], coordinate = "knee", function = {type = "natural_cubic_spline", x = [0, 1, 2], y = [0, 0.01, 0.0]}}]')
    spec = _transform_spec(rail, "")
    with pytest.raises(ExportError, match=r"joint rail: its translation along \[1.0 0.0 0.0\] is a natural cubic "
                                          r"spline of knee; an MJCF slide moves by exactly its joint's value"):
        mjcf_text(spec, {})
