"""The ``escooter`` command line, over the same Python API.

Each subcommand lives in its own module of this package with
``add_parser(subparsers)`` that sets ``func``; this file assembles them and owns
the conventions every command shares: ``--version``, ``-q``/``-v`` (the standard
``logging`` module), and the exit status with a one-line message:

====  ==========================================================================
0     success (also when the reader of a pipe closed it, ``escooter ... | head``)
1     internal error (a bug: please report it; ``-v`` shows the traceback)
2     bad input or usage: an option, a file, a missing optional package
130   interrupted (Ctrl-C)
====  ==========================================================================
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import traceback
from collections.abc import Sequence

from .. import __version__
from ..errors import EscooterError, IntegrationError, MissingDependencyError
from . import (
    comfort,
    diagnose,
    examples,
    model,
    montecarlo,
    optimise,
    reproduce,
    ride,
    rides,
    road,
    sensitivity,
    simulate,
    study,
    sweep,
)
from .errors import user_message
from .options import HelpFormatter, check_json_target

#: Subcommand modules, in help order.
COMMANDS = (
    simulate,
    road,
    comfort,
    ride,
    rides,
    montecarlo,
    study,
    reproduce,
    sweep,
    sensitivity,
    optimise,
    diagnose,
    model,
    examples,
)

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

log = logging.getLogger("escooter_rs")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="escooter",
        description="Vertical ride dynamics of electric kick scooters: simulation, ISO 8608 roads, ISO 2631-1 comfort, "
        "Monte Carlo, design sweeps and mismatch diagnosis. 'escooter COMMAND --help' describes each command.",
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"escooter_rs {__version__}")
    parser.add_argument(
        "-q", "--quiet", action="count", default=0, help="less output (warnings and errors only; -qq errors only)"
    )
    parser.add_argument(
        "-v",
        "--verbose",
        action="count",
        default=0,
        help="more output (-vv: debug, with tracebacks of internal errors)",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def _setup_logging(verbosity: int) -> None:
    level = {-2: logging.ERROR, -1: logging.WARNING, 0: logging.INFO, 1: logging.DEBUG}[max(-2, min(1, verbosity))]
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(
        logging.Formatter("%(message)s" if level > logging.DEBUG else "%(levelname)s %(name)s: %(message)s")
    )
    log.handlers[:] = [handler]
    log.setLevel(level)
    log.propagate = False
    logging.captureWarnings(True)
    py_warnings = logging.getLogger("py.warnings")
    py_warnings.handlers[:] = [handler]
    py_warnings.propagate = False


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    _setup_logging(args.verbose - args.quiet)
    name = f"escooter {args.command}"
    try:
        check_json_target(args)
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader went away (`| head`): stop quietly, and keep Python from
        # complaining about the closed stdout at exit.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_OK
    except MissingDependencyError as e:
        print(f"{name}: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except IntegrationError as e:
        print(f"{name}: error: {user_message(e, parser, args)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except EscooterError as e:
        msg = user_message(e, parser, args)
        if isinstance(e, ValueError):
            print(f"{name}: error: {msg}", file=sys.stderr)
            return EXIT_BAD_INPUT
        print(f"{name}: internal error: {msg} (please report it; -vv shows the traceback)", file=sys.stderr)
        if args.verbose >= 2:
            traceback.print_exc()
        return EXIT_INTERNAL
    except Exception as e:  # noqa: BLE001 - the last line of defence: one line, exit 1
        print(
            f"{name}: internal error: {type(e).__name__}: {e} (please report it; -vv shows the traceback)",
            file=sys.stderr,
        )
        if args.verbose >= 2:
            traceback.print_exc()
        return EXIT_INTERNAL


if __name__ == "__main__":
    raise SystemExit(main())
