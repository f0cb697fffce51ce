"""``escooter ride`` on a 400 s three-axis ride at 200 Hz, and ``escooter rides`` over N rides in 2 processes.

The rides are simulated into the phone logger's format first (not timed). ``ride`` is timed in
this process, after the imports (so without interpreter start), as the command runs it: read
the three-axis file, align to gravity, read the GNSS file, weight, cut 20 m segments, the
model's response curve (one spectral evaluation per grid speed) and the roughness estimate,
and write segments.csv/.parquet/.geojson and ride.html. The Rust core and BLAS are held to one
thread (the target is one core); run under ``taskset -c 0`` to pin it as well. Each round is
printed with the load average (the machine may be shared); the figure is the best round.

``rides`` runs the whole command in a fresh process over N short rides with --jobs 2 (spawned
workers: their start is in the time; the process's own start is not), then over 2N, and prints
the time per ride and the peak memory of the parent and of the largest worker: flat memory means
the 2N run's peaks are the N run's.

    .venv/bin/python benches/ride_bench.py [--rounds 3] [--rides 16] [--skip-rides]
"""

from __future__ import annotations

import os

os.environ.setdefault("RAYON_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import escooter_rs as es  # noqa: E402
from escooter_rs.ride import analyse_ride, response_curve  # noqa: E402
from escooter_rs.ride.report import write_ride  # noqa: E402
from escooter_rs.ride.synthetic import write_simulated_ride  # noqa: E402


def _ride_once(folder: Path, out: Path) -> dict[str, float]:
    t0 = time.perf_counter()
    model = es.preset("cano2024")
    result = analyse_ride(
        folder, curve=lambda edge, speeds: response_curve(model, "handlebar_az", speeds_kmh=speeds, band_edge_hz=edge)
    )
    t1 = time.perf_counter()
    write_ride(result, out)
    t2 = time.perf_counter()
    return {
        "analyse_s": t1 - t0,
        "write_s": t2 - t1,
        "total_s": t2 - t0,
        "segments": len(result.segments),
        "samples": result.rate_hz,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--rides", type=int, default=16, help="N for the rides benchmark (then 2N)")
    p.add_argument("--skip-rides", action="store_true")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        # 400 s: three legs of 556 m at 12, 15 and 18 km/h (167 + 133 + 111 s).
        folder = root / "long"
        write_simulated_ride(folder, road_class="B", speeds_kmh=(12.0, 15.0, 18.0), leg_m=556.0, seed=1)
        n_rows = sum(1 for _ in open(next(folder.glob("*_Acc.csv")))) - 3
        print(f"ride: {n_rows} samples ({n_rows / 200:.0f} s at 200 Hz), three axes")
        best = None
        for k in range(args.rounds):
            r = _ride_once(folder, root / f"out{k}")
            load = os.getloadavg()[0]
            print(
                f"  round {k}: {r['total_s']:.3f} s (analyse {r['analyse_s']:.3f}, write {r['write_s']:.3f}), "
                f"{r['segments']} segments, load {load:.1f}"
            )
            best = r["total_s"] if best is None else min(best, r["total_s"])
        print(f"ride_400s_200hz: best {best:.3f} s (target < 1 s on one core)")
        if args.skip_rides:
            return 0
        for n in (args.rides, 2 * args.rides):
            city = root / f"city{n}"
            for i in range(n):
                write_simulated_ride(
                    city / f"r{i:03d}",
                    road_class="ABC"[i % 3],
                    speeds_kmh=(8.0 + i % 5,),
                    leg_m=100.0,
                    seed=i,
                    gyro=False,
                )
            # In a fresh process, so that its peak memory is the command's own (workers counted apart).
            code = (
                "import resource, sys, time; from escooter_rs.cli.main import main; t0 = time.perf_counter(); "
                f"rc = main(['-qq', 'rides', {str(city)!r}, '--out', {str(root / f'map{n}')!r}, '--jobs', '2']); "
                "print(rc, time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, "
                "resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
            )
            res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
            rc, dt, me, kids = res.stdout.split()[-4:]
            print(
                f"rides_{n}_jobs2: {float(dt):.2f} s, {float(dt) / n:.3f} s per ride (rc {rc}); peak RSS parent "
                f"{int(me) / 1024:.0f} MiB, largest worker {int(kids) / 1024:.0f} MiB; load {os.getloadavg()[0]:.1f}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
