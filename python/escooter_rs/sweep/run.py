"""Running a design sweep: batches of design points through the Monte-Carlo engine,
persisted chunk by chunk (:mod:`.persist`), locally or on Dask (:mod:`.dask`)."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._progress import progress_callback
from ..errors import ParameterError
from . import dask
from .design import Design, PointPlan
from .engine import monte_carlo
from .persist import GEOMETRY, STATS, ChunkStore, _pa, chunk_schema
from .result import COMFORT_FIGURES, HOLDING_FIGURES, WHEELS
from .stats import summarise

__all__ = ["run_batch", "design_sweep", "SweepResult"]


def run_batch(design: Design, k: int, n_threads: int | None = None) -> Any:
    """Batch ``k`` of the design as a pyarrow Table: one row per (point, speed), failed points included.

    A pure function of (design, k): the realisations are the design's seed and indices
    0..R-1 whatever the batch, the thread count or the machine (Dask workers call it too).
    """
    plans = design.plans(design.batch_range(k))
    valid = [p for p in plans if p.model is not None]
    result = _simulate_points(design, valid, n_threads)
    schema = chunk_schema(design.factor_names, design.channels, design.keep_runs)
    cols: dict[str, list[Any]] = {n: [] for n in schema.names}
    summ: dict[str, dict[str, Any]] = {}
    errors = None
    if result is not None:
        summ = _summaries(design, result)
        errors = _failed_runs(design, result, len(valid))
    vi = 0
    for p in plans:
        for j, v in enumerate(design.speeds_kmh):
            _append_point(cols, design, p, v)
            if p.model is None or result is None:
                _append_failed_point(cols, design, p, summ)
            else:
                _append_runs(cols, design, p, v, result, summ, errors, vi, j)
        if p.model is not None:
            vi += 1
    return _pa().table(cols, schema=schema)


def _simulate_points(design: Design, valid: list[PointPlan], n_threads: int | None) -> Any:
    """The Monte-Carlo result of the batch's valid points, or None where none is valid."""
    if not valid:
        return None
    return monte_carlo(
        [p.model for p in valid],  # type: ignore[misc]
        design.road,
        speeds_kmh=design.speeds_kmh,
        n_realisations=int(design.n_realisations),
        seed=int(design.seed),
        length_m=design.length_m,
        dt_s=design.dt_s,
        weighting=design.weighting,
        channels=design.channels,
        n_threads=n_threads,
        settle_s=design.settle_s,
        progress=False,
    )


def _summaries(design: Design, result: Any) -> dict[str, dict[str, Any]]:
    """Summaries over realisations, per (valid point, speed), keyed ``<channel or wheel>_<figure>``."""
    summ: dict[str, dict[str, Any]] = {}
    for c in design.channels:
        for f in COMFORT_FIGURES:
            summ[f"{c}_{f}"] = summarise(result.comfort[c][f], axis=-1)
    for w in WHEELS:
        for f in HOLDING_FIGURES:
            summ[f"{w}_{f}"] = summarise(result.holding[w][f], axis=-1)
    return summ


def _failed_runs(design: Design, result: Any, n_valid: int) -> np.ndarray:
    """Whether each run failed, shaped (valid point, speed, realisation)."""
    S, R = len(design.speeds_kmh), int(design.n_realisations)
    return np.array([e is not None for e in result.errors]).reshape(n_valid, S, R)


def _append_point(cols: dict[str, list[Any]], design: Design, p: PointPlan, v: float) -> None:
    """The columns every row has: the point, its speed, factors, seed and geometry."""
    cols["point"].append(p.index)
    cols["speed_kmh"].append(float(v))
    for n in design.factor_names:
        cols[n].append(p.values[n])
    cols["seed"].append(int(design.seed))
    cols["n_realisations"].append(int(design.n_realisations))
    for n in GEOMETRY:
        cols[n].append(float(p.geometry[n]))


