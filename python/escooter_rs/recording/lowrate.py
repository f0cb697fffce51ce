"""Comfort figures of a recording sampled below what a weighting needs (e.g. 100 Hz phones and Wk).

The digital weighting filters need fs >= 2·f2 (200 Hz for all but Wf). Below that, the
content up to the Nyquist frequency is still worth a figure, *marked as not the ISO 2631-1
value*: the record's FFT is multiplied by the exact analog |W(f)| up to the upper edge of
the highest complete one-third-octave band under fs/2 and set to zero above it (a
zero-phase weighting), and the measures are computed from the inverse transform.

a_w is exact for that band (Parseval); it is a lower bound of the full value, since only
the power above the band edge is left out. MTVV, VDV and the crest factor use the
zero-phase signal: the analog weighting's phase is not applied, so peaks may differ from
a causal filter's by a few per cent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..iso2631 import weighting_magnitude

__all__ = ["BandLimited", "band_edge_hz", "band_limited_comfort", "full_band_rate_hz"]

#: One-third-octave band half width, as a frequency ratio (base-10 bands, ISO 266).
_HALF_BAND = 10 ** (1 / 20)
#: Upper band limit f2 of the weightings (ISO 2631-1 Table A.1): 100 Hz except Wf.
_F2_HZ = {"Wf": 0.63}


def full_band_rate_hz(weighting: str) -> float:
    """The sample rate a weighting's full ISO 2631-1 band needs: 2·f2 (200 Hz; Wf: 1.26 Hz)."""
    return 2.0 * _F2_HZ.get(weighting, 100.0)


def band_edge_hz(fs_hz: float) -> tuple[float, float]:
    """(centre, upper edge) in Hz of the highest one-third-octave band whose upper edge is <= fs/2."""
    n = math.floor(10 * math.log10(fs_hz / 2 / _HALF_BAND) + 1e-9)
    fc = 10 ** (n / 10)
    return fc, fc * _HALF_BAND


@dataclass(frozen=True)
class BandLimited:
    """Band-limited figures (not ISO 2631-1 values)."""

    a_w_ms2: float
    mtvv_ms2: float
    vdv_ms175: float
    crest_factor: float
    band_hz: tuple[float, float]
    weighting: str
    fs_hz: float
    duration_s: float
    weighted: npt.NDArray[np.float64]
    running_rms: npt.NDArray[np.float64]


def band_limited_comfort(
    a: npt.ArrayLike,
    fs_hz: float,
    weighting: str = "Wk",
    *,
    integration_time_s: float = 1.0,
    source_rate_hz: float | None = None,
) -> BandLimited:
    """Figures of ``a`` weighted by |W(f)| up to the band edge under fs/2 (see the module doc).

    ``source_rate_hz``: the rate the signal was recorded at, when it was resampled since
    (up-sampling adds no bandwidth): the band edge is that of the lower of the two rates.
    """
    x = np.asarray(a, dtype=float)
    n = x.size
    _, edge = band_edge_hz(fs_hz if source_rate_hz is None else min(fs_hz, source_rate_hz))
    f = np.fft.rfftfreq(n, 1.0 / fs_hz)
    gain = np.where(f <= edge, weighting_magnitude(np.maximum(f, 1e-6), weighting), 0.0)
    gain[0] = 0.0
    y = np.fft.irfft(np.fft.rfft(x) * gain, n)
    a_w = float(np.sqrt(np.mean(y**2)))
    # Running RMS: linear integration over round(τ fs) samples, zero before the start (docs/comfort.md).
    m = max(1, int(round(integration_time_s * fs_hz)))
    c = np.concatenate([[0.0], np.cumsum(y**2)])
    idx = np.arange(1, n + 1)
    running = np.sqrt((c[idx] - c[np.maximum(idx - m, 0)]) / m)
    vdv = float(np.sum(y**4) / fs_hz) ** 0.25
    crest = float(np.max(np.abs(y)) / a_w) if a_w > 0 else float("nan")
    return BandLimited(
        a_w,
        float(running.max()),
        vdv,
        crest,
        (0.4 if weighting != "Wf" else 0.08, edge),
        weighting,
        float(fs_hz),
        n / fs_hz,
        y,
        running,
    )
