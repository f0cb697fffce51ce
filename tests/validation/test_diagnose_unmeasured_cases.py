"""Whole diagnoses of cases on roads nobody measured (slow): the project's own examples, seeded
concealed cases of the unmeasured-road suite, and a mixed case.

The examples (examples/cases/, answers in answers.json) run on a clean clone; the seeded cases are
written by the independent truth simulator (tests/reference/unmeasured_truth.py) at the suite's
development seeds (seed base 0), shortened to 10 s runs at 200 Hz (a phone's rate) to keep the
test near half a minute a case.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from reference.paths import ROOT
from reference.unmeasured_suite import EFFECTS
from reference.unmeasured_truth import make_unmeasured_case

CASES = ROOT / "examples" / "cases"
ANSWERS = json.loads((CASES / "answers.json").read_text()) if (CASES / "answers.json").exists() else {}


def normal(effects: list[str]) -> set[str]:
    return {e for e in effects if e != "none"}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ANSWERS))
def test_project_example_diagnosed(name: str, tmp_path: Path) -> None:
    from escooter_rs.cli.diagnose import run

    out = tmp_path / "out"
    assert run(argparse.Namespace(case_dir=str(CASES / name), out=str(out))) == 0
    j = json.loads((out / "diagnosis.json").read_text())
    assert normal(j["effects"]) == normal(ANSWERS[name]["effects"]), j["explanation"]
    assert {"case", "effects", "located", "fit", "candidates", "explanation"} <= set(j)
    assert {"baseline", "recalibrated", "final", "validation"} <= set(j["fit"])
    runs = {r["id"] for r in json.loads((CASES / name / "case.json").read_text())["runs"]}
    assert set(j["fit"]["final"]["nrmse"]) == runs
    assert j["fit"]["final"]["rms_nrmse"] <= j["fit"]["recalibrated"]["rms_nrmse"] + 1e-9
    assert (out / "report.html").read_text().count("data:image/png;base64") >= 2


@pytest.mark.slow
@pytest.mark.parametrize(
    ("effect", "variant"),
    [
        ("frame_flex", 0),
        ("rider_biodynamics", 0),
        ("hand_arm_coupling", 1),
        ("none", 0),
        ("rear_suspension", 0),
        ("tire_liftoff", 0),
        ("sensor_lowpass", 0),
    ],
)
def test_concealed_unmeasured_case(effect: str, variant: int, tmp_path: Path) -> None:
    """Named when the descriptor can see it; [] (and listed as not testable) when it cannot; out-of-library
    unexplained."""
    from escooter_rs.diagnosis import diagnose

    case = tmp_path / f"{effect}_{variant}"
    make_unmeasured_case(case, effect, 1000 * EFFECTS.index(effect) + variant, duration_s=10.0, fs=200.0)
    d = diagnose(case)
    j = d.to_json()
    want = {"none": set(), "rear_suspension": {"unexplained"}, "sensor_lowpass": set()}.get(effect, {effect})
    assert normal(j["effects"]) == want, j["explanation"]
    if effect == "sensor_lowpass":
        assert any(x["effect"] == "sensor_lowpass" for x in j["not_identifiable"])
        assert "sensor_lowpass" in j["explanation"]
    if want and want != {"unexplained"} and effect != "tire_liftoff":
        # The named effect carries over to the held-out run.
        v = j["fit"]["validation"]
        assert v["final_nrmse"] < 0.7 * v["recalibrated_nrmse"], v


@pytest.mark.slow
def test_mixed_case_combines_both_methods(tmp_path: Path) -> None:
    """A sensor low-pass: the measured runs see it, the unmeasured ones cannot test it; the answer keeps it."""
    from escooter_rs.diagnosis import diagnose, write_report

    case = tmp_path / "mixed"
    make_unmeasured_case(
        case,
        "sensor_lowpass",
        1000 * EFFECTS.index("sensor_lowpass") + 1,
        n_runs=2,
        measured_runs=2,
        duration_s=10.0,
        fs=200.0,
    )
    d = diagnose(case)
    j = d.to_json()
    assert normal(j["effects"]) == {"sensor_lowpass"}, j["explanation"]
    assert j["by_method"]["time_domain"]["runs"] == ["run3", "run4"] and j["by_method"]["spectral"]["runs"] == [
        "run1",
        "run2",
    ]
    assert set(j["fit"]["final"]["nrmse"]) == {"run1", "run2", "run3", "run4"}
    paths = write_report(d, tmp_path / "out")
    assert (tmp_path / "out" / "measured" / "report.html").exists() and (
        tmp_path / "out" / "unmeasured" / "report.html"
    ).exists()
    assert paths["html"].read_text().count("data:image/png;base64") >= 2
