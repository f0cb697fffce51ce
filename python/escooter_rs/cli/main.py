"""The ``escooter`` command line, over the same Python API.

Each subcommand lives in its own module of this package with
``add_parser(subparsers)`` that sets ``func``; this file only assembles them and
turns package errors into one-line messages with exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from ..errors import EscooterError
from . import comfort, diagnose, montecarlo, reproduce, road, simulate, study, sweep

#: Subcommand modules, in help order.
COMMANDS = (simulate, road, comfort, montecarlo, study, reproduce, sweep, diagnose)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="escooter", description="Vertical ride dynamics of electric kick scooters.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except EscooterError as e:
        print(f"escooter {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
