"""The examples are diagnosed correctly, with the contract's keys (slow: 10-60 s per case).

Two sets: the shared examples (../shared/recordings/examples, when present) and the cases shipped
with the package (python/escooter_rs/examples/cases, written by tests/reference/make_example_cases.py
and, for runs on unmeasured roads, by tests/reference/unmeasured_examples.py), each with its answers.json.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from reference.paths import PACKAGED_CASES, SHARED, shared_or_packaged

EXAMPLES = SHARED / "recordings" / "examples"
ANSWERS = json.loads((EXAMPLES / "answers.json").read_text()) if (EXAMPLES / "answers.json").exists() else {}
# Shipped with the package: a missing answers.json is an error here, not zero tests.
PACKAGED_ANSWERS = json.loads((PACKAGED_CASES / "answers.json").read_text())


def normal(effects: list[str]) -> set[str]:
    return {e for e in effects if e != "none"}


def _check(case_dir: Path, answer: list[str], tmp_path: Path) -> None:
    import argparse

    from escooter_rs.cli.diagnose import run

    name = case_dir.name
    runs_meta = json.loads((case_dir / "case.json").read_text())["runs"]
    measured = all("road" in r for r in runs_meta)
    EXAMPLES_DIR = case_dir.parent

    out = tmp_path / "out"
    assert run(argparse.Namespace(case_dir=str(case_dir), out=str(out))) == 0
    j = json.loads((out / "diagnosis.json").read_text())
    assert normal(j["effects"]) == normal(answer), (j["effects"], answer)
    assert {"case", "effects", "located", "fit", "candidates", "explanation"} <= set(j)
    assert {"baseline", "recalibrated", "final", "validation"} <= set(j["fit"])
    runs = {r["id"] for r in json.loads((EXAMPLES_DIR / name / "case.json").read_text())["runs"]}
    assert set(j["fit"]["final"]["nrmse"]) == runs
    # The model must fit at least as well after the diagnosis as the recalibrated baseline.
    assert j["fit"]["final"]["rms_nrmse"] <= j["fit"]["recalibrated"]["rms_nrmse"] + 1e-9
    assert (out / "report.html").read_text().count("data:image/png;base64") >= 2
    if not normal(answer):
        # Parameter-only case: recalibration brings the residual down to near the noise level.
        assert j["fit"]["recalibrated"]["rms_nrmse"] < 0.1
    if measured:
        # The report's items an engineer acts on are there (the measured-road pipeline's).
        assert {"parameters", "correlations", "time_bases", "residual_check", "nrmse_definition"} <= set(j)
        assert {t["run"] for t in j["time_bases"]} == runs


#: Every example the tests can see: the shared ones when present (ex01-ex09) and the packaged ones
#: always, so that a clean clone without ../shared skips nothing.
CASES = [(EXAMPLES / n, ANSWERS[n]["effects"]) for n in sorted(ANSWERS)] + [
    (PACKAGED_CASES / n, PACKAGED_ANSWERS[n]["effects"]) for n in sorted(PACKAGED_ANSWERS)
]


@pytest.mark.slow
@pytest.mark.parametrize(("case_dir", "answer"), CASES, ids=[c.name for c, _ in CASES])
def test_example_diagnosed(case_dir: Path, answer: list[str], tmp_path: Path) -> None:
    _check(case_dir, answer, tmp_path)


def test_packaged_examples_listed() -> None:
    """Every shipped case has its answer, and every measured-road class of the generator is shipped."""
    from reference.make_example_cases import CASES

    assert set(CASES) <= set(PACKAGED_ANSWERS), sorted(set(CASES) - set(PACKAGED_ANSWERS))
    for name in PACKAGED_ANSWERS:
        assert (PACKAGED_CASES / name / "case.json").exists(), name


@pytest.mark.slow
def test_partial_case_still_diagnosed(tmp_path: Path) -> None:
    """A run without handlebar_az (and a one-run case) is diagnosed with what is there."""
    import shutil

    from escooter_rs.diagnosis import diagnose

    case = tmp_path / "partial"
    shutil.copytree(shared_or_packaged("ex04", "m08"), case)
    for p in case.iterdir():
        p.chmod(0o644)
    meta = json.loads((case / "case.json").read_text())
    meta["runs"] = meta["runs"][:1]
    (case / "case.json").write_text(json.dumps(meta))
    rows = [r.split(",") for r in (case / "run1.csv").read_text().splitlines()]
    (case / "run1.csv").write_text("\n".join(",".join(r[:4]) for r in rows) + "\n")
    j = diagnose(case).to_json()
    assert set(j["fit"]["final"]["nrmse"]["run1"]) == {"front_hub_az", "rear_hub_az", "deck_az"}
    assert j["fit"]["recalibrated"]["rms_nrmse"] < 0.1
    assert normal(j["effects"]) == set()
    assert any("handlebar_az" in w for w in j["warnings"])
