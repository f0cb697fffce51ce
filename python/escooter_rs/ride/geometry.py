"""Each segment's line on the ground: its start, the GNSS fixes inside it, its end (lon, lat)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .track import Track

__all__ = ["segment_lines"]


def segment_lines(segments: pd.DataFrame, track: Track, clock_start_s: float) -> list[list[tuple[float, float]]]:
    """(lon, lat) vertices of each segment's line, from the track, times relative to ``clock_start_s``."""
    out = []
    for t0, t1 in zip(segments["start_s"].to_numpy() + clock_start_s, segments["end_s"].to_numpy() + clock_start_s):
        inner = track.t_s[(track.t_s > t0) & (track.t_s < t1)]
        t = np.concatenate([[t0], inner, [t1]])
        _s, _v, lat, lon = track.at(t)
        out.append([(round(float(x), 7), round(float(y), 7)) for x, y in zip(lon, lat)])
    return out
