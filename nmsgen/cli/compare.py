"""``nmsgen compare-opensim MODEL.osim``: the command's options and its run (exit 0 all pass, 1 a
comparison fails; bad input is an :class:`~nmsgen.errors.NmsgenError`, exit 2)."""
from __future__ import annotations

import argparse
import math
import warnings
from functools import partial

from ..errors import NmsgenError
from .options import Command

MAX_STATES = 1000
MAX_DURATION = 100.0       # s
DEFAULT_TIMEOUT = 1800.0   # s: OpenSim's side of the published gait model takes ~10 s


def _compare_arguments(command: argparse.ArgumentParser) -> None:
    """The options of ``nmsgen compare-opensim``."""
    command.add_argument("model", help="the OpenSim 4.x model file (.osim)")
    command.add_argument("--spec", metavar="SPEC.toml", help="the spec to compare (default: the model imported as import-osim does)")
    command.add_argument("--opensim-python", metavar="PATH", help="an OpenSim 4.x Python (default: $NMSGEN_OPENSIM_PYTHON)")
    command.add_argument("--states", type=int, default=10, metavar="N", help="random states compared (default 10)")
    command.add_argument("--seed", type=int, default=0, metavar="S", help="random seed of the states (default 0)")
    command.add_argument("--duration", type=float, default=0.5, metavar="T", help="forward simulation, s (default 0.5)")
    command.add_argument("--set", action="append", default=[], metavar="COORDINATE.angle|position|speed=VALUE",
                         help="an initial coordinate value (rad or m) or speed of the simulation, instead of the spec's")
    command.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="SECONDS",
                         help=f"s for OpenSim's side (default {DEFAULT_TIMEOUT:g})")
    command.add_argument("-o", "--output", metavar="REPORT.md", help="the Markdown report to write (default: print it)")
    command.add_argument("--force", action="store_true", help="overwrite a file nmsgen did not write")
    command.set_defaults(run=run)


def _check_options(args: argparse.Namespace) -> None:
    if not 1 <= args.states <= MAX_STATES:
        raise NmsgenError(f"--states {args.states}: must be between 1 and {MAX_STATES}")
    if args.seed < 0:
        raise NmsgenError(f"--seed {args.seed}: must be ≥ 0")
    if not (math.isfinite(args.duration) and 0 < args.duration <= MAX_DURATION):
        raise NmsgenError(f"--duration {args.duration:g}: must be a number in (0, {MAX_DURATION:g}] s")
    if not (math.isfinite(args.timeout) and args.timeout > 0):
        raise NmsgenError(f"--timeout {args.timeout:g}: must be a finite positive number of seconds")


def _initial(texts: list[str]) -> dict[str, float]:
    """--set NAME=VALUE pairs, each name once, finite numbers (the names are checked after the build)."""
    initial = {}
    for text in texts:
        name, equals, value = text.partition("=")
        if not equals or not name:
            raise NmsgenError(f"--set {text}: expected COORDINATE.angle=VALUE (or .position, .speed)")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not math.isfinite(number):
            raise NmsgenError(f"--set {name}: {value!r} is not a finite number")
        if name in initial:
            raise NmsgenError(f"--set {name}: given twice; give each name once")
        initial[name] = number
    return initial


def _spec(args: argparse.Namespace):
    from ..osim import import_osim
    from ..spec import load_spec, parse_spec

    if args.spec:
        return load_spec(args.spec), args.spec, ()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        imported = import_osim(args.model, warn=False)
    notes = tuple(f"not imported: {item}" for item in imported.not_imported)
    return parse_spec(imported.text, args.model), f"{args.model} imported (as `nmsgen import-osim` does)", notes


def run(args: argparse.Namespace) -> int:
    """Compare, print the summary (or the report without -o), write the report; 0 if all pass."""
    from ..comparison.opensim import compare_with_opensim
    from ..comparison.peer import opensim_python, run_opensim_side
    from ..comparison.report import report_text, summary_lines
    from ..output_files import check_file_target, write_file

    _check_options(args)
    initial = _initial(args.set)
    python, label = opensim_python(args.opensim_python)
    if args.output:
        check_file_target(args.output, "-o", args.force)
    spec, spec_label, notes = _spec(args)
    comparison = compare_with_opensim(args.model, spec, partial(run_opensim_side, python, label, timeout=args.timeout),
                                      states=args.states, seed=args.seed, duration=args.duration,
                                      spec_label=spec_label, notes=notes, initial=initial)
    text = report_text(comparison)
    if args.output:
        write_file(args.output, text, "-o", args.force)
        print("\n".join(summary_lines(comparison)))
        print(f"wrote {args.output}")
    else:
        print(text)
    return 0 if comparison.passed else 1


#: This module's commands, in the order of ``nmsgen --help``.
COMMANDS = (
    Command(name="compare-opensim", help="compare the model with OpenSim 4.x itself (accelerations, paths, forces, "
                                         "a simulation)", arguments=_compare_arguments),
)
