"""Road roughness from a ride: each segment's ISO 8608 Gd(n0) from its measured a_w and speed.

For a model linearised about static equilibrium (the spectral path,
:mod:`escooter_rs.sweep.spectral`), the weighted response to an ISO 8608 road of waviness w
is linear in the road's amplitude, so its mean square is proportional to Gd(n0):

```text
a_w,model(v; Gd)² = (Gd / Gd_ref) · a_w,ref(v)²,   a_w,ref(v)² = Σ_i (A_i²/2) |W_k(f_i)|² |H(f_i; v)|²
Ĝd = Gd_ref · (a_w,measured / a_w,ref(v̄))²
```

with a_w,ref computed once per speed of a grid (``speeds_kmh``) on a road of Gd_ref and
interpolated (log-linear) at the segment's mean speed v̄. The class is ISO 8608's for Ĝd.

The interval is the segment's sampling error: a_w² measured over a finite time T of a
Gaussian random response with one-sided spectrum G(f) has relative variance
1/(B_e T), where B_e = (∫G df)² / ∫G² df is the response's equivalent statistical bandwidth
(Bendat & Piersol); â²/a² is then close to χ²_ν/ν with ν = 2 B_e T degrees of freedom, so

```text
Gd ∈ [ Ĝd ν / χ²_ν(0.975),  Ĝd ν / χ²_ν(0.025) ]     (95 %)
```

with B_e taken from the model's predicted response spectrum at v̄ (the measured segment is
too short for its own). The interval covers the road's randomness only, not the model's
error or what the phone records besides the road (motor, loose parts, the rider).

Lift-off: the linearised model's dynamic tyre force has σ_F ∝ sqrt(Gd); the Gaussian
probability that a wheel's force falls below zero, Φ(−F_static / σ_F(Ĝd)), above
:data:`~escooter_rs.sweep.spectral.LIFTOFF_WARNING_PROBABILITY` means the wheel leaves the
road often enough that the linear response, and so Ĝd, is not reliable there (a caveat).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import pandas as pd

from .. import _core
from ..errors import ParameterError
from ..model import ScooterModel
from ..road import Iso8608Road
from ..simulation import SENSOR_CHANNELS
from ..sweep.spectral import LIFTOFF_WARNING_PROBABILITY, nonlinearities, spectral_lines, spectral_tire_forces

__all__ = [
    "ResponseCurve",
    "response_curve",
    "speeds_needed",
    "estimate_roughness",
    "ROUGHNESS_COLUMNS",
    "GD_REF_M3",
    "DEFAULT_SPEEDS_KMH",
]

_F64 = npt.NDArray[np.float64]

#: The reference road's Gd(n0) (class B's geometric mean), m³; any value gives the same Ĝd.
GD_REF_M3 = 64e-6
#: Speeds at which the model's response is computed, km/h (interpolated between).
DEFAULT_SPEEDS_KMH = tuple(float(v) for v in np.arange(3.0, 40.01, 0.5))
ROUGHNESS_COLUMNS = (
    "gd_n0_m3",
    "gd_n0_lo_m3",
    "gd_n0_hi_m3",
    "iso8608_class",
    "class_lo",
    "class_hi",
    "bandwidth_hz",
    "liftoff_probability",
    "caveat",
)


@dataclass(frozen=True)
class ResponseCurve:
    """The model's a_w on a reference road at each speed of a grid, and what the inverse needs."""

    speeds_kmh: _F64
    a_w_ref_ms2: _F64
    bandwidth_hz: _F64
    sigma_f_ref_n: _F64  # (speeds, 2 wheels)
    static_load_n: _F64  # (2,)
    gd_ref_m3: float
    channel: str
    nonlinear: tuple[str, ...]
    road: dict[str, float] = field(default_factory=dict)
    band_edge_hz: float | None = None

    def at(self, speed_kmh: _F64) -> tuple[_F64, _F64, _F64]:
        """a_w,ref (log-linear in speed), B_e and σ_F,ref per wheel at ``speed_kmh``; NaN outside the grid."""
        v = np.asarray(speed_kmh, dtype=float)
        out = (v >= self.speeds_kmh[0]) & (v <= self.speeds_kmh[-1])
        vv = np.where(out, v, self.speeds_kmh[0])
        a = np.exp(np.interp(vv, self.speeds_kmh, np.log(self.a_w_ref_ms2)))
        b = np.interp(vv, self.speeds_kmh, self.bandwidth_hz)
        s = np.stack(
            [np.exp(np.interp(vv, self.speeds_kmh, np.log(self.sigma_f_ref_n[:, j]))) for j in range(2)], axis=-1
        )
        nan = np.where(out, 1.0, np.nan)
        return a * nan, b * nan, s * nan[..., None]


