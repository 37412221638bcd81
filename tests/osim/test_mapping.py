"""The importer's mapping of OpenSim elements onto the spec's tables, with expected values
computed independently (SymPy's body-fixed rotations, point clouds for mass properties)."""
from __future__ import annotations

import tomllib

import numpy as np
import pytest
import sympy as sp
from osim import osim_text as t
from sympy.physics.mechanics import ReferenceFrame

import nmsgen
from nmsgen.osim import import_osim_bytes
from nmsgen.spec import parse_spec
from nmsgen.spec.validation import validate_spec


def spec_of(text: str, skeleton: bool = False) -> dict:
    return tomllib.loads(import_osim_bytes(text.encode(), "model.osim", skeleton).text)


def dcm(angles) -> np.ndarray:
    """The rotation of a body-fixed X-Y-Z sequence, by SymPy (x_parent = R x_child)."""
    a, b = ReferenceFrame("A"), ReferenceFrame("B")
    b.orient_body_fixed(a, tuple(sp.Float(v) for v in angles), "XYZ")
    return np.array(a.dcm(b).evalf(), dtype=float)


def cloud_properties(points: np.ndarray, masses: np.ndarray):
    com = masses @ points / masses.sum()
    d = points - com
    inertia = sum(m * (p @ p * np.eye(3) - np.outer(p, p)) for m, p in zip(masses, d))
    return masses.sum(), com, inertia


def osim_inertia(tensor) -> tuple:
    return tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]


def test_inertia_is_reordered_and_pin_joints_mapped():
    data = spec_of(t.arm(forces=False))
    upper = next(s for s in data["segments"] if s["name"] == "upper")
    assert upper["inertia"] == [0.02, 0.003, 0.021, 0.001, 0.0002, 0.0005]   # Ixx Iyy Izz Ixy Iyz Ixz
    assert upper["com"] == [0.01, -0.15, 0.0] and upper["mass"] == 2.0
    shoulder = data["joints"][0]
    assert (shoulder["type"], shoulder["parent"], shoulder["child"], shoulder["coordinates"]) == \
        ("revolute", "ground", "upper", ["shoulder_flex"])
    assert shoulder["location"] == [0.0, 1.4, 0.0] and shoulder["initial_angle"] == 0.3
    assert shoulder["range"] == [-1.5, 2.5] and "orientation" not in shoulder
    assert shoulder["source"] == "osim: /jointset/shoulder (PinJoint)"
    assert data["model"]["gravity"] == 9.80665
    assert data["segments"][0] == {"name": "ground", "fixed": True, "length": 1.4, "source": "osim: /ground (Ground)"}


@pytest.mark.parametrize("seed", range(4))
def test_weld_merges_mass_properties_like_the_union_of_point_clouds(seed):
    rng = np.random.default_rng(seed)
    clouds = [rng.normal(size=(7, 3)) * 0.1 + rng.normal(size=3) * 0.05 for _ in range(2)]
    weights = [rng.uniform(0.1, 1.0, 7) for _ in range(2)]
    (m1, c1, i1), (m2, c2, i2) = (cloud_properties(p, w) for p, w in zip(clouds, weights))
    parent_offset = (rng.normal(size=3) * 0.1, rng.uniform(-1, 1, 3))
    child_offset = (rng.normal(size=3) * 0.1, rng.uniform(-1, 1, 3))
    bodies = t.body("a", m1, c1, osim_inertia(i1)) + t.body("b", m2, c2, osim_inertia(i2))
    joints = t.joint("PinJoint", "pin", "ground", "a", t.coordinate("q")) + \
        t.joint("WeldJoint", "weld", "a", "b", parent_offset=parent_offset, child_offset=child_offset)
    data = spec_of(t.document(bodies, joints))
    [segment] = [s for s in data["segments"] if s["name"] == "a"]
    # independently: b's points in a's frame, x_a = R_P (R_C^T (x_b - p_C)) + p_P
    r_p, r_c = dcm(parent_offset[1]), dcm(child_offset[1])
    moved = (r_p @ (r_c.T @ (clouds[1] - child_offset[0]).T)).T + parent_offset[0]
    mass, com, inertia = cloud_properties(np.vstack([clouds[0], moved]), np.concatenate(weights))
    assert segment["mass"] == pytest.approx(mass, rel=1e-13)
    np.testing.assert_allclose(segment["com"], com, rtol=0, atol=1e-13)
    expected = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[1, 2], inertia[0, 2]]
    np.testing.assert_allclose(segment["inertia"], expected, rtol=0, atol=1e-13)
    assert [s["name"] for s in data["segments"]] == ["ground", "a"] and len(data["joints"]) == 1
    assert "/bodyset/b (Body) welded by /jointset/weld (WeldJoint)" in segment["source"]


