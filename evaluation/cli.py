"""The ``limbtrack`` command line.

Each sub-command lives in its own module under ``evaluation.commands`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``. Adding a command
means adding its module name to ``COMMANDS``. The command modules import only the standard
library and ``evaluation.cli_io`` at module level; ``register`` passes ``arguments=`` (see
``cli_io.CommandParser``) so a command's options, and the heavy modules they name, load only when
that command runs, which keeps ``limbtrack --help`` fast.

Every command shares one behaviour (``evaluation.cli_io``): outputs checked before work, user
errors as one line ``limbtrack COMMAND: error: ...`` (exit 2), SIGINT/SIGTERM as one line
``limbtrack COMMAND: interrupted (SIGINT)`` (exit 130/143).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

from limbtrack import __version__

from .cli_io import USER_ERRORS, CommandParser, interrupt_signals, report_error, report_interrupt

COMMANDS = ("simulate", "fuse", "calibrate", "live", "imu_track", "compare", "repair_depth", "assess")
"""Module names under ``evaluation.commands``, in the order ``--help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every registered sub-command."""
    parser = CommandParser(
        prog="limbtrack",
        description="Track an arm by fusing a wrist-worn IMU with Kinect joints.",
    )
    parser.add_argument("--version", action="version", version=f"limbtrack {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=CommandParser)
    for name in COMMANDS:
        importlib.import_module(f".commands.{name}", __package__).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    words = sys.argv[1:] if argv is None else list(argv)
    command = next((w for w in words if not w.startswith("-")), "")  # for a message before parsing ends
    with interrupt_signals():
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            command = args.command
            return int(args.func(args) or 0)
        except KeyboardInterrupt as stop:  # Ctrl-C or SIGTERM (cli_io.Interrupted)
            return report_interrupt(command, stop)
        except USER_ERRORS as err:
            return report_error(command, err)


if __name__ == "__main__":
    sys.exit(main())
