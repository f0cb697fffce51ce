"""A ride recorded by a phone: its segments' comfort and road roughness, and a city's rides on a map.

:func:`analyse_ride` reads one ride's files (accelerations, GNSS fixes, optionally gyro, on one
clock), cuts it into segments by distance or time and gives each its ISO 2631-1 figures and,
with a scooter model's :func:`response_curve`, its ISO 8608 roughness. ``docs/recordings.md``
("A ride", "Road roughness from a ride", "A city's rides") has the equations and the limits.
"""

from __future__ import annotations

from .analyse import RideResult, analyse_ride
from .files import RideFiles, ride_files
from .gnss import GnssTrack, read_gnss
from .roughness import ResponseCurve, estimate_roughness, response_curve
from .segments import SEGMENT_COLUMNS, Segmentation
from .track import Track, haversine_m, track_of

__all__ = [
    "RideResult",
    "analyse_ride",
    "RideFiles",
    "ride_files",
    "GnssTrack",
    "read_gnss",
    "ResponseCurve",
    "estimate_roughness",
    "response_curve",
    "SEGMENT_COLUMNS",
    "Segmentation",
    "Track",
    "haversine_m",
    "track_of",
]
