"""The shared examples are diagnosed correctly, with the contract's keys (slow: about a minute per case)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from conftest import SHARED  # noqa: E402

EXAMPLES = SHARED / "recordings" / "examples"
ANSWERS = json.loads((EXAMPLES / "answers.json").read_text()) if (EXAMPLES / "answers.json").exists() else {}


def normal(effects: list[str]) -> set[str]:
    return {e for e in effects if e != "none"}


@pytest.mark.slow
@pytest.mark.skipif(not ANSWERS, reason="shared examples not present")
@pytest.mark.parametrize("name", sorted(ANSWERS))
def test_example_diagnosed(name: str, tmp_path: Path) -> None:
    from escooter_rs.cli.diagnose import run
    import argparse

    out = tmp_path / "out"
    assert run(argparse.Namespace(case_dir=str(EXAMPLES / name), out=str(out))) == 0
    j = json.loads((out / "diagnosis.json").read_text())
    assert normal(j["effects"]) == normal(ANSWERS[name]["effects"])
    assert {"case", "effects", "located", "fit", "candidates", "explanation"} <= set(j)
    assert {"baseline", "recalibrated", "final", "validation"} <= set(j["fit"])
    runs = {r["id"] for r in json.loads((EXAMPLES / name / "case.json").read_text())["runs"]}
    assert set(j["fit"]["final"]["nrmse"]) == runs
    # The model must fit at least as well after the diagnosis as the recalibrated baseline.
    assert j["fit"]["final"]["rms_nrmse"] <= j["fit"]["recalibrated"]["rms_nrmse"] + 1e-9
    assert (out / "report.html").read_text().count("data:image/png;base64") >= 2
    if name == "ex04":
        # Parameter-only case: recalibration brings the residual down to near the noise level.
        assert j["fit"]["recalibrated"]["rms_nrmse"] < 0.1


@pytest.mark.slow
@pytest.mark.skipif(not ANSWERS, reason="shared examples not present")
def test_partial_case_still_diagnosed(tmp_path: Path) -> None:
    """A run without handlebar_az (and a one-run case) is diagnosed with what is there."""
    import shutil

    from escooter_rs.diagnosis import diagnose

    case = tmp_path / "ex04_partial"
    shutil.copytree(EXAMPLES / "ex04", case)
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
