"""Bad muscle paths (conditional and moving points, wrap cylinders): each is one SpecError that
names the field and the problem."""
from __future__ import annotations

import pytest

import nmsgen
from nmsgen.errors import SpecError

BASE = """
[model]
name = "path_lever"

[[segments]]
name = "bench"
fixed = true
length = 0.2

[[segments]]
name = "lever"
length = 0.3
mass = 1.0
width = 0.02

[[joints]]
name = "pivot"
parent = "bench"
child = "lever"
location = [0.0, 0.0]

[[muscles]]
name = "m"
model = "de_groote_2016"
max_isometric_force = 50.0
optimal_fiber_length = 0.1
tendon_slack_length = 0.2
tendon = "rigid"
"""
FIRST = '{ segment = "bench", position = [0.0, 0.12] }'
LAST = '{ segment = "lever", position = [0.2, 0.03] }'
LINEAR = '{ type = "linear", slope = 0.01, intercept = 0.02 }'
CYLINDER = 'kind = "cylinder", segment = "bench", radius = 0.02, length = 0.2'

CASES = [
    ("unknown_kind", f'path = [ {FIRST}, {{ segment = "lever", kind = "sliding", position = [0.1, 0.0] }}, {LAST} ]',
     "muscles[0] (m).path[1].kind", "unknown path point kind"),
    ("conditional_origin", f'path = [ {{ segment = "bench", kind = "conditional", coordinate = "pivot", '
                           f'range = [0.0, 1.0], position = [0.0, 0.1] }}, {LAST} ]',
     "muscles[0] (m).path[0].kind", "cannot be conditional"),
    ("conditional_range_reversed", f'path = [ {FIRST}, {{ segment = "bench", kind = "conditional", coordinate = '
                                   f'"pivot", range = [1.0, -1.0], position = [0.05, 0.02] }}, {LAST} ]',
     "muscles[0] (m).path[1].range", "must be less than maximum"),
    ("conditional_without_coordinate", f'path = [ {FIRST}, {{ segment = "bench", kind = "conditional", '
                                       f'range = [-1.0, 1.0], position = [0.05, 0.02] }}, {LAST} ]',
     "muscles[0] (m).path[1].coordinate", "missing required field"),
    ("conditional_unknown_coordinate", f'path = [ {FIRST}, {{ segment = "bench", kind = "conditional", coordinate = '
                                       f'"knee", range = [-1.0, 1.0], position = [0.05, 0.02] }}, {LAST} ]',
     "muscles[0] (m).path[1].coordinate", "no coordinate named 'knee'"),
    ("position_and_x", f'path = [ {FIRST}, {{ segment = "lever", position = [0.2, 0.0], x = 0.1 }} ]',
     "muscles[0] (m).path[1].x", "not both"),
    ("moving_unknown_coordinate", f'path = [ {FIRST}, {{ segment = "lever", kind = "moving", coordinate = "knee", '
                                  f'x = {LINEAR}, y = {LINEAR}, z = {LINEAR} }} ]',
     "muscles[0] (m).path[1].coordinate", "no coordinate named 'knee'"),
    ("moving_without_z", f'path = [ {FIRST}, {{ segment = "lever", kind = "moving", coordinate = "pivot", '
                         f'x = {LINEAR}, y = {LINEAR} }} ]',
     "muscles[0] (m).path[1].z", "missing required field"),
    ("moving_unknown_segment", f'path = [ {FIRST}, {{ segment = "femur", kind = "moving", coordinate = "pivot", '
                               f'x = {LINEAR}, y = {LINEAR}, z = {LINEAR} }} ]',
     "muscles[0] (m).path[1].segment", "no segment named 'femur'"),
    ("wrap_sphere", f'path = [ {FIRST}, {LAST} ]\nwrap = [ {{ kind = "sphere", segment = "bench", radius = 0.02, '
                    'length = 0.2 } ]', "muscles[0] (m).wrap[0].kind", 'the only kind is "cylinder"'),
    ("wrap_negative_radius", f'path = [ {FIRST}, {LAST} ]\nwrap = [ {{ kind = "cylinder", segment = "bench", '
                             'radius = -0.02, length = 0.2 } ]', "muscles[0] (m).wrap[0].radius", "must be positive"),
    ("wrap_quadrant_z", f'path = [ {FIRST}, {LAST} ]\nwrap = [ {{ {CYLINDER}, quadrant = "+z" }} ]',
     "muscles[0] (m).wrap[0].quadrant", "unknown quadrant"),
    ("wrap_between_outside", f'path = [ {FIRST}, {LAST} ]\nwrap = [ {{ {CYLINDER}, between = [0, 5] }} ]',
     "muscles[0] (m).wrap[0].between", "must be point indices"),
    ("wrap_between_reversed", f'path = [ {FIRST}, {LAST} ]\nwrap = [ {{ {CYLINDER}, between = [1, 0] }} ]',
     "muscles[0] (m).wrap[0].between", "must be point indices"),
    ("wraps_overlap", f'path = [ {FIRST}, {{ segment = "lever", position = [0.1, 0.0] }}, {LAST} ]\n'
                      f'wrap = [ {{ {CYLINDER} }}, {{ {CYLINDER}, between = [1, 2] }} ]',
     "muscles[0] (m).wrap[1].between", "overlap"),
    ("wrap_without_path", 'origin = "bench"\ninsertion = "lever"\nmoment_arms = { pivot = 0.03 }\npath_length = 0.3\n'
                          f'wrap = [ {{ {CYLINDER} }} ]', "muscles[0] (m).wrap", "only a muscle with a path"),
    ("wrap_location_two", f'path = [ {FIRST}, {LAST} ]\nwrap = [ {{ {CYLINDER}, location = [0.0, 0.0] }} ]',
     "muscles[0] (m).wrap[0].location", "three numbers"),
]


@pytest.mark.parametrize("name, geometry, field, problem", CASES, ids=[c[0] for c in CASES])
def test_a_bad_path_is_one_error_naming_the_field(name, geometry, field, problem):
    with pytest.raises(SpecError) as caught:
        nmsgen.parse_spec(BASE + geometry + "\n", f"{name}.toml")
    message = str(caught.value)
    assert message.startswith(f"{name}.toml: {field}"), message
    assert problem in message and "\n" not in message
