"""The spectral method of forward selection (:mod:`..selection`): runs on roads nobody measured.

Candidates are fitted on the leave-one-channel-out descriptor (:mod:`.descriptors`) and judged by
the time-domain rule with the thresholds of :class:`.rules.SpectralRules` (docs/diagnosis.md, "Roads
nobody measured"). Round 1 fits every library effect the descriptor can test on its own; a further
effect (round 2) is fitted jointly with the accepted one and judged on the residual beyond the noise
(:mod:`.pairs`); with no single effect accepted, a pair of the best singles may pass together.
Lift-off is not fitted: it is judged on the tyre forces the recordings imply (:mod:`.nonlinear`).
There is no search outside the library here (the dictionary's terms need the road).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any

from ...errors import EscooterError
from ..case import Case
from ..effects import BY_NAME, Effect
from ..result import Candidate, rms_nrmse
from ..rules import SpectralRules
from ..selection import SelectedModel
from .descriptors import RunSpectra
from .fit import Problem, SpectralFit, fit_from_starts, validate
from .identifiability import EVIDENCE, FITTED, Identifiability
from .nonlinear import TireForces
from .pairs import best_pair, cheapest, fit_joint, fit_on_top, noise_corrected_gain, passes

log = logging.getLogger(__name__)

Model = SelectedModel[SpectralFit]


def n_eff(spectra: dict[str, RunSpectra], runs: list[str], rules: SpectralRules) -> float:
    """Independent residual samples of the fit runs: 2 x bandwidth x kept time per channel."""
    n = 0.0
    for r in runs:
        S = spectra[r]
        t0, t1 = S.kept_s
        n += len(S.channels) * 2 * (S.band_hz[1] - S.band_hz[0]) * (t1 - t0) * rules.bic_bandwidth_share
    return max(2.0, n)


def delta_bic(f: SpectralFit, ref: SpectralFit, n: float, k: int) -> float:
    return float(n * math.log(max(f.cost, 1e-300) / max(ref.cost, 1e-300)) + k * math.log(n))


def _starts(effect: Effect, *bases: dict[str, float]) -> list[dict[str, float]]:
    return [dict(b, **s) for s in (list(effect.starts) or [{}]) for b in bases]


def liftoff_evidence(forces: dict[str, TireForces], rules: SpectralRules) -> dict[str, Any]:
    """Per run: seconds each tyre's implied force spends below ``tension_share_of_load`` x its static load."""
    return {
        r: {k: round(v, 3) for k, v in t.unloaded_s(rules.tension_share_of_load).items()} for r, t in forces.items()
    }


