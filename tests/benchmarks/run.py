"""`make bench`: nmsgen side by side with its peers, in one run, reported as ratios.

1. Spec → CasADi functions against PyDy's pipeline (SymPy KanesMethod + generate_ode_function,
   cython backend), planar N-link chains (each PyDy run in a subprocess with a time limit).
2. Forward-dynamics size (CasADi instructions), parameters folded and kept as inputs.
3. Evaluation time per call of the C-compiled dynamics and state Jacobian (inside a C loop),
   against MuJoCo's mj_forward.
4. A 1-s simulation of the 3-link chain, RK4 at dt = 1e-4 in both engines, against MuJoCo.
5. 1,000 batched 1-s simulations of the 3-link chain on both cores, against MuJoCo's rollout.
6. The stiff compliant-tendon muscle (example B1): CVODES (BDF) steps and time against RK4.
7. The preflex study: cold (with derivation and compilation) and warm, and the same arm with
   OpenSim's Millard2012EquilibriumMuscle in a subprocess (``$NMSGEN_OPENSIM_PYTHON``: OpenSim
   4.6 bundles CasADi 3.7 and cannot share a process with casadi 3.8).
8. Spatial models: derivation and compile time of a 6-segment chain and a 3-segment, 10-muscle leg.
9. Optimal control: the chapter's torque-driven arm with its gun, minimum effort rest to rest in
   0.6 s, Hermite–Simpson on 50 intervals, IPOPT tolerance 1e-8: ``nmsgen.optimal`` against
   OpenSim Moco's CasADi solver (``tests/benchmarks/moco_arm.py`` in the OpenSim venv) and a
   hand-written CasADi Opti formulation of the same equations (``tests/benchmarks/opti_arm.py``).
10. Big models (tests/benchmarks/big_models.py): the articulated-body algorithm's size against
   Pinocchio's ABA traced to CasADi (its own venv), spec → CasADi at N = 30 and 50, an
   18-muscle model to C against MuJoCo, and the state Jacobian.
11. Sweeps: 10⁵ preflex-arm recoils as Dask tasks on a 2-worker LocalCluster against one process,
    chunk size swept: throughput and parallel efficiency, in wall-clock and in CPU time.

Timings are wall-clock medians of repeated runs on this machine; nothing here asserts a time.
Results are printed and written to out/bench/results.json (``--quick``: results-quick.json).

``--quick`` (`make bench-quick`, run by CI so the benchmark cannot rot) runs every section at its
smallest size (:data:`QUICK`) and prints the same side-by-side ratios, from fewer and smaller runs.

Usage: python tests/benchmarks/run.py [--quick] [--links 2,4,6,8,10,12] [--pydy-timeout 600] [--skip-pydy]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import casadi as ca
import numpy as np
from big_models import section_big_models

import nmsgen
from nmsgen.ccode import build_library, compile_c
from nmsgen.codegen import generate_module
from nmsgen.compiled import CompiledModel
from nmsgen.models import pendulum_chain_spec
from nmsgen.simulate import _grid, output_times, simulate_batch, simulation_function

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent


@dataclass(frozen=True)
class Sizes:
    """Problem sizes of the sections."""

    links: tuple[int, ...]               # planar chains of sections 1 and 2
    batch_runs: int                      # section 5: simulations in the batch
    repeats: int                         # section 7: timing repeats of the warm runs (median)
    opensim_repeats: int                 # section 7: executions of OpenSim's 15 set-IV runs
    spatial_links: int                   # section 8: spatial chain
    leg_muscles: int                     # section 8: muscles of the spatial leg
    ocp_intervals: int = 50              # section 9: mesh intervals
    ocp_repeats: int = 5                 # section 9: timing repeats (median; Moco: at most 3)
    sweep_runs: int = 100_000            # section 11: preflex-arm recoils of the sweep
    sweep_chunks: tuple[int, ...] = (500, 2000, 10_000)   # section 11: chunk sizes (runs per Dask task)


FULL = Sizes(links=(2, 4, 6, 8, 10, 12), batch_runs=1000, repeats=5, opensim_repeats=4, spatial_links=6,
             leg_muscles=10)
QUICK = Sizes(links=(2,), batch_runs=20, repeats=1, opensim_repeats=1, spatial_links=2, leg_muscles=2,
              ocp_intervals=10, ocp_repeats=1, sweep_runs=400, sweep_chunks=(50, 200))


def median_time(function, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def nmsgen_pipeline(links: int, c_directory: str) -> dict:
    start = time.perf_counter()
    model = nmsgen.derive(nmsgen.parse_spec(pendulum_chain_spec(links), f"chain_{links}.toml"))
    derived = time.perf_counter()
    source = generate_module(model)
    generated = time.perf_counter()
    compiled = CompiledModel.from_source(source)
    built = time.perf_counter()
    compile_c(compiled, c_directory)
    c_built = time.perf_counter()
    return {"derive_s": derived - start, "generate_s": generated - derived, "casadi_s": built - generated,
            "total_s": built - start, "total_with_c_s": c_built - start}


def pydy_pipeline(links: int, timeout: float) -> dict | None:
    with tempfile.TemporaryDirectory() as directory:
        try:
            run = subprocess.run([sys.executable, str(HERE / "pydy_chain.py"), str(links), directory],
                                 capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            return {"timeout_s": timeout}
    if run.returncode != 0:
        return {"error": run.stderr.strip().splitlines()[-1] if run.stderr.strip() else "failed"}
    return json.loads(run.stdout.strip().splitlines()[-1])


def section_codegen(links_list, timeout, skip_pydy) -> list[dict]:
    print("\n## 1. Spec -> CasADi functions vs PyDy (KanesMethod + generate_ode_function, cython)")
    print(f"{'N':>3} {'nmsgen (s)':>11} {'nmsgen+C (s)':>13} {'PyDy kane (s)':>14} {'PyDy total (s)':>15} {'ratio':>7}")
    rows = []
    with tempfile.TemporaryDirectory() as c_directory:
        for links in links_list:
            ours = nmsgen_pipeline(links, c_directory)
            theirs = None if skip_pydy else pydy_pipeline(links, timeout)
            row = {"links": links, "nmsgen": ours, "pydy": theirs}
            if theirs and "total_s" in theirs:
                ratio = theirs["total_s"] / ours["total_s"]
                row["ratio_pydy_over_nmsgen"] = ratio
                pydy_text = f"{theirs['kanes_equations_s']:14.2f} {theirs['total_s']:15.2f} {ratio:6.1f}x"
            elif theirs and "timeout_s" in theirs:
                pydy_text = f"{'':>14} {'> ' + format(theirs['timeout_s'], '.0f'):>15} {'> ' + format(theirs['timeout_s'] / ours['total_s'], '.0f') + 'x':>7}"
            else:
                pydy_text = f"{'skipped' if theirs is None else theirs.get('error', '?')[:30]:>30}"
            print(f"{links:3d} {ours['total_s']:11.2f} {ours['total_with_c_s']:13.2f} {pydy_text}")
            rows.append(row)
    return rows


def section_instructions(links_list) -> list[dict]:
    print("\n## 2. Forward-dynamics size (Function.n_instructions)")
    print(f"{'N':>3} {'folded':>8} {'parametric':>11}")
    rows = []
    for links in links_list:
        model = nmsgen.derive(nmsgen.parse_spec(pendulum_chain_spec(links)))
        folded = nmsgen.compile_model(model, fold_parameters=True).functions["forward_dynamics"].n_instructions()
        parametric = nmsgen.compile_model(model).functions["forward_dynamics"].n_instructions()
        print(f"{links:3d} {folded:8d} {parametric:11d}")
        rows.append({"links": links, "folded": folded, "parametric": parametric})
    return rows


def chain_mjcf(links: int, timestep: float) -> str:
    sys.path.insert(0, str(ROOT / "tests" / "support"))
    from mujoco_models import chain_mjcf as build

    return build(links, timestep=timestep)


def section_evaluation(directory: str) -> dict:
    import mujoco

    print("\n## 3. One evaluation of the 3-link chain's dynamics (C, timed inside a C loop of 100,000 calls)")
    model = nmsgen.build(nmsgen.parse_spec(pendulum_chain_spec(3)), fold_parameters=True)
    dynamics = model.functions["forward_dynamics"]
    x = ca.SX.sym("x", 6)
    r = ca.SX.sym("r", 5)
    jacobian = ca.jacobian(dynamics(x, r), x)
    # Each iteration feeds its result back (x <- x + 1e-12 * result) so no call can be skipped.
    # Nested loops (1,000 x 100): CasADi's mapaccum over 100,000 items is slower per item.
    count = 100_000

    def loop(name: str, result) -> ca.Function:
        inner = ca.Function(f"{name}_step", [x, r], [x + 1e-12 * result]).mapaccum(f"{name}_inner", 100)
        state, inputs = ca.MX.sym("x", 6), ca.MX.sym("r", 5)
        block = ca.Function(f"{name}_block", [state, inputs], [inner(state, inputs)[:, -1]])
        return block.mapaccum(name, count // 100)

    loops = build_library({"dynamics_loop": loop("dynamics_loop", dynamics(x, r)),
                           "jacobian_loop": loop("jacobian_loop", ca.mtimes(jacobian, ca.DM.ones(6)))},
                          "nmsgen_bench_eval", directory)
    x0 = np.array(model.initial_state)
    zeros = np.zeros(5)
    dynamics_time = median_time(lambda: loops["dynamics_loop"](x0, zeros)) / count
    jacobian_time = median_time(lambda: loops["jacobian_loop"](x0, zeros)) / count
    mj_model = mujoco.MjModel.from_xml_string(chain_mjcf(3, 1e-4))
    data = mujoco.MjData(mj_model)
    data.qpos[:] = model.initial_state[:3]

    def mujoco_forward(calls=20_000):
        for _ in range(calls):
            mujoco.mj_forward(mj_model, data)

    mujoco_time = median_time(mujoco_forward) / 20_000
    print(f"nmsgen forward dynamics: {dynamics_time * 1e9:8.0f} ns   state Jacobian (AD): {jacobian_time * 1e9:8.0f} ns")
    print(f"MuJoCo mj_forward (Python loop, includes ~call overhead): {mujoco_time * 1e9:8.0f} ns"
          f"   ratio {mujoco_time / dynamics_time:.1f}x")
    return {"nmsgen_dynamics_ns": dynamics_time * 1e9, "nmsgen_state_jacobian_ns": jacobian_time * 1e9,
            "mujoco_forward_ns": mujoco_time * 1e9}


def mujoco_rollout(links: int, q0: np.ndarray, steps: int, timestep: float, runs: int = 1, threads: int = 1):
    import mujoco
    from mujoco import rollout

    mj_model = mujoco.MjModel.from_xml_string(chain_mjcf(links, timestep))
    data = [mujoco.MjData(mj_model) for _ in range(threads)]
    size = mujoco.mj_stateSize(mj_model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    initial = np.zeros((runs, size))
    for k in range(runs):
        data[0].qpos[:] = q0[k]
        data[0].qvel[:] = 0.0
        state = np.zeros(size)
        mujoco.mj_getState(mj_model, data[0], state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        initial[k] = state
    return mj_model, data, initial, (lambda: rollout.rollout(mj_model, data if threads > 1 else data[0], initial,
                                                             nstep=steps))


def section_single_simulation(directory: str) -> dict:
    print("\n## 4. A 1-s simulation of the 3-link chain, RK4, dt = 1e-4 (10,000 steps)")
    model = nmsgen.build(nmsgen.parse_spec(pendulum_chain_spec(3)), fold_parameters=True)
    grid = _grid(output_times(1.0, 0.01), set())
    function = simulation_function(model, grid, set(), "rk4", step=1e-4)
    compiled = build_library({"simulation": function}, "nmsgen_bench_sim", directory)["simulation"]
    x0 = np.array(model.initial_state)
    inputs = np.zeros((5, len(grid) - 1))
    ours_c = median_time(lambda: compiled(x0, inputs))
    ours_vm = median_time(lambda: function(x0, inputs), repeats=3)
    final = np.array(compiled(x0, inputs))[:, -1]
    _, _, _, run = mujoco_rollout(3, x0[None, :3], 10_000, 1e-4)
    theirs = median_time(run)
    states, _ = run()
    mujoco_final = states[0, -1, 1:4]
    reference = nmsgen.simulate(model, 1.0, 0.01, rtol=1e-13, atol=1e-13).states[-1]
    print(f"nmsgen, simulation loop in C:         {ours_c * 1e3:8.2f} ms")
    print(f"nmsgen, CasADi virtual machine:       {ours_vm * 1e3:8.2f} ms")
    print(f"MuJoCo rollout (C loop):              {theirs * 1e3:8.2f} ms")
    print(f"ratio MuJoCo / nmsgen (C):            {theirs / ours_c:8.1f}x")
    print(f"final angles, nmsgen vs MuJoCo:       {np.abs(final[:3] - mujoco_final).max():.1e} rad; "
          f"both vs CVODES at 1e-13: {np.abs(final[:3] - reference[:3]).max():.1e} / "
          f"{np.abs(mujoco_final - reference[:3]).max():.1e} rad")
    return {"nmsgen_c_ms": ours_c * 1e3, "nmsgen_vm_ms": ours_vm * 1e3, "mujoco_rollout_ms": theirs * 1e3,
            "ratio": theirs / ours_c, "difference_rad": float(np.abs(final[:3] - mujoco_final).max())}


def section_batch(runs: int) -> dict:
    print(f"\n## 5. {runs:,} batched 1-s simulations of the 3-link chain (random initial angles), both cores")
    model = nmsgen.build(nmsgen.parse_spec(pendulum_chain_spec(3)), fold_parameters=True)
    rng = np.random.default_rng(1)
    starts = np.tile(model.initial_state, (runs, 1))
    starts[:, :3] += rng.uniform(-0.3, 0.3, (runs, 3))
    sample = list(range(0, runs, max(1, runs // 10)))
    reference = simulate_batch(model, 1.0, 0.01, starts[sample], rtol=1e-13, atol=1e-13).states[:, -1]
    results = {}
    print(f"{'method':<28} {'wall (s)':>9} {'max error at 1 s (rad)':>23}")
    settings = [("rk4 dt=1e-3, C", dict(method="rk4", step=1e-3, c_code=True)),
                ("rk4 dt=1e-4, C", dict(method="rk4", step=1e-4, c_code=True)),
                ("cvodes rtol=atol=1e-8", dict(method="cvodes", rtol=1e-8, atol=1e-8))]
    for name, options in settings:
        simulate_batch(model, 1.0, 0.01, starts[:4], **options)  # warm: compile and cache the C code
        start = time.perf_counter()
        batch = simulate_batch(model, 1.0, 0.01, starts, threads=2, **options)
        wall = time.perf_counter() - start
        error = float(np.abs(batch.states[sample, -1, :3] - reference[:, :3]).max())
        print(f"{name:<28} {wall:9.3f} {error:23.1e}")
        results[name] = {"wall_s": wall, "max_error_rad": error}
    _, _, _, run = mujoco_rollout(3, starts[:, :3], 10_000, 1e-4, runs=runs, threads=2)
    wall = median_time(run, repeats=1)
    print(f"{'MuJoCo rollout dt=1e-4, 2 threads':<28} {wall:9.3f}")
    results["mujoco rollout dt=1e-4"] = {"wall_s": wall}
    results["ratio_mujoco_over_rk4_1e-4"] = wall / results["rk4 dt=1e-4, C"]["wall_s"]
    print(f"ratio MuJoCo / nmsgen, both dt=1e-4: {results['ratio_mujoco_over_rk4_1e-4']:.1f}x")
    return results


def section_stiff_muscle() -> dict:
    """The compliant tendon with its junction mass is stiff: CVODES (BDF) against fixed-step RK4."""
    print("\n## 6. Stiff musculotendon: example B1 on the ergometer (0.5 s, compliant tendon + junction mass)")
    from nmsgen.models import bundled_spec
    from nmsgen.studies.muscle import ACTIVATION_ON, STRETCH_RATE

    model = nmsgen.build(bundled_spec("ergometer"), fold_parameters=True)
    x0 = model.tendon_equilibrium(model.initial_state)
    x = ca.SX.sym("x", model.n_states)
    r = ca.SX.sym("r", len(model.inputs))
    jacobian = ca.Function("J", [x, r], [ca.jacobian(model.functions["forward_dynamics"](x, r), x)])
    speed = STRETCH_RATE * 0.038
    active = model.input_vector({"compliant.path_velocity": speed, "rigid.path_velocity": speed,
                                 "compliant.activation": 1.0, "rigid.activation": 1.0})
    eigenvalues = np.linalg.eigvals(np.array(jacobian(x0, active)))
    print(f"largest |eigenvalue| of the state Jacobian, activated: {np.abs(eigenvalues).max():.3g} 1/s")
    inputs = {name: [(0.0, speed)] for name in ("compliant.path_velocity", "rigid.path_velocity")}
    inputs.update({name: [(0.0, 0.0), (ACTIVATION_ON, 1.0)] for name in ("compliant.activation", "rigid.activation")})
    reference = nmsgen.simulate(model, 0.5, 0.01, x0=x0, inputs=inputs, rtol=1e-12, atol=1e-14).states[-1]
    results = {"max_abs_eigenvalue": float(np.abs(eigenvalues).max())}
    dae = {"x": x, "u": r, "ode": model.functions["forward_dynamics"](x, r)}
    for tolerance in (1e-6, 1e-9):
        steps = 0
        start = time.perf_counter()
        state = x0
        for t0, t1, u in ((0.0, ACTIVATION_ON, 0.0), (ACTIVATION_ON, 0.5, 1.0)):
            integrator = ca.integrator("b1", "cvodes", dae, t0, t1, {"abstol": tolerance * 1e-3, "reltol": tolerance})
            state = np.array(integrator(x0=state, u=model.input_vector({
                "compliant.path_velocity": speed, "rigid.path_velocity": speed,
                "compliant.activation": u, "rigid.activation": u}))["xf"]).ravel()
            steps += integrator.stats()["nsteps"]
        wall = time.perf_counter() - start
        error = float(np.abs(state[:3] - reference[:3]).max() / 0.038)
        print(f"CVODES (BDF) rtol={tolerance:g}: {steps:6d} steps, {wall * 1e3:7.1f} ms, error {error:.1e} L0")
        results[f"cvodes_{tolerance:g}"] = {"steps": int(steps), "wall_ms": wall * 1e3, "error_L0": error}
    for step in (1e-4, 2e-5, 1e-5):
        start = time.perf_counter()
        final = nmsgen.simulate(model, 0.5, 0.01, x0=x0, inputs=inputs, method="rk4", step=step).states[-1]
        wall = time.perf_counter() - start
        error = float(np.abs(final[:3] - reference[:3]).max() / 0.038)
        print(f"RK4 dt={step:g}: {round(0.5 / step):6d} steps, {wall * 1e3:7.1f} ms, error {error:.1e} L0"
              + ("  (unstable)" if not np.isfinite(error) or error > 0.1 else ""))
        results[f"rk4_{step:g}"] = {"steps": round(0.5 / step), "wall_ms": wall * 1e3, "error_L0": error}
    return results


def _preflex_batches(variants) -> list:
    from nmsgen.studies import preflex

    batches = []
    for name in preflex.SETS:
        variant = variants[name]
        schedules, parameters = [], []
        for pattern in preflex.PATTERNS:
            for cx, cy in preflex.DIRECTIONS.values():
                schedules.append({"recoil.x": [(0.0, 2000.0 * cx), (0.01, 0.0)],
                                  "recoil.y": [(0.0, 2000.0 * cy), (0.01, 0.0)]})
                parameters.append(variant.parameters[pattern])
        batches.append((variant.model, schedules, parameters))
    return batches


def section_preflex(opensim_python: str | None, repeats: int, opensim_repeats: int) -> dict:
    """The whole preflex study cold, the 60 perturbed simulations warm, and OpenSim's same arm
    (its 15 set-IV runs executed ``opensim_repeats`` times)."""
    from nmsgen.studies import preflex

    print("\n## 7. The preflex study (section 3 of the chapter)")
    start = time.perf_counter()
    results = preflex.run()
    variants, timings = results.variants, results.timings
    cold = time.perf_counter() - start
    print(f"cold, whole study (derive + compile 5 models, patterns, 100 simulations, 20 impedances): {cold:.1f} s "
          f"({', '.join(f'{k} {v:.1f} s' for k, v in timings.items())})")
    results = {"cold_s": cold, "cold_parts_s": timings}
    batches = _preflex_batches(variants)
    for tolerance in (1e-8, 1e-6):
        def all_sixty():
            for model, schedules, parameters in batches:
                simulate_batch(model, 0.1, 0.01, None, schedules, parameters, rtol=tolerance, atol=tolerance * 1e-2)
        all_sixty()
        warm = median_time(all_sixty, repeats=repeats)
        print(f"warm, the 60 perturbed simulations (4 sets x 5 patterns x 3 directions, CVODES rtol {tolerance:g}): "
              f"{warm * 1e3:.0f} ms ({warm / 60 * 1e3:.2f} ms per simulation)")
        results[f"warm_60_rtol_{tolerance:g}_s"] = warm
    if opensim_python is None:
        print("OpenSim: not available (set NMSGEN_OPENSIM_PYTHON to a Python with opensim installed)")
        return results
    executable = shutil.which(opensim_python)
    if executable is None:
        results["error"] = f"OpenSim: no executable Python at NMSGEN_OPENSIM_PYTHON={opensim_python!r}"
        print(results["error"])
        return results
    # OpenSim writes opensim.log into its working directory: a temporary one.
    with tempfile.TemporaryDirectory(prefix="nmsgen-opensim-") as directory:
        output = Path(directory) / "opensim.json"
        run = subprocess.run([os.path.abspath(executable), str(HERE / "opensim_arm.py"), "--out", str(output),
                              "--repeats", str(opensim_repeats)],
                             capture_output=True, text=True, timeout=3600, cwd=directory)
        if run.returncode != 0:
            results["error"] = "OpenSim run failed: " + " ".join(run.stderr.strip().splitlines()[-1:] or ["?"])
            print(results["error"])
            return results
        theirs = json.loads(output.read_text())
    model, schedules, parameters = batches[-1]
    simulate_batch(model, 0.1, 0.01, None, schedules, parameters, rtol=1e-6, atol=1e-8)
    ours_iv = median_time(lambda: simulate_batch(model, 0.1, 0.01, None, schedules, parameters,
                                                 rtol=1e-6, atol=1e-8), repeats=repeats) / len(schedules)
    print(f"OpenSim {theirs.get('opensim_version', '?')} (Millard2012EquilibriumMuscle, {theirs.get('integrator', '?')}, "
          f"accuracy {theirs.get('accuracy', '?')}): {theirs['mean_per_simulation_s'] * 1e3:.1f} ms per simulation, "
          f"{theirs['total_executed_s']:.2f} s for {theirs['runs_executed']}")
    results["opensim"] = theirs
    results["nmsgen_IV_per_simulation_s"] = ours_iv
    results["ratio_per_simulation"] = theirs["mean_per_simulation_s"] / ours_iv
    ratios = f"{results['ratio_per_simulation']:.0f}x per simulation"
    if theirs["total_60_s"] is not None:
        results["ratio_60"] = theirs["total_60_s"] / results["warm_60_rtol_1e-06_s"]
        ratios += f", {results['ratio_60']:.0f}x for the 60 (nmsgen warm, rtol 1e-6)"
    print(f"nmsgen set IV (compliant tendons, CVODES rtol 1e-6): {ours_iv * 1e3:.2f} ms per simulation; "
          f"ratio OpenSim / nmsgen: {ratios}")
    return results


def spatial_chain_spec(links: int) -> str:
    """A spatial chain: hinges alternating about z and y, uniform box segments."""
    lines = ["[model]", 'name = "spatial_chain"', "", "[[segments]]", 'name = "base"', "length = 0.1", "fixed = true"]
    for i in range(1, links + 1):
        lines += ["", "[[segments]]", f'name = "link_{i}"', "length = 0.3", "mass = 1.0", "width = 0.04"]
    for i in range(1, links + 1):
        parent = "base" if i == 1 else f"link_{i - 1}"
        lines += ["", "[[joints]]", f'name = "joint_{i}"', 'type = "hinge"', f'axes = ["{"z" if i % 2 else "y"}"]',
                  f'parent = "{parent}"', f'child = "link_{i}"', "initial_angle_deg = 20"]
    lines += ["", "[[points]]", 'name = "tip"', f'segment = "link_{links}"', 'position = "distal"']
    return "\n".join(lines)


LEG_SEGMENTS = (("thigh", 0.42, 7.0), ("shank", 0.4, 3.0), ("foot", 0.2, 1.0))
LEG_PAIRS = (("pelvis", "thigh"), ("pelvis", "shank"), ("thigh", "shank"), ("thigh", "foot"), ("shank", "foot"))


def _leg_skeleton() -> list[str]:
    """The spatial leg's segments and joints: thigh (spherical hip), shank (knee hinge), foot
    (universal ankle), hanging from a fixed pelvis."""
    lines = ["[model]", 'name = "spatial_leg"', "", "[[segments]]", 'name = "pelvis"', "length = 0.2", "fixed = true",
             "angle_deg = -90"]
    for name, length, mass in LEG_SEGMENTS:
        lines += ["", "[[segments]]", f'name = "{name}"', f"length = {length}", f"mass = {mass}", "width = 0.08"]
    lines += ["", "[[joints]]", 'name = "hip"', 'type = "spherical"', 'axes = ["z", "x", "y"]', 'parent = "pelvis"',
              'child = "thigh"', "location = 0.0", "initial_angle_deg = [10, 5, 0]",
              "", "[[joints]]", 'name = "knee"', 'parent = "thigh"', 'child = "shank"', "initial_angle_deg = -20",
              "", "[[joints]]", 'name = "ankle"', 'type = "universal"', 'axes = ["z", "x"]', 'parent = "shank"',
              'child = "foot"', "initial_angle_deg = [90, 0]"]
    return lines


def _leg_attachments(muscles: int) -> list[tuple[tuple[str, str], tuple[str, str]]]:
    """Each muscle's (segment, TOML position) at origin and insertion (deterministic)."""
    rng = np.random.default_rng(10)
    attachments = []
    for k in range(muscles):
        origin, insertion = LEG_PAIRS[k % len(LEG_PAIRS)]
        a = rng.uniform(-0.05, 0.05, 3)
        b = rng.uniform(-0.05, 0.05, 3)
        attachments.append(((origin, f"[{0.1 + a[0]:.3f}, {a[1]:.3f}, {a[2]:.3f}]"),
                            (insertion, f"[{0.05 + b[0]:.3f}, {b[1]:.3f}, {b[2]:.3f}]")))
    return attachments


