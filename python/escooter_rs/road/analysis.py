"""Analysis of measured or sampled profiles: Welch PSD, the ISO 8608 class with fitted Gd(n0)
and waviness, and the International Roughness Index (IRI)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from ..errors import ParameterError

__all__ = [
    "welch_psd",
    "classify",
    "classify_profile",
    "RoadClassification",
    "octave_bins",
    "fit_gd_waviness",
    "iri",
    "GOLDEN_CAR",
]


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


def classify(
    x_m: Any,
    h_m: Any,
    *,
    waviness: float = 2.0,
    band_cycle_per_m: tuple[float, float] = (0.011, 2.83),
    segment_m: float = 50.0,
) -> tuple[str, float]:
    """ISO 8608 class of a measured profile and its fitted Gd(n0), m³.

    Gd(n0) is fitted with the exponent fixed at ``waviness``: the mean of
    Gd(n)·(n/n0)^w per octave band (arithmetic, so unbiased for the Welch
    estimator), then the geometric mean over the octave bands inside
    ``band_cycle_per_m`` that the profile resolves.
    """
    x = np.asarray(x_m, dtype=float)
    if x.size < 16 or not np.all(np.diff(x) > 0):
        raise ParameterError(
            "classify needs >= 16 samples with increasing x_m", "x_m", str(x.size), "uniform increasing grid"
        )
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
        raise ParameterError(
            "profile too short or too coarse to classify",
            "x_m",
            f"{x[-1] - x[0]} m at {dx} m",
            "a resolvable octave in the band",
        )
    gd = float(np.exp(np.mean(np.log(vals))))
    return str(_core.iso8608_classify_gd_n0(gd)), gd


@dataclass(frozen=True)
class RoadClassification:
    """ISO 8608 reading of a measured profile (see :func:`classify_profile`)."""

    road_class: str
    """Class from Gd(n0) fitted with w = 2 (ISO 8608's classification)."""
    gd_n0_m3: float
    """Gd(n0) with w = 2 fixed, m³."""
    gd_n0_fit_m3: float
    """Gd(n0) of the two-parameter fit, m³."""
    waviness_fit: float
    """Fitted waviness w (ISO 8608's default is 2)."""
    band_cycle_per_m: tuple[float, float]
    """Spatial-frequency band the fits used."""
    octave_centres_cycle_per_m: tuple[float, ...]
    octave_gd_m3: tuple[float, ...]
    """Band-mean Gd(n) per octave (m³), the fitted points."""
    iri_m_per_km: float | None
    """International Roughness Index of the profile (None if shorter than 11 m + 1 wavelength)."""


def octave_bins(
    x_m: Any, h_m: Any, *, band_cycle_per_m: tuple[float, float] = (0.011, 2.83), segment_m: float = 50.0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Welch PSD bins (n, Gd) of each octave band the profile resolves inside the band."""
    x = np.asarray(x_m, dtype=float)
    h = np.asarray(h_m, dtype=float)
    if x.size < 16 or not np.all(np.diff(x) > 0) or x.shape != h.shape:
        raise ParameterError(
            "a profile needs >= 16 samples with increasing x_m", "x_m", str(x.size), "uniform increasing grid"
        )
    dx = float(np.mean(np.diff(x)))
    if np.max(np.abs(np.diff(x) - dx)) > 1e-6 * dx + 1e-9:
        raise ParameterError(
            "the profile is not uniformly sampled in x (resample it first)", "x_m", "non-uniform", "a uniform grid"
        )
    length = x[-1] - x[0]
    seg = min(segment_m, length)
    n, g = welch_psd(h, dx, segment_m=seg)
    # An octave starts at 4 bins or more: below, the Hann main lobe leaks the steep spectrum's
    # lower bins upwards and biases the band mean (docs/roads.md, Verification).
    lo = max(band_cycle_per_m[0], 4.0 / seg)
    hi = min(band_cycle_per_m[1], 0.25 / dx)
    out = []
    f = lo
    while f * 2 <= hi * (1 + 1e-9):
        sel = (n >= f) & (n < 2 * f)
        if np.any(sel):
            out.append((n[sel], g[sel]))
        f *= 2
    if not out:
        raise ParameterError(
            "profile too short or too coarse to classify",
            "x_m",
            f"{length} m at {dx} m",
            "a resolvable octave in the band",
        )
    return out


def fit_gd_waviness(bins: list[tuple[np.ndarray, np.ndarray]]) -> tuple[float, float]:
    """(Gd(n0), w) of Gd(n) = Gd(n0)(n/n0)^−w fitted to octave-band means.

    Each band's mean is compared with the model's mean over the *same bins*,
    m_b(w) = mean_k (n_k/n0)^−w, so the few, unevenly placed bins of the low octaves bias
    neither parameter; least squares in log(Gd), the level in closed form per w, w by a
    bounded scalar search (0-6).
    """
    from scipy.optimize import minimize_scalar

    logg = np.log([float(np.mean(g)) for _, g in bins])

    def level_and_cost(w: float) -> tuple[float, float]:
        logm = np.log([float(np.mean((nk / N0_CYCLE_PER_M) ** -w)) for nk, _ in bins])
        lev = float(np.mean(logg - logm))
        return lev, float(np.sum((logg - lev - logm) ** 2))

    res = minimize_scalar(lambda w: level_and_cost(w)[1], bounds=(0.0, 6.0), method="bounded", options={"xatol": 1e-6})
    w = float(res.x)
    return float(np.exp(level_and_cost(w)[0])), w


def classify_profile(
    x_m: Any, h_m: Any, *, band_cycle_per_m: tuple[float, float] = (0.011, 2.83), segment_m: float = 50.0
) -> RoadClassification:
    """ISO 8608 class (w = 2 fit, as :func:`classify`), a two-parameter fit of Gd(n0) and w
    (:func:`fit_gd_waviness`, needs two octave bands), and the IRI (profiles over 11.25 m)."""
    x = np.asarray(x_m, dtype=float)
    h = np.asarray(h_m, dtype=float)
    cls, gd = classify(x, h, band_cycle_per_m=band_cycle_per_m, segment_m=segment_m)
    bins = octave_bins(x, h, band_cycle_per_m=band_cycle_per_m, segment_m=segment_m)
    gd_fit, w_fit = fit_gd_waviness(bins) if len(bins) >= 2 else (float("nan"), float("nan"))
    lo = float(bins[0][0][0])
    hi = float(2 * lo * 2 ** (len(bins) - 1))
    try:
        iri_value: float | None = iri(x, h)
    except ParameterError:
        iri_value = None
    centres = tuple(float(lo * 2 ** (i + 0.5)) for i in range(len(bins)))
    return RoadClassification(
        cls, gd, gd_fit, w_fit, (lo, hi), centres, tuple(float(np.mean(g)) for _, g in bins), iri_value
    )


#: ISO 8608's reference spatial frequency, cycle/m.
N0_CYCLE_PER_M = 0.1
#: The Golden Car of the IRI (Sayers 1995; ASTM E1926), per unit sprung mass:
#: tyre k1 = kt/ms (1/s²), suspension k2 = ks/ms (1/s²), damper c = cs/ms (1/s), mass ratio mu = mu/ms.
GOLDEN_CAR = {"k1": 653.0, "k2": 63.3, "c": 6.0, "mu": 0.15}
#: IRI simulation speed, m/s (80 km/h) and the moving-average base of the profile, m.
IRI_SPEED_MPS = check.kmh_to_mps(80.0)
IRI_BASE_M = 0.25
#: Initialisation length: the first 11 m set the starting slope (ASTM E1926).
IRI_INIT_M = 11.0


def golden_car_matrices() -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the Golden Car, state [z_s, ż_s, z_u, ż_u], input the profile height."""
    k1, k2, c, mu = GOLDEN_CAR["k1"], GOLDEN_CAR["k2"], GOLDEN_CAR["c"], GOLDEN_CAR["mu"]
    a = np.array(
        [[0.0, 1.0, 0.0, 0.0], [-k2, -c, k2, c], [0.0, 0.0, 0.0, 1.0], [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu]]
    )
    b = np.array([0.0, 0.0, 0.0, k1 / mu])
    return a, b


def iri(x_m: Any, h_m: Any) -> float:
    """International Roughness Index (m/km) of a longitudinal profile (ASTM E1926, Sayers 1995).

    The profile is smoothed by a 250 mm moving average, the Golden Car is driven over it at
    80 km/h starting from the slope of the first 11 m (ASTM's initialisation), by the exact
    discrete transition of the linear model with the profile linear between samples
    (matrix exponential, scipy), and the IRI is the mean rectified suspension rate over the
    length, |ż_s − ż_u| / v, in m/km.
    """
    from scipy.linalg import expm

    x = np.asarray(x_m, dtype=float)
    h = np.asarray(h_m, dtype=float)
    if x.size < 3 or not np.all(np.diff(x) > 0):
        raise ParameterError("the IRI needs an increasing x_m", "x_m", str(x.size), "increasing")
    dx = float(np.mean(np.diff(x)))
    if np.max(np.abs(np.diff(x) - dx)) > 1e-6 * dx + 1e-9:
        raise ParameterError("the IRI needs a uniformly sampled profile", "x_m", "non-uniform", "uniform spacing")
    length = x[-1] - x[0]
    if length < IRI_INIT_M + IRI_BASE_M:
        raise ParameterError(
            f"the IRI needs a profile longer than {IRI_INIT_M + IRI_BASE_M:g} m (got {length:g} m)",
            "x_m",
            f"{length:g} m",
            f"> {IRI_INIT_M + IRI_BASE_M:g} m",
        )
    # 250 mm moving average (only for spacing under 250 mm).
    k = max(1, int(round(IRI_BASE_M / dx)))
    if k > 1:
        c = np.concatenate([[0.0], np.cumsum(h)])
        h = (c[k:] - c[:-k]) / k
    v = IRI_SPEED_MPS
    dt = dx / v
    a, b = golden_car_matrices()
    # Exact discretisation for an input linear over each step (first-order hold):
    # y_{k+1} = Φ y_k + Γ0 u_k + Γ1 (u_{k+1} - u_k), from expm of the augmented matrix.
    m = np.zeros((6, 6))
    m[:4, :4] = a * dt
    m[:4, 4] = b * dt
    m[4, 5] = 1.0
    e = expm(m)
    phi, g0, g1 = e[:4, :4], e[:4, 4], e[:4, 5]
    n0 = int(round(IRI_INIT_M / dx))
    slope0 = (h[n0] - h[0]) / (n0 * dx)
    # ASTM E1926: both masses start on the profile with the initial slope as their rate.
    y = np.array([h[0], slope0 * v, h[0], slope0 * v])
    acc = 0.0
    for i in range(h.size - 1):
        y_next = phi @ y + g0 * h[i] + g1 * (h[i + 1] - h[i])
        # Trapezoidal mean of the rectified rate over the step.
        acc += 0.5 * (abs(y[1] - y[3]) + abs(y_next[1] - y_next[3])) * dt
        y = y_next
    travelled = (h.size - 1) * dx
    return float(acc / (travelled / v) / v * 1000.0)
