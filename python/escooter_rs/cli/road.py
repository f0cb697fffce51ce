"""``escooter road``: sample a road (random, obstacles, profiles) to an ``x_m,h_m`` CSV."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from .. import _validate as check
from ..road import Road, classify, envelope, parse_road, sample_road
from ..studies.road_figures import write_doc_plots
from .options import add_command


def add_parser(sub: Any) -> None:
    p = add_command(sub, "road", help="sample a road profile to a CSV (x_m,h_m)", description=__doc__,
                    examples=["escooter road --road iso8608:B --length-m 300 --dx-m 0.005 --seed 1 --out road.csv", "escooter road --road obstacle:B --length-m 10 --dx-m 0.0005 --envelope-deck-kg 90 --out b.csv"])
    p.add_argument("--road", default="iso8608:B", help="road: iso8608:B | iso8608:phi0=2e-6,w=2 | obstacle:A[,x=M] | profile:FILE.csv (join with +)")
    p.add_argument("--length-m", type=float, default=300.0, help="length to sample (m), default 300")
    p.add_argument("--dx-m", type=float, default=0.005, help="spacing (m), default 0.005")
    p.add_argument("--start-x-m", type=float, default=0.0, help="first abscissa (m)")
    p.add_argument("--seed", type=int, help="seed of ISO 8608 components (overrides seed= in --road)")
    p.add_argument("--realisation", type=int, help="realisation index of ISO 8608 components")
    p.add_argument("--convention", choices=("iso", "paper"), help="amplitude convention of ISO 8608 components (default iso)")
    p.add_argument("--envelope-deck-kg", type=float, help="also apply the tire enveloping filter for this bench deck load (kg)")
    p.add_argument("--pressure-bar", type=float, default=2.5, help="tire pressure for --envelope-deck-kg: 1.5, 2.0, 2.5")
    p.add_argument("--out", help="CSV to write (x_m,h_m)")
    p.add_argument("--doc-plots", metavar="DIR", help="write the docs/roads.md figures (road_*.png) to DIR and exit (needs matplotlib)")
    p.set_defaults(func=run)


def _override(road: Road, args: argparse.Namespace) -> Road:
    if args.seed is not None:
        check.integer("seed", args.seed, minimum=0, maximum=2**64 - 1)
    if args.realisation is not None:
        check.integer("realisation", args.realisation, minimum=0, maximum=2**64 - 1)
    items = []
    for it in road.extra_items:
        if it.get("kind") == "iso8608":
            it = dict(it)
            for key, val in (("seed", args.seed), ("realisation", args.realisation), ("convention", args.convention)):
                if val is not None:
                    it[key] = val
        items.append(it)
    return Road(road.obstacles, road.profiles, tuple(items))


def run(args: argparse.Namespace) -> int:
    if args.doc_plots:
        for path in write_doc_plots(args.doc_plots):
            print(f"wrote {path}")
        return 0
    road = _override(parse_road(args.road), args)
    x, h = sample_road(road, args.length_m, args.dx_m, start_x_m=args.start_x_m)
    if args.envelope_deck_kg is not None:
        h = envelope(road, x, deck_load_kg=args.envelope_deck_kg, pressure_bar=args.pressure_bar).h_m
    if args.out:
        np.savetxt(args.out, np.column_stack([x, h]), delimiter=",", header="x_m,h_m", comments="", fmt="%.10g")
    print(f"{args.road}: {x.size} samples over [{x[0]:g}, {x[-1]:g}] m, h std {np.std(h) * 1e3:.3f} mm, range [{h.min() * 1e3:.3f}, {h.max() * 1e3:.3f}] mm")
    if road.extra_items and not road.obstacles and not road.profiles and x[-1] - x[0] >= 100:
        cls, gd = classify(x, h)
        print(f"ISO 8608 class from the profile: {cls} (Gd(n0) = {gd:.3g} m^3)")
    if args.out:
        print(f"wrote {args.out}")
    return 0
