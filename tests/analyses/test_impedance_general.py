"""Endpoint impedance of any limb: square, redundant (compliance form) and spatial (3 × 3).

The limbs have joint springs only: joint-limit torques (OpenSim-style softplus, see
``nmsgen/symbolic/joint_limits.py``) about the middle of a narrow range of motion, no muscles,
gravity 0. There the limit torque is zero and its joint stiffness is, in closed form,
``k_i (σ((q − q_max)/s) + σ((q_min − q)/s)) = 2 k_i σ(−Δ/s)`` (σ the logistic, Δ the half range,
s the transition), so K_q is diagonal and known; J is typed from the chain's geometry.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen
from nmsgen.analyses.endpoint_matrices import directions, ellipsoid, endpoint_matrix
from nmsgen.analyses.impedance import EndpointImpedance, endpoint_stiffness, endpoint_viscosity
from nmsgen.errors import ModelError

LENGTHS = (0.3, 0.25, 0.2)
STIFFNESSES = (40.0, 25.0, 10.0)    # N m/rad, limit stiffness of each joint
DAMPINGS = (2.0, 1.0, 0.5)          # N m s/rad, limit damping of each joint
HALF_RANGE_DEG = 2.0
TRANSITION_DEG = 1.0
ANGLES_DEG = (30.0, 50.0, 40.0)


def planar_limb(angles_deg=ANGLES_DEG, joints=3) -> str:
    """A planar chain of ``joints`` revolute joints with limit springs about ``angles_deg``."""
    text = ('[model]\nname = "springy"\ngravity = 0.0\n\n'
            '[[segments]]\nname = "base"\nfixed = true\nlength = 0.1\n')
    for k in range(joints):
        text += f'\n[[segments]]\nname = "s{k}"\nlength = {LENGTHS[k]}\nmass = 1.0\nwidth = 0.03\n'
    for k in range(joints):
        parent = "base" if k == 0 else f"s{k - 1}"
        angle = angles_deg[k]
        text += (f'\n[[joints]]\nname = "j{k}"\nparent = "{parent}"\nchild = "s{k}"\n'
                 f'initial_angle_deg = {angle}\nrange_deg = [{angle - HALF_RANGE_DEG}, {angle + HALF_RANGE_DEG}]\n'
                 f'limit_stiffness = {STIFFNESSES[k]}\nlimit_damping = {DAMPINGS[k]}\n'
                 f'limit_transition_deg = {TRANSITION_DEG}\n')
    text += f'\n[[points]]\nname = "tip"\nsegment = "s{joints - 1}"\nposition = "distal"\n'
    return text


def joint_stiffness(joints: int, values=STIFFNESSES) -> np.ndarray:
    """The closed-form K_q (N m/rad) at the middle of each range (B_q, N m s/rad, of the dampings:
    the damping torque −c u (σ⁺ + σ⁻) has the same onsets)."""
    sigma = 1 / (1 + math.exp(HALF_RANGE_DEG / TRANSITION_DEG))
    return np.diag([2 * values[k] * sigma for k in range(joints)])


def planar_jacobian(angles_deg, joints: int) -> np.ndarray:
    """d(tip)/dq of a chain with relative joint angles (absolute angle = running sum)."""
    absolute = np.cumsum(np.radians(angles_deg[:joints]))
    jacobian = np.zeros((2, joints))
    for j in range(joints):
        for i in range(j, joints):
            jacobian[:, j] += LENGTHS[i] * np.array([-math.sin(absolute[i]), math.cos(absolute[i])])
    return jacobian


def build(text: str) -> nmsgen.compiled.CompiledModel:
    return nmsgen.build(nmsgen.parse_spec(text, "springy.toml"))


@pytest.fixture(scope="module")
def three_joint():
    return build(planar_limb())


def test_the_model_has_the_typed_jacobian(three_joint):
    jacobian = three_joint.point("tip", three_joint.initial_state)[2]
    np.testing.assert_allclose(jacobian, planar_jacobian(ANGLES_DEG, 3), atol=1e-12)


def test_redundant_planar_limb_takes_the_compliance_form(three_joint):
    model = three_joint
    J, K_q = planar_jacobian(ANGLES_DEG, 3), joint_stiffness(3)
    expected = np.linalg.inv(J @ np.linalg.inv(K_q) @ J.T)
    exact = endpoint_stiffness(model, "tip", model.initial_state, model.parameter_vector())
    np.testing.assert_allclose(exact, expected, rtol=1e-9)
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    np.testing.assert_allclose(impedance.joint_stiffness(np.array(model.initial_state)), K_q, rtol=1e-9)


def test_redundant_limb_protocol_matches_the_compliance_form(three_joint):
    # The chapter's protocol with the third coordinate free: small displacements, so the fit
    # equals the linear stiffness to the softplus's curvature over the displacement.
    model = three_joint
    J, K_q = planar_jacobian(ANGLES_DEG, 3), joint_stiffness(3)
    expected = np.linalg.inv(J @ np.linalg.inv(K_q) @ J.T)
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    measured = impedance.stiffness_by_displacement(model.initial_state, displacement=1e-5, count=8)
    np.testing.assert_allclose(measured.matrix, expected, rtol=1e-4, atol=1e-4 * np.abs(expected).max())


def test_redundant_limb_viscosity_takes_the_compliance_form(three_joint):
    model = three_joint
    J, B_q = planar_jacobian(ANGLES_DEG, 3), joint_stiffness(3, DAMPINGS)
    expected = np.linalg.inv(J @ np.linalg.inv(B_q) @ J.T)
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    exact = endpoint_viscosity(model, "tip", model.initial_state, np.array([1.0, 0.0]), model.parameter_vector())
    # Velocity products at the probe's infinitesimal speed (1e-9 m/s) add ~1e-9 N s/m.
    np.testing.assert_allclose(exact, expected, rtol=1e-9, atol=1e-8)
    measured = impedance.viscosity_by_velocity(model.initial_state, speed=1e-3, count=8)
    np.testing.assert_allclose(measured.matrix, expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())


def test_square_planar_limb_is_the_inverse_jacobian_map():
    angles = (30.0, 70.0)
    model = build(planar_limb(angles, joints=2))
    J, K_q = planar_jacobian(angles, 2), joint_stiffness(2)
    expected = np.linalg.inv(J).T @ K_q @ np.linalg.inv(J)
    exact = endpoint_stiffness(model, "tip", model.initial_state, model.parameter_vector())
    np.testing.assert_allclose(exact, expected, rtol=1e-9)


def test_square_and_compliance_forms_agree_on_a_square_jacobian():
    rng = np.random.default_rng(9)
    J = rng.normal(size=(2, 2))
    K_q = np.diag(rng.uniform(1, 5, 2))
    np.testing.assert_allclose(endpoint_matrix(K_q, J), np.linalg.inv(J @ np.linalg.inv(K_q) @ J.T), rtol=1e-10)


def test_singular_compliance_is_refused():
    straight = build(planar_limb((0.0, 0.0, 0.0)))   # a straight limb: J has rank 1
    with pytest.raises(ModelError, match="compliance C = J K_q⁻¹ Jᵀ is singular"):
        endpoint_stiffness(straight, "tip", straight.initial_state, straight.parameter_vector())
    with pytest.raises(ModelError, match="K_q"):
        endpoint_matrix(np.diag([1.0, 0.0, 1.0]), planar_jacobian(ANGLES_DEG, 3))


def test_too_few_coordinates_are_refused():
    one = build(planar_limb((30.0,), joints=1))
    with pytest.raises(ModelError, match="cannot be displaced in every direction"):
        EndpointImpedance(one, "tip", one.parameter_vector())


SPATIAL = """
[model]
name = "spatial_springs"
gravity = 0.0

