"""Time reading and evaluating a three-axis phone export: a 400 s ride at 200 Hz (80 000 rows).

What is timed is what ``escooter comfort RIDE_Acc.csv`` does after the interpreter has
started and the package is imported: :func:`escooter_rs.recording.read_triaxial` (layout,
time column, axes, the jittered stamps resampled) and
:func:`escooter_rs.recording.triaxial_comfort` (gravity alignment, Wk and Wd, vector sum).
The process is pinned to one CPU and the BLAS pools to one thread. The file is generated in
the phone logger's layout (two preamble lines, ``;`` with a trailing ``;``, ns since boot)
with 0.3 % RMS step jitter (some steps off by more than 1 %, as a phone's: resampled); ``--rate-hz 198``
times the band-limited path instead.

    python benches/triaxial_read.py                 # best and median of 7, wall and CPU seconds
    python benches/triaxial_read.py --record        # also append the mean wall time to benches/history.csv
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benches"))
from track import COLUMNS, HISTORY, commit_id, machine  # noqa: E402


def write_ride(path: Path, duration_s: float, rate_hz: float, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    n = int(round(duration_s * rate_hz))
    t = np.arange(n) / rate_hz
    t[1:-1] += rng.normal(0.0, 0.003 / rate_hz, n - 2)
    acc = np.zeros((n, 3))
    for k, rms in enumerate((0.4, 0.4, 1.0)):
        f = rng.uniform(1.0, 60.0, 24)
        amp = rng.uniform(0.5, 1.0, 24)
        amp *= rms / np.sqrt(np.sum(amp**2) / 2)
        ph = rng.uniform(0, 2 * np.pi, 24)
        acc[:, k] = np.sin(2 * np.pi * t[:, None] * f + ph) @ amp
    acc[:, 2] += 9.80665
    c, s = np.cos(np.radians(16.0)), np.sin(np.radians(16.0))
    acc = acc @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]).T
    stamps = np.round((687906.693116279 + t) * 1e9).astype(np.int64)
    with open(path, "w") as fh:
        fh.write("Sensor: bmi160 Accelerometer Non-wakeup\nVendor: BOSCH\n")
        fh.write("TimestampAcc [ns]; AccX [m/s^2]; AccY [m/s^2]; AccZ [m/s^2]\n")
        fh.writelines(f"{ts};{a[0]:.4f};{a[1]:.4f};{a[2]:.4f};\n" for ts, a in zip(stamps, acc))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration-s", type=float, default=400.0)
    ap.add_argument("--rate-hz", type=float, default=200.0)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument(
        "--record", action="store_true", help="append the mean wall time and its 95 %% interval to benches/history.csv"
    )
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    from threadpoolctl import threadpool_limits

    import escooter_rs.recording as rc

    with tempfile.TemporaryDirectory() as d, threadpool_limits(1):
        path = Path(d) / "ride_Acc.csv"
        write_ride(path, args.duration_s, args.rate_hz)
        rc.triaxial_comfort(rc.read_triaxial(path))  # imports scipy, pandas; warms the caches
        wall, cpu = [], []
        for _ in range(args.repeat):
            w0, c0 = time.perf_counter(), time.process_time()
            rec = rc.read_triaxial(path)
            res = rc.triaxial_comfort(rec)
            wall.append(time.perf_counter() - w0)
            cpu.append(time.process_time() - c0)
    label = "ISO 2631-1" if res.iso2631_value else "band-limited"
    how = "resampled" if rec.resampled else "uniform"
    print(
        f"{rec.acc_ms2.shape[0]} rows, {args.duration_s:g} s at {args.rate_hz:g} Hz ({how}, {label}), vertical a_w "
        f"{res.vertical.a_w_ms2:.4f} m/s^2"
    )
    print(
        f"wall: best {min(wall):.3f} s, median {statistics.median(wall):.3f} s; CPU: best {min(cpu):.3f} s, median "
        f"{statistics.median(cpu):.3f} s"
    )
    if args.record:
        from scipy.stats import t as student

        # The mean wall time and its 95 % interval (Student t over the repeats).
        mean = statistics.fmean(wall)
        half = (
            float(student.ppf(0.975, len(wall) - 1)) * statistics.stdev(wall) / len(wall) ** 0.5
            if len(wall) > 1
            else 0.0
        )
        row = {c: "" for c in COLUMNS}
        row.update(
            utc=dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            commit=commit_id(),
            machine=machine(),
            benchmark=f"python/triaxial_read_evaluate/{args.duration_s:g}s_{args.rate_hz:g}hz",
            mean_ns=f"{mean * 1e9:.6g}",
            ci95_lo_ns=f"{(mean - half) * 1e9:.6g}",
            ci95_hi_ns=f"{(mean + half) * 1e9:.6g}",
        )
        with open(HISTORY, "a", newline="") as fh:
            csv.DictWriter(fh, fieldnames=COLUMNS).writerow(row)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
