"""Users' accelerometer recordings: layouts, time bases, units, whole-ride comfort."""

from __future__ import annotations

from .layout import Layout
from .read import Recording, Table, read_recording, read_recordings, read_table

__all__ = ["Recording", "Table", "Layout", "read_recording", "read_recordings", "read_table"]