def test_offset_frames_become_location_and_orientation():
    angles = (0.3, -0.2, 0.5)
    joints = t.joint("PinJoint", "pin", "ground", "b", t.coordinate("q"), ((0.1, 0.2, 0.3), angles),
                     ((0.0, 0.05, 0.0), (0.0, 0.0, 0.4)))
    [joint] = spec_of(t.document(t.body("b"), joints))["joints"]
    assert joint["location"] == [0.1, 0.2, 0.3]
    np.testing.assert_allclose(dcm(joint["orientation"]), dcm(angles), atol=1e-15)
    assert joint["child_location"] == [0.0, 0.05, 0.0]
    np.testing.assert_allclose(joint["child_orientation"], [0.0, 0.0, 0.4], atol=1e-15)


SPATIAL_JOINTS = [
    ("SliderJoint", 1, {"type": "slider", "axis": "x"}, "initial_value"),
    ("UniversalJoint", 2, {"type": "universal", "axes": ["x", "y"]}, "initial_angle"),
    ("BallJoint", 3, {"type": "spherical", "axes": ["x", "y", "z"]}, "initial_angle"),
    ("GimbalJoint", 3, {"type": "spherical", "axes": ["x", "y", "z"]}, "initial_angle"),
    ("PlanarJoint", 3, {"type": "planar"}, "initial_value"),
]


@pytest.mark.parametrize("kind, n, expected, initial", SPATIAL_JOINTS, ids=[j[0] for j in SPATIAL_JOINTS])
@pytest.mark.parametrize("locked", [False, True])
def test_joint_types_and_coordinates(kind, n, expected, initial, locked):
    coordinates = "".join(t.coordinate(f"c{k}", 0.1 * k, -0.5 - k, 0.5 + k, locked=locked and k == 0, clamped=True)
                          for k in range(n))
    [joint] = spec_of(t.document(t.body("b"), t.joint(kind, "j", "ground", "b", coordinates)))["joints"]
    assert {k: joint[k] for k in expected} == expected
    assert joint["coordinates"] == [f"c{k}" for k in range(n)]
    values = [0.1 * k for k in range(n)]
    ranges = [[-0.5 - k, 0.5 + k] for k in range(n)]
    assert joint[initial] == (values[0] if n == 1 else values)
    assert joint["range"] == (ranges[0] if n == 1 else ranges)
    assert joint["clamped"] == (True if n == 1 else [True] * n)
    if locked:
        assert joint["locked"] == (True if n == 1 else [True] + [False] * (n - 1))
    else:
        assert "locked" not in joint


def _axis(name, coordinate, axis, function):
    return (f'<TransformAxis name="{name}"><coordinates>{coordinate}</coordinates><axis>{t.vec(axis)}</axis>'
            f'{function}</TransformAxis>')


FUNCTIONS = [
    ('<LinearFunction name="function"><coefficients>2 0.5</coefficients></LinearFunction>',
     {"type": "linear", "slope": 2.0, "intercept": 0.5}),
    ('<SimmSpline name="function"><x>0 1 2</x><y>0 0.1 0.3</y></SimmSpline>',
     {"type": "simm_spline", "x": [0.0, 1.0, 2.0], "y": [0.0, 0.1, 0.3]}),
    ('<NaturalCubicSpline name="function"><x>0 1</x><y>1 2</y></NaturalCubicSpline>',
     {"type": "natural_cubic_spline", "x": [0.0, 1.0], "y": [1.0, 2.0]}),
    ('<PolynomialFunction name="function"><coefficients>3 2 1</coefficients></PolynomialFunction>',
     {"type": "polynomial", "coefficients": [3.0, 2.0, 1.0]}),
    ('<MultiplierFunction name="function"><function><Constant><value>2</value></Constant></function>'
     '<scale>0.5</scale></MultiplierFunction>',
     {"type": "multiplier", "scale": 0.5, "function": {"type": "constant", "value": 2.0}}),
]


