"""Test models built with OpenSim 4.6's own API, saved as .osim, and OpenSim's reference values.

Runs inside OpenSim's Python (tests/support/opensim_peer.py): imports only opensim, numpy and
the standard library. Request: ``{"directory": DIR, "models": [names], "samples": n, "seed": s}``.
For each model it writes ``DIR/<name>.osim`` and answers, at random states (coordinates inside
their ranges, speeds in [-2, 2] per s):

- ``accelerations``: every free coordinate's acceleration with all forces removed (gravity only);
- ``paths``: every muscle's path length and its moment arm about every free coordinate;
- ``muscle_forces`` (model ``arm``): DeGrooteFregly2016Muscle fiber and tendon force at given
  activations (rigid tendon: the state is the coordinates, their speeds and the activation);
- ``simulation`` (model ``arm``): joint angles of a 0.5-s forward simulation at constant
  activations (ignore_activation_dynamics), integrator accuracy 1e-10.

Models: ``arm`` (two pin joints, path-point DeGrooteFregly2016 muscles), ``spatial`` (gimbal and
universal joints, full inertia tensors, a weld), ``planar_base`` (a PlanarJoint floating base),
``spline_knee`` (a CustomJoint whose translations are SimmSplines of the knee angle, with a
ConditionalPathPoint and a MovingPathPoint), ``coupler`` (a CoordinateCouplerConstraint),
``wrapped`` and ``wrapped_spatial`` (a muscle over a WrapCylinder at the elbow, in-plane and
helical; their elbows also sampled on a grid so that the wrap is on in some states and off in
others; ``paths`` then also gives each muscle's ``straight_length``, the polyline through its
points, which OpenSim's length exceeds exactly where the wrap is active), ``massless`` (a universal
joint built from two PinJoints through a body of mass 0 and no inertia).
"""
import json
import sys

import numpy as np
import opensim as osim

G = 9.80665


def vec(x, y, z):
    return osim.Vec3(float(x), float(y), float(z))


def body(model, name, mass, com, inertia):
    b = osim.Body(name, mass, vec(*com), osim.Inertia(*inertia))
    model.addBody(b)
    return b


def name_coordinates(joint, names, defaults, ranges):
    for k, (name, default, (low, high)) in enumerate(zip(names, defaults, ranges)):
        c = joint.upd_coordinates(k)
        c.setName(name)
        c.setDefaultValue(default)
        c.setRangeMin(low)
        c.setRangeMax(high)
        c.setDefaultClamped(False)


def muscle(model, name, points, tendon_slack, rigid=True, force=800.0, fiber=0.12, pennation=0.1):
    m = osim.DeGrooteFregly2016Muscle()
    m.setName(name)
    m.set_max_isometric_force(force)
    m.set_optimal_fiber_length(fiber)
    m.set_tendon_slack_length(tendon_slack)
    m.set_pennation_angle_at_optimal(pennation)
    m.set_ignore_tendon_compliance(rigid)
    for k, (frame, location) in enumerate(points):
        m.addNewPathPoint(f"{name}-P{k + 1}", frame, vec(*location))
    model.addForce(m)
    return m


def arm():
    model = osim.Model()
    model.setName("arm")
    model.setGravity(vec(0, -G, 0))
    upper = body(model, "upper_arm", 2.1, (0.012, -0.16, 0.004), (0.021, 0.0032, 0.0205, 0.0004, 0.0002, 0.0003))
    fore = body(model, "forearm", 1.3, (0.008, -0.13, -0.003), (0.011, 0.0019, 0.0108, 0.0002, 0.0001, 0.0002))
    shoulder = osim.PinJoint("shoulder", model.getGround(), vec(0.02, 1.4, 0.01), vec(0, 0, 0),
                             upper, vec(0, 0, 0), vec(0, 0, 0))
    elbow = osim.PinJoint("elbow", upper, vec(0.005, -0.31, 0.002), vec(0, 0, 0), fore, vec(0, 0, 0), vec(0, 0, 0))
    name_coordinates(shoulder, ["shoulder_flex"], [0.3], [(-1.5, 2.5)])
    name_coordinates(elbow, ["elbow_flex"], [0.8], [(0.0, 2.4)])
    model.addJoint(shoulder)
    model.addJoint(elbow)
    ground = model.getGround()
    muscle(model, "delt", [(ground, (0.05, 1.45, 0.01)), (upper, (0.03, -0.08, 0.0))], 0.05)
    muscle(model, "biceps", [(ground, (0.03, 1.42, 0.02)), (upper, (0.035, -0.15, 0.01)),
                             (fore, (0.02, -0.05, 0.005))], 0.18)
    muscle(model, "triceps", [(upper, (-0.03, -0.05, 0.0)), (upper, (-0.03, -0.28, 0.0)),
                              (fore, (-0.02, 0.03, 0.0))], 0.15)
    return model


