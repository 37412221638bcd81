"""Spec builders for the feature matrix (tests/matrix/test_feature_matrix.py); not a test module.

One model per combination of the muscle options: a skeleton (a fixed bench and a lever on a
revolute joint, or on a universal joint for the spatial case) and one muscle ``m`` whose tendon,
activation, geometry, fiber populations and property preset are the combination's. The numbers
every spec uses (lengths, moment arms, via points, activation levels) are module constants, so
the test can compute the expected dynamics from them without reading nmsgen's output.

Also here: the via-point path kinematics typed from the spec's frame conventions
(:mod:`nmsgen.conventions`), and a deterministic greedy all-pairs covering set.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

TENDONS = ("none", "rigid", "compliant")
ACTIVATIONS = ("constant", "input", "first_order", "virtual_muscle")
GEOMETRIES = ("constant", "polynomial", "path", "prescribed")
POPULATIONS = (1, 2)
PRESETS = ("I", "II", "III", "IV", "FV-only")
SKELETONS = ("planar", "spatial")

#: The tendon each preset implies (nmsgen.spec.PROPERTY_SETS); the spec states the
#: tendon only where the combination's differs, so both the implied and the explicit one are used.
IMPLIED_TENDON = {"I": "none", "II": "none", "III": "none", "IV": "compliant", "FV-only": "none"}
#: Component switches each preset stands for: (force-length, force-velocity, passive, viscosity).
PRESET_SWITCHES = {
    "I": ("frozen", False, False, False),
    "II": ("on", False, True, False),
    "III": ("on", True, True, True),
    "IV": ("on", True, True, True),
    "FV-only": ("frozen", True, True, True),
}

F0 = 100.0              # N
L0 = 0.05               # m, optimal fascicle length (except via-point paths without tendon)
INITIAL_FASCICLE = 0.9  # in L0, at the initial posture
TENDON_LENGTH = 0.1     # m, L0T (constant, polynomial and prescribed geometry)
JUNCTION_MASS = 0.01    # kg
PIVOT = np.array([0.1, 0.0, 0.0])   # the joint: the bench's distal end (bench length 0.1 m, at the origin)

#: Per skeleton: coordinate names, initial angles (rad), constant moment arms (m) and polynomial
#: moment-arm coefficients (m, m/rad, m/rad²) per coordinate, via points (segment, [x, y, z] m).
SKELETON_DATA = {
    "planar": {
        "coordinates": ("pivot",),
        "initial": (math.radians(20.0),),
        "moment_arms": (0.01,),
        "polynomials": ((0.01, 0.004, -0.002),),
        "path": (("bench", (0.02, 0.03, 0.0)), ("bench", (0.09, 0.02, 0.0)), ("lever", (0.05, 0.015, 0.0))),
    },
    "spatial": {
        "coordinates": ("flexion", "swing"),
        "initial": (math.radians(20.0), math.radians(10.0)),
        "moment_arms": (0.01, -0.005),
        "polynomials": ((0.01, 0.004, -0.002), (-0.005, 0.002)),
        "path": (("bench", (0.02, 0.03, 0.01)), ("bench", (0.09, 0.02, 0.01)), ("lever", (0.05, 0.015, 0.012))),
    },
}

#: Fiber populations: (name, fraction, feline set, human set, constant activation).
FIBERS = (("slow", 0.6, "feline_slow", "human_slow", 0.5), ("fast", 0.4, "feline_fast", "human_fast", 0.7))
INITIAL_ACTIVATION = 0.4   # input and first-order activations' initial value
RISE_TIME, FALL_TIME = 0.02, 0.08   # s, first-order activation


@dataclass(frozen=True)
class Combination:
    """One point of the feature matrix."""

    tendon: str
    activation: str
    geometry: str
    populations: int
    preset: str
    skeleton: str

    @property
    def id(self) -> str:
        return f"{self.tendon}-{self.activation}-{self.geometry}-{self.populations}fib-{self.preset}-{self.skeleton}"

    @property
    def invalid_by_design(self) -> str | None:
        """The SpecError message (a regular expression) the validator must give, or ``None``."""
        if PRESET_SWITCHES[self.preset][0] == "frozen" and self.tendon == "compliant":
            return r"force_length: a frozen force-length needs a fixed fascicle length \(no compliant tendon\)"
        return None

    @property
    def fibers(self) -> tuple[tuple[str, float, str, float], ...]:
        """(name, PCSA fraction, parameter set, constant activation) of each population; a single
        population is the whole muscle (fraction 1)."""
        human = self.activation == "virtual_muscle"   # only the human sets have VM's rise/fall constants
        return tuple((name, fraction if self.populations > 1 else 1.0, h if human else f, level)
                     for name, fraction, f, h, level in FIBERS[:self.populations])

    @property
    def coordinates(self) -> tuple[str, ...]:
        return SKELETON_DATA[self.skeleton]["coordinates"]

    @property
    def initial_angles(self) -> tuple[float, ...]:
        return SKELETON_DATA[self.skeleton]["initial"]


def all_combinations() -> list[Combination]:
    """The full product, in a fixed order."""
    return [Combination(*values) for values in
            itertools.product(TENDONS, ACTIVATIONS, GEOMETRIES, POPULATIONS, PRESETS, SKELETONS)]


# -- kinematics typed from the conventions (independent of nmsgen's derivation) --------------------

def rotation(axis: str, angle: float) -> np.ndarray:
    """The rotation matrix of a right-handed rotation by ``angle`` (rad) about ``axis``."""
    c, s = math.cos(angle), math.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def lever_orientation(skeleton: str, angles) -> np.ndarray:
    """The lever's frame in the world: about z (planar), or z then the new y (universal joint)."""
    matrix = rotation("z", angles[0])
    if skeleton == "spatial":
        matrix = matrix @ rotation("y", angles[1])
    return matrix