@pytest.mark.parametrize("function, expected", FUNCTIONS, ids=[f[1]["type"] for f in FUNCTIONS])
def test_custom_joint_transforms_carry_their_functions(function, expected):
    spatial = ('<SpatialTransform>' + _axis("rotation1", "knee", (0, 0, 1), '<LinearFunction name="function">'
               '<coefficients>1 0</coefficients></LinearFunction>')
               + _axis("rotation2", "", (0, 1, 0), '<Constant name="function"><value>0</value></Constant>')
               + _axis("translation1", "knee", (1, 0, 0), function)
               + _axis("translation2", "", (0, 1, 0), '<Constant name="function"><value>-0.4</value></Constant>')
               + '</SpatialTransform>')
    joints = t.joint("CustomJoint", "knee_joint", "ground", "b", t.coordinate("knee", -0.5, -2, 0.2), extra=spatial)
    [joint] = spec_of(t.document(t.body("b"), joints))["joints"]
    assert joint["type"] == "custom" and joint["coordinates"] == ["knee"] and joint["coordinate_kinds"] == ["rotation"]
    assert joint["initial_value"] == -0.5 and joint["range"] == [-2.0, 0.2]
    assert joint["transforms"] == [
        {"kind": "rotation", "axis": [0.0, 0.0, 1.0], "coordinate": "knee",
         "function": {"type": "linear", "slope": 1.0, "intercept": 0.0}},
        {"kind": "translation", "axis": [1.0, 0.0, 0.0], "coordinate": "knee", "function": expected},
        {"kind": "translation", "axis": [0.0, 1.0, 0.0], "function": {"type": "constant", "value": -0.4}},
    ]


def test_coupler_constraint_and_default_speed():
    joints = t.joint("PinJoint", "a", "ground", "b", t.coordinate("qa", speed=0.5)) + \
        t.joint("PinJoint", "c", "b", "d", t.coordinate("qd"))
    constraint = ('<CoordinateCouplerConstraint name="couple"><isEnforced>true</isEnforced>'
                  '<coupled_coordinates_function><LinearFunction><coefficients>0.6 0.1</coefficients></LinearFunction>'
                  '</coupled_coordinates_function><independent_coordinate_names>qa</independent_coordinate_names>'
                  '<dependent_coordinate_name>qd</dependent_coordinate_name><scale_factor>2</scale_factor>'
                  '</CoordinateCouplerConstraint><WeldConstraint name="weldc"/>')
    imported = import_osim_bytes(t.document(t.body("b") + t.body("d"), joints, constraints=constraint).encode(), "m.osim")
    [coupler] = tomllib.loads(imported.text)["couplers"]
    assert coupler == {"name": "couple", "dependent": "qd", "independent": "qa", "source":
                       "osim: /constraintset/couple (CoordinateCouplerConstraint)",
                       "function": {"type": "multiplier", "scale": 2.0,
                                    "function": {"type": "linear", "slope": 0.6, "intercept": 0.1}}}
    assert any("default_speed_value 0.5" in s for s in imported.not_imported)
    assert any("/constraintset/weldc (WeldConstraint)" in s for s in imported.not_imported)
    assert all(s in imported.text for s in ("#   - /jointset/a/qa (Coordinate): default_speed_value 0.5",))


def test_muscles_map_onto_de_groote_with_substitution():
    imported = import_osim_bytes(t.arm().encode(), "arm.osim")
    biceps, triceps = tomllib.loads(imported.text)["muscles"]
    assert biceps["model"] == "de_groote_2016" and "substituted_from" not in biceps
    assert (biceps["max_isometric_force"], biceps["optimal_fiber_length"], biceps["tendon_slack_length"],
            biceps["tendon"]) == (600.0, 0.12, 0.2, "rigid")
    assert (biceps["activation_time_constant"], biceps["deactivation_time_constant"]) == (0.015, 0.06)
    assert biceps["path"] == [{"segment": "ground", "position": [0.03, 1.42, 0.0]},
                              {"segment": "upper", "position": [0.035, -0.15, 0.0]},
                              {"segment": "fore", "position": [0.02, -0.05, 0.0]}]
    assert triceps["substituted_from"] == "Millard2012EquilibriumMuscle"
    assert (triceps["tendon"], triceps["tendon_strain_at_one_norm_force"], triceps["fiber_damping"],
            triceps["pennation_angle_at_optimal"]) == ("compliant", 0.06, 0.1, 0.2)
    assert triceps["source"].startswith("osim: /forceset/triceps (Millard2012EquilibriumMuscle)")


