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
