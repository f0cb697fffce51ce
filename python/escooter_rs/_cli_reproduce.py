"""``escooter reproduce``: regenerate docs/reproduction.md (see :mod:`escooter_rs.reproduce`)."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(sub: Any) -> None:
    p = sub.add_parser("reproduce", help="reproduce the papers' numbers into docs/reproduction.md")
    p.add_argument("--realisations", type=int, default=300)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--n-sines", type=int, default=2048)
    p.add_argument("--table8-realisations", type=int, default=4, help="realisations per Table 8 point and speed (default 4)")
    p.add_argument("--table8-dir", help="where the Table 8 sweep is kept and resumed from (default out/reproduce/)")
    p.add_argument("--only", help="recompute only these comma-separated sections (tables, tendencies, table8, obstacles, road_holding, speed_limits; markdown: rewrite the page only)")
    p.add_argument("--out", help="output folder (default: the checkout's docs/)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from .reproduce import main

    argv = ["--realisations", str(args.realisations), "--seed", str(args.seed), "--n-sines", str(args.n_sines)]
    argv += ["--table8-realisations", str(args.table8_realisations)]
    for flag, value in (("--table8-dir", args.table8_dir), ("--only", args.only), ("--out", args.out)):
        if value:
            argv += [flag, value]
    return main(argv)