def test_conditional_moving_points_and_wraps():
    """An imported model is spatial (full inertias): its WrapCylinder is written as a wrap (the
    file's values, OpenSim's range -1 -1 the whole path), the WrapSphere listed as not imported."""
    wraps = ('<WrapCylinder name="cyl"><translation>0 -0.3 0</translation><xyz_body_rotation>0 0 0.2</xyz_body_rotation>'
             '<quadrant>-x</quadrant><radius>0.02</radius><length>0.1</length></WrapCylinder>'
             '<WrapSphere name="ball"><radius>0.03</radius></WrapSphere>')
    bodies = t.body("upper", wraps=wraps) + t.body("fore")
    joints = t.joint("PinJoint", "shoulder", "ground", "upper", t.coordinate("sh")) + \
        t.joint("PinJoint", "elbow", "upper", "fore", t.coordinate("el"), ((0, -0.3, 0), (0, 0, 0)))
    points = (t.path_point("p1", "/bodyset/upper", (0, -0.1, 0))
              + '<ConditionalPathPoint name="p2"><socket_parent_frame>/bodyset/upper</socket_parent_frame>'
                '<location>0.01 -0.2 0</location><socket_coordinate>/jointset/elbow/el</socket_coordinate>'
                '<range>-1 0.5</range></ConditionalPathPoint>'
              + '<MovingPathPoint name="p3"><socket_parent_frame>/bodyset/fore</socket_parent_frame>'
                + "".join(f'<socket_{a}_coordinate>/jointset/elbow/el</socket_{a}_coordinate>' for a in "xyz")
                + '<x_location><SimmSpline><x>0 1</x><y>0 0.1</y></SimmSpline></x_location>'
                  '<y_location><Constant><value>0.02</value></Constant></y_location>'
                  '<z_location><LinearFunction><coefficients>0.1 0</coefficients></LinearFunction></z_location>'
                  '</MovingPathPoint>')
    wrap_set = ('<PathWrap name="w1"><wrap_object>cyl</wrap_object><range>-1 -1</range></PathWrap>'
                '<PathWrap name="w2"><wrap_object>ball</wrap_object></PathWrap>')
    forces = t.muscle("Thelen2003Muscle", "m", points, "<FmaxTendonStrain>0.033</FmaxTendonStrain>", wrap_set)
    imported = import_osim_bytes(t.document(bodies, joints, forces).encode(), "m.osim")
    [muscle] = tomllib.loads(imported.text)["muscles"]
    assert muscle["substituted_from"] == "Thelen2003Muscle"
    assert (muscle["tendon_strain_at_one_norm_force"], muscle["passive_fiber_strain_at_one_norm_force"]) == (0.033, 0.6)
    assert muscle["path"][1] == {"segment": "upper", "x": 0.01, "y": -0.2, "z": 0.0, "kind": "conditional",
                                 "coordinate": "el", "range": [-1.0, 0.5]}
    assert muscle["path"][2] == {"segment": "fore", "kind": "moving", "coordinate": "el",
                                 "x": {"type": "simm_spline", "x": [0.0, 1.0], "y": [0.0, 0.1]},
                                 "y": {"type": "constant", "value": 0.02},
                                 "z": {"type": "linear", "slope": 0.1, "intercept": 0.0}}
    assert muscle["wrap"] == [{"kind": "cylinder", "segment": "upper", "radius": 0.02, "length": 0.1,
                               "location": [0.0, -0.3, 0.0], "orientation": [0.0, 0.0, 0.2], "quadrant": "-x",
                               "between": [0, 2]}]
    assert muscle["source"].endswith("; wraps over /bodyset/upper/wrapobjectset/cyl (WrapCylinder)")
    assert not [s for s in imported.not_imported if "WrapCylinder" in s]
    [skipped] = [s for s in imported.not_imported if "WrapSphere" in s]
    assert "/bodyset/upper/wrapobjectset/ball (WrapSphere)" in skipped and "/forceset/m" in skipped


