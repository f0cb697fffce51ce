"""Every ride's segments on road cells: a map of comfort and roughness with counts and intervals.

Cells are squares of ``cell_m`` on an equirectangular grid about a reference latitude φ_ref
(the data's median latitude rounded to a whole degree, so adding rides does not move the
grid): x = R cos φ_ref λ, y = R φ, cell (⌊x / cell_m⌋, ⌊y / cell_m⌋). A segment counts in
every cell its straight line from start to end crosses (sampled every cell_m / 4).

Comfort is speed-normalised: a_w at the reference speed v_ref through the fitted
a_w ∝ v^n (:mod:`.speedfit`), a_w,ref = a_w (v_ref / v)^n, for segments at or above the
minimum speed (n = 0, no normalisation, where the rides' speeds do not spread enough to fit n).
Per cell, over its k segments, the geometric mean and its 95 % interval

```text
exp( mean(log a) ± t_{0.975, k−1} sd(log a) / √k )       (none for k = 1)
```

and likewise for the roughness Gd(n0) of the segments that have one (its class is that of
the geometric mean). The interval is that of the passes' spread, which holds the segment's
sampling error, the speed fit's scatter and the day-to-day differences together.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import _core
from ..iso2631 import comfort_colour
from .speedfit import SpeedFit, fit_speed_exponent
from .track import EARTH_RADIUS_M

__all__ = ["CellGrid", "CellMap", "aggregate_cells", "CELL_COLUMNS"]

CELL_COLUMNS = (
    "cell_x",
    "cell_y",
    "lat_deg",
    "lon_deg",
    "n_segments",
    "n_rides",
    "speed_kmh",
    "a_w_ref_ms2",
    "a_w_ref_lo_ms2",
    "a_w_ref_hi_ms2",
    "comfort_class",
    "colour",
    "n_roughness",
    "gd_n0_m3",
    "gd_n0_lo_m3",
    "gd_n0_hi_m3",
    "iso8608_class",
)
_NEEDED = ["start_lat_deg", "start_lon_deg", "end_lat_deg", "end_lon_deg", "a_w_ms2", "speed_kmh"]


@dataclass(frozen=True)
class CellGrid:
    cell_m: float
    lat_ref_deg: float

    def xy(self, lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = EARTH_RADIUS_M * np.pi / 180
        return np.asarray(lon) * k * np.cos(np.radians(self.lat_ref_deg)), np.asarray(lat) * k

    def cells(self, lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, y = self.xy(lat, lon)
        return np.floor(x / self.cell_m).astype(np.int64), np.floor(y / self.cell_m).astype(np.int64)

    def corners(self, i: int, j: int) -> list[list[float]]:
        """The cell's polygon ring as (lon, lat), closed."""
        k = EARTH_RADIUS_M * np.pi / 180
        kx = k * np.cos(np.radians(self.lat_ref_deg))
        xs, ys = (i * self.cell_m, (i + 1) * self.cell_m), (j * self.cell_m, (j + 1) * self.cell_m)
        ring = [(xs[0], ys[0]), (xs[1], ys[0]), (xs[1], ys[1]), (xs[0], ys[1]), (xs[0], ys[0])]
        return [[round(x / kx, 8), round(y / k, 8)] for x, y in ring]


@dataclass(frozen=True)
class CellMap:
    cells: pd.DataFrame
    fit: SpeedFit
    grid: CellGrid
    ref_speed_kmh: float
    n_segments: int
    scatter: np.ndarray
    """(speed_kmh, a_w_ms2) of up to 5000 segments, for the page."""


def _key(i: np.ndarray, j: np.ndarray) -> np.ndarray:
    return (i.astype(np.int64) << 32) + (j.astype(np.int64) & 0xFFFFFFFF)


