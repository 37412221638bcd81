"""Bad specs give one clear error naming the file, the field and the problem."""
from __future__ import annotations

import math
import re

import pytest

import nmsgen
from nmsgen.errors import NmsgenError, SpecError
from nmsgen.models import bundled_names, bundled_spec

GOOD = """
[model]
name = "two_link"

[[segments]]
name = "base"
length = 0.2
fixed = true

[[segments]]
name = "upper"
length = 0.4
mass = 1.5
width = 0.05

[[segments]]
name = "lower"
length = 0.3
mass = 1.0
inertia = 0.01

[[joints]]
name = "hip"
parent = "base"
child = "upper"
initial_angle_deg = 10
range_deg = [-90, 90]

[[joints]]
name = "knee"
parent = "upper"
child = "lower"

[[points]]
name = "foot"
segment = "lower"
position = "distal"

[[forces]]
name = "push"
point = "foot"
"""


def test_good_spec_parses_with_units_converted():
    spec = nmsgen.parse_spec(GOOD, "good.toml")
    assert [j.name for j in spec.joints] == ["hip", "knee"]
    assert spec.joints[0].initial_angle == pytest.approx(math.radians(10))
    assert spec.joints[0].range == pytest.approx((-math.pi / 2, math.pi / 2))
    assert spec.base.name == "base"


@pytest.mark.parametrize("name", bundled_names())
def test_bundled_specs_are_valid(name):
    assert nmsgen.load_spec(bundled_spec(name)).name == name


def replace(old: str, new: str) -> str:
    assert old in GOOD, old
    return GOOD.replace(old, new, 1)


BAD = [
    # (spec text, field named in the error, words of the problem)
    (replace('length = 0.4', 'lenght = 0.4'), "segments[1] (upper).lenght", "did you mean 'length'"),
    (replace('name = "two_link"', 'name = "two_link"\nsource = 3'), "model.source", "must be a string"),
    (replace('mass = 1.5\n', ''), "segments[1] (upper).mass", "missing required field"),
    (replace('name = "hip"\n', ''), "joints[0].name", "missing required field"),
    (replace('mass = 1.5', 'mass = "heavy"'), "segments[1] (upper).mass", "must be a number"),
    (replace('mass = 1.5', 'mass = -1.5'), "segments[1] (upper).mass", "must be positive"),
    (replace('length = 0.4', 'length = 0'), "segments[1] (upper).length", "must be positive"),
    (replace('inertia = 0.01', 'inertia = -0.01'), "segments[2] (lower).inertia", "must be positive"),
    # a full tensor whose products make a principal moment negative (eigenvalues of [[0.004, 0, 0.02],
    # [0, 0.03, 0], [0.02, 0, 0.028]]: -0.00732, 0.03, 0.0393), or break the triangle inequality (0.01, 0.05,
    # 0.07 from products 0.02: [[0.06, 0.02, 0], [0.02, 0.06, 0], [0, 0, 0.01]] has 0.04, 0.08, 0.01)
    (replace('inertia = 0.01', 'inertia = [0.004, 0.03, 0.028, 0.0, 0.0, 0.02]'), "segments[2] (lower).inertia",
     "principal moments (eigenvalues of the tensor) must be positive and satisfy the triangle inequality, "
     "got -0.007324, 0.03, 0.03932"),
    (replace('inertia = 0.01', 'inertia = [0.06, 0.06, 0.01, 0.02, 0.0, 0.0]'), "segments[2] (lower).inertia",
     "got 0.01, 0.04, 0.08: check the products of inertia"),
    (replace('range_deg = [-90, 90]', 'range_deg = [90, -90]'), "joints[0] (hip).range_deg",
     "minimum (90) must be less than maximum (-90)"),
    (replace('initial_angle_deg = 10', 'initial_angle_deg = 120'), "joints[0] (hip).initial_angle",
     "outside the range of motion"),
    (replace('initial_angle_deg = 10', 'initial_angle_deg = 10\ninitial_angle = 0.1'),
     "joints[0] (hip).initial_angle", "not both"),
    (replace('parent = "upper"\nchild = "lower"', 'parent = "base"\nchild = "upper"'), "joints[1] (knee).child",
     "already has a parent joint"),
    (replace('child = "lower"', 'child = "upper"'), "joints[1] (knee).child", "cannot connect a segment to itself"),
    (replace('parent = "base"', 'parent = "lower"'), "joints[0] (hip)", "do not form a tree"),
    (replace('parent = "upper"', 'parent = "nowhere"'), "joints[1] (knee).parent", "no segment named 'nowhere'"),
    (replace('child = "lower"', 'child = "base"'), "joints[1] (knee).child", "fixed base"),
    (replace('inertia = 0.01', 'inertia = 0.01\nfixed = true'), "segments", "exactly one segment must have fixed = true"),
    (replace('fixed = true', 'fixed = false'), "segments[0] (base).mass", "a moving segment needs a mass"),
    (replace('name = "lower"', 'name = "upper"'), "segments[2] (upper).name", "already used by segments[1]"),
    (replace('name = "knee"', 'name = "upper"'), "joints[1] (upper).name", "already used"),
    (replace('name = "knee"', 'name = "2nd knee"'), "joints[1].name", "not a valid name"),
    (replace('point = "foot"', 'point = "hand"'), "forces[0] (push).point", "no named point 'hand'"),
    (replace('width = 0.05', 'width = true'), "segments[1] (upper).width", "must be a number"),
    (replace('position = "distal"', 'position = "middle"'), "points[0] (foot).position", "the only named position"),
    (replace('position = "distal"', 'position = [1, 2, 3, 4]'), "points[0] (foot).position", "list of two numbers"),
    (replace('width = 0.05', 'width = 0.05\norigin = [0, 0]'), "segments[1] (upper).origin", "only the fixed base"),
    (replace('[model]', '[modle]'), "modle", "unknown key"),
    (replace('name = "two_link"', 'name = "two_link"\ngravity = -9.81'), "model.gravity", "must be >= 0"),
    (replace('inertia = 0.01', ''), "segments[2] (lower)", "give 'width'"),
    (replace('name = "knee"', 'name = "knee"\ntype = "prismatic"'), "joints[1] (knee).type", "unknown joint type 'prismatic'"),
    ("[model\nname = 1", "", "not valid TOML"),
]


