"""Trajectories against an independent engine, MuJoCo (slow: `make crosscheck`).

The MuJoCo models are written here from the same physical description (lengths, masses,
inertias), not from nmsgen's equations; MuJoCo integrates them with its own RK4.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import nmsgen

mujoco = pytest.importorskip("mujoco")

from conftest import compiled_bundled, compiled_chain
from mujoco_models import TIMESTEP, chain_mjcf

pytestmark = pytest.mark.crosscheck


def mujoco_run(xml: str, q0, duration: float, output_step: float, joint_torques=None, gun_force=None,
               force_duration=0.0):
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    data.qpos[:] = q0
    steps_per_output = round(output_step / TIMESTEP)
    force_steps = round(force_duration / TIMESTEP)
    gun = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "gun") if gun_force is not None else -1
    if joint_torques is not None:
        data.qfrc_applied[:] = joint_torques
    angles, step = [data.qpos.copy()], 0
    for _ in range(round(duration / output_step)):
        for _ in range(steps_per_output):
            if gun >= 0:
                data.xfrc_applied[gun, :3] = [gun_force[0], gun_force[1], 0.0] if step < force_steps else 0.0
            mujoco.mj_step(model, data)
            step += 1
        angles.append(data.qpos.copy())
    return np.array(angles)


@pytest.mark.parametrize("links", [2, 3, 4, 6])
def test_pendulum_chain_matches_mujoco(links):
    ours = compiled_chain(links)
    q0 = np.array(ours.initial_state[:links])
    trajectory = nmsgen.simulate(ours, 1.0, 0.05, rtol=1e-12, atol=1e-12)
    reference = mujoco_run(chain_mjcf(links), q0, 1.0, 0.05)
    assert np.abs(trajectory.angles - reference).max() <= 1e-6


def hand_position(angles):
    """Forward kinematics of the chapter arm by hand: shoulder at the origin, base along −x."""
    shoulder, elbow = angles[..., 0], angles[..., 1]
    upper = math.pi + shoulder
    fore = upper + elbow
    return np.stack([0.45 * np.cos(upper) + 0.45 * np.cos(fore), 0.45 * np.sin(upper) + 0.45 * np.sin(fore)], -1)


RECOIL = {
    "horizontal": (-1.0, 0.0),
    "45 deg up": (-math.cos(math.pi / 4), -math.sin(math.pi / 4)),
    "45 deg down": (-math.cos(math.pi / 4), math.sin(math.pi / 4)),
}


@pytest.mark.parametrize("direction", list(RECOIL))
def test_chapter_arm_recoil_matches_mujoco(direction):
    arm = compiled_bundled("chapter_arm")
    fx, fy = (2000.0 * c for c in RECOIL[direction])
    holding = 0.9 * 9.81
    schedule = {"recoil.x": [(0.0, fx), (0.01, 0.0)], "recoil.y": [(0.0, fy), (0.01, 0.0)],
                "shoulder.torque": holding, "elbow.torque": holding}
    trajectory = nmsgen.simulate(arm, 0.1, 0.01, inputs=schedule, rtol=1e-12, atol=1e-12)
    # MuJoCo: world frame at the shoulder; the upper arm's frame is rotated by the base's 180°.
    inertia = 2 * (0.45**2 + 0.05**2) / 12
    segment = f'<inertial pos="0.225 0 0" mass="2" diaginertia="{inertia} {inertia} {inertia}"/>'
    xml = (f'<mujoco><option timestep="{TIMESTEP}" integrator="RK4" gravity="0 -9.81 0"/><worldbody>'
           f'<body name="upper_arm" euler="0 0 180"><joint name="shoulder" type="hinge" axis="0 0 1"/>{segment}'
           f'<body name="forearm" pos="0.45 0 0"><joint name="elbow" type="hinge" axis="0 0 1"/>{segment}'
           '<body name="gun" pos="0.45 0 0"><inertial pos="0 0 0" mass="1" diaginertia="1e-12 1e-12 1e-12"/></body>'
           "</body></body></worldbody></mujoco>")
    reference = mujoco_run(xml, [math.pi / 2, math.pi / 2], 0.1, 0.01, joint_torques=[holding, holding],
                           gun_force=(fx, fy), force_duration=0.01)
    assert np.abs(trajectory.angles - reference).max() <= 1e-6
    assert np.abs(trajectory.point_path("hand") - hand_position(reference)).max() <= 1e-6
    assert np.abs(trajectory.point_path("hand")[-1] - [0.45, -0.45]).max() > 0.05  # it really moved


def _box(mass, length, width):
    transverse = mass * (length**2 + width**2) / 12
    return mass * width**2 / 6, transverse, transverse


@pytest.mark.parametrize("name", ["double", "spherical"])
def test_spatial_pendulums_match_mujoco(name):
    """3-D double pendulum (hinge + universal joint) and a spherical-joint pendulum with a full
    inertia tensor; MuJoCo composes a body's joints in the order listed, like our body-fixed
    sequences."""
    from shared_specs import DOUBLE, SPHERICAL

    text = {"double": DOUBLE, "spherical": SPHERICAL}[name]
    ours = nmsgen.build(nmsgen.parse_spec(text, f"{name}.toml"))
    x0 = np.array(ours.initial_state)
    x0[ours.n_coordinates:] = [0.5, -1.0, 2.0]
    trajectory = nmsgen.simulate(ours, 1.0, 0.05, x0=x0, rtol=1e-12, atol=1e-12)
    option = f'<option timestep="{TIMESTEP}" integrator="RK4" gravity="0 -9.81 0"/>'
    if name == "double":
        bxx, byy, bzz = _box(0.7, 0.3, 0.04)
        body = ('<body name="a" pos="0.1 0 0"><joint name="j1" type="hinge" axis="0 0 1"/>'
                '<inertial pos="0.2 0 0" mass="1" diaginertia="0.002 0.015 0.014"/>'
                '<body name="b" pos="0.4 0 0"><joint name="j2_y" type="hinge" axis="0 1 0"/>'
                '<joint name="j2_z" type="hinge" axis="0 0 1"/>'
                f'<inertial pos="0.15 0 0" mass="0.7" diaginertia="{bxx} {byy} {bzz}"/></body></body>')
    else:
        body = ('<body name="bob" pos="0.05 0 0"><joint name="z" type="hinge" axis="0 0 1"/>'
                '<joint name="x" type="hinge" axis="1 0 0"/><joint name="y" type="hinge" axis="0 1 0"/>'
                '<inertial pos="0.25 0 0" mass="1.3" fullinertia="0.004 0.03 0.028 0.0005 0.0002 0.0"/></body>')
    model = mujoco.MjModel.from_xml_string(f"<mujoco>{option}<worldbody>{body}</worldbody></mujoco>")
    data = mujoco.MjData(model)
    data.qpos[:] = x0[:3]
    data.qvel[:] = x0[3:]
    angles = [data.qpos.copy()]
    for _ in range(20):
        for _ in range(round(0.05 / TIMESTEP)):
            mujoco.mj_step(model, data)
        angles.append(data.qpos.copy())
    assert np.abs(trajectory.angles - np.array(angles)).max() <= 1e-6
