"""``escooter model``: write a model file to start your own scooter from, or check and describe one.

``escooter model cano2024 --out my_scooter.toml`` writes the preset (with the model options
applied) as TOML or JSON, by the suffix; edit it and pass it to ``--model`` of simulate,
montecarlo, study, or to a sweep spec. ``escooter model --check my_scooter.toml`` reads a
file back, names any bad key path, and prints its mass geometry, static loads and modes.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..errors import ParameterError
from ..model import PRESETS
from ..model_file import save_model
from .options import add_command, add_json_argument, emit_json, model_from_args, model_label, say


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "model",
        help="write a model file from a preset, or check one",
        description=__doc__,
        examples=[
            "escooter model cano2024 --out my_scooter.toml",
            "escooter model seed000 --rider-mass-kg 90 --pressure-bar 2.0 --out heavy_rider.json",
            "escooter model --check my_scooter.toml --json -",
        ],
    )
    p.add_argument("preset", nargs="?", choices=PRESETS, help="preset to start from (default cano2024)")
    p.add_argument("--check", metavar="FILE", help="read this model file instead and describe it")
    p.add_argument("--rider", choices=("rigid", "biodynamic"), help="rider model instead of the preset's own")
    p.add_argument("--rider-mass-kg", type=float, metavar="KG", help="rider mass, kg (default 71)")
    p.add_argument(
        "--pressure-bar", type=float, metavar="BAR", help="seed000's tyre pressure: 1.5, 2.0 or 2.5 bar (default 2.5)"
    )
    p.add_argument("--contact", choices=("unilateral", "bilateral"), help="tire contact (default unilateral)")
    p.add_argument("--out", metavar="FILE", help="model file to write (.toml or .json)")
    add_json_argument(p, "the model's properties (mass geometry, static loads, modes)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.check is not None and args.preset is not None:
        raise ParameterError("give a preset or --check FILE, not both", "check", args.check, "PRESET | --check FILE")
    ns = argparse.Namespace(
        preset=args.preset,
        model=args.check,
        rider=args.rider,
        rider_mass_kg=args.rider_mass_kg,
        pressure_bar=args.pressure_bar,
        contact=args.contact,
        json=args.json,
    )
    model = model_from_args(ns)
    info = model.info()
    if args.out:
        save_model(model, args.out)
    emit_json(args, {"model": model_label(ns), "info": vars(info), "out": args.out})
    say(
        args,
        f"{model_label(ns)}: total mass {info.total_mass_kg:.3f} kg, static loads front {info.static_load_n[0]:.1f} "
        f"N / rear {info.static_load_n[1]:.1f} N (sum {sum(info.static_load_n):.1f} N = "
        f"{sum(info.static_load_n) / model.gravity_m_per_s2:.3f} kg × g)",
    )
    say(
        args,
        f"DOF {', '.join(info.dof_names)}; modes "
        f"{', '.join(f'{f:.2f} Hz (ζ {z:.2f})' for f, z in zip(info.mode_frequencies_hz, info.mode_damping_ratios))}",
    )
    say(args, f"RK4 step limit {info.rk4_dt_limit_s:.3g} s (suggested {info.rk4_dt_suggest_s:.3g} s)")
    if args.out:
        say(args, f"wrote {args.out}")
    return 0
