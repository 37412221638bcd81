"""The ``nmsgen`` command line: derive, generate, simulate, optimize, reproduce."""
from __future__ import annotations

import argparse
import dataclasses
import difflib
import math
import re
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from .errors import ModelError, NmsgenError, ValueRuleError


def _derive(args: argparse.Namespace) -> None:
    from .symbolic import load

    model = load(args.spec)
    if args.latex:
        print(model.equations_latex())
        return
    print(f"model {model.name}: coordinates {', '.join(model.coordinate_names)}")
    print(f"inputs: {', '.join(model.input_names)}")
    print("parameters: " + ", ".join(f"{p.name}={p.default:g}" for p in model.parameters))
    for muscle in model.spec.muscles:
        if muscle.hill is not None and muscle.hill.substituted_from:
            print(f"muscle {muscle.name}: {muscle.hill.curves} curves substituted for {muscle.hill.substituted_from}'s")
    print("\nM(q) u' = f(q, u, r) with")
    n = len(model.coordinates)
    for i in range(n):
        for j in range(i, n):
            print(f"M[{i},{j}] = {model.mass_matrix[i, j]}")
    for i in range(n):
        print(f"f[{i}] = {model.forcing[i]}")


def _generate(args: argparse.Namespace) -> None:
    from .codegen import write_module
    from .output_files import check_directory_target
    from .symbolic import load

    check_directory_target(args.output, "-o", whole_run=False)
    path = write_module(load(args.spec), args.output, force=args.force, forward_dynamics=args.forward_dynamics)
    print(path)


