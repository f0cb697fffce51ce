"""The time-domain method of forward selection (:mod:`.selection`): runs on measured roads.

Candidates are fitted against the recorded time histories (baseline factors, time bases and the
effect's parameters free) and judged by the acceptance rule (docs/diagnosis.md section 5; every
threshold a field of :class:`~escooter_rs.diagnosis.rules.Rules`): only if the recalibrated
residual is above ``noise_ratio`` x the noise floor is anything accepted; then a candidate is
accepted when, fitted on the fit runs, it cuts their RMS NRMSE by at least ``accept_gain`` relative
to the reference refitted on the same runs, and it does not make the held-out run worse than
``validation_slack``; below the numerics level (:func:`~.numerics.numerics_level`: what numerics can
leave) it must instead cut the held-out run's NRMSE by ``low_residual_held_out_gain``, and a one-run case
accepts nothing.
``held_out_fit_gain`` suffices when the held-out run's NRMSE falls to ``held_out_val_ratio``.
Outside the library, the dictionary's terms (:mod:`.found`) compete under the tighter rule.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..errors import EscooterError
from .case import Case, Run
from .effects import BY_NAME, LIBRARY, Effect, build_with
from .found import Term, runout_start, screen
from .found import terms as found_terms
from .locate import locate
from .nrmse import rms, rms_nrmse
from .numerics import numerics_level
from .params import Param
from .recalibrate import FitResult, evaluate
from .refit import Hopeless, delta_bic, fit_candidate, fitted_param_count
from .result import Candidate
from .rules import Rules
from .selection import SelectedModel

log = logging.getLogger(__name__)

Model = SelectedModel[FitResult]


def excess_nrmse(nrmse: dict[str, dict[str, float]], floor: dict[str, dict[str, float]], runs: list[Run]) -> float:
    """RMS over runs and channels of the residual beyond the noise, sqrt(max(0, NRMSE^2 - floor^2))."""
    vals = [max(0.0, v * v - floor[r.id].get(c, 0.0) ** 2) for r in runs for c, v in nrmse.get(r.id, {}).items()]
    return float(np.sqrt(np.mean(vals))) if vals else 0.0


def channel_excess(
    nrmse: dict[str, dict[str, float]],
    noise: dict[str, dict[str, float]],
    numerics: dict[str, dict[str, float]],
    runs: list[Run],
) -> dict[str, float]:
    """Per channel, the RMS over runs of the residual beyond both measured floors, sqrt(max(0, NRMSE^2 - noise^2 -
    numerics^2))."""
    acc: dict[str, list[float]] = {}
    for r in runs:
        for c, v in nrmse.get(r.id, {}).items():
            acc.setdefault(c, []).append(
                max(0.0, v * v - noise[r.id].get(c, 0.0) ** 2 - numerics.get(r.id, {}).get(c, 0.0) ** 2)
            )
    return {c: float(np.sqrt(np.mean(v))) for c, v in acc.items()}


def _channel_well_above(
    nrmse: dict[str, dict[str, float]],
    noise: dict[str, dict[str, float]],
    numerics: dict[str, dict[str, float]],
    runs: list[Run],
    rules: Rules,
) -> bool:
    """Whether one channel's residual beyond both measured floors is well above them: over ``rules.noise_ratio`` x their
    combined level sqrt(noise^2 + numerics^2) (RMS over runs) and over ``rules.explain_min_excess`` (the case-level
    rules, per channel)."""
    excess = channel_excess(nrmse, noise, numerics, runs)
    for c, e in excess.items():
        level = float(
            np.sqrt(
                np.mean(
                    [
                        noise[r.id].get(c, 0.0) ** 2 + numerics.get(r.id, {}).get(c, 0.0) ** 2
                        for r in runs
                        if c in nrmse.get(r.id, {})
                    ]
                )
            )
        )
        if e > max(rules.explain_min_excess, rules.noise_ratio * level):
            return True
    return False


def accepts(c: Candidate, now: Model, rules: Rules, held: bool, low_residual: bool) -> bool:
    """The acceptance rule (module docstring) of candidate ``c`` against the accepted model ``now``.

    On top of an accepted effect (``now.effects``) the held-out run must also improve by
    ``low_residual_held_out_gain``: a further effect has to generalise, not only trim what the first left.
    """
    tighter = low_residual or bool(now.effects)
    val_now = now.validation_nrmse
    val_limit = (1 - rules.low_residual_held_out_gain) * val_now if tighter else rules.validation_slack * val_now
    # Accepted on the fit runs' gain (held-out not worse), or on a smaller gain when the unseen run
    # improves strongly: evidence from a run the fit never saw weighs more (hand-arm springs of
    # 4 kN/m cut the held-out NRMSE by 40 % while numerics cap the fit runs' gain near 27 %).
    strong = c.score >= rules.accept_gain and c.validation_nrmse <= val_limit
    held_out_evidence = (
        held and c.score >= rules.held_out_fit_gain and c.validation_nrmse <= rules.held_out_val_ratio * val_now
    )
    return (strong or held_out_evidence) and not c.delta_bic > 0


class Residual(NamedTuple):
    """Where a reference model's residual lives: its located regions (``locate.locate``) and the channel biases
    they were read with. The library effects' signature scores read them; the dictionary's screens read the
    reference fit's own simulations instead (``found.screen``)."""

    regions: list[dict]
    bias: dict[str, float]


