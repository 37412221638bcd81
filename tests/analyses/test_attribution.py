"""Impedance attribution: the parts (gravity, geometry, FL, FV, passive elements, velocity
products) sum to the exact stiffness and viscosity, and each part matches an independent check."""
from __future__ import annotations

import numpy as np
import pytest

from nmsgen.analyses.impedance import EndpointImpedance, directions
from nmsgen.studies import preflex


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
    # The gravity part is the difference with and without gravity (an independent computation).
    np.testing.assert_allclose(parts["gravity"], total - probe.stiffness_jacobian(x0, gravity=False),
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
