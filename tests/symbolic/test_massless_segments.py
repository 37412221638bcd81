"""Massless segments (``mass = 0``, no inertia): intermediate frames such as the cross of a
universal joint built from two pin joints, as published OpenSim models have them.

Expected values come from a closed form (a double pendulum whose first link is massless), from
MuJoCo (the universal joint as one body with two hinges; chains whose massless links MuJoCo
must give its smallest accepted mass, 1e-14 kg, a perturbation far below the tolerance) and from
the structure of M (a singular one is refused, naming what carries no mass).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import nmsgen
from nmsgen.errors import NmsgenError

HEAD = '[model]\nname = "{name}"\n\n[[segments]]\nname = "ground"\nlength = 0.2\nfixed = true\n'
G = 9.81
#: MuJoCo refuses moving bodies lighter than mjMINVAL (1e-15): its stand-in for a massless one.
MUJOCO_MASSLESS = 1e-14
QUARTER = math.pi / 2


def seg(name: str, mass: float, com=None, inertia=None, length: float = 0.3) -> str:
    text = f'\n[[segments]]\nname = "{name}"\nlength = {length}\nmass = {mass}\n'
    if com is not None:
        inertia = list(inertia) if isinstance(inertia, tuple) else inertia
        text += f"com = {list(com)}\ninertia = {inertia}\n"
    return text


def hinge(name: str, parent: str, child: str, location, extra: str = "") -> str:
    return (f'\n[[joints]]\nname = "{name}"\nparent = "{parent}"\nchild = "{child}"\nlocation = {list(location)}\n'
            + extra)


# -- a planar double pendulum whose first link is massless: closed form ----------------------

A, M2, C2, I2 = 0.35, 1.7, 0.21, 0.031   # massless link length (m); the second link's m, com, Izz


def planar_spec() -> str:
    return (HEAD.format(name="massless_planar") + seg("strut", 0) + seg("limb", M2, (C2, 0.0), I2)
            + hinge("shoulder", "ground", "strut", (0.0, 0.0)) + hinge("elbow", "strut", "limb", (A, 0.0)))


def closed_form_accelerations(q, u) -> np.ndarray:
    """Lagrange's equations of a point-mass-plus-inertia link at the end of a massless link."""
    c2 = math.cos(q[1])
    m11 = I2 + M2 * (A**2 + C2**2 + 2 * A * C2 * c2)
    m12 = I2 + M2 * (C2**2 + A * C2 * c2)
    m22 = I2 + M2 * C2**2
    h = M2 * A * C2 * math.sin(q[1])
    f1 = h * (2 * u[0] * u[1] + u[1] ** 2) - M2 * G * (A * math.cos(q[0]) + C2 * math.cos(q[0] + q[1]))
    f2 = -h * u[0] ** 2 - M2 * G * C2 * math.cos(q[0] + q[1])
    return np.linalg.solve([[m11, m12], [m12, m22]], [f1, f2])


@pytest.mark.parametrize("form", ["mass_matrix", "aba"])
def test_a_massless_link_matches_the_closed_form(form):
    compiled = nmsgen.build(nmsgen.parse_spec(planar_spec(), "planar.toml"), forward_dynamics=form)
    assert not any(p.startswith("strut.") for p in compiled.parameters), compiled.parameters
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, u = rng.uniform(-2, 2, 2), rng.uniform(-3, 3, 2)
        ours = compiled.forward_dynamics(np.concatenate([q, u]))[2:]
        assert np.allclose(ours, closed_form_accelerations(q, u), rtol=1e-10, atol=1e-10)


def test_a_massless_segment_has_no_mass_parameter_and_an_override_cannot_make_one():
    """Masslessness is structure: the strut has no mass parameter, and a massive segment's mass
    cannot be set to 0 (that would make M singular after the check)."""
    compiled = nmsgen.build(nmsgen.parse_spec(planar_spec(), "planar.toml"))
    with pytest.raises(NmsgenError, match=r"limb\.mass = 0: mass must be positive"):
        compiled.parameter_vector({"limb.mass": 0.0})
    with pytest.raises(NmsgenError, match=r"strut\.mass"):
        compiled.parameter_vector({"strut.mass": 1.0})


