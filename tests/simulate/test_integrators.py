"""The integrator registry: the CLI offers exactly the registered methods, and a method added as
one entry (explicit Euler, defined here) runs through simulate() like the built-in ones."""
from __future__ import annotations

import importlib
from types import MappingProxyType

import casadi as ca
import numpy as np
import pytest

import nmsgen
from nmsgen.cli import parser
from nmsgen.errors import ModelError

simulate_module = importlib.import_module("nmsgen.simulate")

# One link about a fixed pin, no gravity: a constant torque tau gives theta = tau t^2 / (2 I_O),
# I_O = m (L^2 + w^2)/12 + m (L/2)^2 about the pin.
LINK = """
[model]
name = "free_link"
gravity = 0.0

[[segments]]
name = "base"
fixed = true
length = 0.1

[[segments]]
name = "link"
length = 0.5
mass = 2.0
width = 0.04

[[joints]]
name = "pin"
parent = "base"
child = "link"
"""
MASS, LENGTH, WIDTH, TORQUE = 2.0, 0.5, 0.04, 0.3
INERTIA = MASS * (LENGTH**2 + WIDTH**2) / 12 + MASS * (LENGTH / 2) ** 2


def _build_euler(model, grid, breaks, rtol, atol, step):
    """Explicit Euler, equal steps no longer than ``step`` in every grid interval."""
    x0 = ca.MX.sym("x0", model.n_states)
    inputs = ca.MX.sym("r", len(model.inputs), len(grid) - 1)
    p = [ca.MX.sym("p", len(model.parameters))] if model.takes_parameters else []
    dynamics = model.functions["forward_dynamics"]
    x, columns = x0, [x0]
    for k in range(len(grid) - 1):
        count = max(1, int(np.ceil((grid[k + 1] - grid[k]) / step - 1e-9)))
        h = (grid[k + 1] - grid[k]) / count
        for _ in range(count):
            x = x + h * dynamics(x, inputs[:, k], *p)
        columns.append(x)
    return ca.Function("simulation", [x0, inputs, *p], [ca.horzcat(*columns)])


def _check_euler(duration, rtol, atol, step):
    if not step > 0:
        raise ModelError(f"euler step must be positive, got {step}")


EULER = simulate_module.Integrator(_build_euler, _check_euler, c_code=False, description="explicit Euler")


def test_the_command_line_offers_exactly_the_registered_methods(tmp_path):
    arguments = ["simulate", "spec.toml", "--duration", "1", "--output-step", "0.5", "-o", str(tmp_path / "x.csv")]
    for method in simulate_module.INTEGRATORS:
        assert parser().parse_args(arguments + ["--method", method]).method == method
    with pytest.raises(SystemExit):
        parser().parse_args(arguments + ["--method", "euler"])


def test_an_unknown_method_names_the_registered_ones():
    model = nmsgen.build(nmsgen.parse_spec(LINK, "free_link.toml"))
    with pytest.raises(ModelError, match="unknown integration method 'euler'; choose 'cvodes' or 'rk4'"):
        nmsgen.simulate(model, 0.1, 0.05, method="euler")


def test_a_registered_method_runs_through_simulate_and_converges(monkeypatch):
    monkeypatch.setattr(simulate_module, "INTEGRATORS",
                        MappingProxyType({**simulate_module.INTEGRATORS, "euler": EULER}))
    model = nmsgen.build(nmsgen.parse_spec(LINK, "free_link.toml"))
    exact = TORQUE * 1.0**2 / (2 * INERTIA)
    errors = []
    for step in (1e-2, 5e-3):
        trajectory = nmsgen.simulate(model, 1.0, 0.5, inputs={"pin.torque": TORQUE}, method="euler", step=step)
        errors.append(abs(trajectory.angles[-1, 0] - exact))
        # Explicit Euler on theta'' = a: theta_N = a h^2 N (N - 1)/2, an error of a t h / 2.
        assert errors[-1] == pytest.approx(TORQUE / INERTIA * 1.0 * step / 2, rel=1e-6)
    assert errors[1] == pytest.approx(errors[0] / 2, rel=1e-6)   # first order
    with pytest.raises(ModelError, match="c_code needs method='rk4'"):
        nmsgen.simulate(model, 1.0, 0.5, method="euler", c_code=True)
