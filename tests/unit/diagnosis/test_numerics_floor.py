"""The measured numerics floor: the same simulation at half the RK4 step.

Oracle: RK4's error on a smooth input falls as dt^4, so on a long-wave road halving the step changes
the acquired channels by a tiny fraction of their RMS. A sharp step of the road is as converged: the core
takes a step that holds the edge as straight, so the tyre damper's impulse is the exact c dh whatever the
step (sampled at the stages instead, it jitters with the edge's phase, and the floor was over 30 x the smooth road's). A
tyre that leaves the road is not: its force has a kink at lift-off and touch-down, where RK4's local
error is O(dt^2) instead of O(dt^5), and the floor is orders of magnitude above the smooth road's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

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


def _floor(h_of_x, contact: str = "bilateral") -> float:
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
    model = ScooterModel.from_dict(MODEL).with_contact(contact)
    fl = numerics_floor([run], Variant(model), {"run1": Alignment(5.0, 0.0)})
    return max(fl["run1"].values())


def test_smooth_road_and_sharp_edge_leave_almost_nothing_and_a_lift_off_much_more() -> None:
    smooth = _floor(lambda x: 0.005 * np.sin(2 * np.pi * x / 2.0))
    sharp = _floor(lambda x: np.where((x > 8.0) & (x < 8.03), 0.01, 0.0))
    # 20 mm down at 5 m/s: the wheels leave the road (a unilateral tyre cannot pull them down).
    lift_off = _floor(lambda x: np.where((x > 8.0) & (x < 8.08), 0.02, 0.0), "unilateral")
    assert smooth < 1e-4, smooth
    assert sharp < 1e-4, sharp
    assert lift_off > 100 * max(smooth, sharp), (smooth, sharp, lift_off)


def test_numerics_level_is_a_multiple_of_the_measured_floor_never_under_the_bound() -> None:
    """The level is numerics_floor_ratio x the RMS over runs and channels of the measured floor, or the lower
    bound numerics_level_min_nrmse where that is larger (hand-computed: RMS of 0.03 and 0.04 is 0.0354)."""
    from escooter_rs.diagnosis.numerics import numerics_level
    from escooter_rs.diagnosis.rules import Rules

    rules = Rules(numerics_floor_ratio=3.0, numerics_level_min_nrmse=0.06)
    assert numerics_level({"run1": {"a": 0.03}, "run2": {"a": 0.04}}, rules) == pytest.approx(3 * 0.0353553, rel=1e-5)
    assert numerics_level({"run1": {"a": 0.003, "b": 0.004}}, rules) == 0.06
    assert numerics_level({}, rules) == 0.06
