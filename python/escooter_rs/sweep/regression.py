"""Response surfaces fitted to sweep results, and seed 001's eq. 13.

:func:`fit_response_surface` fits, by linear least squares (numpy), a full
quadratic in the factors (intercept, linear, squares, pairwise products)
plus 1/V, 1/V² and factor/V terms in the speed, and reports R² and adjusted R²::

    R²_adj = 1 − (1 − R²) (n − 1) / (n − p − 1)

with n observations and p regressors besides the intercept.

:func:`eq13_seed001` evaluates seed 001's fitted model (eq. 13) as printed,
reading its decimal commas ("373,537", "215,027") as 373.537 and 215.027.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError

__all__ = [
    "ResponseSurface",
    "fit_response_surface",
    "surface_terms",
    "adjusted_r2",
    "eq13_seed001",
    "eq13_terms",
    "fit_eq13_form",
    "Eq13Fit",
    "r2_of_prediction",
    "EQ13_COEFFICIENTS",
    "TABLE9_REFERENCE",
]

#: Seed 001 Table 9: the reference scooter at 25 km/h (a_v = 3.26 m/s² from one simulation).
#: Iyy, CoG z and CoG x are the frame + driver solid's (Table 5); the mass is the frame's.
TABLE9_REFERENCE = {
    "speed_kmh": 25.0,
    "frame_mass_kg": 6.961,
    "iyy_kgm2": 50.964,
    "cog_z_m": 0.6693,
    "cog_x_m": 0.0069,
    "a_v_ms2": 3.26,
}


def eq13_seed001(speed_kmh: Any, frame_mass_kg: Any, iyy_kgm2: Any, cog_z_m: Any, cog_x_m: Any) -> Any:
    """Seed 001 eq. 13: a_v [m/s²] from V [km/h], m_s [kg] (frame), Iyy [kg·m²], CoG z, CoG x [m].

    Iyy and the CoG coordinates are those of the frame + driver solid (Table 9's reference
    point: 50.964 kg·m², 0.6693 m, 0.0069 m). Broadcasts over numpy arrays.
    """
    V = np.asarray(speed_kmh, dtype=float)
    m = np.asarray(frame_mass_kg, dtype=float)
    I = np.asarray(iyy_kgm2, dtype=float)
    z = np.asarray(cog_z_m, dtype=float)
    x = np.asarray(cog_x_m, dtype=float)
    out = (
        13.4577
        - 373.537 / V
        + 215.027 / m**6
        - 5078550000.0 * (I**0.1 / V**9)
        + 3377.8 * (z**0.01 / V**2)
        - 0.494219 * (z + x)
        - 0.000147025 * (V + m**5) ** 0.5
        - 0.303662 * np.exp(I**0.5 / m**2)
    )
    return float(out) if out.ndim == 0 else out


#: Eq. 13's printed coefficients, in the order of :func:`eq13_terms` (intercept first).
EQ13_COEFFICIENTS = (13.4577, -373.537, 215.027, -5078550000.0, 3377.8, -0.494219, -0.000147025, -0.303662)
EQ13_TERM_NAMES = (
    "1",
    "1/V",
    "1/m_s^6",
    "Iyy^0.1/V^9",
    "CoG_z^0.01/V^2",
    "CoG_z+CoG_x",
    "(V+m_s^5)^0.5",
    "exp(Iyy^0.5/m_s^2)",
)


def eq13_terms(speed_kmh: Any, frame_mass_kg: Any, iyy_kgm2: Any, cog_z_m: Any, cog_x_m: Any) -> np.ndarray:
    """The regressors of eq. 13 as columns (intercept first): eq. 13 is linear in its coefficients,
    ``eq13_terms(...) @ EQ13_COEFFICIENTS == eq13_seed001(...)``."""
    V = np.atleast_1d(np.asarray(speed_kmh, dtype=float))
    m = np.atleast_1d(np.asarray(frame_mass_kg, dtype=float))
    I = np.atleast_1d(np.asarray(iyy_kgm2, dtype=float))
    z = np.atleast_1d(np.asarray(cog_z_m, dtype=float))
    x = np.atleast_1d(np.asarray(cog_x_m, dtype=float))
    V, m, I, z, x = np.broadcast_arrays(V, m, I, z, x)
    return np.column_stack(
        [
            np.ones_like(V),
            1 / V,
            1 / m**6,
            I**0.1 / V**9,
            z**0.01 / V**2,
            z + x,
            (V + m**5) ** 0.5,
            np.exp(I**0.5 / m**2),
        ]
    )


@dataclass(frozen=True)
class Eq13Fit:
    """Eq. 13's functional form refitted by least squares: coefficients (order of
    :data:`EQ13_TERM_NAMES`), R², adjusted R² (p = 7 regressors), n, and the rank of the
    design matrix (terms nearly collinear on few speeds make single coefficients ill-determined)."""

    coefficients: np.ndarray
    r2: float
    adjusted_r2: float
    n: int
    rank: int
    condition: float


def fit_eq13_form(y: Any, speed_kmh: Any, frame_mass_kg: Any, iyy_kgm2: Any, cog_z_m: Any, cog_x_m: Any) -> Eq13Fit:
    """Refit eq. 13's eight terms to responses ``y`` (non-finite rows left out)."""
    yv = np.asarray(y, dtype=float).ravel()
    X = eq13_terms(speed_kmh, frame_mass_kg, iyy_kgm2, cog_z_m, cog_x_m)
    if X.shape[0] != yv.size:
        raise ParameterError(
            f"y has {yv.size} rows but the variables have {X.shape[0]}", "y", str(yv.size), f"{X.shape[0]} rows"
        )
    ok = np.isfinite(yv) & np.all(np.isfinite(X), axis=1)
    X, yv = X[ok], yv[ok]
    n, k = X.shape
    if n <= k:
        raise ParameterError(f"{n} usable rows cannot fit eq. 13's {k} terms", "y", str(n), f"> {k} rows")
    scale = np.sqrt(np.mean(X**2, axis=0))
    scale[scale == 0] = 1.0
    Xs = X / scale
    beta_s, _, rank, sv = np.linalg.lstsq(Xs, yv, rcond=None)
    beta = beta_s / scale
    resid = yv - X @ beta
    ss_tot = float(np.sum((yv - yv.mean()) ** 2))
    r2 = 1.0 - float(resid @ resid) / ss_tot if ss_tot > 0 else math.nan
    return Eq13Fit(beta, r2, adjusted_r2(r2, n, k - 1), n, int(rank), float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf)