def spatial():
    model = osim.Model()
    model.setName("spatial")
    model.setGravity(vec(0, -G, 0))
    a = body(model, "thorax", 3.0, (0.01, -0.12, 0.02), (0.05, 0.02, 0.045, 0.003, -0.002, 0.001))
    b = body(model, "limb", 1.5, (0.0, -0.14, 0.01), (0.012, 0.004, 0.011, -0.001, 0.0005, 0.0007))
    c = body(model, "hand", 0.4, (0.01, -0.04, 0.0), (0.0008, 0.0003, 0.0007, 0.0001, 0.0, 0.00005))
    # GimbalJoint: body-fixed X-Y-Z angles with u = q̇ (a BallJoint's speeds are angular velocity components)
    ball = osim.GimbalJoint("ball", model.getGround(), vec(0, 1.0, 0), vec(0, 0, 0), a, vec(0, 0, 0), vec(0, 0, 0))
    universal = osim.UniversalJoint("universal", a, vec(0.02, -0.25, 0.01), vec(0, 0, 0), b, vec(0, 0, 0), vec(0, 0, 0))
    weld = osim.WeldJoint("wrist", b, vec(0.0, -0.28, 0.0), vec(0.2, -0.1, 0.3), c, vec(0.0, 0.02, 0.0), vec(0, 0, 0))
    name_coordinates(ball, ["ball_x", "ball_y", "ball_z"], [0.1, -0.2, 0.3], [(-1, 1)] * 3)
    name_coordinates(universal, ["uni_x", "uni_y"], [0.2, 0.1], [(-1, 1)] * 2)
    for j in (ball, universal, weld):
        model.addJoint(j)
    muscle(model, "crossing", [(model.getGround(), (0.05, 1.05, 0.03)), (a, (0.03, -0.2, 0.02)),
                               (c, (0.0, -0.03, 0.01))], 0.3)
    return model


def planar_base():
    model = osim.Model()
    model.setName("planar_base")
    model.setGravity(vec(0, -G, 0))
    pelvis = body(model, "pelvis", 10.0, (-0.07, 0.0, 0.0), (0.1, 0.09, 0.06, 0, 0, 0))
    thigh = body(model, "thigh", 7.0, (0.0, -0.17, 0.0), (0.13, 0.035, 0.14, 0, 0, 0))
    base = osim.PlanarJoint("base", model.getGround(), vec(0, 0, 0), vec(0, 0, 0), pelvis, vec(0, 0, 0), vec(0, 0, 0))
    hip = osim.PinJoint("hip", pelvis, vec(-0.07, -0.07, 0.0), vec(0, 0, 0), thigh, vec(0, 0, 0), vec(0, 0, 0))
    name_coordinates(base, ["pelvis_tilt", "pelvis_tx", "pelvis_ty"], [0.1, 0.0, 0.95],
                     [(-1.5, 1.5), (-5, 5), (-1, 2)])
    name_coordinates(hip, ["hip_flexion"], [0.2], [(-1.5, 2.0)])
    model.addJoint(base)
    model.addJoint(hip)
    muscle(model, "iliopsoas", [(pelvis, (0.0, 0.05, 0.0)), (thigh, (0.03, -0.08, 0.0))], 0.1)
    return model


def spline(xs, ys):
    s = osim.SimmSpline()
    for x, y in zip(xs, ys):
        s.addPoint(x, y)
    return s


KNEE_X = [-2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344, 0.337395, 0.490178,
          1.52146, 2.0944]
KNEE_TX = [-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435, -0.005574,
           -0.005435, -0.00525]
KNEE_Y = [-2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 2.0944]
KNEE_TY = [-0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264, -0.396]


