"""The diagnosis' result types: a :class:`Candidate` per effect tried, the :class:`Diagnosis` of a case.

Plain data (no pipeline code), so that the explanation and the report read them without importing
the selection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from .._validate import mps_to_kmh
from . import summary
from .case import Case
from .recalibrate import FitResult


def _num(v: float, digits: int = 4) -> float | None:
    return round(float(v), digits) if math.isfinite(v) else None


def round_nrmse(d: dict[str, dict[str, float]]) -> dict[str, dict[str, float]]:
    """Per-run, per-channel NRMSE values rounded as diagnosis.json writes them."""
    return {r: {c: round(v, 4) for c, v in ch.items()} for r, ch in d.items()}


@dataclass
class Candidate:
    effect: str
    params: dict[str, float]
    fit_nrmse: float
    validation_nrmse: float
    score: float
    accepted: bool = False
    detail: dict = field(default_factory=dict)
    """Held-out NRMSE per run and channel."""
    delta_bic: float = float("nan")
    """Information criterion against the recalibrated baseline on the fit runs (negative favours the candidate)."""
    prior_rank: int = 0
    """Rank by the located signature, before any fit (1 = the signature points to it first)."""
    round: int = 1
    """Forward-selection round: 1 = fitted on top of the recalibrated baseline, 2 = on top of the first accepted effect,
    ..."""
    on_top_of: list[str] = field(default_factory=list)
    """The effects accepted before this round, fitted together with this one."""
    ref_fit_nrmse: float = float("nan")
    """Fit runs' RMS NRMSE of the round's reference (the accepted model refitted the same way), against which ``score``
    is the relative fall."""
    ref_validation_nrmse: float = float("nan")
    """The reference's held-out RMS NRMSE."""
    without_effect_fit_nrmse: float = float("nan")
    """Fit runs' RMS NRMSE of the candidate's own fit with its effect taken out (factors and time bases
    kept): where that is below the reference, the gain is the factors' better optimum, not the effect's."""
    screen: float = float("nan")
    """A dictionary term's screen: the share of the residual energy it could explain before any fit (NaN: a library
    effect)."""
    status: str = "fitted"
    """``fitted``; on roads nobody measured also ``evidence`` (judged on the implied tyre forces, not fitted) or why
    the descriptor cannot test it (``not identifiable``, ...)."""
    reason: str = ""
    """Why a candidate is not fitted (its status)."""
    evidence: dict = field(default_factory=dict)
    """What an ``evidence`` candidate was judged on."""

    def to_json(self) -> dict[str, Any]:
        return {
            "effect": self.effect,
            "score": round(self.score, 4),
            "params": {k: round(v, 5) for k, v in self.params.items()},
            "fit_nrmse": _num(self.fit_nrmse),
            "validation_nrmse": _num(self.validation_nrmse),
            "accepted": self.accepted,
            "fitted": self.status == "fitted" and math.isfinite(self.validation_nrmse),
            "delta_bic": _num(self.delta_bic, 1),
            "signature_rank": self.prior_rank,
            "status": self.status,
            "round": self.round,
            "on_top_of": self.on_top_of,
            "reference_fit_nrmse": _num(self.ref_fit_nrmse),
            "reference_validation_nrmse": _num(self.ref_validation_nrmse),
            "without_effect_fit_nrmse": _num(self.without_effect_fit_nrmse),
            **({"screen": round(self.screen, 4)} if math.isfinite(self.screen) else {}),
            **({"reason": self.reason} if self.reason else {}),
            **({"evidence": self.evidence} if self.evidence else {}),
        }


@dataclass
class Diagnosis:
    """Typed result of :func:`diagnose`; ``to_json()`` gives the diagnosis.json contract."""

    case: Case
    effects: list[str]
    located: list[dict]
    baseline: FitResult
    recalibrated: FitResult
    final: FitResult
    validation: dict[str, Any]
    candidates: list[Candidate]
    noise_floor: dict[str, dict[str, float]]
    explanation: str
    timings_s: dict[str, float] = field(default_factory=dict)
    rules: Any = None
    """The :class:`~escooter_rs.diagnosis.rules.Rules` the diagnosis ran with."""
    located_recalibrated: list[dict] = field(default_factory=list)
    """The regions holding most of the recalibrated baseline's residual (``located`` is this when no effect is accepted;
    with accepted effects ``located`` lists the windows where the accepted physics acts)."""
    time_local: Any = None
    """The :class:`~escooter_rs.diagnosis.timelocal.TimeLocal` verdict (a change during a run)."""
    found: list[dict] = field(default_factory=list)
    """FORMAT.md's ``found`` entries: terms outside the library, found, modelled and fitted
    (``found.found_entries``)."""
    found_without: dict[str, dict] = field(default_factory=dict)
    """Per run, the final model's channels with the found terms taken out (its factors and time bases kept): the
    report's "without"."""
    numerics_floor: dict[str, dict[str, float]] = field(default_factory=dict)
    """Per run and channel, the NRMSE the simulator's time step leaves (numerics.numerics_floor, at the recalibrated
    model)."""
    library_in_model: list[str] = field(default_factory=list)
    selection: dict[str, Any] = field(default_factory=dict)
    """How forward selection went: its rounds and why it stopped (``selection.Selection.to_json``)."""
    """Library effects accepted into the final model (with ``effects == ["unexplained"]`` they explain part of the
    residual)."""

    def to_json(self) -> dict[str, Any]:
        def nr(f: FitResult) -> dict:
            return {
                "nrmse": {r: {c: round(v, 4) for c, v in ch.items()} for r, ch in f.nrmse.items()},
                "rms_nrmse": round(f.mean_nrmse(), 4),
                "params": {k: round(v, 5) for k, v in f.params.items()},
                "sigma": {k: round(v, 5) for k, v in f.sigma.items()},
                "bias": {k: round(v, 5) for k, v in f.bias.items()},
                "time_base": {
                    r: {"speed_kmh": round(mps_to_kmh(a.speed_mps), 4), "tau_s": round(a.tau_s, 5)}
                    for r, a in f.align.items()
                },
            }

        return {
            "case": self.case.name,
            "effects": self.effects,
            "found": self.found,
            "library_effects_in_model": self.library_in_model,
            "located": [{k: (round(v, 6) if k == "energy" else v) for k, v in g.items()} for g in self.located],
            "located_recalibrated": [
                {k: (round(v, 6) if k == "energy" else v) for k, v in g.items()} for g in self.located_recalibrated
            ],
            "fit": {
                "baseline": nr(self.baseline),
                "recalibrated": nr(self.recalibrated),
                "final": nr(self.final),
                "validation": self.validation,
            },
            "candidates": [c.to_json() for c in self.candidates],
            "selection": self.selection,
            "noise_floor_nrmse": self.noise_floor,
            "numerics_floor_nrmse": {
                r: {c: round(v, 5) for c, v in ch.items()} for r, ch in self.numerics_floor.items()
            },
            "time_local": self.time_local.to_json() if self.time_local is not None else None,
            "explanation": self.explanation,
            "warnings": self.case.warnings,
            "timings_s": {k: round(v, 2) for k, v in self.timings_s.items()},
            "nrmse_definition": summary.NRMSE_DEFINITION,
            "parameters": summary.parameters(self),
            "correlations": summary.correlations(self, self.rules.report_min_correlation),
            "time_bases": summary.time_bases(self),
            "residual_check": summary.residual_check(self),
        }
