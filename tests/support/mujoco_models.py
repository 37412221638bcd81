"""MuJoCo models written independently from the physical description of nmsgen's test chains."""
from __future__ import annotations

TIMESTEP = 1e-5


def chain_mjcf(links: int, length=0.4, mass=1.0, width=0.04, base_length=0.1, gravity=9.81,
               timestep: float = TIMESTEP) -> str:
    """MJCF of nmsgen.models.pendulum_chain_spec(links): hinges about z, gravity along -y, RK4."""
    inertia = mass * (length**2 + width**2) / 12
    body = ""
    for i in reversed(range(1, links + 1)):
        position = f"{base_length} 0 0" if i == 1 else f"{length} 0 0"
        body = (f'<body name="link_{i}" pos="{position}"><joint name="joint_{i}" type="hinge" axis="0 0 1"/>'
                f'<inertial pos="{length / 2} 0 0" mass="{mass}" diaginertia="{inertia} {inertia} {inertia}"/>'
                f"{body}</body>")
    return (f'<mujoco><option timestep="{timestep}" integrator="RK4" gravity="0 {-gravity} 0"/>'
            f"<worldbody>{body}</worldbody></mujoco>")
