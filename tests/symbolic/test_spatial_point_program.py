"""The spatial named points' and energies' recursive program (nmsgen.symbolic.point_program's
``spatial_point_program``, what code generation emits) against SymPy's ``sympy.physics.vector``
forms of the same spatial derivation (the readable ``SymbolicModel.points`` and energies, an
independent derivation): the same positions, velocities, Jacobians and energies at random states
and parameters, on fixed spatial models and on random chains (hypothesis); and the program of a
tree with a translation and a fixed joint-frame rotation against homogeneous transforms in NumPy.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import nmsgen
from nmsgen.models import bundled_spec
from nmsgen.symbolic.articulated import Joint, RigidBody, coordinate_rotation
from nmsgen.symbolic.point_program import spatial_point_program

from shared_specs import DOUBLE, SPATIAL_ARM, SPHERICAL

FIXED = {"spatial_arm": SPATIAL_ARM, "double": DOUBLE, "spherical": SPHERICAL,
         "ankle_3axis": bundled_spec("ankle_3axis").read_text()}


@st.composite
def spatial_trees(draw):
    """A random spatial tree: 1–3 moving segments on hinge, universal or spherical joints (random
    distinct axes, random 3-D locations, each segment's parent any earlier one), off-axis centres of
    mass, full inertia tensors, a point mass, a turned and displaced base, named points on the base
    and on every segment (distal or 3-D) and a point force."""
    number = st.integers(-300, 300).map(lambda v: v / 1000)
    links = draw(st.integers(1, 3))
    text = ['[model]\nname = "tree"\ngravity = 9.81\n',
            f'[[segments]]\nname = "base"\nfixed = true\nlength = 0.2\norigin = [{draw(number)}, {draw(number)}]\n'
            f'angle_deg = {draw(st.integers(-180, 180))}\n']
    for k in range(links):
        a, b = (draw(st.integers(10, 100)) / 1000 for _ in range(2))
        c = (a + b) * draw(st.integers(85, 99)) / 100
        products = [draw(st.integers(-50, 50)) / 1000 * min(a, b, c) for _ in range(3)]
        inertia = ", ".join(f"{v:.8f}" for v in [a, b, c] + products)
        text.append(f'[[segments]]\nname = "s{k}"\nlength = {draw(st.integers(100, 600)) / 1000}\n'
                    f'mass = {draw(st.integers(200, 5000)) / 1000}\n'
                    f'com = [{draw(number)}, {draw(number)}, {draw(number)}]\ninertia = [{inertia}]\n')
        axes = draw(st.permutations("xyz"))[:draw(st.integers(1, 3))]
        kind = {1: "revolute", 2: "universal", 3: "spherical"}[len(axes)]
        parent = "base" if k == 0 else f"s{draw(st.integers(0, k - 1))}"
        text.append(f'[[joints]]\nname = "j{k}"\ntype = "{kind}"\naxes = [{", ".join(f"{chr(34)}{a}{chr(34)}" for a in axes)}]\n'
                    f'parent = "{parent}"\nchild = "s{k}"\nlocation = [{draw(number)}, {draw(number)}, {draw(number)}]\n')
        position = '"distal"' if draw(st.booleans()) else f"[{draw(number)}, {draw(number)}, {draw(number)}]"
        text.append(f'[[points]]\nname = "p{k}"\nsegment = "s{k}"\nposition = {position}\n')
    text.append(f'[[points]]\nname = "on_base"\nsegment = "base"\nposition = [{draw(number)}, {draw(number)}, 0.1]\n')
    text.append(f'[[point_masses]]\nname = "load"\nsegment = "s{links - 1}"\nmass = {draw(st.integers(100, 2000)) / 1000}\n'
                f'position = [{draw(number)}, {draw(number)}, {draw(number)}]\n')
    text.append(f'[[forces]]\nname = "push"\npoint = "p{links - 1}"\n')
    return "\n".join(text)


def _random_values(model, rng) -> dict:
    values = {s: sympy.Float(v) for s, v in zip(model.coordinates, rng.uniform(-1.5, 1.5, len(model.coordinates)))}
    values.update({s: sympy.Float(v) for s, v in zip(model.speeds, rng.uniform(-3, 3, len(model.speeds)))})
    values.update({p.symbol: sympy.Float(p.default * rng.uniform(0.7, 1.4)) for p in model.parameters})
    return values


def _program_values(program, values: dict) -> dict:
    values = dict(values)
    for symbol, expression in program.assignments:
        values[symbol] = expression.xreplace(values)
    return values


def _number(expression, values) -> np.ndarray:
    return np.array(sympy.sympify(expression).xreplace(values).evalf(), dtype=float)


def assert_program_equals_readable_forms(text: str, seed: int, states: int = 2) -> None:
    model = nmsgen.derive(nmsgen.parse_spec(text, "spatial.toml"))
    program = model.point_program
    assert program is not None and set(program.points) == set(model.points)
    rng = np.random.default_rng(seed)
    for _ in range(states):
        values = _random_values(model, rng)
        computed = _program_values(program, values)
        for name, expected in model.points.items():
            got = program.points[name]
            for field in ("position", "velocity", "jacobian"):
                np.testing.assert_allclose(_number(getattr(got, field), computed),
                                           _number(getattr(expected, field), values),
                                           rtol=1e-12, atol=1e-12, err_msg=f"{name}.{field}")
        for field in ("kinetic_energy", "potential_energy"):
            expected = float(_number(getattr(model, field), values))
            got = float(_number(getattr(program, field), computed))
            assert got == pytest.approx(expected, rel=1e-12, abs=1e-12), field


@pytest.mark.parametrize("name", sorted(FIXED))
def test_spatial_point_program_equals_sympy_vector_forms(name):
    assert_program_equals_readable_forms(FIXED[name], sum(map(ord, name)), states=3)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: each example derives a model
@given(text=spatial_trees(), seed=st.integers(0, 1000))
def test_random_trees_points_and_energies_equal_sympy_vector_forms(text, seed):
    assert_program_equals_readable_forms(text, seed)


def _rotation(axis, angle) -> np.ndarray:
    """The rotation matrix (child → parent coordinates) by ``angle`` about the unit ``axis``."""
    a = np.asarray(axis, float)
    skew = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return math.cos(angle) * np.eye(3) + math.sin(angle) * skew + (1 - math.cos(angle)) * np.outer(a, a)


def test_translation_and_fixed_orientation_against_homogeneous_transforms():
    """A slider along a tilted axis of a joint frame turned by a fixed rotation, then a hinge about
    an oblique axis: the program's point, velocity (against the finite-difference rate of the
    NumPy position), Jacobian and energies against 4 × 4 transforms built here."""
    q, u = sympy.symbols("q0 q1", real=True), sympy.symbols("u0 u1", real=True)
    tilt = (0.6, 0.0, 0.8)
    oblique = tuple(v / math.sqrt(3) for v in (1.0, 1.0, 1.0))
    turn = 0.4  # the slider's joint frame: the parent's rotated by 0.4 rad about z
    fixed = coordinate_rotation((0, 0, 1), sympy.Float(math.cos(turn)), sympy.Float(math.sin(turn)))
    joints = (Joint("cart", "base", 0, "translation", tilt, (0.1, -0.2, 0.05), fixed),
              Joint("arm", "cart", 1, "rotation", oblique, (0.0, 0.3, 0.0)))
    inertia = ((0.02, 0.001, 0.0), (0.001, 0.03, 0.002), (0.0, 0.002, 0.025))
    bodies = (RigidBody("cart", 2.0, (0.05, 0.0, 0.0), inertia), RigidBody("arm", 0.7, (0.2, 0.1, -0.05), inertia))
    base_angle = 0.3
    base = coordinate_rotation((0, 0, 1), sympy.Float(math.cos(base_angle)), sympy.Float(math.sin(base_angle)))
    program = spatial_point_program(joints, bodies, {"tip": ("arm", (0.4, 0.0, 0.1))}, "base", base,
                                    (0.5, 0.25, 0.0), 9.81, q, u)

    def frames(x):
        """World transforms of base, cart and arm frames at coordinates ``x``."""
        def pose(rotation, origin):
            t = np.eye(4)
            t[:3, :3], t[:3, 3] = rotation, origin
            return t
        world_base = pose(_rotation((0, 0, 1), base_angle), (0.5, 0.25, 0.0))
        cart = world_base @ pose(_rotation((0, 0, 1), turn), (0.1, -0.2, 0.05)) @ pose(np.eye(3), x[0] * np.array(tilt))
        arm = cart @ pose(_rotation(oblique, x[1]), (0.0, 0.3, 0.0))
        return cart, arm

    def world(transform, point):
        return (transform @ np.r_[point, 1.0])[:3]

    x, rate = np.array([0.15, -0.7]), np.array([0.8, -1.9])
    values = _program_values(program, {q[0]: x[0], q[1]: x[1], u[0]: rate[0], u[1]: rate[1]})
    tip = program.points["tip"]
    h = 1e-6
    position = world(frames(x)[1], (0.4, 0.0, 0.1))
    np.testing.assert_allclose(_number(tip.position, values).ravel(), position, atol=1e-13)
    jacobian = np.column_stack([(world(frames(x + h * e)[1], (0.4, 0.0, 0.1))
                                 - world(frames(x - h * e)[1], (0.4, 0.0, 0.1))) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(_number(tip.jacobian, values), jacobian, atol=1e-8)
    np.testing.assert_allclose(_number(tip.velocity, values).ravel(), jacobian @ rate, atol=1e-8)
    # Energies: ½ m |v_c|² + ½ ω·I ω (ω in body axes from the rate of the rotation), m g y_c.
    kinetic, potential = 0.0, 0.0
    for index, body in enumerate(bodies):
        transform = frames(x)[index]
        after = frames(x + h * rate)[index]
        before = frames(x - h * rate)[index]
        v = (world(after, body.com) - world(before, body.com)) / (2 * h)
        spin = transform[:3, :3].T @ (after[:3, :3] - before[:3, :3]) / (2 * h)
        w = np.array([spin[2, 1], spin[0, 2], spin[1, 0]])
        kinetic += body.mass * v @ v / 2 + w @ np.array(body.inertia) @ w / 2
        potential += body.mass * 9.81 * world(transform, body.com)[1]
    assert float(_number(program.kinetic_energy, values)) == pytest.approx(kinetic, rel=1e-8)
    assert float(_number(program.potential_energy, values)) == pytest.approx(potential, rel=1e-12)