@dataclass
class SpectralMethod:
    """Forward selection's :class:`~..selection.Method` on the profile-independent descriptor."""

    case: Case
    base_params: list
    spectra: dict[str, RunSpectra]
    rules: SpectralRules
    recal: SpectralFit
    p0: dict[str, float]
    fit_runs: list[str]
    held: list[str]
    used: list[str]
    ref: Model
    """The recalibrated baseline refitted on the fit runs, with its held-out NRMSE."""
    floor: dict[str, dict[str, float]]
    floor_level: float
    residual_left: bool
    low_residual: bool
    candidates: list[Candidate] = field(default_factory=list)
    """Round 1: every applicable effect, in the library's order (fitted, judged on evidence, or not testable)."""
    fits: dict[str, SpectralFit] = field(default_factory=dict)
    """Round 1's fits by effect."""

    def __post_init__(self) -> None:
        self.max_effects = self.rules.max_effects
        self.n_eff = n_eff(self.spectra, self.fit_runs, self.rules)
        self.floor_fit = rms_nrmse(self.floor, self.fit_runs)
        self.floor_held = rms_nrmse(self.floor, self.held) if self.held else self.floor_fit

    # --- round 1: every effect on its own -------------------------------------------------------
    def screen(
        self, applicable: list[Effect], ident: dict[str, Identifiability], prior: dict[str, int], forces: dict
    ) -> None:
        """Round 1's candidates, one per applicable effect (fitted even when nothing is to be explained: the
        report shows what each would do)."""
        for e in applicable:
            c, f = self._candidate(e, ident[e.name], prior[e.name], forces)
            if c is not None:
                self.candidates.append(c)
            if f is not None:
                self.fits[e.name] = f

    def _candidate(
        self, e: Effect, idf: Identifiability, prior_rank: int, forces: dict[str, TireForces]
    ) -> tuple[Candidate | None, SpectralFit | None]:
        """One library effect as a candidate: judged on the implied tyre forces, reported as not testable, or
        fitted on the descriptor; (the candidate, its fit), either None where it has none (a fit that failed:
        neither)."""
        rules, recal = self.rules, self.recal
        common = dict(
            prior_rank=prior_rank,
            ref_fit_nrmse=self.ref.fit.mean_nrmse(),
            ref_validation_nrmse=self.ref.validation_nrmse,
        )
        if idf.status == EVIDENCE:
            ev = liftoff_evidence(forces, rules)
            worst = max((max(v.values()) for v in ev.values()), default=0.0)
            threshold = (
                f"a tyre below {rules.tension_share_of_load:g} x its static load for >= "
                f"{rules.tension_min_s * 1000:.0f} ms in a run"
            )
            score = 1.0 if worst >= rules.tension_min_s else 0.0
            evidence = {"unloaded_s": ev, "threshold": threshold}
            c = Candidate(
                e.name, {}, recal.mean_nrmse(self.used), math.nan, score, status=EVIDENCE, reason=idf.reason,
                evidence=evidence, **common,
            )  # fmt: skip
            return c, None
        if idf.status != FITTED:
            return Candidate(e.name, {}, math.nan, math.nan, 0.0, status=idf.status, reason=idf.reason, **common), None
        Pe = Problem(self.case.model, [e], self.base_params, self.spectra, rules)
        try:
            f = fit_from_starts(Pe, _starts(e, recal.params, self.p0), recal.speeds, self.fit_runs)
            val = validate(Pe, f.params, dict(recal.speeds, **f.speeds), self.held) if self.held else f.nrmse
        except (EscooterError, ArithmeticError, ValueError):
            return None, None
        own = {q.name for q in e.params}
        c = Candidate(
            e.name,
            {k: v for k, v in f.params.items() if k in own},
            f.mean_nrmse(),
            rms_nrmse(val),
            1 - f.mean_nrmse() / self.ref.fit.mean_nrmse(),
            detail=val,
            delta_bic=delta_bic(f, self.ref.fit, self.n_eff, len(e.params)),
            **common,
        )
        return c, f

    def fitted(self) -> list[Candidate]:
        """Round 1's fitted candidates, best first."""
        return sorted([c for c in self.candidates if c.status == FITTED], key=lambda c: -c.score)

    def liftoff(self) -> Candidate | None:
        """The lift-off candidate, accepted on its evidence (a tyre that pulls), or None."""
        lift = next((c for c in self.candidates if c.status == EVIDENCE and c.score >= 1.0), None)
        if lift is not None:
            lift.accepted = True
        return lift

    # --- the rounds ---------------------------------------------------------------------------
    def has_residual(self) -> bool:
        return self.residual_left or self.low_residual

    def later_reference(self, now: Model) -> tuple[Model, Model]:
        # A further effect is fitted jointly with the accepted one, from its fit: the accepted model is the reference.
        return now, now

    def residual_at_floor(self, ref: Model) -> bool:
        return ref.fit.mean_nrmse() <= self.floor_level

    def fit_round(self, now: Model, ref: Model, round_no: int) -> tuple[list[Candidate], dict]:
        if round_no == 1:
            return self.fitted(), dict(self.fits)
        taken = {e.name for e in now.effects}
        out, joints = [], {}
        for c1 in self.fitted():
            if c1.effect in taken:
                continue
            e = BY_NAME[c1.effect]
            j = fit_on_top(now, e, self.fits, self._joint)
            if j is None:
                continue
            joints[e.name] = j
            out.append(self._joint_candidate(e, j, now, c1.prior_rank, round_no))
        return out, joints

    def choose(self, cands: list[Candidate], ref: Model, round_no: int, fits: dict) -> Candidate | None:
        if round_no == 1:
            top = cands[0] if cands else None
            return top if top is not None and self._single_accepted(top) else None
        # A further effect: the cheapest joint fit that passes on the residual beyond the noise.
        best = cheapest([fits[c.effect] for c in cands], ref, self._accept)
        return next((c for c in cands if best is not None and fits[c.effect] is best), None)

    def _single_accepted(self, top: Candidate) -> bool:
        """The acceptance rule for the best single candidate (docs/diagnosis.md, "Roads nobody measured")."""
        rules, ref_val = self.rules, self.ref.validation_nrmse
        val_limit = (1 - rules.low_residual_held_out_gain if self.low_residual else rules.validation_slack) * ref_val
        strong = top.score >= rules.accept_gain and top.validation_nrmse <= val_limit
        held_ev = (
            bool(self.held)
            and top.score >= 0.5 * rules.accept_gain
            and top.validation_nrmse <= (1 - rules.held_out_gain) * ref_val
        )
        return (strong or held_ev) and not top.delta_bic > 0

    def extend(self, now: Model, c: Candidate, fits: dict) -> Model:
        if c.round == 1:
            return Model(now.effects + [BY_NAME[c.effect]], fits[c.effect], c.validation_nrmse, c.detail)
        return fits[c.effect]

    def fit_pairs(
        self, ref: Model, singles: list[Candidate], fits: dict, round_no: int
    ) -> tuple[list[Candidate], Model | None]:
        """With no single effect accepted: the best pair of the best three singles that passes together (both
        members' candidates of the accepted pair, on top of each other)."""
        ones = {c.effect: Model([BY_NAME[c.effect]], fits[c.effect], c.validation_nrmse, c.detail) for c in singles}
        ranked = [BY_NAME[c.effect] for c in singles if c.score > 0][:3]
        pair = best_pair(ranked, ones, ref, self._joint, self._accept)
        if pair is None:
            return [], None
        rows = []
        for me, partner in (pair.effects, pair.effects[::-1]):
            prior_rank = next(c.prior_rank for c in singles if c.effect == me.name)
            rows.append(self._joint_candidate(me, pair, ones[partner.name], prior_rank, round_no, accepted=True))
        return rows, pair

    def search_outside(self, now: Model, ref: Model, round_no: int) -> tuple[list[Candidate], None]:
        return [], None

    def fit_nrmse(self, m: Model) -> float:
        return m.fit.mean_nrmse()

    def log_round(self, round_no: int, now: Model, top: Candidate | None) -> None:
        log.info(
            "round %d%s: best %s",
            round_no,
            f" on top of {', '.join(e.name for e in now.effects)}" if now.effects else "",
            f"{top.effect} (score {top.score:.2f}, held-out {top.validation_nrmse:.3f})" if top else "none",
        )

    # --- joint fits ---------------------------------------------------------------------------
    def _joint_candidate(
        self, me: Effect, joint: Model, against: Model, prior_rank: int, round_no: int, accepted: bool = False
    ) -> Candidate:
        """Effect ``me`` of a joint fit as a candidate on top of ``against``, scored on the residual beyond the
        noise."""
        return Candidate(
            me.name,
            {q.name: joint.fit.params[q.name] for q in me.params},
            joint.fit.mean_nrmse(),
            joint.validation_nrmse,
            noise_corrected_gain(joint.fit.mean_nrmse(), against.fit.mean_nrmse(), self.floor_fit),
            accepted=accepted,
            detail=joint.detail,
            delta_bic=delta_bic(joint.fit, against.fit, self.n_eff, len(me.params)),
            prior_rank=prior_rank,
            round=round_no,
            on_top_of=[e.name for e in against.effects],
            ref_fit_nrmse=against.fit.mean_nrmse(),
            ref_validation_nrmse=against.validation_nrmse,
        )

    def _joint(self, effects: list[Effect], starts: list[dict[str, float]], speeds: dict[str, float]) -> Model | None:
        return fit_joint(
            self.case.model,
            effects,
            self.base_params,
            self.spectra,
            self.rules,
            starts,
            dict(self.recal.speeds, **speeds),
            self.fit_runs,
            self.held,
        )

    def _accept(self, cand: Model, against: Model, k: int) -> bool:
        dbic = delta_bic(cand.fit, against.fit, self.n_eff, k)
        return passes(cand, against, self.floor_fit, self.floor_held, dbic, self.rules, bool(self.held))
