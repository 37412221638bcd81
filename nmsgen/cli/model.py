"""``nmsgen derive`` and ``nmsgen generate``: a spec's equations, printed or written as a module."""
from __future__ import annotations

import argparse

from .options import add_force_option


def _derive(args: argparse.Namespace) -> None:
    from ..symbolic import load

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
    from ..codegen import write_module
    from ..output_files import check_directory_target
    from ..symbolic import load

    check_directory_target(args.output, "-o", whole_run=False)
    path = write_module(load(args.spec), args.output, force=args.force, forward_dynamics=args.forward_dynamics)
    print(path)


def add_commands(commands) -> None:
    """Add this module's commands to ``commands`` (the subparsers of ``nmsgen``)."""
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
    add_force_option(generate)
    generate.set_defaults(run=_generate)
