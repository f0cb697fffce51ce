"""A fitted speed stays where FORMAT.md says the actual one is: within a few per cent of the nominal
speed, however far a chain of fits would have carried it (each fit moves it within its own span)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from escooter_rs.diagnosis.case import Run
from escooter_rs.diagnosis.recalibrate import speed_bounds
from escooter_rs.diagnosis.rules import DEFAULT_RULES
from escooter_rs.road import Profile

RULES = DEFAULT_RULES


def _run(speed_kmh: float) -> Run:
    return Run("run1", Path("run1.csv"), Profile(np.array([0.0, 50.0]), np.zeros(2)), speed_kmh, 500.0, 5.0, {})


@given(st.floats(10.0, 30.0), st.floats(0.7, 1.3))
def test_bounds_stay_within_the_nominal_span(speed_kmh: float, ratio: float) -> None:
    """Whatever the current estimate, no fit may leave the nominal span, and the range is never empty."""
    v_nom = speed_kmh / 3.6
    lo, hi = speed_bounds(_run(speed_kmh), ratio * v_nom, RULES)
    assert v_nom * (1 - RULES.speed_nominal_span) - 1e-12 <= lo < hi <= v_nom * (1 + RULES.speed_nominal_span) + 1e-12


def test_an_estimate_near_nominal_keeps_its_own_span() -> None:
    v_nom = 20.0 / 3.6
    lo, hi = speed_bounds(_run(20.0), v_nom, RULES)
    assert lo == pytest.approx(v_nom * (1 - min(RULES.fit_speed_span, RULES.speed_nominal_span)))
    assert hi == pytest.approx(v_nom * (1 + min(RULES.fit_speed_span, RULES.speed_nominal_span)))


def test_a_drifted_estimate_is_pulled_back_into_the_nominal_range() -> None:
    """A run fitted at 17.5 km/h for a nominal 22 (20 % off): the next fit may only bring it back."""
    v_nom = 22.0 / 3.6
    lo, hi = speed_bounds(_run(22.0), 17.5 / 3.6, RULES)
    assert lo >= v_nom * (1 - RULES.speed_nominal_span) - 1e-12 and hi > lo
