"""Spec texts of a one-joint lever whose De Groote muscle has a conditional point, a wrap cylinder
or a moving point; `lever_spec(name)` is the lever up to its path, which
tests/symbolic/test_conditional_and_wrapped_paths.py and test_moving_path_points.py build on."""

#: The lever and its muscle up to the path: ``{name}`` is the model's name.
_LEVER = """
[model]
name = "{name}"
gravity = 0.0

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
initial_angle_deg = -60.0

[[muscles]]
name = "m"
model = "de_groote_2016"
max_isometric_force = 50.0
optimal_fiber_length = 0.1
tendon_slack_length = 0.2
tendon = "rigid"
activation = 0.3
"""


def lever_spec(name: str) -> str:
    """The lever and its muscle up to its path (the muscle table's ``path`` and ``wrap`` follow)."""
    return _LEVER.format(name=name)


CONDITIONAL = _LEVER.format(name="path_lever") + (
    'path = [ { segment = "bench", position = [0.0, 0.12] }, { segment = "bench", kind = "conditional", '
    'coordinate = "pivot", range = [-1.2, -0.8], position = [0.05, 0.02] }, { segment = "lever", '
    'position = [0.2, 0.03] } ]\n')

WRAPPED = _LEVER.format(name="path_lever") + (
    'path = [ { segment = "bench", position = [0.0, 0.12] }, { segment = "lever", position = [0.2, 0.03] } ]\n'
    'wrap = [ { kind = "cylinder", segment = "bench", radius = 0.02, length = 0.2, location = [0.0, 0.0, 0.0] } ]\n')

MOVING = _LEVER.format(name="moving_lever") + (
    'path = [ { segment = "bench", position = [0.0, 0.12] },\n'
    '  { segment = "lever", kind = "moving", coordinate = "pivot", x = { type = "natural_cubic_spline", '
    'x = [-2.0, -1.0, 0.0, 1.0], y = [0.15, 0.18, 0.2, 0.19] }, y = { type = "linear", slope = 0.01, '
    'intercept = 0.02 }, z = { type = "constant", value = 0.0 } } ]\n')
