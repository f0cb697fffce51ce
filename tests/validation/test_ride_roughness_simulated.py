"""Roughness from rides simulated over known ISO 8608 roads: the class comes back.

Each ride is the package's simulation of cano2024 (unilateral tyres: the model itself, not its
linearisation) over an ISO 8608 road of class A, B or C at 5, 6.5 and 8 km/h, written in the
phone logger's format with a 16° tilted sensor, 200 Hz with jitter and GNSS at 1 Hz, then read
back by ``analyse_ride`` with no options. The estimate never sees the road.
"""

from __future__ import annotations

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.ride import Segmentation, analyse_ride, response_curve
from escooter_rs.ride.synthetic import write_simulated_ride

CLASSES = ("A", "B", "C")


@pytest.fixture(scope="module")
def curve():
    return response_curve(es.preset("cano2024"), "handlebar_az")


@pytest.fixture(scope="module")
def rides(tmp_path_factory, curve):
    out = {}
    for k, c in enumerate(CLASSES):
        folder = tmp_path_factory.mktemp("roads") / f"road{c}"
        write_simulated_ride(folder, road_class=c, speeds_kmh=(5.0, 6.5, 8.0), leg_m=100.0, seed=100 + k)
        out[c] = analyse_ride(folder, segmentation=Segmentation(segment_m=20.0), curve=curve)
    return out


@pytest.mark.parametrize("road_class", CLASSES)
def test_the_class_comes_back(rides, road_class):
    seg = rides[road_class].segments
    true_gd = es.Iso8608Road(road_class).gd_n0
    moving = seg[seg["gd_n0_m3"].notna()]
    assert len(moving) >= 12
    # The ride's estimate (the segments' geometric mean) is in the road's class, within a factor 1.5 of its Gd(n0).
    gd = float(np.exp(np.mean(np.log(moving["gd_n0_m3"]))))
    assert es._core.iso8608_classify_gd_n0(gd) == road_class
    assert 1 / 1.5 < gd / true_gd < 1.5
    # Most segments alone get the class, and their 95 % intervals hold the true Gd(n0) about as often as they should.
    assert (moving["iso8608_class"] == road_class).mean() >= 0.7
    inside = (moving["gd_n0_lo_m3"] <= true_gd) & (true_gd <= moving["gd_n0_hi_m3"])
    assert inside.mean() >= 0.75
    # A caveat exactly where the linearised model's wheels would leave the road more than the spectral path allows.
    assert ((moving["caveat"] != "") == (moving["liftoff_probability"] > 1e-3)).all()
    if road_class == "A":
        assert (moving["caveat"] == "").all()


def test_the_sensor_tilt_is_found(rides):
    for r in rides.values():
        assert r.tilt_deg == pytest.approx(16.0, abs=0.3)
