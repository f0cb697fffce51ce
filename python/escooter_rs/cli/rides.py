"""``escooter rides DIR...``: a city's rides, in parallel, on one map of comfort and roughness.

Each DIR is a ride's folder (its *_Acc.csv and *_GNSS.csv) or a folder of such folders. Every
ride is run as ``escooter ride`` runs it, in --jobs local processes or on a Dask cluster
(--scheduler tcp://HOST:PORT, the 'dask' extra; the workers must see the same files); a bad
ride is reported and skipped, the others go on. Per-ride results are kept in OUT/rides/ with
a fingerprint of the ride's files and the settings: --resume recomputes none of those that
match. All segments are then put on road cells of --cell-m metres: per cell the number of
passes and rides, a_w at --ref-speed-kmh through an a_w ∝ v^n fit whose exponent comes from
the data (with its interval), and the roughness Gd(n0) and class, with 95 % intervals.
Written to OUT: cells.geojson, cells.parquet, cells.csv, rides.csv and city.html.
See docs/recordings.md, "A city's rides".
"""

from __future__ import annotations

import argparse
import logging
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import ParameterError
from ..ride.batch import RideTask, find_rides, fingerprint, load_record, run_dask, run_local
from ..ride.cells import aggregate_cells
from ..ride.city import write_city
from .options import add_command, add_json_argument, emit_json, model_from_args, model_label, say
from .ride import add_ride_arguments, segmentation_from_args

log = logging.getLogger(__name__)

_TABLE_COLUMNS = ["start_lat_deg", "start_lon_deg", "end_lat_deg", "end_lon_deg", "a_w_ms2", "speed_kmh", "gd_n0_m3"]


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "rides",
        help=(
            "many rides in parallel onto one map of road cells: comfort (speed-normalised) and roughness, with "
            "counts and intervals"
        ),
        description=__doc__,
        examples=[
            "escooter rides pavement_data/ --out city --jobs 2",
            "escooter rides pavement_data/ --out city --resume          # computes only what is not done",
            "escooter rides ride1/ ride2/ --cell-m 20 --ref-speed-kmh 18",
            "escooter rides pavement_data/ --out city --scheduler tcp://10.0.0.5:8786",
        ],
    )
    p.add_argument("dirs", nargs="+", metavar="DIR", help="a ride's folder, or a folder of ride folders")
    p.add_argument("--out", metavar="DIR", default="rides-map", help="folder for the per-ride results and the map")
    p.add_argument(
        "--jobs",
        type=int,
        metavar="N",
        help=f"local processes (default: the CPUs this process may use, here {_cpus()})",
    )
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run the rides on this Dask scheduler instead of local processes (the 'dask' extra)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the rides already done in --out whose files and settings are unchanged",
    )
    p.add_argument("--cell-m", type=float, default=10.0, metavar="M", help="side of the road cells, m")
    p.add_argument(
        "--ref-speed-kmh",
        type=float,
        metavar="KMH",
        help="speed the cells' a_w is normalised to, km/h (default: the segments' median speed)",
    )
    p.add_argument(
        "--no-parquet", action="store_true", help="do not write cells.parquet (it needs pyarrow, the 'sweep' extra)"
    )
    add_ride_arguments(p)
    add_json_argument(p, "the summary, the speed fit and each ride's status")
    p.set_defaults(func=run)


def _settings(args: argparse.Namespace) -> dict[str, Any]:
    seg = segmentation_from_args(args)
    s: dict[str, Any] = {
        "segment_m": seg.segment_m,
        "segment_s": seg.segment_s,
        "distance_from": args.distance_from,
        "min_speed_kmh": args.min_speed_kmh,
        "resample_hz": args.resample_hz,
        "max_jitter_frac": args.max_jitter_frac,
        "model_json": None,
        "sensor_channel": None,
    }
    if not args.no_roughness:
        s["model_json"] = model_from_args(args).to_json()
        s["sensor_channel"] = f"{args.sensor}_az"
    return s


def _tables(out: Path, names: list[str]) -> Iterator[pd.DataFrame]:
    """Each ok ride's segments, read one at a time (only the columns the map needs)."""
    for name in names:
        path = out / "rides" / f"{name}.csv"
        yield pd.read_csv(path, usecols=lambda c: c in _TABLE_COLUMNS)