def r2_of_prediction(y: Any, y_pred: Any) -> float:
    """1 − Σ(y − ŷ)² / Σ(y − ȳ)² of a fixed prediction (no refit; negative when worse than the mean)."""
    yv = np.asarray(y, dtype=float).ravel()
    pv = np.asarray(y_pred, dtype=float).ravel()
    ok = np.isfinite(yv) & np.isfinite(pv)
    yv, pv = yv[ok], pv[ok]
    ss_tot = float(np.sum((yv - yv.mean()) ** 2))
    return 1.0 - float(np.sum((yv - pv) ** 2)) / ss_tot if ss_tot > 0 else math.nan


def adjusted_r2(r2: float, n: int, p: int) -> float:
    """Adjusted R² for n observations and p regressors (intercept not counted)."""
    if n - p - 1 <= 0:
        return math.nan
    return 1.0 - (1.0 - r2) * (n - 1) / (n - p - 1)


def surface_terms(
    data: Mapping[str, Any],
    factors: Sequence[str],
    speed: str | None = "speed_kmh",
    *,
    quadratic: bool = True,
    interactions: bool = True,
    inverse_speed: bool = True,
) -> tuple[list[str], np.ndarray]:
    """Term names and the design matrix (first column the intercept).

    Terms: each factor, its square, the products of pairs; then the speed as 1/V and
    1/V² and the products factor/V (a_w depends on V mostly through the road spectrum
    it sees; eq. 13 of seed 001 is in powers of 1/V too). With ``inverse_speed=False``
    the speed is a plain factor (linear, square, products). Powers of V and of 1/V are
    not mixed: with seed 001's 4 speeds, 1, V, V², 1/V, 1/V² would be collinear.
    """
    names = list(factors) + ([speed] if speed and not inverse_speed else [])
    needed = list(names) + ([speed] if speed and inverse_speed else [])
    cols = {n: np.asarray(data[n], dtype=float) for n in needed}
    n_obs = len(next(iter(cols.values())))
    terms: list[tuple[str, np.ndarray]] = [("1", np.ones(n_obs))]
    terms += [(n, cols[n]) for n in names]
    if quadratic:
        terms += [(f"{n}^2", cols[n] ** 2) for n in names]
    if interactions:
        terms += [(f"{a}*{b}", cols[a] * cols[b]) for a, b in itertools.combinations(names, 2)]
    if speed and inverse_speed:
        v = cols[speed]
        if np.any(v <= 0):
            raise ParameterError("1/V terms need speeds > 0", speed, "<= 0", "> 0")
        terms += [(f"1/{speed}", 1.0 / v), (f"1/{speed}^2", 1.0 / v**2)]
        if interactions:
            terms += [(f"{n}/{speed}", cols[n] / v) for n in factors]
    return [t for t, _ in terms], np.column_stack([c for _, c in terms])


