"""The recursive programs of trees with transform joints (nmsgen.symbolic.articulated's
TransformJoint: sliders, planar bases, custom joints whose axes follow spline, linear, polynomial
and multiplier functions, frame offsets, locked and coupled coordinates) against Kane's method.

The expected accelerations are ``M⁻¹ f`` of the readable equations — the planar derivation's
Kane terms (planar_transforms.py) or SymPy's ``KanesMethod`` (spatial.py), lambdified here —
independent of the articulated-body algorithm, the CRBA and the RNEA under test; random states,
joint torques and parameters (hypothesis). A coupler across two joints has no articulated-body
program (its coordinate drives two places of the tree) and takes ``M⁻¹ f`` of the recursive M, f.
"""
from __future__ import annotations

import functools

import joint_specs as specs
import numpy as np
import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

import nmsgen
from nmsgen.models import pendulum_chain_spec
from nmsgen.symbolic import DERIVATIONS
from nmsgen.symbolic.model import check_initial_state

COUPLED_CHAIN = pendulum_chain_spec(3) + (
    '\n[[couplers]]\nname = "follow"\ndependent = "joint_3"\nindependent = "joint_2"\n'
    'function = {type = "polynomial", coefficients = [0.2, 0.5, 0.1]}\n')

#: name -> (spec text, the derivations that take it)
CASES = {
    "cart_pole": (specs.cart_pole(), ("planar", "spatial")),
    "slider_chain": (specs.slider_chain(), ("planar", "spatial")),
    "telescope": (specs.telescope(), ("planar", "spatial")),
    "planar_base": (specs.planar_leg(), ("planar", "spatial")),
    "custom_base": (specs.planar_leg("custom"), ("planar", "spatial")),
    "spline_knee": (specs.spline_knee(), ("planar", "spatial")),
    "coupled_knee": (specs.spline_knee(coupled=True), ("planar", "spatial")),
    "spatial_frames": (specs.spatial_frames(), ("spatial",)),
    "coupled_chain": (COUPLED_CHAIN, ("planar", "spatial")),
    **{f"{f}_knee": (specs.function_knee(f), ("planar", "spatial")) for f in specs.KNEE_FUNCTIONS},
    **{f"{f}_knee_3d": (specs.function_knee(f, spatial=True), ("spatial",)) for f in specs.KNEE_FUNCTIONS},
}
PAIRS = [(name, kind) for name, (_, kinds) in CASES.items() for kind in kinds]
#: The default suite's share (every joint kind and function at least once: the multiplier knee's
#: is a SimmSpline, every knee turns by a linear function, the 3-D knee rolls by a polynomial);
#: the rest, mostly SymPy's KanesMethod, under make crosscheck.
FAST = ({(name, "planar") for name, _ in PAIRS if not name.endswith("_knee") or name == "multiplier_knee"}
        | {("spatial_frames", "spatial"), ("polynomial_knee_3d", "spatial")})


@functools.cache
def symbolic(name: str, kind: str) -> nmsgen.SymbolicModel:
    model = DERIVATIONS[kind](nmsgen.parse_spec(CASES[name][0], f"{name}.toml"))
    check_initial_state(model)
    return model


@functools.cache
def compiled(name: str, kind: str, form: str):
    return nmsgen.compile_model(symbolic(name, kind), forward_dynamics=form)


@functools.cache
def models(name: str, kind: str):
    """(symbolic model, compiled ABA or None, compiled M⁻¹ f, Kane's M and f as numpy functions)."""
    model = symbolic(name, kind)
    aba = compiled(name, kind, "aba") if model.articulated is not None else None
    arguments = [*model.coordinates, *model.speeds, *model.inputs, *(p.symbol for p in model.parameters)]
    kane = (sympy.lambdify(arguments, model.mass_matrix, "numpy"), sympy.lambdify(arguments, model.forcing, "numpy"))
    return model, aba, compiled(name, kind, "mass_matrix"), kane


@pytest.mark.parametrize("name,kind", [pair if pair in FAST else pytest.param(*pair, marks=pytest.mark.crosscheck)
                                       for pair in PAIRS])
@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_recursive_programs_equal_kanes_accelerations(name, kind, seed):
    model, aba, solved, (mass, forcing) = models(name, kind)
    rng = np.random.default_rng(seed)
    n = len(model.coordinates)
    q, u = rng.uniform(-2.2, 0.8, n), rng.uniform(-3, 3, n)  # the knee across and beyond its knots
    r = rng.uniform(-5, 5, len(model.inputs))
    p = np.array(solved.parameter_defaults) * rng.uniform(0.7, 1.4, len(solved.parameters))
    arguments = [*q, *u, *r, *p]
    expected = np.linalg.solve(np.array(mass(*arguments), dtype=float), np.array(forcing(*arguments), dtype=float).ravel())
    x = np.concatenate([q, u])
    for compiled in (aba, solved):
        if compiled is None:
            continue
        got = np.array(compiled.functions["forward_dynamics"](x, r, p)).ravel()[n:]
        assert np.abs(got - expected).max() <= 1e-10 * max(1.0, np.abs(expected).max())


def test_only_a_coupler_across_joints_leaves_the_tree_without_the_articulated_body_program():
    with_program = [name for name, kind in sorted(FAST) if symbolic(name, kind).articulated is not None]
    assert sorted({name for name, _ in FAST} - set(with_program)) == ["coupled_chain"]
    assert nmsgen.codegen.forward_dynamics_form(symbolic("coupled_chain", "spatial"), "aba") == "mass_matrix"


@pytest.mark.parametrize("name", ["multiplier_knee_3d", "planar_base"])
def test_the_articulated_body_dynamics_conserve_energy(name):
    aba = compiled(name, "spatial", "aba")
    n = aba.n_coordinates
    x0 = np.array(aba.initial_state, dtype=float)
    x0[n:] = np.linspace(2.0, -2.0, n)
    trajectory = nmsgen.simulate(aba, 0.5, 0.01, x0=x0, rtol=1e-11, atol=1e-11)
    energy = np.array([sum(aba.energy(x)) for x in trajectory.states])
    assert np.abs(energy - energy[0]).max() <= 1e-8 * np.abs(energy).max()