@dataclass
class TimeDomainMethod:
    """Forward selection's :class:`~.selection.Method` on the recorded time histories of measured roads."""

    case: Case
    fit_runs: list[Run]
    held: list[Run]
    base_params: list[Param]
    recal: FitResult
    floor: dict[str, dict[str, float]]
    numerics: dict[str, dict[str, float]]
    residual_left: bool
    """The recalibrated residual is above both floors."""
    low_residual: bool
    """It is below them but worth trying on held-out evidence."""
    rules: Rules
    term_pool: dict[str, Term] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.max_effects = self.rules.max_effects
        self.fit_ids = [r.id for r in self.fit_runs]
        self.term_pool = {t.name: t for t in found_terms(self.case)}

    # --- the rounds ---------------------------------------------------------------------------
    def has_residual(self) -> bool:
        return self.residual_left or self.low_residual

    def later_reference(self, now: Model) -> tuple[Model, Model]:
        """A later round's accepted model, fitted on until converged, and the reference its candidates are scored
        against."""
        # A later round starts from the accepted model fitted on until it has converged (the
        # recalibration's budget): otherwise a candidate's gain includes the further convergence of
        # the accepted effect's own fit (on ex02 a hand-arm element at its lower bounds "cut" 47 % on
        # top of a 2-DOF rider whose fit had stopped short), and a round is spent on what the first
        # effect, converged, already explains ...
        budget = (self.rules.refine_fixed_nfev, self.rules.refine_joint_nfev)
        f, val, detail = self._fit(now.effects, now.fit.params, now.fit.align, n_prior=len(now.effects), budget=budget)
        if f.cost < now.fit.cost:
            now = Model(now.effects, f, val, detail)
        # ... and, as in the first round, the reference the candidates are scored against is that model
        # refitted from the same start with the same budget as each of them (on ex02 a hardening law at
        # h = 0, i.e. nothing, still "cut" 35 % on top of the converged 2-DOF rider by fitting on).
        f, val, detail = self._fit(now.effects, now.fit.params, now.fit.align, n_prior=len(now.effects))
        regions = locate(self.fit_runs, f.align, f.bias, f.sims, self.case.model.wheelbase_m, top=10_000)
        return now, Model(now.effects, f, val, detail, Residual(regions, f.bias))

    def residual_at_floor(self, ref: Model) -> bool:
        # What the accepted model leaves, less the noise, is at the level numerics leave: a further
        # effect fitted into it (e.g. a hardening law on top of a right lift-off, in 2 of 3 lift-off
        # cases of the first suite run) is no discovery. (Per channel and noise-corrected: ex05's
        # frame_flex leaves 0.20 on the fit runs, under 3 x its noise floor of 0.071 but with
        # channels whose noise floor is 0.02: most of what is left is not noise.)
        return excess_nrmse(ref.fit.nrmse, self.floor, self.fit_runs) <= numerics_level(self.numerics, self.rules)

    def choose(self, cands: list[Candidate], ref: Model, round_no: int, fits: dict) -> Candidate | None:
        """The round's best candidate if the rule accepts it (round 1 below the floors: on held-out evidence)."""
        top = cands[0] if cands else None
        if top is not None and accepts(top, ref, self.rules, bool(self.held), self.low_residual and round_no == 1):
            return top
        return None

    def accepted_terms(self, model: Model, cands: list[Candidate]) -> list[tuple[Term, Candidate]]:
        """The dictionary's terms in the selected ``model``, each with its accepted candidate (FORMAT.md's
        ``found``): read off the model itself, since selection may have explored more than one branch."""
        out = []
        for e in model.effects:
            if e.name in self.term_pool:
                c = next(c for c in reversed(cands) if c.accepted and c.effect == e.name)
                out.append((self.term_pool[e.name], c))
        return out

    def _effect_of(self, name: str) -> Effect:
        """The library effect or the dictionary term's effect of that name."""
        return BY_NAME[name] if name in BY_NAME else self.term_pool[name].effect

    def extend(self, now: Model, c: Candidate, fits: dict) -> Model:
        f, detail = fits[c.effect]
        effect = self._effect_of(c.effect)
        return Model(now.effects + [effect], f, c.validation_nrmse, detail)

    def fit_nrmse(self, m: Model) -> float:
        return m.fit.mean_nrmse()

    def log_round(self, round_no: int, now: Model, top: Candidate | None) -> None:
        log.info(
            "round %d%s: best %s",
            round_no,
            f" on top of {', '.join(e.name for e in now.effects)}" if now.effects else "",
            f"{top.effect} (fit runs {top.ref_fit_nrmse:.3f} -> {top.fit_nrmse:.3f}, held-out "
            f"{top.ref_validation_nrmse:.3f} -> {top.validation_nrmse:.3f})"
            if top
            else "none",
        )

    # --- fitting -----------------------------------------------------------------------------
    def _fit(self, effects: list[Effect], start: dict[str, float], align, **kw):
        return fit_candidate(
            self.case, self.fit_runs, self.held, effects, self.base_params, start, align, self.rules, **kw
        )

    def _pool(self, now: Model, ref: Model, terms: list[tuple[Effect, dict[str, float]]] | None):
        """The round's effects, in signature order, with their data-driven starts: (pool, extra starts)."""
        taken = {e.name for e in now.effects}
        if terms is not None:
            return [e for e, _ in terms if e.name not in taken], {e.name: [st] for e, st in terms if st}
        model_now = build_with(self.case.model, now.effects)(now.fit.params).model
        pool = [e for e in LIBRARY if e.name not in taken and e.applies(model_now)]
        where = ref.residual
        sig = {e.name: e.signature_score(where.regions, self.case, where.bias, self.rules) for e in pool}
        pool.sort(key=lambda e: -sig[e.name])
        # Data-driven starts (e.g. a mode's frequency from the residual spectrum), read off the accepted
        # model's fit on the fit runs only (the held-out run stays unseen by the candidate).
        extra = {
            e.name: e.data_starts(list(self.fit_runs), now.fit.sims, now.fit.bias)
            for e in pool
            if e.data_starts is not None
        }
        return pool, extra

    def fit_round(
        self, now: Model, ref: Model, round_no: int, terms: list[tuple[Effect, dict[str, float]]] | None = None
    ) -> tuple[list[Candidate], dict[str, tuple[FitResult, dict]]]:
        """Fit every remaining applicable effect on top of the accepted model ``now`` (from its parameters);
        score them against ``ref``, the accepted model refitted from the same start with the same budget;
        candidates best first.

        ``terms``: instead of the library, these terms of the dictionary (screened, in their screen's
        order), each with the start its screen read off the residual (``found.screen``).
        """
        build_now = build_with(self.case.model, now.effects)
        pool, extra = self._pool(now, ref, terms)
        prior = {e.name: i + 1 for i, e in enumerate(pool)}
        ref_rms = ref.fit.mean_nrmse()
        n_channels = max(1, sum(len(r.channels) for r in self.fit_runs))
        common = dict(
            round=round_no,
            on_top_of=[e.name for e in now.effects],
            ref_fit_nrmse=ref_rms,
            ref_validation_nrmse=ref.validation_nrmse,
        )
        out: list[Candidate] = []
        fits: dict[str, tuple[FitResult, dict]] = {}
        for e in pool:
            own = {q.name for q in e.params}
            try:
                f, val, detail = self._fit(
                    now.effects + [e],
                    now.fit.params,
                    now.fit.align,
                    hopeless=self.rules.hopeless_cost_ratio * 2 * ref.fit.cost,
                    extra_starts=extra,
                    n_prior=len(now.effects),
                )
            except Hopeless as h:
                rms = float(np.sqrt(float(h.args[0]) / n_channels))
                out.append(Candidate(e.name, {}, rms, float("nan"), -1.0, prior_rank=prior[e.name], **common))
                continue
            except (EscooterError, ArithmeticError):
                # A parameter combination the core refuses (e.g. an RK4 step limit): the candidate drops out.
                continue
            # The effect's own part of the gain: the candidate's fit with the effect taken out (its factors
            # and time bases kept). A candidate is fitted from more starts than the reference and can land
            # in a better optimum of the factors alone; that gain is not the effect's (on a parameter-only
            # case a hardening law fitted to h = 0.007, i.e. nothing, "cut" 45 % that way). Scored, and
            # its information criterion taken, against the better of the two.
            try:
                _, nr_without, _, res_without = evaluate(self.case, self.fit_runs, build_now(f.params), f.align)
                without_rms, without_cost = rms_nrmse(nr_without, self.fit_ids), float(0.5 * np.sum(res_without**2))
            except (EscooterError, ArithmeticError):
                # The factors alone refused by the core (e.g. an RK4 step limit without the effect): no comparison.
                without_rms = without_cost = float("inf")
            ref_cost = min(ref.fit.cost, without_cost)
            n_fitted = fitted_param_count(e, self.fit_runs)
            out.append(
                Candidate(
                    e.name,
                    {k: v for k, v in f.params.items() if k in own},
                    f.mean_nrmse(),
                    val,
                    1 - f.mean_nrmse() / min(ref_rms, without_rms),
                    detail=detail,
                    delta_bic=delta_bic(f.cost, ref_cost, self.fit_runs, n_fitted, self.rules),
                    prior_rank=prior[e.name],
                    without_effect_fit_nrmse=without_rms,
                    **common,
                )
            )
            fits[e.name] = (f, detail)
        out.sort(key=lambda c: -c.score)
        return out, fits

    # --- pairs -------------------------------------------------------------------------------
    def fit_pairs(
        self, ref: Model, singles: list[Candidate], fits: dict[str, tuple[FitResult, dict]], round_no: int
    ) -> tuple[list[Candidate], Model | None]:
        """Two effects fitted at once, for when no single candidate is accepted on its own.

        Where two effects shape the same channels (a stem mode damped by the hands, a patch and a sensor
        both rounding the impacts), each fitted alone explains only part of the residual while its
        parameters bend to mimic the other's (the stem's damping at its bound): no single one passes the
        rule although the two together explain the residual, and forward selection never gets to a second
        round. So the best ``rules.pair_members`` single candidates are fitted in pairs, jointly with the
        baseline factors, from both singles' fitted parameters. A pair is accepted when, as a whole, it
        passes the rule against ``ref`` (its information criterion counting both effects' parameters)
        and each member passes the rule for a further effect on top of its partner's own single fit: each
        must earn its place, so a real effect cannot carry a passenger. Returns one candidate per member
        of each pair fitted (``on_top_of`` the partner, scored against the partner's single fit) and the
        best accepted pair's model, or None.
        """
        members = [c for c in singles if c.effect in fits and c.score > 0][: self.rules.pair_members]
        pairs = [(a, b) for i, a in enumerate(members) for b in members[i + 1 :]]
        if members:
            # The best single is also paired with every other effect fitted alone, whatever its own score:
            # where one missing effect dominates the fit runs (a lift-off the baseline's contact cannot
            # follow), the other (the rider's modes) gains nothing alone, so its score alone says nothing.
            named = {m.effect for m in members}
            pairs += [(members[0], c) for c in singles if c.effect in fits and c.effect not in named]
        out: list[Candidate] = []
        best: Model | None = None
        for a, b in pairs:
            tried = self._pair(ref, a, b, singles, fits, round_no)
            if tried is None:
                continue
            rows, model, ok = tried
            out += rows
            if ok and (best is None or model.fit.cost < best.fit.cost):
                for c in out:
                    c.accepted = False
                for c in rows:
                    c.accepted = True
                best = model
        return out, best

    def _pair(
        self, ref: Model, a: Candidate, b: Candidate, singles: list[Candidate], fits: dict, round_no: int
    ) -> tuple[list[Candidate], Model, bool] | None:
        """One pair fitted jointly: (its members' candidates, its model, whether it passes), None if the core refuses
        it."""
        fa, fb = fits[a.effect][0], fits[b.effect][0]
        pair = [BY_NAME[a.effect], BY_NAME[b.effect]]
        start = dict(fa.params, **{q.name: fb.params[q.name] for q in pair[1].params})
        try:
            f, val, detail = self._fit(pair, start, fa.align, n_prior=2)
            _, nr0, _, res0 = evaluate(self.case, self.fit_runs, build_with(self.case.model, [])(f.params), f.align)
            without_rms, without_cost = rms_nrmse(nr0, self.fit_ids), float(0.5 * np.sum(res0**2))
        except (EscooterError, ArithmeticError):
            return None
        rules, held, ref_rms = self.rules, bool(self.held), ref.fit.mean_nrmse()
        k_pair = len(pair[0].params) + len(pair[1].params)
        whole = Candidate(
            "+".join(e.name for e in pair),
            {},
            f.mean_nrmse(),
            val,
            1 - f.mean_nrmse() / min(ref_rms, without_rms),
            delta_bic=delta_bic(f.cost, min(ref.fit.cost, without_cost), self.fit_runs, k_pair, rules),
        )
        ok = accepts(whole, ref, rules, held, self.low_residual)
        rows = []
        for me, partner, single in ((pair[1], pair[0], a), (pair[0], pair[1], b)):
            fp = fits[partner.name][0]
            c = Candidate(
                me.name,
                {q.name: f.params[q.name] for q in me.params},
                f.mean_nrmse(),
                val,
                1 - f.mean_nrmse() / fp.mean_nrmse(),
                detail=detail,
                delta_bic=delta_bic(f.cost, fp.cost, self.fit_runs, len(me.params), rules),
                prior_rank=next((s.prior_rank for s in singles if s.effect == me.name), 0),
                round=round_no,
                on_top_of=[partner.name],
                ref_fit_nrmse=fp.mean_nrmse(),
                ref_validation_nrmse=single.validation_nrmse,
                without_effect_fit_nrmse=without_rms,
            )
            ok = ok and accepts(c, Model([partner], fp, single.validation_nrmse, {}), rules, held, False)
            rows.append(c)
        log.info(
            "joint pair %s: fit runs %.3f -> %.3f, held-out %.3f -> %.3f; members' scores on top of each other %.2f, "
            "%.2f; %s",
            whole.effect,
            ref_rms,
            f.mean_nrmse(),
            ref.validation_nrmse,
            val,
            rows[0].score,
            rows[1].score,
            "passes" if ok else "refused",
        )
        return rows, Model(pair, f, val, detail), ok

    # --- outside the library -------------------------------------------------------------------
    def search_outside(
        self, now: Model, ref: Model, round_no: int
    ) -> tuple[list[Candidate], tuple[Candidate, dict[str, tuple[FitResult, dict]]] | None]:
        """The dictionary's terms as a round's candidates, when no library effect was accepted: (their candidates,
        the best accepted one with the round's fits, or None). Needs a held-out run."""
        if not self.held:
            return [], None
        # No library effect is accepted, yet the residual is above the floors, over the case or in one
        # channel (a sensor's own error lives in one channel; averaged over all it can sit under the
        # case's floors): the dictionary's terms, screened by where the residual lives, compete under
        # the same rule (tighter: held-out evidence).
        excess = max(
            excess_nrmse(ref.fit.nrmse, self.floor, self.fit_runs),
            max(channel_excess(ref.fit.nrmse, self.floor, self.numerics, self.fit_runs).values(), default=0.0),
        )
        well_above = _channel_well_above(ref.fit.nrmse, self.floor, self.numerics, self.fit_runs, self.rules)
        if not (excess > self.rules.found_entry_excess_nrmse or well_above):
            return [], None
        screened = self._screened_terms(ref, now)
        log.info(
            "round %d: no library effect accepted, residual beyond the noise %.3f; trying %s",
            round_no,
            excess,
            [t.name for t, _, _ in screened] or "no term",
        )
        tf, tfits = self.fit_round(now, ref, round_no, terms=[(t.effect, st) for t, _, st in screened])
        by_name = {t.name: (t, sc) for t, sc, _ in screened}
        for c in tf:
            t, c.screen = by_name[c.effect]
            if t.channel and c.effect in tfits:
                self._score_on_channel(c, t.channel, tfits[c.effect][0], now, ref)
        tf.sort(key=lambda c: -c.score)
        accepted = [c for c in tf if accepts(c, ref, self.rules, True, True)]
        return tf, ((accepted[0], tfits) if accepted else None)

    def _score_on_channel(self, c: Candidate, channel: str, f: FitResult, now: Model, ref: Model) -> None:
        """Score a measurement term on the one channel it reads: the fall of that channel's RMS NRMSE over the fit
        runs against the reference's, or the candidate's own fit with the term taken out where that is lower.

        Over every channel the gain of a term that changes one is bounded by that channel's share of the
        residual: a deck sensor 8 cm off its point cut the case's fit runs by 31 %, under the 35 % rule, while its
        own channel fell by 55 %. The held-out run and the
        information criterion stay judged on every channel."""
        try:
            _, nr_without, _, _ = evaluate(
                self.case, self.fit_runs, build_with(self.case.model, now.effects)(f.params), f.align
            )
        except (EscooterError, ArithmeticError):
            nr_without = {}

        def on_channel(nr: dict[str, dict[str, float]]) -> float:
            return rms(ch[channel] for rid, ch in nr.items() if rid in self.fit_ids and channel in ch)

        before = min(on_channel(ref.fit.nrmse), on_channel(nr_without) if nr_without else float("inf"))
        after = on_channel(f.nrmse)
        if np.isfinite(before) and before > 0 and np.isfinite(after):
            c.score, c.scored_on = 1 - after / before, channel

    def _screened_terms(self, ref: Model, now: Model) -> list[tuple[Term, float, dict[str, float]]]:
        """The dictionary's terms worth fitting: (term, screen score, start), best first, at most
        ``rules.found_max_candidates``.

        Screened on the reference's residual on the fit runs (the held-out run stays unseen): a term
        whose screen explains under ``rules.found_min_screen`` of the residual energy is not fitted.
        """
        taken = {e.name for e in now.effects}
        f = ref.fit
        out = []
        for t in self.term_pool.values():
            if t.name in taken:
                continue
            sc, st = screen(t, self.case, self.fit_runs, f.sims, f.bias, f.align, (ref.effects, f.params))
            if sc >= self.rules.found_min_screen:
                if t.family.depends_on == "wheel_rotation":
                    st = runout_start(t, self.case, self.fit_runs, f.sims, f.bias, f.align, (ref.effects, f.params))
                out.append((t, sc, st))
        out.sort(key=lambda x: -x[1])
        return out[: self.rules.found_max_candidates]
