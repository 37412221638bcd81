"""``nmsgen import-osim``: a spec (TOML) from an OpenSim model file."""
from __future__ import annotations

import argparse
import sys

from .options import Command, add_force_option, one_line


def _import_osim(args: argparse.Namespace) -> None:
    import warnings

    from ..osim import import_osim
    from ..output_files import check_file_target, write_file

    check_file_target(args.output, "-o", args.force)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        imported = import_osim(args.model, skeleton=args.skeleton, warn=False)
    write_file(args.output, imported.text, "-o", args.force)
    if imported.not_imported:
        print(f"nmsgen: warning: not imported from {args.model} ({len(imported.not_imported)}, listed in the "
              f"spec's header): {one_line('; '.join(imported.not_imported))}", file=sys.stderr)
    _check_it_loads(imported.text, args.model, args.output)
    print(args.output)


def _check_it_loads(text: str, model: str, output: str) -> None:
    """The written spec validates, or one error saying so (it is kept, to be edited)."""
    from ..errors import NmsgenError, SpecError
    from ..spec import parse_spec

    try:
        parse_spec(text, output)
    except SpecError as error:
        raise NmsgenError(f"{error} (the spec is written but does not load: correct the element its table's "
                          f"source names in {model}, or edit {output})") from None


def _import_osim_arguments(importer: argparse.ArgumentParser) -> None:
    """The options of ``nmsgen import-osim``."""
    importer.add_argument("model", help="the .osim file")
    importer.add_argument("-o", "--output", required=True, help="the spec file to write")
    importer.add_argument("--skeleton", action="store_true", help="bodies and joints only: leave out muscles and "
                                                                  "other forces")
    add_force_option(importer)
    importer.set_defaults(run=_import_osim)


#: This module's commands, in the order of ``nmsgen --help``.
COMMANDS = (
    Command(name="import-osim", help="write a spec (TOML) from an OpenSim 4.x model file",
            arguments=_import_osim_arguments),
)
