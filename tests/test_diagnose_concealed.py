"""A seeded subset of the concealed-effect suite (tests/reference/concealed_suite.py): the truth
simulator writes a case with one effect concealed, the diagnosis must name it; parameter-only
errors must give [] and an effect outside the library (an unsprung rear wheel) "unexplained".
About 20 s a case on the 2-core machine.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from reference.concealed_suite import run_case  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("effect", ["none", "rear_suspension", "tire_nonlinear_stiffness", "hand_arm_coupling"])
def test_concealed_effect_named(effect: str, tmp_path: Path) -> None:
    row = run_case(tmp_path, effect, 0, 1.0)
    assert row["diagnosed"] == row["truth"], row
    if effect not in ("none", "rear_suspension"):
        # The named effect must carry over to the held-out run, and fit clearly better than the baseline.
        assert row["held_out_nrmse"]["final"] < 0.7 * row["held_out_nrmse"]["recalibrated"], row
        assert row["rms_nrmse"]["final"] < 3 * max(row["noise_floor"], 0.05), row
