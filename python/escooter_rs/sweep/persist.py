"""Incremental persistence of design sweeps: one parquet chunk per batch of
design points, in a directory that is itself a parquet dataset.

Layout of ``OUT`` (e.g. ``results.parquet/``)::

    _manifest.json          the design (plain data) and its fingerprint
    chunk-000000.parquet    batch 0: points [0, B) × speeds, one row each
    chunk-000001.parquet    ...

A chunk is written to a temporary name and renamed into place, so a chunk
file either exists whole or not at all: a sweep killed at any moment
resumes by recomputing only the batches whose chunk is missing. Batches are
pure functions of the design (same seed, same realisation indices), so the
combined table of a resumed sweep equals an uninterrupted one bit for bit.
``pandas.read_parquet(OUT)`` reads the directory (files starting with ``_``
are ignored by parquet readers).
"""

from __future__ import annotations

import json
import logging
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .._extras import require
from ..errors import ParameterError
from .result import COMFORT_FIGURES, HOLDING_FIGURES, WHEELS

__all__ = ["ChunkStore", "chunk_schema", "read_results", "FORMAT"]

log = logging.getLogger(__name__)

FORMAT = "escooter-sweep/1"
MANIFEST = "_manifest.json"
_CHUNK = re.compile(r"^chunk-(\d{6})\.parquet$")

STATS = ("mean", "std", "ci95_lo", "ci95_hi")
GEOMETRY = (
    "body_mass_kg",
    "body_cog_x_m",
    "body_cog_z_m",
    "body_iyy_cog_kgm2",
    "rk4_dt_limit_s",
    "frame_driver_mass_kg",
    "frame_driver_cog_x_m",
    "frame_driver_cog_z_m",
    "frame_driver_iyy_origin_kgm2",
)


def _pa() -> Any:
    return require("pyarrow", "design sweeps (parquet results)")


def figure_columns(channels: Sequence[str]) -> list[str]:
    """Names of the figure columns: ``<channel>_<figure>_<stat>`` and ``<wheel>_<figure>_<stat>``."""
    cols = [f"{c}_{f}_{s}" for c in channels for f in COMFORT_FIGURES for s in STATS]
    cols += [f"{w}_{f}_{s}" for w in WHEELS for f in HOLDING_FIGURES for s in STATS]
    return cols


def chunk_schema(factor_names: Sequence[str], channels: Sequence[str], keep_runs: bool = False) -> Any:
    """The one schema every chunk of a design has (explicit, so an all-null column keeps its type)."""
    pa = _pa()
    fields = [pa.field("point", pa.int64()), pa.field("speed_kmh", pa.float64())]
    fields += [pa.field(n, pa.float64()) for n in factor_names]
    fields += [pa.field("seed", pa.int64()), pa.field("n_realisations", pa.int64())]
    fields += [
        pa.field("status", pa.string()),
        pa.field("error", pa.string()),
        pa.field("n_failed_runs", pa.int64()),
        pa.field("n_ok_runs", pa.int64()),
    ]
    fields += [pa.field(n, pa.float64()) for n in GEOMETRY]
    fields += [pa.field(n, pa.float64()) for n in figure_columns(channels)]
    if keep_runs:
        fields += [pa.field(f"{c}_a_w_ms2_runs", pa.list_(pa.float64())) for c in channels]
    return pa.schema(fields)


