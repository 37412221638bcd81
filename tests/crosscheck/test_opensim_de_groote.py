"""nmsgen's de_groote_2016 muscle against OpenSim 4.6's DeGrooteFregly2016Muscle (its own venv,
tests/crosscheck/opensim/de_groote_muscle.py): one muscle on a pin joint, its path two points.

At random states (angle, speed, activation, normalized tendon force, excitation) the fiber and
tendon forces, lengths, velocities and the state derivatives agree to ≤ 1e-6 relative; a 0.5-s
forward simulation under a constant excitation gives the same joint angle to ≤ 1e-5 rad.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from de_groote_lever import BODY, POINTS, PROPERTIES, Q0, spec_text

import nmsgen

from opensim_peer import run_in_opensim

SCRIPT = Path(__file__).parent / "opensim" / "de_groote_muscle.py"


def _states(rng: np.random.Generator, compliant: bool, count: int = 12) -> list[dict]:
    return [{"q": float(rng.uniform(-1.3, -0.7)), "u": float(rng.uniform(-2.0, 2.0)),
             "activation": float(rng.uniform(0.1, 1.0)),
             "normalized_tendon_force": float(rng.uniform(0.1, 0.9)) if compliant else 0.0,
             "excitation": float(rng.uniform(0.0, 1.0))} for _ in range(count)]


COMPARED = {"path_length": "path_length", "path_velocity": "path_velocity", "fiber_length": "fascicle_length",
            "fiber_velocity": "fascicle_velocity", "pennation_angle": "pennation_angle",
            "tendon_length": "tendon_length", "tendon_force": "force", "fiber_force": "fiber_force",
            "active_fiber_force": "active_fiber_force", "passive_fiber_force": "passive_fiber_force"}


@pytest.mark.crosscheck
@pytest.mark.parametrize("tendon, damping", [("rigid", 0.0), ("rigid", 0.05), ("compliant", 0.0), ("compliant", 0.05)])
def test_forces_rates_and_a_simulation_match_opensim(tendon, damping):
    compliant = tendon == "compliant"
    model = nmsgen.build(nmsgen.parse_spec(spec_text(tendon, damping), "opensim_lever.toml"))
    x0 = np.array(model.initial_state)
    names = list(model.state_names)
    states = _states(np.random.default_rng(10 + len(tendon)), compliant)
    excitation = 0.7
    request = {"body": BODY, "points": POINTS,
               "muscle": dict(PROPERTIES, fiber_damping=damping, ignore_tendon_compliance=not compliant),
               "states": states,
               "simulate": {"q0": Q0, "activation": 0.3, "excitation": excitation, "duration": 0.5, "step": 0.01,
                            "accuracy": 1e-10,
                            "normalized_tendon_force": float(x0[names.index("m.normalized_tendon_force")])
                            if compliant else 0.0}}
    answer = run_in_opensim(SCRIPT, request)
    for given, theirs in zip(states, answer["states"]):
        x = x0.copy()
        x[names.index("pivot.angle")], x[names.index("pivot.speed")] = given["q"], given["u"]
        x[names.index("m.activation")] = given["activation"]
        if compliant:
            x[names.index("m.normalized_tendon_force")] = given["normalized_tendon_force"]
        r = model.input_vector({"m.excitation": given["excitation"]})
        ours = model.muscle("m", x, r)
        for key, name in COMPARED.items():
            assert ours[name] == pytest.approx(theirs[key], rel=1e-6, abs=1e-9), key
        rates = dict(zip(names, np.asarray(model.forward_dynamics(x, r)).ravel()))
        assert rates["m.activation"] == pytest.approx(theirs["activation_rate"], rel=1e-6, abs=1e-9)
        assert rates["pivot.speed"] == pytest.approx(theirs["acceleration"], rel=1e-6, abs=1e-9)
        if compliant:
            assert rates["m.normalized_tendon_force"] == pytest.approx(theirs["tendon_force_rate"], rel=1e-6, abs=1e-9)
    simulation = answer["simulation"]
    run = nmsgen.simulate(model, 0.5, 0.01, inputs={"m.excitation": excitation}, rtol=1e-11, atol=1e-11)
    ours = np.interp(simulation["time"], run.time, run.angles[:, 0])
    assert np.abs(ours - np.array(simulation["angle"])).max() <= 1e-5
