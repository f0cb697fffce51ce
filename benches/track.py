"""Run the criterion benchmarks and append their figures to benches/history.csv.

One line per benchmark per run: UTC time, commit id (with ``+dirty`` when the
tree has local changes), machine (CPU model, logical CPUs, OS), benchmark id,
mean and its 95 % interval (ns per iteration), and the change against a saved
criterion baseline when ``--baseline`` is given. A slowdown then shows up as
a line in the history, not as a surprise.

    python benches/track.py                         # cargo bench --bench rk4 --bench mc, append
    python benches/track.py --save-baseline main    # also save a criterion baseline
    python benches/track.py --baseline main         # compare against it (criterion's change estimate)
    python benches/track.py --bench mc -- --measurement-time 2   # extra args go to criterion
"""

from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HISTORY = ROOT / "benches" / "history.csv"
COLUMNS = [
    "utc",
    "commit",
    "machine",
    "benchmark",
    "mean_ns",
    "ci95_lo_ns",
    "ci95_hi_ns",
    "baseline",
    "change_mean_pct",
]


def git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def commit_id() -> str:
    head = git("rev-parse", "--short=12", "HEAD") or "unknown"
    return head + ("+dirty" if git("status", "--porcelain", "--untracked-files=no") else "")


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}; {os.cpu_count()} CPUs; {platform.system()} {platform.release()}"


def read_estimates(criterion_dir: Path, baseline: str | None) -> list[dict[str, object]]:
    """Every benchmark's ``new/estimates.json`` (and ``change/estimates.json`` against a baseline)."""
    rows = []
    for est in sorted(criterion_dir.glob("**/new/estimates.json")):
        bench_dir = est.parent.parent
        meta = bench_dir / "new" / "benchmark.json"
        name = (
            json.loads(meta.read_text()).get("full_id") if meta.exists() else str(bench_dir.relative_to(criterion_dir))
        )
        e = json.loads(est.read_text())["mean"]
        change = None
        ch = bench_dir / "change" / "estimates.json"
        if baseline and ch.exists():
            change = 100.0 * json.loads(ch.read_text())["mean"]["point_estimate"]
        rows.append(
            {
                "benchmark": name,
                "mean_ns": e["point_estimate"],
                "ci95_lo_ns": e["confidence_interval"]["lower_bound"],
                "ci95_hi_ns": e["confidence_interval"]["upper_bound"],
                "change_mean_pct": change,
                "mtime": est.stat().st_mtime,
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--bench", action="append", help="bench target (default: rk4 and mc)")
    p.add_argument("--baseline", help="compare against this saved criterion baseline")
    p.add_argument("--save-baseline", help="save this run as a criterion baseline")
    p.add_argument("--history", type=Path, default=HISTORY)
    p.add_argument("--no-run", action="store_true", help="only record the estimates already in target/criterion")
    p.add_argument("criterion_args", nargs="*", help="after --: arguments for criterion")
    args = p.parse_args(argv)

    started = dt.datetime.now(dt.timezone.utc)
    if not args.no_run:
        cmd = ["cargo", "bench"]
        for b in args.bench or ["rk4", "mc"]:
            cmd += ["--bench", b]
        extra = list(args.criterion_args)
        if args.baseline:
            extra += ["--baseline", args.baseline]
        if args.save_baseline:
            extra += ["--save-baseline", args.save_baseline]
        if extra:
            cmd += ["--", *extra]
        print("+", " ".join(cmd), flush=True)
        if subprocess.run(cmd, cwd=ROOT).returncode != 0:
            print("cargo bench failed: nothing recorded", file=sys.stderr)
            return 1
    rows = read_estimates(ROOT / "target" / "criterion", args.baseline)
    if not args.no_run:
        # Only what this run measured (criterion keeps older benchmarks' files too).
        rows = [r for r in rows if r["mtime"] >= started.timestamp() - 1]
    if not rows:
        print("no criterion estimates found", file=sys.stderr)
        return 1
    new_file = not args.history.exists()
    with args.history.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        if new_file:
            w.writeheader()
        stamp, commit, mach = started.strftime("%Y-%m-%dT%H:%M:%SZ"), commit_id(), machine()
        for r in rows:
            w.writerow(
                {
                    "utc": stamp,
                    "commit": commit,
                    "machine": mach,
                    "benchmark": r["benchmark"],
                    "mean_ns": f"{r['mean_ns']:.6g}",
                    "ci95_lo_ns": f"{r['ci95_lo_ns']:.6g}",
                    "ci95_hi_ns": f"{r['ci95_hi_ns']:.6g}",
                    "baseline": args.baseline or "",
                    "change_mean_pct": "" if r["change_mean_pct"] is None else f"{r['change_mean_pct']:+.2f}",
                }
            )
            change = "" if r["change_mean_pct"] is None else f"  ({r['change_mean_pct']:+.1f} % vs {args.baseline})"
            print(f"{r['benchmark']:48s} {r['mean_ns'] / 1e3:12.3f} µs{change}")
    print(f"appended {len(rows)} line(s) to {args.history}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
