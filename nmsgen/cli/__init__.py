"""The ``nmsgen`` command line: derive, generate, simulate, optimize, reproduce."""
from __future__ import annotations

import argparse
import signal
import sys
import threading
from typing import Sequence

from ..errors import NmsgenError
from . import analyses, model, optimize, osim, simulate, studies, sweep
from .options import Parser, one_line, parse_knockout

__all__ = ["main", "parse_knockout", "parser"]


def parser() -> argparse.ArgumentParser:
    main = Parser(prog="nmsgen", description=__doc__)
    commands = main.add_subparsers(dest="command", required=True)
    for group in (model, simulate, analyses, osim, optimize, sweep, studies):  # the order of --help
        group.add_commands(commands)
    return main


def _exit_on_terminate(signum, frame) -> None:
    """SIGTERM as an ordinary exit, so that temporary outputs are cleaned up (kill -9 cannot be)."""
    sys.exit(128 + signum)


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _exit_on_terminate) if in_main_thread else None
    try:
        args.run(args)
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
    return 0