def _leg_path_lengths(attachments) -> list[float]:
    """Origin-to-insertion distance (m) of each muscle at the initial posture, from the
    skeleton with a named point at every attachment (not timed)."""
    lines = _leg_skeleton()
    for k, ends in enumerate(attachments):
        for end, (segment, position) in zip(("origin", "insertion"), ends):
            lines += ["", "[[points]]", f'name = "{end}_{k}"', f'segment = "{segment}"', f"position = {position}"]
    skeleton = nmsgen.build(nmsgen.parse_spec("\n".join(lines), "bench_leg_skeleton.toml"))
    x0 = np.array(skeleton.initial_state)
    return [float(np.linalg.norm(skeleton.point(f"insertion_{k}", x0)[0] - skeleton.point(f"origin_{k}", x0)[0]))
            for k in range(len(attachments))]


def spatial_leg_spec(muscles: int = 10) -> str:
    """The spatial leg with ``muscles`` straight-line via-point muscles. Each muscle's rigid
    tendon and optimal fascicle length are half its initial path length, so every fascicle starts
    at L0 (a fixed tendon length would be longer than some of these paths)."""
    lines = _leg_skeleton()
    attachments = _leg_attachments(muscles)
    for k, (((origin, start), (insertion, end)), length) in enumerate(zip(attachments, _leg_path_lengths(attachments))):
        half = length / 2
        lines += ["", "[[muscles]]", f'name = "muscle_{k}"', "max_isometric_force = 1000.0",
                  f"optimal_fascicle_length = {half!r}", f"max_fascicle_length = {1.3 * half!r}", 'tendon = "rigid"',
                  f"tendon_length = {half!r}", "activation = 0.1",
                  f"path = [ {{ segment = \"{origin}\", position = {start} }}, "
                  f"{{ segment = \"{insertion}\", position = {end} }} ]"]
    return "\n".join(lines)


