"""``escooter montecarlo``: Monte-Carlo (or spectral) comfort figures over random road realisations."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..iso2631 import comfort_colour
from ..errors import ParameterError
from ..road.iso8608 import Iso8608Road, iso8608_from_spec
from ..sweep.engine import monte_carlo
from .options import add_model_arguments, model_from_args


def road_from_arg(spec: str, convention: str | None, n_sines: int | None) -> Iso8608Road:
    kind, _, rest = spec.partition(":")
    if kind != "iso8608":
        raise ParameterError(f"invalid road {spec!r}: Monte-Carlo studies need a random road (iso8608:...)", "road", spec, "iso8608:CLASS[,...] | iso8608:phi0=...")
    road = iso8608_from_spec(rest, spec)
    if convention:
        road = dataclasses.replace(road, convention=convention)
    if n_sines:
        road = dataclasses.replace(road, n_sines=n_sines)
    return road


def add_parser(sub: Any) -> None:
    p = sub.add_parser("montecarlo", help="Monte-Carlo comfort figures over random road realisations")
    add_model_arguments(p)
    p.add_argument("--road", default="iso8608:phi0=2e-6,w=2", help="random road, iso8608:... (default seed 001's Φ(Ω0) = 2e-6 m³)")
    p.add_argument("--length-m", type=float, default=300.0, help="road length (m)")
    p.add_argument("--speed-kmh", type=float, action="append", required=True, help="speed (km/h); repeat for several")
    p.add_argument("--realisations", type=int, default=100, help="realisations per speed")
    p.add_argument("--seed", type=int, default=1, help="seed of the realisations")
    p.add_argument("--n-sines", type=int, help="number of sines (default: the road's)")
    p.add_argument("--dt-s", type=float, default=1e-3, help="RK4 step (s)")
    p.add_argument("--convention", choices=("iso", "paper"), help="amplitude convention (default iso)")
    p.add_argument("--method", choices=("mc", "spectral"), default="mc")
    p.add_argument("--weighting", default="Wk")
    p.add_argument("--threads", type=int, help="threads (default all cores)")
    p.add_argument("--json", metavar="OUT.json", help="write the results document")
    p.set_defaults(func=run_montecarlo)


def run_montecarlo(args: argparse.Namespace) -> int:
    model = model_from_args(args)
    road = road_from_arg(args.road, args.convention, args.n_sines)
    r = monte_carlo(model, road, speeds_kmh=args.speed_kmh, n_realisations=args.realisations, seed=args.seed, length_m=args.length_m, dt_s=args.dt_s, weighting=args.weighting, method=args.method, n_threads=args.threads)
    doc = r.to_json()
    doc["preset"] = args.preset
    doc["road"] = args.road
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=1))
    for res in doc["results"]:
        a = res["channels"]["deck_az"]["a_w_ms2"]
        print(f"{res['speed_kmh']:6.1f} km/h  deck a_w = {a['mean']:.3f} m/s²  CI95 [{a['ci95'][0]:.3f}, {a['ci95'][1]:.3f}]  {comfort_colour(a['mean'])}")
    failed = sum(e is not None for e in r.errors)
    if failed:
        print(f"{failed} run(s) failed: {next(e for e in r.errors if e)}", file=sys.stderr)
    return 0
