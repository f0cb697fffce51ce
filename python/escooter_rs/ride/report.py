"""A ride's outputs in a folder: segments.csv, segments.parquet, segments.geojson, ride.html."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissingDependencyError
from .analyse import RideResult
from .geometry import segment_lines
from .outputs import COLOUR_HEX, geojson_features, write_geojson, write_parquet, write_table
from .page import write_page

__all__ = ["write_ride", "ride_page"]

log = logging.getLogger(__name__)


def _tip(row: dict[str, Any]) -> str:
    text = (
        f"segment {row['segment']}: {row['start_m']:.0f}-{row['end_m']:.0f} m, {row['speed_kmh']:.1f} km/h, a_w "
        f"{row['a_w_ms2']:.2f} m/s² ({row['comfort_class']}), MTVV {row['mtvv_ms2']:.2f}, VDV "
        f"{row['vdv_ms175']:.2f}, CF {row['crest_factor']:.1f}"
    )
    if row.get("iso8608_class"):
        text += (
            f"; ISO 8608 class {row['iso8608_class']} (Gd {row['gd_n0_m3'] * 1e6:.3g}e-6 m³, 95 % "
            f"{row['class_lo']}-{row['class_hi']})"
        )
    if row.get("caveat"):
        text += f"; {row['caveat']}"
    return text


def ride_page(result: RideResult, path: Path, lines: list[list[tuple[float, float]]], model_label: str = "") -> Path:
    rows = result.segments.to_dict(orient="records")
    hexes = [COLOUR_HEX.get(r["colour"], COLOUR_HEX[""]) for r in rows]
    tips = [_tip(r) for r in rows]
    s = result.summary()
    summary = [
        ("segments", f"{s['segments']} of {result.settings['segment']}"),
        ("distance", f"{s['distance_m']:.0f} m (from the GNSS {result.track.distance_from})"),
        ("time", f"{s['duration_s']:.0f} s"),
        ("a_w over the ride", f"{s['a_w_ms2']:.3f} m/s²" + (" (band-limited)" if result.band_limited else "")),
        ("share of time", ", ".join(f"{c} {100 * v:.0f} %" for c, v in s["share_of_time_by_colour"].items())),
        ("sensor", f"tilted {result.tilt_deg:.1f}°, {result.source_rate_hz:.4g} Hz"),
    ]
    if s["iso8608_classes"]:
        summary.append(
            (
                "ISO 8608 classes",
                ", ".join(f"{k}: {v}" for k, v in sorted(s["iso8608_classes"].items()))
                + (f" ({model_label})" if model_label else ""),
            )
        )
    return write_page(
        path,
        title=f"Ride {result.name}",
        subtitle=(
            "Comfort per segment (ISO 2631-1 Wk a_w of the vertical, gravity removed) along the GNSS track; hover a "
            "segment or a point for its figures."
        ),
        map_items=[{"xy": xy, "hex": h, "tip": t, "closed": False} for xy, h, t in zip(lines, hexes, tips)],
        scatter=[
            [r["speed_kmh"], r["a_w_ms2"], h, t] for r, h, t in zip(rows, hexes, tips) if np.isfinite(r["a_w_ms2"])
        ],
        bars=[[r["start_m"], r["end_m"], r["a_w_ms2"], h, t] for r, h, t in zip(rows, hexes, tips)],
        summary=summary,
        notes=list(result.notes),
    )


def write_ride(result: RideResult, out: Path, *, model_label: str = "", parquet: bool = True) -> dict[str, Path]:
    """Write the ride's table, GeoJSON and page into ``out`` (created); returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {"csv": write_table(result.segments, out / "segments.csv")}
    if parquet:
        try:
            paths["parquet"] = write_parquet(result.segments, out / "segments.parquet")
        except MissingDependencyError as e:
            log.warning("segments.parquet not written: %s", e)
    clock = (
        float(result.track.t_s[0])
        if "clock_start_s" not in result.settings
        else float(result.settings["clock_start_s"])
    )
    lines = segment_lines(result.segments, result.track, clock)
    geoms = [{"type": "LineString", "coordinates": [list(p) for p in xy]} for xy in lines]
    meta = {
        "ride": result.name,
        "segment": result.settings["segment"],
        "model": model_label,
        "notes": list(result.notes),
    }
    paths["geojson"] = write_geojson(out / "segments.geojson", geojson_features(result.segments, geoms), meta)
    paths["html"] = ride_page(result, out / "ride.html", lines, model_label)
    return paths