def section_spatial(links: int, muscles: int) -> dict:
    print("\n## 8. Spatial models (recursive programs; readable KanesMethod forms lazy): derivation and compile time")
    results = {}
    for name, text in ((f"{links}-segment spatial chain", spatial_chain_spec(links)),
                       (f"spatial 3-segment, {muscles}-muscle leg", spatial_leg_spec(muscles))):
        start = time.perf_counter()
        model = nmsgen.derive(nmsgen.parse_spec(text, "bench.toml"))
        derived = time.perf_counter()
        compiled = nmsgen.compile_model(model)
        built = time.perf_counter()
        instructions = compiled.functions["forward_dynamics"].n_instructions()
        print(f"{name}: derive {derived - start:.1f} s, generate + CasADi {built - derived:.1f} s, "
              f"{compiled.n_coordinates} coordinates, {instructions} instructions")
        results[name] = {"derive_s": derived - start, "compile_s": built - derived, "instructions": instructions}
    return results


def arm_problem(intervals: int, dynamics: str = "explicit"):
    """Section 9's problem for nmsgen: the issue's angles (from the downward vertical, relative)
    mapped onto chapter_arm's (shoulder from the base, which points along −x): q_s = π/2 + φ_s,
    q_e = φ_e."""
    import math

    from nmsgen.optimal import OptimalControlProblem
    from nmsgen.optimal.problem import SolverOptions

    start = {"shoulder.angle": math.pi / 2, "elbow.angle": math.pi / 2, "shoulder.speed": 0.0, "elbow.speed": 0.0}
    end = {"shoulder.angle": math.pi / 2 + 0.6, "elbow.angle": 1.2, "shoulder.speed": 0.0, "elbow.speed": 0.0}
    return OptimalControlProblem(duration=0.6, intervals=intervals, scheme="hermite_simpson", dynamics=dynamics,
                                 initial=start, final=end, solver=SolverOptions(tolerance=1e-8))


