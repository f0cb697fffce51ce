"""``escooter sweep SPEC.toml --out RESULTS.parquet``: a full-factorial design sweep."""

from __future__ import annotations

import argparse
import sys
from typing import Any

import numpy as np


def add_parser(sub: Any) -> None:
    p = sub.add_parser("sweep", help="full-factorial design sweep from a TOML spec (seed 001 Table 8: examples/seed001_table8.toml)")
    p.add_argument("spec", help="TOML design spec")
    p.add_argument("--out", required=True, metavar="RESULTS.parquet", help="chunk directory (a parquet dataset), written as the sweep goes")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out (batches on disk are kept)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the batches on this Dask scheduler")
    p.add_argument("--connect-timeout-s", type=float, default=5.0, help="give up on an unanswering scheduler after this long")
    p.add_argument("--threads", type=int, help="threads per batch (default all cores)")
    p.add_argument("--realisations", type=int, help="override the spec's n_realisations")
    p.add_argument("--max-chunks", type=int, help="stop after this many new chunks (resume later)")
    p.add_argument("--no-fit", action="store_true", help="skip the response-surface fit and eq. 13 comparison")
    p.set_defaults(func=run_sweep)


def run_sweep(args: argparse.Namespace) -> int:
    import dataclasses

    from ..sweep.design import design_from_toml
    from ..sweep.run import design_sweep

    d = design_from_toml(args.spec)
    if args.realisations is not None:
        d = dataclasses.replace(d, n_realisations=args.realisations)
    print(f"design: {d.n_points} points × {len(d.speeds_kmh)} speeds × {d.n_realisations} realisations = {d.n_runs} runs, "
          f"{d.n_batches} chunks of {d.batch_points} points, seed {d.seed}")
    r = design_sweep(d, out=args.out, resume=args.resume, scheduler=args.scheduler, n_threads=args.threads, max_chunks=args.max_chunks, connect_timeout_s=args.connect_timeout_s)
    done_runs = r.runs_computed
    print(f"{r.chunks_computed} chunk(s) computed, {r.chunks_reused} reused, {r.elapsed_s:.1f} s"
          + (f" ({done_runs / r.elapsed_s:.0f} runs/s)" if r.chunks_computed and r.elapsed_s > 0 else ""))
    print(f"{r.n_failed_points} failed point(s) (recorded with their error); results in {args.out}")
    if not r.complete:
        print("sweep incomplete: run again with --resume to finish it", file=sys.stderr)
        return 0
    if not args.no_fit:
        _report_fit(r)
    return 0


def _report_fit(r: Any) -> None:
    from ..errors import ParameterError
    from ..sweep.regression import eq13_seed001, fit_response_surface

    df = r.to_pandas()
    channel = r.design.channels[0]
    col = f"{channel}_a_w_ms2_mean"
    try:
        fit = fit_response_surface(df, col, r.design.factor_names)
    except ParameterError as e:
        print(f"no response surface: {e}")
        return
    print(f"response surface of {col}: {len(fit.terms)} terms, n = {fit.n}, R² = {fit.r2:.4f}, adjusted R² = {fit.adjusted_r2:.4f}")
    ok = df[np.isfinite(df[col])]
    if ok.empty:
        return
    # Eq. 13's m_s is the frame's mass; Iyy and the CoG are the frame + driver solid's (Table 9).
    m_s = ok["frame_mass_kg"].to_numpy() if "frame_mass_kg" in ok else np.full(len(ok), r.design.base.frame.mass_kg)
    pred = eq13_seed001(ok.speed_kmh.to_numpy(), m_s, ok.frame_driver_iyy_origin_kgm2.to_numpy(), ok.frame_driver_cog_z_m.to_numpy(), ok.frame_driver_cog_x_m.to_numpy())
    y = ok[col].to_numpy()
    print(f"seed 001 eq. 13 on the same points: mean {np.mean(pred):.3f} m/s² vs simulated {np.mean(y):.3f} m/s², "
          f"RMS difference {np.sqrt(np.mean((pred - y) ** 2)):.3f} m/s² (information: different road amplitude reading and model)")
