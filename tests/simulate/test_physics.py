"""Physics against closed forms: energy conservation of free chains, holding torques of the arm."""
from __future__ import annotations

import numpy as np
import pytest

import nmsgen

from conftest import compiled_chain


@pytest.mark.parametrize("links", [2, 3, 4, 5, 6])
def test_free_chain_conserves_energy(links):
    model = compiled_chain(links)
    trajectory = nmsgen.simulate(model, 1.0, 0.01, rtol=1e-13, atol=1e-13)
    energy = np.array([sum(model.energy(x)) for x in trajectory.states])
    kinetic = np.array([model.energy(x)[0] for x in trajectory.states])
    assert kinetic.max() > 1.0  # the chain really moves: joules of kinetic energy exchanged
    drift = np.abs(energy - energy[0]).max() / abs(energy[0])
    assert drift <= 1e-9


def test_arm_holding_torques_equal_the_closed_form(arm):
    # Upper arm vertical (no moment), forearm horizontal: 2 kg at 0.225 m plus the 1 kg gun at
    # 0.45 m about both joints: (2 * 0.225 + 1 * 0.45) * 9.81 = 0.9 * 9.81 N m.
    expected = 0.9 * 9.81
    holding = -arm.forcing(np.array(arm.initial_state))
    np.testing.assert_allclose(holding, [expected, expected], rtol=1e-12)
    assert expected == pytest.approx(8.829)


def test_arm_held_by_its_holding_torques_stays_still(arm):
    torques = {"shoulder.torque": 0.9 * 9.81, "elbow.torque": 0.9 * 9.81}
    trajectory = nmsgen.simulate(arm, 1.0, 0.1, inputs=torques, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(trajectory.states, np.tile(arm.initial_state, (11, 1)), atol=1e-10)
    np.testing.assert_allclose(trajectory.point_path("hand")[-1], [0.45, -0.45], atol=1e-10)


def test_hand_jacobian_matches_finite_differences(arm):
    x = np.array([1.2, 0.7, 0.0, 0.0])
    _, _, jacobian = arm.point("hand", x)
    step = 1e-6
    for j in range(2):
        plus, minus = x.copy(), x.copy()
        plus[j] += step
        minus[j] -= step
        difference = (arm.point("hand", plus)[0] - arm.point("hand", minus)[0]) / (2 * step)
        np.testing.assert_allclose(jacobian[:, j], difference, atol=1e-8)
    speeds = np.array([0.3, -1.1])
    np.testing.assert_allclose(arm.point("hand", np.r_[x[:2], speeds])[1], jacobian @ speeds, atol=1e-14)
