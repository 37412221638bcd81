"""The lever with one De Groote muscle that the OpenSim cross-checks of the de_groote_2016 model
share (tests/crosscheck/test_opensim_de_groote*.py): its body, path points, OpenSim muscle
properties and the nmsgen spec of the same model."""
from __future__ import annotations

BODY = {"mass": 1.5, "com_x": 0.15, "inertia_zz": 0.012, "gravity": 9.81}
POINTS = [[0.0, 0.12], [0.2, 0.0]]
PROPERTIES = {"max_isometric_force": 300.0, "optimal_fiber_length": 0.1, "tendon_slack_length": 0.2,
              "pennation_angle_at_optimal": 0.2, "max_contraction_velocity": 8.0,
              "tendon_strain_at_one_norm_force": 0.04, "passive_fiber_strain_at_one_norm_force": 0.55,
              "activation_time_constant": 0.015, "deactivation_time_constant": 0.060}
Q0 = -1.0


def spec_text(tendon: str, damping: float) -> str:
    p = PROPERTIES
    return f"""
[model]
name = "opensim_lever"
gravity = {BODY["gravity"]}

[[segments]]
name = "ground"
fixed = true
length = 0.2

[[segments]]
name = "lever"
length = 0.3
mass = {BODY["mass"]}
com = {BODY["com_x"]}
inertia = {BODY["inertia_zz"]}

[[joints]]
name = "pivot"
parent = "ground"
child = "lever"
location = [0.0, 0.0]
initial_angle = {Q0}

[[muscles]]
name = "m"
model = "de_groote_2016"
max_isometric_force = {p["max_isometric_force"]}
optimal_fiber_length = {p["optimal_fiber_length"]}
tendon_slack_length = {p["tendon_slack_length"]}
pennation_angle_at_optimal = {p["pennation_angle_at_optimal"]}
max_contraction_velocity = {p["max_contraction_velocity"]}
tendon_strain_at_one_norm_force = {p["tendon_strain_at_one_norm_force"]}
passive_fiber_strain_at_one_norm_force = {p["passive_fiber_strain_at_one_norm_force"]}
activation_time_constant = {p["activation_time_constant"]}
deactivation_time_constant = {p["deactivation_time_constant"]}
fiber_damping = {damping}
tendon = "{tendon}"
activation = {{ type = "first_order", initial = 0.3 }}
path = [ {{ segment = "ground", position = {POINTS[0]} }}, {{ segment = "lever", position = {POINTS[1]} }} ]
"""
