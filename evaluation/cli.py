"""The ``limbtrack`` command line.

Each sub-command lives in its own module under ``evaluation.commands`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int``. Adding a command
means adding its module name to ``COMMANDS``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

from limbtrack import __version__

COMMANDS = ("simulate", "fuse", "imu_track", "compare", "repair_depth")
"""Module names under ``evaluation.commands``, in the order ``--help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every registered sub-command."""
    parser = argparse.ArgumentParser(
        prog="limbtrack",
        description="Track an arm by fusing a wrist-worn IMU with Kinect joints.",
    )
    parser.add_argument("--version", action="version", version=f"limbtrack {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f".commands.{name}", __package__).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, KeyError, PermissionError) as err:
        print(f"limbtrack {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