def section_optimal_control(opensim_python: str | None, intervals: int, repeats: int) -> dict:
    """nmsgen.optimal, a hand-written CasADi Opti formulation and OpenSim Moco on the same problem."""
    from nmsgen.models import bundled_spec
    from nmsgen.optimal import solve

    sys.path.insert(0, str(HERE))
    import opti_arm

    print(f"\n## 9. Optimal control: chapter arm, minimum effort rest to rest, 0.6 s, Hermite-Simpson, "
          f"{intervals} intervals, tol 1e-8")
    model = nmsgen.build(bundled_spec("chapter_arm"))
    problem = arm_problem(intervals)
    solve(problem, model)  # warm-up (imports, IPOPT's library)
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        solution = solve(problem, model)
        runs.append((time.perf_counter() - start, solution))
    ours = statistics.median(t for t, _ in runs)
    solution = runs[0][1]
    with_build = median_time(lambda: solve(problem, nmsgen.build(bundled_spec("chapter_arm"))), repeats=repeats)
    print(f"nmsgen: {ours * 1e3:.0f} ms (transcription + IPOPT set-up {solution.build_time * 1e3:.0f} ms, "
          f"IPOPT {solution.solve_time * 1e3:.0f} ms; {with_build * 1e3:.0f} ms with the model built from its spec), "
          f"{solution.iterations} iterations, objective {solution.objective:.10g}")
    results = {"nmsgen_s": ours, "nmsgen_with_build_s": with_build, "nmsgen_objective": solution.objective,
               "nmsgen_iterations": solution.iterations, "nmsgen_ipopt_s": solution.solve_time,
               "nmsgen_setup_s": solution.build_time}
    implicit_problem = arm_problem(intervals, "implicit")
    implicit = [solve(implicit_problem, model) for _ in range(repeats)]
    results["nmsgen_implicit_s"] = statistics.median(s.build_time + s.solve_time for s in implicit)
    results["nmsgen_implicit_objective"] = implicit[0].objective
    print(f"nmsgen, implicit dynamics (M(q) u' = f as constraints): {results['nmsgen_implicit_s'] * 1e3:.0f} ms "
          f"(set-up and IPOPT), {implicit[0].iterations} iterations, objective {implicit[0].objective:.10g}")
    opti = [opti_arm.solve(intervals) for _ in range(repeats)]
    results["opti_s"] = statistics.median(r["time_s"] for r in opti)
    results["opti_objective"] = opti[0]["objective"]
    results["ratio_opti"] = results["opti_s"] / ours
    print(f"hand-written CasADi Opti (expanded to SX, exact Hessian): {results['opti_s'] * 1e3:.0f} ms, "
          f"{opti[0]['iterations']} iterations, objective {opti[0]['objective']:.10g}; "
          f"ratio Opti / nmsgen: {results['ratio_opti']:.1f}x")
    if opensim_python is None or shutil.which(opensim_python) is None:
        print("Moco: not available (set NMSGEN_OPENSIM_PYTHON to a Python with opensim installed)")
        return results
    with tempfile.TemporaryDirectory(prefix="nmsgen-moco-") as directory:
        output = Path(directory) / "moco.json"
        run = subprocess.run([os.path.abspath(shutil.which(opensim_python)), str(HERE / "moco_arm.py"),
                              "--out", str(output), "--intervals", str(intervals), "--repeats", str(min(repeats, 3))],
                             capture_output=True, text=True, timeout=3600, cwd=directory)
        if run.returncode != 0:
            results["error"] = "Moco run failed: " + " ".join(run.stderr.strip().splitlines()[-1:] or ["?"])
            print(results["error"])
            return results
        theirs = json.loads(output.read_text())
    results["moco"] = theirs
    results["ratio_moco"] = theirs["time_s"] / ours
    results["objective_relative_difference"] = abs(theirs["objective"] - solution.objective) / abs(theirs["objective"])
    print(f"Moco (MocoCasADiSolver, Hermite-Simpson, finite differences, limited-memory Hessian): "
          f"{theirs['time_s']:.2f} s, {theirs['iterations']} iterations, objective {theirs['objective']:.10g}; "
          f"ratio Moco / nmsgen: {results['ratio_moco']:.0f}x (target >= 20x); objectives differ by "
          f"{results['objective_relative_difference']:.1e} relative (target <= 1e-4)")
    results["ratio_moco_implicit"] = theirs["time_s"] / results["nmsgen_implicit_s"]
    print(f"ratio Moco / nmsgen with implicit dynamics: {results['ratio_moco_implicit']:.0f}x")
    return results


