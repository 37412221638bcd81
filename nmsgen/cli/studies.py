"""``nmsgen reproduce``: one of the chapter's studies, run and written."""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..errors import NmsgenError
from .options import add_force_option, add_knockout_options, knockout_transform


def _study(name: str):
    """The registry entry (:class:`nmsgen.studies.registry.Study`) of study ``name``."""
    from ..studies.registry import study

    return study(name)


def _reproduce(args: argparse.Namespace) -> None:
    from ..output_files import check_directory_target, staged_run
    from ..studies.options import Knockout
    from ..studies.registry import StudyOptionError, check_options

    start = time.perf_counter()
    flags = [flag for flag, given in (("--knockout", args.knockout), ("--knockout-muscles", args.knockout_muscles),
                                      ("--remove-muscle", args.remove_muscle)) if given]
    try:
        check_options(args.study, {"knockout": flags[0]} if flags else {})
        check_options(args.study, {"quick": "--quick"} if args.quick else {})
    except StudyOptionError as error:
        raise NmsgenError(f"{'--quick' if error.option == 'quick' else flags[0]}: {error}") from None
    transform, description = knockout_transform(args)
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


def add_commands(commands) -> None:
    """Add this module's commands to ``commands`` (the subparsers of ``nmsgen``)."""
    from ..studies.registry import STUDIES

    reproduce = commands.add_parser("reproduce", help="reproduce one of the chapter's studies")
    reproduce.add_argument("study", choices=list(STUDIES),
                           help="; ".join(f"{s.name}: {s.description}" for s in STUDIES.values()))
    reproduce.add_argument("-o", "--output", default="out",
                           help="directory (default: out); replaces an older run there, not other files")
    add_force_option(reproduce)
    add_knockout_options(reproduce)
    reproduce.add_argument("--quick", action="store_true", help="a reduced run, for tests (preflex-design)")
    reproduce.set_defaults(run=_reproduce)