def response_curve(
    model: ScooterModel,
    channel: str = "handlebar_az",
    *,
    speeds_kmh: tuple[float, ...] = DEFAULT_SPEEDS_KMH,
    road: Iso8608Road | None = None,
    band_edge_hz: float | None = None,
) -> ResponseCurve:
    """The model's Wk a_w at ``channel`` over a road of Gd(n0) = :data:`GD_REF_M3` (``road``'s
    waviness and band kept) at each of ``speeds_kmh``: one spectral evaluation per speed, the
    sum of :func:`~escooter_rs.sweep.spectral.spectral_a_w` over the lines at or under
    ``band_edge_hz`` (a band-limited recording's band; None: all)."""
    if channel not in SENSOR_CHANNELS:
        raise ParameterError(
            f"invalid parameter `sensor` = {channel!r}: must be one of "
            f"{', '.join(c.removesuffix('_az') for c in SENSOR_CHANNELS)}",
            "sensor",
            repr(channel),
            " | ".join(c.removesuffix("_az") for c in SENSOR_CHANNELS),
        )
    base = road if road is not None else Iso8608Road()
    ref = Iso8608Road(
        road_class=None,
        gd_n0_m3=GD_REF_M3,
        waviness=base.waviness,
        omega_min_rad_per_m=base.omega_min_rad_per_m,
        omega_max_rad_per_m=base.omega_max_rad_per_m,
        n_sines=base.n_sines,
    )
    omega, _ = ref.lines()
    d_omega = float(np.mean(np.diff(omega))) if len(omega) > 1 else 1.0
    a_ref, b_e, sig = [], [], []
    loads = None
    for v in speeds_kmh:
        lines = spectral_lines(model, ref, v)
        f, amp, H = lines
        w = np.asarray(_core.weighting_magnitude(np.ascontiguousarray(f), "Wk"))
        power = 0.5 * amp**2 * w**2 * np.abs(H[channel]) ** 2
        if band_edge_hz is not None:
            power = np.where(f <= band_edge_hz, power, 0.0)
        a_ref.append(float(np.sqrt(np.sum(power))))
        df_hz = d_omega * v / 3.6 / (2 * np.pi)
        b_e.append(float(np.sum(power) ** 2 / np.sum(power**2) * df_hz) if np.sum(power) > 0 else np.nan)
        tf = spectral_tire_forces(model, ref, v, lines=lines)
        sig.append([tf["front"]["sigma_n"], tf["rear"]["sigma_n"]])
        loads = [tf["front"]["static_load_n"], tf["rear"]["static_load_n"]]
    return ResponseCurve(
        np.asarray(speeds_kmh, dtype=float),
        np.asarray(a_ref),
        np.asarray(b_e),
        np.asarray(sig),
        np.asarray(loads),
        GD_REF_M3,
        channel,
        tuple(nonlinearities(model)),
        {
            "waviness": float(base.waviness),
            "omega_min_rad_per_m": float(base.omega_min_rad_per_m),
            "omega_max_rad_per_m": float(base.omega_max_rad_per_m),
        },
        band_edge_hz,
    )