@pytest.mark.parametrize("text, field, problem", BAD, ids=[b[1] or "toml" for b in BAD])
def test_bad_spec_names_file_field_and_problem(text, field, problem):
    with pytest.raises(SpecError) as caught:
        nmsgen.parse_spec(text, "bad.toml")
    error = caught.value
    assert error.file == "bad.toml"
    assert error.field == field
    assert problem in error.problem
    assert str(error).startswith(f"bad.toml: {field}" if field else "bad.toml: ")


def test_unreadable_file_is_a_spec_error(tmp_path):
    with pytest.raises(SpecError, match="cannot read the file"):
        nmsgen.load_spec(tmp_path / "missing.toml")


def test_spec_text_is_never_evaluated():
    # A "number" that is an expression stays a string and is rejected, not evaluated.
    with pytest.raises(SpecError, match="must be a number"):
        nmsgen.parse_spec(replace('mass = 1.5', 'mass = "__import__(\'os\').getcwd()"'), "bad.toml")


MUSCLE = GOOD + """
[[muscles]]
name = "flexor"
origin = "base"
insertion = "upper"
max_isometric_force = 1000.0
optimal_fascicle_length = 0.1
max_fascicle_length = 0.13
initial_fascicle_length = 0.9
activation = 0.1
moment_arms = { hip = 0.02 }
"""


def test_good_muscle_spec_parses():
    spec = nmsgen.parse_spec(MUSCLE, "muscle.toml")
    (muscle,) = spec.muscles
    assert muscle.geometry == "constant" and muscle.moment_arms == (("hip", 0.02),)
    assert muscle.fibers[0].parameter_set == "feline_slow"


def replace_muscle(old: str, new: str) -> str:
    assert old in MUSCLE, old
    head, tail = MUSCLE.split("[[muscles]]")
    return head + "[[muscles]]" + tail.replace(old, new, 1)


