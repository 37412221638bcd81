"""Induced accelerations: the sources sum to the dynamics; soleus extends the knee (example A1)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nmsgen.analyses.induced import induced_accelerations

from chapter_equations import chapter_accelerations
from conftest import compiled_bundled


@pytest.fixture(scope="module")
def model():
    return compiled_bundled("zajac_gordon_3seg_soleus")


@pytest.mark.parametrize("ankle, knee", [(90, 0), (80, 25), (75, 45), (70, 70)])
def test_soleus_accelerates_the_knee_into_extension(model, ankle, knee):
    state = np.array([math.radians(ankle), math.radians(knee), 0.0, 0.0])
    induced = induced_accelerations(model, state)
    soleus = induced.muscles["soleus"]
    assert soleus[0] > 0   # the ankle extends (plantarflexion)
    assert soleus[1] < 0   # the knee angle measures flexion: negative = extension
    # Per newton of soleus force, the chapter's eqs. 10.2-10.3 with T1 = r * 1 N (by hand).
    theta1_dd, theta2_dd = chapter_accelerations(ankle, knee, 0.05)
    assert induced.unit_muscles["soleus"][0] == pytest.approx(theta1_dd, rel=1e-9)
    assert induced.unit_muscles["soleus"][1] == pytest.approx(theta2_dd - theta1_dd, rel=1e-9)


def test_sources_sum_to_the_forward_dynamics(model):
    rng = np.random.default_rng(2)
    for _ in range(5):
        state = np.array([rng.uniform(1.2, 1.9), rng.uniform(0.0, 1.2), rng.uniform(-2, 2), rng.uniform(-2, 2)])
        r = model.input_vector({"ankle.torque": rng.uniform(-50, 50), "knee.torque": rng.uniform(-50, 50)})
        induced = induced_accelerations(model, state, r)
        np.testing.assert_allclose(sum(induced.sources().values()), model.forward_dynamics(state, r)[2:], atol=1e-9)
        np.testing.assert_allclose(induced.total, model.forward_dynamics(state, r)[2:], atol=1e-12)
        assert np.abs(induced.velocity).max() > 0 and np.abs(induced.gravity).max() > 0
        head = induced.points["head"]
        _, _, jacobian = model.point("head", state)
        np.testing.assert_allclose(head["muscle soleus"], jacobian @ induced.muscles["soleus"], atol=1e-12)


def test_gravity_part_is_the_weight_alone(model):
    # With the soleus silent, no inputs and at rest, the whole acceleration is gravity's.
    state = np.array([math.radians(85), math.radians(10), 0.0, 0.0])
    silent = model.parameter_vector({"soleus.activation": 0.0})
    induced = induced_accelerations(model, state, parameters=silent)
    passive = induced.muscles["soleus"]
    np.testing.assert_allclose(induced.gravity + passive, model.forward_dynamics(state, parameters=silent)[2:],
                               atol=1e-12)
