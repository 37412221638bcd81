"""The ``nmsgen`` command line: derive, generate, simulate, reproduce."""
from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from .errors import NmsgenError, ValueRuleError


def _derive(args: argparse.Namespace) -> None:
    from .symbolic_model import load

    model = load(args.spec)
    if args.latex:
        print(model.equations_latex())
        return
    print(f"model {model.name}: coordinates {', '.join(model.joint_names)}")
    print(f"inputs: {', '.join(model.input_names)}")
    print("parameters: " + ", ".join(f"{p.name}={p.default:g}" for p in model.parameters))
    print("\nM(q) u' = f(q, u, r) with")
    n = len(model.coordinates)
    for i in range(n):
        for j in range(i, n):
            print(f"M[{i},{j}] = {model.mass_matrix[i, j]}")
    for i in range(n):
        print(f"f[{i}] = {model.forcing[i]}")


def _generate(args: argparse.Namespace) -> None:
    from .codegen import write_module
    from .symbolic_model import load

    path = write_module(load(args.spec), args.output)
    print(path)


def _assignment(text: str) -> tuple[str, str]:
    if "=" not in text:
        raise NmsgenError(f"expected NAME=VALUE, got '{text}'")
    name, value = text.split("=", 1)
    return name.strip(), value.strip()


