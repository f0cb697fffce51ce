"""Analysis of measured or sampled profiles: Welch PSD and the ISO 8608 class."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from ..errors import ParameterError

__all__ = ["welch_psd", "classify"]


def welch_psd(h_m: Any, dx_m: float, *, segment_m: float = 50.0) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD of a profile: (n in cycle/m, Gd in m²/(cycle/m)).
    Hann window, 50 % overlap, mean removed per segment (as scipy.signal.welch)."""
    h = np.asarray(h_m, dtype=float)
    dx_m = check.positive("dx_m", dx_m)
    nper = int(min(h.size, max(8, round(check.positive("segment_m", segment_m) / dx_m))))
    step = nper // 2
    win = np.hanning(nper + 1)[:-1]  # periodic Hann
    scale = 1.0 / (np.sum(win**2) / dx_m)
    segs = [h[i : i + nper] for i in range(0, h.size - nper + 1, step)]
    acc = np.zeros(nper // 2 + 1)
    for s in segs:
        spec = np.fft.rfft((s - s.mean()) * win)
        acc += np.abs(spec) ** 2
    p = acc * scale / len(segs)
    p[1:] *= 2
    if nper % 2 == 0:
        p[-1] /= 2
    return np.fft.rfftfreq(nper, dx_m), p


def classify(x_m: Any, h_m: Any, *, waviness: float = 2.0, band_cycle_per_m: tuple[float, float] = (0.011, 2.83), segment_m: float = 50.0) -> tuple[str, float]:
    """ISO 8608 class of a measured profile and its fitted Gd(n0), m³.

    Gd(n0) is fitted with the exponent fixed at ``waviness``: the mean of
    Gd(n)·(n/n0)^w per octave band (arithmetic, so unbiased for the Welch
    estimator), then the geometric mean over the octave bands inside
    ``band_cycle_per_m`` that the profile resolves.
    """
    x = np.asarray(x_m, dtype=float)
    if x.size < 16 or not np.all(np.diff(x) > 0):
        raise ParameterError("classify needs >= 16 samples with increasing x_m", "x_m", str(x.size), "uniform increasing grid")
    dx = float(np.mean(np.diff(x)))
    n, g = welch_psd(h_m, dx, segment_m=segment_m)
    lo = max(band_cycle_per_m[0], 2.0 / (segment_m if segment_m < x[-1] - x[0] else x[-1] - x[0]))
    hi = min(band_cycle_per_m[1], 0.25 / dx)
    vals = []
    f = lo
    while f * 2 <= hi * (1 + 1e-9):
        sel = (n >= f) & (n < 2 * f)
        if np.any(sel):
            vals.append(np.mean(g[sel] * (n[sel] / 0.1) ** waviness))
        f *= 2
    if not vals:
        raise ParameterError("profile too short or too coarse to classify", "x_m", f"{x[-1] - x[0]} m at {dx} m", "a resolvable octave in the band")
    gd = float(np.exp(np.mean(np.log(vals))))
    return str(_core.iso8608_classify_gd_n0(gd)), gd
