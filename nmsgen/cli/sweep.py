"""``nmsgen sweep``: simulations over a parameter grid or samples, on Dask, into Zarr."""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from ..errors import NmsgenError
from .options import check_simulate_options, parse_inputs


def _sweep_table(args: argparse.Namespace):
    """The parameter table of ``--grid ...`` or ``--samples N --distribution ...`` (syntax only)."""
    from ..sweeps import grid_table, parse_distribution, parse_grid, sample_table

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
    from ..spec import load_spec
    from ..sweeps import MEASURES, Sweep, check_sweep, run_sweep
    from ..sweeps.engine import require_extra, sweep_model
    from ..sweeps.store import check_directory

    require_extra()
    table = _sweep_table(args)
    check_simulate_options(args)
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
    sweep = dataclasses.replace(sweep, inputs=parse_inputs(compiled, args.input))
    check_sweep(compiled, sweep)
    check_directory(Path(args.output), sweep, args.force)
    result = run_sweep(sweep, args.output, scheduler=args.scheduler, workers=args.workers, force=args.force)
    where = f" on {result.workers} workers" if result.workers else ""
    print(f"wrote {Path(args.output) / 'results.zarr'}: {result.runs} runs, {result.chunks_run} chunks computed"
          f"{where}, {result.chunks_skipped} already complete ({result.seconds:.1f} s)")


def add_commands(commands) -> None:
    """Add this module's commands to ``commands`` (the subparsers of ``nmsgen``)."""
    from ..simulate import INTEGRATORS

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
