"""Response surfaces (least squares, adjusted R²) and seed 001's eq. 13."""

from __future__ import annotations

import math

import numpy as np
import pytest

from escooter_rs.errors import ParameterError
from escooter_rs.sweep import Design, Factor, design_sweep, seed001_road
from escooter_rs.sweep.regression import (
    TABLE9_REFERENCE,
    adjusted_r2,
    eq13_seed001,
    fit_response_surface,
    surface_terms,
)

pytest.importorskip("pyarrow")

FACTORS = ("frame_mass_kg", "frame_cog_z_m", "frame_cog_x_m")


def synthetic(n: int, noise: float, rng: np.random.Generator) -> tuple[dict[str, np.ndarray], np.ndarray]:
    data = {
        "frame_mass_kg": rng.uniform(3.5, 14.0, n),
        "frame_cog_z_m": rng.uniform(0.08, 0.26, n),
        "frame_cog_x_m": rng.uniform(0.004, 0.012, n),
        "speed_kmh": rng.choice([10.0, 15.0, 20.0, 25.0], n),
    }
    names, X = surface_terms(data, FACTORS, "speed_kmh")
    beta = rng.normal(size=len(names)) * np.array([1.0 / max(np.sqrt(np.mean(c**2)), 1e-12) for c in X.T])
    y = X @ beta + noise * rng.normal(size=n)
    data["y"] = y
    return data, beta


def test_fit_recovers_a_known_surface() -> None:
    data, beta = synthetic(400, 0.0, np.random.default_rng(3))
    fit = fit_response_surface(data, "y", FACTORS, "speed_kmh")
    # 1 + 3 linear + 3 squares + 3 products + 1/V + 1/V² + 3 factor/V = 15 terms.
    assert len(fit.terms) == 15 and fit.p == 14 and fit.n == 400
    np.testing.assert_allclose(fit.coefficients, beta, rtol=1e-6, atol=1e-9 * np.abs(beta).max())
    assert fit.r2 == pytest.approx(1.0, abs=1e-10)
    np.testing.assert_allclose(fit.predict(data), data["y"], rtol=1e-8)


def test_adjusted_r2_matches_a_direct_computation() -> None:
    rng = np.random.default_rng(8)
    data, _ = synthetic(120, 0.5, rng)
    fit = fit_response_surface(data, "y", FACTORS, "speed_kmh")
    # Direct: residuals of numpy's own lstsq on the unscaled matrix.
    _, X = surface_terms(data, FACTORS, "speed_kmh")
    b, *_ = np.linalg.lstsq(X, data["y"], rcond=None)
    res = data["y"] - X @ b
    r2 = 1 - res @ res / np.sum((data["y"] - data["y"].mean()) ** 2)
    n, k = X.shape
    assert fit.r2 == pytest.approx(r2, rel=1e-9)
    assert fit.adjusted_r2 == pytest.approx(1 - (1 - r2) * (n - 1) / (n - k), rel=1e-9)
    assert fit.adjusted_r2 < fit.r2 < 1
    assert math.isnan(adjusted_r2(0.9, 10, 9))


def test_collinear_terms_are_refused() -> None:
    # Speed as a plain quadratic factor plus 1/V terms would be collinear on 4 speeds;
    # here: only 2 levels of a factor cannot carry its square.
    data, _ = synthetic(60, 0.1, np.random.default_rng(2))
    data["frame_mass_kg"] = np.where(data["frame_mass_kg"] > 8, 10.0, 5.0)
    with pytest.raises(ParameterError, match="collinear"):
        fit_response_surface(data, "y", FACTORS, "speed_kmh")


def test_fit_refuses_too_few_rows_and_missing_columns() -> None:
    data, _ = synthetic(10, 0.0, np.random.default_rng(1))
    with pytest.raises(ParameterError, match="cannot fit"):
        fit_response_surface(data, "y", FACTORS, "speed_kmh")
    with pytest.raises(ParameterError, match="not in the data"):
        fit_response_surface(data, "nope", FACTORS, "speed_kmh")


def test_eq13_at_table9_reference_point() -> None:
    ref = TABLE9_REFERENCE
    a = eq13_seed001(ref["speed_kmh"], ref["frame_mass_kg"], ref["iyy_kgm2"], ref["cog_z_m"], ref["cog_x_m"])
    # Oracle: the eight terms evaluated by hand with 373.537 and 215.027:
    # 13.4577 − 14.94148 + 0.00189 − 0.00197 + 5.38257 − 0.33420 − 0.01881 − 0.35186 = 3.19404
    assert a == pytest.approx(3.19404, abs=2e-4)
    # For information only: seed 001 reports 3.26 m/s² from its simulation at this point.
    print(f"eq. 13 at Table 9: {a:.4f} m/s² (paper's simulation: {ref['a_v_ms2']} m/s²)")
    # Broadcasting over arrays, and the decimal-comma reading matters (373537/V would be absurd).
    v = np.array([10.0, 15.0, 20.0, 25.0])
    out = eq13_seed001(v, 6.961, 50.964, 0.6693, 0.0069)
    assert out.shape == (4,) and np.all(np.isfinite(out))


def test_fit_on_sweep_results() -> None:
    d = Design(
        factors=(
            Factor("frame_mass_kg", (3.4805, 6.961, 10.4415, 13.922)),
            Factor("frame_cog_z_m", (0.086, 0.172, 0.258)),
        ),
        speeds_kmh=(10.0, 15.0, 20.0, 25.0),
        road=seed001_road(n_sines=64),
        n_realisations=2,
        length_m=20.0,
        batch_points=12,
    )
    r = design_sweep(d, progress=False)
    fit = fit_response_surface(r, factors=("frame_mass_kg", "frame_cog_z_m"))
    # 1 + 2 + 2 + 1 + 2 (1/V, 1/V²) + 2 (factor/V) = 10 terms.
    assert fit.n == 48 and fit.p == 9
    assert 0 < fit.adjusted_r2 <= fit.r2 <= 1
