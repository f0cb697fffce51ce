"""Options shared by several commands, defined once: the model options."""

from __future__ import annotations

import argparse
from typing import Any

from ..model import PRESETS, preset

__all__ = ["add_model_arguments", "model_from_args"]


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """Model options shared by the commands that simulate."""
    p.add_argument("--preset", default="cano2024", choices=PRESETS, help="model preset (default cano2024)")
    p.add_argument("--rider", choices=("rigid", "biodynamic"), help="swap the preset's rider model")
    p.add_argument("--rider-mass-kg", type=float, default=71.0, help="rider mass for seed000 / a swapped rider (kg)")
    p.add_argument("--pressure-bar", type=float, default=2.5, help="seed000 tire pressure: 1.5, 2.0 or 2.5 bar")
    p.add_argument("--contact", choices=("unilateral", "bilateral"), default="unilateral", help="tire contact (default unilateral)")


def model_from_args(args: argparse.Namespace) -> Any:
    return preset(args.preset, contact=args.contact, rider_mass_kg=args.rider_mass_kg, pressure_bar=args.pressure_bar, rider=args.rider)
