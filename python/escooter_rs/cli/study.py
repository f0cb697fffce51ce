"""``escooter study``: seed 001's comfort study of the reference scooter (the main job).

The cano2024 preset (71 kg rigid rider, linear tyres, unilateral contact), or your own
scooter with ``--model``, on an ISO 8608 road with Φ(Ω0) = 2e-6 m³ (w = 2), 300 m, at
5-25 km/h, in both amplitude conventions; deck a_w (Wk), mean and 95 % CI over the
realisations. Writes study.json and study.png (the plot needs matplotlib: the plot extra).
"""

from __future__ import annotations

import argparse
import logging
from typing import Any

from ..studies.study import CONVENTIONS, SEED001_TABLE9_A_W_25, comfort_study, write_study
from .options import add_command, add_json_argument, add_model_arguments, emit_json, model_from_args, model_label, say

log = logging.getLogger(__name__)


def add_parser(sub: Any) -> None:
    s = add_command(
        sub,
        "study",
        help="seed 001's comfort study of the reference scooter (the main job)",
        description=__doc__,
        examples=[
            "escooter study",
            "escooter study --realisations 200 --out-dir out",
            "escooter study --model my_scooter.toml --json -",
        ],
    )
    add_model_arguments(s)
    s.add_argument("--realisations", type=int, default=1000, metavar="N", help="realisations per speed")
    s.add_argument("--seed", type=int, default=1, help="seed of the road realisations")
    s.add_argument("--length-m", type=float, default=300.0, metavar="M", help="road length per run, m")
    s.add_argument(
        "--n-sines",
        type=int,
        default=2048,
        metavar="N",
        help="sines of the road (2048: repeat length 686 m > 2 × 300 m)",
    )
    s.add_argument("--out-dir", default="out", metavar="DIR", help="where study.json and study.png go")
    s.add_argument("--threads", type=int, metavar="N", help="threads (default all cores; results do not depend on it)")
    add_json_argument(s, "the study's table")
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    model = model_from_args(args)
    label = model_label(args)
    log.info(
        "Seed 001 comfort study: %s, ISO 8608 road Φ(Ω0) = 2e-6 m³, w = 2, %g m, %d realisations per speed, seed "
        "%d, deck a_w (Wk)",
        label,
        args.length_m,
        args.realisations,
        args.seed,
    )
    table = comfort_study(
        model,
        realisations=args.realisations,
        seed=args.seed,
        length_m=args.length_m,
        n_sines=args.n_sines,
        n_threads=args.threads,
    )
    for convention, rows in table.items():
        say(args, f"\nconvention {convention!r} ({CONVENTIONS[convention]})")
        say(args, f"{'speed':>6}  {'a_w mean':>9}  {'95 % CI':>17}  {'std':>6}  comfort classes / colour")
        for r in rows:
            say(
                args,
                f"{r.speed_kmh:6.1f}  {r.a_w_ms2:9.3f}  [{r.ci95[0]:7.3f}, {r.ci95[1]:7.3f}]  {r.std:6.3f}  "
                f"{', '.join(r.comfort_classes)} / {r.colour}",
            )
    say(args, f"\nseed 001 Table 9: a_w = {SEED001_TABLE9_A_W_25} m/s² at 25 km/h (one simulation)")
    settings = {
        "model": label,
        "seed": args.seed,
        "realisations": args.realisations,
        "length_m": args.length_m,
        "n_sines": args.n_sines,
    }
    paths = write_study(table, args.out_dir, settings)
    emit_json(
        args,
        {
            **settings,
            "results": {c: [vars(r) for r in rows] for c, rows in table.items()},
            "files": [str(p) for p in paths],
        },
    )
    if len(paths) < 2:
        log.warning("matplotlib is not installed: study.png skipped (pip install 'escooter_rs[plot]')")
    say(args, "wrote " + " and ".join(str(p) for p in paths))
    return 0
