"""Many rides, each on its own: found in folders, run in parallel, kept on disk, resumable.

Each ride is a task of its own (local processes or Dask workers): it reads its files, writes
its segment table to ``OUT/rides/<ride>.csv`` and then its record ``OUT/rides/<ride>.json``
(status ``ok`` or ``failed`` with the error, the summary, and the fingerprint), each through a
temporary name renamed into place, so a record exists whole or not at all. A bad ride is a
``failed`` record: it is reported and the others go on.

The fingerprint is a SHA-256 over the ride folder's files (names, sizes and modification
times) and every setting that changes a figure (segments, distance source, speeds, the
model and sensor, the package version). ``--resume`` keeps every record whose fingerprint
matches (failed ones too: the same files fail the same way) and computes only the rest.
A worker holds one ride at a time, and the parent a few numbers per ride, so memory does not
grow with the number of rides.
"""

from __future__ import annotations

import functools
import hashlib
import json
import logging
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import EscooterError, ParameterError
from .outputs import finite

__all__ = [
    "RideTask",
    "find_rides",
    "fingerprint",
    "run_ride_task",
    "run_local",
    "run_dask",
    "load_record",
    "RECORD_FORMAT",
]

log = logging.getLogger(__name__)

RECORD_FORMAT = "escooter-ride/1"
_ACC_HINTS = ("acc", "accel")


@dataclass(frozen=True)
class RideTask:
    """One ride to run: its folder (or its Acc file's folder), where its record goes, and the settings."""

    name: str
    path: str
    out_dir: str
    settings: dict[str, Any]
    fingerprint: str


def _is_ride_folder(p: Path) -> bool:
    return any(f.is_file() and any(h in f.stem.lower() for h in _ACC_HINTS) for f in p.iterdir())