def via_point_path_length(skeleton: str, angles) -> float:
    """The via-point path's length (m) at joint angles ``angles`` (rad): the bench is the world
    frame, the lever's frame starts at the pivot."""
    orientation = lever_orientation(skeleton, angles)
    points = [np.array(p, float) if segment == "bench" else PIVOT + orientation @ np.array(p, float)
              for segment, p in SKELETON_DATA[skeleton]["path"]]
    return float(sum(np.linalg.norm(b - a) for a, b in zip(points, points[1:])))


def fascicle_lengths(combination: Combination) -> tuple[float, float, float]:
    """(L0, Lmax, L0T) in m. A via-point path without tendon is all fascicle: L0 is chosen so
    that it starts at 0.9 L0; with a tendon, L0T leaves about 0.9 L0 for the fascicle."""
    optimal = L0
    tendon = TENDON_LENGTH if combination.tendon != "none" else 0.0
    if combination.geometry == "path":
        path = via_point_path_length(combination.skeleton, combination.initial_angles)
        if combination.tendon == "none":
            optimal = path / INITIAL_FASCICLE
        else:
            tendon = path - INITIAL_FASCICLE * L0
            if combination.tendon == "compliant":
                tendon /= 0.97  # the tendon stretches by a few per cent under load
    return optimal, 1.3 * optimal, tendon


# -- spec text --------------------------------------------------------------------------------------

def skeleton_toml(skeleton: str) -> str:
    common = ('[model]\nname = "matrix"\ngravity = 9.81\n\n'
              '[[segments]]\nname = "bench"\nfixed = true\nlength = 0.1\n\n'
              '[[segments]]\nname = "lever"\nlength = 0.3\nmass = 1.0\n')
    if skeleton == "planar":
        return common + ('width = 0.02\n\n[[joints]]\nname = "pivot"\nparent = "bench"\nchild = "lever"\n'
                         'initial_angle_deg = 20\n')
    return common + ('inertia = [0.00005, 0.0075, 0.0075]\n\n[[joints]]\nname = "hinge"\ntype = "universal"\n'
                     'axes = ["z", "y"]\ncoordinates = ["flexion", "swing"]\nparent = "bench"\nchild = "lever"\n'
                     'initial_angle_deg = [20, 10]\n')


def activation_toml(kind: str, level: float) -> str:
    if kind == "constant":
        return repr(level)
    if kind == "input":
        return f'{{ type = "input", initial = {INITIAL_ACTIVATION} }}'
    if kind == "first_order":
        return (f'{{ type = "first_order", initial = {INITIAL_ACTIVATION}, rise_time = {RISE_TIME}, '
                f'fall_time = {FALL_TIME} }}')
    return '{ type = "virtual_muscle" }'