def speeds_needed(
    speed_kmh: npt.ArrayLike, min_speed_kmh: float = 0.0, grid: tuple[float, ...] = DEFAULT_SPEEDS_KMH
) -> tuple[float, ...]:
    """The points of ``grid`` that bracket the speeds at or above ``min_speed_kmh`` (the whole
    grid's first two when there are none): a curve over these alone serves the segments."""
    v = np.asarray(speed_kmh, dtype=float)
    v = v[np.isfinite(v) & (v >= min_speed_kmh)]
    g = np.asarray(grid)
    if v.size == 0:
        return tuple(float(x) for x in g[:2])
    lo = max(0, int(np.searchsorted(g, v.min(), side="right")) - 1)
    hi = min(g.size, int(np.searchsorted(g, v.max(), side="left")) + 1)
    pick = g[lo:hi]
    if pick.size < 2:
        pick = g[max(0, lo - 1) : lo + 2]
    return tuple(float(x) for x in pick)


def _classify(gd: float) -> str:
    return str(_core.iso8608_classify_gd_n0(float(gd))) if np.isfinite(gd) and gd > 0 else ""


def estimate_roughness(
    segments: pd.DataFrame, curve: ResponseCurve, *, min_speed_kmh: float = 3.0, confidence: float = 0.95
) -> pd.DataFrame:
    """Columns :data:`ROUGHNESS_COLUMNS` for each row of ``segments`` (needs ``a_w_ms2``,
    ``speed_kmh``, ``duration_s``); see the module doc. A segment slower than ``min_speed_kmh``
    or outside the curve's speeds gets no estimate, and its caveat says why."""
    # χ²'s inverse survival function (scipy.stats.chi2.isf's own) and the normal distribution function,
    # without importing scipy.stats.
    from scipy.special import chdtri, ndtr

    a_w = segments["a_w_ms2"].to_numpy(dtype=float)
    v = segments["speed_kmh"].to_numpy(dtype=float)
    T = segments["duration_s"].to_numpy(dtype=float)
    a_ref, b_e, sig_ref = curve.at(v)
    gd = curve.gd_ref_m3 * (a_w / a_ref) ** 2
    nu = 2.0 * b_e * T
    alpha = 1.0 - confidence
    with np.errstate(invalid="ignore", divide="ignore"):
        lo = gd * nu / chdtri(nu, alpha / 2)
        hi = gd * nu / chdtri(nu, 1 - alpha / 2)
        sigma = sig_ref * np.sqrt(gd / curve.gd_ref_m3)[:, None]
        p_lift = np.max(ndtr(-curve.static_load_n[None, :] / sigma), axis=1)
    caveats = []
    for i in range(len(segments)):
        if v[i] < min_speed_kmh:
            caveats.append(f"slower than {min_speed_kmh:g} km/h: no estimate")
        elif not np.isfinite(a_ref[i]):
            caveats.append(
                f"speed outside the model's computed {curve.speeds_kmh[0]:g}-{curve.speeds_kmh[-1]:g} km/h: no estimate"
            )
        elif p_lift[i] > LIFTOFF_WARNING_PROBABILITY:
            caveats.append(
                f"the model's wheels would leave the road {100 * p_lift[i]:.2g} % of the time on such a road: the "
                "linear response, and so this estimate, is not reliable"
            )
        else:
            caveats.append("")
    no = (v < min_speed_kmh) | ~np.isfinite(a_ref)
    gd, lo, hi, p_lift = (np.where(no, np.nan, x) for x in (gd, lo, hi, p_lift))
    return pd.DataFrame(
        {
            "gd_n0_m3": gd,
            "gd_n0_lo_m3": lo,
            "gd_n0_hi_m3": hi,
            "iso8608_class": [_classify(x) for x in gd],
            "class_lo": [_classify(x) for x in lo],
            "class_hi": [_classify(x) for x in hi],
            "bandwidth_hz": np.where(no, np.nan, b_e),
            "liftoff_probability": p_lift,
            "caveat": caveats,
        },
        index=segments.index,
    )
