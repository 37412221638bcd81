"""The ``[[muscles]]`` tables of a spec: validated into immutable
:class:`~nmsgen.spec.records.Muscle` records.

Called by :mod:`nmsgen.spec.validation` with its :class:`~nmsgen.spec.checks.Checker`, so
errors read the same way (file, field, problem). Units: SI (N, m, kg, s); normalised lengths are
marked "in L0".
"""
from __future__ import annotations

from typing import Any, Callable

from ..muscle.parameter_sets import DEFAULT_SET, FIBER_SETS
from ..muscle.registry import DEFAULT_MODEL, registered_models
from ..parameters import RULES, check_relations
from .checks import Checker, shown
from .functions import validate_function
from .records import (
    Activation,
    ConditionalPathPoint,
    FiberPopulation,
    HillParameters,
    MovingPathPoint,
    Muscle,
    PathPoint,
    ViaPoint,
    WrapCylinder,
)

#: Limits (README, "Limits"): a degree-300 polynomial or a 10,000-point path is no muscle.
MAX_POLYNOMIAL_DEGREE = 10
MAX_VIA_POINTS = 100
MAX_FIBER_POPULATIONS = 10

#: The chapter's property sets (Brown & Loeb 2000, section 3.3) as component switches.
PROPERTY_SETS: dict[str, dict[str, Any]] = {
    "I": {"force_length": "frozen", "force_velocity": False, "passive": False, "passive_viscosity": False,
          "tendon": "none"},
    "II": {"force_length": "on", "force_velocity": False, "passive": True, "passive_viscosity": False,
           "tendon": "none"},
    "III": {"force_length": "on", "force_velocity": True, "passive": True, "passive_viscosity": True,
            "tendon": "none"},
    "IV": {"force_length": "on", "force_velocity": True, "passive": True, "passive_viscosity": True,
           "tendon": "compliant"},
    "FV-only": {"force_length": "frozen", "force_velocity": True, "passive": True, "passive_viscosity": True,
                "tendon": "none"},
}

ACTIVATION_KINDS = ("constant", "input", "first_order", "virtual_muscle")

_MUSCLE_KEYS = {
    "origin", "insertion", "max_isometric_force", "optimal_fascicle_length", "max_fascicle_length",
    "properties", "force_length", "force_velocity", "passive", "passive_viscosity", "tendon", "tendon_length",
    "junction_mass", "initial_fascicle_length", "path_length", "moment_arms", "moment_arm_polynomials", "path",
    "prescribed", "activation", "parameter_set", "overrides", "fibers", "source", "model",
}


#: The Hill-type model's name (nmsgen.muscle.de_groote_model) and its own keys.
HILL_MODEL = "de_groote_2016"
_HILL_ONLY_KEYS = {
    "optimal_fiber_length", "tendon_slack_length", "pennation_angle_at_optimal", "pennation_angle_at_optimal_deg",
    "max_contraction_velocity", "tendon_strain_at_one_norm_force", "passive_fiber_strain_at_one_norm_force",
    "fiber_damping", "activation_time_constant", "deactivation_time_constant", "curves", "substituted_from",
}
#: Brown–Scott–Loeb keys a Hill-type muscle does not take (the others, geometry and source, it shares).
_BROWN_SCOTT_LOEB_ONLY_KEYS = {
    "optimal_fascicle_length", "max_fascicle_length", "properties", "force_length", "force_velocity", "passive",
    "passive_viscosity", "tendon_length", "junction_mass", "initial_fascicle_length", "parameter_set", "overrides",
    "fibers",
}
#: OpenSim muscle classes whose curves De Groote's may stand in for (``substituted_from``).
HILL_SUBSTITUTES = ("Millard2012EquilibriumMuscle", "Thelen2003Muscle")


