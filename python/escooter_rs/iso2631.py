"""ISO 2631-1 frequency weighting and comfort evaluation.

>>> import numpy as np, escooter_rs as es
>>> fs_hz = 1000.0
>>> t_s = np.arange(0, 20, 1 / fs_hz)
>>> r = es.comfort(np.sin(2 * np.pi * 6.3 * t_s), fs_hz, "Wk")
>>> round(r.a_w_ms2, 2), r.colour
(0.74, 'orange')

The digital filters are cascaded biquads designed in the Rust core for the
sample rate given (>= 2·f2, i.e. 200 Hz for Wk/Wd/...); see ``docs/comfort.md``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _core
from .errors import ParameterError

__all__ = [
    "WEIGHTINGS",
    "TABLE3_FACTORS",
    "K_FACTORS",
    "ComfortResult",
    "ComfortMeter",
    "WeightingFilter",
    "comfort_classes",
    "comfort_colour",
    "combined_value",
    "frequency_weighted",
    "health_zone",
    "health_zone_bounds",
    "comfort",
    "weighting_magnitude",
    "weighting_sos",
]

#: Weightings the core knows (ISO 2631-1 Annex A, and BS 6841 Wb).
WEIGHTINGS: tuple[str, ...] = tuple(_core.WEIGHTINGS)

#: ISO 2631-1 multiplying factors (x, y, z) of the vector sum a_v: comfort (§8.2.3, seat
#: surface, and standing) and seated health (§7.2.3); the Rust core's K_COMFORT, K_HEALTH_SEATED.
K_FACTORS: dict[str, tuple[float, float, float]] = {"comfort": (1.0, 1.0, 1.0), "health": (1.4, 1.4, 1.0)}

#: Streaming meter (chunks in, figures out; memory does not grow).
ComfortMeter = _core.ComfortMeter
#: Streaming weighting filter with carried state.
WeightingFilter = _core.WeightingFilter

_F_NOMINAL_HZ = (
    0.1,
    0.125,
    0.16,
    0.2,
    0.25,
    0.315,
    0.4,
    0.5,
    0.63,
    0.8,
    1.0,
    1.25,
    1.6,
    2.0,
    2.5,
    3.15,
    4.0,
    5.0,
    6.3,
    8.0,
    10.0,
    12.5,
    16.0,
    20.0,
    25.0,
    31.5,
    40.0,
    50.0,
    63.0,
    80.0,
    100.0,
    125.0,
    160.0,
    200.0,
    250.0,
    315.0,
    400.0,
)
_WK_X1000 = (
    31.2,
    48.6,
    79.0,
    121,
    182,
    263,
    352,
    418,
    459,
    477,
    482,
    484,
    494,
    531,
    631,
    804,
    967,
    1039,
    1054,
    1036,
    988,
    902,
    768,
    636,
    513,
    405,
    314,
    246,
    186,
    132,
    88.7,
    54.0,
    28.5,
    15.2,
    7.90,
    3.98,
    1.95,
)
# Wd at 10 Hz is 202: the widely copied 212 is a transcription error (the
# Annex A formula gives 0.2017 there, and every other entry agrees with the
# formula at the nominal band frequency to rounding).
_WD_X1000 = (
    62.4,
    97.3,
    158,
    243,
    365,
    530,
    713,
    853,
    944,
    992,
    1011,
    1008,
    968,
    890,
    776,
    642,
    512,
    409,
    323,
    253,
    202,
    161,
    125,
    100,
    80.0,
    63.2,
    49.4,
    38.8,
    29.5,
    21.1,
    14.1,
    8.63,
    4.55,
    2.43,
    1.26,
    0.64,
    0.31,
)

#: ISO 2631-1 Table 3 weighting factors (dimensionless) at the nominal
#: one-third-octave frequencies 0.1–400 Hz: ``{"Wk": ((f_hz, factor), ...), "Wd": ...}``.
#: The standard evaluates the Annex A formula at the *nominal* frequencies
#: (0.125, 0.16, ...), not at 10^(n/10).
TABLE3_FACTORS: dict[str, tuple[tuple[float, float], ...]] = {
    "Wk": tuple((f, v / 1000.0) for f, v in zip(_F_NOMINAL_HZ, _WK_X1000)),
    "Wd": tuple((f, v / 1000.0) for f, v in zip(_F_NOMINAL_HZ, _WD_X1000)),
}

FloatOrArray = float | npt.NDArray[np.float64]


@dataclass(frozen=True)
class ComfortResult:
    """Comfort figures of one signal (floats) or many (1-D arrays, one per row).

    Attributes
    ----------
    a_w_ms2 : RMS of the weighted acceleration (seed 001 eq. 1), m/s².
    mtvv_ms2 : maximum of the running RMS over ``integration_time_s``, m/s².
    vdv_ms175 : vibration dose value (∫a_w⁴ dt)^¼, m/s^1.75.
    peak_ms2 : largest |a_w(t)|, m/s².
    crest_factor : peak / a_w (dimensionless).
    mtvv_ratio, vdv_ratio : MTVV/a_w and VDV/(a_w·T^¼) (dimensionless).
    additional_measures_required : crest factor > 9 or a ratio above 1.5 / 1.75:
        ISO 2631-1 §6.2.1/§6.3.3 ask for MTVV or VDV to be reported with a_w.
    comfort_classes : every seed 001 Table 3 class a_w falls in (bands overlap).
    colour : seed 001 Table 12 colour (green / orange / red; 1.25–1.6 is orange).
    health_zone : below / inside / above the Annex B caution zone, if ``exposure_s`` was given.
    """

    a_w_ms2: FloatOrArray
    mtvv_ms2: FloatOrArray
    vdv_ms175: FloatOrArray
    peak_ms2: FloatOrArray
    crest_factor: FloatOrArray
    mtvv_ratio: FloatOrArray
    vdv_ratio: FloatOrArray
    additional_measures_required: bool | npt.NDArray[np.bool_]
    comfort_classes: tuple[str, ...] | tuple[tuple[str, ...], ...]
    colour: str | tuple[str, ...]
    health_zone: str | None | tuple[str, ...]
    duration_s: FloatOrArray
    weighting: str
    fs_hz: float
    integration_time_s: float
    exposure_s: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (arrays become lists)."""
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in asdict(self).items()}