BAD_MUSCLES = [
    (replace_muscle("activation = 0.1", 'activation = 0.1\nparameter_set = "feline_medium"'),
     "muscles[0] (flexor).parameter_set", "unknown parameter set 'feline_medium'"),
    (replace_muscle("moment_arms = { hip = 0.02 }", "moment_arms = { hip = 0.02, knee = 0.01 }"),
     "muscles[0] (flexor).moment_arms.knee", "does not cross joint 'knee'"),
    (replace_muscle("max_isometric_force = 1000.0", "max_isometric_force = -1000.0"),
     "muscles[0] (flexor).max_isometric_force", "must be positive"),
    (replace_muscle("max_fascicle_length = 0.13", "max_fascicle_length = 0.08"),
     "muscles[0] (flexor).max_fascicle_length", "must not be shorter than L0"),
    (replace_muscle("activation = 0.1", "activation = 1.5"), "muscles[0] (flexor).activation", "in [0, 1]"),
    (replace_muscle("activation = 0.1", 'activation = { type = "neural" }'), "muscles[0] (flexor).activation.type",
     "unknown activation type"),
    (replace_muscle("activation = 0.1", 'activation = 0.1\nproperties = "V"'), "muscles[0] (flexor).properties",
     "unknown property set 'V'"),
    (replace_muscle("activation = 0.1", 'activation = 0.1\nproperties = "IV"'), "muscles[0] (flexor).tendon_length",
     "missing required field"),
    (replace_muscle("activation = 0.1", "activation = 0.1\noverrides = { omgea = 1.0 }"),
     "muscles[0] (flexor).overrides.omgea", "unknown muscle parameter"),
    (replace_muscle("moment_arms = { hip = 0.02 }", ""), "muscles[0] (flexor)", "give exactly one geometry"),
    (replace_muscle('insertion = "upper"', 'insertion = "wing"'), "muscles[0] (flexor).insertion", "no segment named"),
    (replace_muscle("initial_fascicle_length = 0.9\n", ""), "muscles[0] (flexor).initial_fascicle_length", "missing"),
]


@pytest.mark.parametrize("text, field, problem", BAD_MUSCLES, ids=[b[1] for b in BAD_MUSCLES])
def test_bad_muscle_spec_names_file_field_and_problem(text, field, problem):
    with pytest.raises(SpecError) as caught:
        nmsgen.parse_spec(text, "bad.toml")
    assert caught.value.field == field
    assert problem in caught.value.problem


# --------------------------------------------------------------------------- via-point muscles (finding 4)

PATH_MUSCLE = GOOD + """
[[muscles]]
name = "flexor"
max_isometric_force = 1000.0
optimal_fascicle_length = 0.1
max_fascicle_length = 0.13
activation = 0.1
path = [ { segment = "base", position = [0.0, 0.3] }, { segment = "upper", position = [0.4, 0.0] } ]
"""


def test_a_path_muscle_must_say_what_part_of_its_path_is_fascicle():
    with pytest.raises(SpecError) as caught:
        nmsgen.parse_spec(PATH_MUSCLE, "path.toml")
    assert caught.value.field == "muscles[0] (flexor).tendon"
    assert 'tendon = "rigid"' in caught.value.problem and "tendon_length" in caught.value.problem


def test_a_tendon_length_without_a_tendon_says_that_a_tendon_is_needed():
    text = PATH_MUSCLE.replace("activation = 0.1\npath", "activation = 0.1\ntendon_length = 0.3\npath")
    with pytest.raises(SpecError) as caught:
        nmsgen.parse_spec(text, "path.toml")
    assert caught.value.field == "muscles[0] (flexor).tendon_length"
    assert 'add tendon = "rigid"' in caught.value.problem


def test_a_whole_path_of_fascicle_is_refused_with_the_tendon_length_that_fixes_it():
    # Base at the origin, hip angle 10°: the insertion is 0.4 m along the upper segment.
    hip = math.radians(10)
    insertion = (0.2 + 0.4 * math.cos(hip), 0.4 * math.sin(hip))
    path = math.hypot(insertion[0] - 0.0, insertion[1] - 0.3)
    text = PATH_MUSCLE.replace("activation = 0.1\npath", 'activation = 0.1\ntendon = "none"\npath')
    with pytest.raises(SpecError) as caught:
        nmsgen.derive(nmsgen.parse_spec(text, "path.toml"))
    assert caught.value.field == "muscles[0] (flexor)"
    assert f"the whole {path:.4g} m via-point path is fascicle" in caught.value.problem
    assert f"tendon_length = {path - 0.1:.4g} m" in caught.value.problem
    # The suggested tendon puts the fascicle at L0.
    fixed = text.replace('tendon = "none"', f'tendon = "rigid"\ntendon_length = {path - 0.1!r}')
    model = nmsgen.build(nmsgen.parse_spec(fixed, "path.toml"))
    assert model.muscle("flexor", model.initial_state)["fascicle_length"] == pytest.approx(0.1, rel=1e-9)


