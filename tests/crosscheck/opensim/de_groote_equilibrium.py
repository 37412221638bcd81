"""Runs inside OpenSim 4.6's Python (tests/support/opensim_peer.py): the fiber-tendon equilibrium of
one DeGrooteFregly2016Muscle (compliant tendon) on a pin joint, its path two points (ground, body).

Request (JSON): ``body`` {mass, com_x, inertia_zz, gravity}, ``points`` [[x, y] on ground, [x, y] on
the body], ``muscle`` {property: value}, ``states`` [{q, activation}] (zero speed). For each state
OpenSim's ``Model.equilibrateMuscles`` (DeGrooteFregly2016Muscle::computeInitialFiberEquilibrium:
bisection on the normalized tendon force) sets the tendon state. Answer: per state the normalized
tendon force, the tendon force (N) and the fiber length (m). Imports only opensim and the standard
library.
"""
from __future__ import annotations

import json
import sys

import opensim as osim


def main(request_file: str, answer_file: str) -> None:
    with open(request_file) as handle:
        request = json.load(handle)
    model = osim.Model()
    b = request["body"]
    model.setGravity(osim.Vec3(0, -b["gravity"], 0))
    body = osim.Body("lever", b["mass"], osim.Vec3(b["com_x"], 0, 0), osim.Inertia(1e-3, 1e-3, b["inertia_zz"]))
    model.addBody(body)
    pin = osim.PinJoint("pivot", model.getGround(), osim.Vec3(0), osim.Vec3(0), body, osim.Vec3(0), osim.Vec3(0))
    model.addJoint(pin)
    muscle = osim.DeGrooteFregly2016Muscle()
    muscle.setName("m")
    for key, value in request["muscle"].items():
        getattr(muscle, f"set_{key}")(value)
    (gx, gy), (bx, by) = request["points"]
    muscle.addNewPathPoint("origin", model.getGround(), osim.Vec3(gx, gy, 0))
    muscle.addNewPathPoint("insertion", body, osim.Vec3(bx, by, 0))
    model.addForce(muscle)
    state = model.initSystem()
    coordinate = pin.getCoordinate()
    answers = []
    for given in request["states"]:
        coordinate.setValue(state, given["q"], False)
        coordinate.setSpeedValue(state, 0.0)
        muscle.setActivation(state, given["activation"])
        model.equilibrateMuscles(state)
        model.realizeDynamics(state)
        answers.append({"normalized_tendon_force": muscle.getNormalizedTendonForce(state),
                        "tendon_force": muscle.getTendonForce(state), "fiber_length": muscle.getFiberLength(state)})
    with open(answer_file, "w") as handle:
        json.dump({"states": answers}, handle)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
