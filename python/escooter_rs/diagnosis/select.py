"""The time-domain diagnosis on measured roads: recalibrate, locate, select, refit, explain.

Forward selection is :func:`.selection.forward_selection` over :class:`.time_method.TimeDomainMethod`
(its acceptance rule is described there and in docs/diagnosis.md section 5). With no accepted
effect, a residual above both floors is ``unexplained``; otherwise the answer is ``[]``.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

from .._blas import single_threaded_blas
from .align import Variant, simulate_many
from .case import Case, Run
from .effects import BY_NAME, Effect, build_with
from .explain import explain
from .found import Term, found_entries
from .locate import explained, locate
from .nrmse import rms_nrmse
from .numerics import numerics_floor, numerics_level
from .params import Param, baseline_params
from .recalibrate import FitResult
from .refit import fit_candidate, noise_floor, recalibrate, refine
from .result import Candidate, MeasuredRoadDiagnosis, round_nrmse
from .rules import DEFAULT_RULES, Rules
from .selection import SelectedModel, forward_selection
from .time_method import Residual, TimeDomainMethod, excess_nrmse
from .timelocal import time_local_test

log = logging.getLogger(__name__)


def run_diagnosis(case: Case, rules: Rules = DEFAULT_RULES) -> MeasuredRoadDiagnosis:
    """The whole pipeline on a loaded case: recalibrate, locate, fit the candidates, select, refit, explain."""
    if not isinstance(rules, Rules):
        raise TypeError(f"run_diagnosis: rules must be a diagnosis.Rules, got {type(rules).__name__}")
    # The simulations run on the core's threads; a threaded BLAS between them only competes for the cores.
    with single_threaded_blas():
        return _run_diagnosis(case, rules)


def _run_diagnosis(case: Case, rules: Rules) -> MeasuredRoadDiagnosis:
    t0 = time.perf_counter()
    base_params = baseline_params(case.model)
    build0 = build_with(case.model, [])
    log.info("%s: %d runs, %d channels; recalibrating the baseline", case.name, len(case.runs), len(case.channels))
    baseline, recal = recalibrate(case, build0, base_params, rules)
    t1 = time.perf_counter()
    log.info("recalibrated: RMS NRMSE %.3f -> %.3f (%.1f s)", baseline.mean_nrmse(), recal.mean_nrmse(), t1 - t0)
    runs = case.runs
    # Hold out the last run (the fit runs must keep at least one run).
    held = runs[-1:] if len(runs) > 1 else []
    fit_runs = runs[:-1] if len(runs) > 1 else runs
    align = recal.align
    # The reference is refitted exactly as every candidate is (time bases re-estimated, then the
    # factors): a candidate's score must measure its physics, not a realignment the reference lacked.
    ref_fit, ref_val, ref_detail = fit_candidate(case, fit_runs, held, [], base_params, recal.params, align, rules)
    regions = locate(runs, recal.align, recal.bias, recal.sims, case.model.wheelbase_m, top=10_000)
    floor, floor_rms, numerics, residual_left, low_residual = _floors(case, held, build0, recal, rules)
    # Forward selection: each round refits every remaining candidate on top of the accepted model
    # (the first round on top of the refitted reference) and accepts the best by the same rule.
    method = TimeDomainMethod(
        case, fit_runs, held, base_params, recal, floor, numerics, residual_left, low_residual, rules
    )
    start = SelectedModel([], ref_fit, ref_val, ref_detail, Residual(regions, recal.bias))
    selection = forward_selection(method, start)
    now, cands = selection.model, selection.candidates
    accepted_terms = method.accepted_terms(now, cands)
    chosen = now.effects
    t2 = time.perf_counter()
    n_rounds = len({c.round for c in cands})
    log.info(
        "candidates: %d fitted in %d round%s, accepted %s (%.1f s)",
        len(cands),
        n_rounds,
        "" if n_rounds == 1 else "s",
        [e.name for e in chosen] or "none",
        t2 - t1,
    )
    build, final, effects = _final_refit(case, chosen, now, base_params, build0, recal, residual_left, rules, t2)
    found: list[dict] = []
    found_without: dict[str, dict] = {}
    if accepted_terms:
        # Physics outside the library was found: the answer is unexplained (FORMAT.md), with the terms.
        effects = ["unexplained"]
        found, found_without = _found(case, chosen, accepted_terms, final)
    t3 = time.perf_counter()
    # A change during a run: no time-invariant effect (nor a recalibration of the whole run) explains it.
    tl = time_local_test(case, build, base_params, final, floor, rules)
    t4 = time.perf_counter()
    if tl.tested_runs:
        log.info(
            "time-local test: %s tested, %s (%.1f s)",
            ", ".join(tl.tested_runs),
            "residual local in time in " + ", ".join(tl.changed) if tl.changed else "no change within a run",
            t4 - t3,
        )
    if tl.changed:
        effects = ["unexplained"]
    if chosen:
        # The floor the answer is judged against, read again against the final model: a physics the
        # recalibrated model lacked everywhere (a runout's vibration) raised the quietest residual the
        # floor was read from, and would hide what is left.
        again = noise_floor(runs, rules, final.sims, final.bias)
        floor = {r: {c: min(v, again[r][c]) for c, v in ch.items()} for r, ch in floor.items()}
        floor_rms = rms_nrmse(floor, [r.id for r in runs])
    located_recal = regions[: rules.located_top]
    if chosen and (effects != ["unexplained"] or found):
        located = _located_by_effects(case, build0, final, rules)
    else:
        located = located_recal
    d = MeasuredRoadDiagnosis(
        case=case,
        effects=effects,
        located=located,
        baseline=baseline,
        recalibrated=recal,
        final=final,
        validation=_validation(held, ref_val, ref_detail, now, floor_rms, numerics_level(numerics, rules), rules),
        candidates=cands,
        noise_floor=round_nrmse(floor),
        timings_s={
            "recalibrate": t1 - t0,
            "candidates": t2 - t1,
            "final": t3 - t2,
            "time_local": t4 - t3,
            "total": time.perf_counter() - t0,
        },
        rules=rules,
        time_local=tl,
        located_recalibrated=located_recal,
        found=found,
        found_without=found_without,
        numerics_floor=numerics,
        library_in_model=[e.name for e in chosen if e.name in BY_NAME],
        selection=selection.to_json(),
    )
    d.explanation = explain(d, BY_NAME)
    log.info(
        "%s: effects %s; RMS NRMSE %.3f -> %.3f -> %.3f (baseline, recalibrated, final); %.1f s in all",
        case.name,
        effects or "[] (recalibration only)",
        baseline.mean_nrmse(),
        recal.mean_nrmse(),
        final.mean_nrmse(),
        d.timings_s["total"],
    )
    return d


def _floors(
    case: Case, held: list[Run], build0, recal: FitResult, rules: Rules
) -> tuple[dict[str, dict[str, float]], float, dict[str, dict[str, float]], bool, bool]:
    """The noise and numerics floors at the recalibrated model, and whether there is a residual to explain.

    Returns (noise floor, its RMS over runs and channels, numerics floor, residual above both floors,
    residual below them but still worth trying on held-out evidence).
    """
    runs = case.runs
    floor = noise_floor(runs, rules, recal.sims, recal.bias)
    # The simulator's own convergence at the recalibrated model: reported per run and channel.
    numerics = numerics_floor(runs, build0(recal.params), recal.align)
    floor_rms = rms_nrmse(floor, [r.id for r in runs])
    # Two floors. Below noise_ratio x the noise floor there is nothing to explain. Below the numerics
    # level (numerics_floor_ratio x the measured numerics floor, never under numerics_level_min_nrmse, which
    # stands for what a lift-off's kinks and the recordings' own simulation leave and halving the
    # step does not see) the residual is what the simulation can leave. There a candidate may still be
    # accepted, since weak hand-arm and sensor effects live there, but only with a held-out run that it
    # improves by low_residual_held_out_gain (an effect generalises; a fit of numerics does not), and a
    # residual left there is never called unexplained. A one-run case has no held-out run: nothing is
    # accepted below the absolute floor.
    noise_level = rules.noise_ratio * floor_rms
    floor_level = max(noise_level, numerics_level(numerics, rules))
    residual_left = recal.mean_nrmse() > floor_level
    # Below both floors candidates are still tried when the residual beyond the noise exceeds
    # rules.explain_min_excess (noise-corrected per channel: at 200 Hz a 54 Hz sensor low-pass leaves
    # 0.065 against a noise floor of 0.030, under 3 x it but twice the noise), and accepted only on
    # held-out evidence (low_residual_held_out_gain).
    low_residual = (
        not residual_left
        and bool(held)
        and (recal.mean_nrmse() > noise_level or excess_nrmse(recal.nrmse, floor, runs) > rules.explain_min_excess)
    )
    return floor, floor_rms, numerics, residual_left, low_residual


def _final_refit(
    case: Case,
    chosen: list[Effect],
    now: SelectedModel[FitResult],
    base_params: list[Param],
    build0,
    recal: FitResult,
    residual_left: bool,
    rules: Rules,
    t2: float,
) -> tuple[Callable[[dict[str, float]], Variant], FitResult, list[str]]:
    """The chosen model refitted on all runs (the recalibrated baseline when nothing was chosen):
    (its builder, its fit, the effects' names or the answer without them)."""
    if chosen:
        build = build_with(case.model, chosen)
        params = list(base_params) + [q for e in chosen for q in e.params]
        final = refine(
            case, build, params, dict(now.fit.params), now.fit.align, rules, rounds=rules.final_refine_rounds
        )
        effects = [e.name for e in chosen]
        log.info("final refit on all runs: RMS NRMSE %.3f (%.1f s)", final.mean_nrmse(), time.perf_counter() - t2)
        return build, final, effects
    return build0, recal, ["unexplained"] if residual_left else []


def _found(
    case: Case, chosen: list[Effect], accepted_terms: list[tuple[Term, Candidate]], final: FitResult
) -> tuple[list[dict], dict[str, dict]]:
    """FORMAT.md's ``found`` entries of the accepted dictionary terms, and the final model's simulations
    without them (factors and time bases kept): the report's "without"."""
    found: list[dict] = []
    for t, c in accepted_terms:
        fit_numbers = {
            "fit_nrmse": [round(c.ref_fit_nrmse, 4), round(c.fit_nrmse, 4)],
            "held_out_nrmse": [round(c.ref_validation_nrmse, 4), round(c.validation_nrmse, 4)],
        }
        own = {q.name for q in t.effect.params}
        found += found_entries(
            t,
            {k: v for k, v in final.params.items() if k in own},
            {k: v for k, v in final.sigma.items() if k in own},
            fit_numbers,
            case,
        )
    # The final model without its found terms (factors and time bases kept): the report's "without".
    runs = case.runs
    build_lib = build_with(case.model, [e for e in chosen if e.name in BY_NAME])
    found_without = dict(
        zip([r.id for r in runs], simulate_many([(build_lib(final.params), r, final.align[r.id]) for r in runs]))
    )
    return found, found_without


def _located_by_effects(case: Case, build0, final: FitResult, rules: Rules) -> list[dict]:
    """The windows where the accepted physics acts, largest explained share first."""
    # "Where" consistent with "why": the windows where the accepted physics acts, i.e. where the
    # final model without it (its factors kept) is furthest from the final model's fit. Not the
    # recalibrated residual's largest share: on ex01 that is the run without lift-off, off only
    # because the recalibration bent the factors to mimic the other runs' lift-off.
    runs = case.runs
    without = dict(
        zip([r.id for r in runs], simulate_many([(build0(final.params), r, final.align[r.id]) for r in runs]))
    )
    before = locate(runs, final.align, final.bias, without, case.model.wheelbase_m, top=10_000)
    after = locate(runs, final.align, final.bias, final.sims, case.model.wheelbase_m, top=10_000)
    return sorted(explained(before, after), key=lambda g: -g["explained_share"])[: rules.located_top]


def _validation(
    held: list[Run],
    ref_val: float,
    ref_detail: dict,
    now: SelectedModel[FitResult],
    floor_rms: float,
    level: float,
    rules: Rules,
) -> dict:
    """The diagnosis' ``validation`` block: the held-out run's NRMSE before and after, and the rule (``level``:
    the case's numerics level)."""
    return {
        "held_out_runs": [r.id for r in held],
        "nrmse": {"recalibrated": round_nrmse(ref_detail), "final": round_nrmse(now.detail)},
        "recalibrated_nrmse": round(ref_val, 4),
        "final_nrmse": round(now.validation_nrmse, 4),
        "rule": (
            f"accept if delta BIC <= 0 and either fit-run RMS NRMSE falls >= {rules.accept_gain:.0%} with "
            f"held-out NRMSE <= {rules.validation_slack} x recalibrated (<= {1 - rules.low_residual_held_out_gain:g} "
            f"x when the recalibrated RMS NRMSE is below the numerics level {level:.3g}), or fit-run RMS NRMSE "
            f"falls >= "
            f"{rules.held_out_fit_gain:.1%} with held-out NRMSE <= {rules.held_out_val_ratio:g} x recalibrated; "
            "further effects the same way against the accepted model"
        ),
        "noise_floor_rms_nrmse": round(floor_rms, 4),
    }