def test_invalid_and_clashing_names_are_renamed_and_listed():
    joints = t.joint("PinJoint", "b", "ground", "my-body", t.coordinate("2nd.angle"))
    imported = import_osim_bytes(t.document(t.body("my-body"), joints.replace("my-body_offset", "mb_offset")
                                            ).encode(), "m.osim")
    data = tomllib.loads(imported.text)
    assert [s["name"] for s in data["segments"]] == ["ground", "my_body"]
    assert data["joints"][0]["coordinates"] == ["n_2nd_angle"]
    assert any("'my-body' -> 'my_body'" in r for r in imported.renamed)
    assert "# Renamed (2):" in imported.text


def test_pin_joint_path_point_model_validates_and_compiles():
    """Skeleton: the written spec builds as is; the muscles' paths validate through a
    geometry-only stand-in until the de_groote_2016 model is registered."""
    text = import_osim_bytes(t.arm().encode(), "arm.osim", skeleton=True).text
    compiled = nmsgen.build(parse_spec(text, "arm.toml"))
    assert compiled.coordinates == ("shoulder_flex", "elbow_flex")
    data = spec_of(t.arm())
    data["muscles"] = [{"name": m["name"], "max_isometric_force": 100.0, "optimal_fascicle_length": 0.3,
                        "max_fascicle_length": 0.45, "tendon": "none", "path": m["path"]} for m in data["muscles"]]
    spec = validate_spec(data, "arm.toml")
    assert [len(m.path) for m in spec.muscles] == [3, 2]


def test_output_is_deterministic_and_header_lists_what_is_left_out():
    first = import_osim_bytes(t.arm().encode(), "arm.osim", skeleton=True)
    assert first.text == import_osim_bytes(t.arm().encode(), "arm.osim", skeleton=True).text
    assert "left out by --skeleton: 2 forces" in first.text
    assert first.text.startswith("# Imported from arm.osim by `nmsgen import-osim`")


def test_opensim_unbounded_range_is_no_range():
    joints = t.joint("PinJoint", "pin", "ground", "b", t.coordinate("q", 0.0, -99999.9, 99999.9))
    [joint] = spec_of(t.document(t.body("b"), joints))["joints"]
    assert "range" not in joint


def test_a_body_welded_to_the_ground_joins_the_base():
    joints = t.joint("WeldJoint", "fix", "ground", "plate", parent_offset=((0, 1, 0), (0, 0, 0))) + \
        t.joint("PinJoint", "pin", "plate", "b", t.coordinate("q"), ((0.1, 0, 0), (0, 0, 0)))
    imported = import_osim_bytes(t.document(t.body("plate") + t.body("b"), joints).encode(), "m.osim")
    data = tomllib.loads(imported.text)
    assert [s["name"] for s in data["segments"]] == ["ground", "b"]
    assert data["joints"][0]["parent"] == "ground" and data["joints"][0]["location"] == [0.1, 1.0, 0.0]
    assert any("/bodyset/plate (Body) is welded to the ground" in n for n in imported.notes)


def test_a_massless_body_is_a_massless_segment_and_builds():
    """A body of mass 0 and no inertia between two pin joints (OpenSim's usual universal joint)
    becomes ``mass = 0`` without com or inertia, is listed nowhere as left out, and builds."""
    bodies = t.body("cross", 0.0, (0, 0, 0), (0, 0, 0, 0, 0, 0)) + t.body("limb", 1.5, (0.0, -0.2, 0.01))
    joints = (t.joint("PinJoint", "hinge_a", "ground", "cross", t.coordinate("flexion", 0.3))
              + t.joint("PinJoint", "hinge_b", "cross", "limb", t.coordinate("abduction", -0.2),
                        ((0, 0, 0), (0, 1.5707963267948966, 0)), ((0, 0, 0), (0, 1.5707963267948966, 0))))
    result = import_osim_bytes(t.document(bodies, joints).encode(), "uni.osim", skeleton=True)
    cross = next(s for s in tomllib.loads(result.text)["segments"] if s["name"] == "cross")
    assert cross["mass"] == 0.0 and "inertia" not in cross and "com" not in cross
    assert "cross" not in "".join(line for line in result.text.splitlines() if line.startswith("#"))
    assert nmsgen.build(parse_spec(result.text, "uni.toml")).coordinates == ("flexion", "abduction")