def geometry_toml(combination: Combination) -> list[str]:
    data = SKELETON_DATA[combination.skeleton]
    names = data["coordinates"]
    if combination.geometry == "constant":
        arms = ", ".join(f"{n} = {r!r}" for n, r in zip(names, data["moment_arms"]))
        return ['origin = "bench"', 'insertion = "lever"', f"moment_arms = {{ {arms} }}",
                f"initial_fascicle_length = {INITIAL_FASCICLE}"]
    if combination.geometry == "polynomial":
        rows = ", ".join(f"{n} = [{', '.join(repr(c) for c in cs)}]" for n, cs in zip(names, data["polynomials"]))
        return ['origin = "bench"', 'insertion = "lever"', f"moment_arm_polynomials = {{ {rows} }}",
                f"initial_fascicle_length = {INITIAL_FASCICLE}"]
    if combination.geometry == "path":
        points = ", ".join(f'{{ segment = "{s}", position = [{", ".join(repr(c) for c in p)}] }}'
                           for s, p in data["path"])
        return [f"path = [{points}]"]
    return ["prescribed = true", f"initial_fascicle_length = {INITIAL_FASCICLE}"]


def spec_toml(combination: Combination, switches: bool = False) -> str:
    """The spec text of ``combination``; with ``switches``, the preset's component switches
    are written out instead of its name."""
    optimal, maximal, tendon = fascicle_lengths(combination)
    lines = ['[[muscles]]', 'name = "m"', f"max_isometric_force = {F0!r}", f"optimal_fascicle_length = {optimal!r}",
             f"max_fascicle_length = {maximal!r}"]
    if switches:
        length, velocity, passive, viscosity = PRESET_SWITCHES[combination.preset]
        lines += [f'force_length = "{length}"', f"force_velocity = {str(velocity).lower()}",
                  f"passive = {str(passive).lower()}", f"passive_viscosity = {str(viscosity).lower()}",
                  f'tendon = "{combination.tendon}"']
    else:
        lines.append(f'properties = "{combination.preset}"')
        if combination.tendon != IMPLIED_TENDON[combination.preset]:
            lines.append(f'tendon = "{combination.tendon}"')
    if combination.tendon != "none":
        lines.append(f"tendon_length = {tendon!r}")
    if combination.tendon == "compliant":
        lines.append(f"junction_mass = {JUNCTION_MASS!r}")
    lines += geometry_toml(combination)
    fibers = combination.fibers
    if len(fibers) == 1:
        _, _, parameter_set, level = fibers[0]
        lines += [f'parameter_set = "{parameter_set}"', f"activation = {activation_toml(combination.activation, level)}"]
    else:
        for name, fraction, parameter_set, level in fibers:
            lines += ["", "[[muscles.fibers]]", f'name = "{name}"', f"fraction = {fraction!r}",
                      f'parameter_set = "{parameter_set}"',
                      f"activation = {activation_toml(combination.activation, level)}"]
    return skeleton_toml(combination.skeleton) + "\n" + "\n".join(lines) + "\n"


# -- a pairwise covering set -----------------------------------------------------------------------

def _pairs(values: tuple) -> set[tuple]:
    return {((i, values[i]), (j, values[j])) for i, j in itertools.combinations(range(len(values)), 2)}


def pairwise(combinations: list[Combination]) -> list[Combination]:
    """A subset of ``combinations`` containing every pair of option values that any of them
    contains: greedy (each step takes the first combination covering most uncovered pairs),
    so deterministic. Valid combinations come first, so that every pair of options a valid
    model can have is met by a model that is actually built; invalid-by-design ones are added
    only for the pairs no valid model has."""
    chosen: list[Combination] = []
    covered: set[tuple] = set()
    for group in ([c for c in combinations if not c.invalid_by_design],
                  [c for c in combinations if c.invalid_by_design]):
        keyed = [(c, _pairs(tuple(vars(c).values()))) for c in group]
        uncovered = set().union(*(pairs for _, pairs in keyed)) - covered if keyed else set()
        covered |= uncovered
        while uncovered:
            best, pairs = max(keyed, key=lambda item: len(item[1] & uncovered))
            chosen.append(best)
            uncovered -= pairs
    return chosen
