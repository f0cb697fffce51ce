"""``escooter simulate``: one run to CSV, road-holding figures to stdout."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..road import parse_road
from ..simulation import simulate
from .options import add_model_arguments, model_from_args


def add_parser(sub: Any) -> None:
    p = sub.add_parser("simulate", help="simulate one run and write a CSV", description=__doc__)
    add_model_arguments(p)
    p.add_argument("--speed-kmh", type=float, required=True, help="forward speed (km/h)")
    p.add_argument("--road", default="flat", help="road: flat | obstacle:A[,x=M] | profile:FILE.csv | iso8608:B[,seed=S] | iso8608:phi0=2e-6,w=2 (join with +)")
    p.add_argument("--duration-s", type=float, default=3.0, help="duration (s)")
    p.add_argument("--dt-s", type=float, default=1e-4, help="RK4 step (s), default 1e-4")
    p.add_argument("--output-dt-s", type=float, default=1e-3, help="output interval (s), a multiple of dt (default 1e-3)")
    p.add_argument("--start-x-m", type=float, default=0.0, help="front contact abscissa at t = 0 (m)")
    p.add_argument("--out", help="CSV to write (t_s, sensor channels, tire forces, ...)")
    p.add_argument("--json", action="store_true", help="print the road-holding figures as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    model = model_from_args(args)
    road = parse_road(args.road)
    result = simulate(
        model,
        road,
        speed_kmh=args.speed_kmh,
        duration_s=args.duration_s,
        dt_s=args.dt_s,
        output_dt_s=args.output_dt_s,
        front_start_x_m=args.start_x_m,
    )
    if args.out:
        result.to_csv(args.out)
    holding = {k: vars(v) for k, v in result.road_holding.items()}
    if args.json:
        json.dump({"preset": args.preset, "speed_kmh": args.speed_kmh, "road": args.road, "road_holding": holding, "out": args.out}, sys.stdout, indent=1)
        print()
    else:
        print(f"{args.preset} at {args.speed_kmh:g} km/h over {args.road}, {args.duration_s:g} s")
        print(f"{'wheel':6} {'static N':>9} {'DLC':>7} {'no-contact':>11} {'min F N':>9}")
        for k, h in result.road_holding.items():
            print(f"{k:6} {h.static_load_n:9.1f} {h.dynamic_load_coefficient:7.3f} {h.contact_loss_share:10.1%} {h.min_force_n:9.1f}")
        if args.out:
            print(f"wrote {args.out}")
    return 0
