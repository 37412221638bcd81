"""`make bench` section 10: big models — the articulated-body algorithm against Pinocchio's.

* Forward-dynamics size (CasADi SX instructions, parameters folded) of planar chains and spatial
  chains: nmsgen's articulated-body program (``forward_dynamics="aba"``) and mass-matrix form
  (``M⁻¹ f`` by LDLᵀ) side by side with Pinocchio's ABA traced to SX by casadi_kin_dyn, run in its
  own venv (``$NMSGEN_PINOCCHIO_PYTHON``, `make .venv-pinocchio/.installed`) through
  tests/benchmarks/pinocchio_aba.py; the chains carry no point force (Pinocchio's would be a
  local-frame force). Spatial chains run to 30 links; their mass-matrix form (the CRBA's M and
  LDLᵀ) only to 6.
* Spec → CasADi functions of planar chains (the ``auto`` form) and of the spatial 6-link chain.
* A 10-coordinate, 18-muscle planar model from spec to compiled C, one forward-dynamics
  evaluation in C (inside a C loop) against MuJoCo's mj_forward on the same skeleton (Python loop).
* The imported published gait model gait10dof18musc (tests/osim/data; 10 coordinates, 18 De Groote
  muscles with conditional and moving path points, custom knees whose translations are splines of
  the angle, a planar pelvis): spec → compiled C, stage by stage (derive, generate, C), its
  forward-dynamics instructions in both forms and one evaluation in C. No MuJoCo column: export-mjcf
  refuses its knees (MJCF has no joint whose translation is a spline of a hinge angle).
* The state Jacobian ∂ẋ/∂x: size (non-zeros, instructions), build and evaluation time, forward
  and reverse mode.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

import nmsgen
from nmsgen.ccode import build_library, compile_c
from nmsgen.models import pendulum_chain_spec

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
PINOCCHIO_VENV = ROOT / ".venv-pinocchio"


def pinocchio_python() -> str | None:
    path = os.environ.get("NMSGEN_PINOCCHIO_PYTHON") or str(PINOCCHIO_VENV / "bin" / "python")
    return path if Path(path).exists() else None


def pinocchio_counts(chains: list[dict]) -> dict | None:
    """Pinocchio's ABA instruction counts (``{(kind, links): count}``), or None without its venv."""
    python = pinocchio_python()
    if python is None:
        return None
    prefix = Path(python).absolute().parent.parent / "lib"
    libraries = sorted(prefix.glob("python3*/site-packages/cmeel.prefix/lib"))
    env = {**os.environ, "LD_LIBRARY_PATH": ":".join(map(str, libraries))}
    run = subprocess.run([python, str(HERE / "pinocchio_aba.py")], input=json.dumps({"chains": chains}),
                         capture_output=True, text=True, env=env, timeout=1800)
    if run.returncode != 0:
        return {"error": run.stderr.strip().splitlines()[-1] if run.stderr.strip() else "failed"}
    return {(r["kind"], r["links"]): r["instructions"] for r in json.loads(run.stdout.splitlines()[-1])["results"]}


def planar_chain(links: int) -> str:
    return pendulum_chain_spec(links).split("\n[[forces]]")[0]


def spatial_chain(links: int) -> str:
    from run import spatial_chain_spec

    return spatial_chain_spec(links)


def instructions(text: str, form: str) -> int:
    model = nmsgen.derive(nmsgen.parse_spec(text, "bench.toml"))
    return nmsgen.compile_model(model, fold_parameters=True, forward_dynamics=form).functions[
        "forward_dynamics"].n_instructions()


def spec_to_casadi(text: str) -> tuple[float, int]:
    start = time.perf_counter()
    compiled = nmsgen.build(nmsgen.parse_spec(text, "bench.toml"))
    return time.perf_counter() - start, compiled.functions["forward_dynamics"].n_instructions()


def tip_only(text: str, links: int) -> str:
    """The chain with only its last link's named point (the others' Jacobians are O(N³) text)."""
    blocks = text.split("\n[[points]]")
    return blocks[0] + "".join("\n[[points]]" + b for b in blocks[1:] if f'name = "tip_{links}"' in b)


def muscle_chain_spec(links: int = 10, muscles: int = 18) -> str:
    """The planar chain with ``muscles`` muscles of constant moment arms, each crossing one or two
    joints (alternately flexors and extensors), activation an input."""
    lines = [pendulum_chain_spec(links).split("\n[[forces]]")[0]]
    for k in range(muscles):
        first = k % (links - 1) + 1
        span = 1 + k % 2
        joints = [f"joint_{j}" for j in range(first, min(first + span, links + 1))]
        sign = 1 if k % 4 < 2 else -1
        arms = ", ".join(f"{j} = {sign * 0.03!r}" for j in joints)
        origin = "base" if first == 1 else f"link_{first - 1}"
        insertion = f"link_{first + len(joints) - 1}"
        lines += ["", "[[muscles]]", f'name = "muscle_{k}"', f'origin = "{origin}"', f'insertion = "{insertion}"',
                  "max_isometric_force = 500.0", "optimal_fascicle_length = 0.1", "max_fascicle_length = 0.13",
                  "initial_fascicle_length = 1.0", 'activation = { type = "input" }', f"moment_arms = {{ {arms} }}"]
    return "\n".join(lines)