def _append_failed_point(cols: dict[str, list[Any]], design: Design, p: PointPlan, summ: dict[str, Any]) -> None:
    """A point with no model (or a batch with no result): failed, its figures NaN."""
    R, nan = int(design.n_realisations), math.nan
    cols["status"].append("failed")
    cols["error"].append(p.error)
    cols["n_failed_runs"].append(R)
    cols["n_ok_runs"].append(0)
    for key in summ or _figure_keys(design):
        for s in STATS:
            cols[f"{key}_{s}"].append(nan)
    if design.keep_runs:
        for c in design.channels:
            cols[f"{c}_a_w_ms2_runs"].append([nan] * R)


def _append_runs(
    cols: dict[str, list[Any]],
    design: Design,
    p: PointPlan,
    v: float,
    result: Any,
    summ: dict[str, dict[str, Any]],
    errors: Any,
    vi: int,
    j: int,
) -> None:
    """A simulated (point, speed): its status, the first failed run's error, the summaries and runs."""
    S, R = len(design.speeds_kmh), int(design.n_realisations)
    failed = int(errors[vi, j].sum())
    first = None
    if failed:
        base = (vi * S + j) * R
        first = next(e for e in result.errors[base : base + R] if e is not None)
    cols["status"].append("ok" if failed == 0 else ("failed" if failed == R else "runs_failed"))
    cols["error"].append(
        None if first is None else f"point {p.index}, {v} km/h: {failed} of {R} runs failed; first: {first}"
    )
    cols["n_failed_runs"].append(failed)
    cols["n_ok_runs"].append(R - failed)
    for key, s_ in summ.items():
        for s in STATS:
            cols[f"{key}_{s}"].append(float(s_[s][vi, j]))
    if design.keep_runs:
        for c in design.channels:
            cols[f"{c}_a_w_ms2_runs"].append([float(a) for a in result.comfort[c]["a_w_ms2"][vi, j]])


def _figure_keys(design: Design) -> list[str]:
    return [f"{c}_{f}" for c in design.channels for f in COMFORT_FIGURES] + [
        f"{w}_{f}" for w in WHEELS for f in HOLDING_FIGURES
    ]


@dataclass
class SweepResult:
    """Results of a design sweep: one row per (point, speed) in ``table`` (pyarrow).

    ``complete`` is false when the sweep stopped early (``max_chunks``); run it again
    with ``resume=True`` to finish it.
    """

    design: Design
    table: Any
    complete: bool
    chunks_computed: int
    chunks_reused: int
    elapsed_s: float
    out: Path | None = None
    points_computed: int = 0

    @property
    def runs_computed(self) -> int:
        """Simulations run by this call (points computed × speeds × realisations)."""
        return self.points_computed * len(self.design.speeds_kmh) * int(self.design.n_realisations)

    def to_pandas(self) -> Any:
        return self.table.to_pandas()

    @property
    def n_failed_points(self) -> int:
        import pyarrow.compute as pc

        failed = self.table.filter(pc.equal(self.table["status"], "failed"))
        return len(set(failed["point"].to_pylist()))

    def dataset(self) -> Any:
        """An ``xarray.Dataset`` with one dimension per factor plus ``speed_kmh`` (units as attributes)."""
        df = self.to_pandas()
        keep = [c for c in df.columns if not c.endswith("_runs") and c not in ("point",)]
        ds = df[keep].set_index([*self.design.factor_names, "speed_kmh"]).to_xarray()
        for name in ds.data_vars:
            unit = _unit_of(str(name))
            if unit:
                ds[name].attrs["units"] = unit
        for name in (*self.design.factor_names, "speed_kmh"):
            ds[name].attrs["units"] = _unit_of(name) or "km/h"
        ds.attrs.update(
            {
                "seed": int(self.design.seed),
                "n_realisations": int(self.design.n_realisations),
                "design": json.dumps(self.design.to_dict()),
            }
        )
        return ds


_SUFFIX_UNITS = (
    ("_kgm2", "kg·m²"),
    ("_kg", "kg"),
    ("_m", "m"),
    ("_s", "s"),
    ("_kmh", "km/h"),
    ("_ms2", "m/s²"),
    ("_ms175", "m/s^1.75"),
    ("_n", "N"),
)