def _durable_replace(tmp: Path, final: Path) -> None:
    """Rename ``tmp`` (already written and fsynced) over ``final`` and sync the directory,
    so that after a crash the name points at complete data or at nothing."""
    os.replace(tmp, final)
    try:
        fd = os.open(final.parent, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory handles
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync(path: Path) -> None:
    with open(path, "rb+") as fh:
        fh.flush()
        os.fsync(fh.fileno())


class ChunkStore:
    """The chunk directory of one sweep.

    Opening checks the manifest: a directory holding another design is refused,
    and so is an existing non-empty one unless ``resume`` is true. Every chunk and the
    manifest are written to a temporary name, fsynced, then renamed (and the directory
    synced): a crash or a full disk leaves either the whole file or none. A chunk that
    is damaged all the same (a truncated file from an unsynced rename on another tool's
    watch) is found when the sweep resumes: it is named, moved aside as
    ``.chunk-NNNNNN.parquet.damaged`` (nothing is deleted) and recomputed.
    """

    def __init__(
        self,
        path: str | Path,
        design_dict: dict[str, Any],
        fingerprint: str,
        n_chunks: int,
        *,
        resume: bool,
        schema: Any = None,
    ) -> None:
        self.path = Path(path)
        self.n_chunks = n_chunks
        self.schema = schema
        self.damaged: list[str] = []
        manifest = {"format": FORMAT, "fingerprint": fingerprint, "n_chunks": n_chunks, "design": design_dict}
        mpath = self.path / MANIFEST
        if self.path.exists() and not self.path.is_dir():
            raise ParameterError(
                f"output {str(self.path)!r} exists and is not a directory",
                "out",
                str(self.path),
                "a new or sweep directory",
            )
        if self.path.is_dir() and any(self.path.iterdir()):
            if not mpath.exists():
                raise ParameterError(
                    f"output {str(self.path)!r} is a non-empty directory that is not a sweep",
                    "out",
                    str(self.path),
                    "a new or sweep directory",
                )
            try:
                old = json.loads(mpath.read_text())
            except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
                raise ParameterError(
                    f"the sweep's manifest {str(mpath)!r} is damaged ({type(e).__name__}: {e}); its chunks cannot be "
                    "matched to a design: move the directory aside and start the sweep again",
                    "out",
                    str(self.path),
                    "a sweep directory with a readable manifest",
                ) from None
            if old.get("fingerprint") != fingerprint:
                raise ParameterError(
                    f"output {str(self.path)!r} holds a different design (fingerprint "
                    f"{old.get('fingerprint', '?')[:12]}…); use another `out`",
                    "out",
                    str(self.path),
                    "the same design to resume",
                )
            if not resume:
                raise ParameterError(
                    f"output {str(self.path)!r} already holds this sweep; continue it with `resume`",
                    "out",
                    str(self.path),
                    "resume, or a new directory",
                )
        else:
            self.path.mkdir(parents=True, exist_ok=True)
            tmp = mpath.with_name(f".{MANIFEST}.{os.getpid()}.tmp")
            tmp.write_text(json.dumps(manifest, indent=1, sort_keys=True))
            _fsync(tmp)
            _durable_replace(tmp, mpath)

    def chunk_path(self, k: int) -> Path:
        return self.path / f"chunk-{k:06d}.parquet"

    def _readable(self, p: Path) -> str | None:
        """None if the chunk reads whole (with the sweep's schema), else why not."""
        import pyarrow.parquet as pq

        try:
            pq.read_table(p, schema=self.schema)
        except Exception as e:  # noqa: BLE001 - any failure to read means damaged (ArrowInvalid, OSError, ...)
            return f"{type(e).__name__}: {e}"
        return None

    def done(self) -> set[int]:
        """Indices of the complete chunks on disk. Partial writes have a temporary name and do not
        count; a damaged chunk is moved aside (logged, listed in ``damaged``) and so does not count."""
        out = set()
        for p in sorted(self.path.iterdir()):
            m = _CHUNK.match(p.name)
            if not m or int(m.group(1)) >= self.n_chunks:
                continue
            why = self._readable(p)
            if why is None:
                out.add(int(m.group(1)))
                continue
            aside = p.with_name(f".{p.name}.damaged")
            os.replace(p, aside)
            self.damaged.append(p.name)
            log.warning("sweep chunk %s is damaged (%s): moved aside as %s, recomputing it", p, why, aside.name)
        return out

    def write(self, k: int, table: Any) -> None:
        import pyarrow.parquet as pq

        final = self.chunk_path(k)
        # A dot prefix keeps a half-written file out of parquet readers; rename is atomic.
        tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp")
        pq.write_table(table, tmp)
        _fsync(tmp)
        _durable_replace(tmp, final)

    def read(self, schema: Any = None) -> Any:
        return read_results(self.path, schema=schema)


def read_results(path: str | Path, schema: Any = None) -> Any:
    """The combined table of a sweep directory, chunks in order (a pyarrow Table)."""
    pa = _pa()
    import pyarrow.parquet as pq

    p = Path(path)
    names = sorted(q.name for q in p.iterdir() if _CHUNK.match(q.name))
    tables = [pq.read_table(p / n, schema=schema) for n in names]
    if not tables:
        return schema.empty_table() if schema is not None else pa.table({})
    return pa.concat_tables(tables)
