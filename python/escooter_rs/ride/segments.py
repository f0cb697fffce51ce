"""A ride cut into segments by distance or by time, with the comfort figures of each.

The record is weighted once, as a whole (:mod:`.weighting`), so no segment restarts a
filter from rest. Segment i's figures
are the measures of ``docs/comfort.md`` over its samples k (dt = 1/fs):

```text
a_w,i  = [ (1/N_i) Σ a_w(t_k)² ]^½                    m/s²
MTVV_i = max_k  a_w,τ(t_k)   (running RMS, τ = 1 s)    m/s²
VDV_i  = [ Σ a_w(t_k)⁴ dt ]^¼                         m/s^1.75
CF_i   = max_k |a_w(t_k)| / a_w,i
a_v,i  = [ a_wx,i² + a_wy,i² + a_wz,i² ]^½             (ISO 2631-1 eq. 10, comfort: k = 1)
```

Segment edges are every ``segment_m`` metres along the GNSS track's distance, or every
``segment_s`` seconds; a last segment shorter than half the others joins the one before.
Only the part of the recording the GNSS fixes span is cut (the rest has no position).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pandas as pd

from .. import _core
from ..errors import ParameterError
from ..iso2631 import combined_value, comfort_colour
from .track import Track
from .weighting import WeightedRide

__all__ = ["Segmentation", "segment_edges", "segment_ride", "SEGMENT_COLUMNS"]

_F64 = npt.NDArray[np.float64]

#: The columns of a segment table, in order (units in the names).
SEGMENT_COLUMNS = (
    "segment",
    "start_s",
    "end_s",
    "duration_s",
    "start_m",
    "end_m",
    "length_m",
    "speed_kmh",
    "start_lat_deg",
    "start_lon_deg",
    "end_lat_deg",
    "end_lon_deg",
    "a_w_ms2",
    "mtvv_ms2",
    "vdv_ms175",
    "crest_factor",
    "a_wx_ms2",
    "a_wy_ms2",
    "a_v_ms2",
    "comfort_class",
    "colour",
)


@dataclass(frozen=True)
class Segmentation:
    """How a ride is cut: every ``segment_m`` metres or every ``segment_s`` seconds."""

    segment_m: float | None = 20.0
    segment_s: float | None = None

    def __post_init__(self) -> None:
        if (self.segment_m is None) == (self.segment_s is None):
            raise ParameterError(
                "give one of segment_m or segment_s", "segment_m", f"{self.segment_m}, {self.segment_s}", "one of them"
            )
        for name in ("segment_m", "segment_s"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ParameterError(f"invalid parameter `{name}` = {v}: must be > 0", name, repr(v), "> 0")

    def label(self) -> str:
        return f"{self.segment_m:g} m" if self.segment_m is not None else f"{self.segment_s:g} s"


def segment_edges(key: _F64, width: float) -> _F64:
    """Edges every ``width`` along the non-decreasing ``key`` (from its first value), the last
    one at its end; a last piece shorter than half a width joins the one before."""
    lo, hi = float(key[0]), float(key[-1])
    edges = list(lo + np.arange(0.0, hi - lo + width * 1e-9, width))
    if edges[-1] < hi:
        edges.append(hi)
    if len(edges) > 2 and edges[-1] - edges[-2] < 0.5 * width:
        del edges[-2]
    if len(edges) < 2:
        edges.append(hi)
    return np.asarray(edges, dtype=float)


def _comfort_class(a_w: float) -> str:
    """Seed 001 Table 3's class; where its bands overlap, both (``fairly uncomfortable / uncomfortable``)."""
    return " / ".join(_core.comfort_classes(float(a_w)))


