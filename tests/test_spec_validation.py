"""Bad specs give one clear error naming the file, the field and the problem."""
from __future__ import annotations

import math

import pytest

import nmsgen
from nmsgen.errors import SpecError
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
    (replace('mass = 1.5\n', ''), "segments[1] (upper).mass", "missing required field"),
    (replace('name = "hip"\n', ''), "joints[0].name", "missing required field"),
    (replace('mass = 1.5', 'mass = "heavy"'), "segments[1] (upper).mass", "must be a number"),
    (replace('mass = 1.5', 'mass = -1.5'), "segments[1] (upper).mass", "must be positive"),
    (replace('length = 0.4', 'length = 0'), "segments[1] (upper).length", "must be positive"),
    (replace('inertia = 0.01', 'inertia = -0.01'), "segments[2] (lower).inertia", "must be positive"),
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
    (replace('position = "distal"', 'position = [1, 2, 3]'), "points[0] (foot).position", "list of two numbers"),
    (replace('width = 0.05', 'width = 0.05\norigin = [0, 0]'), "segments[1] (upper).origin", "only the fixed base"),
    (replace('[model]', '[modle]'), "modle", "unknown key"),
    (replace('name = "two_link"', 'name = "two_link"\ngravity = -9.81'), "model.gravity", "must be >= 0"),
    (replace('inertia = 0.01', ''), "segments[2] (lower)", "give 'width'"),
    (replace('name = "knee"', 'name = "knee"\ntype = "prismatic"'), "joints[1] (knee).type", "only 'revolute'"),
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
