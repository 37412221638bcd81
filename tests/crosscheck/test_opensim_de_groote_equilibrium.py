"""The fiber–tendon equilibrium of a compliant De Groote muscle (nmsgen.analyses.fiber_equilibrium)
against OpenSim 4.6's DeGrooteFregly2016Muscle: ``Model.equilibrateMuscles`` at zero speed
(tests/crosscheck/opensim/de_groote_equilibrium.py) on the lever of test_opensim_de_groote, at
postures and activations across the force–length curve (both limbs)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from de_groote_lever import BODY, POINTS, PROPERTIES, spec_text

import nmsgen
from nmsgen.analyses.fiber_equilibrium import equilibrate_tendon_forces
from nmsgen.analyses.posture import static_muscle_torques

from opensim_peer import run_in_opensim

SCRIPT = Path(__file__).parent / "opensim" / "de_groote_equilibrium.py"


@pytest.mark.crosscheck
@pytest.mark.parametrize("damping", [0.0, 0.05])
def test_tendon_force_in_equilibrium_matches_opensim(damping):
    model = nmsgen.build(nmsgen.parse_spec(spec_text("compliant", damping), "opensim_lever.toml"))
    names = list(model.state_names)
    rng = np.random.default_rng(5)
    states = [{"q": float(q), "activation": float(a)}
              for q, a in zip(rng.uniform(-1.6, -0.4, 10), rng.uniform(0.02, 1.0, 10))]
    answer = run_in_opensim(SCRIPT, {"body": BODY, "points": POINTS, "muscle": dict(PROPERTIES, fiber_damping=damping),
                                     "states": states})
    for given, theirs in zip(states, answer["states"]):
        x = np.array(model.initial_state)
        x[names.index("pivot.angle")], x[names.index("m.activation")] = given["q"], given["activation"]
        solved = equilibrate_tendon_forces(model, x)
        ours = model.muscle("m", solved)
        assert solved[names.index("m.normalized_tendon_force")] == pytest.approx(
            theirs["normalized_tendon_force"], rel=1e-8, abs=1e-10)
        assert ours["fascicle_length"] == pytest.approx(theirs["fiber_length"], rel=1e-8)
        # The static torque at that activation is the moment arm times OpenSim's tendon force.
        torque = static_muscle_torques(model, x, ["m"], {"m": given["activation"]})
        assert torque[0] == pytest.approx(ours["moment_arm.pivot"] * theirs["tendon_force"], rel=1e-8)
