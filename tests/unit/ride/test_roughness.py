"""Roughness from a_w: the inverse of the package's own spectral a_w, its interval and the lift-off caveat."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import escooter_rs as es
from escooter_rs.ride.roughness import estimate_roughness, response_curve
from escooter_rs.sweep.spectral import spectral_a_w, spectral_tire_forces

SPEEDS = (4.0, 5.0, 6.0, 7.0, 8.0)


@pytest.fixture(scope="module")
def model():
    return es.preset("cano2024", contact="bilateral")


@pytest.fixture(scope="module")
def curve(model):
    return response_curve(model, "deck_az", speeds_kmh=SPEEDS)


def _segments(a_w, speed_kmh, duration_s=10.0):
    n = len(a_w)
    return pd.DataFrame({"a_w_ms2": a_w, "speed_kmh": speed_kmh, "duration_s": np.full(n, duration_s)})


@pytest.mark.parametrize("gd_n0_m3", [8e-6, 64e-6, 300e-6])
def test_the_estimate_inverts_the_spectral_a_w_of_a_known_road(model, curve, gd_n0_m3):
    # Forward: the package's spectral path on a road of known Gd(n0); back: the estimate.
    road = es.Iso8608Road(road_class=None, gd_n0_m3=gd_n0_m3)
    a = [spectral_a_w(model, road, v, channels=("deck_az",))["deck_az"] for v in SPEEDS]
    est = estimate_roughness(_segments(a, list(SPEEDS)), curve)
    np.testing.assert_allclose(est["gd_n0_m3"], gd_n0_m3, rtol=1e-9)
    assert set(est["iso8608_class"]) == {es._core.iso8608_classify_gd_n0(gd_n0_m3)}
    assert (est["gd_n0_lo_m3"] < gd_n0_m3).all() and (est["gd_n0_hi_m3"] > gd_n0_m3).all()


def test_between_grid_speeds_the_estimate_is_close(model, curve):
    road = es.Iso8608Road("B")
    a = spectral_a_w(model, road, 5.5, channels=("deck_az",))["deck_az"]
    est = estimate_roughness(_segments([a], [5.5]), curve)
    assert est["gd_n0_m3"].iloc[0] == pytest.approx(road.gd_n0, rel=0.1)


def test_interval_is_the_chi_square_of_2_be_t_degrees_of_freedom(curve):
    from scipy.stats import chi2

    est = estimate_roughness(_segments([0.2], [6.0], duration_s=8.0), curve)
    nu = 2 * est["bandwidth_hz"].iloc[0] * 8.0
    gd = est["gd_n0_m3"].iloc[0]
    assert est["gd_n0_lo_m3"].iloc[0] == pytest.approx(gd * nu / chi2.ppf(0.975, nu), rel=1e-9)
    assert est["gd_n0_hi_m3"].iloc[0] == pytest.approx(gd * nu / chi2.ppf(0.025, nu), rel=1e-9)
    # A four times longer segment: an interval about half as wide (in log).
    long = estimate_roughness(_segments([0.2], [6.0], duration_s=32.0), curve)
    w = np.log(est["gd_n0_hi_m3"] / est["gd_n0_lo_m3"]).iloc[0]
    w4 = np.log(long["gd_n0_hi_m3"] / long["gd_n0_lo_m3"]).iloc[0]
    assert w4 / w == pytest.approx(0.5, rel=0.08)


def test_equivalent_bandwidth_lies_between_one_line_spacing_and_the_band():
    # B_e = (Σ P)² / Σ P² · Δf: ≥ one line spacing, ≤ the whole band; checked on the curve's own numbers.
    model = es.preset("cano2024", contact="bilateral")
    c = response_curve(model, "deck_az", speeds_kmh=(6.0,))
    omega, _ = es.Iso8608Road().lines()
    df = float(np.mean(np.diff(omega))) * 6.0 / 3.6 / (2 * np.pi)
    band = (omega[-1] - omega[0]) * 6.0 / 3.6 / (2 * np.pi)
    assert df <= c.bandwidth_hz[0] <= band


def test_liftoff_caveat_where_the_wheels_would_leave_the_road(curve, model):
    # Class E at 8 km/h: the linearised tyre force falls below zero often (spectral_tire_forces says so).
    road = es.Iso8608Road("E")
    p = max(t["liftoff_probability"] for t in spectral_tire_forces(model, road, 8.0).values())
    assert p > 1e-3
    a = spectral_a_w(model, road, 8.0, channels=("deck_az",))["deck_az"]
    est = estimate_roughness(_segments([a, 0.05], [8.0, 5.0]), curve)
    assert est["liftoff_probability"].iloc[0] == pytest.approx(p, rel=1e-6)
    assert "leave the road" in est["caveat"].iloc[0]
    assert est["caveat"].iloc[1] == ""


def test_no_estimate_when_slow_or_outside_the_speeds(curve):
    est = estimate_roughness(_segments([0.3, 0.3], [1.0, 30.0]), curve, min_speed_kmh=3.0)
    assert est["gd_n0_m3"].isna().all()
    assert "slower than 3 km/h" in est["caveat"].iloc[0] and "outside the model's computed" in est["caveat"].iloc[1]


def test_band_limited_curve_leaves_out_the_lines_above_the_band(model):
    full = response_curve(model, "handlebar_az", speeds_kmh=(20.0,))
    cut = response_curve(model, "handlebar_az", speeds_kmh=(20.0,), band_edge_hz=5.0)
    assert cut.a_w_ref_ms2[0] < full.a_w_ref_ms2[0]
    ref = es.Iso8608Road(road_class=None, gd_n0_m3=64e-6)
    assert full.a_w_ref_ms2[0] == pytest.approx(
        spectral_a_w(model, ref, 20.0, channels=("handlebar_az",))["handlebar_az"], rel=1e-12
    )


def test_unknown_sensor_is_refused_naming_the_choices(model):
    with pytest.raises(es.ParameterError, match="handlebar"):
        response_curve(model, "seat_az")


def test_speeds_needed_bracket_the_segments_speeds():
    from escooter_rs.ride.roughness import speeds_needed

    grid = tuple(float(v) for v in np.arange(3.0, 40.01, 0.5))
    assert speeds_needed([12.2, 15.0, 17.9, 1.0], 3.0, grid) == tuple(float(v) for v in np.arange(12.0, 18.01, 0.5))
    assert speeds_needed([12.0], 3.0, grid) == (11.5, 12.0, 12.5)
    assert speeds_needed([1.0], 3.0, grid) == (3.0, 3.5)