def _unkey(k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    j = (k & 0xFFFFFFFF).astype(np.int64)
    j = np.where(j >= 2**31, j - 2**32, j)
    return (k - j) >> 32, j


def _log_mean_ci(
    values: np.ndarray, groups: np.ndarray, n_groups: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    from scipy.special import stdtrit

    ok = np.isfinite(values) & (values > 0)
    lv, g = np.log(values[ok]), groups[ok]
    k = np.bincount(g, minlength=n_groups).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        m = np.bincount(g, lv, minlength=n_groups) / k
        ss = np.bincount(g, (lv - m[g]) ** 2, minlength=n_groups)
        sd = np.sqrt(ss / (k - 1))
        half = np.where(k >= 2, stdtrit(np.maximum(k - 1, 1), 0.975) * sd / np.sqrt(k), np.nan)
    return np.exp(m), np.exp(m - half), np.exp(m + half), k


def aggregate_cells(
    tables: Iterable[pd.DataFrame],
    *,
    cell_m: float = 10.0,
    ref_speed_kmh: float | None = None,
    min_speed_kmh: float = 3.0,
    lat_ref_deg: float | None = None,
) -> CellMap:
    """The cell map of every ride's segment table (see the module doc); ``ref_speed_kmh``
    defaults to the moving segments' median speed, to the nearest 0.5 km/h (no extrapolation)."""
    cols: dict[str, list[np.ndarray]] = {c: [] for c in [*_NEEDED, "gd_n0_m3", "ride"]}
    for r, t in enumerate(tables):
        if t is None or len(t) == 0:
            continue
        for c in _NEEDED:
            cols[c].append(t[c].to_numpy(dtype=float))
        cols["gd_n0_m3"].append(t["gd_n0_m3"].to_numpy(dtype=float) if "gd_n0_m3" in t else np.full(len(t), np.nan))
        cols["ride"].append(np.full(len(t), r, dtype=np.int64))
    if not cols["ride"]:
        raise ValueError("no segments to map: no ride gave any")
    d = {c: np.concatenate(v) for c, v in cols.items()}
    n = d["ride"].size
    if lat_ref_deg is None:
        lat_ref_deg = float(np.round(np.median(d["start_lat_deg"])))
    grid = CellGrid(float(cell_m), lat_ref_deg)
    moving = d["speed_kmh"] >= min_speed_kmh
    if ref_speed_kmh is None:
        ref_speed_kmh = float(np.round(2 * np.median(d["speed_kmh"][moving])) / 2) if np.any(moving) else 15.0
    # Points along each segment's straight line, every cell_m / 4 (at least both ends).
    x0, y0 = grid.xy(d["start_lat_deg"], d["start_lon_deg"])
    x1, y1 = grid.xy(d["end_lat_deg"], d["end_lon_deg"])
    steps = np.clip(np.ceil(np.hypot(x1 - x0, y1 - y0) / (cell_m / 4)).astype(int), 1, 400)
    seg_idx = np.repeat(np.arange(n), steps + 1)
    frac = np.concatenate([np.linspace(0, 1, s + 1) for s in steps])
    px = x0[seg_idx] + frac * (x1 - x0)[seg_idx]
    py = y0[seg_idx] + frac * (y1 - y0)[seg_idx]
    keys = _key(np.floor(px / cell_m).astype(np.int64), np.floor(py / cell_m).astype(np.int64))
    pairs = np.unique(np.stack([seg_idx, keys], axis=1), axis=0)
    mid_key = _key(np.floor((x0 + x1) / 2 / cell_m).astype(np.int64), np.floor((y0 + y1) / 2 / cell_m).astype(np.int64))
    fit = fit_speed_exponent(np.where(moving, d["a_w_ms2"], np.nan), d["speed_kmh"], mid_key)
    # Without a fitted exponent (no spread of speeds) the cells keep the a_w as measured (n = 0).
    n_exp = fit.exponent if np.isfinite(fit.exponent) else 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        a_ref = np.where(moving, d["a_w_ms2"] * (ref_speed_kmh / d["speed_kmh"]) ** n_exp, np.nan)
    seg, key = pairs[:, 0], pairs[:, 1]
    ukeys, g = np.unique(key, return_inverse=True)
    m = ukeys.size
    a_m, a_lo, a_hi, _ = _log_mean_ci(a_ref[seg], g, m)
    gd_m, gd_lo, gd_hi, n_gd = _log_mean_ci(d["gd_n0_m3"][seg], g, m)
    n_seg = np.bincount(g, minlength=m)
    ride_pairs = np.unique(np.stack([g, d["ride"][seg]], axis=1), axis=0)
    n_rides = np.bincount(ride_pairs[:, 0], minlength=m)
    spd = np.bincount(g, d["speed_kmh"][seg], minlength=m) / n_seg
    ci, cj = _unkey(ukeys)
    kx = EARTH_RADIUS_M * np.pi / 180
    lat_c = (cj + 0.5) * cell_m / kx
    lon_c = (ci + 0.5) * cell_m / (kx * np.cos(np.radians(lat_ref_deg)))
    cells = pd.DataFrame(
        {
            "cell_x": ci,
            "cell_y": cj,
            "lat_deg": lat_c,
            "lon_deg": lon_c,
            "n_segments": n_seg,
            "n_rides": n_rides,
            "speed_kmh": spd,
            "a_w_ref_ms2": a_m,
            "a_w_ref_lo_ms2": a_lo,
            "a_w_ref_hi_ms2": a_hi,
            "comfort_class": [" / ".join(_core.comfort_classes(float(a))) if np.isfinite(a) else "" for a in a_m],
            "colour": [comfort_colour(float(a)) if np.isfinite(a) else "" for a in a_m],
            "n_roughness": n_gd.astype(np.int64),
            "gd_n0_m3": gd_m,
            "gd_n0_lo_m3": gd_lo,
            "gd_n0_hi_m3": gd_hi,
            "iso8608_class": [
                str(_core.iso8608_classify_gd_n0(float(x))) if np.isfinite(x) and x > 0 else "" for x in gd_m
            ],
        },
        columns=list(CELL_COLUMNS),
    )
    rng = np.random.default_rng(0)
    pick = np.sort(rng.choice(n, size=min(n, 5000), replace=False))
    scatter = np.stack([d["speed_kmh"][pick], d["a_w_ms2"][pick]], axis=1)
    return CellMap(cells, fit, grid, float(ref_speed_kmh), int(n), scatter)
