"""The measured numerics floor: the same simulation at half the RK4 step.

Oracle: RK4's error on a smooth input falls as dt^4, so on a long-wave road halving the step changes
the acquired channels by a tiny fraction of their RMS; on a road with a sharp step the step's sampling
of the edge dominates and the floor is far larger (what the fixed numerics level stood for).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from escooter_rs.diagnosis.align import Alignment, Variant
from escooter_rs.diagnosis.case import Run
from escooter_rs.diagnosis.numerics import numerics_floor
from escooter_rs.model import ScooterModel
from escooter_rs.road import Profile

MODEL = {
    "frame": {"mass_kg": 6.7, "cog_x_m": 0.08, "cog_z_m": 0.18, "iyy_cog_kgm2": 1.07},
    "front_wheel": {"x_m": 0.399, "z_m": 0.06, "mass_kg": 3.5},
    "rear_wheel": {"x_m": -0.391, "z_m": -0.06, "mass_kg": 1.0},
    "tire_front": {"law": "linear", "c_ns_per_m": 100.0, "contact": "bilateral", "k_n_per_m": 1.1e5},
    "tire_rear": {"law": "linear", "c_ns_per_m": 110.0, "contact": "bilateral", "k_n_per_m": 1.27e5},
    "rider": {"model": "rigid", "mass_kg": 74.0, "cog_x_m": 0.0, "cog_z_m": 0.72, "iyy_cog_kgm2": 13.6},
    "handlebar": {"x_m": 0.45, "z_m": 1.0},
}


def _floor(h_of_x) -> float:
    x = np.arange(0.0, 30.0, 0.0005)
    run = Run(
        "run1",
        Path("run1.csv"),
        Profile(x, h_of_x(x)),
        18.0,
        500.0,
        4.0,
        {c: np.ones(1000) for c in ("front_hub_az", "deck_az")},
    )
    fl = numerics_floor([run], Variant(ScooterModel.from_dict(MODEL)), {"run1": Alignment(5.0, 0.0)})
    return max(fl["run1"].values())


def test_smooth_road_leaves_almost_nothing_and_a_sharp_edge_much_more() -> None:
    smooth = _floor(lambda x: 0.005 * np.sin(2 * np.pi * x / 2.0))
    sharp = _floor(lambda x: np.where((x > 8.0) & (x < 8.03), 0.01, 0.0))
    assert smooth < 1e-4, smooth
    assert sharp > 30 * smooth, (smooth, sharp)
