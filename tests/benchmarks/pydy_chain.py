"""PyDy's pipeline on a planar N-link chain: SymPy KanesMethod + generate_ode_function (cython).

Run as a script (`python pydy_chain.py N DIR`); prints JSON timings. The chain is the same as
nmsgen.models.pendulum_chain_spec(N): uniform links of length 0.4 m, mass 1 kg, width 0.04 m,
hanging from a horizontal base of length 0.1 m, with a force at the last tip.
"""
from __future__ import annotations

import json
import os
import sys
import time


def main(links: int, directory: str) -> None:
    start = time.perf_counter()
    import sympy
    from pydy.codegen.ode_function_generators import generate_ode_function
    from sympy.physics import mechanics as me

    q = me.dynamicsymbols(f"q0:{links}")
    u = me.dynamicsymbols(f"u0:{links}")
    lengths = sympy.symbols(f"l0:{links}")
    masses = sympy.symbols(f"m0:{links}")
    widths = sympy.symbols(f"w0:{links}")
    gravity, base_length = sympy.symbols("g b")
    torques = sympy.symbols(f"tau0:{links}")
    fx, fy = sympy.symbols("fx fy")
    world = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(world, 0)
    joint = origin.locatenew("J0", base_length * world.x)
    joint.set_vel(world, 0)
    frame = world
    bodies, loads, kinematics = [], [], []
    for i in range(links):
        child = frame.orientnew(f"F{i}", "Axis", [q[i], frame.z])
        child.set_ang_vel(frame, u[i] * frame.z)
        centre = joint.locatenew(f"C{i}", lengths[i] / 2 * child.x)
        centre.v2pt_theory(joint, world, child)
        inertia = me.inertia(child, 0, 0, masses[i] * (lengths[i] ** 2 + widths[i] ** 2) / 12)
        bodies.append(me.RigidBody(f"B{i}", centre, child, masses[i], (inertia, centre)))
        loads.append((centre, -masses[i] * gravity * world.y))
        loads.append((child, torques[i] * world.z))
        if i:
            loads.append((frame, -torques[i] * world.z))
        tip = joint.locatenew(f"J{i + 1}", lengths[i] * child.x)
        tip.v2pt_theory(joint, world, child)
        kinematics.append(q[i].diff() - u[i])
        frame, joint = child, tip
    loads.append((joint, fx * world.x + fy * world.y))
    built = time.perf_counter()
    kane = me.KanesMethod(world, q_ind=q, u_ind=u, kd_eqs=kinematics)
    kane.kanes_equations(bodies, loads)
    derived = time.perf_counter()
    constants = list(lengths) + list(masses) + list(widths) + [gravity, base_length]
    os.makedirs(directory, exist_ok=True)
    rhs = generate_ode_function(
        kane.forcing_full, q, u, constants, mass_matrix=kane.mass_matrix_full,
        specifieds=list(torques) + [fx, fy], generator="cython", tmp_dir=directory,
    )
    generated = time.perf_counter()
    print(json.dumps({"links": links, "model_setup_s": built - start, "kanes_equations_s": derived - built,
                      "codegen_compile_s": generated - derived, "total_s": generated - start,
                      "rhs": repr(rhs)[:40]}))


if __name__ == "__main__":
    main(int(sys.argv[1]), sys.argv[2])
