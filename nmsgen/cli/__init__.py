"""The ``nmsgen`` command line: derive, generate, simulate, optimize, reproduce."""
from __future__ import annotations

import argparse
import signal
import sys
import threading
from typing import Sequence

from ..errors import NmsgenError
from ..version import __version__
from . import analyses, compare, model, optimize, osim, simulate, studies, sweep
from .options import Parser, one_line, parse_knockout

__all__ = ["main", "parse_knockout", "parser"]


#: The command modules, in the order of ``nmsgen --help``.
GROUPS = (model, simulate, analyses, osim, compare, optimize, sweep, studies)


def parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of ``nmsgen``: every command listed, with the options of ``command`` only (of
    every command when ``None``), so that parsing one command imports what that command needs."""
    main = Parser(prog="nmsgen", description=__doc__)
    main.add_argument("--version", action="version", version=f"nmsgen {__version__}")
    commands = main.add_subparsers(dest="command", required=True)
    for group in GROUPS:
        for entry in group.COMMANDS:
            subparser = commands.add_parser(entry.name, help=entry.help)
            if command is None or command == entry.name:
                entry.arguments(subparser)
    return main


def _command_word(argv: Sequence[str]) -> str:
    """The command named by ``argv`` (its first word that is not an option; '' if none): the only
    one whose options need building, since ``nmsgen`` itself takes no option but --help."""
    return next((word for word in argv if not word.startswith("-")), "")


def _exit_on_terminate(signum, frame) -> None:
    """SIGTERM as an ordinary exit, so that temporary outputs are cleaned up (kill -9 cannot be)."""
    sys.exit(128 + signum)


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser(_command_word(argv)).parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _exit_on_terminate) if in_main_thread else None
    try:
        status = args.run(args) or 0   # a command returns None, or an exit code (compare-opensim: 1 = fails)
    except NmsgenError as error:
        print(f"nmsgen: error: {one_line(str(error))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output was piped into a program that stopped reading (head)
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:  # Ctrl-C: outputs are atomic or staged, so nothing partial is left
        print("nmsgen: interrupted", file=sys.stderr)
        return 130
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)
    return status

