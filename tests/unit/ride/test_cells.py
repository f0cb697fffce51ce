"""The speed exponent fitted from the data, and segments on road cells with counts and intervals."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from escooter_rs.ride.cells import aggregate_cells
from escooter_rs.ride.speedfit import fit_speed_exponent
from escooter_rs.ride.track import EARTH_RADIUS_M


def test_exponent_within_cells_recovers_a_known_power_law():
    # a_w = c_cell · v^1.3 · noise, the cells' roughness c spread far more than the noise, and
    # fast riders on the rough cells: a pooled fit would be biased, the within-cell one is not.
    rng = np.random.default_rng(3)
    cells = np.repeat(np.arange(60), 6)
    c = np.exp(rng.normal(0, 0.8, 60))[cells]
    v = rng.uniform(8, 25, cells.size) * (1 + 0.3 * (c > 1))
    a = c * v**1.3 * np.exp(rng.normal(0, 0.1, cells.size))
    fit = fit_speed_exponent(a, v, cells)
    assert fit.method == "within cells" and fit.n_cells == 60
    assert fit.lo < 1.3 < fit.hi and fit.hi - fit.lo < 0.2


def test_exponent_falls_back_to_pooled_when_no_cell_is_passed_twice():
    v = np.linspace(5, 25, 20)
    fit = fit_speed_exponent(0.1 * v**0.8, v, np.arange(20))
    assert fit.method.startswith("pooled") and fit.exponent == pytest.approx(0.8, abs=1e-9)


def _ride(lat0, n_seg, a_w, speed_kmh, seg_m=20.0):
    k = 180 / (np.pi * EARTH_RADIUS_M)
    s0 = np.arange(n_seg) * seg_m
    return pd.DataFrame(
        {
            "start_lat_deg": lat0 + s0 * k,
            "end_lat_deg": lat0 + (s0 + seg_m) * k,
            "start_lon_deg": np.full(n_seg, -111.0),
            "end_lon_deg": np.full(n_seg, -111.0),
            "a_w_ms2": a_w,
            "speed_kmh": np.full(n_seg, speed_kmh),
            "gd_n0_m3": np.full(n_seg, 64e-6),
        }
    )


def test_two_rides_on_one_street_share_its_cells():
    # 5 segments of 20 m due north: 100 m, 10 or 11 cells of 10 m, each passed by both rides.
    r1 = _ride(40.0, 5, np.full(5, 1.0), 10.0)
    r2 = _ride(40.0, 5, np.full(5, 2.0), 20.0)
    cm = aggregate_cells([r1, r2], cell_m=10.0, ref_speed_kmh=15.0)
    assert 10 <= len(cm.cells) <= 11
    assert (cm.cells["n_rides"] == 2).all()
    # Both rides' a_w at 15 km/h through the fitted n (here exactly 1 = log 2 / log 2, pooled):
    assert cm.fit.exponent == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(cm.cells["a_w_ref_ms2"], 1.5, rtol=1e-9)
    np.testing.assert_allclose(cm.cells["gd_n0_m3"], 64e-6, rtol=1e-9)
    assert set(cm.cells["iso8608_class"]) == {"B"}
    # Cell centres lie on the street (within half a cell of its longitude).
    assert np.all(np.abs(cm.cells["lon_deg"] + 111.0) * EARTH_RADIUS_M * np.pi / 180 * np.cos(np.radians(40)) < 10.0)


def test_interval_of_a_cell_is_the_t_interval_of_its_passes_logs():
    from scipy.stats import t as student

    rides = [_ride(40.0, 1, np.array([a]), 15.0, seg_m=4.0) for a in (1.0, 1.2, 0.9, 1.1)]
    # No spread of speeds (every ride at 15 km/h): no exponent, and the cell keeps the a_w as measured.
    cm = aggregate_cells(rides, cell_m=10.0, ref_speed_kmh=15.0, lat_ref_deg=40.0)
    assert np.isnan(cm.fit.exponent)
    assert cm.cells["a_w_ref_ms2"].iloc[0] == pytest.approx(np.exp(np.mean(np.log([1.0, 1.2, 0.9, 1.1]))), rel=1e-9)
    rides = [
        _ride(40.0, 1, np.array([a]), v, seg_m=4.0)
        for a, v in ((1.0, 15.0), (1.2, 15.0), (0.9, 15.0), (1.1, 15.0), (0.5, 7.5))
    ]
    cm = aggregate_cells(rides, cell_m=10.0, ref_speed_kmh=15.0, lat_ref_deg=40.0)
    row = cm.cells.iloc[0]
    assert row["n_segments"] == 5
    la = np.log([1.0, 1.2, 0.9, 1.1, 0.5 * 2**cm.fit.exponent])
    half = student.ppf(0.975, 4) * la.std(ddof=1) / np.sqrt(5)
    assert row["a_w_ref_ms2"] == pytest.approx(np.exp(la.mean()), rel=1e-9)
    assert row["a_w_ref_lo_ms2"] == pytest.approx(np.exp(la.mean() - half), rel=1e-9)
    assert row["a_w_ref_hi_ms2"] == pytest.approx(np.exp(la.mean() + half), rel=1e-9)
