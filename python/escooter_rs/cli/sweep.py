"""``escooter sweep SPEC.toml --out RESULTS.parquet``: a full-factorial design sweep.

The spec (TOML) names the base model ([study] preset and options, or model = "FILE"), the
road, the speeds and the factors: frame mass geometry, rider_mass_kg, pressure_bar, or any
model key path (tire_front.k_n_per_m, front_wheel.x_m, ...). Results are written chunk by
chunk as they complete; an interrupted sweep keeps its chunks and continues with --resume.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
from typing import Any

import numpy as np

from .._extras import require
from ..errors import ParameterError
from ..sweep.design import FACTOR_NAMES, design_from_toml
from ..sweep.persist import _CHUNK
from ..sweep.regression import eq13_seed001, fit_response_surface
from ..sweep.run import design_sweep
from .options import add_cluster_arguments, add_command, add_json_argument, cluster_from_args, emit_json, say

log = logging.getLogger(__name__)


def add_parser(sub: Any) -> None:
    p = add_command(
        sub,
        "sweep",
        help="full-factorial design sweep from a TOML spec (seed 001 Table 8: examples/seed001_table8.toml)",
        description=__doc__,
        examples=[
            "escooter sweep examples/seed001_table8.toml --out table8.parquet --realisations 2",
            "escooter sweep my_design.toml --out results.parquet --resume",
            "escooter sweep my_design.toml --out results.parquet --scheduler tcp://HOST:8786",
        ],
    )
    p.add_argument("spec", help="TOML design spec")
    p.add_argument(
        "--out",
        required=True,
        metavar="RESULTS.parquet",
        help="chunk directory (a parquet dataset), written as the sweep goes",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the sweep in --out (chunks on disk are kept; damaged ones are recomputed)",
    )
    add_cluster_arguments(
        p,
        scheduler_help="run the chunks on this Dask scheduler",
        threads_help="threads per chunk (default all cores; results do not depend on it)",
    )
    p.add_argument(
        "--realisations",
        type=int,
        metavar="N",
        help="realisations per point and speed (default: the spec's n_realisations)",
    )
    p.add_argument("--max-chunks", type=int, metavar="N", help="stop after this many new chunks (resume later)")
    p.add_argument("--no-fit", action="store_true", help="skip the response-surface fit and eq. 13 comparison")
    add_json_argument(p, "a summary of the sweep")
    p.set_defaults(func=run_sweep)


def _chunks_on_disk(out: str) -> int:
    from pathlib import Path

    p = Path(out)
    return sum(1 for q in p.iterdir() if _CHUNK.match(q.name)) if p.is_dir() else 0


def run_sweep(args: argparse.Namespace) -> int:
    require("pyarrow", "design sweeps (parquet results)")  # before any work or output
    d = design_from_toml(args.spec)
    if args.realisations is not None:
        d = dataclasses.replace(d, n_realisations=args.realisations)
        d.validate()
    log.info(
        "design: %d points × %d speeds × %d realisations = %d runs, %d chunks of %d points, seed %d",
        d.n_points,
        len(d.speeds_kmh),
        d.n_realisations,
        d.n_runs,
        d.n_batches,
        d.batch_points,
        d.seed,
    )
    try:
        r = design_sweep(
            d,
            out=args.out,
            resume=args.resume,
            max_chunks=args.max_chunks,
            **cluster_from_args(args),
        )
    except KeyboardInterrupt:
        kept = _chunks_on_disk(args.out)
        print(
            f"escooter sweep: interrupted: {kept} of {d.n_batches} chunks are kept in {args.out}; run the same "
            "command with --resume to finish",
            file=sys.stderr,
        )
        return 130
    rate = f" ({r.runs_computed / r.elapsed_s:.0f} runs/s)" if r.chunks_computed and r.elapsed_s > 0 else ""
    say(args, f"{r.chunks_computed} chunk(s) computed, {r.chunks_reused} reused, {r.elapsed_s:.1f} s{rate}")
    say(args, f"{r.n_failed_points} failed point(s) (recorded with their error); results in {args.out}")
    emit_json(
        args,
        {
            "out": args.out,
            "n_points": d.n_points,
            "n_chunks": d.n_batches,
            "chunks_computed": r.chunks_computed,
            "chunks_reused": r.chunks_reused,
            "complete": r.complete,
            "failed_points": r.n_failed_points,
            "elapsed_s": r.elapsed_s,
        },
    )
    if not r.complete:
        log.warning("sweep incomplete: run again with --resume to finish it")
        return 0
    if not args.no_fit:
        _report_fit(r, args)
    return 0


def _report_fit(r: Any, args: argparse.Namespace) -> None:
    df = r.to_pandas()
    channel = r.design.channels[0]
    col = f"{channel}_a_w_ms2_mean"
    try:
        fit = fit_response_surface(df, col, r.design.factor_names)
    except ParameterError as e:
        say(args, f"no response surface: {e}")
        return
    say(
        args,
        f"response surface of {col}: {len(fit.terms)} terms, n = {fit.n}, R² = {fit.r2:.4f}, adjusted R² = "
        f"{fit.adjusted_r2:.4f}",
    )
    ok = df[np.isfinite(df[col])]
    if (
        ok.empty
        or not set(r.design.factor_names) <= set(FACTOR_NAMES)
        or not np.isfinite(ok.frame_driver_iyy_origin_kgm2).all()
    ):
        return  # eq. 13 is about the frame's mass geometry with a rigid driver only
    # Eq. 13's m_s is the frame's mass; Iyy and the CoG are the frame + driver solid's (Table 9).
    m_s = ok["frame_mass_kg"].to_numpy() if "frame_mass_kg" in ok else np.full(len(ok), r.design.base.frame.mass_kg)
    pred = eq13_seed001(
        ok.speed_kmh.to_numpy(),
        m_s,
        ok.frame_driver_iyy_origin_kgm2.to_numpy(),
        ok.frame_driver_cog_z_m.to_numpy(),
        ok.frame_driver_cog_x_m.to_numpy(),
    )
    y = ok[col].to_numpy()
    say(
        args,
        f"seed 001 eq. 13 on the same points: mean {np.mean(pred):.3f} m/s² vs simulated {np.mean(y):.3f} m/s², RMS "
        f"difference {np.sqrt(np.mean((pred - y) ** 2)):.3f} m/s² (information: different road amplitude reading and "
        "model)",
    )
