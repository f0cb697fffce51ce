"""Users' accelerometer recordings: layouts, time bases, units, whole-ride comfort."""

from __future__ import annotations

from .layout import Layout
from .lowrate import BandLimited, band_limited_comfort
from .read import Recording, Table, read_recording, read_recordings, read_table
from .ride import RideWindow, ride_windows

__all__ = [
    "Recording",
    "Table",
    "Layout",
    "read_recording",
    "read_recordings",
    "read_table",
    "BandLimited",
    "band_limited_comfort",
    "RideWindow",
    "ride_windows",
]
