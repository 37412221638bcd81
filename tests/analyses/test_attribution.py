"""Impedance attribution: the parts (gravity, geometry, FL, FV, passive elements, velocity
products) sum to the exact stiffness and viscosity, and each part matches an independent check."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import nmsgen
from nmsgen.analyses.impedance import EndpointImpedance, ImpedanceWarning, directions
from nmsgen.studies import preflex

from conftest import symbolic_bundled


@pytest.fixture(scope="module")
def variants():
    models = preflex.load_models()
    return {name: preflex.solve_patterns(models[name]) for name in ("II", "III", "IV")}


@pytest.mark.parametrize("name, pattern", [("II", "D"), ("III", "E"), ("IV", "D")])
def test_stiffness_parts_sum_to_the_exact_stiffness(variants, name, pattern):
    variant = variants[name]
    probe = EndpointImpedance(variant.model, "hand", variant.parameters[pattern])
    x0 = np.array(variant.model.initial_state)
    parts = probe.stiffness_attribution(x0)
    total = probe.stiffness_jacobian(x0)
    np.testing.assert_allclose(sum(parts.values()), total, atol=1e-9 * np.abs(total).max())
    # The gravity part is the difference with and without gravity (an independent computation:
    # the gravity parameter zeroed, the posture then out of equilibrium).
    weightless = np.array(variant.parameters[pattern], float)
    weightless[variant.model.parameters.index("gravity")] = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ImpedanceWarning)
        without_gravity = EndpointImpedance(variant.model, "hand", weightless).stiffness_jacobian(x0)
    np.testing.assert_allclose(parts["gravity"], total - without_gravity, atol=1e-9 * np.abs(total).max())
    np.testing.assert_allclose(probe.stiffness_jacobian(x0, gravity=False), without_gravity,
                               atol=1e-9 * np.abs(total).max())
    # Constant moment arms: no geometry stiffness; no velocity dependence at rest.
    assert all(np.abs(v).max() < 1e-9 for k, v in parts.items() if k.endswith("geometry") or k == "velocity products")


@pytest.mark.parametrize("name", ["III", "IV"])
def test_viscosity_parts_sum_to_the_one_sided_viscosity(variants, name):
    variant = variants[name]
    probe = EndpointImpedance(variant.model, "hand", variant.parameters["E"])
    x0 = np.array(variant.model.initial_state)
    for direction in directions(12):
        parts = probe.viscosity_attribution(x0, direction)
        total = probe.viscosity_jacobian(x0, direction) @ direction
        np.testing.assert_allclose(sum(parts.values()) @ direction, total, atol=1e-9 * np.abs(total).max())
        force_velocity = sum(v for k, v in parts.items() if k.endswith("force_velocity")) @ direction
        assert np.linalg.norm(force_velocity) > 0.9 * np.linalg.norm(total)  # FV makes the viscosity


def test_set_II_has_no_viscosity_to_attribute(variants):
    variant = variants["II"]
    probe = EndpointImpedance(variant.model, "hand", variant.parameters["C"])
    parts = probe.viscosity_attribution(np.array(variant.model.initial_state), np.array([1.0, 0.0]))
    assert max(np.abs(v).max() for v in parts.values()) < 1e-6  # N s/m: only the velocity products, O(1e-9)


def test_a_folded_build_gives_the_unfolded_impedance_and_attribution(variants):
    variant = variants["IV"]  # the tendon spec as it is (compliant fascicles re-equilibrated)
    parameters = variant.parameters["D"]
    folded = nmsgen.compile_model(symbolic_bundled("preflex_arm_tendons"), fold_parameters=parameters)
    assert not folded.takes_parameters
    x0 = np.array(variant.model.initial_state)
    unfolded_probe = EndpointImpedance(variant.model, "hand", parameters)
    folded_probe = EndpointImpedance(folded, "hand", parameters)
    total = unfolded_probe.stiffness_jacobian(x0)
    scale = np.abs(total).max()
    np.testing.assert_allclose(folded_probe.stiffness_jacobian(x0), total, atol=1e-9 * scale)
    np.testing.assert_allclose(folded_probe.stiffness_jacobian(x0, gravity=False),
                               unfolded_probe.stiffness_jacobian(x0, gravity=False), atol=1e-9 * scale)
    unfolded_parts, folded_parts = unfolded_probe.stiffness_attribution(x0), folded_probe.stiffness_attribution(x0)
    assert folded_parts.keys() == unfolded_parts.keys()
    for key, value in unfolded_parts.items():
        np.testing.assert_allclose(folded_parts[key], value, atol=1e-9 * scale, err_msg=key)
    direction = np.array([1.0, 0.0])
    viscosity = unfolded_probe.viscosity_jacobian(x0, direction)
    np.testing.assert_allclose(folded_probe.viscosity_jacobian(x0, direction), viscosity,
                               atol=1e-9 * np.abs(viscosity).max())
    # Other parameters than the folded ones are refused (a folded build has no others).
    other = np.array(parameters, float)
    other[folded.parameters.index("gravity")] = 0.0
    with pytest.raises(nmsgen.ModelError, match="folded"):
        EndpointImpedance(folded, "hand", other)