# -- a universal joint as two pin joints through a massless cross: MuJoCo's two hinges -------

LIMB = dict(mass=1.3, com=(0.2, 0.01, 0.02), inertia=(0.002, 0.02, 0.021, 0.001, 0.0005, 0.0003))
TURN = f"orientation = [0.0, {QUARTER!r}, 0.0]\nchild_orientation = [0.0, {QUARTER!r}, 0.0]\n"


def two_pins() -> str:
    """Pin a about z into the massless cross, pin b about the cross's x (a joint frame whose z is
    the cross's x, in the parent and in the child): the motion of a universal joint [z, x]."""
    return (HEAD.format(name="two_pins") + seg("cross", 0) + seg("limb", **LIMB)
            + hinge("a", "ground", "cross", (0.0, 0.1, 0.0), "initial_angle = 0.3\n")
            + hinge("b", "cross", "limb", (0.0, 0.0, 0.0), "initial_angle = 0.2\n" + TURN))


def universal() -> str:
    return (HEAD.format(name="universal") + seg("limb", **LIMB)
            + hinge("u", "ground", "limb", (0.0, 0.1, 0.0), 'type = "universal"\naxes = ["z", "x"]\n'
                    'coordinates = ["a", "b"]\ninitial_angle = [0.3, 0.2]\n'))


def universal_mjcf() -> str:
    ixx, iyy, izz, ixy, iyz, ixz = LIMB["inertia"]
    return (f'<mujoco><option gravity="0 {-G} 0"/><worldbody><body name="limb" pos="0 0.1 0">'
            '<joint name="a" type="hinge" axis="0 0 1"/><joint name="b" type="hinge" axis="1 0 0"/>'
            f'<inertial pos="{" ".join(map(str, LIMB["com"]))}" mass="{LIMB["mass"]}" '
            f'fullinertia="{ixx} {iyy} {izz} {ixy} {ixz} {iyz}"/></body></worldbody></mujoco>')


def mujoco_accelerations(xml: str, q, u) -> np.ndarray:
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = q, u
    mujoco.mj_forward(model, data)
    return data.qacc.copy()


@pytest.mark.parametrize("form", ["mass_matrix", "aba"])
def test_two_pins_through_a_massless_cross_are_a_universal_joint(form):
    pins = nmsgen.build(nmsgen.parse_spec(two_pins(), "pins.toml"), forward_dynamics=form)
    joint = nmsgen.build(nmsgen.parse_spec(universal(), "universal.toml"), forward_dynamics=form)
    assert pins.coordinates == joint.coordinates == ("a", "b")
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, u = rng.uniform(-1.5, 1.5, 2), rng.uniform(-3, 3, 2)
        x = np.concatenate([q, u])
        theirs = mujoco_accelerations(universal_mjcf(), q, u)
        for compiled in (pins, joint):
            ours = compiled.forward_dynamics(x)[2:]
            assert np.abs(ours - theirs).max() <= 1e-9 * max(1.0, np.abs(theirs).max()), (ours, theirs)


# -- a massless carriage on a slider (the planar transform derivation): MuJoCo -----------------

def carriage_spec() -> str:
    return (HEAD.format(name="carriage") + seg("carriage", 0) + seg("pole", 0.8, (0.25, 0.02), 0.012)
            + hinge("track", "ground", "carriage", (0.0, 0.1), 'type = "slider"\naxis = [0.8, 0.6, 0.0]\n')
            + hinge("swing", "carriage", "pole", (0.05, 0.0)))


def carriage_mjcf() -> str:
    least = MUJOCO_MASSLESS
    return (f'<mujoco><option gravity="0 {-G} 0"/><worldbody><body pos="0 0.1 0">'
            f'<joint type="slide" axis="0.8 0.6 0"/><inertial pos="0 0 0" mass="{least}" diaginertia="{least} {least} '
            f'{least}"/><body pos="0.05 0 0"><joint type="hinge" axis="0 0 1"/>'
            '<inertial pos="0.25 0.02 0" mass="0.8" diaginertia="0.012 0.012 0.012"/></body></body></worldbody></mujoco>')


