"""A ride's weighted accelerations, once for the whole record: Wk on the vertical, Wd on the horizontals.

At 200 Hz or more (what ISO 2631-1's band up to 100 Hz needs) this is the package's digital
weighting (:func:`escooter_rs.iso2631.frequency_weighted`, and the running RMS of
``_core.comfort_trace``). Below, or when the record was resampled up from such a rate, it is
the band-limited weighting of :mod:`escooter_rs.recording.lowrate` (|W(f)| up to the last
full one-third-octave band under the source's Nyquist frequency): the figures are then
marked band-limited, not ISO 2631-1 values, and the band is said.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .. import _core
from ..iso2631 import frequency_weighted
from ..recording.lowrate import band_edge_hz, band_limited_comfort, full_band_rate_hz

__all__ = ["WeightedRide", "weight_ride"]

_F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class WeightedRide:
    vertical: _F64
    """Wk-weighted vertical, m/s²."""
    running_rms: _F64
    """Its running RMS (τ = 1 s), m/s²."""
    horizontal: _F64 | None
    """Wd-weighted horizontals, shape (2, n), m/s²; None without them."""
    fs_hz: float
    band_limited: bool
    band_edge_hz: float | None
    """The upper edge of the band kept when band-limited, Hz."""


def weight_ride(vertical_ms2: _F64, fs_hz: float, *, horizontal_ms2: _F64 | None = None, source_rate_hz: float | None = None) -> WeightedRide:
    """Weight the whole record (see the module doc)."""
    rate = fs_hz if source_rate_hz is None else min(fs_hz, source_rate_hz)
    v = np.ascontiguousarray(vertical_ms2, dtype=float)
    if rate >= full_band_rate_hz("Wk"):
        w, rr = _core.comfort_trace(v, float(fs_hz), "Wk", integration_time_s=1.0)
        h = None if horizontal_ms2 is None else frequency_weighted(np.ascontiguousarray(np.asarray(horizontal_ms2, dtype=float).T), fs_hz, "Wd")
        return WeightedRide(np.asarray(w), np.asarray(rr), h, float(fs_hz), False, None)
    bl = band_limited_comfort(v, fs_hz, "Wk", source_rate_hz=source_rate_hz)
    h = None
    if horizontal_ms2 is not None:
        hh = np.asarray(horizontal_ms2, dtype=float)
        h = np.stack([band_limited_comfort(hh[:, j], fs_hz, "Wd", source_rate_hz=source_rate_hz).weighted for j in range(2)])
    return WeightedRide(np.asarray(bl.weighted), np.asarray(bl.running_rms), h, float(fs_hz), True, band_edge_hz(rate)[1])
