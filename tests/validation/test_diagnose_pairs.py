"""Two effects at once on measured roads: a pair no single candidate explains alone is named whole.

A development case of the concealed suite (tests/reference/concealed_suite.py, seed base 900): a
flexible stem and the hands on a biodynamic rider, each at strength 0.6. Fitted alone, the stem
takes the hands' damping into its own (its damping ratio at the bound) and cuts the fit runs'
residual by a fifth; the hands alone by a few per cent; neither passes the rule, and the answer
was ``unexplained``. Fitted together they explain it (docs/diagnosis.md, "Two effects at once: the
mechanism and its fix"). A few minutes of CPU on the 2-core machine.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from reference.concealed_suite import run_case


@pytest.mark.slow
def test_stem_and_hands_named_together(tmp_path: Path) -> None:
    row = run_case(tmp_path, "frame_flex+hand_arm_coupling", 1, 0.6, seed_base=900)
    assert row["diagnosed"] == row["truth"] == "frame_flex+hand_arm_coupling", row
    # Both carry over to the run the fit never saw.
    assert row["held_out_nrmse"]["final"] < 0.5 * row["held_out_nrmse"]["recalibrated"], row


@pytest.mark.slow
@pytest.mark.parametrize(
    "pair",
    [
        "rider_biodynamics+tire_liftoff",
        # The wheel lifts off only in the held-out run (block A at 20 km/h; the fit runs cross blocks C); named
        # whole since the simulated road keeps its edges where they are (the stem alone had left it at 0.76).
        "frame_flex+tire_liftoff",
    ],
)
def test_a_pair_with_a_lift_off_is_named_whole(pair: str, tmp_path: Path) -> None:
    """A lift-off next to another missing effect (fresh seeds, strength 0.6).

    Two mechanisms lost one of the pair: the lift-off gains nothing alone while the rider's modes
    are missing, so it was never among the pair stage's members (now the best single is paired with
    every other effect); and a lift-off run the model could not fit drifted to 17.5 km/h for a
    nominal 22 over the fits, so its held-out score judged nothing (now every fit stays within
    ``Rules.speed_nominal_span`` of the nominal speed).
    """
    row = run_case(tmp_path, pair, 1, 0.6, seed_base=5100)
    assert row["diagnosed"] == row["truth"] == pair, row