def test_a_massless_carriage_on_a_slider_matches_mujoco():
    compiled = nmsgen.build(nmsgen.parse_spec(carriage_spec(), "carriage.toml"))
    rng = np.random.default_rng(8)
    for _ in range(4):
        q, u = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-3, 3)]), rng.uniform(-2, 2, 2)
        theirs = mujoco_accelerations(carriage_mjcf(), q, u)
        ours = compiled.forward_dynamics(np.concatenate([q, u]))[2:]
        assert np.abs(ours - theirs).max() <= 1e-9 * max(1.0, np.abs(theirs).max()), (ours, theirs)


# -- chains with some massless links: MuJoCo ----------------------------------------------

def chain_spec(lengths, masses, spatial: bool) -> str:
    """A chain of hinges (about z; in a spatial chain every other one about the link's y)."""
    text = HEAD.format(name="chain")
    parent = "ground"
    for k, (length, mass) in enumerate(zip(lengths, masses)):
        name = f"link_{k}"
        text += seg(name, mass, None if mass == 0 else (length / 2, 0.01, 0.0),
                    None if mass == 0 else (0.002 * mass, 0.01 * mass, 0.011 * mass), length)
        extra = 'axes = ["y"]\n' if spatial and k % 2 else ""
        text += hinge(f"joint_{k}", parent, name, (lengths[k - 1] if k else 0.0, 0.0, 0.0), extra)
        parent = name
    return text


def chain_mjcf(lengths, masses, spatial: bool) -> str:
    body = ""
    for k in reversed(range(len(lengths))):
        length, mass = lengths[k], masses[k]
        inertial = (f'<inertial pos="0 0 0" mass="{MUJOCO_MASSLESS}" diaginertia="{MUJOCO_MASSLESS} '
                    f'{MUJOCO_MASSLESS} {MUJOCO_MASSLESS}"/>' if mass == 0 else
                    f'<inertial pos="{length / 2} 0.01 0" mass="{mass}" diaginertia="{0.002 * mass} {0.01 * mass} '
                    f'{0.011 * mass}"/>')
        axis = "0 1 0" if spatial and k % 2 else "0 0 1"
        position = f"{lengths[k - 1] if k else 0.0} 0 0"
        body = f'<body pos="{position}"><joint type="hinge" axis="{axis}"/>{inertial}{body}</body>'
    return f'<mujoco><option gravity="0 {-G} 0"/><worldbody>{body}</worldbody></mujoco>'


@st.composite
def chains(draw):
    n = draw(st.integers(2, 4))
    lengths = draw(st.lists(st.floats(0.1, 0.5), min_size=n, max_size=n))
    masses = []
    for k in range(n):
        # A massless link is never the last one nor next to another: its joint then always moves mass.
        massless = k < n - 1 and (not masses or masses[-1] > 0) and draw(st.booleans())
        masses.append(0.0 if massless else draw(st.floats(0.2, 3.0)))
    return lengths, masses, draw(st.booleans())


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(chains(), st.integers(0, 2**16))
def test_chains_with_massless_links_match_mujoco(chain, seed):
    lengths, masses, spatial = chain
    compiled = nmsgen.build(nmsgen.parse_spec(chain_spec(lengths, masses, spatial), "chain.toml"))
    n = len(lengths)
    rng = np.random.default_rng(seed)
    q, u = rng.uniform(-1.5, 1.5, n), rng.uniform(-2, 2, n)
    theirs = mujoco_accelerations(chain_mjcf(lengths, masses, spatial), q, u)
    ours = compiled.forward_dynamics(np.concatenate([q, u]))[n:]
    assert np.abs(ours - theirs).max() <= 1e-8 * max(1.0, np.abs(theirs).max()), (masses, ours, theirs)


# -- what is refused ----------------------------------------------------------------------

