"""Distance along the track: haversine against the sphere's arc, the speed's integral, positions between fixes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from escooter_rs.errors import ParameterError
from escooter_rs.ride.gnss import GnssTrack
from escooter_rs.ride.track import EARTH_RADIUS_M, haversine_m, track_of


def test_haversine_is_the_arc_on_the_sphere():
    # One degree of latitude along a meridian, and of longitude along the equator: R·π/180.
    arc = EARTH_RADIUS_M * math.pi / 180
    assert haversine_m(10.0, 20.0, 11.0, 20.0) == pytest.approx(arc, rel=1e-12)
    assert haversine_m(0.0, 0.0, 0.0, 1.0) == pytest.approx(arc, rel=1e-12)
    # Along a parallel at 60°, a short step shrinks by cos 60° = 1/2.
    assert haversine_m(60.0, 0.0, 60.0, 0.001) == pytest.approx(arc * 0.001 * 0.5, rel=1e-6)


def _gnss(t, lat, lon, v):
    t, lat, lon = (np.asarray(x, dtype=float) for x in (t, lat, lon))
    has = v is not None
    return GnssTrack(None, t, lat, lon, np.asarray(v, dtype=float) if has else np.full_like(t, np.nan), has, 0, ())  # type: ignore[arg-type]


def test_distance_from_the_speed_and_from_the_positions():
    # Due north at 5 m/s for 10 s: 50 m either way.
    t = np.arange(11.0)
    lat = 40.0 + np.degrees(5.0 * t / EARTH_RADIUS_M)
    tr = track_of(_gnss(t, lat, np.full_like(t, -111.0), np.full_like(t, 5.0)))
    assert tr.distance_from == "speed" and tr.s_m[-1] == pytest.approx(50.0, rel=1e-12)
    tp = track_of(_gnss(t, lat, np.full_like(t, -111.0), None))
    assert tp.distance_from == "positions" and tp.s_m[-1] == pytest.approx(50.0, rel=1e-9)
    np.testing.assert_allclose(tp.speed_mps, 5.0, rtol=1e-9)
    # Between fixes: linear in time.
    s, v, la, lo = tr.at([2.5])
    assert s[0] == pytest.approx(12.5) and la[0] == pytest.approx((lat[2] + lat[3]) / 2)


def test_speed_source_without_a_speed_column_is_refused():
    with pytest.raises(ParameterError, match="no speed column"):
        track_of(_gnss([0, 1], [40, 40.0001], [-111, -111], None), "speed")