@dataclass(frozen=True)
class ResponseSurface:
    """A fitted surface: term names, coefficients (original units), R², adjusted R², n, p."""

    terms: tuple[str, ...]
    coefficients: np.ndarray
    r2: float
    adjusted_r2: float
    n: int
    p: int
    factors: tuple[str, ...]
    speed: str | None
    options: dict[str, bool]

    def predict(self, data: Mapping[str, Any]) -> np.ndarray:
        _, X = surface_terms(data, self.factors, self.speed, **self.options)
        return X @ self.coefficients

    def table(self) -> list[tuple[str, float]]:
        return list(zip(self.terms, map(float, self.coefficients)))


def fit_response_surface(
    data: Any,
    response: str = "deck_az_a_w_ms2_mean",
    factors: Sequence[str] = ("frame_mass_kg", "frame_cog_z_m", "frame_cog_x_m", "frame_iyy_origin_kgm2"),
    speed: str | None = "speed_kmh",
    *,
    quadratic: bool = True,
    interactions: bool = True,
    inverse_speed: bool = True,
) -> ResponseSurface:
    """Least-squares response surface of ``response`` over ``factors`` (+ speed).

    ``data``: a mapping of columns, a pandas DataFrame, a pyarrow Table or a
    :class:`~escooter_rs.design.SweepResult`; rows with a non-finite response
    (failed points) are left out.
    """
    cols = _columns(data, [response, *factors, *([speed] if speed else [])])
    y = np.asarray(cols[response], dtype=float)
    ok = np.isfinite(y)
    cols = {k: np.asarray(v, dtype=float)[ok] for k, v in cols.items()}
    y = y[ok]
    opts = {"quadratic": quadratic, "interactions": interactions, "inverse_speed": inverse_speed}
    terms, X = surface_terms(cols, factors, speed, **opts)
    n, k = X.shape
    if n <= k:
        raise ParameterError(f"{n} usable rows cannot fit {k} terms", "data", str(n), f"> {k} rows")
    # Columns scaled to unit RMS for conditioning (CoG x² ~ 1e-5 next to 1/V ~ 0.1); exact back-transform.
    scale = np.sqrt(np.mean(X**2, axis=0))
    scale[scale == 0] = 1.0
    beta_s, _, rank, _ = np.linalg.lstsq(X / scale, y, rcond=None)
    if rank < k:
        raise ParameterError(
            f"the {k} terms are collinear on these rows (rank {rank}): too few levels for the model",
            "data",
            f"rank {rank}",
            f"rank {k}",
        )
    beta = beta_s / scale
    resid = y - X @ beta
    ss_res = float(resid @ resid)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else math.nan
    p = k - 1
    return ResponseSurface(tuple(terms), beta, r2, adjusted_r2(r2, n, p), n, p, tuple(factors), speed, opts)


def _columns(data: Any, names: Sequence[str]) -> dict[str, Any]:
    table = getattr(data, "table", data)  # SweepResult
    if hasattr(table, "column_names"):  # pyarrow
        missing = [n for n in names if n not in table.column_names]
        get = lambda n: table[n].to_numpy(zero_copy_only=False)  # noqa: E731
    else:
        missing = [n for n in names if n not in table]
        get = lambda n: np.asarray(table[n])  # noqa: E731
    if missing:
        raise ParameterError(f"column(s) {missing} not in the data", "data", repr(missing), "sweep result columns")
    return {n: get(n) for n in names}