def spline_knee():
    model = osim.Model()
    model.setName("spline_knee")
    model.setGravity(vec(0, -G, 0))
    femur = body(model, "femur", 9.3, (0.0, -0.17, 0.0), (0.1339, 0.0351, 0.1412, 0, 0, 0))
    tibia = body(model, "tibia", 3.7, (0.0, -0.1867, 0.0), (0.0504, 0.0051, 0.0511, 0, 0, 0))
    hip = osim.PinJoint("hip", model.getGround(), vec(0, 1.0, 0), vec(0, 0, 0), femur, vec(0, 0, 0), vec(0, 0, 0))
    name_coordinates(hip, ["hip_flexion"], [0.3], [(-1.5, 2.0)])
    transform = osim.SpatialTransform()
    for k, axis in enumerate([(0, 0, 1), (1, 0, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]):
        transform.updTransformAxis(k).set_axis(vec(*axis))
    names = osim.ArrayStr()
    names.append("knee_angle")
    rotation = transform.updTransformAxis(0)
    rotation.setCoordinateNames(names)
    rotation.set_axis(vec(0, 0, 1))
    rotation.set_function(osim.LinearFunction(1.0, 0.0))  # a copy: setFunction adopts a Python-owned object
    for k, (xs, ys) in ((3, (KNEE_X, KNEE_TX)), (4, (KNEE_Y, KNEE_TY))):
        axis = transform.updTransformAxis(k)
        axis.setCoordinateNames(names)
        axis.set_function(spline(xs, ys))
    knee = osim.CustomJoint("knee", femur, vec(0, 0, 0), vec(0, 0, 0), tibia, vec(0, 0, 0), vec(0, 0, 0), transform)
    model.addJoint(hip)
    model.addJoint(knee)
    model.finalizeFromProperties()   # a CustomJoint makes its coordinates from the transform's names here
    name_coordinates(knee, ["knee_angle"], [-0.5], [(-2.0, 0.15)])
    m = muscle(model, "vasti", [(femur, (0.029, -0.1924, 0.031)), (femur, (0.0335, -0.2084, 0.0285))], 0.136)
    conditional = osim.ConditionalPathPoint()
    conditional.setName("vasti-P3")
    conditional.updSocket("parent_frame").setConnecteePath("/bodyset/femur")  # paths survive the clone below
    conditional.set_location(vec(0.0343, -0.403, 0.0055))
    conditional.updSocket("coordinate").setConnecteePath("/jointset/knee/knee_angle")
    conditional.setRangeMin(-2.61799)
    conditional.setRangeMax(-1.42)
    m.updGeometryPath().updPathPointSet().cloneAndAppend(conditional)
    moving = osim.MovingPathPoint()
    moving.setName("vasti-P4")
    moving.updSocket("parent_frame").setConnecteePath("/bodyset/tibia")
    moving.set_x_location(spline([-2.0944, -1.0472, 0.0, 2.0944], [0.0083, 0.0293, 0.0555, 0.0649]))
    moving.set_y_location(spline([-2.0944, -1.0472, 0.0, 2.0944], [0.0256, 0.0271, 0.0253, -0.0686]))
    moving.set_z_location(osim.Constant(0.0018))
    for axis in "xyz":
        moving.updSocket(f"{axis}_coordinate").setConnecteePath("/jointset/knee/knee_angle")
    m.updGeometryPath().updPathPointSet().cloneAndAppend(moving)
    return model


def coupler():
    model = osim.Model()
    model.setName("coupler")
    model.setGravity(vec(0, -G, 0))
    a = body(model, "link_a", 2.0, (0.0, -0.15, 0.0), (0.02, 0.003, 0.02, 0, 0, 0))
    b = body(model, "link_b", 1.0, (0.0, -0.12, 0.0), (0.01, 0.002, 0.01, 0, 0, 0))
    first = osim.PinJoint("first", model.getGround(), vec(0, 1.0, 0), vec(0, 0, 0), a, vec(0, 0, 0), vec(0, 0, 0))
    second = osim.PinJoint("second", a, vec(0, -0.3, 0), vec(0, 0, 0), b, vec(0, 0, 0), vec(0, 0, 0))
    name_coordinates(first, ["angle_a"], [0.2], [(-1.5, 1.5)])
    name_coordinates(second, ["angle_b"], [0.2], [(-3.0, 3.0)])
    model.addJoint(first)
    model.addJoint(second)
    constraint = osim.CoordinateCouplerConstraint()
    constraint.setName("b_follows_a")
    names = osim.ArrayStr()
    names.append("angle_a")
    constraint.setIndependentCoordinateNames(names)
    constraint.setDependentCoordinateName("angle_b")
    constraint.setFunction(osim.LinearFunction(0.6, 0.08))
    model.addConstraint(constraint)
    muscle(model, "flexor", [(model.getGround(), (0.04, 1.05, 0.0)), (b, (0.03, -0.05, 0.0))], 0.2)
    return model


def wrapped_arm(name, cylinder_rotation, quadrant, origin, insertion, shoulder):
    """Two links (a shoulder ``shoulder``: "pin" or "gimbal"; a pin elbow about z) and one muscle
    from ``origin`` on the upper arm to ``insertion`` on the forearm over a WrapCylinder at the
    elbow (radius 0.03 m, on the upper arm, rotated by ``cylinder_rotation``)."""
    model = osim.Model()
    model.setName(name)
    model.setGravity(vec(0, -G, 0))
    upper = body(model, "upper_arm", 2.1, (0.012, -0.16, 0.004), (0.021, 0.0032, 0.0205, 0.0004, 0.0002, 0.0003))
    fore = body(model, "forearm", 1.3, (0.008, -0.13, -0.003), (0.011, 0.0019, 0.0108, 0.0002, 0.0001, 0.0002))
    if shoulder == "gimbal":
        joint = osim.GimbalJoint("shoulder", model.getGround(), vec(0, 1.4, 0), vec(0, 0, 0), upper, vec(0, 0, 0),
                                 vec(0, 0, 0))
        name_coordinates(joint, ["shoulder_x", "shoulder_y", "shoulder_z"], [0.1, -0.1, 0.2], [(-0.6, 0.6)] * 3)
    else:
        joint = osim.PinJoint("shoulder", model.getGround(), vec(0, 1.4, 0), vec(0, 0, 0), upper, vec(0, 0, 0),
                              vec(0, 0, 0))
        name_coordinates(joint, ["shoulder_flex"], [0.3], [(-1.5, 2.5)])
    elbow = osim.PinJoint("elbow", upper, vec(0.0, -0.3, 0.0), vec(0, 0, 0), fore, vec(0, 0, 0), vec(0, 0, 0))
    name_coordinates(elbow, ["elbow_flex"], [0.8], [(0.0, 2.0)])
    model.addJoint(joint)
    model.addJoint(elbow)
    cylinder = osim.WrapCylinder()
    cylinder.setName("elbow_cylinder")
    cylinder.set_radius(0.03)
    cylinder.set_length(0.4)
    cylinder.set_translation(vec(0.0, -0.3, 0.0))
    cylinder.set_xyz_body_rotation(vec(*cylinder_rotation))
    cylinder.set_quadrant(quadrant)
    upper.addWrapObject(cylinder)
    m = muscle(model, "extensor", [(upper, origin), (fore, insertion)], 0.15)
    m.updGeometryPath().addPathWrap(cylinder)
    return model


def massless():
    model = osim.Model()
    model.setName("massless")
    model.setGravity(vec(0, -G, 0))
    cross = body(model, "cross", 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    limb = body(model, "limb", 1.6, (0.02, -0.18, 0.01), (0.019, 0.003, 0.018, 0.0004, -0.0002, 0.0003))
    # The second pin's frames are turned so that its z is the cross's x: the two pins are a universal joint.
    first = osim.PinJoint("hinge_a", model.getGround(), vec(0.0, 1.2, 0.0), vec(0, 0, 0), cross, vec(0, 0, 0),
                          vec(0, 0, 0))
    second = osim.PinJoint("hinge_b", cross, vec(0.0, -0.02, 0.0), vec(0, np.pi / 2, 0), limb, vec(0.0, 0.03, 0.0),
                           vec(0, np.pi / 2, 0))
    name_coordinates(first, ["flexion"], [0.3], [(-1.5, 1.5)])
    name_coordinates(second, ["abduction"], [-0.2], [(-1.0, 1.0)])
    model.addJoint(first)
    model.addJoint(second)
    muscle(model, "abductor", [(model.getGround(), (0.06, 1.25, 0.04)), (limb, (0.03, -0.1, 0.02))], 0.1)
    return model


def wrapped():
    """In-plane geometry (cylinder axis along the elbow's z, both points at z = 0): OpenSim's path
    is the exact shortest one; quadrant -x (the long way round beyond half a turn)."""
    return wrapped_arm("wrapped", (0.0, 0.0, 0.0), "-x", (-0.04, -0.1, 0.0), (-0.035, -0.08, 0.0), "pin")


def wrapped_spatial():
    """A tilted cylinder and end points 0.09 m apart along its axis (a helical wrap), a gimbal
    shoulder: OpenSim's path then approximates the shortest one (its tangent points by a plane)."""
    return wrapped_arm("wrapped_spatial", (0.25, -0.15, 0.0), "all", (-0.04, -0.1, -0.04), (-0.035, -0.08, 0.05),
                       "gimbal")


BUILDERS = {"arm": arm, "spatial": spatial, "planar_base": planar_base, "spline_knee": spline_knee,
            "coupler": coupler, "wrapped": wrapped, "wrapped_spatial": wrapped_spatial,
            "massless": massless}
#: Models whose elbow is also sampled on a grid over its whole range (the wrap on and off).
ELBOW_GRID = {"wrapped": 12, "wrapped_spatial": 12}


def dependent_coordinates(model):
    """{dependent name: (independent name, function)} of the model's coupler constraints."""
    found = {}
    constraints = model.getConstraintSet()
    for k in range(constraints.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(constraints.get(k))
        if c is not None:
            found[c.getDependentCoordinateName()] = (c.getIndependentCoordinateNames().get(0), c.getFunction())
    return found


def set_state(model, state, q, u):
    """Set the free coordinates' values and speeds; dependent ones follow their coupler."""
    coordinates = model.getCoordinateSet()
    dependents = dependent_coordinates(model)
    for name, value in q.items():
        coordinates.get(name).setValue(state, value, False)
        coordinates.get(name).setSpeedValue(state, u[name])
    for name, (independent, function) in dependents.items():
        x = q[independent]
        h = 1e-6
        value = function.calcValue(osim.Vector(1, x))
        slope = (function.calcValue(osim.Vector(1, x + h)) - function.calcValue(osim.Vector(1, x - h))) / (2 * h)
        coordinates.get(name).setValue(state, value, False)
        coordinates.get(name).setSpeedValue(state, slope * u[independent])
    model.realizePosition(state)


def free_coordinates(model):
    dependents = dependent_coordinates(model)
    coordinates = model.getCoordinateSet()
    return [coordinates.get(k) for k in range(coordinates.getSize()) if coordinates.get(k).getName() not in dependents]


def random_states(model, samples, rng):
    states = []
    for _ in range(samples):
        q, u = {}, {}
        for c in free_coordinates(model):
            low, high = max(c.getRangeMin(), -3.0), min(c.getRangeMax(), 3.0)
            q[c.getName()] = float(rng.uniform(low + 0.05 * (high - low), high - 0.05 * (high - low)))
            u[c.getName()] = float(rng.uniform(-2.0, 2.0))
        states.append({"q": q, "u": u})
    return states


def accelerations(path, states):
    model = osim.Model(path)
    model.updForceSet().clearAndDestroy()
    state = model.initSystem()
    out = []
    for s in states:
        set_state(model, state, s["q"], s["u"])
        model.realizeAcceleration(state)
        out.append({c.getName(): c.getAccelerationValue(state) for c in free_coordinates(model)})
    return out


def paths(path, states):
    model = osim.Model(path)
    state = model.initSystem()
    muscles = model.getMuscles()
    out = []
    for s in states:
        set_state(model, state, s["q"], s["u"])
        entry = {}
        for k in range(muscles.getSize()):
            m = muscles.get(k)
            geometry = m.getGeometryPath()
            entry[m.getName()] = {"length": geometry.getLength(state), "straight_length": straight_length(geometry, state),
                                  "moment_arms": {c.getName(): geometry.computeMomentArm(state, c)
                                                  for c in free_coordinates(model)}}
        out.append(entry)
    return out


def length_differences(path, states, step=1e-6):
    """−∂L/∂q of every muscle's OpenSim length by central differences (step ``step``), per state."""
    model = osim.Model(path)
    state = model.initSystem()
    muscles = model.getMuscles()
    out = []
    for s in states:
        entry = {muscles.get(k).getName(): {} for k in range(muscles.getSize())}
        for c in free_coordinates(model):
            lengths = []
            for sign in (1, -1):
                q = dict(s["q"], **{c.getName(): s["q"][c.getName()] + sign * step})
                set_state(model, state, q, s["u"])
                lengths.append([muscles.get(k).getGeometryPath().getLength(state) for k in range(muscles.getSize())])
            for k in range(muscles.getSize()):
                entry[muscles.get(k).getName()][c.getName()] = -(lengths[0][k] - lengths[1][k]) / (2 * step)
        out.append(entry)
    return out


def straight_length(geometry, state):
    """The length of the polyline through the path's active points, without wrapping (m)."""
    points = geometry.getPathPointSet()
    where = [points.get(k).getLocationInGround(state) for k in range(points.getSize()) if points.get(k).isActive(state)]
    return sum(float(np.linalg.norm([b[i] - a[i] for i in range(3)])) for a, b in zip(where, where[1:]))


def elbow_grid(states, count):
    """``states`` followed by ``count`` copies of the last with the elbow spread over its range."""
    base = states[-1]
    grid = []
    for elbow in np.linspace(0.02, 1.98, count):
        q = dict(base["q"], elbow_flex=float(elbow))
        grid.append({"q": q, "u": dict(base["u"])})
    return states + grid


def muscle_forces(path, states, rng):
    model = osim.Model(path)
    state = model.initSystem()
    muscles = model.getMuscles()
    out = []
    for s in states:
        set_state(model, state, s["q"], s["u"])
        entry = {}
        for k in range(muscles.getSize()):
            m = muscles.get(k)
            activation = float(rng.uniform(0.05, 1.0))
            m.setActivation(state, activation)
            model.realizeDynamics(state)
            entry[m.getName()] = {"activation": activation, "fiber_force": m.getFiberForce(state),
                                  "active_fiber_force": m.getActiveFiberForce(state),
                                  "passive_fiber_force": m.getPassiveFiberForce(state),
                                  "tendon_force": m.getTendonForce(state), "fiber_length": m.getFiberLength(state),
                                  "fiber_velocity": m.getFiberVelocity(state)}
        out.append(entry)
    return out


def simulation(path, activations, duration=0.5, step=0.05):
    model = osim.Model(path)
    muscles = model.getMuscles()
    controller = osim.PrescribedController()
    for k in range(muscles.getSize()):
        m = osim.DeGrooteFregly2016Muscle.safeDownCast(muscles.get(k))
        m.set_ignore_activation_dynamics(True)
        controller.addActuator(m)
        controller.prescribeControlForActuator(m.getName(), osim.Constant(activations[m.getName()]))
    model.addController(controller)
    state = model.initSystem()
    manager = osim.Manager(model)
    manager.setIntegratorAccuracy(1e-10)
    state.setTime(0.0)
    manager.initialize(state)
    times, angles = [], []
    for k in range(1, int(round(duration / step)) + 1):
        state = manager.integrate(k * step)
        times.append(state.getTime())
        angles.append({c.getName(): c.getValue(state) for c in free_coordinates(model)})
    return {"activations": activations, "times": times, "angles": angles}


def main(request_file, answer_file):
    request = json.load(open(request_file))
    rng = np.random.default_rng(request.get("seed", 0))
    answer = {}
    for name in request["models"]:
        model = BUILDERS[name]()
        model.finalizeConnections()
        path = f"{request['directory']}/{name}.osim"
        model.printToXML(path)
        states = random_states(osim.Model(path), request.get("samples", 5), rng)
        if name in ELBOW_GRID:
            states = elbow_grid(states, ELBOW_GRID[name])
        entry = {"file": path, "states": states, "accelerations": accelerations(path, states),
                 "paths": paths(path, states)}
        if name in ELBOW_GRID:
            entry["length_differences"] = length_differences(path, states)
        if name == "arm":
            entry["muscle_forces"] = muscle_forces(path, states, rng)
            entry["simulation"] = simulation(path, {"delt": 0.4, "biceps": 0.3, "triceps": 0.2})
        answer[name] = entry
    json.dump(answer, open(answer_file, "w"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
