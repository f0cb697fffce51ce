"""The first impact's onset, against signals whose impact time is known: a quiet approach, an approach
under a periodic vibration (an out-of-round wheel: the vibration must not be read as the impact), and
an approach too loud to tell an impact from (no onset)."""

from __future__ import annotations

import numpy as np
import pytest

from escooter_rs.diagnosis.align import onset_fraction, onset_s
from escooter_rs.diagnosis.rules import DEFAULT_RULES

FS = 500.0
T_IMPACT_S = 0.8


def _recording(background: float, f_hz: float = 7.3, n: int = 1450) -> np.ndarray:
    """Two channels: a decaying 25 Hz impact response of peak ~1 starting at T_IMPACT_S, over a sine of
    amplitude ``background`` at the start, growing to twice that by the impact (a vibration beating with a body
    mode)."""
    t = np.arange(n) / FS
    after = np.clip(t - T_IMPACT_S, 0.0, None)
    impact = np.where(t >= T_IMPACT_S, np.sin(2 * np.pi * 25.0 * after) * np.exp(-after / 0.08), 0.0)
    vib = background * np.minimum(1.0 + t / T_IMPACT_S, 2.0) * np.sin(2 * np.pi * f_hz * t + 0.3)
    return np.column_stack([impact + vib, 0.7 * impact - vib])


def test_a_quiet_approach_keeps_the_rules_fraction() -> None:
    y = _recording(0.0)
    assert onset_fraction(y, FS) == DEFAULT_RULES.onset_fraction
    t = onset_s(y, FS)
    assert t is not None and T_IMPACT_S <= t <= T_IMPACT_S + 0.01


def test_a_vibrating_approach_is_not_read_as_the_impact() -> None:
    """At a fifth of the peak the vibration crosses the fixed share before the impact (the mechanism
    that pulled a time base a vibration period away); read above the approach's level, the onset is the impact's."""
    y = _recording(0.11)
    early = onset_s(y, FS, fraction=DEFAULT_RULES.onset_fraction)
    assert early is not None and early < T_IMPACT_S - 0.05
    fraction = onset_fraction(y, FS)
    assert fraction is not None and fraction > DEFAULT_RULES.onset_fraction
    t = onset_s(y, FS, fraction=fraction)
    assert t is not None and t == pytest.approx(T_IMPACT_S, abs=0.01)


def test_an_approach_as_loud_as_the_impact_gives_no_onset() -> None:
    assert onset_fraction(_recording(0.5), FS) is None
