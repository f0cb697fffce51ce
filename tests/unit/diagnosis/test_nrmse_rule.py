"""NRMSEs are summed up by one rule (the RMS over runs and channels), written once."""

from __future__ import annotations

import math
from pathlib import Path

import escooter_rs.diagnosis as diag
from escooter_rs.diagnosis.nrmse import rms_nrmse


def test_rms_over_runs_and_channels() -> None:
    table = {"r1": {"a": 0.3, "b": 0.4}, "r2": {"a": 1.2}}
    assert math.isclose(rms_nrmse(table), math.sqrt((0.09 + 0.16 + 1.44) / 3))
    assert math.isclose(rms_nrmse(table, ["r1"]), math.sqrt((0.09 + 0.16) / 2))
    assert math.isnan(rms_nrmse(table, ["r3"]))
    assert math.isnan(rms_nrmse({}))


def test_the_rule_is_written_once() -> None:
    """No module of the diagnosis sums NRMSEs its own way (the result types, fits and reports call nrmse.py)."""
    pkg = Path(diag.__file__).parent
    offenders = [
        str(p.relative_to(pkg))
        for p in pkg.rglob("*.py")
        if p.name != "nrmse.py" and "np.sqrt(np.mean(np.square(" in p.read_text()
    ]
    assert offenders == []
