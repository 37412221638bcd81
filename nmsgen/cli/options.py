"""What the commands share: option parsing (assignments, inputs, initial states, knockouts), output
target checks, and one-line error reporting."""
from __future__ import annotations

import argparse
import difflib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..errors import NmsgenError, ValueRuleError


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


def check_simulate_options(args: argparse.Namespace) -> None:
    """The numeric options, before anything is derived (the simulation checks sizes again)."""
    from ..simulate import MAX_OUTPUT_VALUES, MAX_RK4_STEPS, MIN_RTOL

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


def parse_inputs(compiled, texts: list[str]) -> dict:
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


def state_and_parameters(compiled, assignments: list[str]):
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


def check_figure_targets(directory: str, stem: str, force: bool) -> None:
    """Before any work: nmsgen may write ``<stem>.png`` and ``<stem>.svg`` into ``directory``."""
    from ..output_files import check_directory_target, check_file_target

    check_directory_target(directory, "-o", whole_run=False)
    for suffix in ("png", "svg"):
        check_file_target(Path(directory) / f"{stem}.{suffix}", "-o", force)


def parse_knockout(text: str) -> tuple[str, object]:
    """``COMPONENT=VALUE`` from the command line: ``force_velocity=false``, ``tendon=rigid``."""
    from ..errors import SpecError
    from ..spec import KNOCKOUT_SWITCHES

    if "=" not in text:
        raise SpecError("<command line>", "--knockout", f"expected COMPONENT=VALUE, got '{text}'")
    key, value = (part.strip() for part in text.split("=", 1))
    booleans = {"true": True, "false": False, "on": True, "off": False}
    if key in KNOCKOUT_SWITCHES and KNOCKOUT_SWITCHES[key] == (True, False):
        if value.lower() not in booleans:
            raise SpecError("<command line>", f"--knockout {key}", f"must be true or false, got '{value}'")
        return key, booleans[value.lower()]
    return key, value


def knockout_transform(args: argparse.Namespace):
    """The spec transform of the --knockout options (``None`` without any) and its description."""
    from ..spec import knockout

    changes: dict[str, object] = {}
    for text in args.knockout:
        key, value = parse_knockout(text)
        if key in changes:
            raise NmsgenError(f"--knockout {key}: given twice; give each component once")
        changes[key] = value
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


def add_knockout_options(command: argparse.ArgumentParser) -> None:
    command.add_argument("--knockout", action="append", default=[], metavar="COMPONENT=VALUE",
                         help="switch a muscle component: force_length=on|off|frozen, force_velocity=true|false, "
                              "passive=..., passive_viscosity=..., tendon=none|rigid")
    command.add_argument("--knockout-muscles", metavar="NAME,NAME", help="only these muscles (default: all)")
    command.add_argument("--remove-muscle", action="append", default=[], metavar="NAME", help="remove a muscle")


def add_force_option(command: argparse.ArgumentParser) -> None:
    command.add_argument("--force", action="store_true",
                         help="overwrite outputs nmsgen did not write (or that were edited since)")


class Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line, ``nmsgen: error: ...`` (exit code 2)."""

    def error(self, message: str):
        where = "" if self.prog == "nmsgen" else f"{self.prog}: "   # a command's parser names the command
        self.exit(2, f"nmsgen: error: {one_line(where + message)} (see {self.prog} --help)\n")


def one_line(message: str) -> str:
    """``message`` with control characters (a newline in a name given on the command line) escaped."""
    return re.sub(r"[\x00-\x1f\x7f]", lambda match: repr(match.group())[1:-1], message)


@dataclass(frozen=True, kw_only=True)
class Command:
    """A command of ``nmsgen``: its ``name``, its one-line ``help`` (listed by ``nmsgen --help``) and
    ``arguments(parser)``, which adds its options and ``run`` to its parser. ``arguments`` runs only
    for the command given on the command line, so that what it imports (CasADi, SymPy, the studies)
    is not loaded for another command or for ``nmsgen --help``."""

    name: str
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
