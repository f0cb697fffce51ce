"""``escooter study``: seed 001's comfort study of the reference scooter (the main job)."""

from __future__ import annotations

import argparse
from typing import Any

from ..studies.study import CONVENTIONS, SEED001_TABLE9_A_W_25, comfort_study, write_study


def add_parser(sub: Any) -> None:
    s = sub.add_parser("study", help="seed 001's comfort study of the reference scooter (the main job)", description=__doc__)
    s.add_argument("--realisations", type=int, default=1000, help="realisations per speed (default 1000)")
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--length-m", type=float, default=300.0)
    s.add_argument("--n-sines", type=int, default=2048, help="sines (default 2048: repeat length 686 m > 2 × 300 m)")
    s.add_argument("--out-dir", default="out", help="where study.json and study.png go")
    s.add_argument("--threads", type=int)
    s.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    print(f"Seed 001 comfort study: cano2024, ISO 8608 road Φ(Ω0) = 2e-6 m³, w = 2, {args.length_m:g} m, "
          f"{args.realisations} realisations per speed, seed {args.seed}, deck a_w (Wk)")
    table = comfort_study(realisations=args.realisations, seed=args.seed, length_m=args.length_m, n_sines=args.n_sines, n_threads=args.threads)
    for convention, rows in table.items():
        print(f"\nconvention {convention!r} ({CONVENTIONS[convention]})")
        print(f"{'speed':>6}  {'a_w mean':>9}  {'95 % CI':>17}  {'std':>6}  comfort classes / colour")
        for r in rows:
            print(f"{r.speed_kmh:6.1f}  {r.a_w_ms2:9.3f}  [{r.ci95[0]:7.3f}, {r.ci95[1]:7.3f}]  {r.std:6.3f}  {', '.join(r.comfort_classes)} / {r.colour}")
    print(f"\nseed 001 Table 9: a_w = {SEED001_TABLE9_A_W_25} m/s² at 25 km/h (one simulation)")
    settings = {"seed": args.seed, "realisations": args.realisations, "length_m": args.length_m, "n_sines": args.n_sines}
    paths = write_study(table, args.out_dir, settings)
    if len(paths) < 2:
        print("matplotlib not installed: study.png skipped (pip install 'escooter_rs[plot]')")
    print("wrote " + " and ".join(str(p) for p in paths))
    return 0
