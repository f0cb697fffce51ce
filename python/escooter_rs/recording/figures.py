"""ISO 2631-1 figures of recorded channels, honest about the band the recording holds.

One rule decides the label: a channel gets the full ISO 2631-1 value only if both the
rate it is evaluated at and the rate it was *recorded* at reach what the weighting's band
needs (2·f2, 200 Hz for Wk and Wd). Resampling up adds no bandwidth, so a 116 Hz export
resampled to 200 Hz stays band-limited, with the band of the 116 Hz source
(:mod:`.lowrate`).

:func:`triaxial_comfort` evaluates a three-axis recording: Wk on the vertical found by
gravity alignment (:mod:`.gravity`), Wd on the two horizontals, and the vector sum
a_v = (Σ kᵢ² a_wᵢ²)^½ with ISO 2631-1's multiplying factors (:data:`~escooter_rs.iso2631.K_FACTORS`:
the horizontals take the x, y factors, the vertical the z factor).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ..iso2631 import K_FACTORS, combined_value, comfort
from .gravity import GravityAligned, gravity_align
from .lowrate import band_limited_comfort, full_band_rate_hz
from .triaxial import TriaxialRecording

__all__ = [
    "AxisFigures",
    "TriaxialComfort",
    "WeightedSignal",
    "axis_figures",
    "is_full_band",
    "triaxial_comfort",
    "weighted_signal",
]


def is_full_band(fs_hz: float, weighting: str, source_rate_hz: float | None = None) -> bool:
    """Whether a channel at ``fs_hz``, recorded at ``source_rate_hz``, holds ``weighting``'s whole band."""
    rate = fs_hz if source_rate_hz is None else min(fs_hz, source_rate_hz)
    return rate >= full_band_rate_hz(weighting)


@dataclass(frozen=True)
class AxisFigures:
    """Figures of one weighted channel; band-limited ones are *not* ISO 2631-1 values."""

    axis: str
    weighting: str
    a_w_ms2: float
    mtvv_ms2: float
    vdv_ms175: float
    crest_factor: float
    iso2631_value: bool
    """True: the full ISO 2631-1 value. False: weighted up to ``band_hz[1]`` only (a lower bound)."""
    band_hz: tuple[float, float]
    fs_hz: float
    source_rate_hz: float
    duration_s: float


def axis_figures(
    a_ms2: npt.ArrayLike,
    fs_hz: float,
    weighting: str,
    *,
    axis: str = "",
    source_rate_hz: float | None = None,
    integration_time_s: float = 1.0,
) -> AxisFigures:
    """Figures of one channel (gravity removed): the core's digital filter where the band is
    recorded in full, else :func:`~.lowrate.band_limited_comfort` with the source's band."""
    a = np.asarray(a_ms2, dtype=float)
    src = float(fs_hz if source_rate_hz is None else source_rate_hz)
    if is_full_band(fs_hz, weighting, src):
        r = comfort(a, fs_hz, weighting, integration_time_s=integration_time_s)
        lo = 0.08 if r.weighting == "Wf" else 0.4
        hi = 0.63 if r.weighting == "Wf" else 100.0
        return AxisFigures(
            axis,
            r.weighting,
            float(r.a_w_ms2),
            float(r.mtvv_ms2),
            float(r.vdv_ms175),
            float(r.crest_factor),
            True,
            (lo, hi),
            float(fs_hz),
            src,
            float(r.duration_s),
        )
    b = band_limited_comfort(a, fs_hz, weighting, integration_time_s=integration_time_s, source_rate_hz=src)
    return AxisFigures(
        axis,
        weighting,
        b.a_w_ms2,
        b.mtvv_ms2,
        b.vdv_ms175,
        b.crest_factor,
        False,
        b.band_hz,
        float(fs_hz),
        src,
        b.duration_s,
    )


@dataclass(frozen=True)
class WeightedSignal:
    """A channel's frequency-weighted signal and running RMS, labelled like :class:`AxisFigures`."""

    weighted_ms2: npt.NDArray[np.float64]
    running_rms_ms2: npt.NDArray[np.float64]
    iso2631_value: bool
    """True: the core's causal digital filter. False: the zero-phase band-limited weighting."""
    band_hz: tuple[float, float]
    weighting: str
    fs_hz: float


def weighted_signal(
    a_ms2: npt.ArrayLike,
    fs_hz: float,
    weighting: str,
    *,
    source_rate_hz: float | None = None,
    integration_time_s: float = 1.0,
) -> WeightedSignal:
    """The weighted signal of one channel (gravity removed) by the same rule as :func:`axis_figures`:
    windows or segments of a long record take their a_w from it (the filter runs through them)."""
    from .. import _core
    from ..iso2631 import _weighting_name

    a = np.ascontiguousarray(np.asarray(a_ms2, dtype=float))
    src = float(fs_hz if source_rate_hz is None else source_rate_hz)
    if is_full_band(fs_hz, weighting, src):
        w = _weighting_name(weighting)
        y, r = _core.comfort_trace(a, float(fs_hz), w, integration_time_s=float(integration_time_s))
        band = (0.08, 0.63) if w == "Wf" else (0.4, 100.0)
        return WeightedSignal(np.asarray(y), np.asarray(r), True, band, w, float(fs_hz))
    b = band_limited_comfort(a, fs_hz, weighting, integration_time_s=integration_time_s, source_rate_hz=src)
    return WeightedSignal(b.weighted, b.running_rms, False, b.band_hz, weighting, float(fs_hz))


@dataclass(frozen=True)
class TriaxialComfort:
    """ISO 2631-1 figures of a three-axis recording (see the module doc)."""

    vertical: AxisFigures
    horizontal: tuple[AxisFigures, AxisFigures]
    a_v_ms2: float
    """Vector sum (band-limited where any axis is)."""
    k_factors: tuple[float, float, float]
    """(horizontal 1, horizontal 2, vertical)."""
    k_set: str
    iso2631_value: bool
    aligned: GravityAligned


def triaxial_comfort(
    rec: TriaxialRecording, *, k_factors: str = "comfort", integration_time_s: float = 1.0
) -> TriaxialComfort:
    """Wk on the vertical, Wd on the horizontals, and their vector sum (see the module doc)."""
    if k_factors not in K_FACTORS:
        raise ParameterError(
            f"invalid parameter `k_factors` = {k_factors!r}: must be one of {', '.join(K_FACTORS)}",
            "k_factors",
            repr(k_factors),
            " | ".join(K_FACTORS),
        )
    g = gravity_align(rec.acc_ms2, fs_hz=rec.rate_hz)
    src, it = rec.source_rate_hz, integration_time_s
    v = axis_figures(g.vertical_ms2, rec.rate_hz, "Wk", axis="vertical", source_rate_hz=src, integration_time_s=it)
    h = tuple(
        axis_figures(
            g.horizontal_ms2[:, i],
            rec.rate_hz,
            "Wd",
            axis=f"horizontal ({g.horizontal_axes[i]})",
            source_rate_hz=src,
            integration_time_s=it,
        )
        for i in range(2)
    )
    kx, ky, kz = K_FACTORS[k_factors]
    a_v = combined_value([h[0].a_w_ms2, h[1].a_w_ms2, v.a_w_ms2], [kx, ky, kz])
    full = v.iso2631_value and all(x.iso2631_value for x in h)
    return TriaxialComfort(v, (h[0], h[1]), a_v, (kx, ky, kz), k_factors, full, g)
