"""Roads: obstacles, tabulated profiles, ISO 8608 random roads, enveloping, analysis, the ``--road`` syntax.

One module per kind (:mod:`.obstacle`, :mod:`.profile`, :mod:`.iso8608`); :mod:`.composite`
sums them into a :class:`Road`; :mod:`.spec` parses the ``--road`` strings of every kind.
"""

from __future__ import annotations

from .analysis import classify, welch_psd
from .composite import Road, as_road, sample_road
from .enveloping import (
    Enveloping,
    as_enveloping,
    bench_wheel_load_n,
    envelope,
    envelope_footprint,
    enveloped_road,
    measured_envelope,
)
from .iso8608 import ISO8608_CLASSES, Iso8608Road, iso8608_from_spec, run_grids
from .obstacles import OBSTACLE_DEFAULT_X_M, SEED000_BLOCKS, Obstacle, obstacle
from .profile import Profile, read_profile_csv
from .spec import ROAD_KINDS, parse_road

__all__ = [
    "Road",
    "as_road",
    "sample_road",
    "Obstacle",
    "obstacle",
    "OBSTACLE_DEFAULT_X_M",
    "SEED000_BLOCKS",
    "Profile",
    "read_profile_csv",
    "Iso8608Road",
    "ISO8608_CLASSES",
    "iso8608_from_spec",
    "run_grids",
    "parse_road",
    "ROAD_KINDS",
    "classify",
    "welch_psd",
    "bench_wheel_load_n",
    "envelope",
    "envelope_footprint",
    "measured_envelope",
    "Enveloping",
    "as_enveloping",
    "enveloped_road",
]
