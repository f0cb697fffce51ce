"""Where a ride went: distance along the GNSS track and positions at any time.

Distance comes from the receiver's speed (Doppler, the default where the file has a
speed column: it does not grow while the scooter stands, as position noise does) or from
the positions; positions between fixes are linear in time. Lengths on the ground are
great-circle (haversine) distances on a sphere of radius R = 6 371 008.8 m (the mean
Earth radius), within 0.5 % of the ellipsoid's at any latitude:

```text
d = 2R asin( sqrt( sin²(Δφ/2) + cos φ1 cos φ2 sin²(Δλ/2) ) )
s(t_k) = Σ_{j<k} ½ (v_j + v_{j+1}) (t_{j+1} − t_j)      (from the speed)
```
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from .gnss import GnssTrack

__all__ = ["EARTH_RADIUS_M", "haversine_m", "Track", "track_of", "DISTANCE_SOURCES"]

EARTH_RADIUS_M = 6_371_008.8
DISTANCE_SOURCES = ("auto", "speed", "positions")
_F64 = npt.NDArray[np.float64]


def haversine_m(lat1: npt.ArrayLike, lon1: npt.ArrayLike, lat2: npt.ArrayLike, lon2: npt.ArrayLike) -> _F64:
    """Great-circle distance between points given in degrees, m."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dp, dl = p2 - p1, np.radians(np.asarray(lon2) - np.asarray(lon1))
    h = np.sin(dp / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    return np.asarray(2 * EARTH_RADIUS_M * np.arcsin(np.sqrt(np.clip(h, 0.0, 1.0))), dtype=float)


@dataclass(frozen=True)
class Track:
    """The track at the fixes: time (shared clock, s), distance along it (m), speed (m/s), position."""

    t_s: _F64
    s_m: _F64
    speed_mps: _F64
    lat_deg: _F64
    lon_deg: _F64
    distance_from: str

    def at(self, t_s: npt.ArrayLike) -> tuple[_F64, _F64, _F64, _F64]:
        """Distance (m), speed (m/s), latitude and longitude (deg) at times ``t_s``, linear between fixes."""
        t = np.asarray(t_s, dtype=float)
        return (
            np.interp(t, self.t_s, self.s_m),
            np.interp(t, self.t_s, self.speed_mps),
            np.interp(t, self.t_s, self.lat_deg),
            np.interp(t, self.t_s, self.lon_deg),
        )


def track_of(gnss: GnssTrack, distance_from: str = "auto") -> Track:
    """Distance and speed along ``gnss`` from its speed column or its positions.

    ``auto`` takes the speed column where there is one.
    """
    if distance_from not in DISTANCE_SOURCES:
        raise ParameterError(
            f"invalid parameter `distance_from` = {distance_from!r}: must be one of {', '.join(DISTANCE_SOURCES)}",
            "distance_from",
            repr(distance_from),
            " | ".join(DISTANCE_SOURCES),
        )
    step_m = haversine_m(gnss.lat_deg[:-1], gnss.lon_deg[:-1], gnss.lat_deg[1:], gnss.lon_deg[1:])
    dt = np.diff(gnss.t_s)
    if distance_from == "speed" and not gnss.has_speed:
        raise ParameterError(
            f"invalid parameter `distance_from` = 'speed': {gnss.path} has no speed column; use positions",
            "distance_from",
            "'speed'",
            "positions",
        )
    use_speed = gnss.has_speed and distance_from in ("auto", "speed")
    if use_speed:
        v = np.clip(gnss.speed_mps, 0.0, None)
        s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    else:
        s = np.concatenate([[0.0], np.cumsum(step_m)])
        # Speed at a fix: the central difference of the distance (one-sided at the ends).
        v = np.gradient(s, gnss.t_s) if s.size > 1 else np.zeros_like(s)
    return Track(
        gnss.t_s, s, np.asarray(v, dtype=float), gnss.lat_deg, gnss.lon_deg, "speed" if use_speed else "positions"
    )
