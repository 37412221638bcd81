"""The preflex arm study (Brown & Loeb 2000, section 3; property set IV) simulated in OpenSim.

Standalone: imports only opensim, numpy and the standard library (never casadi or nmsgen --
OpenSim bundles its own CasADi). Run with the Python that has OpenSim 4.6::

    python tests/benchmarks/opensim_arm.py --out results.json [--patterns ABCDE] [--quick]

Prints a one-line summary to stderr and writes timings and hand positions as JSON. OpenSim
writes its log (opensim.log) into the current directory: the script works in a temporary
directory, removed at the end, so nothing lands where it is started.

Model (SI units, planar in x-y, gravity 9.81 m/s^2 along -y), built to match
``nmsgen/models/preflex_arm_tendons.toml``:

* Ground is the fixed base; the shoulder is at the world origin. ``upper_arm`` and ``forearm`` are
  uniform segments, 0.45 m x 0.05 m, 2 kg, centre of mass at mid-length, Izz = m(L^2+w^2)/12
  (Ixx = Iyy = Izz). Each body's x axis runs along its segment from its proximal end.
* Angles as in nmsgen: the base points along -x; the shoulder PinJoint's parent frame is the ground
  origin rotated by 180 deg about z, so the upper arm's absolute angle is 180 deg + q_s; the elbow
  PinJoint sits at x = 0.45 on the upper arm, forearm angle 180 deg + q_s + q_e. Initial posture
  q_s = q_e = 90 deg (upper arm down, forearm horizontal along +x, hand at (0.45, -0.45)), at rest.
* The 1 kg gun is a separate body ("gun", inertia 1e-8) welded to the forearm at x = 0.45 (the hand).
* Six ``Millard2012EquilibriumMuscle`` (compliant tendon, the elastic tendon of set IV), F0 = 3000 N,
  L0 = 0.5/3 m (monoarticulars) or 1.0/3 m (biarticulars), tendon slack length 2 L0, pennation 0,
  Millard's default curves, fiber damping and maximum contraction velocity (10 L0/s).
* Constant moment arms r = 0.19/3 m, equal at every joint a muscle crosses, through a
  ``FunctionBasedPath`` whose length is a degree-1 ``MultivariatePolynomialFunction`` of the
  crossed coordinates: L(q) = L_ref - sum_j r_j (q_j - pi/2) (signed r_j; flexors +r). OpenSim
  differentiates the length function for the moment arms; they are checked with
  ``computeMomentArm`` at the initial posture and printed to stderr (and stored in the JSON).
* L_ref, per pattern, puts each fibre at 0.9 L0 in static equilibrium with its tendon: the fibre
  force at rest F = F0 (a FL(0.9) + FPE(0.9)) (Millard's own curves, zero velocity so no damping
  force), the tendon length from inverting Millard's tendon force-length curve by bisection, and
  L_ref = 0.9 L0 + tendon length. ``model.equilibrateMuscles`` then sets the initial fibre lengths
  (reported: they come out at 0.9 L0 for every muscle under tension).
* Activations are constant: ``ignore_activation_dynamics`` is on (activation = excitation) and a
  ``PrescribedController`` gives each muscle a ``Constant`` excitation. Millard's default
  ``minimum_activation`` floor is 0.01; we set it to 0 (allowed because fibre damping is nonzero,
  Millard's default 0.1), so the zero activations of patterns A and B are really zero. OpenSim 4.6
  does not pass minimum_activation down to the muscle's activation-model subcomponent when
  activation dynamics are ignored, and that subcomponent's floor (0.01) still clamps the
  activation; the script sets it to 0 directly (``/forceset/<muscle>/actMdl``). Millard's damped
  model also sets its active FL curve's minimum to 0 and its FV slopes at vmax to 0 (logged).
* Patterns (a_min = 0.0492, the brief's value; the value that balances gravity exactly with
  Millard's FL(0.9) is also reported): A biarticular flexor a_min, others 0; B shoulder and elbow
  flexors a_min; C biarticulars 0.70 +- a_min/2; D monoarticular pairs 0.70 +- a_min/2;
  E all flexors 0.35 + a_min/4, all extensors 0.35 - a_min/4. ``--a-min`` overrides the value.
  With 0.0492 the muscles exceed gravity's 8.829 N m by 0.115 N m at each joint (Millard's
  FL(0.9) = 0.957); the exact value for Millard's curves is 0.04857.
* Recoil: 2000 N at the hand for the first 10 ms, a ``PrescribedForce`` on the forearm at x = 0.45,
  force in ground, directions (-1, 0) "horizontal", (-cos45, -sin45) "45 deg up", (-cos45, +sin45)
  "45 deg down" (the names nmsgen's study uses). Its time function is piecewise linear: on until
  0.010 s, off from 0.010 s + 1e-9 s; the Manager integrates in 10-ms pieces, so a step ends
  exactly at 0.010 s.
* Each simulation: 100 ms, ``Manager`` with RungeKuttaMerson (OpenSim's default) at accuracy 1e-6,
  hand position recorded every 10 ms.

Timing: wall clock per simulation, from updating the model's per-run settings (controls, path
lengths, recoil) through ``initSystem``, ``equilibrateMuscles`` and the 100-ms integration;
model building is excluded. The 15 pattern x direction runs are executed four times (4 x 15 = 60,
standing in for the study's 60 = 4 property sets x 15; OpenSim models set IV only), and
``total_60_s`` is the sum over those 60 executed runs. The unperturbed runs (for the drift check)
are not timed.

Not modelled, compared with nmsgen's set IV: the lumped muscle (junction) masses, and nmsgen's own
muscle curves (OpenSim uses Millard's curves and its fibre damping).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time

import numpy as np
import opensim as osim

LENGTH, WIDTH, MASS = 0.45, 0.05, 2.0
GUN_MASS = 1.0
GRAVITY = 9.81
F0 = 3000.0
L0_MONO, L0_BI = 0.5 / 3, 1.0 / 3
MOMENT_ARM = 0.19 / 3
INITIAL_FIBER = 0.9          # x L0
A_MIN = 0.0492
COACTIVATION = 0.70
RECOIL_FORCE, RECOIL_DURATION = 2000.0, 0.010
DURATION, OUTPUT_STEP = 0.100, 0.010
ACCURACY = 1e-6
Q0 = math.pi / 2

COORDINATES = ("q_s", "q_e")
COORDINATE_PATHS = {"q_s": "/jointset/shoulder/q_s", "q_e": "/jointset/elbow/q_e"}
# Signed moment arm per coordinate (flexion = counter-clockwise = positive).
MUSCLES = {
    "shoulder_flexor": {"q_s": +MOMENT_ARM},
    "shoulder_extensor": {"q_s": -MOMENT_ARM},
    "elbow_flexor": {"q_e": +MOMENT_ARM},
    "elbow_extensor": {"q_e": -MOMENT_ARM},
    "biarticular_flexor": {"q_s": +MOMENT_ARM, "q_e": +MOMENT_ARM},
    "biarticular_extensor": {"q_s": -MOMENT_ARM, "q_e": -MOMENT_ARM},
}
FLEXORS = ("shoulder_flexor", "elbow_flexor", "biarticular_flexor")
EXTENSORS = ("shoulder_extensor", "elbow_extensor", "biarticular_extensor")
PATTERNS = "ABCDE"
DIRECTIONS = {
    "horizontal": (-1.0, 0.0),
    "45 deg up": (-math.cos(math.pi / 4), -math.sin(math.pi / 4)),
    "45 deg down": (-math.cos(math.pi / 4), math.sin(math.pi / 4)),
}


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def optimal_length(name: str) -> float:
    return L0_BI if name.startswith("biarticular") else L0_MONO


def activations(pattern: str, a_min: float = A_MIN) -> dict[str, float]:
    a = {m: 0.0 for m in MUSCLES}
    if pattern == "A":
        a["biarticular_flexor"] = a_min
    elif pattern == "B":
        a["shoulder_flexor"] = a["elbow_flexor"] = a_min
    elif pattern in "CD":
        pairs = [("biarticular_flexor", "biarticular_extensor")] if pattern == "C" else \
            [("shoulder_flexor", "shoulder_extensor"), ("elbow_flexor", "elbow_extensor")]
        for flexor, extensor in pairs:
            a[flexor], a[extensor] = COACTIVATION + a_min / 2, COACTIVATION - a_min / 2
    elif pattern == "E":
        for m in FLEXORS:
            a[m] = COACTIVATION / 2 + a_min / 4
        for m in EXTENSORS:
            a[m] = COACTIVATION / 2 - a_min / 4
    else:
        raise ValueError(pattern)
    return a


def segment_body(name: str, mass: float = MASS) -> osim.Body:
    izz = mass * (LENGTH ** 2 + WIDTH ** 2) / 12
    return osim.Body(name, mass, osim.Vec3(LENGTH / 2, 0, 0), osim.Inertia(izz, izz, izz))


def length_function(name: str, reference_length: float) -> osim.MultivariatePolynomialFunction:
    """Degree-1 polynomial of the muscle's crossed coordinates (in COORDINATES order):
    L = L_ref - sum_j r_j (q_j - pi/2) = (L_ref + sum_j r_j pi/2) - sum_j r_j q_j."""
    arms = MUSCLES[name]
    crossed = [c for c in COORDINATES if c in arms]
    constant = reference_length + sum(arms[c] * Q0 for c in crossed)
    slopes = [-arms[c] for c in crossed]
    # OpenSim's ordering of the linear terms is the reverse of the inputs' (checked below):
    # for inputs (x0, x1) the coefficients are [1, x1, x0].
    coefficients = [constant] + slopes[::-1]
    vector = osim.Vector(len(coefficients), 0.0)
    for i, c in enumerate(coefficients):
        vector.set(i, c)
    function = osim.MultivariatePolynomialFunction(vector, len(crossed), 1)
    # Check the term ordering on a probe point.
    probe = [0.3 + 0.4 * i for i in range(len(crossed))]
    x = osim.Vector(len(crossed), 0.0)
    for i, v in enumerate(probe):
        x.set(i, v)
    expected = constant + sum(s * v for s, v in zip(slopes, probe))
    if abs(function.calcValue(x) - expected) > 1e-12:
        raise RuntimeError(f"unexpected MultivariatePolynomialFunction term ordering for {name}")
    return function


def recoil_function(component: float) -> osim.PiecewiseLinearFunction:
    function = osim.PiecewiseLinearFunction()
    for t, value in ((0.0, component), (RECOIL_DURATION, component), (RECOIL_DURATION + 1e-9, 0.0), (10.0, 0.0)):
        function.addPoint(t, value)
    return function


class Arm:
    """The OpenSim model, built once; per-run settings are changed in place."""

    def __init__(self) -> None:
        model = osim.Model()
        model.setName("preflex_arm_tendons")
        model.setGravity(osim.Vec3(0, -GRAVITY, 0))
        upper, fore = segment_body("upper_arm"), segment_body("forearm")
        gun = osim.Body("gun", GUN_MASS, osim.Vec3(0), osim.Inertia(1e-8, 1e-8, 1e-8))
        for body in (upper, fore, gun):
            model.addBody(body)
        shoulder = osim.PinJoint("shoulder", model.getGround(), osim.Vec3(0), osim.Vec3(0, 0, math.pi),
                                 upper, osim.Vec3(0), osim.Vec3(0))
        elbow = osim.PinJoint("elbow", upper, osim.Vec3(LENGTH, 0, 0), osim.Vec3(0),
                              fore, osim.Vec3(0), osim.Vec3(0))
        weld = osim.WeldJoint("gun_weld", fore, osim.Vec3(LENGTH, 0, 0), osim.Vec3(0),
                              gun, osim.Vec3(0), osim.Vec3(0))
        for joint, coordinate in ((shoulder, "q_s"), (elbow, "q_e")):
            c = joint.updCoordinate()
            c.setName(coordinate)
            c.setDefaultValue(Q0)
            c.setDefaultSpeedValue(0.0)
            c.setRangeMin(-4 * math.pi)
            c.setRangeMax(4 * math.pi)
            c.setDefaultClamped(False)
            c.setDefaultLocked(False)
            model.addJoint(joint)
        model.addJoint(weld)

        self.muscles, self.paths = {}, {}
        controller = osim.PrescribedController()
        controller.setName("constant_activations")
        for name in MUSCLES:
            l0 = optimal_length(name)
            muscle = osim.Millard2012EquilibriumMuscle(name, F0, l0, 2 * l0, 0.0)
            muscle.set_ignore_activation_dynamics(True)
            muscle.set_ignore_tendon_compliance(False)
            muscle.set_minimum_activation(0.0)
            muscle.set_min_control(0.0)
            path = osim.FunctionBasedPath()
            for coordinate in COORDINATES:
                if coordinate in MUSCLES[name]:
                    path.append_coordinate_paths(COORDINATE_PATHS[coordinate])
            path.setLengthFunction(length_function(name, INITIAL_FIBER * l0 + 2 * l0))
            muscle.set_path(path)
            model.addForce(muscle)
            controller.addActuator(muscle)
            excitation = osim.Constant(0.0)
            excitation.setName(name)
            controller.prescribeControlForActuator(name, excitation)
        model.addController(controller)

        recoil = osim.PrescribedForce("recoil", fore)
        recoil.setForceIsInGlobalFrame(True)
        recoil.setPointIsInGlobalFrame(False)
        recoil.setPointFunctions(osim.Constant(LENGTH), osim.Constant(0.0), osim.Constant(0.0))
        recoil.setForceFunctions(recoil_function(0.0), recoil_function(0.0), osim.Constant(0.0))
        model.addForce(recoil)

        model.finalizeConnections()
        # OpenSim 4.6 workaround: with ignore_activation_dynamics on, Millard does not pass its
        # minimum_activation down to its activation-model subcomponent, whose own floor (0.01) still
        # clamps the activation; set that floor to 0 directly.
        for name in MUSCLES:
            floor = osim.MuscleFirstOrderActivationDynamicModel.safeDownCast(
                model.updComponent(f"/forceset/{name}/actMdl"))
            floor.set_minimum_activation(0.0)
        self.model = model
        state = model.initSystem()
        self.forearm = osim.Body.safeDownCast(model.getBodySet().get("forearm"))
        for name in MUSCLES:
            self.muscles[name] = osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(name))
        self.controller = osim.PrescribedController.safeDownCast(
            model.getControllerSet().get("constant_activations"))
        self.recoil = osim.PrescribedForce.safeDownCast(model.getForceSet().get("recoil"))
        self.state = state

    # -- per-run settings ------------------------------------------------------------------------
    def reference_lengths(self, a: dict[str, float]) -> dict[str, float]:
        """Path length at the initial posture with the fibre at 0.9 L0 in equilibrium with its tendon."""
        lengths = {}
        for name, muscle in self.muscles.items():
            l0, lts = muscle.getOptimalFiberLength(), muscle.getTendonSlackLength()
            force = a[name] * muscle.getActiveForceLengthCurve().calcValue(INITIAL_FIBER) \
                + muscle.getFiberForceLengthCurve().calcValue(INITIAL_FIBER)
            tendon = muscle.getTendonForceLengthCurve()
            low, high = 1.0, 1.2
            if force > 0:
                for _ in range(100):
                    mid = 0.5 * (low + high)
                    low, high = (mid, high) if tendon.calcValue(mid) < force else (low, mid)
            lengths[name] = INITIAL_FIBER * l0 + lts * (0.5 * (low + high) if force > 0 else 1.0)
        return lengths

    def configure(self, pattern: str, direction: tuple[float, float] | None, a_min: float) -> osim.State:
        a = activations(pattern, a_min)
        functions = self.controller.upd_ControlFunctions()
        for i in range(functions.getSize()):
            function = functions.get(i)
            osim.Constant.safeDownCast(function).setValue(a[function.getName()])
        for name, length in self.reference_lengths(a).items():
            path = osim.FunctionBasedPath.safeDownCast(self.muscles[name].updPath())
            path.setLengthFunction(length_function(name, length))
        fx, fy = (0.0, 0.0) if direction is None else (RECOIL_FORCE * direction[0], RECOIL_FORCE * direction[1])
        self.recoil.setForceFunctions(recoil_function(fx), recoil_function(fy), osim.Constant(0.0))
        state = self.model.initSystem()
        self.model.equilibrateMuscles(state)
        return state

    def hand(self, state: osim.State) -> list[float]:
        self.model.realizePosition(state)
        p = self.forearm.findStationLocationInGround(state, osim.Vec3(LENGTH, 0, 0))
        return [p.get(0), p.get(1)]

    def simulate(self, pattern: str, direction: tuple[float, float] | None, a_min: float = A_MIN) -> dict:
        start = time.perf_counter()
        state = self.configure(pattern, direction, a_min)
        hands = [self.hand(state)]
        manager = osim.Manager(self.model)
        manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
        manager.setIntegratorAccuracy(ACCURACY)
        manager.initialize(state)
        steps = int(round(DURATION / OUTPUT_STEP))
        for k in range(1, steps + 1):
            state = manager.integrate(k * OUTPUT_STEP)
            hands.append(self.hand(state))
        elapsed = time.perf_counter() - start
        return {"seconds": elapsed, "hand": hands}

    # -- checks ----------------------------------------------------------------------------------
    def report_initial(self, pattern: str, a_min: float) -> dict:
        state = self.configure(pattern, None, a_min)
        self.model.realizeDynamics(state)
        coordinates = {c: self.model.getCoordinateSet().get(c) for c in COORDINATES}
        arms, fibers, forces = {}, {}, {}
        for name, muscle in self.muscles.items():
            arms[name] = {c: muscle.computeMomentArm(state, coordinates[c]) for c in COORDINATES}
            fibers[name] = muscle.getFiberLength(state) / muscle.getOptimalFiberLength()
            forces[name] = muscle.getTendonForce(state)
        torque = {c: sum(arms[m][c] * forces[m] for m in MUSCLES) for c in COORDINATES}
        return {"moment_arms_m": arms, "normalized_fiber_length": fibers, "tendon_force_N": forces,
                "activation": {m: self.muscles[m].getActivation(state) for m in MUSCLES},
                "muscle_torque_Nm": torque, "hand": self.hand(state)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="JSON file to write")
    parser.add_argument("--patterns", default=PATTERNS, help="subset of ABCDE (default: all)")
    parser.add_argument("--quick", action="store_true", help="only pattern A, horizontal, once")
    parser.add_argument("--a-min", type=float, default=A_MIN,
                        help=f"minimal activation of the patterns (default {A_MIN}, the brief's value)")
    parser.add_argument("--repeats", type=int, default=4, help="times the 15 runs are executed (default 4 = 60 runs)")
    args = parser.parse_args()
    output = os.path.abspath(args.out)
    with tempfile.TemporaryDirectory(prefix="nmsgen-opensim-") as scratch:
        started_in = os.getcwd()
        os.chdir(scratch)  # OpenSim's opensim.log goes here
        try:
            run(args, output)
        finally:
            os.chdir(started_in)


def run(args: argparse.Namespace, output: str) -> None:
    """Build the arm, check its initial state, time the runs and write the JSON to ``output``."""
    patterns = "A" if args.quick else "".join(p for p in args.patterns.upper() if p in PATTERNS)
    directions = {"horizontal": DIRECTIONS["horizontal"]} if args.quick else DIRECTIONS
    repeats = 1 if args.quick else args.repeats

    build_start = time.perf_counter()
    arm = Arm()
    build_s = time.perf_counter() - build_start

    gravity_torque = GRAVITY * (MASS * LENGTH / 2 + GUN_MASS * LENGTH)
    fl09 = arm.muscles["shoulder_flexor"].getActiveForceLengthCurve().calcValue(INITIAL_FIBER)
    a_min_opensim = gravity_torque / (MOMENT_ARM * F0 * fl09)

    checks = {}
    for pattern in patterns:
        checks[pattern] = arm.report_initial(pattern, args.a_min)
    first = checks[patterns[0]]
    log(f"moment arms at the initial posture (pattern {patterns[0]}), m:")
    for name, arms in first["moment_arms_m"].items():
        log(f"  {name:22s} " + "  ".join(f"{c}={v:+.6f}" for c, v in arms.items()))
    for pattern, check in checks.items():
        log(f"pattern {pattern}: fibre/L0 " + " ".join(f"{v:.4f}" for v in check["normalized_fiber_length"].values())
            + "; muscle torque - gravity torque (N m): "
            + " ".join(f"{c}={t - gravity_torque:+.4f}" for c, t in check["muscle_torque_Nm"].items()))

    # Unperturbed drift (not timed).
    drift = {}
    for pattern in patterns:
        run = arm.simulate(pattern, None, args.a_min)
        hands = np.array(run["hand"])
        drift[pattern] = float(np.max(np.linalg.norm(hands - hands[0], axis=1)))

    per_simulation, hand_100, trajectories = [], {}, {}
    for repeat in range(repeats):
        for pattern in patterns:
            for dname, direction in directions.items():
                run = arm.simulate(pattern, direction, args.a_min)
                per_simulation.append(run["seconds"])
                key = f"{pattern}/{dname}"
                if repeat == 0:
                    hand_100[key] = run["hand"][-1]
                    trajectories[key] = run["hand"]
                log(f"  run {len(per_simulation):3d} {key:16s} {run['seconds']*1e3:8.1f} ms, hand at 100 ms "
                    f"({run['hand'][-1][0]:+.4f}, {run['hand'][-1][1]:+.4f}), moved "
                    f"{math.dist(run['hand'][0], run['hand'][-1])*100:.2f} cm")

    runs_per_set = len(patterns) * len(directions)
    mean = float(np.mean(per_simulation))
    result = {
        "opensim_version": osim.GetVersion() if hasattr(osim, "GetVersion") else osim.__version__,
        "integrator": "RungeKuttaMerson (OpenSim Manager default), error-controlled",
        "accuracy": ACCURACY,
        "activation_handling": "Millard ignore_activation_dynamics=True (activation = excitation), "
                               "PrescribedController with a Constant excitation per muscle; "
                               "minimum_activation set to 0 (fiber_damping 0.1, Millard default), also on "
                               "the actMdl subcomponent (OpenSim 4.6 otherwise still clamps at 0.01)",
        "moment_arm_method": "FunctionBasedPath with a degree-1 MultivariatePolynomialFunction of the crossed "
                             "coordinates (moment arms = -dL/dq by OpenSim)",
        "tendon_length_handling": "L_ref per pattern = 0.9 L0 + tendon length from inverting Millard's tendon "
                                  "force-length curve at the static fibre force; then equilibrateMuscles",
        "a_min": args.a_min,
        "a_min_exact_for_millard_curves": a_min_opensim,
        "model_build_s": build_s,
        "runs_executed": len(per_simulation),
        "runs_per_repeat": runs_per_set,
        "repeats": repeats,
        "per_simulation_s": per_simulation,
        "mean_per_simulation_s": mean,
        "median_per_simulation_s": float(np.median(per_simulation)),
        "total_60_s": float(np.sum(per_simulation)) if len(per_simulation) == 60 else None,
        "total_executed_s": float(np.sum(per_simulation)),
        "hand_at_100ms": hand_100,
        "hand_every_10ms": trajectories,
        "unperturbed_drift_m": drift.get("A", next(iter(drift.values()))),
        "unperturbed_drift_by_pattern_m": drift,
        "initial_checks": checks,
        "notes": (
            "OpenSim models property set IV only (compliant tendons), so the 60 runs are the 15 "
            "pattern x direction runs executed 4 times. Per-simulation time includes the per-run model "
            "updates (excitations, path length functions, recoil), initSystem, equilibrateMuscles and the "
            "100-ms integration (10 Manager.integrate calls of 10 ms); model building excluded. "
            "Not modelled: nmsgen's lumped muscle masses; curves are Millard's defaults (FL(0.9) = "
            f"{fl09:.4f}, a_min = {args.a_min} was used; the value balancing gravity exactly with these curves is {a_min_opensim:.5f}). "
            "Recoil as a PrescribedForce with a piecewise-linear time function (off 1 ns after 10 ms)."),
    }
    with open(output, "w") as handle:
        json.dump(result, handle, indent=2)
    total = result["total_60_s"] if result["total_60_s"] is not None else result["total_executed_s"]
    log(f"OpenSim {result['opensim_version']}: {len(per_simulation)} runs, mean {mean*1e3:.1f} ms per simulation, "
        f"total {total:.2f} s ({'60 runs' if result['total_60_s'] is not None else 'executed runs'}), "
        f"unperturbed drift (A) {result['unperturbed_drift_m']:.2e} m; wrote {output}")


if __name__ == "__main__":
    main()
