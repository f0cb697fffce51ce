"""One ride from its files to its segment table: read, align to gravity, weight, cut, estimate roughness."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..recording import gravity_align, read_triaxial
from .files import RideFiles, ride_files
from .gnss import read_gnss
from .roughness import ResponseCurve, estimate_roughness, speeds_needed
from .segments import Segmentation, segment_ride
from .track import Track, track_of
from .weighting import weight_ride

__all__ = ["RideResult", "analyse_ride"]


@dataclass(frozen=True)
class RideResult:
    """A ride's segments (one row each, figures and roughness) and how they were made."""

    name: str
    files: RideFiles
    segments: pd.DataFrame
    track: Track
    tilt_deg: float
    rate_hz: float
    source_rate_hz: float
    band_limited: bool
    band_edge_hz: float | None
    notes: tuple[str, ...]
    settings: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """Whole-ride figures: distance, duration, a_w over all segments, the share of each colour."""
        seg = self.segments
        dur = seg["duration_s"].to_numpy()
        a = seg["a_w_ms2"].to_numpy()
        a_all = float(np.sqrt(np.sum(a**2 * dur) / np.sum(dur))) if dur.size else float("nan")
        colours = (
            {c: float(dur[seg["colour"].to_numpy() == c].sum() / dur.sum()) for c in ("green", "orange", "red")}
            if dur.size
            else {}
        )
        classes = seg["iso8608_class"].value_counts().to_dict() if "iso8608_class" in seg else {}
        return {
            "ride": self.name,
            "segments": int(len(seg)),
            "distance_m": float(seg["end_m"].max() - seg["start_m"].min()) if len(seg) else 0.0,
            "duration_s": float(dur.sum()),
            "a_w_ms2": a_all,
            "share_of_time_by_colour": colours,
            "iso8608_classes": {str(k): int(v) for k, v in classes.items() if k},
            "tilt_deg": self.tilt_deg,
            "rate_hz": self.rate_hz,
            "source_rate_hz": self.source_rate_hz,
            "band_limited": self.band_limited,
            "band_edge_hz": self.band_edge_hz,
            "distance_from": self.track.distance_from,
            "notes": list(self.notes),
        }


def analyse_ride(
    ride: str | Path | Sequence[str | Path] | RideFiles,
    *,
    segmentation: Segmentation | None = None,
    curve: ResponseCurve | Callable[[float | None, tuple[float, ...]], ResponseCurve] | None = None,
    distance_from: str = "auto",
    min_speed_kmh: float = 3.0,
    resample_hz: float | None = None,
    max_jitter_frac: float | None = None,
) -> RideResult:
    """Segments of ``ride`` (a folder, its files or :class:`RideFiles`) with their figures, and
    with ``curve`` (:func:`~escooter_rs.ride.roughness.response_curve`) their roughness; a callable
    ``curve`` is given the recording's band edge (Hz, None for the full band) and the grid speeds
    the segments need (:func:`~escooter_rs.ride.roughness.speeds_needed`), and returns the curve
    over that band, so a band-limited recording is compared with the model over its band."""
    files = ride if isinstance(ride, RideFiles) else ride_files(ride)
    segmentation = segmentation or Segmentation()
    kw: dict[str, Any] = {}
    if max_jitter_frac is not None:
        kw["max_jitter_frac"] = max_jitter_frac
    rec = read_triaxial(files.acc, resample_hz=resample_hz, **kw)
    aligned = gravity_align(rec.acc_ms2, fs_hz=rec.rate_hz)
    gnss = read_gnss(files.gnss)
    track = track_of(gnss, distance_from)
    notes = [
        *rec.notes,
        *rec.warnings,
        f"sensor tilted {aligned.tilt_deg:.1f}° from {aligned.up_axis} (gravity alignment)",
        *gnss.notes,
    ]
    if rec.clock_start_s is None:
        notes.append("the accelerations have no time column on the GNSS clock: assumed to start with the first fix")
        t_shared = gnss.t_s[0] + rec.t_s
    else:
        t_shared = rec.clock_start_s + rec.t_s
    weighted = weight_ride(
        aligned.vertical_ms2, rec.rate_hz, horizontal_ms2=aligned.horizontal_ms2, source_rate_hz=rec.source_rate_hz
    )
    if weighted.band_limited:
        notes.append(
            f"recorded at {rec.source_rate_hz:.4g} Hz, under the 200 Hz ISO 2631-1's band up to 100 Hz needs: "
            f"figures are band-limited to {weighted.band_edge_hz:.3g} Hz (lower bounds, not ISO 2631-1 values), and "
            "so is the model's response they are compared with"
        )
    table, _ranges, seg_notes = segment_ride(weighted, t_shared, track, segmentation)
    notes += seg_notes
    if callable(curve):
        curve = curve(weighted.band_edge_hz, speeds_needed(table["speed_kmh"].to_numpy(), min_speed_kmh))
    if curve is not None:
        table = pd.concat([table, estimate_roughness(table, curve, min_speed_kmh=min_speed_kmh)], axis=1)
    table.insert(0, "ride", files.name)
    return RideResult(
        files.name,
        files,
        table,
        track,
        float(aligned.tilt_deg),
        float(rec.rate_hz),
        float(rec.source_rate_hz),
        weighted.band_limited,
        weighted.band_edge_hz,
        tuple(notes),
        {
            "segment": segmentation.label(),
            "distance_from": track.distance_from,
            "min_speed_kmh": min_speed_kmh,
            "clock_start_s": float(t_shared[0]),
        },
    )
