"""Options and conventions shared by the commands, defined once.

- the model options (``--preset``, ``--model FILE``, ``--rider``, ``--rider-mass-kg``,
  ``--pressure-bar``, ``--contact``) and the one function that turns them into a model;
- where the runs go: ``--scheduler``, ``--connect-timeout-s`` and ``--threads``, added and read
  by one pair of functions;
- ``--json [FILE|-]``: the results document to standard output (``--json`` or
  ``--json -``) or to a file, the same in every command; with the document on
  standard output the human-readable text goes nowhere (logs still go to stderr);
- a help formatter that shows every option's default, and the examples of a command.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..model import PRESETS, ScooterModel, preset
from ..model_file import load_model

__all__ = [
    "HelpFormatter",
    "add_command",
    "add_model_arguments",
    "model_from_args",
    "add_cluster_arguments",
    "cluster_from_args",
    "add_json_argument",
    "json_to_stdout",
    "emit_json",
    "say",
    "add_envelope_arguments",
    "envelope_from_args",
]


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Shows each option's default (unless its help already says it) and keeps the examples' layout."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (
            "%(default)" in text
            or "default" in text.lower()
            or action.default in (None, False, argparse.SUPPRESS)
            or not action.option_strings
        ):
            return text
        return text + " (default: %(default)s)"


def add_command(sub: Any, name: str, *, help: str, description: str, examples: list[str]) -> argparse.ArgumentParser:
    """A subcommand with its description and examples (shown by ``escooter NAME --help``)."""
    epilog = "examples:\n" + "\n".join(f"  {e}" for e in examples)
    return sub.add_parser(name, help=help, description=description, epilog=epilog, formatter_class=HelpFormatter)


# --- the model ---------------------------------------------------------------------------


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """Model options shared by the commands that simulate."""
    g = p.add_argument_group("model")
    g.add_argument(
        "--preset",
        choices=PRESETS,
        help="model preset (default cano2024: seed 001's reference scooter, 71 kg rigid rider, linear tires)",
    )
    g.add_argument(
        "--model",
        metavar="FILE",
        help=(
            "your own scooter: a model file (.json or .toml; 'escooter model cano2024 --out my.toml' writes a "
            "starting one); replaces --preset"
        ),
    )
    g.add_argument(
        "--rider",
        choices=("rigid", "biodynamic"),
        help="rider model instead of the preset's own (default: the preset's)",
    )
    g.add_argument(
        "--rider-mass-kg",
        type=float,
        metavar="KG",
        help=(
            "rider mass, kg (default 71 for a preset, the file's with --model); rescales the rider: rigid inertia ∝ "
            "mass, biodynamic Table 4 per kg"
        ),
    )
    g.add_argument(
        "--pressure-bar",
        type=float,
        metavar="BAR",
        help=(
            "inflation pressure of seed000's quadratic tires, bar: 1.5, 2.0 or 2.5 (default 2.5); refused for "
            "linear tires"
        ),
    )
    g.add_argument(
        "--contact",
        choices=("unilateral", "bilateral"),
        help="tire contact of both wheels (default unilateral: a wheel may leave the road; with --model: the file's)",
    )


def model_from_args(args: argparse.Namespace) -> ScooterModel:
    """The model the options describe; an option that cannot apply is refused, never ignored."""
    if args.model is None:
        return preset(
            args.preset or "cano2024",
            contact=args.contact or "unilateral",
            rider_mass_kg=args.rider_mass_kg,
            pressure_bar=args.pressure_bar,
            rider=args.rider,
        )
    for option, value in (("--preset", args.preset), ("--rider", args.rider), ("--pressure-bar", args.pressure_bar)):
        if value is not None:
            raise ParameterError(
                f"{option} cannot be combined with --model: the model file describes the whole scooter (edit it, or "
                "drop --model)",
                "model",
                f"{option} with --model",
                "--model FILE alone, or with --rider-mass-kg / --contact",
            )
    model = load_model(args.model)
    if args.rider_mass_kg is not None:
        model = model.with_rider_mass(args.rider_mass_kg)
    if args.contact is not None:
        model = model.with_contact(args.contact)
    return model


def model_label(args: argparse.Namespace) -> str:
    """How to name the model in a report: the file or the preset with its options."""
    if args.model is not None:
        return str(args.model)
    extra = [
        f"{k}={v}"
        for k, v in (
            ("rider", args.rider),
            ("rider_mass_kg", args.rider_mass_kg),
            ("pressure_bar", args.pressure_bar),
            ("contact", args.contact),
        )
        if v is not None
    ]
    return (args.preset or "cano2024") + (f" ({', '.join(extra)})" if extra else "")


# --- where the runs go ----------------------------------------------------------------------


def add_cluster_arguments(p: argparse.ArgumentParser, *, scheduler_help: str, threads_help: str) -> None:
    """``--scheduler``, ``--connect-timeout-s`` and ``--threads``, in this order.

    The commands say in their own words what goes to the scheduler and what the threads run, so
    those two help texts are the caller's; the timeout means the same everywhere.
    """
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help=scheduler_help)
    p.add_argument(
        "--connect-timeout-s",
        type=float,
        default=5.0,
        metavar="S",
        help="give up on an unanswering scheduler after this long, s",
    )
    p.add_argument("--threads", type=int, metavar="N", help=threads_help)


def cluster_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The options of :func:`add_cluster_arguments` as the keyword arguments of the engines.

    ``sensitivity_analysis`` and ``design_sweep`` take them as they are.
    """
    return {"scheduler": args.scheduler, "connect_timeout_s": args.connect_timeout_s, "n_threads": args.threads}


