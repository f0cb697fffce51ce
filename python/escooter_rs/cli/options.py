"""Options shared by several commands, defined once: the model options."""

from __future__ import annotations

import argparse
from typing import Any

from ..model import PRESETS, preset

__all__ = ["add_model_arguments", "model_from_args", "add_envelope_arguments", "envelope_from_args"]


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """Model options shared by the commands that simulate."""
    p.add_argument("--preset", default="cano2024", choices=PRESETS, help="model preset (default cano2024)")
    p.add_argument("--rider", choices=("rigid", "biodynamic"), help="swap the preset's rider model")
    p.add_argument("--rider-mass-kg", type=float, default=71.0, help="rider mass for seed000 / a swapped rider (kg)")
    p.add_argument("--pressure-bar", type=float, default=2.5, help="seed000 tire pressure: 1.5, 2.0 or 2.5 bar")
    p.add_argument("--contact", choices=("unilateral", "bilateral"), default="unilateral", help="tire contact (default unilateral)")


def model_from_args(args: argparse.Namespace) -> Any:
    return preset(args.preset, contact=args.contact, rider_mass_kg=args.rider_mass_kg, pressure_bar=args.pressure_bar, rider=args.rider)


def add_envelope_arguments(p: argparse.ArgumentParser) -> None:
    """Tyre enveloping of the whole road (issue 14; docs/roads.md)."""
    p.add_argument("--envelope", action="store_true",
                   help="tyre enveloping of the whole road, per wheel, with the model's static loads and tyre laws (default: point contact)")
    p.add_argument("--wheel-radius-m", metavar="R[,R_REAR]", help="tyre radius for --envelope, m, one for both wheels or front,rear (default 0.1)")


def envelope_from_args(args: argparse.Namespace) -> Any:
    from ..errors import ParameterError
    from ..road.enveloping import Enveloping

    if not getattr(args, "envelope", False):
        if getattr(args, "wheel_radius_m", None):
            raise ParameterError("--wheel-radius-m needs --envelope", "--wheel-radius-m", args.wheel_radius_m, "with --envelope")
        return None
    if not args.wheel_radius_m:
        return Enveloping()
    try:
        r = [float(v) for v in args.wheel_radius_m.split(",")]
    except ValueError:
        raise ParameterError(f"invalid option --wheel-radius-m {args.wheel_radius_m!r}: give R or FRONT,REAR in m", "--wheel-radius-m",
                             args.wheel_radius_m, "R or FRONT,REAR (m)") from None
    if len(r) not in (1, 2):
        raise ParameterError(f"invalid option --wheel-radius-m {args.wheel_radius_m!r}: give R or FRONT,REAR in m", "--wheel-radius-m",
                             args.wheel_radius_m, "R or FRONT,REAR (m)")
    return Enveloping(radius_m=(r[0], r[-1]))
