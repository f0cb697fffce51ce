"""Segments along a ride: edges by distance or time, and each segment's figures against a sine's exact ones."""

from __future__ import annotations

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.ride.segments import Segmentation, segment_edges, segment_ride
from escooter_rs.ride.track import EARTH_RADIUS_M, Track
from escooter_rs.ride.weighting import weight_ride


def test_edges_every_width_and_a_short_last_piece_joins_the_one_before():
    np.testing.assert_allclose(segment_edges(np.linspace(0, 100, 1001), 20.0), [0, 20, 40, 60, 80, 100])
    # 105 m: the last 5 m (under half of 20) joins the segment before.
    np.testing.assert_allclose(segment_edges(np.linspace(0, 105, 1051), 20.0), [0, 20, 40, 60, 80, 105])
    # 115 m: a last piece of 15 m stands.
    np.testing.assert_allclose(segment_edges(np.linspace(0, 115, 1151), 20.0), [0, 20, 40, 60, 80, 100, 115])


def _straight_track(t0: float, duration_s: float, speed_mps: float) -> Track:
    t = t0 + np.arange(0.0, duration_s + 1e-9, 1.0)
    s = speed_mps * (t - t0)
    lat = 40.0 + np.degrees(s / EARTH_RADIUS_M)
    return Track(t, s, np.full_like(t, speed_mps), lat, np.full_like(t, -111.0), "speed")


@pytest.fixture(scope="module")
def sine_ride():
    fs, f, amp = 200.0, 4.0, 1.5
    t = np.arange(0.0, 100.0, 1 / fs)
    vertical = amp * np.sin(2 * np.pi * f * t)
    horizontal = np.stack([0.5 * np.sin(2 * np.pi * 2.0 * t), np.zeros_like(t)], axis=1)
    clock0 = 5000.0
    track = _straight_track(clock0 - 1.0, 102.0, 5.0)
    w = weight_ride(vertical, fs, horizontal_ms2=horizontal)
    table, ranges, notes = segment_ride(w, clock0 + t, track, Segmentation(segment_m=20.0))
    return table, fs, f, amp


def test_segments_cover_the_ride_every_20_m(sine_ride):
    table, *_ = sine_ride
    # 100 s at 5 m/s = 500 m: 25 segments of 20 m (4 s each).
    assert len(table) == 25
    np.testing.assert_allclose(table["length_m"].iloc[:-1], 20.0, atol=0.03)
    np.testing.assert_allclose(table["duration_s"].iloc[:-1], 4.0, atol=0.01)
    np.testing.assert_allclose(table["speed_kmh"], 18.0, rtol=1e-9)
    assert table["start_s"].iloc[0] == pytest.approx(0.0) and table["end_s"].iloc[-1] == pytest.approx(100.0, abs=0.01)


def test_each_segments_figures_are_the_sines(sine_ride):
    table, fs, f, amp = sine_ride
    # Steady state (after the first segment): a weighted sine of amplitude A|W(f)|.
    a = amp * float(es.weighting_magnitude([f], "Wk")[0])
    steady = table.iloc[2:-1]
    np.testing.assert_allclose(steady["a_w_ms2"], a / np.sqrt(2), rtol=0.01)
    np.testing.assert_allclose(steady["mtvv_ms2"], a / np.sqrt(2), rtol=0.01)
    np.testing.assert_allclose(steady["crest_factor"], np.sqrt(2), rtol=0.01)
    # VDV of a sine over T: A (3T/8)^(1/4).
    np.testing.assert_allclose(steady["vdv_ms175"], a * (3 * steady["duration_s"] / 8) ** 0.25, rtol=0.01)
    ax = 0.5 * float(es.weighting_magnitude([2.0], "Wd")[0]) / np.sqrt(2)
    np.testing.assert_allclose(steady["a_wx_ms2"], ax, rtol=0.01)
    np.testing.assert_allclose(steady["a_v_ms2"], np.hypot(ax, a / np.sqrt(2)), rtol=0.01)
    assert set(steady["colour"]) == {es.comfort_colour(a / np.sqrt(2))}


def test_segments_by_time():
    fs = 200.0
    t = np.arange(0.0, 30.0, 1 / fs)
    w = weight_ride(np.sin(2 * np.pi * 3 * t), fs)
    table, _, _ = segment_ride(
        w, 100.0 + t, _straight_track(99.0, 32.0, 4.0), Segmentation(segment_m=None, segment_s=5.0)
    )
    assert len(table) == 6
    np.testing.assert_allclose(table["duration_s"], 5.0, atol=1e-9)
    np.testing.assert_allclose(table["length_m"], 20.0, atol=0.03)
