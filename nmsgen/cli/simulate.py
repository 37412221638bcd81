"""``nmsgen simulate``, ``export-mjcf`` and ``animate``: a run to CSV/OpenSim files, the model for
MuJoCo, a run as a stick figure."""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ..errors import ModelError, NmsgenError
from .options import (
    Command,
    add_force_option,
    add_knockout_options,
    check_simulate_options,
    knockout_transform,
    parse_inputs,
    state_and_parameters,
)


def _simulate(args: argparse.Namespace) -> None:
    from ..output_files import write_file
    from ..pipeline import build
    from ..simulate import simulate, trajectory_warnings
    from ..spec import load_spec

    check_simulate_options(args)
    outputs = _trajectory_targets(args.output, args.format, args.force)
    spec = load_spec(args.spec)
    transform, _ = knockout_transform(args)
    spec = transform(spec) if transform else spec
    compiled = build(spec)
    start, parameters = state_and_parameters(compiled, args.set)
    inputs = parse_inputs(compiled, args.input)
    for line in _late_switches(inputs, args.duration):
        print(f"nmsgen: warning: {line}", file=sys.stderr)
    try:
        if spec.reflexes:  # delayed feedback: the delayed RK4 with an exact history (nmsgen.delayed)
            from ..delayed import simulate_with_reflexes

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
    from ..output_files import check_file_target

    suffix = Path(output).suffix.lower()
    if file_format == "sto" and suffix != ".sto":
        raise NmsgenError(f"-o {output}: --format sto writes NAME.sto (and NAME.mot); give -o NAME.sto")
    if file_format == "csv" and suffix in (".sto", ".mot"):
        raise NmsgenError(f"-o {output}: a CSV file named {suffix}; add --format sto for OpenSim storage")
    paths = [Path(output)] + ([Path(output).with_suffix(".mot")] if file_format == "sto" else [])
    return [check_file_target(path, "-o", force) for path in paths]


def _trajectory_files(spec, trajectory, file_format: str, outputs: list[Path]) -> dict[Path, str]:
    """The text of each output file of ``simulate``."""
    from ..exporters.csv_file import csv_text
    from ..exporters.opensim_storage import mot_text, sto_text
    from ..exporters.table import trajectory_columns

    columns = trajectory_columns(trajectory)
    model = trajectory.model
    if file_format == "csv":
        return {outputs[0]: csv_text(columns)}
    joints = {c.name: joint.name for joint in spec.joints for c in joint.coordinates}
    return {outputs[0]: sto_text(model.name, columns, joints, tuple(model.muscles), model.state_names),
            outputs[1]: mot_text(model.name, columns, model.coordinates)}


def _export_mjcf(args: argparse.Namespace) -> None:
    from ..exporters.mjcf import mjcf_text
    from ..output_files import check_file_target, write_file
    from ..spec import load_spec
    from ..symbolic import derive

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


def _late_switches(inputs: dict, duration: float) -> list[str]:
    """One line per --input schedule with a switch at or after the end of the run (it has no effect:
    a typo in the time, or the wrong unit, ms for s)."""
    lines = []
    for name, schedule in inputs.items():
        late = [t for t, _ in schedule if t >= duration] if isinstance(schedule, list) else []
        if late:
            lines.append(f"--input {name}: its switch at {late[0]:g} s is at or after the end of the run "
                         f"({duration:g} s) and has no effect")
    return lines


def _animate(args: argparse.Namespace) -> None:
    import numpy as np

    from ..exporters.animation import check_frames, gif_bytes, html_text, view_direction
    from ..exporters.csv_file import read_table
    from ..exporters.stick_figure import figure_spec, stick_figure
    from ..output_files import check_file_target, write_file
    from ..pipeline import build
    from ..spec import load_spec
    from ..units import coordinate_units, header_unit, state_unit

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


def _simulate_arguments(simulate: argparse.ArgumentParser) -> None:
    """The options of ``nmsgen simulate``."""
    from ..simulate import INTEGRATORS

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
    add_force_option(simulate)
    add_knockout_options(simulate)
    simulate.set_defaults(run=_simulate)


def _export_mjcf_arguments(mjcf: argparse.ArgumentParser) -> None:
    """The options of ``nmsgen export-mjcf``."""
    mjcf.add_argument("spec")
    mjcf.add_argument("-o", "--output", required=True, help="the MJCF file (model.xml)")
    add_force_option(mjcf)
    mjcf.set_defaults(run=_export_mjcf)


def _animate_arguments(animate: argparse.ArgumentParser) -> None:
    """The options of ``nmsgen animate``."""
    animate.add_argument("spec")
    animate.add_argument("run_csv", metavar="RUN.csv", help="the CSV of nmsgen simulate")
    animate.add_argument("-o", "--output", required=True, help="NAME.html or NAME.gif")
    animate.add_argument("--view", default="side",
                         help="side (from +z: the x-y plane, default), front (from +x), top (from +y) or a direction x,y,z")
    animate.add_argument("--fps", type=float, default=25.0, help="frames per second of the playback (default 25)")
    add_force_option(animate)
    animate.set_defaults(run=_animate)


#: This module's commands, in the order of ``nmsgen --help``.
COMMANDS = (
    Command(name="simulate", help="simulate a spec and write a CSV",
            arguments=_simulate_arguments),
    Command(name="export-mjcf", help="write the model as MuJoCo MJCF (bodies, hinges, inertias, "
                                     "sites, muscle paths as tendons)",
            arguments=_export_mjcf_arguments),
    Command(name="animate", help="a run as a stick figure with its muscles coloured by force "
                                 "(HTML with a time slider, or GIF)",
            arguments=_animate_arguments),
)