def _number(name: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise NmsgenError(f"{name}: '{text}' is not a number") from None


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


def _simulate(args: argparse.Namespace) -> None:
    from .simulate import simulate
    from .spec import load_spec
    from .symbolic_model import derive

    spec = load_spec(args.spec)
    transform, _ = _knockout(args)
    compiled = derive(transform(spec) if transform else spec).compile()
    start, parameters = _state_and_parameters(compiled, args.set)
    try:
        compiled.parameter_vector(parameters)
    except NmsgenError as error:
        raise NmsgenError(f"--set: {error}") from None
    inputs = {}
    for text in args.input:
        name, value = _assignment(text)
        try:
            compiled.input_index(name)
        except NmsgenError as error:
            raise NmsgenError(f"--input {text}: {error}") from None
        inputs[name] = _schedule(name, value)
    trajectory = simulate(
        compiled, args.duration, args.output_step, x0=start,
        inputs=inputs, parameters=parameters, method=args.method,
        rtol=args.rtol, atol=args.atol, step=args.step,
    )
    paths = {name: trajectory.point_path(name) for name in compiled.points}
    header = ["time"] + list(compiled.state_names)
    for name in compiled.points:
        header += [f"{name}.{axis}" for axis in "xyz"[:paths[name].shape[1]]]
    output = Path(args.output)
    output.parent.mkdir(parents=True, exist_ok=True)
    with output.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for k, t in enumerate(trajectory.time):
            row = [t] + list(trajectory.states[k])
            for name in compiled.points:
                row += list(paths[name][k])
            writer.writerow([f"{v:.12g}" for v in row])
    print(f"wrote {len(trajectory.time)} rows to {output}")


def _state_and_parameters(compiled, assignments: list[str]):
    """--set NAME=VALUE: a parameter, or an initial joint angle/speed (``joint.angle``, ``joint.speed``)."""
    parameters, angles, speeds = {}, {}, {}
    for text in assignments:
        name, value = _assignment(text)
        number = _number(name, value)
        owner, _, quantity = name.rpartition(".")
        if owner in compiled.coordinates and quantity == "angle":
            angles[owner] = number
        elif owner in compiled.coordinates and quantity == "speed":
            speeds[owner] = number
        else:
            parameters[name] = number
    try:
        state = compiled.state_vector(angles, speeds)
        compiled.parameter_vector(parameters)
    except ValueRuleError as error:
        raise NmsgenError(f"--set {error.name}={error.value:g}: {error.problem}") from None
    return state, parameters


def _induced(args: argparse.Namespace) -> None:
    from .induced import induced_accelerations
    from .symbolic_model import load

    compiled = load(args.spec).compile()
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
        from .studies.figures import pyplot, save

        plt = pyplot()
        fig, axis = plt.subplots(figsize=(7, 4))
        sources = result.sources()
        index = np.arange(len(result.coordinates))
        width_bar = 0.8 / len(sources)
        for k, (source, values) in enumerate(sources.items()):
            axis.bar(index + k * width_bar, values, width_bar, label=source)
        axis.set_xticks(index + 0.4 - width_bar / 2, result.coordinates)
        axis.set_ylabel("induced joint acceleration (rad/s²)")
        axis.axhline(0, color="k", lw=0.8)
        axis.legend(fontsize=8)
        directory = Path(args.output)
        directory.mkdir(parents=True, exist_ok=True)
        print(save(fig, directory, f"{compiled.name}_induced_accelerations"))


def _moment_arms(args: argparse.Namespace) -> None:
    from .studies.moment_arms import figure_sweep, sweep
    from .symbolic_model import load

    compiled = load(args.spec).compile()
    result = sweep(compiled, args.muscle, args.joint, args.points)
    print(f"moment arms (mm) of {args.muscle} as {args.joint} varies (other coordinates at their initial angles):")
    print(f"{args.joint + ' (deg)':>16}" + "".join(f"{'about ' + c:>18}" for c in result.moment_arms))
    for k, angle in enumerate(result.angles):
        print(f"{np.degrees(angle):16.2f}" + "".join(f"{1e3 * arms[k]:18.3f}" for arms in result.moment_arms.values()))
    if args.output:
        directory = Path(args.output)
        directory.mkdir(parents=True, exist_ok=True)
        print(figure_sweep(result, directory, f"{compiled.name}_{args.muscle}_{args.joint}_moment_arms",
                           f"{args.muscle}: moment arms vs {args.joint}"))


def _knockout(args: argparse.Namespace):
    """The spec transform of the --knockout options (``None`` without any) and its description."""
    from .spec import knockout, parse_knockout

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


def _reproduce(args: argparse.Namespace) -> None:
    start = time.perf_counter()
    if args.study == "zajac-gordon":
        from .studies.zajac_gordon import reproduce

        report = reproduce(args.output)
    elif args.study == "preflex":
        from .studies.preflex_output import reproduce

        transform, description = _knockout(args)
        report = reproduce(args.output, transform, description)
    elif args.study == "moment-arms":
        from .studies.moment_arms import reproduce

        report = reproduce(args.output)
    elif args.study == "muscle":
        from .studies.muscle import reproduce

        report = reproduce(args.output)
    else:  # argparse restricts the choices
        raise NmsgenError(f"unknown study '{args.study}'")
    print(report.read_text(encoding="utf-8"))
    print(f"wrote {report} ({time.perf_counter() - start:.1f} s)")


def parser() -> argparse.ArgumentParser:
    main = argparse.ArgumentParser(prog="nmsgen", description=__doc__)
    commands = main.add_subparsers(dest="command", required=True)

    derive = commands.add_parser("derive", help="print the derived equations of a spec")
    derive.add_argument("spec")
    derive.add_argument("--latex", action="store_true", help="print M u' = f as LaTeX")
    derive.set_defaults(run=_derive)

    generate = commands.add_parser("generate", help="write the generated module of a spec")
    generate.add_argument("spec")
    generate.add_argument("-o", "--output", default=".", help="directory (default: current)")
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
    simulate.add_argument("--method", choices=("cvodes", "rk4"), default="cvodes")
    simulate.add_argument("--rtol", type=float, default=1e-10)
    simulate.add_argument("--atol", type=float, default=1e-10)
    simulate.add_argument("--step", type=float, default=1e-4, help="rk4 step (s)")
    simulate.add_argument("-o", "--output", required=True, help="CSV file")
    _add_knockout_options(simulate)
    simulate.set_defaults(run=_simulate)

    induced = commands.add_parser("induced-accelerations",
                                  help="accelerations each muscle, gravity, velocity and input induces at a state")
    induced.add_argument("spec")
    induced.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                         help="a parameter or the state's joint angle/speed (knee.angle=0.3)")
    induced.add_argument("-o", "--output", help="directory for a figure (PNG, SVG)")
    induced.set_defaults(run=_induced)

    arms = commands.add_parser("moment-arms", help="a muscle's moment arms about every axis it crosses, swept over a joint")
    arms.add_argument("spec")
    arms.add_argument("--muscle", required=True)
    arms.add_argument("--joint", required=True, help="the joint coordinate to sweep over its range of motion")
    arms.add_argument("--points", type=int, default=19)
    arms.add_argument("-o", "--output", help="directory for a figure (PNG, SVG)")
    arms.set_defaults(run=_moment_arms)

    reproduce = commands.add_parser("reproduce", help="reproduce one of the chapter's studies")
    reproduce.add_argument("study", choices=("preflex", "zajac-gordon", "muscle", "moment-arms"))
    reproduce.add_argument("-o", "--output", default="out", help="directory (default: out)")
    _add_knockout_options(reproduce)
    reproduce.set_defaults(run=_reproduce)
    return main


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        args.run(args)
    except NmsgenError as error:
        print(f"nmsgen: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output was piped into a program that stopped reading (head)
        sys.stderr.close()
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