def find_rides(dirs: Sequence[str | Path]) -> list[Path]:
    """The ride folders among ``dirs``: each is a ride (it holds an accelerometer file) or holds
    rides (its sub-folders, a folder without any accelerometer file counted as a broken ride)."""
    out: list[Path] = []
    for d in dirs:
        p = Path(d)
        if not p.is_dir():
            raise ParameterError(
                f"{p} is not a folder: give folders of rides (each ride a folder of *_Acc.csv, *_GNSS.csv)",
                "dirs",
                str(p),
                "folders",
            )
        if _is_ride_folder(p):
            out.append(p)
            continue
        subs = sorted(s for s in p.iterdir() if s.is_dir() and not s.name.startswith("."))
        if not subs:
            raise ParameterError(
                f"{p} holds no ride: no *_Acc.csv in it and no ride folders under it",
                "dirs",
                str(p),
                "folders of rides",
            )
        out.extend(subs)
    names = [p.name for p in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ParameterError(
            f"two rides have the same folder name ({', '.join(dup[:3])}): their results would overwrite each other",
            "dirs",
            dup[0],
            "unique names",
        )
    return out


def fingerprint(ride: Path, settings: dict[str, Any]) -> str:
    """SHA-256 of the ride's files (name, size, mtime) and the settings (see the module doc)."""
    files = sorted((f.name, f.stat().st_size, f.stat().st_mtime_ns) for f in ride.iterdir() if f.is_file())
    doc = json.dumps(
        {"format": RECORD_FORMAT, "version": __version__, "files": files, "settings": settings},
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(doc.encode()).hexdigest()


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def load_record(out_dir: Path, name: str) -> dict[str, Any] | None:
    """The ride's record in ``out_dir`` (None if missing or unreadable)."""
    p = Path(out_dir) / "rides" / f"{name}.json"
    try:
        rec = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    return rec if isinstance(rec, dict) and rec.get("format") == RECORD_FORMAT else None


@functools.lru_cache(maxsize=8)
def _curve(model_json: str, channel: str, band_edge_hz: float | None) -> Any:
    from ..model import ScooterModel
    from .roughness import response_curve

    return response_curve(ScooterModel.from_dict(json.loads(model_json)), channel, band_edge_hz=band_edge_hz)


def run_ride_task(task: RideTask) -> dict[str, Any]:
    """Run one ride and write its record (never raises for a bad ride: the record says why)."""
    from .analyse import analyse_ride
    from .segments import Segmentation

    s = task.settings
    out = Path(task.out_dir) / "rides"
    out.mkdir(parents=True, exist_ok=True)
    record: dict[str, Any] = {
        "format": RECORD_FORMAT,
        "ride": task.name,
        "path": task.path,
        "fingerprint": task.fingerprint,
    }
    # The reader's notes go to the record, not to the log of a run over hundreds of rides.
    reader_log = logging.getLogger("escooter_rs.recording")
    level = reader_log.level
    reader_log.setLevel(logging.WARNING)
    try:
        curve: Callable[[float | None, tuple[float, ...]], Any] | None = None
        if s.get("model_json"):
            model_json, channel = s["model_json"], s["sensor_channel"]
            # The whole speed grid, computed once per worker and band, serves every ride.
            curve = lambda edge, _speeds: _curve(model_json, channel, edge)  # noqa: E731
        result = analyse_ride(
            task.path,
            segmentation=Segmentation(segment_m=s.get("segment_m"), segment_s=s.get("segment_s")),
            curve=curve,
            distance_from=s.get("distance_from", "auto"),
            min_speed_kmh=s.get("min_speed_kmh", 3.0),
            resample_hz=s.get("resample_hz"),
            max_jitter_frac=s.get("max_jitter_frac"),
        )
        table_path = out / f"{task.name}.csv"
        tmp = table_path.with_name(f".{table_path.name}.tmp-{os.getpid()}")
        result.segments.to_csv(tmp, index=False, float_format="%.10g")
        os.replace(tmp, table_path)
        record.update(status="ok", error=None, summary=result.summary(), table=table_path.name)
    except (EscooterError, OSError, ValueError) as e:
        record.update(status="failed", error=f"{type(e).__name__}: {e}", summary=None, table=None)
    except Exception as e:  # noqa: BLE001 - a bug met on one ride fails that ride, not the others; the record says it is one
        record.update(
            status="failed",
            error=f"internal error (please report it): {type(e).__name__}: {e}",
            summary=None,
            table=None,
        )
    finally:
        reader_log.setLevel(level)
    _atomic_write(out / f"{task.name}.json", json.dumps(finite(record), allow_nan=False, default=str))
    return {"ride": task.name, "status": record["status"], "error": record["error"]}


def run_local(tasks: Sequence[RideTask], jobs: int) -> Iterator[dict[str, Any]]:
    """Run the tasks in ``jobs`` local processes (in this one for ``jobs == 1``), yielding each outcome as it ends."""
    if jobs <= 1:
        for t in tasks:
            yield run_ride_task(t)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # Fresh interpreters (spawn): a forked copy of a process whose Rust core runs threads is unsafe.
    with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(run_ride_task, t): t for t in tasks}
        for fut in as_completed(futures):
            try:
                yield fut.result()
            except Exception as e:  # noqa: BLE001 - a worker that died (killed, out of memory) fails its ride only
                t = futures[fut]
                yield {"ride": t.name, "status": "failed", "error": f"worker failed: {type(e).__name__}: {e}"}


def run_dask(tasks: Sequence[RideTask], scheduler: str) -> Iterator[dict[str, Any]]:
    """Run the tasks on the Dask cluster at ``scheduler`` (the workers must see the same files)."""
    from ..sweep.dask import _distributed, connect

    distributed = _distributed()
    client = connect(scheduler)
    try:
        futures = {
            client.submit(run_ride_task, t, pure=False, key=f"escooter-ride-{t.fingerprint[:16]}-{t.name}"): t
            for t in tasks
        }
        for fut in distributed.as_completed(list(futures), loop=client.loop):
            try:
                yield fut.result()
            except Exception as e:  # noqa: BLE001 - a task that died on its worker fails its ride only
                yield {
                    "ride": futures[fut].name,
                    "status": "failed",
                    "error": f"worker failed: {type(e).__name__}: {e}",
                }
    finally:
        client.close()