def _weighting_name(weighting: str) -> str:
    if not isinstance(weighting, str):
        raise ParameterError(
            f"invalid parameter `weighting` = {weighting!r}: must be one of {', '.join(WEIGHTINGS)}",
            "weighting",
            repr(weighting),
            " | ".join(WEIGHTINGS),
        )
    for w in WEIGHTINGS:
        if w.lower() == weighting.strip().lower():
            return w
    raise ParameterError(
        f"invalid parameter `weighting` = {weighting!r}: must be one of {', '.join(WEIGHTINGS)}",
        "weighting",
        weighting,
        " | ".join(WEIGHTINGS),
    )


def _as_2d(a: npt.ArrayLike, name: str = "a") -> tuple[npt.NDArray[np.float64], bool]:
    try:
        arr = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ParameterError(
            f"`{name}` must be a 1-D or 2-D array of numbers: {e}", name, type(a).__name__, "1-D or 2-D float array"
        ) from e
    if arr.ndim not in (1, 2) or arr.shape[-1] == 0 or arr.size == 0:
        raise ParameterError(
            f"`{name}` must be a non-empty 1-D or 2-D array (signals × samples), got shape {arr.shape}",
            name,
            str(arr.shape),
            "non-empty 1-D or 2-D",
        )
    one = arr.ndim == 1
    return np.ascontiguousarray(arr.reshape(1, -1) if one else arr), one


def _check_fs(fs_hz: float) -> float:
    try:
        fs = float(fs_hz)
    except (TypeError, ValueError) as e:
        raise ParameterError(
            f"invalid parameter `fs_hz` = {fs_hz!r}: must be a number", "fs_hz", repr(fs_hz), "a number"
        ) from e
    return fs


def weighting_magnitude(
    f_hz: npt.ArrayLike, weighting: str = "Wk", *, fs_hz: float | None = None
) -> npt.NDArray[np.float64]:
    """|W(f)| (dimensionless) at ``f_hz``.

    The analog definition, or with ``fs_hz`` the digital filter used at that rate.
    """
    w = _weighting_name(weighting)
    f = np.asarray(f_hz, dtype=np.float64)
    shape = f.shape
    flat = np.ascontiguousarray(f.ravel())
    if fs_hz is None:
        return np.asarray(_core.weighting_magnitude(flat, w)).reshape(shape)
    if not np.all(np.isfinite(flat) & (flat >= 0)):
        i = int(np.argmax(~(np.isfinite(flat) & (flat >= 0))))
        raise ParameterError(
            f"invalid parameter `f_hz[{i}]` = {flat[i]}: must be finite and >= 0",
            f"f_hz[{i}]",
            str(flat[i]),
            "finite and >= 0",
        )
    sos = weighting_sos(w, fs_hz)
    z = np.exp(-2j * np.pi * flat / float(fs_hz))
    h = np.ones_like(z)
    for b0, b1, b2, a0, a1, a2 in sos:
        h *= (b0 + b1 * z + b2 * z * z) / (a0 + a1 * z + a2 * z * z)
    return np.abs(h).reshape(shape)


