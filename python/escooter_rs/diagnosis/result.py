"""The diagnosis' result types: a :class:`Candidate` per effect tried, the :class:`Diagnosis` of a case.

Every method answers with a :class:`Diagnosis`: the fields and diagnosis.json keys all methods share
are declared and written here once; a method's subclass adds only what is its own (the measured
roads' :class:`MeasuredRoadDiagnosis` below, the spectral and the mixed ones beside their methods)
through :meth:`Diagnosis.fit_json` and :meth:`Diagnosis.method_json`. Plain data (no pipeline
code), so that the explanation and the report read them without importing the selection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from .._validate import mps_to_kmh
from . import summary
from .case import Case
from .nrmse import rms_nrmse, round_nrmse
from .recalibrate import FitResult

__all__ = ["Candidate", "Diagnosis", "MeasuredRoadDiagnosis", "fit_json", "rms_nrmse", "round_nrmse"]


def _num(v: float, digits: int = 4) -> float | None:
    return round(float(v), digits) if math.isfinite(v) else None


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
    scored_on: str = ""
    """The one channel a measurement term's ``score`` is read on ("" = every channel, as a force acts)."""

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
            **({"scored_on": self.scored_on} if self.scored_on else {}),
        }


@dataclass(kw_only=True)
class Diagnosis:
    """What :func:`~escooter_rs.diagnosis.diagnose` returns, whatever the method: ``effects`` (FORMAT.md's
    answer), ``to_json()`` (the diagnosis.json contract); :func:`escooter_rs.diagnosis.write_report` writes its report.

    The fits (``baseline``, ``recalibrated``, ``final``) are the method's own type; each method's subclass
    says how one is written (:meth:`fit_json`) and adds its own keys (:meth:`method_json`).
    """

    case: Case
    effects: list[str]
    explanation: str = ""
    located: list[dict] = field(default_factory=list)
    """Where the residual (or, with accepted effects, the accepted physics) lives, largest first."""
    baseline: Any = None
    recalibrated: Any = None
    final: Any = None
    validation: dict[str, Any] = field(default_factory=dict)
    candidates: list[Candidate] = field(default_factory=list)
    noise_floor: dict[str, dict[str, float]] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    rules: Any = None
    """The rules the diagnosis ran with."""
    selection: dict[str, Any] = field(default_factory=dict)
    """How forward selection went: its rounds and why it stopped (``selection.Selection.to_json``)."""
    found: list[dict] = field(default_factory=list)
    """FORMAT.md's ``found`` entries: terms outside the library, found, modelled and fitted
    (``found.found_entries``)."""
    extra_warnings: list[str] = field(default_factory=list)
    """Warnings of the diagnosis itself, after the case's own."""

    @property
    def warnings(self) -> list[str]:
        return list(self.case.warnings) + self.extra_warnings

    def fit_json(self, f: Any) -> dict[str, Any]:
        """One fit (baseline, recalibrated or final) as diagnosis.json writes it."""
        raise NotImplementedError

    def method_json(self) -> dict[str, Any]:
        """The method's own diagnosis.json keys, after the shared ones."""
        return {}

    def to_json(self) -> dict[str, Any]:
        return {
            "case": self.case.name,
            "effects": self.effects,
            "found": self.found,
            "located": self.located,
            "fit": {
                "baseline": self.fit_json(self.baseline),
                "recalibrated": self.fit_json(self.recalibrated),
                "final": self.fit_json(self.final),
                "validation": self.validation,
            },
            "candidates": [c.to_json() for c in self.candidates],
            "selection": self.selection,
            "noise_floor_nrmse": self.noise_floor,
            "explanation": self.explanation,
            "warnings": self.warnings,
            "timings_s": {k: round(v, 2) for k, v in self.timings_s.items()},
            **self.method_json(),
        }


def fit_json(f: FitResult | Any, time_base: dict[str, dict[str, Any]], bias: dict[str, float], **extra) -> dict:
    """A fit's diagnosis.json entry: NRMSE per run and channel, their RMS, parameters with σ, biases, time bases."""
    return {
        "nrmse": round_nrmse(f.nrmse),
        "rms_nrmse": round(extra.pop("rms_nrmse", f.mean_nrmse()), 4),
        **extra,
        "params": {k: round(v, 5) for k, v in f.params.items()},
        "sigma": {k: round(v, 5) for k, v in f.sigma.items()},
        "bias": {k: round(v, 5) for k, v in bias.items()},
        "time_base": time_base,
    }


@dataclass(kw_only=True)
class MeasuredRoadDiagnosis(Diagnosis):
    """The diagnosis of runs on measured roads, compared in the time domain (``select.run_diagnosis``)."""

    located_recalibrated: list[dict] = field(default_factory=list)
    """The regions holding most of the recalibrated baseline's residual (``located`` is this when no effect is accepted;
    with accepted effects ``located`` lists the windows where the accepted physics acts)."""
    time_local: Any = None
    """The :class:`~escooter_rs.diagnosis.timelocal.TimeLocal` verdict (a change during a run)."""
    found_without: dict[str, dict] = field(default_factory=dict)
    """Per run, the final model's channels with the found terms taken out (its factors and time bases kept): the
    report's "without"."""
    numerics_floor: dict[str, dict[str, float]] = field(default_factory=dict)
    """Per run and channel, the NRMSE the simulator's time step leaves (numerics.numerics_floor, at the recalibrated
    model)."""
    library_in_model: list[str] = field(default_factory=list)
    """Library effects accepted into the final model (with ``effects == ["unexplained"]`` they explain part of the
    residual)."""

    def fit_json(self, f: FitResult) -> dict[str, Any]:
        time_base = {
            r: {"speed_kmh": round(mps_to_kmh(a.speed_mps), 4), "tau_s": round(a.tau_s, 5)} for r, a in f.align.items()
        }
        return fit_json(f, time_base, f.bias)

    def method_json(self) -> dict[str, Any]:
        def energy_rounded(regions: list[dict]) -> list[dict]:
            return [{k: (round(v, 6) if k == "energy" else v) for k, v in g.items()} for g in regions]

        return {
            "located": energy_rounded(self.located),
            "located_recalibrated": energy_rounded(self.located_recalibrated),
            "library_effects_in_model": self.library_in_model,
            "numerics_floor_nrmse": {
                r: {c: round(v, 5) for c, v in ch.items()} for r, ch in self.numerics_floor.items()
            },
            "time_local": self.time_local.to_json() if self.time_local is not None else None,
            "nrmse_definition": summary.NRMSE_DEFINITION,
            "parameters": summary.parameters(self),
            "correlations": summary.correlations(self, self.rules.report_min_correlation),
            "time_bases": summary.time_bases(self),
            "residual_check": summary.residual_check(self),
        }