def _assignment(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise NmsgenError(f"expected NAME=VALUE, got '{text}'")
    name, value = text.split("=", 1)
    return name.strip(), value.strip()


def _number(name: str, text: str) -> float:
    number = _any_number(name, text)
    if not math.isfinite(number):
        raise NmsgenError(f"{name}: {text!r} is not a finite number")
    return number


def _any_number(name: str, text: str) -> float:
    """``text`` as a float, NaN and infinities included (for values the parameter rules check)."""
    try:
        return float(text)
    except ValueError:
        raise NmsgenError(f"{name}: {text!r} is not a number") from None


def _suggest(name: str, candidates, kind: str) -> str:
    """`` (did you mean 'a' or 'b'?)`` for the closest of ``candidates``, or how many there are."""
    close = difflib.get_close_matches(name, list(candidates), n=3, cutoff=0.6)
    if close:
        return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"
    return f" (the model has {len(candidates)} {kind}; `nmsgen derive SPEC` lists them)"


def _unique(option: str, assignments: list[tuple[str, str]]) -> None:
    seen = set()
    for name, _ in assignments:
        if name in seen:
            raise NmsgenError(f"{option} {name}: given twice; give each name once")
        seen.add(name)


def _schedule(name: str, text: str):
    """``VALUE`` (constant) or ``T0:V0,T1:V1,...`` (switch times in s, values)."""
    if ":" not in text:
        return _number(name, text)
    pairs = []
    for item in text.split(","):
        if ":" not in item:
            raise NmsgenError(f"{name}: '{item}' is not TIME:VALUE")
        t, v = item.split(":", 1)
        pairs.append((_number(name, t), _number(name, v)))
    return pairs


def _positive_option(option: str, value: float) -> None:
    if not math.isfinite(value) or value <= 0:
        raise NmsgenError(f"{option}: {value!r} must be a finite positive number")


def _check_simulate_options(args: argparse.Namespace) -> None:
    """The numeric options, before anything is derived (the simulation checks sizes again)."""
    from .simulate import MAX_OUTPUT_VALUES, MAX_RK4_STEPS, MIN_RTOL

    for option, value in (("--duration", args.duration), ("--output-step", args.output_step),
                          ("--rtol", args.rtol), ("--atol", args.atol), ("--step", args.step)):
        _positive_option(option, value)
    rows = args.duration / args.output_step + 1
    if rows > MAX_OUTPUT_VALUES:
        raise NmsgenError(f"--output-step {args.output_step:g}: {rows:.3g} output rows over --duration "
                          f"{args.duration:g} s, more than {MAX_OUTPUT_VALUES:.0e}; use a larger output step")
    if args.method == "rk4" and args.duration / args.step > MAX_RK4_STEPS:  # before the spec is derived
        raise NmsgenError(f"--step {args.step:g}: {args.duration / args.step:.3g} RK4 steps over --duration "
                          f"{args.duration:g} s, more than {MAX_RK4_STEPS:.0e}; use a larger step or --method cvodes")
    if args.rtol < MIN_RTOL or args.rtol >= 1:
        raise NmsgenError(f"--rtol {args.rtol:g}: must lie in [{MIN_RTOL:g}, 1) (double precision, relative)")


def _inputs(compiled, texts: list[str]) -> dict:
    """--input NAME=VALUE|T0:V0,...: checked names, finite values, increasing times ≥ 0, each name once."""
    assignments = [_assignment(text) for text in texts]
    _unique("--input", assignments)
    inputs = {}
    for name, value in assignments:
        if name not in compiled.inputs:
            raise NmsgenError(f"--input {name}: model '{compiled.name}' has no input '{name}'"
                              + _suggest(name, compiled.inputs, "inputs"))
        schedule = _schedule(f"--input {name}", value)
        if isinstance(schedule, list):
            times = [t for t, _ in schedule]
            if any(t < 0 for t in times):
                raise NmsgenError(f"--input {name}: switch times must be ≥ 0 s, got {min(times):g}")
            if any(b <= a for a, b in zip(times, times[1:])):
                raise NmsgenError(f"--input {name}: switch times must increase, got {', '.join(f'{t:g}' for t in times)}")
        levels = [schedule] if not isinstance(schedule, list) else [v for _, v in schedule]
        for level in levels:
            try:
                compiled.check_input(name, level)
            except ValueRuleError as error:
                raise NmsgenError(f"--input {name}={value}: {error.problem}") from None
        inputs[name] = schedule
    return inputs


def _simulate(args: argparse.Namespace) -> None:
    from .output_files import write_file
    from .pipeline import build
    from .simulate import simulate, trajectory_warnings
    from .spec import load_spec

    _check_simulate_options(args)
    outputs = _trajectory_targets(args.output, args.format, args.force)
    spec = load_spec(args.spec)
    transform, _ = _knockout(args)
    spec = transform(spec) if transform else spec
    compiled = build(spec)
    start, parameters = _state_and_parameters(compiled, args.set)
    inputs = _inputs(compiled, args.input)
    try:
        if spec.reflexes:  # delayed feedback: the delayed RK4 with an exact history (nmsgen.delayed)
            from .delayed import simulate_with_reflexes

            print(f"nmsgen: note: {len(spec.reflexes)} reflex pathways: integrating with the delayed RK4, "
                  f"step {args.step:g} s (--step)", file=sys.stderr)
            trajectory = simulate_with_reflexes(compiled, spec.reflexes, args.duration, args.output_step, x0=start,
                                                inputs=inputs, parameters=parameters, step=args.step)
        else:
            trajectory = simulate(
                compiled, args.duration, args.output_step, x0=start,
                inputs=inputs, parameters=parameters, method=args.method,
                rtol=args.rtol, atol=args.atol, step=args.step,
            )
    except ModelError as error:
        raise NmsgenError(f"simulate: {error}") from None
    unlimited = [c.name for joint in spec.joints if joint.limit is None for c in joint.coordinates]
    for line in trajectory_warnings(trajectory, inputs, unlimited):
        print(f"nmsgen: warning: {line}", file=sys.stderr)
    for path, text in _trajectory_files(spec, trajectory, args.format, outputs).items():
        write_file(path, text, "-o", args.force)
    print(f"wrote {len(trajectory.time)} rows to {' and '.join(str(p) for p in outputs)}")


#: The formats of ``simulate --format``.
TRAJECTORY_FORMATS = ("csv", "sto")


def _trajectory_targets(output: str, file_format: str, force: bool) -> list[Path]:
    """The files ``simulate -o OUTPUT --format F`` writes, checked before any work: the CSV, or the
    ``.sto`` and the ``.mot`` beside it (same stem)."""
    from .output_files import check_file_target

    suffix = Path(output).suffix.lower()
    if file_format == "sto" and suffix != ".sto":
        raise NmsgenError(f"-o {output}: --format sto writes NAME.sto (and NAME.mot); give -o NAME.sto")
    if file_format == "csv" and suffix in (".sto", ".mot"):
        raise NmsgenError(f"-o {output}: a CSV file named {suffix}; add --format sto for OpenSim storage")
    paths = [Path(output)] + ([Path(output).with_suffix(".mot")] if file_format == "sto" else [])
    return [check_file_target(path, "-o", force) for path in paths]


def _trajectory_files(spec, trajectory, file_format: str, outputs: list[Path]) -> dict[Path, str]:
    """The text of each output file of ``simulate``."""
    from .exporters.csv_file import csv_text
    from .exporters.opensim_storage import mot_text, sto_text
    from .exporters.table import trajectory_columns

    columns = trajectory_columns(trajectory)
    model = trajectory.model
    if file_format == "csv":
        return {outputs[0]: csv_text(columns)}
    joints = {c.name: joint.name for joint in spec.joints for c in joint.coordinates}
    return {outputs[0]: sto_text(model.name, columns, joints, tuple(model.muscles), model.state_names),
            outputs[1]: mot_text(model.name, columns, model.coordinates)}


def _export_mjcf(args: argparse.Namespace) -> None:
    from .exporters.mjcf import mjcf_text
    from .output_files import check_file_target, write_file
    from .spec import load_spec
    from .symbolic import derive

    output = check_file_target(args.output, "-o", args.force)
    spec = load_spec(args.spec)
    parameters = {p.name: p.default for p in derive(spec).parameters}
    export = mjcf_text(spec, parameters)
    for line in export.warnings:
        print(f"nmsgen: warning: {line}", file=sys.stderr)
    write_file(output, export.text, "-o", args.force)
    print(f"wrote {output}")


#: The largest --fps of ``animate``.
MAX_FPS = 1000.0


def _animate(args: argparse.Namespace) -> None:
    from .exporters.animation import check_frames, gif_bytes, html_text, view_direction
    from .exporters.csv_file import read_table
    from .exporters.stick_figure import figure_spec, stick_figure
    from .exporters.table import coordinate_units, header_unit, state_unit
    from .output_files import check_file_target, write_file
    from .pipeline import build
    from .spec import load_spec

    suffix = Path(args.output).suffix.lower()
    if suffix not in (".html", ".gif"):
        raise NmsgenError(f"-o {args.output}: give NAME.html (a page with a time slider) or NAME.gif")
    direction = view_direction(args.view)
    if not math.isfinite(args.fps) or not 0 < args.fps <= MAX_FPS:
        raise NmsgenError(f"--fps {args.fps:g}: must be a number in (0, {MAX_FPS:g}]")
    output = check_file_target(args.output, "-o", args.force)
    table = read_table(args.run_csv, "RUN.csv")
    if "time" not in table:
        raise NmsgenError(f"{args.run_csv}: no time[s] column (not a CSV of nmsgen simulate)")
    time_values = table["time"][1]
    check_frames(len(time_values), args.run_csv)
    spec = load_spec(args.spec)
    extended, points = figure_spec(spec)
    compiled = build(extended)
    columns, units = [], coordinate_units(compiled.state_names)
    for name in compiled.state_names:
        expected = header_unit(state_unit(name, units))
        if name not in table:
            raise NmsgenError(f"{args.run_csv}: no column {name}[{expected}]; is it a run of {args.spec}?")
        if table[name][0] != expected:
            raise NmsgenError(f"{args.run_csv}: column {name}[{table[name][0]}] should be in {expected}")
        columns.append(table[name][1])
    states = np.column_stack(columns) if columns else np.zeros((len(time_values), 0))
    forces = {m: table[f"{m}.force"][1] for m in compiled.muscles if f"{m}.force" in table}
    figure = stick_figure(spec, points, compiled, time_values, states, forces)
    title = f"{spec.name}: {Path(args.run_csv).name}"
    data = (html_text(figure, title, direction, args.fps) if suffix == ".html"
            else gif_bytes(figure, title, direction, args.fps))
    write_file(output, data, "-o", args.force)
    print(f"wrote {output} ({len(time_values)} frames)")


def _state_and_parameters(compiled, assignments: list[str]):
    """--set NAME=VALUE: a parameter, or an initial joint angle/speed (``joint.angle``, ``joint.speed``);
    returns the initial state and the parameter overrides, checked (each name once, finite, known)."""
    parameters, angles, speeds = {}, {}, {}
    pairs = [_assignment(text) for text in assignments]
    _unique("--set", pairs)
    for name, value in pairs:
        number = _any_number(f"--set {name}", value)  # NaN and inf reach the rules' own messages
        owner, _, quantity = name.rpartition(".")
        if owner in compiled.coordinates and quantity == compiled.value_name(owner):
            angles[owner] = number
        elif owner in compiled.coordinates and quantity == "speed":
            speeds[owner] = number
        elif name in compiled.parameters:
            parameters[name] = number
        elif owner in compiled.coordinates and quantity in ("angle", "position"):
            unit = "m" if quantity == "angle" else "rad"
            raise NmsgenError(f"--set {name}: coordinate '{owner}' is measured in {unit}; set "
                              f"{owner}.{compiled.value_name(owner)}")
        else:
            names = list(compiled.parameters) + [f"{c}.{q}" for c in compiled.coordinates
                                                 for q in (compiled.value_name(c), "speed")]
            raise NmsgenError(f"--set {name}: model '{compiled.name}' has no parameter '{name}' nor such an "
                              f"initial angle or speed" + _suggest(name, names, "parameters and initial angles/speeds"))
    try:
        state = compiled.state_vector(angles, speeds)
        compiled.parameter_vector(parameters)
    except ValueRuleError as error:
        raise NmsgenError(f"--set {error.name}={error.value:g}: {error.problem}") from None
    except NmsgenError as error:
        raise NmsgenError(f"--set: {error}") from None
    return state, parameters


def _induced(args: argparse.Namespace) -> None:
    from .analyses.induced import induced_accelerations
    from .pipeline import build

    compiled = build(args.spec)
    stem = f"{compiled.name}_induced_accelerations"
    if args.output:
        _check_figure_targets(args.output, stem, args.force)
    state, overrides = _state_and_parameters(compiled, args.set)
    parameters = compiled.parameter_vector(overrides)
    state = compiled.tendon_equilibrium(state, parameters=parameters) if compiled.equilibrium_states else state
    result = induced_accelerations(compiled, state, parameters=parameters)
    width = max(len(k) for k in result.sources()) + 2
    print("joint accelerations (rad/s^2) induced at the state, by source:")
    print(" " * width + "".join(f"{c:>14}" for c in result.coordinates))
    for source, values in list(result.sources().items()) + [("total", result.total)]:
        print(f"{source:<{width}}" + "".join(f"{v:14.4g}" for v in values))
    for muscle, values in result.unit_muscles.items():
        print(f"{'per N of ' + muscle:<{width}}" + "".join(f"{v:14.4g}" for v in values))
    if args.output:
        from .output_files import staged_files
        from .studies.induced_figure import figure_induced

        with staged_files(args.output, "-o", args.force) as directory:
            saved = figure_induced(result, directory, stem, f"{compiled.name}: induced joint accelerations")
        print(Path(args.output) / saved.name)


#: Most angles ``moment-arms --points`` sweeps.
MAX_SWEEP_POINTS = 100_000


def _moment_arms(args: argparse.Namespace) -> None:
    from .analyses.moment_arms import sweep
    from .pipeline import build
    from .studies.moment_arms import figure_sweep

    if not 2 <= args.points <= MAX_SWEEP_POINTS:
        raise NmsgenError(f"--points {args.points}: must be between 2 and {MAX_SWEEP_POINTS}")
    compiled = build(args.spec)
    stem = f"{compiled.name}_{args.muscle}_{args.joint}_moment_arms"
    if args.output:
        _check_figure_targets(args.output, stem, args.force)
    result = sweep(compiled, args.muscle, args.joint, args.points)
    print(f"moment arms (mm) of {args.muscle} as {args.joint} varies (other coordinates at their initial angles):")
    print(f"{args.joint + ' (deg)':>16}" + "".join(f"{'about ' + c:>18}" for c in result.moment_arms))
    for k, angle in enumerate(result.angles):
        print(f"{np.degrees(angle):16.2f}" + "".join(f"{1e3 * arms[k]:18.3f}" for arms in result.moment_arms.values()))
    if args.output:
        from .output_files import staged_files

        with staged_files(args.output, "-o", args.force) as directory:
            saved = figure_sweep(result, directory, stem, f"{args.muscle}: moment arms vs {args.joint}")
        print(Path(args.output) / saved.name)


def _check_figure_targets(directory: str, stem: str, force: bool) -> None:
    """Before any work: nmsgen may write ``<stem>.png`` and ``<stem>.svg`` into ``directory``."""
    from .output_files import check_directory_target, check_file_target

    check_directory_target(directory, "-o", whole_run=False)
    for suffix in ("png", "svg"):
        check_file_target(Path(directory) / f"{stem}.{suffix}", "-o", force)


def parse_knockout(text: str) -> tuple[str, object]:
    """``COMPONENT=VALUE`` from the command line: ``force_velocity=false``, ``tendon=rigid``."""
    from .errors import SpecError
    from .spec import KNOCKOUT_SWITCHES

    if "=" not in text:
        raise SpecError("<command line>", "--knockout", f"expected COMPONENT=VALUE, got '{text}'")
    key, value = (part.strip() for part in text.split("=", 1))
    booleans = {"true": True, "false": False, "on": True, "off": False}
    if key in KNOCKOUT_SWITCHES and KNOCKOUT_SWITCHES[key] == (True, False):
        if value.lower() not in booleans:
            raise SpecError("<command line>", f"--knockout {key}", f"must be true or false, got '{value}'")
        return key, booleans[value.lower()]
    return key, value


def _knockout(args: argparse.Namespace):
    """The spec transform of the --knockout options (``None`` without any) and its description."""
    from .spec import knockout

    changes = dict(parse_knockout(text) for text in args.knockout)
    muscles = tuple(m.strip() for m in args.knockout_muscles.split(",")) if args.knockout_muscles else None
    removed = tuple(args.remove_muscle)
    if not changes and not removed:
        if muscles:
            raise NmsgenError("--knockout-muscles needs --knockout COMPONENT=VALUE")
        return None, ""
    parts = [", ".join(f"{k}={v}" for k, v in changes.items())] if changes else []
    if muscles:
        parts.append(f"in {', '.join(muscles)}")
    if removed:
        parts.append(f"without {', '.join(removed)}")
    return (lambda spec: knockout(spec, changes, muscles, removed)), " ".join(parts)


def _add_knockout_options(command: argparse.ArgumentParser) -> None:
    command.add_argument("--knockout", action="append", default=[], metavar="COMPONENT=VALUE",
                         help="switch a muscle component: force_length=on|off|frozen, force_velocity=true|false, "
                              "passive=..., passive_viscosity=..., tendon=none|rigid")
    command.add_argument("--knockout-muscles", metavar="NAME,NAME", help="only these muscles (default: all)")
    command.add_argument("--remove-muscle", action="append", default=[], metavar="NAME", help="remove a muscle")


def _study(name: str):
    """The registry entry (:class:`nmsgen.studies.registry.Study`) of study ``name``."""
    from .studies.registry import study

    return study(name)


def _add_force_option(command: argparse.ArgumentParser) -> None:
    command.add_argument("--force", action="store_true",
                         help="overwrite outputs nmsgen did not write (or that were edited since)")


def _reproduce(args: argparse.Namespace) -> None:
    from .output_files import check_directory_target, staged_run
    from .studies.options import Knockout
    from .studies.registry import StudyOptionError, check_options

    start = time.perf_counter()
    flags = [flag for flag, given in (("--knockout", args.knockout), ("--knockout-muscles", args.knockout_muscles),
                                      ("--remove-muscle", args.remove_muscle)) if given]
    try:
        check_options(args.study, {"knockout": flags[0]} if flags else {})
        check_options(args.study, {"quick": "--quick"} if args.quick else {})
    except StudyOptionError as error:
        raise NmsgenError(f"{'--quick' if error.option == 'quick' else flags[0]}: {error}") from None
    transform, description = _knockout(args)
    options = {"knockout": Knockout(transform, description)} if transform else {}
    if args.quick:
        options["quick"] = True
    check_directory_target(args.output, "-o", whole_run=True, force=args.force)
    study = _study(args.study)
    with staged_run(args.output, "-o", args.force) as staging:
        report = study.write(study.run(**options), staging)
        relative = Path(report).relative_to(staging)
        text = Path(report).read_text(encoding="utf-8")
    report = Path(args.output) / relative
    print(text)
    print(f"wrote {report} ({time.perf_counter() - start:.1f} s)")


def _import_osim(args: argparse.Namespace) -> None:
    import warnings

    from .osim import import_osim
    from .output_files import check_file_target, write_file

    check_file_target(args.output, "-o", args.force)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        imported = import_osim(args.model, skeleton=args.skeleton, warn=False)
    write_file(args.output, imported.text, "-o", args.force)
    if imported.not_imported:
        print(f"nmsgen: warning: not imported from {args.model} ({len(imported.not_imported)}, listed in the "
              f"spec's header): {_one_line('; '.join(imported.not_imported))}", file=sys.stderr)
    print(args.output)
def _optimize(args: argparse.Namespace) -> None:
    from .optimal import load_problem, replay, solve
    from .optimal.output import check_targets, write
    from .output_files import check_directory_target

    check_directory_target(args.output, "-o", whole_run=False)
    check_targets(args.output, args.force)
    problem = load_problem(args.problem)
    try:
        solution = solve(problem)
    except ModelError as error:
        raise NmsgenError(f"optimize: {error}") from None
    replayed = replay(solution)
    write(solution, replayed, args.output, args.force)
    print(f"{solution.status}: objective {solution.objective:.10g} after {solution.iterations} iterations "
          f"({solution.solve_time:.3f} s solve, {solution.build_time:.3f} s set-up); largest constraint "
          f"violation {solution.max_violation:.2g}; forward simulation drift {replayed.largest:.2g}")
    print(f"wrote solution.csv, controls.csv, solution.json, solution.png to {args.output}")
    if not solution.success:
        raise NmsgenError(f"optimize: IPOPT did not converge ({solution.status}); the files hold its last iterate")


def _sweep_table(args: argparse.Namespace):
    """The parameter table of ``--grid ...`` or ``--samples N --distribution ...`` (syntax only)."""
    from .sweeps import grid_table, parse_distribution, parse_grid, sample_table

    if args.grid and (args.samples is not None or args.distribution):
        raise NmsgenError("--grid: give either --grid or --samples with --distribution, not both")
    if args.grid:
        return grid_table([parse_grid(text) for text in args.grid])
    if args.samples is None:
        if args.distribution:
            raise NmsgenError("--distribution needs --samples N")
        raise NmsgenError("sweep: give --grid NAME=START:STOP:COUNT or --samples N with --distribution")
    return sample_table(args.samples, [parse_distribution(text) for text in args.distribution], args.seed)


def _sweep(args: argparse.Namespace) -> None:
    from .spec import load_spec
    from .sweeps import MEASURES, Sweep, check_sweep, run_sweep
    from .sweeps.engine import require_extra, sweep_model
    from .sweeps.store import check_directory

    require_extra()
    table = _sweep_table(args)
    _check_simulate_options(args)
    if args.chunk_size < 1:
        raise NmsgenError(f"--chunk-size {args.chunk_size}: must be at least 1")
    if args.workers is not None and args.workers < 1:
        raise NmsgenError(f"--workers {args.workers}: must be at least 1")
    if args.workers is not None and args.scheduler:
        raise NmsgenError("--workers: sizes a local cluster; an existing cluster (--scheduler) has its own workers")
    name, _, argument = args.measure.partition(":")
    if name not in MEASURES:
        raise NmsgenError(f"--measure {name}: unknown measure; choose "
                          + "; ".join(f"{key}: {m.description}" for key, m in MEASURES.items()))
    load_spec(args.spec)  # the spec's own errors first, with its file name
    text = Path(args.spec).read_text(encoding="utf-8")
    sweep = Sweep(spec_text=text, spec_file=str(args.spec), table=table, duration=args.duration,
                  output_step=args.output_step, measure=name, argument=argument or None, method=args.method,
                  rtol=args.rtol, atol=args.atol, step=args.step, chunk_size=args.chunk_size)
    compiled = sweep_model(sweep)
    sweep = dataclasses.replace(sweep, inputs=_inputs(compiled, args.input))
    check_sweep(compiled, sweep)
    check_directory(Path(args.output), sweep, args.force)
    result = run_sweep(sweep, args.output, scheduler=args.scheduler, workers=args.workers, force=args.force)
    where = f" on {result.workers} workers" if result.workers else ""
    print(f"wrote {Path(args.output) / 'results.zarr'}: {result.runs} runs, {result.chunks_run} chunks computed"
          f"{where}, {result.chunks_skipped} already complete ({result.seconds:.1f} s)")


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line, ``nmsgen: error: ...`` (exit code 2)."""

    def error(self, message: str):
        self.exit(2, f"nmsgen: error: {_one_line(f'{self.prog}: {message}')} (see {self.prog} --help)\n")


def _one_line(message: str) -> str:
    """``message`` with control characters (a newline in a name given on the command line) escaped."""
    return re.sub(r"[\x00-\x1f\x7f]", lambda match: repr(match.group())[1:-1], message)


def parser() -> argparse.ArgumentParser:
    from .simulate import INTEGRATORS

    main = _Parser(prog="nmsgen", description=__doc__)
    commands = main.add_subparsers(dest="command", required=True)

    derive = commands.add_parser("derive", help="print the derived equations of a spec")
    derive.add_argument("spec")
    derive.add_argument("--latex", action="store_true", help="print M u' = f as LaTeX")
    derive.set_defaults(run=_derive)

    generate = commands.add_parser("generate", help="write the generated module of a spec")
    generate.add_argument("spec")
    generate.add_argument("-o", "--output", default=".", help="directory (default: current)")
    generate.add_argument("--forward-dynamics", default="auto", choices=("auto", "aba", "mass_matrix"),
                          help="u' by the articulated-body algorithm (aba), by M^-1 f (mass_matrix), or by "
                               "model size (auto, the default)")
    _add_force_option(generate)
    generate.set_defaults(run=_generate)

    simulate = commands.add_parser("simulate", help="simulate a spec and write a CSV")
    simulate.add_argument("spec")
    simulate.add_argument("--duration", type=float, required=True, help="s")
    simulate.add_argument("--output-step", type=float, required=True, help="s")
    simulate.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                          help="a parameter (upper_arm.mass=2.5) or an initial coordinate angle/speed "
                               "(elbow.angle=1.2, rad; elbow.speed=0, rad/s; a coordinate of a multi-axis "
                               "joint by its coordinate name)")
    simulate.add_argument("--input", action="append", default=[], metavar="NAME=VALUE|T0:V0,T1:V1",
                          help="an input, constant or piecewise constant (recoil.x=0:-2000,0.01:0)")
    simulate.add_argument("--method", choices=tuple(INTEGRATORS), default="cvodes",
                          help="; ".join(f"{name}: {method.description}" for name, method in INTEGRATORS.items()))
    simulate.add_argument("--rtol", type=float, default=1e-10)
    simulate.add_argument("--atol", type=float, default=1e-10)
    simulate.add_argument("--step", type=float, default=1e-4, help="rk4 step (s)")
    simulate.add_argument("-o", "--output", required=True,
                          help="the output file: NAME.csv, or NAME.sto with --format sto (NAME.mot beside it)")
    simulate.add_argument("--format", choices=TRAJECTORY_FORMATS, default="csv",
                          help="csv: every column with its unit in the header (time[s], elbow.angle[rad], ...); "
                               "sto: OpenSim storage (.sto, states under OpenSim's names) and the coordinates as "
                               ".mot in degrees")
    _add_force_option(simulate)
    _add_knockout_options(simulate)
    simulate.set_defaults(run=_simulate)

    mjcf = commands.add_parser("export-mjcf", help="write the model as MuJoCo MJCF (bodies, hinges, inertias, "
                                                   "sites, muscle paths as tendons)")
    mjcf.add_argument("spec")
    mjcf.add_argument("-o", "--output", required=True, help="the MJCF file (model.xml)")
    _add_force_option(mjcf)
    mjcf.set_defaults(run=_export_mjcf)

    animate = commands.add_parser("animate", help="a run as a stick figure with its muscles coloured by force "
                                                  "(HTML with a time slider, or GIF)")
    animate.add_argument("spec")
    animate.add_argument("run_csv", metavar="RUN.csv", help="the CSV of nmsgen simulate")
    animate.add_argument("-o", "--output", required=True, help="NAME.html or NAME.gif")
    animate.add_argument("--view", default="side",
                         help="side (from +z: the x-y plane, default), front (from +x), top (from +y) or a direction x,y,z")
    animate.add_argument("--fps", type=float, default=25.0, help="frames per second of the playback (default 25)")
    _add_force_option(animate)
    animate.set_defaults(run=_animate)

    induced = commands.add_parser("induced-accelerations",
                                  help="accelerations each muscle, gravity, velocity and input induces at a state")
    induced.add_argument("spec")
    induced.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                         help="a parameter or the state's joint angle/speed (knee.angle=0.3)")
    induced.add_argument("-o", "--output", help="directory for a figure (PNG, SVG)")
    _add_force_option(induced)
    induced.set_defaults(run=_induced)

    arms = commands.add_parser("moment-arms", help="a muscle's moment arms about every axis it crosses, swept over a joint")
    arms.add_argument("spec")
    arms.add_argument("--muscle", required=True)
    arms.add_argument("--joint", required=True, help="the joint coordinate to sweep over its range of motion")
    arms.add_argument("--points", type=int, default=19)
    arms.add_argument("-o", "--output", help="directory for a figure (PNG, SVG)")
    _add_force_option(arms)
    arms.set_defaults(run=_moment_arms)

    importer = commands.add_parser("import-osim", help="write a spec (TOML) from an OpenSim 4.x model file")
    importer.add_argument("model", help="the .osim file")
    importer.add_argument("-o", "--output", required=True, help="the spec file to write")
    importer.add_argument("--skeleton", action="store_true", help="bodies and joints only: leave out muscles and "
                                                                  "other forces")
    _add_force_option(importer)
    importer.set_defaults(run=_import_osim)
    optimize = commands.add_parser("optimize", help="solve an optimal control problem file (direct collocation, IPOPT)")
    optimize.add_argument("problem", help="problem file (TOML)")
    optimize.add_argument("-o", "--output", required=True, help="directory for the solution's files")
    _add_force_option(optimize)
    optimize.set_defaults(run=_optimize)
    from .comparison import command as compare_opensim

    compare = commands.add_parser("compare-opensim", help="compare the model with OpenSim 4.x itself "
                                                          "(accelerations, paths, forces, a simulation)")
    compare_opensim.add_arguments(compare)
    compare.set_defaults(run=compare_opensim.run)
    sweep = commands.add_parser("sweep", help="simulations over a grid or samples of parameters, on Dask, into Zarr")
    sweep.add_argument("spec")
    sweep.add_argument("--grid", action="append", default=[], metavar="NAME=START:STOP:COUNT",
                       help="a parameter's evenly spaced values; several --grid give every combination")
    sweep.add_argument("--samples", type=int, metavar="N", help="N random parameter sets (with --distribution)")
    sweep.add_argument("--distribution", action="append", default=[], metavar="NAME=uniform:LO:HI|normal:MU:SD",
                       help="a parameter's distribution for --samples (independent draws)")
    sweep.add_argument("--seed", type=int, default=0, help="random seed of --samples (default 0)")
    sweep.add_argument("--duration", type=float, required=True, help="s")
    sweep.add_argument("--output-step", type=float, required=True, help="s")
    sweep.add_argument("--input", action="append", default=[], metavar="NAME=VALUE|T0:V0,T1:V1",
                       help="an input for every run, constant or piecewise constant (recoil.x=0:-2000,0.01:0)")
    sweep.add_argument("--measure", default="states", metavar="NAME[:ARGUMENT]",
                       help="what to keep per run: states (default) or excursion:POINT (m)")
    sweep.add_argument("--method", choices=tuple(INTEGRATORS), default="cvodes")
    sweep.add_argument("--rtol", type=float, default=1e-10)
    sweep.add_argument("--atol", type=float, default=1e-10)
    sweep.add_argument("--step", type=float, default=1e-4, help="rk4 step (s)")
    sweep.add_argument("-o", "--output", required=True, help="directory (results.zarr, sweep.json)")
    sweep.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask cluster (default: a local one)")
    sweep.add_argument("--workers", type=int, help="local cluster size (default: the machine's cores)")
    sweep.add_argument("--chunk-size", type=int, default=1000, metavar="K", help="runs per task (default 1000)")
    sweep.add_argument("--force", action="store_true", help="replace another sweep's results in the directory")
    sweep.set_defaults(run=_sweep)

    from .studies.registry import STUDIES

    reproduce = commands.add_parser("reproduce", help="reproduce one of the chapter's studies")
    reproduce.add_argument("study", choices=list(STUDIES),
                           help="; ".join(f"{s.name}: {s.description}" for s in STUDIES.values()))
    reproduce.add_argument("-o", "--output", default="out",
                           help="directory (default: out); replaces an older run there, not other files")
    _add_force_option(reproduce)
    _add_knockout_options(reproduce)
    reproduce.add_argument("--quick", action="store_true", help="a reduced run, for tests (preflex-design)")
    reproduce.set_defaults(run=_reproduce)
    return main


def _exit_on_terminate(signum, frame) -> None:
    """SIGTERM as an ordinary exit, so that temporary outputs are cleaned up (kill -9 cannot be)."""
    sys.exit(128 + signum)


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _exit_on_terminate) if in_main_thread else None
    try:
        status = args.run(args) or 0   # a command returns None, or an exit code (compare-opensim: 1 = fails)
    except NmsgenError as error:
        print(f"nmsgen: error: {_one_line(str(error))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output was piped into a program that stopped reading (head)
        sys.stderr.close()
        return 0
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)
    return status


if __name__ == "__main__":
    sys.exit(main())