def section_sweep(runs: int, chunks: tuple[int, ...]) -> dict:
    """Sweep throughput: preflex-arm recoils (set III, pattern A, gun mass ±20 %) as Dask tasks on
    a 2-worker LocalCluster, against the same chunks run one after another in this process."""
    from dask.distributed import Client, LocalCluster

    from nmsgen.studies import preflex
    from nmsgen.sweeps import ParameterTable, Sweep, run_chunk, run_sweep
    from nmsgen.sweeps.engine import spec_model

    print(f"\n## 11. Sweeps: {runs:,} preflex-arm recoils (100 ms, CVODES rtol 1e-6), 2-worker LocalCluster vs one process")
    text = nmsgen.models.bundled_spec("preflex_arm").read_text(encoding="utf-8")
    model = spec_model(text, "preflex_arm.toml")
    base = preflex.solve_patterns(model).parameters["A"]
    fixed = {n: float(v) for n, v, d in zip(model.parameters, base, model.parameter_defaults) if v != d}
    masses = np.random.default_rng(9).uniform(0.8, 1.2, (runs, 1))
    inputs = {"recoil.x": [(0.0, -preflex.RECOIL_FORCE), (preflex.RECOIL_DURATION, 0.0)]}

    def sweep(count: int, chunk: int) -> Sweep:
        return Sweep(spec_text=text, spec_file="preflex_arm.toml", table=ParameterTable(names=("gun.mass",),
                     values=masses[:count]), fixed=fixed, duration=preflex.DURATION, output_step=preflex.OUTPUT_STEP,
                     inputs=inputs, measure="excursion", argument="hand", rtol=1e-6, atol=1e-10, chunk_size=chunk)

    # One process: the same tasks (chunks of the middle size) one after another, at most 10^4 runs,
    # before and after the cluster runs (their mean is the reference: it brackets a drifting load).
    single_runs = min(runs, 10_000)
    serial = sweep(single_runs, chunks[len(chunks) // 2])
    run_chunk(serial.chunk(0, 2))  # warm: the model's simulation function is built

    def one_process() -> tuple[float, float]:
        """(runs per wall-clock second, CPU seconds per run) of the serial loop."""
        start, cpu = time.perf_counter(), time.process_time()
        for chunk in serial.chunks:
            run_chunk(serial.chunk(*chunk))
        rate, per_run = single_runs / (time.perf_counter() - start), (time.process_time() - cpu) / single_runs
        print(f"{'one process (' + f'{single_runs:,}' + ' runs)':<32} {rate:10.0f} runs/s, {1e3 * per_run:.2f} ms CPU per run")
        return rate, per_run

    before = one_process()
    results = {"runs": runs, "by_chunk": {}}
    start = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=40) as cluster, Client(cluster) as client:
        client.run(run_chunk, sweep(2, 2))  # warm: each worker builds the model once (cached by digest)
        results["cluster_start_and_build_s"] = time.perf_counter() - start
        print(f"cluster start + model build in both workers: {results['cluster_start_and_build_s']:.1f} s")
        def cpu() -> np.ndarray:  # CPU seconds used so far by this process (the client) and by the workers
            return np.array([time.process_time(), sum(client.run(time.process_time).values())])

        print(f"{'chunk size':<12} {'tasks':>6} {'wall (s)':>9} {'runs/s':>10} {'CPU/run (ms)':>13}")
        for chunk in chunks:
            with tempfile.TemporaryDirectory() as directory:
                start, used = time.perf_counter(), cpu()
                run_sweep(sweep(runs, chunk), directory, client=client, progress=False)
                wall, used = time.perf_counter() - start, (cpu() - used) / runs
            print(f"{chunk:<12} {len(sweep(runs, chunk).chunks):>6} {wall:9.2f} {runs / wall:10.0f} "
                  f"{1e3 * used.sum():13.2f}  (client {1e3 * used[0]:.2f}, workers {1e3 * used[1]:.2f})")
            results["by_chunk"][chunk] = {"wall_s": wall, "runs_per_s": runs / wall, "cpu_s_per_run": used.sum(),
                                          "client_cpu_s_per_run": used[0], "workers_cpu_s_per_run": used[1]}
    after = one_process()
    single, single_cpu = (before[0] + after[0]) / 2, (before[1] + after[1]) / 2
    results["one_process_runs_per_s"], results["one_process_cpu_s_per_run"] = single, single_cpu
    # Wall-clock efficiency needs two idle cores; the CPU-time efficiency (one process's CPU per run
    # over the cluster's, client included) is what it would be on them, whatever else runs here.
    print(f"{'chunk size':<12} {'speed-up':>9} {'efficiency':>11} {'CPU efficiency':>15}   "
          f"(one process: {single:.0f} runs/s, {1e3 * single_cpu:.2f} ms CPU per run)")
    for chunk, row in results["by_chunk"].items():
        row["parallel_efficiency"] = row["runs_per_s"] / single / 2
        row["cpu_efficiency"] = single_cpu / row["cpu_s_per_run"]
        print(f"{chunk:<12} {2 * row['parallel_efficiency']:9.2f} {100 * row['parallel_efficiency']:10.0f}% "
              f"{100 * row['cpu_efficiency']:14.0f}%")
    print(f"load average during the section: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    best = max(v["parallel_efficiency"] for v in results["by_chunk"].values())
    best_cpu = max(v["cpu_efficiency"] for v in results["by_chunk"].values())
    print(f"best parallel efficiency on 2 workers: {100 * best:.0f}% wall-clock, {100 * best_cpu:.0f}% in CPU time "
          f"(target ≥ 85%)")
    results["best_parallel_efficiency"], results["best_cpu_efficiency"] = best, best_cpu
    return results


def peer_errors(results: dict) -> list[str]:
    """Failures of a peer run (not timeouts): they fail the benchmark, after the results are written."""
    errors = [results[name]["error"] for name in ("preflex", "optimal_control") if "error" in results[name]]
    errors += [f"PyDy, {row['links']} links: {row['pydy']['error']}" for row in results["codegen"]
               if row["pydy"] and "error" in row["pydy"]]
    return errors


def write_results(results: dict, path: Path) -> None:
    """Write ``results`` as JSON to ``path`` atomically (temporary file, then rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.partial")
    partial.write_text(json.dumps(results, indent=2))
    partial.replace(path)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="every section at its smallest size")
    parser.add_argument("--links", help=f"chain sizes of sections 1 and 2 (default {','.join(map(str, FULL.links))}, "
                                        f"quick {','.join(map(str, QUICK.links))})")
    parser.add_argument("--pydy-timeout", type=float, default=600.0)
    parser.add_argument("--skip-pydy", action="store_true")
    args = parser.parse_args(argv)
    sizes = QUICK if args.quick else FULL
    links = [int(n) for n in args.links.split(",")] if args.links else list(sizes.links)
    started = time.perf_counter()
    results = {"sizes": asdict(sizes)}
    with tempfile.TemporaryDirectory() as directory:
        results["instructions"] = section_instructions(links)
        results["evaluation"] = section_evaluation(directory)
        results["single_simulation"] = section_single_simulation(directory)
        results["batch"] = section_batch(sizes.batch_runs)
        results["stiff_muscle"] = section_stiff_muscle()
        results["preflex"] = section_preflex(os.environ.get("NMSGEN_OPENSIM_PYTHON"), sizes.repeats,
                                             sizes.opensim_repeats)
        results["spatial"] = section_spatial(sizes.spatial_links, sizes.leg_muscles)
        results["optimal_control"] = section_optimal_control(os.environ.get("NMSGEN_OPENSIM_PYTHON"),
                                                             sizes.ocp_intervals, sizes.ocp_repeats)
        results["big_models"] = section_big_models(args.quick, directory)
        results["codegen"] = section_codegen(links, args.pydy_timeout, args.skip_pydy)
        results["sweep"] = section_sweep(sizes.sweep_runs, sizes.sweep_chunks)
    path = ROOT / "out" / "bench" / ("results-quick.json" if args.quick else "results.json")
    write_results(results, path)
    print(f"\nwrote {path} ({time.perf_counter() - started:.0f} s)")
    errors = peer_errors(results)
    if errors:
        sys.exit("bench: " + "; ".join(errors))


if __name__ == "__main__":
    main()
