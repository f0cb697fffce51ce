"""Users' accelerometer recordings: reading, time bases, units."""

from __future__ import annotations

from .read import Recording, read_recording

__all__ = ["Recording", "read_recording"]
