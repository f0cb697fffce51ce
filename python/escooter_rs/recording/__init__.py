"""Users' accelerometer recordings: layouts, time bases, units, three axes and gravity, whole-ride comfort."""

from __future__ import annotations

from .figures import (
    AxisFigures,
    TriaxialComfort,
    WeightedSignal,
    axis_figures,
    is_full_band,
    triaxial_comfort,
    weighted_signal,
)
from .gravity import GravityAligned, gravity_align
from .layout import Layout
from .lowrate import BandLimited, band_limited_comfort
from .read import Recording, Table, read_recording, read_recordings, read_table
from .ride import RideWindow, ride_windows
from .triaxial import TriaxialRecording, read_triaxial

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
    "TriaxialRecording",
    "read_triaxial",
    "GravityAligned",
    "gravity_align",
    "AxisFigures",
    "TriaxialComfort",
    "axis_figures",
    "is_full_band",
    "triaxial_comfort",
    "WeightedSignal",
    "weighted_signal",
]
