"""``nmsgen induced-accelerations`` and ``moment-arms``: analyses of a model at a state, printed and drawn."""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..errors import NmsgenError
from .options import add_force_option, check_figure_targets, state_and_parameters


def _induced(args: argparse.Namespace) -> None:
    from ..analyses.induced import induced_accelerations
    from ..pipeline import build

    compiled = build(args.spec)
    stem = f"{compiled.name}_induced_accelerations"
    if args.output:
        check_figure_targets(args.output, stem, args.force)
    state, overrides = state_and_parameters(compiled, args.set)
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
        from ..output_files import staged_files
        from ..studies.induced_figure import figure_induced

        with staged_files(args.output, "-o", args.force) as directory:
            saved = figure_induced(result, directory, stem, f"{compiled.name}: induced joint accelerations")
        print(Path(args.output) / saved.name)


#: Most angles ``moment-arms --points`` sweeps.
MAX_SWEEP_POINTS = 100_000


def _moment_arms(args: argparse.Namespace) -> None:
    from ..analyses.moment_arms import sweep
    from ..pipeline import build
    from ..studies.moment_arms import figure_sweep

    if not 2 <= args.points <= MAX_SWEEP_POINTS:
        raise NmsgenError(f"--points {args.points}: must be between 2 and {MAX_SWEEP_POINTS}")
    compiled = build(args.spec)
    stem = f"{compiled.name}_{args.muscle}_{args.joint}_moment_arms"
    if args.output:
        check_figure_targets(args.output, stem, args.force)
    result = sweep(compiled, args.muscle, args.joint, args.points)
    print(f"moment arms (mm) of {args.muscle} as {args.joint} varies (other coordinates at their initial angles):")
    print(f"{args.joint + ' (deg)':>16}" + "".join(f"{'about ' + c:>18}" for c in result.moment_arms))
    for k, angle in enumerate(result.angles):
        print(f"{np.degrees(angle):16.2f}" + "".join(f"{1e3 * arms[k]:18.3f}" for arms in result.moment_arms.values()))
    if args.output:
        from ..output_files import staged_files

        with staged_files(args.output, "-o", args.force) as directory:
            saved = figure_sweep(result, directory, stem, f"{args.muscle}: moment arms vs {args.joint}")
        print(Path(args.output) / saved.name)


def add_commands(commands) -> None:
    """Add this module's commands to ``commands`` (the subparsers of ``nmsgen``)."""
    induced = commands.add_parser("induced-accelerations",
                                  help="accelerations each muscle, gravity, velocity and input induces at a state")
    induced.add_argument("spec")
    induced.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                         help="a parameter or the state's joint angle/speed (knee.angle=0.3)")
    induced.add_argument("-o", "--output", help="directory for a figure (PNG, SVG)")
    add_force_option(induced)
    induced.set_defaults(run=_induced)

    arms = commands.add_parser("moment-arms", help="a muscle's moment arms about every axis it crosses, swept over a joint")
    arms.add_argument("spec")
    arms.add_argument("--muscle", required=True)
    arms.add_argument("--joint", required=True, help="the joint coordinate to sweep over its range of motion")
    arms.add_argument("--points", type=int, default=19)
    arms.add_argument("-o", "--output", help="directory for a figure (PNG, SVG)")
    add_force_option(arms)
    arms.set_defaults(run=_moment_arms)