# --------------------------------------------------------------------------- one rule for spec and overrides (finding 5)

@pytest.fixture(scope="module")
def arm():
    return nmsgen.build(nmsgen.load_spec(bundled_spec("chapter_arm")))


@pytest.mark.parametrize("name, value, field", [
    # (mass = 0 in a spec is a massless segment; as an override it breaks the rule: tests/symbolic/test_massless_segments.py)
    ("upper_arm.mass", -1.0, "mass"), ("upper_arm.mass", 1e-12, "mass"), ("upper_arm.length", 0.0, "length"),
    ("upper_arm.length", 1e-300, "length"), ("upper_arm.mass", math.nan, "mass"), ("gravity", 1e308, "gravity"),
    ("upper_arm.width", -0.1, "width"),
])
def test_an_override_breaks_the_same_rule_with_the_same_words_as_the_spec(arm, name, value, field):
    spec_text = open(bundled_spec("chapter_arm"), encoding="utf-8").read()
    start = spec_text.index(f'name = "{name.partition(".")[0]}"') if "." in name else 0
    line = re.compile(rf"^{field} = .*$", re.MULTILINE).search(spec_text, start)
    text = spec_text[:line.start()] + f"{field} = {'nan' if math.isnan(value) else repr(value)}" + spec_text[line.end():]
    with pytest.raises(SpecError) as in_spec:
        nmsgen.parse_spec(text, "arm.toml")
    with pytest.raises(NmsgenError) as in_override:
        arm.parameter_vector({name: value})
    assert str(in_override.value).endswith(f": {in_spec.value.problem}")


@pytest.mark.parametrize("assignment, message", [
    ("upper_arm.mass=-1", "--set upper_arm.mass=-1: mass must be positive, got -1"),
    ("forearm.length=0", "--set forearm.length=0: length must be positive, got 0"),
    ("elbow.angle=nan", "--set elbow.angle=nan: angle must be finite, got nan"),
    ("elbow.speed=inf", "--set elbow.speed=inf: speed must be finite, got inf"),
])
def test_set_is_validated_and_names_the_option(assignment, message, capsys, tmp_path):
    from nmsgen.cli import main

    output = tmp_path / "run.csv"
    assert main(["simulate", str(bundled_spec("chapter_arm")), "--duration", "0.01", "--output-step", "0.01",
                 "--set", assignment, "-o", str(output)]) == 2
    assert capsys.readouterr().err.strip() == f"nmsgen: error: {message}"
    assert not output.exists()


@pytest.mark.parametrize("name, value, problem", [
    ("shoulder_flexor.max_isometric_force", -100.0, "max isometric force F0 must be positive"),
    ("shoulder_flexor.optimal_fascicle_length", 0.0, "optimal fascicle length L0 must be positive"),
    ("shoulder_flexor.path_length", -0.2, "path length must be positive"),
    ("shoulder_flexor.omega", 0.0, "omega must be positive"),
    ("shoulder_flexor.Vmax", 0.0, "must be negative"),
    ("shoulder_flexor.activation", 1.7, "activation must lie in [0, 1], got 1.7"),
    ("shoulder_flexor.max_fascicle_length", 0.01, "must not be shorter than L0"),
])
def test_muscle_overrides_and_vectors_are_validated(name, value, problem):
    model = nmsgen.build(nmsgen.load_spec(bundled_spec("preflex_arm")))
    with pytest.raises(NmsgenError, match=re.escape(problem)):
        model.parameter_vector({name: value})
    vector = model.parameter_vector()
    vector[model.parameters.index(name)] = value
    with pytest.raises(NmsgenError, match=re.escape(problem)):
        nmsgen.simulate(model, 0.01, 0.01, parameters=vector)


