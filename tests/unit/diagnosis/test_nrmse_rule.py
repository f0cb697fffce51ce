"""NRMSEs are summed up by one rule (the RMS over runs and channels), written once."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import escooter_rs.diagnosis as diag
from escooter_rs.diagnosis.nrmse import residual_scale, rms_nrmse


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


def test_the_scaled_residual_sums_to_the_nrmse() -> None:
    """A residual divided by the recording's scale has squares that sum to the channel's NRMSE squared."""
    rng = np.random.default_rng(3)
    rec = rng.normal(0.0, 2.5, 700)
    res = rng.normal(0.0, 0.4, 700)
    nrmse = math.sqrt(np.mean(res**2)) / math.sqrt(np.mean(rec**2))
    assert math.isclose(float(np.sum((res / residual_scale(rec)) ** 2)), nrmse**2, rel_tol=1e-12)


def test_the_residual_scale_is_written_once() -> None:
    """No module scales a channel's residual its own way (RMS x sqrt of its length): they call nrmse.py."""
    pkg = Path(diag.__file__).parent
    offenders = [
        str(p.relative_to(pkg))
        for p in pkg.rglob("*.py")
        if p.name != "nrmse.py" and any(f in p.read_text() for f in ("sqrt(len(y))", "np.mean(y**2) * len(y)"))
    ]
    assert offenders == []