def validate_muscle(v: Checker, item: Any, field: str, claim: Callable[[str, str], None], segments: set[str],
                    crossed: Callable[[str, str], tuple[str, ...]]) -> Muscle:
    """Validate one ``[[muscles]]`` entry with the spec validator ``v``.

    ``crossed(origin, insertion)`` returns the joints on the tree path between two segments.
    """
    field = v.labelled(item, field)
    model = _model(v, item if isinstance(item, dict) else {}, field)
    hill = model == HILL_MODEL
    _refuse_other_models_keys(v, item, field, model)
    if hill:
        entry = v.table(item, field, {"name", "max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                                      "tendon"}, (_MUSCLE_KEYS - _BROWN_SCOTT_LOEB_ONLY_KEYS) | _HILL_ONLY_KEYS)
    else:
        entry = v.table(item, field, {"name", "max_isometric_force", "optimal_fascicle_length", "max_fascicle_length"},
                        _MUSCLE_KEYS)
    name = v.identifier(entry["name"], f"{field}.name")
    claim(name, f"{field}.name")
    if hill:
        force, optimal, maximal, switches, tendon_length, junction_mass, parameters = _hill_parameters(v, entry, field)
    else:
        force, optimal, maximal, switches, tendon_length, junction_mass = _brown_scott_loeb_parameters(v, entry, field)
    tendon = switches["tendon"]
    geometry_keys = [k for k in ("moment_arms", "moment_arm_polynomials", "path", "prescribed") if k in entry]
    if len(geometry_keys) != 1:
        raise v.fail(field, "give exactly one geometry: moment_arms, moment_arm_polynomials, path or prescribed"
                     + (f" (found {', '.join(geometry_keys)})" if geometry_keys else ""))
    geometry = geometry_keys[0]
    origin = insertion = None
    moment_arms: tuple = ()
    polynomials: tuple = ()
    path: tuple = ()
    prescribed = False
    if geometry in ("moment_arms", "moment_arm_polynomials"):
        for key in ("origin", "insertion"):
            if key not in entry:
                raise v.fail(f"{field}.{key}", "missing required field (the segments the muscle attaches to)")
        origin = v.identifier(entry["origin"], f"{field}.origin")
        insertion = v.identifier(entry["insertion"], f"{field}.insertion")
        for key, value in (("origin", origin), ("insertion", insertion)):
            if value not in segments:
                raise v.fail(f"{field}.{key}", f"no segment named '{value}'")
        joints = crossed(origin, insertion)
        value = entry[geometry]
        table = v.table(value, f"{field}.{geometry}", set(), set(value) if isinstance(value, dict) else set())
        for joint in table:
            if joint not in joints:
                raise v.fail(f"{field}.{geometry}.{joint}",
                             f"the muscle does not cross joint '{joint}': between '{origin}' and '{insertion}' "
                             f"it crosses {', '.join(joints) or 'no joint'}")
        if geometry == "moment_arms":
            moment_arms = tuple((j, v.quantity(r, f"{field}.moment_arms.{j}", "moment_arm")) for j, r in table.items())
        else:
            rows = []
            for joint, coefficients in table.items():
                where = f"{field}.moment_arm_polynomials.{joint}"
                if not isinstance(coefficients, list) or not coefficients:
                    raise v.fail(where, "must be a non-empty list of coefficients")
                if len(coefficients) > MAX_POLYNOMIAL_DEGREE + 1:
                    raise v.fail(where, f"a moment-arm polynomial may have degree at most {MAX_POLYNOMIAL_DEGREE} "
                                        f"({MAX_POLYNOMIAL_DEGREE + 1} coefficients), got {len(coefficients)} coefficients")
                rows.append((joint, tuple(v.quantity(c, f"{where}[{k}]", "polynomial")
                                          for k, c in enumerate(coefficients))))
            polynomials = tuple(rows)
    elif geometry == "path":
        path = validate_path(v, entry["path"], f"{field}.path", segments)
        origin, insertion = path[0].segment, path[-1].segment
    else:
        if entry["prescribed"] is not True:
            raise v.fail(f"{field}.prescribed", "must be true (or left out)")
        prescribed = True
    for key in ("origin", "insertion"):
        if key in entry and geometry in ("path", "prescribed"):
            raise v.fail(f"{field}.{key}", f"not used with {geometry} geometry")

    if "initial_fascicle_length" in entry and "path_length" in entry:
        raise v.fail(f"{field}.initial_fascicle_length", "give either initial_fascicle_length or path_length, not both")
    initial_length = path_length = None
    if geometry == "path":
        for key in ("initial_fascicle_length", "path_length"):
            if key in entry:
                raise v.fail(f"{field}.{key}", "a via-point path has its own length; give tendon = \"rigid\" (or "
                                               "\"compliant\") and the tendon_length instead, which sets the fascicle")
        if tendon == "none" and "tendon" not in entry and "properties" not in entry:
            raise v.fail(f"{field}.tendon", "missing: say what part of the via-point path is fascicle: "
                                            "tendon = \"rigid\" (or \"compliant\") with tendon_length (m), or "
                                            "tendon = \"none\" to make the whole path fascicle")
    else:
        if "initial_fascicle_length" in entry:
            initial_length = v.quantity(entry["initial_fascicle_length"], f"{field}.initial_fascicle_length",
                                        "initial_fascicle_length")
        elif "path_length" in entry:
            path_length = v.quantity(entry["path_length"], f"{field}.path_length", "path_length")
        elif hill:
            raise v.fail(f"{field}.path_length", "missing: give path_length (m) at the initial posture")
        else:
            raise v.fail(f"{field}.initial_fascicle_length",
                         "missing: give initial_fascicle_length (in L0) or path_length (m) at the initial posture")
    wraps = validate_wraps(v, entry, field, path, segments)
    if hill:
        activation = _hill_activation(v, entry.get("activation", 0.0), f"{field}.activation", tendon)
        return Muscle(
            name=name, origin=origin, insertion=insertion, max_isometric_force=force, optimal_fascicle_length=optimal,
            max_fascicle_length=maximal, force_length="on", force_velocity=True, passive=True, passive_viscosity=False,
            tendon=tendon, tendon_length=tendon_length, junction_mass=junction_mass, initial_fascicle_length=None,
            path_length=path_length, moment_arms=moment_arms, polynomials=polynomials, path=path, prescribed=prescribed,
            fibers=(FiberPopulation(name="fibers", parameter_set=DEFAULT_SET, fraction=1.0, activation=activation,
                                    overrides=()),),
            source=v.string(entry.get("source", ""), f"{field}.source"), model=model, hill=parameters, wraps=wraps)
    if switches["force_length"] == "frozen" and tendon == "compliant":
        raise v.fail(f"{field}.force_length", "a frozen force-length needs a fixed fascicle length (no compliant tendon)")

    default_set = v.string(entry.get("parameter_set", DEFAULT_SET), f"{field}.parameter_set")
    if default_set not in FIBER_SETS:
        raise v.fail(f"{field}.parameter_set", f"unknown parameter set '{default_set}'; choose from {', '.join(FIBER_SETS)}")
    overrides = _overrides(v, entry.get("overrides", {}), f"{field}.overrides")
    if "fibers" in entry:
        if "activation" in entry:
            raise v.fail(f"{field}.activation", "with [[muscles.fibers]], give each population its own activation")
        fibers = _fibers(v, entry["fibers"], f"{field}.fibers", default_set, overrides)
    else:
        activation = _activation(v, entry.get("activation", 0.0), f"{field}.activation")
        fibers = (FiberPopulation(name="fibers", parameter_set=default_set, fraction=1.0, activation=activation,
                                  overrides=overrides),)
    return Muscle(
        name=name, origin=origin, insertion=insertion, max_isometric_force=force, optimal_fascicle_length=optimal,
        max_fascicle_length=maximal, force_length=switches["force_length"], force_velocity=switches["force_velocity"],
        passive=switches["passive"], passive_viscosity=switches["passive_viscosity"], tendon=tendon,
        tendon_length=tendon_length, junction_mass=junction_mass, initial_fascicle_length=initial_length,
        path_length=path_length, moment_arms=moment_arms, polynomials=polynomials, path=path, prescribed=prescribed,
        fibers=fibers, source=v.string(entry.get("source", ""), f"{field}.source"), model=model,
        wraps=wraps,
    )


def _brown_scott_loeb_parameters(v: Checker, entry: dict, field: str) -> tuple:
    """A Brown–Scott–Loeb muscle's F0, L0, Lmax, component switches, tendon length and junction mass."""
    force = v.quantity(entry["max_isometric_force"], f"{field}.max_isometric_force", "max_isometric_force")
    optimal = v.quantity(entry["optimal_fascicle_length"], f"{field}.optimal_fascicle_length", "optimal_fascicle_length")
    maximal = v.quantity(entry["max_fascicle_length"], f"{field}.max_fascicle_length", "max_fascicle_length")
    relation = check_relations({"m.optimal_fascicle_length": optimal, "m.max_fascicle_length": maximal})
    if relation:
        raise v.fail(f"{field}.max_fascicle_length", relation[1])
    switches = dict(PROPERTY_SETS["III"])
    if "properties" in entry:
        preset = v.string(entry["properties"], f"{field}.properties")
        if preset not in PROPERTY_SETS:
            raise v.fail(f"{field}.properties", f"unknown property set '{preset}'; choose from {', '.join(PROPERTY_SETS)}")
        switches = dict(PROPERTY_SETS[preset])
    if "force_length" in entry:
        switches["force_length"] = v.string(entry["force_length"], f"{field}.force_length")
        if switches["force_length"] not in ("on", "off", "frozen"):
            raise v.fail(f"{field}.force_length", "must be \"on\", \"off\" or \"frozen\"")
    for key in ("force_velocity", "passive", "passive_viscosity"):
        if key in entry:
            if not isinstance(entry[key], bool):
                raise v.fail(f"{field}.{key}", "must be true or false")
            switches[key] = entry[key]
    if "tendon" in entry:
        switches["tendon"] = v.string(entry["tendon"], f"{field}.tendon")
        if switches["tendon"] not in ("none", "rigid", "compliant"):
            raise v.fail(f"{field}.tendon", "must be \"none\", \"rigid\" or \"compliant\"")
    tendon = switches["tendon"]
    tendon_length = 0.0
    if tendon == "none":
        for key in ("tendon_length", "junction_mass"):
            if key in entry:
                raise v.fail(f"{field}.{key}", "a muscle without tendon has no tendon length or junction mass; "
                                               "add tendon = \"rigid\" (or \"compliant\", with junction_mass) "
                                               "to give it one")
    else:
        if "tendon_length" not in entry:
            raise v.fail(f"{field}.tendon_length", f"missing required field (tendon = \"{tendon}\")")
        tendon_length = v.quantity(entry["tendon_length"], f"{field}.tendon_length", "tendon_length")
    junction_mass = 0.0
    if tendon == "compliant":
        if "junction_mass" not in entry:
            raise v.fail(f"{field}.junction_mass", "missing required field (a compliant tendon needs the lumped "
                                                   "fascicle-tendon junction mass for stability)")
        junction_mass = v.quantity(entry["junction_mass"], f"{field}.junction_mass", "junction_mass")
    elif "junction_mass" in entry:
        raise v.fail(f"{field}.junction_mass", "only a compliant tendon has a junction mass")
    return force, optimal, maximal, switches, tendon_length, junction_mass


def _refuse_other_models_keys(v: Checker, item: Any, field: str, model: str) -> None:
    """A key of the other muscle model (Brown–Scott–Loeb vs Hill-type) named as such."""
    if not isinstance(item, dict):
        return
    for key in item:
        if model == HILL_MODEL and key in _BROWN_SCOTT_LOEB_ONLY_KEYS:
            raise v.fail(f"{field}.{key}", f"a Brown–Scott–Loeb key; a {HILL_MODEL} muscle takes optimal_fiber_length, "
                                           "tendon_slack_length, pennation_angle_at_optimal, max_contraction_velocity, "
                                           "tendon, tendon_strain_at_one_norm_force, "
                                           "passive_fiber_strain_at_one_norm_force, fiber_damping, "
                                           "activation_time_constant, deactivation_time_constant, activation")
        if model != HILL_MODEL and key in _HILL_ONLY_KEYS:
            raise v.fail(f"{field}.{key}", f"a key of the Hill-type muscle; give model = \"{HILL_MODEL}\" to use it "
                                           f"(this muscle's model is {model})")


def _hill_parameters(v: Checker, entry: dict, field: str) -> tuple:
    """A De Groote muscle's F0, optimal fiber length, the fiber length where the passive force is F0
    (as Lmax), neutral switches with its tendon, tendon slack length, junction mass 0 and the rest."""
    def number(key: str, default: float) -> float:
        return v.quantity(entry.get(key, default), f"{field}.{key}", key)

    force = number("max_isometric_force", 0.0)
    optimal = number("optimal_fiber_length", 0.0)
    slack = number("tendon_slack_length", 0.0)
    tendon = v.string(entry["tendon"], f"{field}.tendon")
    if tendon not in ("rigid", "compliant"):
        raise v.fail(f"{field}.tendon", "must be \"rigid\" or \"compliant\"")
    pennation = v.in_radians(entry, field, "pennation_angle_at_optimal", item="angle", default=0.0)
    problem = RULES["pennation_angle_at_optimal"].problem(pennation)
    if problem:
        raise v.fail(f"{field}.pennation_angle_at_optimal", problem)
    curves = v.string(entry.get("curves", HILL_MODEL), f"{field}.curves")
    if curves != HILL_MODEL:
        raise v.fail(f"{field}.curves", f"only the De Groote et al. curves are implemented (\"{HILL_MODEL}\")")
    substituted = v.string(entry.get("substituted_from", ""), f"{field}.substituted_from")
    if substituted and substituted not in HILL_SUBSTITUTES:
        raise v.fail(f"{field}.substituted_from", f"must name one of {', '.join(HILL_SUBSTITUTES)}")
    parameters = HillParameters(
        pennation_angle_at_optimal=pennation, max_contraction_velocity=number("max_contraction_velocity", 10.0),
        tendon_strain_at_one_norm_force=number("tendon_strain_at_one_norm_force", 0.049),
        passive_fiber_strain_at_one_norm_force=number("passive_fiber_strain_at_one_norm_force", 0.6),
        fiber_damping=number("fiber_damping", 0.0), activation_time_constant=number("activation_time_constant", 0.015),
        deactivation_time_constant=number("deactivation_time_constant", 0.060), curves=curves,
        substituted_from=substituted)
    switches = {"tendon": tendon}
    maximal = optimal * (1.0 + parameters.passive_fiber_strain_at_one_norm_force)
    return force, optimal, maximal, switches, slack, 0.0, parameters


def _hill_activation(v: Checker, value: Any, field: str, tendon: str) -> Activation:
    """A De Groote muscle's activation: constant, input, or first_order (De Groote's dynamics,
    time constants from the muscle's keys). A compliant tendon needs a > 0 (the explicit tendon
    dynamics divide by it)."""
    if isinstance(value, dict):
        table = v.table(value, field, {"type"}, {"initial"})
        kind = v.string(table["type"], f"{field}.type")
        if kind not in ("input", "first_order"):
            raise v.fail(f"{field}.type", f"a {HILL_MODEL} muscle's activation is input or first_order (De Groote "
                                          "et al.'s dynamics), or a number for a constant one")
        activation = Activation(kind="de_groote_2016" if kind == "first_order" else "input",
                                level=v.quantity(table.get("initial", 0.0), f"{field}.initial", "activation"))
    else:
        activation = Activation(kind="constant", level=v.quantity(value, field, "activation"))
    if tendon == "compliant" and activation.kind == "input":
        raise v.fail(f"{field}.type", "a compliant tendon needs a first_order (or constant) activation: its explicit "
                                      "dynamics divide by the activation, which an input may set to 0")
    if tendon == "compliant" and activation.level <= 0.0:
        raise v.fail(field if activation.kind == "constant" else f"{field}.initial",
                     "a compliant tendon needs an activation > 0 at the start (its explicit dynamics divide by "
                     "the activation, as OpenSim's DeGrooteFregly2016Muscle)")
    return activation


def _model(v: Checker, entry: dict, field: str) -> str:
    """The muscle model's name, one of the registered models."""
    model = v.string(entry.get("model", DEFAULT_MODEL), f"{field}.model")
    if model not in registered_models():
        raise v.fail(f"{field}.model", f"unknown muscle model '{model}'; registered: {', '.join(registered_models())}")
    return model


def _overrides(v: Checker, value: Any, field: str) -> tuple[tuple[str, float], ...]:
    table = v.table(value, field, set(), set(value) if isinstance(value, dict) else set())
    known = set().union(*(s.keys() for s in FIBER_SETS.values()))
    for key in table:
        if key not in known:
            raise v.fail(f"{field}.{key}", f"unknown muscle parameter; known: {', '.join(sorted(known))}")
    return tuple(sorted((key, v.quantity(number, f"{field}.{key}", key)) for key, number in table.items()))


def _activation(v: Checker, value: Any, field: str) -> Activation:
    if not isinstance(value, dict):
        return Activation(kind="constant", level=v.quantity(value, field, "activation"))
    table = v.table(value, field, {"type"}, {"initial", "rise_time", "fall_time"})
    kind = v.string(table["type"], f"{field}.type")
    if kind not in ACTIVATION_KINDS[1:]:
        raise v.fail(f"{field}.type", f"unknown activation type '{kind}'; choose from input, first_order, "
                                      "virtual_muscle (or give a number for a constant activation)")
    if kind == "virtual_muscle" and "initial" in table:
        raise v.fail(f"{field}.initial", "a Virtual Muscle activation starts at rest (f_int = f_eff = 0); "
                                         "it takes no initial value")
    initial = v.quantity(table.get("initial", 0.0), f"{field}.initial", "activation")
    for key in ("rise_time", "fall_time"):
        if key in table and kind != "first_order":
            raise v.fail(f"{field}.{key}", "only a first_order activation has rise and fall times")
    rise = v.quantity(table.get("rise_time", 0.030), f"{field}.rise_time", "rise_time")
    fall = v.quantity(table.get("fall_time", 0.150), f"{field}.fall_time", "fall_time")
    return Activation(kind=kind, level=initial, rise_time=rise, fall_time=fall)


def _fibers(v: Checker, value: Any, field: str, default_set: str,
            overrides: tuple[tuple[str, float], ...]) -> tuple[FiberPopulation, ...]:
    if not isinstance(value, list) or not value:
        raise v.fail(field, "must be a non-empty array of tables ([[muscles.fibers]])")
    v.count(value, field, MAX_FIBER_POPULATIONS, "fiber populations")
    populations, names = [], set()
    for k, item in enumerate(value):
        where = f"{field}[{k}]"
        table = v.table(item, where, {"name", "fraction"}, {"parameter_set", "activation", "overrides"})
        name = v.identifier(table["name"], f"{where}.name")
        if name in names:
            raise v.fail(f"{where}.name", f"fiber population '{name}' is listed twice")
        names.add(name)
        parameter_set = v.string(table.get("parameter_set", default_set), f"{where}.parameter_set")
        if parameter_set not in FIBER_SETS:
            raise v.fail(f"{where}.parameter_set", f"unknown parameter set '{parameter_set}'; choose from {', '.join(FIBER_SETS)}")
        fraction = v.quantity(table["fraction"], f"{where}.fraction", "fraction")
        own = _overrides(v, table.get("overrides", {}), f"{where}.overrides")
        merged = tuple(sorted(dict(overrides, **dict(own)).items()))
        populations.append(FiberPopulation(
            name=name, parameter_set=parameter_set, fraction=fraction,
            activation=_activation(v, table.get("activation", 0.0), f"{where}.activation"), overrides=merged))
    total = sum(p.fraction for p in populations)
    if abs(total - 1.0) > 1e-9:
        raise v.fail(field, f"the PCSA fractions must add up to 1, got {total:g}")
    return tuple(populations)


# -- muscle paths: path points and wrapping cylinders ------------------------------------------

#: A path's wrapping surfaces (``wrap = [...]``), besides its points.
_MUSCLE_KEYS.add("wrap")
MAX_WRAPS = 10
PATH_POINT_KINDS = ("fixed", "conditional", "moving")
#: The side of a wrap cylinder (its own frame) a path must pass, or "all".
QUADRANTS = ("+x", "-x", "+y", "-y", "all")


def validate_path(v: Checker, points: Any, field: str, segments: set[str]) -> tuple[PathPoint, ...]:
    """The points of a ``path = [...]``: fixed (``position = [x, y(, z)]`` or ``x``, ``y``, ``z``),
    ``kind = "conditional"`` (with ``coordinate`` and ``range``) or ``kind = "moving"`` (``x``,
    ``y``, ``z`` functions of ``coordinate``). Coordinates are checked by
    :func:`check_path_coordinates` once the joints are known."""
    if not isinstance(points, list) or len(points) < 2:
        raise v.fail(field, "must list at least two attachment points (origin ... insertion)")
    v.count(points, field, MAX_VIA_POINTS, "via points")
    path = [_path_point(v, point, f"{field}[{k}]", segments) for k, point in enumerate(points)]
    for k in (0, len(path) - 1):
        if isinstance(path[k], ConditionalPathPoint):
            raise v.fail(f"{field}[{k}].kind", "the first and last points (origin and insertion) are always part "
                                               "of the path; they cannot be conditional")
    return tuple(path)


def _path_point(v: Checker, point: Any, where: str, segments: set[str]) -> PathPoint:
    kind = point.get("kind", "fixed") if isinstance(point, dict) else "fixed"
    if kind not in PATH_POINT_KINDS:
        raise v.fail(f"{where}.kind", f"unknown path point kind {shown(kind)}; choose from {', '.join(PATH_POINT_KINDS)}")
    if kind == "moving":
        table = v.table(point, where, {"segment", "x", "y", "z", "coordinate"}, {"kind", "source"})
        segment = _path_segment(v, table, where, segments)
        functions = [validate_function(v, table[axis], f"{where}.{axis}") for axis in ("x", "y", "z")]
        return MovingPathPoint(segment=segment, x=functions[0], y=functions[1], z=functions[2],
                               coordinate=v.identifier(table["coordinate"], f"{where}.coordinate"))
    extra = {"coordinate", "range"} if kind == "conditional" else set()
    table = v.table(point, where, {"segment"} | extra, {"position", "x", "y", "z", "kind", "source"})
    segment = _path_segment(v, table, where, segments)
    if "position" in table:
        for key in ("x", "y", "z"):
            if key in table:
                raise v.fail(f"{where}.{key}", "give either position = [x, y, z] or x, y, z, not both")
        position = v.position(table["position"], f"{where}.position")
        if position.kind not in ("xy", "xyz"):
            raise v.fail(f"{where}.position", "must be [x, y] or [x, y, z] in the segment's frame (m)")
        x, y, z = position.x, position.y, position.z
    else:
        for key in ("x", "y"):
            if key not in table:
                raise v.fail(f"{where}.{key}", "missing required field (give position = [x, y, z], or x, y and z)")
        x, y, z = (v.quantity(table.get(key, 0.0), f"{where}.{key}", "position") for key in ("x", "y", "z"))
    if kind == "fixed":
        return ViaPoint(segment=segment, x=x, y=y, z=z)
    low, high = v.pair(table["range"], f"{where}.range")
    if not low < high:
        raise v.fail(f"{where}.range", f"minimum ({low:g}) must be less than maximum ({high:g})")
    return ConditionalPathPoint(segment=segment, x=x, y=y, z=z,
                                coordinate=v.identifier(table["coordinate"], f"{where}.coordinate"),
                                range=(low, high))


def _path_segment(v: Checker, table: dict, where: str, segments: set[str]) -> str:
    segment = v.identifier(table["segment"], f"{where}.segment")
    if segment not in segments:
        raise v.fail(f"{where}.segment", f"no segment named '{segment}'")
    return segment


def validate_wraps(v: Checker, entry: dict, field: str, path: tuple[PathPoint, ...],
                   segments: set[str]) -> tuple[WrapCylinder, ...]:
    """The muscle's ``wrap = [{kind = "cylinder", ...}, ...]`` (only with a ``path``); two
    cylinders of one path may not wrap the same segment."""
    if "wrap" not in entry:
        return ()
    field = f"{field}.wrap"
    if not path:
        raise v.fail(field, "only a muscle with a path can wrap; give path = [...]")
    items = entry["wrap"]
    if not isinstance(items, list) or not items:
        raise v.fail(field, "must be a non-empty list of wrap tables ({kind = \"cylinder\", ...})")
    v.count(items, field, MAX_WRAPS, "wrapping surfaces")
    wraps = [_wrap_cylinder(v, item, f"{field}[{k}]", len(path), segments) for k, item in enumerate(items)]
    for k, wrap in enumerate(wraps):
        for other in wraps[:k]:
            if wrap.between[0] < other.between[1] and other.between[0] < wrap.between[1]:
                raise v.fail(f"{field}[{k}].between", f"points {list(wrap.between)} overlap those of an earlier "
                                                      f"wrap ({list(other.between)}): two wraps of one path may not "
                                                      "share a segment")
    return tuple(wraps)


def _wrap_cylinder(v: Checker, item: Any, where: str, points: int, segments: set[str]) -> WrapCylinder:
    table = v.table(item, where, {"kind", "segment", "radius", "length"},
                    {"location", "orientation", "quadrant", "between", "source"})
    if table["kind"] != "cylinder":
        raise v.fail(f"{where}.kind", f"unknown wrap kind {shown(table['kind'])}; the only kind is \"cylinder\"")
    segment = _path_segment(v, table, where, segments)
    radius = v.positive(table["radius"], f"{where}.radius", "a cylinder's radius")
    length = v.positive(table["length"], f"{where}.length", "a cylinder's length")
    for key, value in (("radius", radius), ("length", length)):
        v.quantity(value, f"{where}.{key}", "position")
    location = _triple(v, table.get("location", [0.0, 0.0, 0.0]), f"{where}.location", "position")
    orientation = _triple(v, table.get("orientation", [0.0, 0.0, 0.0]), f"{where}.orientation", "angle")
    quadrant = v.string(table.get("quadrant", "all"), f"{where}.quadrant")
    if quadrant not in QUADRANTS:
        raise v.fail(f"{where}.quadrant", f"unknown quadrant {shown(quadrant)}; choose from "
                                          + ", ".join(f'"{q}"' for q in QUADRANTS))
    between = table.get("between", [0, points - 1])
    if (not isinstance(between, list) or len(between) != 2
            or not all(isinstance(i, int) and not isinstance(i, bool) for i in between)):
        raise v.fail(f"{where}.between", f"must be two point indices [i, j] (0-based), got {shown(between)}")
    first, last = between
    if not 0 <= first < last < points:
        raise v.fail(f"{where}.between", f"must be point indices 0 <= i < j <= {points - 1} of the path's {points} "
                                         f"points, got {shown(between)}")
    return WrapCylinder(segment=segment, radius=radius, length=length, location=location, orientation=orientation,
                        quadrant=quadrant, between=(first, last), source=v.string(table.get("source", ""),
                                                                                     f"{where}.source"))


def _triple(v: Checker, value: Any, field: str, kind: str) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise v.fail(field, f"must be a list of three numbers [x, y, z], got {shown(value)}")
    x, y, z = (v.quantity(c, f"{field}[{k}]", kind) for k, c in enumerate(value))
    return x, y, z


def check_path_coordinates(v: Checker, entries: list[tuple[str, Any]], muscles: tuple[Muscle, ...],
                           coordinates: set[str]) -> None:
    """Every conditional or moving path point names a coordinate of the model (``entries``: the
    muscles' fields and tables, as validated into ``muscles``)."""
    for (field, item), muscle in zip(entries, muscles):
        for k, point in enumerate(muscle.path):
            name = getattr(point, "coordinate", None)
            if name is not None and name not in coordinates:
                raise v.fail(f"{v.labelled(item, field)}.path[{k}].coordinate",
                             f"no coordinate named '{name}'; the model's coordinates are "
                             f"{', '.join(sorted(coordinates)) or 'none'}")