def _unit_of(name: str) -> str | None:
    base = name
    for stat in ("_mean", "_std", "_ci95_lo", "_ci95_hi"):
        if base.endswith(stat):
            base = base[: -len(stat)]
    for suffix, unit in _SUFFIX_UNITS:
        if base.endswith(suffix):
            return unit
    return None


def design_sweep(
    design: Design,
    *,
    out: str | Path | None = None,
    resume: bool = False,
    client: Any = None,
    scheduler: str | None = None,
    n_threads: int | None = None,
    progress: Any = None,
    max_chunks: int | None = None,
    connect_timeout_s: float = 5.0,
) -> SweepResult:
    """Run a design: every point at every speed, batches of ``design.batch_points`` points.

    Parameters
    ----------
    out : path, optional
        Chunk directory (a parquet dataset); each batch is written as it completes.
    resume : bool
        Continue a sweep in ``out``: batches already on disk are read, not recomputed.
    client, scheduler : dask.distributed.Client or "tcp://HOST:PORT", optional
        Run the batches on a Dask cluster (results identical to the local run).
        Default: this process, all cores, no Dask.
    n_threads : int, optional
        Threads per batch (default all cores; results do not depend on it).
    progress : callable or bool, optional
        ``f(points_done, points_total)`` after each batch (raising from it stops the sweep;
        what was written stays), or a tqdm bar (default on a terminal).
    max_chunks : int, optional
        Stop after computing this many new chunks (``complete`` is then false).
    """
    t0 = time.perf_counter()
    pa = _pa()
    if client is not None and scheduler is not None:
        raise ParameterError(
            "give `client` or `scheduler`, not both", "scheduler", repr(scheduler), "one of client | scheduler"
        )
    # Every check (spec, geometry, RK4 step of every valid point) before any work.
    design.check_points()
    if scheduler is not None:
        client = dask.connect(scheduler, timeout_s=connect_timeout_s)
    schema = chunk_schema(design.factor_names, design.channels, design.keep_runs)
    store = (
        ChunkStore(out, design.to_dict(), design.fingerprint(), design.n_batches, resume=resume, schema=schema)
        if out is not None
        else None
    )
    done = store.done() if store is not None else set()
    todo = [k for k in range(design.n_batches) if k not in done]
    if max_chunks is not None:
        todo = todo[: max(int(max_chunks), 0)]
    memory: dict[int, Any] = {}
    points_done = sum(len(design.batch_range(k)) for k in done)
    cb, bar = _progress(progress, design.n_points)
    if cb is not None and done:
        cb(points_done, design.n_points)

    def keep(k: int, table: Any) -> None:
        nonlocal points_done
        if store is not None:
            store.write(k, table)
        else:
            memory[k] = table
        points_done += len(design.batch_range(k))
        if cb is not None:
            cb(points_done, design.n_points)

    try:
        if client is not None:
            for k, table in dask.run_batches(client, run_batch, design, todo, n_threads=n_threads):
                keep(k, table)
        else:
            for k in todo:
                keep(k, run_batch(design, k, n_threads))
    finally:
        if bar is not None:
            bar.close()
        if scheduler is not None and client is not None:
            client.close()
    if store is not None:
        table = store.read(schema)
        complete = len(store.done()) == design.n_batches
    else:
        table = pa.concat_tables([memory[k] for k in sorted(memory)]) if memory else schema.empty_table()
        complete = len(memory) == design.n_batches
    computed = sum(len(design.batch_range(k)) for k in todo)
    return SweepResult(
        design,
        table,
        complete,
        len(todo),
        len(done),
        time.perf_counter() - t0,
        Path(out) if out is not None else None,
        computed,
    )


def _progress(progress: Any, total: int) -> tuple[Any, Any]:
    # The same bar as monte_carlo's, counting design points.
    return progress_callback(progress, total, unit="point", desc="escooter sweep")