def test_a_massless_leaf_is_refused_naming_it():
    text = HEAD.format(name="leaf") + seg("limb", 1.0, (0.1, 0.0), 0.01) + seg("tip", 0) \
        + hinge("shoulder", "ground", "limb", (0.0, 0.0)) + hinge("wrist", "limb", "tip", (0.3, 0.0))
    with pytest.raises(NmsgenError, match=r"segments\[2\] \(tip\)\.mass: 0 \(massless\).*wrist of joint 'wrist' "
                                          r"would move no mass"):
        nmsgen.parse_spec(text, "leaf.toml")


def test_a_point_mass_on_a_massless_segment_carries_its_joint():
    text = (HEAD.format(name="bob") + seg("rod", 0) + hinge("pivot", "ground", "rod", (0.0, 0.0))
            + '\n[[point_masses]]\nname = "bob"\nsegment = "rod"\nmass = 2.0\nposition = [0.5, 0.0]\n')
    compiled = nmsgen.build(nmsgen.parse_spec(text, "bob.toml"))
    q = 0.4
    assert compiled.forward_dynamics(np.array([q, 0.0]))[1] == pytest.approx(-G / 0.5 * math.cos(q), rel=1e-12)


def test_aligned_axes_through_a_massless_frame_are_refused_naming_the_coordinates():
    """Two hinges about the same line through a massless frame: a motion of both moves nothing."""
    text = (HEAD.format(name="aligned") + seg("cross", 0) + seg("limb", **LIMB)
            + hinge("a", "ground", "cross", (0.0, 0.0, 0.0)) + hinge("b", "cross", "limb", (0.0, 0.0, 0.0)))
    with pytest.raises(NmsgenError, match=r"mass matrix is singular at every state: a motion of coordinate\(s\) "
                                          r"a, b moves no mass \(only the massless segment\(s\) cross"):
        nmsgen.build(nmsgen.parse_spec(text, "aligned.toml"))


def test_a_singular_pose_is_told_from_a_singular_structure():
    """Two massless links in a row (planar): the end body's pose is singular where they line up,
    as at zero angles; a start elsewhere builds."""
    text = (HEAD.format(name="folded") + seg("first", 0) + seg("second", 0) + seg("limb", **LIMB)
            + hinge("a", "ground", "first", (0.0, 0.0, 0.0)) + hinge("b", "first", "second", (0.2, 0.0, 0.0))
            + hinge("c", "second", "limb", (0.2, 0.0, 0.0)))
    with pytest.raises(NmsgenError, match=r"joints: the mass matrix is singular at the initial state, a singular "
                                          r"pose: a motion of coordinate\(s\) a, b, c moves no mass .* though not at "
                                          r"other states \(a = "):
        nmsgen.build(nmsgen.parse_spec(text, "folded.toml"))
    bent = text.replace('location = [0.2, 0.0, 0.0]\n\n[[joints]]', 'location = [0.2, 0.0, 0.0]\ninitial_angle = 0.5\n'
                        '\n[[joints]]', 1)
    assert "initial_angle = 0.5" in bent
    assert nmsgen.build(nmsgen.parse_spec(bent, "folded.toml")).coordinates == ("a", "b", "c")


@pytest.mark.parametrize("inertia", ["[0.0, 0.0, 0.0]", "0"])
def test_zero_inertia_may_be_written_out(inertia):
    spec = nmsgen.parse_spec(planar_spec().replace('name = "strut"\nlength = 0.3\nmass = 0\n',
                                                   f'name = "strut"\nlength = 0.3\nmass = 0\ninertia = {inertia}\n'),
                             "planar.toml")
    assert spec.segment("strut").massless


def test_a_massless_segment_with_inertia_is_refused():
    text = planar_spec().replace('name = "strut"\nlength = 0.3\nmass = 0\n',
                                 'name = "strut"\nlength = 0.3\nmass = 0\ninertia = 0.01\n')
    with pytest.raises(NmsgenError, match=r"strut\)\.inertia: a segment of mass 0 is massless and has no inertia"):
        nmsgen.parse_spec(text, "planar.toml")
