"""A ride's weighted accelerations, once for the whole record: Wk on the vertical, Wd on the horizontals.

Each channel is weighted by :func:`escooter_rs.recording.figures.weighted_signal`, the rule the
three-axis figures use: at 200 Hz or more (what ISO 2631-1's band up to 100 Hz needs) the
package's digital weighting and running RMS; below, or when the record was resampled up from
such a rate, the band-limited weighting of :mod:`escooter_rs.recording.lowrate` (|W(f)| up to
the last full one-third-octave band under the source's Nyquist frequency). The figures are then
marked band-limited, not ISO 2631-1 values, and the band is said.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..recording.figures import weighted_signal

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


def weight_ride(
    vertical_ms2: _F64, fs_hz: float, *, horizontal_ms2: _F64 | None = None, source_rate_hz: float | None = None
) -> WeightedRide:
    """Weight the whole record (see the module doc)."""
    v = weighted_signal(vertical_ms2, fs_hz, "Wk", source_rate_hz=source_rate_hz)
    h = None
    if horizontal_ms2 is not None:
        hh = np.asarray(horizontal_ms2, dtype=float)
        h = np.stack(
            [weighted_signal(hh[:, j], fs_hz, "Wd", source_rate_hz=source_rate_hz).weighted_ms2 for j in range(2)]
        )
    limited = not v.iso2631_value
    return WeightedRide(
        v.weighted_ms2, v.running_rms_ms2, h, float(fs_hz), limited, float(v.band_hz[1]) if limited else None
    )