def c_loop_time(function: ca.Function, n_x: int, n_r: int, x0, directory: str, name: str, count: int = 20_000):
    """Seconds per call of ``function(x, r)`` (an n_x vector) in a C loop that feeds its result back."""
    x, r = ca.SX.sym("x", n_x), ca.SX.sym("r", n_r)
    inner = ca.Function(f"{name}_step", [x, r], [x + 1e-12 * function(x, r)]).mapaccum(f"{name}_inner", 100)
    state, inputs = ca.MX.sym("x", n_x), ca.MX.sym("r", n_r)
    block = ca.Function(f"{name}_block", [state, inputs], [inner(state, inputs)[:, -1]])
    loops = build_library({name: block.mapaccum(name, count // 100)}, f"nmsgen_bench_{name}", directory)
    zeros = np.zeros(n_r)
    times = []
    for _ in range(3):
        start = time.perf_counter()
        loops[name](x0, zeros)
        times.append(time.perf_counter() - start)
    return sorted(times)[1] / count


def section_big_models(quick: bool, directory: str) -> dict:
    sizes = [5] if quick else [5, 10, 15, 20, 25, 30]
    spatial_sizes = [3] if quick else [3, 4, 5, 6, 10, 15, 20, 25, 30]
    print("\n## 10. Big models: forward-dynamics instructions (folded) vs Pinocchio's ABA traced to SX")
    chains = [{"kind": "planar", "links": n} for n in sizes] + [{"kind": "spatial", "links": n} for n in spatial_sizes]
    peer = pinocchio_counts(chains)
    if peer is None:
        print("(Pinocchio venv missing: make .venv-pinocchio/.installed; peer column skipped)")
    elif "error" in peer:
        print(f"(Pinocchio failed: {peer['error']})")
    print(f"{'kind':>8} {'N':>3} {'nmsgen ABA':>11} {'nmsgen M⁻¹f':>12} {'Pinocchio':>10} {'Pin./ABA':>9}")
    rows = []
    for chain in chains:
        kind, n = chain["kind"], chain["links"]
        text = planar_chain(n) if kind == "planar" else spatial_chain(n)
        aba = instructions(text, "aba")
        mass = instructions(text, "mass_matrix") if n <= (6 if kind == "spatial" else 20) else None
        theirs = peer.get((kind, n)) if peer and "error" not in peer else None
        ratio = f"{theirs / aba:8.2f}x" if theirs else ""
        print(f"{kind:>8} {n:3d} {aba:11d} {mass if mass is not None else '':>12} {theirs or '':>10} {ratio:>9}")
        rows.append({"kind": kind, "links": n, "aba": aba, "mass_matrix": mass, "pinocchio": theirs})
    results: dict = {"instructions": rows}

    print("\nSpec -> CasADi functions (forward_dynamics='auto'):")
    timing = []
    cases = [("planar", 10)] if quick else [("planar", 10), ("planar", 30), ("planar", 50), ("spatial", 6)]
    for kind, n in cases:
        variants = [("a point on every link", pendulum_chain_spec(n)), ("one tip point", tip_only(pendulum_chain_spec(n), n))
                    ] if kind == "planar" else [("one tip point", spatial_chain(n))]
        for label, text in variants:
            seconds, count = spec_to_casadi(text)
            print(f"  {kind} N = {n}, {label}: {seconds:.2f} s, {count} instructions")
            timing.append({"kind": kind, "links": n, "points": label, "seconds": seconds, "instructions": count})
    results["spec_to_casadi"] = timing

    links, muscles = (4, 6) if quick else (10, 18)
    print(f"\n{links}-coordinate, {muscles}-muscle planar model, spec -> compiled C, and one evaluation:")
    start = time.perf_counter()
    compiled = compile_c(nmsgen.build(nmsgen.parse_spec(muscle_chain_spec(links, muscles), "muscles.toml"),
                                      fold_parameters=True), directory)
    build_seconds = time.perf_counter() - start
    n_x, n_r = len(compiled.initial_state), len(compiled.inputs)
    x0 = np.array(compiled.initial_state)
    python_model = nmsgen.build(nmsgen.parse_spec(muscle_chain_spec(links, muscles), "muscles.toml"),
                                fold_parameters=True)
    per_call = c_loop_time(python_model.functions["forward_dynamics"], n_x, n_r, x0, directory, "muscle_dynamics")
    import mujoco

    sys.path.insert(0, str(ROOT / "tests" / "support"))
    from mujoco_models import chain_mjcf

    mj_model = mujoco.MjModel.from_xml_string(chain_mjcf(links, timestep=1e-4))
    data = mujoco.MjData(mj_model)
    calls = 20_000
    start = time.perf_counter()
    for _ in range(calls):
        mujoco.mj_forward(mj_model, data)
    mujoco_time = (time.perf_counter() - start) / calls
    count = python_model.functions["forward_dynamics"].n_instructions()
    print(f"  spec -> C: {build_seconds:.2f} s ({count} instructions); one forward dynamics in C: "
          f"{per_call * 1e9:.0f} ns; MuJoCo mj_forward, skeleton only (Python loop): {mujoco_time * 1e9:.0f} ns; "
          f"ratio {mujoco_time / per_call:.1f}x")
    results["muscle_model"] = {"links": links, "muscles": muscles, "spec_to_c_s": build_seconds,
                               "instructions": count, "c_ns": per_call * 1e9,
                               "mujoco_forward_ns": mujoco_time * 1e9}

    if not quick:
        results["gait10dof18musc"] = section_gait_model(directory)

    print("\nState Jacobian d(xdot)/dx of the same model (SX, CasADi's choice / forward / reverse mode):")
    f = python_model.functions["forward_dynamics"]
    x, r = ca.SX.sym("x", n_x), ca.SX.sym("r", n_r)
    out = f(x, r)
    jac_rows = []
    for mode, options in (("auto", {}), ("forward", {"allow_reverse": False}), ("reverse", {"allow_forward": False})):
        start = time.perf_counter()
        jacobian = ca.jacobian(out, x, options)
        function = ca.Function("state_jacobian", [x, r], [jacobian])
        built = time.perf_counter() - start
        calls = 2000
        start = time.perf_counter()
        for _ in range(calls):
            function(x0, np.zeros(n_r))
        evaluation = (time.perf_counter() - start) / calls
        print(f"  {mode:>8}: {jacobian.nnz()} non-zeros of {n_x}x{n_x}, {function.n_instructions()} instructions, "
              f"built in {built * 1e3:.0f} ms, {evaluation * 1e6:.1f} us per call (CasADi VM)")
        jac_rows.append({"mode": mode, "nnz": jacobian.nnz(), "instructions": function.n_instructions(),
                         "build_s": built, "eval_s": evaluation})
    results["state_jacobian"] = jac_rows
    return results


GAIT_MODEL = ROOT / "tests" / "osim" / "data" / "gait10dof18musc.osim"


def section_gait_model(directory: str) -> dict:
    """The imported gait10dof18musc from spec to compiled C, parameters folded (CPU seconds of each
    stage, this process and the C compiler), and one forward-dynamics evaluation in C."""
    import resource

    from nmsgen.codegen import generate_module
    from nmsgen.compiled import CompiledModel
    from nmsgen.osim import import_osim

    print("\nImported gait10dof18musc (10 coordinates, 18 De Groote muscles), spec -> compiled C:")
    text = import_osim(GAIT_MODEL, warn=False).text
    clock = time.process_time
    start_wall, start = time.perf_counter(), clock()
    spec = nmsgen.parse_spec(text, "gait10dof18musc.toml")
    model = nmsgen.derive(spec)
    derived = clock()
    source = generate_module(model)
    generated = clock()
    compiled = CompiledModel.from_source(source, fold_parameters=True)
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    compile_c(compiled, directory)
    compiler = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - children
    total = clock() - start + compiler
    wall = time.perf_counter() - start_wall
    count = compiled.functions["forward_dynamics"].n_instructions()
    solved = nmsgen.compile_model(model, fold_parameters=True, forward_dynamics="mass_matrix").functions[
        "forward_dynamics"].n_instructions()
    n_x, n_r = len(compiled.initial_state), len(compiled.inputs)
    per_call = c_loop_time(compiled.functions["forward_dynamics"], n_x, n_r, np.array(compiled.initial_state),
                           directory, "gait_dynamics")
    print(f"  CPU: derive {derived - start:.1f} s, generate {generated - derived:.1f} s, C compiler {compiler:.1f} s; "
          f"total {total:.1f} s (wall {wall:.1f} s); forward dynamics {count} instructions "
          f"(form {'aba' if model.articulated is not None else 'mass_matrix'}; M^-1 f: {solved}); "
          f"one evaluation in C: {per_call * 1e9:.0f} ns")
    print("  (MuJoCo: export-mjcf refuses the spline knees, so there is no mj_forward of this skeleton)")
    return {"derive_s": derived - start, "generate_s": generated - derived, "c_compiler_s": compiler,
            "spec_to_c_cpu_s": total, "spec_to_c_wall_s": wall, "instructions": count,
            "instructions_mass_matrix": solved, "c_ns": per_call * 1e9}
