"""The OpenSim side of ``nmsgen compare-opensim``: run in the user's OpenSim 4.x Python.

nmsgen runs this file by path (``python opensim_side.py REQUEST.json ANSWER.json``, in a private
temporary working directory, where OpenSim writes its ``opensim.log``) and never imports it; it
imports only opensim and the standard library. The request:

- ``model``: the ``.osim`` file; ``coordinates``: nmsgen's free coordinates (locked and coupled
  ones are not among them: a coupled coordinate follows its CoordinateCouplerConstraint here);
- ``states``: ``[{"q": {name: value}, "u": {name: speed}}]`` (rad or m, per s);
- ``muscle_states``: per state ``{muscle: {"activation": a, "normalized_tendon_force": f}}`` for
  the DeGrooteFregly2016Muscles to compare (the tendon force only for a compliant tendon);
- ``simulation``: ``{"duration", "step", "q", "u", "muscles": [names]}``: the forward
  simulation from that state, with the model's muscles when its force set is exactly those
  DeGrooteFregly2016Muscles (zero excitations), else of the skeleton with all forces removed.

The answer: ``opensim_version``; ``accelerations`` (per state, every coordinate's acceleration
with all forces removed, gravity kept); ``paths`` (per state, every muscle's path length, its
moment arm about each requested coordinate, and whether a wrap object is active);
``muscle_forces`` (per state, fiber and tendon force, N); ``simulation`` (``forces``: "muscles"
or "none" and why, ``times``, ``values``: every requested coordinate at each output time).
"""
import json
import sys

import opensim as osim


def couplers(model):
    """{dependent coordinate: (independent coordinate, function)} of the coupler constraints."""
    found = {}
    constraints = model.getConstraintSet()
    for k in range(constraints.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(constraints.get(k))
        if c is not None:
            found[c.getDependentCoordinateName()] = (c.getIndependentCoordinateNames().get(0), c.getFunction())
    return found


def set_state(model, state, q, u):
    """Set the given coordinates' values and speeds; coupled ones follow their function."""
    coordinates = model.getCoordinateSet()
    for name, value in q.items():
        coordinates.get(name).setValue(state, value, False)
        coordinates.get(name).setSpeedValue(state, u[name])
    for name, (independent, function) in couplers(model).items():
        if independent not in q:
            continue
        x, h = q[independent], 1e-6
        value = function.calcValue(osim.Vector(1, x))
        slope = (function.calcValue(osim.Vector(1, x + h)) - function.calcValue(osim.Vector(1, x - h))) / (2 * h)
        coordinates.get(name).setValue(state, value, False)
        coordinates.get(name).setSpeedValue(state, slope * u[independent])
    model.realizePosition(state)


def skeleton(path):
    model = osim.Model(path)
    model.updForceSet().clearAndDestroy()
    return model


def accelerations(path, names, states):
    model = skeleton(path)
    state = model.initSystem()
    coordinates = model.getCoordinateSet()
    out = []
    for s in states:
        set_state(model, state, s["q"], s["u"])
        model.realizeAcceleration(state)
        out.append({name: coordinates.get(name).getAccelerationValue(state) for name in names})
    return out


def wrapped(geometry, state):
    """Whether the path's current points include a wrap point (a wrap object is active)."""
    current = geometry.getCurrentPath(state)
    return any(osim.PathWrapPoint.safeDownCast(current.get(k)) is not None for k in range(current.getSize()))


def paths(model, state, names, states):
    muscles = model.getMuscles()
    coordinates = model.getCoordinateSet()
    out = []
    for s in states:
        set_state(model, state, s["q"], s["u"])
        entry = {}
        for k in range(muscles.getSize()):
            muscle = muscles.get(k)
            geometry = muscle.getGeometryPath()
            entry[muscle.getName()] = {
                "length": geometry.getLength(state),
                "moment_arms": {name: geometry.computeMomentArm(state, coordinates.get(name)) for name in names},
                "wrapped": wrapped(geometry, state)}
        out.append(entry)
    return out


def de_groote(model, name):
    muscles = model.getMuscles()
    return osim.DeGrooteFregly2016Muscle.safeDownCast(muscles.get(name)) if muscles.contains(name) else None


def muscle_forces(model, state, states, muscle_states):
    out = []
    for s, given in zip(states, muscle_states):
        set_state(model, state, s["q"], s["u"])
        entry = {}
        for name, values in given.items():
            muscle = de_groote(model, name)
            if muscle is None:
                continue
            muscle.setActivation(state, values["activation"])
            if not muscle.get_ignore_tendon_compliance():
                muscle.setNormalizedTendonForce(state, values["normalized_tendon_force"])
        model.realizeDynamics(state)
        for name in given:
            muscle = de_groote(model, name)
            if muscle is not None:
                entry[name] = {"fiber_force": muscle.getFiberForce(state), "tendon_force": muscle.getTendonForce(state)}
        out.append(entry)
    return out


def simulation_forces(model, muscles):
    """("muscles", "") when the force set is exactly the given DeGrooteFregly2016Muscles, else
    ("none", why)."""
    forces = model.getForceSet()
    present = sorted(forces.get(k).getName() for k in range(forces.getSize()))
    if not present:
        return "none", "the model has no forces"
    others = [forces.get(k) for k in range(forces.getSize())
              if forces.get(k).getConcreteClassName() != "DeGrooteFregly2016Muscle"]
    if others:
        kinds = sorted({f.getConcreteClassName() for f in others})
        return "none", f"{len(others)} of its {len(present)} forces are not DeGrooteFregly2016Muscles ({', '.join(kinds)})"
    if present != sorted(muscles):
        return "none", "its DeGrooteFregly2016Muscles are not all in the spec as unsubstituted de_groote_2016 muscles"
    return "muscles", ""


def simulation(path, names, run):
    model = osim.Model(path)
    forces, reason = simulation_forces(model, run["muscles"])
    if forces == "none":
        model.updForceSet().clearAndDestroy()
    state = model.initSystem()
    set_state(model, state, run["q"], run["u"])
    if forces == "muscles":
        model.equilibrateMuscles(state)
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-10)
    state.setTime(0.0)
    manager.initialize(state)
    coordinates = model.getCoordinateSet()
    times, values = [], []
    steps = int(round(run["duration"] / run["step"]))
    for k in range(1, steps + 1):
        state = manager.integrate(min(k * run["step"], run["duration"]))
        times.append(state.getTime())
        values.append({name: coordinates.get(name).getValue(state) for name in names})
    return {"forces": forces, "reason": reason, "times": times, "values": values}


def main(request_file, answer_file):
    request = json.load(open(request_file))
    version = osim.GetVersion()
    if not version.startswith("4."):
        with open(answer_file, "w") as handle:
            json.dump({"opensim_version": version}, handle)
        return
    osim.Logger.setLevelString("warn")
    path, names, states = request["model"], request["coordinates"], request["states"]
    model = osim.Model(path)
    state = model.initSystem()
    missing = [n for n in names if not model.getCoordinateSet().contains(n)]
    answer = {"opensim_version": version, "missing_coordinates": missing}
    if not missing:
        answer["accelerations"] = accelerations(path, names, states)
        answer["paths"] = paths(model, state, names, states)
        answer["muscle_forces"] = muscle_forces(model, state, states, request["muscle_states"])
        if request.get("simulation"):
            answer["simulation"] = simulation(path, names, request["simulation"])
    with open(answer_file, "w") as handle:
        json.dump(answer, handle)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