[[segments]]
name = "base"
fixed = true
length = 0.1

[[segments]]
name = "a"
length = 0.4
mass = 1.0
inertia = [0.002, 0.015, 0.014]

[[segments]]
name = "b"
length = 0.3
mass = 0.7
width = 0.04

[[joints]]
name = "j1"
parent = "base"
child = "a"
initial_angle_deg = -40
range_deg = [-42, -38]
limit_stiffness = 30.0

[[joints]]
name = "j2"
type = "universal"
axes = ["y", "z"]
parent = "a"
child = "b"
initial_angle_deg = [30, 20]
range_deg = [[28, 32], [18, 22]]
limit_stiffness = 20.0

[[points]]
name = "tip"
segment = "b"
position = [0.3, 0.0, 0.02]
"""


def test_spatial_limb_stiffness_against_finite_differences_of_the_restoring_force():
    model = build(SPATIAL)
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    x0 = np.array(model.initial_state)
    exact = impedance.stiffness_jacobian(x0)
    assert exact.shape == (3, 3)
    h = 1e-5
    columns = []
    for e in np.eye(3):
        ahead = impedance.restoring_force(impedance.displaced(x0, h * e))
        behind = impedance.restoring_force(impedance.displaced(x0, -h * e))
        columns.append(-(ahead - behind) / (2 * h))
    np.testing.assert_allclose(exact, np.stack(columns, axis=1), rtol=1e-6, atol=1e-6 * np.abs(exact).max())
    # The closed form as well: J⁻ᵀ K_q J⁻¹ with K_q = 2 k σ(−Δ/s) (default transition 2 deg).
    sigma = 1 / (1 + math.exp(2.0 / 2.0))
    K_q = np.diag([2 * 30.0 * sigma, 2 * 20.0 * sigma, 2 * 20.0 * sigma])
    J = model.point("tip", x0)[2]
    np.testing.assert_allclose(exact, np.linalg.inv(J).T @ K_q @ np.linalg.inv(J), rtol=1e-9)
    shape = ellipsoid(exact)
    assert shape.stable and len(shape.axes) == 3 and shape.axes[0] >= shape.axes[1] >= shape.axes[2] > 0


def test_spatial_protocol_fits_the_exact_stiffness():
    model = build(SPATIAL)
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    x0 = np.array(model.initial_state)
    exact = impedance.stiffness_jacobian(x0)
    measured = impedance.stiffness_by_displacement(x0, displacement=1e-5, count=12)
    assert measured.probes.shape == (12, 3)
    np.testing.assert_allclose(measured.matrix, exact, rtol=1e-4, atol=1e-4 * np.abs(exact).max())


def test_directions_are_unit_vectors():
    for dimension in (2, 3):
        unit = directions(24, dimension)
        assert unit.shape == (24, dimension)
        np.testing.assert_allclose(np.linalg.norm(unit, axis=1), 1.0, rtol=1e-14)
        assert np.abs(unit.mean(axis=0)).max() < 0.05    # spread evenly


def test_redundant_limb_attribution_adds_up(three_joint):
    # The parts map through A = K_q⁻¹ Jᵀ K (Aᵀ K_q A = K), so they still sum to the totals.
    model = three_joint
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    x0, direction = np.array(model.initial_state), np.array([1.0, 0.3])
    stiffness = impedance.stiffness_attribution(x0)
    np.testing.assert_allclose(sum(stiffness.values()), impedance.stiffness_jacobian(x0), rtol=1e-12, atol=1e-12)
    viscosity = impedance.viscosity_attribution(x0, direction)
    np.testing.assert_allclose(sum(viscosity.values()), impedance.viscosity_jacobian(x0, direction),
                               rtol=1e-12, atol=1e-12)


def test_a_point_on_one_branch_of_a_tree_takes_only_its_limb():
    # A second, unrestrained two-joint branch from the base: it does not move the tip, so the tip's
    # limb is the first branch (square) and K = J⁻ᵀ K_q J⁻¹ of that branch alone.
    angles = (30.0, 70.0)
    text = planar_limb(angles, joints=2)
    branch = ('\n[[segments]]\nname = "c0"\nlength = 0.2\nmass = 0.5\nwidth = 0.03\n'
              '\n[[segments]]\nname = "c1"\nlength = 0.2\nmass = 0.5\nwidth = 0.03\n')
    joints = ('\n[[joints]]\nname = "k0"\nparent = "base"\nchild = "c0"\ninitial_angle_deg = -60\n'
              '\n[[joints]]\nname = "k1"\nparent = "c0"\nchild = "c1"\ninitial_angle_deg = 20\n')
    first_joint = text.index("\n[[joints]]")
    text = text[:first_joint] + branch + text[first_joint:].replace("\n[[points]]", joints + "\n[[points]]")
    model = build(text)
    impedance = EndpointImpedance(model, "tip", model.parameter_vector())
    assert list(impedance.limb) == [model.coordinates.index("j0"), model.coordinates.index("j1")]
    J, K_q = planar_jacobian(angles, 2), joint_stiffness(2)
    expected = np.linalg.inv(J).T @ K_q @ np.linalg.inv(J)
    np.testing.assert_allclose(impedance.stiffness_jacobian(model.initial_state), expected, rtol=1e-9)
    measured = impedance.stiffness_by_displacement(model.initial_state, displacement=1e-5, count=8)
    np.testing.assert_allclose(measured.matrix, expected, rtol=1e-4, atol=1e-4 * np.abs(expected).max())
