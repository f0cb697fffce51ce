"""The CLI's default Monte Carlo against the deck-only engine figure on the same runs.

``escooter montecarlo --speed-kmh 25`` runs, by default, cano2024 with unilateral tires on
``iso8608:phi0=2e-6,w=2`` (ISO amplitudes, the road's own 4096 sines), 300 m, dt = 1 ms, all
four vertical channels with their comfort figures and both wheels' road-holding figures. The
deck-only figure is the same call with ``channels=["deck_az"], road_holding=False``: the same
realisations, the same RK4, one weighting cascade and no force statistics. The target: the
default stays within 2x of the deck-only figure.

Both are timed through ``escooter_rs.monte_carlo`` with exactly the arguments the CLI passes
(the road from the CLI's own parser), alternating in rounds on the same realisations; each
round gives a ratio measured back to back, printed with the load average (the machine is
shared). ``--cli`` also times the whole command (process start, JSON writing) once a round.

    .venv/bin/python benches/cli_default.py [--realisations 100] [--rounds 3] [--cli]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import escooter_rs as es
from escooter_rs.cli.montecarlo import road_from_arg

SPEED_KMH, LENGTH_M, DT_S, SEED = 25.0, 300.0, 1e-3, 1


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, default=100, help="realisations per timed call (the CLI's default: 100)")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--cli", action="store_true", help="also time the whole `escooter montecarlo` command")
    p.add_argument("--json", help="write the figures here")
    args = p.parse_args(argv)

    model = es.preset("cano2024", contact="unilateral")
    road = road_from_arg("iso8608:phi0=2e-6,w=2", None, None)
    common = dict(
        speeds_kmh=[SPEED_KMH],
        n_realisations=args.realisations,
        seed=SEED,
        length_m=LENGTH_M,
        dt_s=DT_S,
        n_threads=args.threads,
        progress=False,
    )

    def default() -> object:
        return es.monte_carlo(model, road, **common)

    def deck_only() -> object:
        return es.monte_carlo(model, road, channels=["deck_az"], road_holding=False, **common)

    def timed(f) -> tuple[float, object]:
        t = time.perf_counter()
        r = f()
        return time.perf_counter() - t, r

    # Warm-up (weighting design, thread pool) on a short call.
    es.monte_carlo(model, road, **{**common, "n_realisations": 2})
    print(
        f"work: CLI default montecarlo, cano2024 unilateral, {road.n_sines} sines, {LENGTH_M:g} m at {SPEED_KMH:g} "
        f"km/h, dt {DT_S:g} s, {args.realisations} realisations a call, {args.threads} threads"
    )
    print("  round  load  default /s  deck-only /s  ratio" + ("  CLI command s" if args.cli else ""))
    rows = []
    for k in range(args.rounds):
        load = os.getloadavg()[0]
        t_full, r_full = timed(default)
        t_deck, r_deck = timed(deck_only)
        a = np.asarray(r_full.comfort["deck_az"]["a_w_ms2"]).ravel()
        b = np.asarray(r_deck.comfort["deck_az"]["a_w_ms2"]).ravel()
        if not np.array_equal(a, b):
            print("deck a_w differs between the two calls", file=sys.stderr)
            return 1
        row = {
            "round": k,
            "load": load,
            "default_per_s": args.realisations / t_full,
            "deck_only_per_s": args.realisations / t_deck,
            "ratio": t_full / t_deck,
        }
        line = (
            f"  {k:5d}  {load:4.1f}  {row['default_per_s']:10.1f}  {row['deck_only_per_s']:12.1f}  {row['ratio']:5.2f}"
        )
        if args.cli:
            with tempfile.TemporaryDirectory() as d:
                t = time.perf_counter()
                subprocess.run(
                    [
                        str(Path(sys.executable).parent / "escooter"),
                        "montecarlo",
                        "--speed-kmh",
                        str(SPEED_KMH),
                        "--realisations",
                        str(args.realisations),
                        "--json",
                        str(Path(d) / "mc.json"),
                    ],
                    check=True,
                    capture_output=True,
                )
                row["cli_s"] = time.perf_counter() - t
            line += f"  {row['cli_s']:13.2f}"
        print(line)
        rows.append(row)
    ratios = sorted(r["ratio"] for r in rows)
    print(
        f"  default / deck-only time: median {ratios[len(ratios) // 2]:.2f} (range "
        f"{ratios[0]:.2f}-{ratios[-1]:.2f}); target <= 2"
    )
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
