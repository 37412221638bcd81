"""``nmsgen optimize``: an optimal control problem file solved, its solution written."""
from __future__ import annotations

import argparse

from ..errors import ModelError, NmsgenError
from .options import add_force_option


def _optimize(args: argparse.Namespace) -> None:
    from ..optimal import load_problem, replay, solve
    from ..optimal.output import check_targets, write
    from ..output_files import check_directory_target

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


def add_commands(commands) -> None:
    """Add this module's commands to ``commands`` (the subparsers of ``nmsgen``)."""
    optimize = commands.add_parser("optimize", help="solve an optimal control problem file (direct collocation, IPOPT)")
    optimize.add_argument("problem", help="problem file (TOML)")
    optimize.add_argument("-o", "--output", required=True, help="directory for the solution's files")
    add_force_option(optimize)
    optimize.set_defaults(run=_optimize)
