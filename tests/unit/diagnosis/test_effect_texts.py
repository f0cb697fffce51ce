"""Every text about an effect comes from the effect: each library entry reads its own fitted parameters, and both
explanations say something of every effect they accept (none vanishes for want of a table entry elsewhere)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from escooter_rs.diagnosis.effects import LIBRARY
from escooter_rs.diagnosis.result import Candidate
from escooter_rs.diagnosis.rules import DEFAULT_RULES
from escooter_rs.diagnosis.spectral.explain import explain_spectral


def _two_points(e) -> tuple[dict[str, float], dict[str, float]]:
    lo = {q.name: q.lo for q in e.params}
    hi = {q.name: q.hi for q in e.params}
    return lo, hi


@pytest.mark.parametrize("effect", [e for e in LIBRARY if e.params], ids=lambda e: e.name)
def test_reading_follows_each_parameter(effect) -> None:
    """Moving any one parameter from its lower to its upper bound changes the effect's reading: it reads them all."""
    lo, hi = _two_points(effect)
    base = effect.describe(lo)
    assert base and "{" not in base
    for q in effect.params:
        assert effect.describe(dict(lo, **{q.name: hi[q.name]})) != base, (effect.name, q.name)


class _Fit:
    def __init__(self, v: float) -> None:
        self.v = v

    def mean_nrmse(self, runs=None) -> float:
        return self.v


@pytest.mark.parametrize("effect", [e for e in LIBRARY if e.params], ids=lambda e: e.name)
def test_spectral_explanation_names_every_accepted_effect(effect) -> None:
    """An accepted effect is described with its fitted parameters, whatever its name."""
    params = {q.name: q.hi for q in effect.params}
    cand = Candidate(effect.name, params, 0.1, 0.1, 0.5, accepted=True)
    d = SimpleNamespace(
        used=["r1"],
        baseline=_Fit(0.3),
        recalibrated=_Fit(0.2),
        final=_Fit(0.05),
        validation={"noise_floor_rms_nrmse": 0.02},
        case=SimpleNamespace(runs=[SimpleNamespace(id="r1")]),
        located=[],
        candidates=[cand],
        effects=[effect.name],
        spectra={},
        identifiability=[],
    )
    text = explain_spectral(d, {e.name: e for e in LIBRARY}, DEFAULT_RULES.spectral, 0.05, False)
    assert f"Adding {effect.name} ({effect.physics}; {effect.describe(params)}" in text