FIRST_ORDER = GOOD.split("[[points]]")[0] + """
[[muscles]]
name = "flexor"
origin = "base"
insertion = "upper"
max_isometric_force = 100.0
optimal_fascicle_length = 0.1
max_fascicle_length = 0.13
initial_fascicle_length = 1.0
moment_arms = { hip = 0.02 }
activation = { type = "first_order", initial = 0.5 }
"""


@pytest.mark.parametrize("value", [1.7, -0.1, math.nan])
def test_an_excitation_outside_0_1_is_refused(value):
    model = nmsgen.build(nmsgen.parse_spec(FIRST_ORDER, "first_order.toml"))
    with pytest.raises(NmsgenError, match=r"input flexor.excitation = .*: excitation must"):
        nmsgen.simulate(model, 0.01, 0.01, inputs={"flexor.excitation": value})
    with pytest.raises(NmsgenError, match=r"excitation must"):
        nmsgen.simulate(model, 0.01, 0.01, inputs={"flexor.excitation": [(0.0, 0.5), (0.005, value)]})
    with pytest.raises(NmsgenError, match=r"excitation must"):
        model.input_vector({"flexor.excitation": value})
    assert nmsgen.simulate(model, 0.01, 0.01, inputs={"flexor.excitation": 1.0}).states.shape == (2, 5)


def test_a_negative_firing_rate_is_refused():
    from nmsgen.parameters import input_rule

    assert input_rule("m.firing_rate").problem(-1.0) == "firing rate must be >= 0, got -1"
    assert input_rule("m.firing_rate").problem(0.8) is None


def test_an_excitation_on_the_command_line_is_one_clear_line(tmp_path, capsys):
    from nmsgen.cli import main

    spec = tmp_path / "first_order.toml"
    spec.write_text(FIRST_ORDER, encoding="utf-8")
    assert main(["simulate", str(spec), "--duration", "0.01", "--output-step", "0.01",
                 "--input", "flexor.excitation=1.7", "-o", str(tmp_path / "run.csv")]) == 2
    assert capsys.readouterr().err.strip() == (
        "nmsgen: error: --input flexor.excitation=1.7: excitation must lie in [0, 1], got 1.7")


def test_compiling_refuses_dynamics_that_are_not_finite_at_the_initial_state():
    from nmsgen.codegen import generate_module
    from nmsgen.compiled import CompiledModel

    model = nmsgen.derive(nmsgen.parse_spec(MUSCLE, "muscle.toml"))
    source = generate_module(model)
    names = model.parameter_names
    vector = [p.default for p in model.parameters]
    # Within every rule, but exp((L/Lmax - Lr1)/k1) = exp(1e8) overflows: the passive force is infinite.
    vector[names.index("flexor.k1")] = 1e-6
    vector[names.index("flexor.Lr1")] = -100.0
    with pytest.raises(NmsgenError, match=r"the derivative of hip.speed is (inf|nan) at the initial state"):
        CompiledModel.from_source(source, fold_parameters=vector)
    vector[names.index("upper.mass")] = 0.0  # folded values obey the rules too
    with pytest.raises(NmsgenError, match="upper.mass = 0: mass must be positive"):
        CompiledModel.from_source(source, fold_parameters=vector)


def test_every_parameter_and_input_of_the_bundled_models_has_a_rule_its_default_obeys():
    import ast
    from pathlib import Path

    from nmsgen.parameters import INPUT_RULES, RULES, input_rule, parameter_rule

    known = set(map(id, RULES.values())) | set(map(id, INPUT_RULES.values()))
    for module in sorted((Path(__file__).parents[2] / "generated").glob("*.py")):
        constants = {node.targets[0].id: ast.literal_eval(node.value) for node in ast.parse(module.read_text()).body
                     if isinstance(node, ast.Assign) and node.targets[0].id in ("PARAMETERS", "PARAMETER_DEFAULTS",
                                                                                 "INPUTS")}
        for name, default in zip(constants["PARAMETERS"], constants["PARAMETER_DEFAULTS"]):
            rule = parameter_rule(name)
            assert id(rule) in known, f"{module.name}: {name} has no rule of its own"
            assert rule.problem(default) is None, f"{module.name}: {name} = {default}"
        for name in constants["INPUTS"]:
            assert id(input_rule(name)) in known, f"{module.name}: input {name} has no rule of its own"
