"""Example A1: the derived equations equal the chapter's forms, and the soleus claims hold."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nmsgen.errors import ModelError
from nmsgen.studies.zajac_gordon import POSTURES_DEG, induced_accelerations, soleus_results
from nmsgen.symbolic.chapter_forms import three_segment_form, two_segment_form

from chapter_equations import chapter_accelerations
from conftest import compiled_bundled, symbolic_bundled, symbolic_chain


def test_three_segment_equations_equal_eqs_10_2_and_10_3():
    form = three_segment_form(symbolic_bundled("zajac_gordon_3seg"))
    assert list(form.residual()) == [0, 0]
    assert form.agrees()


def test_the_printed_beta_typo_does_not_agree():
    form = three_segment_form(symbolic_bundled("zajac_gordon_3seg"), typo=True)
    assert not form.agrees()


def test_two_segment_equation_equals_eq_10_1():
    form = two_segment_form(symbolic_bundled("zajac_gordon_2seg"))
    assert form.agrees()
    # Ĩ is the inertia about the ankle: I + m c² (spec: 11.0 + 67.97 * 0.971²).
    value = form.mass_matrix[0, 0].subs(symbolic_bundled("zajac_gordon_2seg").parameter_defaults())
    assert float(value) == pytest.approx(11.0 + 67.97 * 0.971**2, rel=1e-12)


def test_chapter_form_rejects_a_model_of_the_wrong_shape():
    with pytest.raises(ModelError, match="not a 3-segment chain"):
        three_segment_form(symbolic_chain(3))


@pytest.mark.parametrize("ankle, knee", POSTURES_DEG)
def test_induced_accelerations_match_the_chapter_formula(ankle, knee):
    model = compiled_bundled("zajac_gordon_3seg")
    state = np.array([math.radians(ankle), math.radians(knee), 0.3, -0.2])  # velocity terms cancel
    ankle_acc, knee_acc = induced_accelerations(model, state, {"ankle.torque": 100.0})
    theta1_dd, theta2_dd = chapter_accelerations(ankle, knee, 100.0)
    assert ankle_acc == pytest.approx(theta1_dd, rel=1e-10)
    assert knee_acc == pytest.approx(theta2_dd - theta1_dd, rel=1e-10)


def test_soleus_extends_the_ankle_in_both_models_and_the_knee_in_three():
    results = soleus_results(compiled_bundled("zajac_gordon_2seg"), compiled_bundled("zajac_gordon_3seg"))
    assert len(results) == len(POSTURES_DEG)
    for result in results:
        assert result.two_segment_ankle > 0
        assert result.three_segment_ankle > 0
        assert result.three_segment_knee < 0  # knee angle measures flexion: negative = extension
    # 2-segment: θ̈ = T / (I + m c²), independent of posture.
    assert results[0].two_segment_ankle == pytest.approx(100.0 / (11.0 + 67.97 * 0.971**2), rel=1e-12)