def segment_ride(
    weighted_ride: WeightedRide,
    t_shared_s: _F64,
    track: Track,
    segmentation: Segmentation,
) -> tuple[pd.DataFrame, dict[str, npt.NDArray[np.int64]], list[str]]:
    """The segment table of a ride (columns :data:`SEGMENT_COLUMNS`), the per-segment sample
    ranges, and notes. ``t_shared_s`` are the samples' times on the GNSS clock; the table's times
    count from the first sample."""
    notes: list[str] = []
    weighted, running, wh, fs_hz = (
        weighted_ride.vertical,
        weighted_ride.running_rms,
        weighted_ride.horizontal,
        weighted_ride.fs_hz,
    )
    inside = (t_shared_s >= track.t_s[0]) & (t_shared_s <= track.t_s[-1])
    if not np.any(inside):
        raise ParameterError(
            f"the accelerations ({t_shared_s[0]:.1f} to {t_shared_s[-1]:.1f} s) and the GNSS fixes "
            f"({track.t_s[0]:.1f} to {track.t_s[-1]:.1f} s) do not overlap on the shared clock: are they from the "
            "same ride?",
            "ride",
            "files of different rides",
            "one ride's files",
        )
    idx = np.flatnonzero(inside)
    i_first, i_last = int(idx[0]), int(idx[-1]) + 1
    outside = t_shared_s.size - (i_last - i_first)
    if outside:
        notes.append(
            f"{outside / fs_hz:.1f} s of accelerations outside the GNSS fixes' span (no position) are not in any "
            "segment"
        )
    t = t_shared_s[i_first:i_last]
    s_m, v_mps, lat, lon = track.at(t)
    key = s_m if segmentation.segment_m is not None else t
    width = float(segmentation.segment_m if segmentation.segment_m is not None else segmentation.segment_s)  # type: ignore[arg-type]
    if key[-1] - key[0] <= 0:
        raise ParameterError(
            "the GNSS track does not move (distance 0): segments by distance need a ride that goes somewhere; use "
            "--segment-s",
            "segment_m",
            "a ride of 0 m",
            "--segment-s",
        )
    edges = segment_edges(key, width)
    bounds = np.searchsorted(key, edges, side="left")
    bounds[-1] = key.size
    rows: list[dict[str, Any]] = []
    starts, stops = [], []
    dt = 1.0 / fs_hz
    for a, b in zip(bounds[:-1], bounds[1:]):
        if b - a < 2:
            continue
        g0, g1 = i_first + a, i_first + b
        w = weighted[g0:g1]
        a_w = float(np.sqrt(np.mean(w * w)))
        peak = float(np.max(np.abs(w)))
        axes = [np.nan, np.nan]
        a_v = np.nan
        if wh is not None:
            axes = [float(np.sqrt(np.mean(wh[j, g0:g1] ** 2))) for j in range(2)]
            a_v = combined_value([axes[0], axes[1], a_w])
        rows.append(
            {
                "segment": len(rows),
                "start_s": float(t[a] - t_shared_s[0]),
                "end_s": float(t[b - 1] + dt - t_shared_s[0]),
                "duration_s": (b - a) * dt,
                "start_m": float(s_m[a]),
                "end_m": float(s_m[b - 1]),
                "length_m": float(s_m[b - 1] - s_m[a]),
                "speed_kmh": float(np.mean(v_mps[a:b]) * 3.6),
                "start_lat_deg": float(lat[a]),
                "start_lon_deg": float(lon[a]),
                "end_lat_deg": float(lat[b - 1]),
                "end_lon_deg": float(lon[b - 1]),
                "a_w_ms2": a_w,
                "mtvv_ms2": float(np.max(running[g0:g1])),
                "vdv_ms175": float(np.sum(w**4) * dt) ** 0.25,
                "crest_factor": peak / a_w if a_w > 0 else np.nan,
                "a_wx_ms2": axes[0],
                "a_wy_ms2": axes[1],
                "a_v_ms2": a_v,
                "comfort_class": _comfort_class(a_w),
                "colour": comfort_colour(a_w),
            }
        )
        starts.append(g0)
        stops.append(g1)
    table = pd.DataFrame(rows, columns=list(SEGMENT_COLUMNS))
    ranges = {"start": np.asarray(starts, dtype=np.int64), "stop": np.asarray(stops, dtype=np.int64)}
    return table, ranges, notes
