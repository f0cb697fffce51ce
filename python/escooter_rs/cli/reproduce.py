"""``escooter reproduce``: reproduce the papers' numbers into reproduction.md.

See :mod:`escooter_rs.studies.reproduce`.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..studies.reproduce import PSEUDO_SECTIONS, SECTIONS, run_reproduction
from .options import add_command


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "reproduce",
        help="reproduce the papers' numbers into reproduction.md",
        description=__doc__,
        examples=[
            "escooter reproduce --out repro",
            "escooter reproduce --out docs --only obstacles,speed_limits",
            "escooter reproduce --out docs --only markdown",
        ],
    )
    p.add_argument("--realisations", type=int, default=300, help="realisations for Tables 9-11 (default 300)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--n-sines", type=int, default=2048)
    p.add_argument(
        "--table8-realisations", type=int, default=4, help="realisations per Table 8 point and speed (default 4)"
    )
    p.add_argument(
        "--table8-dir",
        default="out/reproduce",
        help="where the Table 8 sweep is kept and resumed from (default out/reproduce)",
    )
    p.add_argument(
        "--only",
        help=(
            f"recompute only these comma-separated sections ({', '.join(SECTIONS)}; {', '.join(PSEUDO_SECTIONS)}: "
            "rewrite the page only)"
        ),
    )
    p.add_argument(
        "--out",
        default=".",
        help=(
            "output folder for reproduction.md, .json, .csv and img/ (default: the current directory; the "
            "checkout's docs/ to regenerate the docs)"
        ),
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    path = run_reproduction(
        realisations=args.realisations,
        seed=args.seed,
        n_sines=args.n_sines,
        table8_realisations=args.table8_realisations,
        table8_dir=args.table8_dir,
        only=args.only,
        out=args.out,
    )
    print(f"wrote {path}")
    return 0