# --- --json ------------------------------------------------------------------------------


def add_json_argument(p: argparse.ArgumentParser, what: str) -> None:
    """``--json [FILE|-]``, the same in every command."""
    p.add_argument(
        "--json",
        nargs="?",
        const="-",
        metavar="FILE",
        help=f"write {what} as JSON: to standard output with --json or --json -, else to FILE",
    )


def json_to_stdout(args: argparse.Namespace) -> bool:
    """The JSON document (or a data file, ``--out -``) goes to standard output, so nothing else may."""
    return getattr(args, "json", None) == "-" or getattr(args, "out", None) == "-"


def emit_json(args: argparse.Namespace, doc: Any) -> None:
    """Write ``doc`` where ``--json`` says (nothing without ``--json``)."""
    target = getattr(args, "json", None)
    if target is None:
        return
    text = json.dumps(_finite(doc), indent=1, allow_nan=False, default=_plain)
    if target == "-":
        sys.stdout.write(text + "\n")
        sys.stdout.flush()
    else:
        Path(target).write_text(text + "\n")


def check_json_target(args: argparse.Namespace) -> None:
    """Refuse ``--json FILE`` unless FILE ends in .json: ``--json data.csv`` would overwrite an input."""
    target = getattr(args, "json", None)
    if isinstance(target, str) and target != "-" and not target.lower().endswith(".json"):
        raise ParameterError(
            f"invalid --json {target!r}: the document goes to a .json file, or to standard output with --json - (did "
            f"you mean --json - {target}?)",
            "json",
            repr(target),
            "- | FILE.json",
        )


def _finite(v: Any) -> Any:
    """NaN and infinities (failed runs, undefined figures) as JSON null; numpy values as plain ones."""
    if hasattr(v, "tolist") and not isinstance(v, (str, bytes)):
        v = v.tolist()
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    return v


def _plain(v: Any) -> Any:
    import numpy as np

    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, Path):
        return str(v)
    raise TypeError(f"not JSON-serialisable: {type(v).__name__}")


def say(args: argparse.Namespace, text: str = "") -> None:
    """Human-readable results on standard output, unless the JSON document goes there."""
    if not json_to_stdout(args):
        print(text)


def add_envelope_arguments(p: argparse.ArgumentParser) -> None:
    """Tyre enveloping of the whole road (docs/roads.md)."""
    p.add_argument(
        "--envelope",
        action="store_true",
        help=(
            "tyre enveloping of the whole road, per wheel, with the model's static loads and tyre laws (default: "
            "point contact)"
        ),
    )
    p.add_argument(
        "--wheel-radius-m",
        metavar="R[,R_REAR]",
        help="tyre radius for --envelope, m, one for both wheels or front,rear (default 0.1)",
    )


def envelope_from_args(args: argparse.Namespace) -> Any:
    from ..errors import ParameterError
    from ..road.enveloping import Enveloping

    if not getattr(args, "envelope", False):
        if getattr(args, "wheel_radius_m", None):
            raise ParameterError(
                "--wheel-radius-m needs --envelope", "--wheel-radius-m", args.wheel_radius_m, "with --envelope"
            )
        return None
    if not args.wheel_radius_m:
        return Enveloping()
    try:
        r = [float(v) for v in args.wheel_radius_m.split(",")]
    except ValueError:
        raise ParameterError(
            f"invalid option --wheel-radius-m {args.wheel_radius_m!r}: give R or FRONT,REAR in m",
            "--wheel-radius-m",
            args.wheel_radius_m,
            "R or FRONT,REAR (m)",
        ) from None
    if len(r) not in (1, 2):
        raise ParameterError(
            f"invalid option --wheel-radius-m {args.wheel_radius_m!r}: give R or FRONT,REAR in m",
            "--wheel-radius-m",
            args.wheel_radius_m,
            "R or FRONT,REAR (m)",
        )
    return Enveloping(radius_m=(r[0], r[-1]))