def run(args: argparse.Namespace) -> int:
    for option, value, low in (("--cell-m", args.cell_m, 0.0), ("--ref-speed-kmh", args.ref_speed_kmh, 0.0)):
        if value is not None and not value > low:
            raise ParameterError(
                f"invalid {option} {value}: must be > 0", option.lstrip("-").replace("-", "_"), str(value), "> 0"
            )
    if args.jobs is not None and args.jobs < 1:
        raise ParameterError(f"invalid --jobs {args.jobs}: must be >= 1", "jobs", str(args.jobs), ">= 1")
    if args.jobs is not None and args.scheduler:
        raise ParameterError(
            "--jobs is for local processes: with --scheduler the cluster's workers run the rides",
            "jobs",
            str(args.jobs),
            "one of them",
        )
    out = Path(args.out)
    rides = find_rides(args.dirs)
    settings = _settings(args)
    if (out / "rides").is_dir() and any((out / "rides").glob("*.json")) and not args.resume:
        raise ParameterError(
            f"{out} already holds ride results: add --resume to keep the unchanged ones and compute the rest, or "
            "choose another --out",
            "out",
            str(out),
            "--resume, or a new --out",
        )
    tasks, reused = [], 0
    for ride in rides:
        fp = fingerprint(ride, settings)
        rec = load_record(out, ride.name) if args.resume else None
        if (
            rec is not None
            and rec.get("fingerprint") == fp
            and (rec.get("status") != "ok" or (out / "rides" / f"{ride.name}.csv").is_file())
        ):
            reused += 1
            continue
        tasks.append(RideTask(ride.name, str(ride), str(out), settings, fp))
    jobs = 1 if args.scheduler else (args.jobs or _cpus())
    say(
        args,
        f"{len(rides)} rides: {reused} kept from {out}, {len(tasks)} to compute"
        + ("" if args.scheduler else f" in {min(jobs, max(1, len(tasks)))} process(es)"),
    )
    outcomes = run_dask(tasks, args.scheduler) if args.scheduler else run_local(tasks, min(jobs, max(1, len(tasks))))
    for k, o in enumerate(outcomes, 1):
        if o["status"] == "ok":
            log.info("[%d/%d] %s", k, len(tasks), o["ride"])
        else:
            log.warning("[%d/%d] %s failed: %s", k, len(tasks), o["ride"], o["error"])
    records = []
    for ride in rides:
        rec = load_record(out, ride.name) or {
            "ride": ride.name,
            "status": "failed",
            "error": "no result was written (the worker stopped)",
        }
        s = rec.get("summary") or {}
        records.append(
            {
                "ride": ride.name,
                "status": rec.get("status"),
                "error": rec.get("error") or "",
                "segments": s.get("segments"),
                "distance_m": s.get("distance_m"),
                "duration_s": s.get("duration_s"),
                "a_w_ms2": s.get("a_w_ms2"),
                "band_limited": s.get("band_limited"),
                "tilt_deg": s.get("tilt_deg"),
                "path": str(ride),
            }
        )
    table = pd.DataFrame(records)
    ok_names = [str(r["ride"]) for r in records if r["status"] == "ok" and r["segments"]]
    failed = [r for r in records if r["status"] != "ok"]
    for r in failed:
        say(args, f"  skipped {r['ride']}: {r['error']}")
    if not ok_names:
        raise ParameterError(
            f"none of the {len(rides)} rides could be read: nothing to map (see the reasons above)",
            "dirs",
            str(args.dirs[0]),
            "rides",
        )
    cmap = aggregate_cells(
        _tables(out, ok_names), cell_m=args.cell_m, ref_speed_kmh=args.ref_speed_kmh, min_speed_kmh=args.min_speed_kmh
    )
    label = "" if args.no_roughness else model_label(args) + f", sensor {args.sensor}"
    notes = [f"{r['ride']}: {r['error']}" for r in failed]
    paths = write_city(cmap, table, out, notes=notes, model_label=label, parquet=not args.no_parquet)
    fit = cmap.fit
    say(
        args,
        f"mapped {len(ok_names)} rides ({cmap.n_segments} segments) onto {len(cmap.cells)} cells of {args.cell_m:g} "
        f"m; {len(failed)} skipped",
    )
    say(
        args,
        f"  a_w ∝ v^n: n = {fit.exponent:.2f} (95 % {fit.lo:.2f} to {fit.hi:.2f}; {fit.method}); a_w normalised to "
        f"{cmap.ref_speed_kmh:g} km/h",
    )
    say(args, "  wrote " + ", ".join(str(p) for p in paths.values()))
    emit_json(
        args,
        {
            "rides": len(rides),
            "computed": len(tasks),
            "kept": reused,
            "mapped": ok_names,
            "failed": [{"ride": r["ride"], "error": r["error"]} for r in failed],
            "segments": cmap.n_segments,
            "cells": len(cmap.cells),
            "speed_exponent": fit.to_dict(),
            "ref_speed_kmh": cmap.ref_speed_kmh,
            "model": label,
            "outputs": {k: str(v) for k, v in paths.items()},
        },
    )
    return 0
