"""Peak memory of a Monte-Carlo study against its number of realisations.

The target: peak memory flat in R (100 000 realisations within 200 MB
RSS). Each R runs in a fresh child process (peak RSS is a high-water mark), on
the peer benchmark's work (cano2024 bilateral, 300 m at 25 km/h, dt 1 ms,
N = 200 sines, deck a_w, road holding included); ``--contact unilateral`` measures the
lane-wise stepped kernel (a wheel lifts in most runs). Run:

    .venv/bin/python benches/mc_memory.py [--realisations 1000 10000 100000] [--contact bilateral|unilateral]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = r"""
import json, resource, sys, time
import escooter_rs as es
n = int(sys.argv[1])
model = es.preset("cano2024", contact=sys.argv[2])
road = es.Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=200, seed=11)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
t0 = time.perf_counter()
r = es.monte_carlo(model, road, speeds_kmh=[25.0], n_realisations=n, length_m=300.0, dt_s=1e-3,
                  channels=["deck_az"], progress=False)
t = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"realisations": n, "time_s": t, "peak_rss_mb": peak, "rss_after_import_mb": base,
                  "a_w_mean": float(r.comfort["deck_az"]["a_w_ms2"].mean())}))
"""


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--realisations", type=int, nargs="+", default=[1000, 10000, 100000])
    p.add_argument("--limit-mb", type=float, default=200.0)
    p.add_argument("--contact", choices=["bilateral", "unilateral"], default="bilateral")
    args = p.parse_args(argv)
    rows = []
    for n in args.realisations:
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(n), args.contact], check=True, capture_output=True, text=True
        ).stdout
        rows.append(json.loads(out.strip().splitlines()[-1]))
        r = rows[-1]
        print(
            f"R = {n:7d}: peak RSS {r['peak_rss_mb']:6.1f} MB (after import {r['rss_after_import_mb']:.1f} MB), "
            f"{r['time_s']:.1f} s, {n / r['time_s']:.0f} realisations/s",
            flush=True,
        )
    worst = max(r["peak_rss_mb"] for r in rows)
    print(f"peak RSS at most {worst:.1f} MB over R = {args.realisations} (limit {args.limit_mb:g} MB)")
    return 0 if worst <= args.limit_mb else 1


if __name__ == "__main__":
    raise SystemExit(main())
