"""How a_w grows with speed, fitted from the rides: a_w ∝ v^n, n with its interval.

Roughness differs from street to street, so n is fitted within road cells (a fixed-effects
regression): each segment's log a_w and log v are taken relative to its cell's means, and

```text
log a_w,ij − mean_j(log a_w) = n (log v_ij − mean_j(log v)) + ε_ij
n̂ = Σ x̃ ỹ / Σ x̃²,   se(n̂) = [ s² / Σ x̃² ]^½,   s² = Σ (ỹ − n̂ x̃)² / (N − J − 1)
```

over the N segments in the J cells passed at speeds at least 20 % apart; the 95 % interval is
n̂ ± t_{0.975, N−J−1} se. With fewer than 3 degrees of freedom that way (cells passed once),
the pooled regression over all segments is used instead, which mixes speed with where the
rides go fast, and says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["SpeedFit", "fit_speed_exponent"]


@dataclass(frozen=True)
class SpeedFit:
    exponent: float
    lo: float
    hi: float
    n_segments: int
    n_cells: int
    method: str
    """``within cells`` or ``pooled``."""
    log_intercept: float
    """Mean of log a_w − n log v (for drawing the fit), log(m/s²)."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "exponent": self.exponent,
            "ci95": [self.lo, self.hi],
            "n_segments": self.n_segments,
            "n_cells": self.n_cells,
            "method": self.method,
        }


def fit_speed_exponent(a_w_ms2: npt.ArrayLike, speed_kmh: npt.ArrayLike, cell: npt.ArrayLike) -> SpeedFit:
    """Fit a_w ∝ v^n (see the module doc); segments with a_w ≤ 0 or v ≤ 0 are left out."""
    from scipy.special import stdtrit  # Student's t quantile (scipy.stats.t.ppf's own)

    a = np.asarray(a_w_ms2, dtype=float)
    v = np.asarray(speed_kmh, dtype=float)
    c = np.asarray(cell)
    ok = np.isfinite(a) & np.isfinite(v) & (a > 0) & (v > 0)
    y, x, c = np.log(a[ok]), np.log(v[ok]), c[ok]
    if y.size < 3:
        nan = float("nan")
        return SpeedFit(nan, nan, nan, int(y.size), 0, "too few segments", nan)
    _, inv, counts = np.unique(c, return_inverse=True, return_counts=True)
    # A cell tells about speed only if it was passed at speeds at least 20 % apart.
    lo = np.full(counts.size, np.inf)
    hi = np.full(counts.size, -np.inf)
    np.minimum.at(lo, inv, x)
    np.maximum.at(hi, inv, x)
    spread = (hi - lo) >= np.log(1.2)
    rep = spread[inv]
    n_cells = int(np.sum(spread))
    dof = int(rep.sum()) - n_cells - 1
    if dof >= 3:
        yr, xr, ir = y[rep], x[rep], inv[rep]
        k = np.maximum(np.bincount(ir), 1)  # cells passed once have no repeated segment here
        ym = np.bincount(ir, yr) / k
        xm = np.bincount(ir, xr) / k
        xt, yt = xr - xm[ir], yr - ym[ir]
        method, n_used = "within cells", int(rep.sum())
    else:
        xt, yt = x - x.mean(), y - y.mean()
        dof, n_cells, method, n_used = (
            int(y.size) - 2,
            0,
            "pooled (too few cells passed at speeds 20 % apart)",
            int(y.size),
        )
    sxx = float(np.sum(xt * xt))
    if sxx <= 0 or dof < 1:
        nan = float("nan")
        return SpeedFit(nan, nan, nan, n_used, n_cells, method + "; no spread of speeds", nan)
    n = float(np.sum(xt * yt) / sxx)
    s2 = float(np.sum((yt - n * xt) ** 2) / dof)
    se = float(np.sqrt(s2 / sxx))
    t = float(stdtrit(dof, 0.975))
    return SpeedFit(n, n - t * se, n + t * se, n_used, n_cells, method, float(np.mean(y - n * x)))
