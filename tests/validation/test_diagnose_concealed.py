"""A seeded subset of the concealed-effect suite (tests/reference/concealed_suite.py): the truth
simulator writes a case with one effect concealed, the diagnosis must name it; parameter-only
errors must give [] and an effect outside the library (an unsprung rear wheel) "unexplained".
About 20-60 s a case on the 2-core machine (the posture-change case, 5 s runs: ~90 s).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reference.concealed_suite import run_case


@pytest.mark.slow
@pytest.mark.parametrize(
    "effect", ["none", "rear_suspension", "tire_nonlinear_stiffness", "hand_arm_coupling", "frame_flex"]
)
def test_concealed_effect_named(effect: str, tmp_path: Path) -> None:
    row = run_case(tmp_path, effect, 0, 1.0)
    assert row["diagnosed"] == row["truth"], row
    if effect not in ("none", "rear_suspension"):
        # The named effect must carry over to the held-out run, and fit clearly better than the baseline.
        assert row["held_out_nrmse"]["final"] < 0.7 * row["held_out_nrmse"]["recalibrated"], row
        assert row["rms_nrmse"]["final"] < 3 * max(row["noise_floor"], 0.05), row


@pytest.mark.slow
@pytest.mark.parametrize(
    ("effect", "variant", "strength"),
    [
        # Each needs a choice of sections 4 and 5 of docs/diagnosis.md:
        ("sensor_lowpass", 3, 0.486),  # 82 Hz first-order pole: the -3 dB parametrisation, no cap
        ("rider_biodynamics", 5, 0.3),  # rider modes x 3.3: the 2-DOF rider's wide range
        # 3.9 kN/m hands: recalibrated 0.075, once under a fixed numerics level of 0.10 and missed; the measured
        # level (docs/diagnosis.md, "Floors") lets the selection reach them.
        ("hand_arm_coupling", 3, 0.486),
        # ... and the control the lower floor must keep at []: parameter errors on a biodynamic baseline.
        ("none_biodynamic", 0, 1.0),
    ],
)
def test_weak_concealed_effect_named(effect: str, variant: int, strength: float, tmp_path: Path) -> None:
    row = run_case(tmp_path, effect, variant, strength)
    assert row["diagnosed"] == row["truth"], row
    if row["truth"] != "none":
        assert row["held_out_nrmse"]["final"] < row["held_out_nrmse"]["recalibrated"], row


class _Run:
    def __init__(self, rid: str, y: np.ndarray, fs: float) -> None:
        self.id, self.channels, self.sample_rate_hz = rid, {"handlebar_az": y}, fs


@pytest.mark.parametrize("f_true", [23.3, 28.4, 36.7, 61.0])
def test_residual_peak_finds_a_lightly_damped_mode(f_true: float) -> None:
    """The frame_flex start: the handlebar residual's peak must land within a fraction of the mode's
    +-zeta f basin (zeta 0.02), from two noisy 2 s runs at 500 Hz whose model lacks the mode."""
    from escooter_rs.diagnosis.effects import residual_peak_hz

    fs, zeta = 500.0, 0.02
    rng = np.random.default_rng(7)
    runs, sims = [], {}
    for i, t0 in enumerate((0.7, 0.8)):
        t = np.arange(1000) / fs
        rigid = np.where(t > t0, 3.0 * np.exp(-8 * (t - t0)) * np.sin(2 * np.pi * 7.0 * (t - t0)), 0.0)
        w = 2 * np.pi * f_true
        ring = np.where(t > t0, 5.0 * np.exp(-zeta * w * (t - t0)) * np.sin(w * np.sqrt(1 - zeta**2) * (t - t0)), 0.0)
        runs.append(_Run(f"run{i}", rigid + ring + 0.3 + rng.normal(0, 0.05, t.size), fs))
        sims[f"run{i}"] = {"handlebar_az": rigid}
    f = residual_peak_hz(runs, sims, {"handlebar_az": 0.3}, "handlebar_az", 10.0, 90.0)
    assert f is not None and abs(f - f_true) < 0.25 * zeta * f_true, f


def test_residual_peak_none_without_the_channel() -> None:
    from escooter_rs.diagnosis.effects import residual_peak_hz

    r = _Run("run1", np.zeros(100), 500.0)
    r.channels = {"deck_az": np.ones(100)}
    assert residual_peak_hz([r], {"run1": {"deck_az": np.ones(100)}}, {}, "handlebar_az", 10.0, 90.0) is None


@pytest.mark.slow
@pytest.mark.parametrize(
    ("effect", "variant"),
    [
        # The hands' fore-aft element, a 2nd-order sensor at 200 Hz, two effects at once
        ("hand_arm_foreaft", 0),
        ("sensor_lowpass_200", 0),
        ("frame_flex+sensor_lowpass", 0),
    ],
)
def test_issue15_class_named(effect: str, variant: int, tmp_path: Path) -> None:
    row = run_case(tmp_path, effect, variant, 1.0)
    assert row["diagnosed"] == row["truth"], row
    assert row["held_out_nrmse"]["final"] < 0.7 * row["held_out_nrmse"]["recalibrated"], row


@pytest.mark.slow
def test_change_within_a_run_is_unexplained_with_its_time(tmp_path: Path) -> None:
    """The rider's posture changes mid-run (out of the library): ``unexplained``, by the time-local test,
    and each run it flags dates the change within 0.3 s on a random road (the truth's time, truth.json)."""
    import json

    from escooter_rs.diagnosis import diagnose
    from reference.concealed_suite import EFFECTS
    from reference.truth_sim import make_case

    case = tmp_path / "posture"
    make_case(case, "posture_change", seed=1000 * EFFECTS.index("posture_change") + 2)
    j = diagnose(case).to_json()
    assert j["effects"] == ["unexplained"], j["effects"]
    tl = j["time_local"]
    assert tl["changed_runs"], tl
    truth = {r["id"]: r for r in json.loads((case / "truth.json").read_text())["runs"]}
    for rid in tl["changed_runs"]:
        if truth[rid]["obstacle"].startswith("ISO"):
            assert abs(tl["runs"][rid]["change_s"] - truth[rid]["t_change_s"]) < 0.3, (rid, tl["runs"][rid], truth[rid])
    assert "local in time" in j["explanation"]