def weighting_sos(weighting: str, fs_hz: float) -> npt.NDArray[np.float64]:
    """Digital filter of ``weighting`` at ``fs_hz`` as scipy-style SOS rows ``[b0, b1, b2, 1, a1, a2]``."""
    flat, _method, _err, _phase = _core.weighting_sos(_weighting_name(weighting), _check_fs(fs_hz))
    return np.asarray(flat).reshape(-1, 6)


def frequency_weighted(a: npt.ArrayLike, fs_hz: float, weighting: str = "Wk") -> npt.NDArray[np.float64]:
    """Frequency-weighted acceleration (m/s²), same shape as ``a`` (1-D, or 2-D rows = signals)."""
    arr, one = _as_2d(a)
    out = np.asarray(_core.frequency_weighted(arr, _check_fs(fs_hz), _weighting_name(weighting))).reshape(arr.shape)
    return out[0] if one else out


def comfort_classes(a_w_ms2: float) -> tuple[str, ...]:
    """Every seed 001 Table 3 comfort class ``a_w_ms2`` (m/s²) falls in (overlapping bands)."""
    return tuple(_core.comfort_classes(float(a_w_ms2)))


def comfort_colour(a_w_ms2: float) -> str:
    """Seed 001 Table 12 colour; 1.25–1.6 m/s² (not in the table) is treated as orange."""
    return str(_core.comfort_colour(float(a_w_ms2)))


def health_zone(a_w_ms2: float, exposure_s: float) -> str:
    """``"below"``, ``"inside"`` or ``"above"`` the ISO 2631-1 Annex B (eq. B.1) caution zone.

    For a daily exposure ``exposure_s`` (s, 600–86400).
    """
    return str(_core.health_zone(float(a_w_ms2), float(exposure_s)))


def health_zone_bounds(exposure_s: float) -> tuple[float, float]:
    """Caution-zone bounds (lower, upper) in m/s² for a daily exposure of ``exposure_s``."""
    lo, hi = _core.health_zone_bounds(float(exposure_s))
    return float(lo), float(hi)


def combined_value(a_w_ms2: npt.ArrayLike, k: npt.ArrayLike = (1.0, 1.0, 1.0)) -> float:
    """Vibration total value (Σ kᵢ² a_wᵢ²)^½ (m/s²) of several axes; k = (1.4, 1.4, 1) for seated health."""
    return float(_core.combined_value([float(x) for x in np.ravel(a_w_ms2)], [float(x) for x in np.ravel(k)]))


def comfort(
    a: npt.ArrayLike,
    fs_hz: float,
    weighting: str = "Wk",
    *,
    integration_time_s: float = 1.0,
    exposure_s: float | None = None,
) -> ComfortResult:
    """Comfort figures of acceleration ``a`` (m/s², 1-D, or 2-D with one signal per row) sampled at ``fs_hz``.

    Parameters
    ----------
    a : array, m/s²
        Raw (unweighted) acceleration, gravity removed.
    fs_hz : float, Hz
        Sample rate, at least twice the weighting's f2 (200 Hz for Wk).
    weighting : str
        ``"Wk"`` (vertical), ``"Wd"`` (horizontal), ``"Wc"``, ``"We"``, ``"Wj"``, ``"Wf"`` or ``"Wb"``.
    integration_time_s : float, s
        Running-RMS integration time for MTVV (1 s in ISO 2631-1).
    exposure_s : float, s, optional
        Daily exposure for the Annex B health zone (600–86400 s).
    """
    w = _weighting_name(weighting)
    arr, one = _as_2d(a)
    fs = _check_fs(fs_hz)
    d = _core.comfort_figures(arr, fs, w, integration_time_s=float(integration_time_s))
    a_w = np.asarray(d["a_w_ms2"])
    classes = tuple(comfort_classes(x) for x in a_w)
    colours = tuple(comfort_colour(x) for x in a_w)
    zones = tuple(health_zone(x, exposure_s) for x in a_w) if exposure_s is not None else None

    def pick(key: str) -> Any:
        v = np.asarray(d[key])
        return v.item() if one else v

    return ComfortResult(
        a_w_ms2=pick("a_w_ms2"),
        mtvv_ms2=pick("mtvv_ms2"),
        vdv_ms175=pick("vdv_ms175"),
        peak_ms2=pick("peak_ms2"),
        crest_factor=pick("crest_factor"),
        mtvv_ratio=pick("mtvv_ratio"),
        vdv_ratio=pick("vdv_ratio"),
        additional_measures_required=bool(d["additional_measures_required"][0])
        if one
        else np.asarray(d["additional_measures_required"], dtype=bool),
        comfort_classes=classes[0] if one else classes,
        colour=colours[0] if one else colours,
        health_zone=(zones[0] if one else zones) if zones is not None else None,
        duration_s=pick("duration_s"),
        weighting=w,
        fs_hz=fs,
        integration_time_s=float(integration_time_s),
        exposure_s=None if exposure_s is None else float(exposure_s),
    )
