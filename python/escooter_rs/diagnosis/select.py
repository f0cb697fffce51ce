"""Recalibrate, hypothesise, select: the diagnosis pipeline.

Selection rule (see docs/diagnosis.md section 5; every threshold is a field of
:class:`~escooter_rs.diagnosis.rules.Rules`): only if the recalibrated residual is above
``noise_ratio`` x the noise floor is anything accepted; then a candidate is accepted when,
fitted on the fit runs, it cuts their RMS NRMSE by at least ``accept_gain`` relative to the
recalibrated baseline refitted on the same runs, and it does not make the held-out run worse than
``validation_slack``; below ``numerics_floor_nrmse`` (what numerics can leave) it must instead cut
the held-out run's NRMSE by ``low_residual_held_out_gain``, and a one-run case accepts nothing.
``held_out_fit_gain`` suffices when the held-out run's NRMSE falls to ``held_out_val_ratio``.
Forward selection: while the accepted model still leaves residual above both floors, every
remaining candidate is refitted on top of it and the best is accepted by the same rule against
it (up to ``max_effects``). With no accepted effect, a residual above both floors is
``unexplained``; otherwise the answer is ``[]``.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._blas import single_threaded_blas
from ..errors import EscooterError
from .align import Alignment, Variant, coarse_align_many, rest_bias, simulate_many
from .case import Case, Run
from .effects import BY_NAME, LIBRARY, Effect, build_with
from .explain import explain
from .found import Term, found_entries, runout_start, screen
from .found import terms as found_terms
from .locate import explained, locate
from .numerics import numerics_floor
from .params import Param, baseline_params
from .recalibrate import FitResult, evaluate, evaluate_many, fit, residuals
from .result import Candidate, Diagnosis
from .rules import DEFAULT_RULES, Rules
from .timelocal import time_local_test

log = logging.getLogger(__name__)


def delta_bic(cost: float, ref_cost: float, runs: list[Run], extra_params: int, rules: Rules = DEFAULT_RULES) -> float:
    """Schwarz criterion of a candidate minus the reference's, on the fit runs (negative = candidate preferred).

    Gaussian residuals with one variance: n_eff ln(RSS_c / RSS_ref) + k ln(n_eff), RSS (``cost``) the
    fit's sum of squared weighted residuals and n_eff the samples over ``rules.bic_samples_per_dof``.
    """
    n_eff = max(2.0, sum(len(r.channels) * r.n_samples for r in runs) / rules.bic_samples_per_dof)
    return float(n_eff * np.log(max(cost, 1e-300) / max(ref_cost, 1e-300)) + extra_params * np.log(n_eff))


def noise_floor(
    runs: list[Run],
    rules: Rules = DEFAULT_RULES,
    sims: dict[str, dict[str, np.ndarray]] | None = None,
    bias: dict[str, float] | None = None,
) -> dict[str, dict[str, float]]:
    """NRMSE a perfect model would still show: the noise of the quietest stretch over the channel's RMS.

    The quietest stretch of the recording (at rest before an obstacle), or, with ``sims``, of the
    residual against them where that is quieter: a run on a random road is never at rest, and its
    recording's quietest stretch is road response (ex02's, and the posture-change cases': floors of
    0.2 that hid a residual of 0.5); where the model fits, its residual is the noise.
    """

    def sigma(y: np.ndarray) -> float:
        w = np.lib.stride_tricks.sliding_window_view(y, min(len(y), rules.noise_window_samples))[
            :: max(1, rules.noise_window_stride)
        ]
        return float(np.min(np.std(w, axis=1)))

    out = {}
    for r in runs:
        out[r.id] = {}
        for c, y in r.channels.items():
            s = sigma(y)
            if sims is not None and r.id in sims:
                s = min(s, sigma(y - sims[r.id][c] - (bias or {}).get(c, 0.0)))
            out[r.id][c] = s / float(np.sqrt(np.mean(y**2)))
    return out


def recalibrate(case: Case, build, params: list[Param], rules: Rules = DEFAULT_RULES) -> tuple[FitResult, FitResult]:
    """(baseline at its own parameters, recalibrated): stiffness grid, then alternate time-base and parameter fits."""
    p0 = {q.name: q.x0 for q in params}
    # The tyre stiffness sets the hop frequency, which the cross-correlation needs roughly right:
    # coarse time bases at nominal and at each of rules.recal_stiffness_trials, all in one batch.
    trials = [p0] + [dict(p0, tire_front_k=ks, tire_rear_k=ks) for ks in rules.recal_stiffness_trials]
    variants = [build(p) for p in trials]
    coarse = coarse_align_many(
        [(v, r, rest_bias(r, rules.rest_bias_samples), None) for v in variants for r in case.runs], rules
    )
    n = len(case.runs)
    aligns = [{r.id: coarse[i * n + j] for j, r in enumerate(case.runs)} for i in range(len(trials))]
    evals = evaluate_many(case, case.runs, list(zip(variants, aligns)))
    b, nr, sims, res = evals[0]
    base = FitResult(dict(p0), {}, aligns[0], b, nr, sims, float(0.5 * np.sum(res**2)))
    i_best = int(np.argmin([float(np.sum(e[3] ** 2)) for e in evals]))
    return base, refine(case, build, params, trials[i_best], aligns[i_best], rules)


def realign(
    case: Case, v: Variant, runs: list[Run], al: dict[str, Alignment], rules: Rules = DEFAULT_RULES
) -> dict[str, Alignment]:
    """Re-estimate each run's coarse time base around the current one; keep the old one where it fits better."""
    al = dict(al)
    new = coarse_align_many([(v, r, rest_bias(r, rules.rest_bias_samples), al[r.id]) for r in runs], rules)
    sims = simulate_many([(v, r, a) for r, n in zip(runs, new) for a in (n, al[r.id])])
    for j, (r, n) in enumerate(zip(runs, new)):
        c_new, c_old = (float(np.sum(residuals([r], {r.id: sims[2 * j + k]})[3] ** 2)) for k in (0, 1))
        if c_new < c_old:
            al[r.id] = n
    return al


def refine(
    case: Case,
    build,
    params: list[Param],
    p: dict[str, float],
    al: dict[str, Alignment],
    rules: Rules = DEFAULT_RULES,
    rounds: int | None = None,
) -> FitResult:
    """Alternate time-base re-estimation and parameter fits, then a joint fit (as recalibration does)."""
    for _ in range(rules.refine_rounds if rounds is None else rounds):
        f = fit(
            case, case.runs, params, build, al, start=p, fit_align=False, max_nfev=rules.refine_fixed_nfev, rules=rules
        )
        p = f.params
        al = realign(case, build(p), case.runs, al, rules)
    return fit(case, case.runs, params, build, al, start=p, max_nfev=rules.refine_joint_nfev, rules=rules)


class _Hopeless(Exception):
    pass


def _fit_candidate(
    case: Case,
    fit_runs: list[Run],
    held: list[Run],
    effects: list[Effect],
    base_params: list[Param],
    start: dict[str, float],
    align: dict[str, Alignment],
    rules: Rules,
    hopeless: float | None = None,
    extra_starts: dict[str, list[dict[str, float]]] | None = None,
    n_prior: int = 0,
    budget: tuple[int, int] | None = None,
):
    """Fit baseline factors + ``effects`` on the fit runs; validate on the held-out runs.

    The first ``n_prior`` effects are the model accepted so far: they start from their values in
    ``start`` only; the others from their starting grids (and ``extra_starts``). ``budget``: the
    evaluations of the fixed-time-base and the joint stage (default: the candidates').
    """
    fixed_nfev, joint_nfev = budget or (rules.candidate_fixed_nfev, rules.candidate_joint_nfev)
    build = build_with(case.model, effects)
    params = list(base_params) + [q for e in effects for q in e.params]
    starts: list[tuple[dict[str, float], bool]] = [({}, False)]
    for e in effects[n_prior:]:
        grid = [(t, False) for t in e.starts] + [(t, True) for t in (extra_starts or {}).get(e.name, [])]
        starts = [(dict(s, **t), a or b) for s, a in starts for t, b in grid]
    # Start from the recalibrated (or accepted model's) factors and from the nominal ones: when the
    # baseline lacks the physics, recalibration may have bent its factors to mimic it.
    nominal = dict(start, **{q.name: q.x0 for q in base_params})
    trials = [
        (dict(base, **st), from_data)
        for st, from_data in starts
        for base in ((start, nominal) if start != nominal else (start,))
    ]
    costs = [float(np.sum(e[3] ** 2)) for e in evaluate_many(case, fit_runs, [(build(p), align) for p, _ in trials])]
    order = [int(i) for i in np.argsort(costs)]
    if hopeless is not None and costs[order[0]] > hopeless:
        # Even its best start is far worse than the reference: it cannot reach the acceptance gain,
        # so spare the fit (e.g. a 2-DOF rider on a case whose rider is rigid).
        raise _Hopeless(costs[order[0]])
    # The best start, and the best of those read off the data when it is not that one: at the
    # recalibrated factors (bent to mimic the missing physics) a start at the right place can cost
    # more than a start that changes little (at 200 Hz a 54 Hz sensor's start lost to 115 Hz ones).
    own = [q.name for e in effects[n_prior:] for q in e.params]
    distinct: list[int] = []
    for i in order:
        key = tuple(round(float(np.log(max(trials[i][0][k], 1e-9))), 1) for k in own)
        if all(key != tuple(round(float(np.log(max(trials[j][0][k], 1e-9))), 1) for k in own) for j in distinct):
            distinct.append(i)
        if len(distinct) >= rules.candidate_starts_fitted:
            break
    picks = distinct + [i for i in order if trials[i][1]][:1]
    best_f: FitResult | None = None
    best_al = align
    # A held-out run with parameters of its own (a wheel's angle) is not realigned here: with its own
    # parameters still at their starts, a periodic term would pull its time base a period away.
    with_own = {q.run for q in params if q.run is not None}
    realigned = list(fit_runs) + [r for r in held if r.id not in with_own]
    for i in dict.fromkeys(picks):
        # A candidate may move the impacts' timing (e.g. a soft rider): re-estimate each run's time
        # base, but keep the recalibrated one where it still fits better.
        al_i = realign(case, build(trials[i][0]), realigned, align, rules)
        f_i = fit(
            case, fit_runs, params, build, al_i, start=trials[i][0], fit_align=False, max_nfev=fixed_nfev, rules=rules
        )
        if best_f is None or f_i.cost < best_f.cost:
            best_f, best_al = f_i, al_i
    assert best_f is not None
    f, align = best_f, best_al
    # Then jointly with the fit runs' time bases: when the baseline is far off (a rigid rider for a
    # 2-DOF one: recalibrated RMS NRMSE ~1) its time bases are too, and the effect's fit at fixed
    # time bases stalls well short of what the effect explains. (A fit's align holds every run's
    # time base, the held-out run's unchanged.)
    f = fit(case, fit_runs, params, build, align, start=f.params, max_nfev=joint_nfev, rules=rules)
    align = f.align
    if held:
        # Validation: the model's parameters (and bias) frozen, the held-out run's own time base fitted
        # (speed and offset are unknown for every run); a coarse one would penalise the sharper model.
        # So are the held-out run's own parameters (a wheel's angle in that run), from their best on a grid.
        held_ids = {r.id for r in held}
        own_held = [q for q in params if q.run in held_ids]
        start_h = _scan_periodic(case, held, own_held, build, f.params, align, f.bias)
        fixed = build(f.params)
        build_h = (lambda p: build(dict(f.params, **p))) if own_held else (lambda _p: fixed)
        hv = fit(
            case, held, own_held, build_h, align, start=start_h, max_nfev=rules.held_out_nfev, bias=f.bias, rules=rules
        )
        val = hv.nrmse
        f.align.update({r.id: hv.align[r.id] for r in held})
        f.params.update(hv.params)
    else:
        val = f.nrmse
    vals = [v for ch in val.values() for v in ch.values()]
    return f, float(np.sqrt(np.mean(np.square(vals)))), val


#: Grid of a periodic parameter's starts (an angle) before a held-out run's validation fit.
PERIODIC_SCAN_POINTS = 12


def _scan_periodic(
    case: Case, runs: list[Run], params: list[Param], build, p: dict[str, float], align: dict[str, Alignment], bias
) -> dict[str, float]:
    """Start of each periodic parameter of ``params`` (an angle, ``Param.scale`` > 0): the best of a grid over one
    period.

    A fit from one start can stop at the wrong one of a twice-per-revolution term's two minima, or
    crawl from the far side of the circle; the grid costs one simulation per point and parameter.
    """
    start = {q.name: p.get(q.name, q.x0) for q in params}
    for q in params:
        if q.scale <= 0:
            continue
        grid = np.linspace(-math.pi, math.pi, PERIODIC_SCAN_POINTS, endpoint=False)
        trials = [(build({**p, **start, q.name: float(g)}), align) for g in grid]
        costs = [float(np.sum(r[3] ** 2)) for r in evaluate_many(case, runs, trials, bias)]
        start[q.name] = float(grid[int(np.argmin(costs))])
    return start


def fitted_param_count(e: Effect, fit_runs: list[Run]) -> int:
    """An effect's parameters that a fit on ``fit_runs`` moves (a held-out run's own ones excluded)."""
    ids = {r.id for r in fit_runs}
    return sum(1 for q in e.params if q.run is None or q.run in ids)


@dataclass
class _Model:
    """The model accepted so far in the forward selection, fitted on the fit runs."""

    effects: list[Effect]
    fit: FitResult
    val: float
    val_detail: dict[str, dict[str, float]]


def _round(
    case: Case,
    fit_runs: list[Run],
    held: list[Run],
    base_params: list[Param],
    now: _Model,
    ref: _Model,
    rules: Rules,
    regions: list[dict],
    bias: dict[str, float],
    round_no: int,
    terms: list[tuple[Effect, dict[str, float]]] | None = None,
) -> tuple[list[Candidate], dict[str, tuple[FitResult, dict]]]:
    """Fit every remaining applicable effect on top of the accepted model ``now`` (from its parameters);
    score them against ``ref``, the accepted model refitted from the same start with the same budget;
    candidates best first.

    ``terms``: instead of the library, these terms of the dictionary (screened, in their screen's
    order), each with the start its screen read off the residual (``found.screen``).
    """
    build_now = build_with(case.model, now.effects)
    model_now = build_now(now.fit.params).model
    taken = {e.name for e in now.effects}
    if terms is None:
        pool = [e for e in LIBRARY if e.name not in taken and e.applies(model_now)]
        sig = {e.name: e.signature_score(regions, case, bias, rules) for e in pool}
        pool.sort(key=lambda e: -sig[e.name])
        # Data-driven starts (e.g. a mode's frequency from the residual spectrum), read off the accepted
        # model's fit on the fit runs only (the held-out run stays unseen by the candidate).
        extra = {
            e.name: e.data_starts(list(fit_runs), now.fit.sims, now.fit.bias) for e in pool if e.data_starts is not None
        }
    else:
        pool = [e for e, _ in terms if e.name not in taken]
        extra = {e.name: [st] for e, st in terms if st}
    prior = {e.name: i + 1 for i, e in enumerate(pool)}
    ref_rms = ref.fit.mean_nrmse()
    out: list[Candidate] = []
    fits: dict[str, tuple[FitResult, dict]] = {}
    on_top = [e.name for e in now.effects]
    for e in pool:
        own = {q.name for q in e.params}
        try:
            f, val, detail = _fit_candidate(
                case,
                fit_runs,
                held,
                now.effects + [e],
                base_params,
                now.fit.params,
                now.fit.align,
                rules,
                hopeless=rules.hopeless_cost_ratio * 2 * ref.fit.cost,
                extra_starts=extra,
                n_prior=len(now.effects),
            )
        except _Hopeless as h:
            out.append(
                Candidate(
                    e.name,
                    {},
                    float(np.sqrt(float(h.args[0]) / max(1, sum(len(r.channels) for r in fit_runs)))),
                    float("nan"),
                    -1.0,
                    prior_rank=prior[e.name],
                    round=round_no,
                    on_top_of=on_top,
                    ref_fit_nrmse=ref_rms,
                    ref_validation_nrmse=ref.val,
                )
            )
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
            _, nr_without, _, res_without = evaluate(case, fit_runs, build_now(f.params), f.align)
            without_rms, without_cost = _rms(nr_without, fit_runs), float(0.5 * np.sum(res_without**2))
        except (EscooterError, ArithmeticError):
            # The factors alone refused by the core (e.g. an RK4 step limit without the effect): no comparison.
            without_rms = without_cost = float("inf")
        ref_cost = min(ref.fit.cost, without_cost)
        out.append(
            Candidate(
                e.name,
                {k: v for k, v in f.params.items() if k in own},
                f.mean_nrmse(),
                val,
                1 - f.mean_nrmse() / min(ref_rms, without_rms),
                detail=detail,
                delta_bic=delta_bic(f.cost, ref_cost, fit_runs, fitted_param_count(e, fit_runs), rules),
                prior_rank=prior[e.name],
                round=round_no,
                on_top_of=on_top,
                ref_fit_nrmse=ref_rms,
                ref_validation_nrmse=ref.val,
                without_effect_fit_nrmse=without_rms,
            )
        )
        fits[e.name] = (f, detail)
    out.sort(key=lambda c: -c.score)
    return out, fits


def _screened_terms(
    case: Case, fit_runs: list[Run], ref: _Model, now: _Model, pool: dict[str, Term], regions: list[dict], rules: Rules
):
    """The dictionary's terms worth fitting: (term, screen score, start), best first, at most
    ``rules.found_max_candidates``.

    Screened on the reference's residual on the fit runs (the held-out run stays unseen): a term
    whose screen explains under ``rules.found_min_screen`` of the residual energy is not fitted.
    """
    taken = {e.name for e in now.effects}
    out = []
    for t in pool.values():
        if t.name in taken:
            continue
        sc, st = screen(t, case, fit_runs, ref.fit.sims, ref.fit.bias, ref.fit.align, regions)
        if sc >= rules.found_min_screen:
            if t.family.depends_on == "wheel_rotation":
                st = runout_start(
                    t, case, fit_runs, ref.fit.sims, ref.fit.bias, ref.fit.align, (ref.effects, ref.fit.params)
                )
            out.append((t, sc, st))
    out.sort(key=lambda x: -x[1])
    return out[: rules.found_max_candidates]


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


def _joint_pairs(
    case: Case,
    fit_runs: list[Run],
    held: list[Run],
    base_params: list[Param],
    ref: _Model,
    singles: list[Candidate],
    fits: dict[str, tuple[FitResult, dict]],
    rules: Rules,
    low_residual: bool,
    round_no: int,
) -> tuple[list[Candidate], tuple[list[Effect], FitResult, float, dict] | None]:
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
    best accepted pair's (effects, fit, held-out NRMSE, held-out detail), or None.
    """
    members = [c for c in singles if c.effect in fits and c.score > 0][: rules.pair_members]
    pairs = [(a, b) for i, a in enumerate(members) for b in members[i + 1 :]]
    if members:
        # The best single is also paired with every other effect fitted alone, whatever its own score:
        # where one missing effect dominates the fit runs (a lift-off the baseline's contact cannot
        # follow), the other (the rider's modes) gains nothing alone, so its score alone says nothing.
        pairs += [(members[0], c) for c in singles if c.effect in fits and c.effect not in {m.effect for m in members}]
    out: list[Candidate] = []
    best: tuple[list[Effect], FitResult, float, dict] | None = None
    ref_rms = ref.fit.mean_nrmse()
    for a, b in pairs:
        fa, fb = fits[a.effect][0], fits[b.effect][0]
        pair = [BY_NAME[a.effect], BY_NAME[b.effect]]
        start = dict(fa.params, **{q.name: fb.params[q.name] for q in pair[1].params})
        try:
            f, val, detail = _fit_candidate(case, fit_runs, held, pair, base_params, start, fa.align, rules, n_prior=2)
            _, nr0, _, res0 = evaluate(case, fit_runs, build_with(case.model, [])(f.params), f.align)
            without_rms, without_cost = _rms(nr0, fit_runs), float(0.5 * np.sum(res0**2))
        except (EscooterError, ArithmeticError):
            continue
        k_pair = len(pair[0].params) + len(pair[1].params)
        whole = Candidate(
            "+".join(e.name for e in pair),
            {},
            f.mean_nrmse(),
            val,
            1 - f.mean_nrmse() / min(ref_rms, without_rms),
            delta_bic=delta_bic(f.cost, min(ref.fit.cost, without_cost), fit_runs, k_pair, rules),
        )
        ok = _accepts(whole, ref, rules, bool(held), low_residual)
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
                delta_bic=delta_bic(f.cost, fp.cost, fit_runs, len(me.params), rules),
                prior_rank=next((s.prior_rank for s in singles if s.effect == me.name), 0),
                round=round_no,
                on_top_of=[partner.name],
                ref_fit_nrmse=fp.mean_nrmse(),
                ref_validation_nrmse=single.validation_nrmse,
                without_effect_fit_nrmse=without_rms,
            )
            ok = ok and _accepts(c, _Model([partner], fp, single.validation_nrmse, {}), rules, bool(held), False)
            rows.append(c)
        log.info(
            "joint pair %s: fit runs %.3f -> %.3f, held-out %.3f -> %.3f; members' scores on top of each other %.2f, "
            "%.2f; %s",
            whole.effect,
            ref_rms,
            f.mean_nrmse(),
            ref.val,
            val,
            rows[0].score,
            rows[1].score,
            "passes" if ok else "refused",
        )
        out += rows
        if ok and (best is None or f.cost < best[1].cost):
            for c in out:
                c.accepted = False
            for c in rows:
                c.accepted = True
            best = (pair, f, val, detail)
    return out, best


def excess_nrmse(nrmse: dict[str, dict[str, float]], floor: dict[str, dict[str, float]], runs: list[Run]) -> float:
    """RMS over runs and channels of the residual beyond the noise, sqrt(max(0, NRMSE^2 - floor^2))."""
    vals = [max(0.0, v * v - floor[r.id].get(c, 0.0) ** 2) for r in runs for c, v in nrmse.get(r.id, {}).items()]
    return float(np.sqrt(np.mean(vals))) if vals else 0.0


def _accepts(c: Candidate, now: _Model, rules: Rules, held: bool, low_residual: bool) -> bool:
    """The acceptance rule (module docstring) of candidate ``c`` against the accepted model ``now``.

    On top of an accepted effect (``now.effects``) the held-out run must also improve by
    ``low_residual_held_out_gain``: a further effect has to generalise, not only trim what the first left.
    """
    tighter = low_residual or bool(now.effects)
    val_limit = (1 - rules.low_residual_held_out_gain) * now.val if tighter else rules.validation_slack * now.val
    # Accepted on the fit runs' gain (held-out not worse), or on a smaller gain when the unseen run
    # improves strongly: evidence from a run the fit never saw weighs more (hand-arm springs of
    # 4 kN/m cut the held-out NRMSE by 40 % while numerics cap the fit runs' gain near 27 %).
    strong = c.score >= rules.accept_gain and c.validation_nrmse <= val_limit
    held_out_evidence = (
        held and c.score >= rules.held_out_fit_gain and c.validation_nrmse <= rules.held_out_val_ratio * now.val
    )
    return (strong or held_out_evidence) and not c.delta_bic > 0


def _rms(nrmse: dict[str, dict[str, float]], runs: list[Run]) -> float:
    vals = [v for r in runs for v in nrmse.get(r.id, {}).values()]
    return float(np.sqrt(np.mean(np.square(vals)))) if vals else float("nan")


def _round_nrmse(d: dict) -> dict:
    return {r: {c: round(v, 4) for c, v in ch.items()} for r, ch in d.items()}


def run_diagnosis(case: Case, rules: Rules = DEFAULT_RULES) -> Diagnosis:
    """The whole pipeline on a loaded case: recalibrate, locate, fit the candidates, select, refit, explain."""
    if not isinstance(rules, Rules):
        raise TypeError(f"run_diagnosis: rules must be a diagnosis.Rules, got {type(rules).__name__}")
    # The simulations run on the core's threads; a threaded BLAS between them only competes for the cores.
    with single_threaded_blas():
        return _run_diagnosis(case, rules)


def _run_diagnosis(case: Case, rules: Rules) -> Diagnosis:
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
    ref_fit, ref_val, ref_detail = _fit_candidate(case, fit_runs, held, [], base_params, recal.params, align, rules)
    regions = locate(runs, recal.align, recal.bias, recal.sims, case.model.wheelbase_m, top=10_000)
    floor, floor_rms, numerics, residual_left, low_residual = _floors(case, held, build0, recal, rules)
    # Forward selection: each round refits every remaining candidate on top of the accepted model
    # (the first round on top of the refitted reference) and accepts the best by the same rule.
    now = _Model([], ref_fit, ref_val, ref_detail)
    now, cands, accepted_terms = _forward_selection(
        case, fit_runs, held, base_params, recal, regions, floor, numerics, residual_left, low_residual, now, rules
    )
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
        floor_rms = _rms(floor, runs)
    located_recal = regions[: rules.located_top]
    if chosen and (effects != ["unexplained"] or found):
        located = _located_by_effects(case, build0, final, rules)
    else:
        located = located_recal
    d = Diagnosis(
        case,
        effects,
        located,
        baseline,
        recal,
        final,
        _validation(held, ref_val, ref_detail, now, floor_rms, rules),
        cands,
        {r: {c: round(v, 4) for c, v in ch.items()} for r, ch in floor.items()},
        "",
        {
            "recalibrate": t1 - t0,
            "candidates": t2 - t1,
            "final": t3 - t2,
            "time_local": t4 - t3,
            "total": time.perf_counter() - t0,
        },
        rules,
        time_local=tl,
        located_recalibrated=located_recal,
        found=found,
        found_without=found_without,
        numerics_floor=numerics,
        library_in_model=[e.name for e in chosen if e.name in BY_NAME],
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
    floor_rms = _rms(floor, runs)
    # Two floors. Below noise_ratio x the noise floor there is nothing to explain. Below
    # numerics_floor_nrmse the residual is at the level numerics (and the truth simulator's own, on the
    # concealed suite) can leave: the parameter-only controls on biodynamic baselines sit at 0.037-0.050
    # with noise floors of 0.002-0.004. There a candidate may still be accepted, since hand-arm and
    # sensor effects of 0.08-0.09 RMS NRMSE live there, but only with a held-out run that it improves by
    # low_residual_held_out_gain (an effect generalises; a fit of numerics does not), and a residual
    # left there is never called unexplained. A one-run case has no held-out run: nothing is
    # accepted below the absolute floor.
    noise_level = rules.noise_ratio * floor_rms
    floor_level = max(noise_level, rules.numerics_floor_nrmse)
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


def _forward_selection(
    case: Case,
    fit_runs: list[Run],
    held: list[Run],
    base_params: list[Param],
    recal: FitResult,
    regions: list[dict],
    floor: dict[str, dict[str, float]],
    numerics: dict[str, dict[str, float]],
    residual_left: bool,
    low_residual: bool,
    now: _Model,
    rules: Rules,
) -> tuple[_Model, list[Candidate], list[tuple[Term, Candidate]]]:
    """Rounds of candidates on top of the accepted model ``now`` (first the refitted reference) until one
    accepts nothing or ``rules.max_effects`` are in: (the accepted model, every candidate, the accepted
    dictionary terms)."""
    cands: list[Candidate] = []
    term_pool = {t.name: t for t in found_terms(case)}
    accepted_terms: list[tuple[Term, Candidate]] = []
    round_no = 1
    while len(now.effects) < rules.max_effects:
        if round_no == 1:
            if not (residual_left or low_residual):
                break
            ref = now
        else:
            now, ref = _later_round_reference(case, fit_runs, held, base_params, now, rules)
            if excess_nrmse(ref.fit.nrmse, floor, fit_runs) <= rules.numerics_floor_nrmse:
                # What the accepted model leaves, less the noise, is at the level numerics leave: a further
                # effect fitted into it (e.g. a hardening law on top of a right lift-off, in 2 of 3 lift-off
                # cases of the first suite run) is no discovery. (Per channel and noise-corrected: ex05's
                # frame_flex leaves 0.20 on the fit runs, under 3 x its noise floor of 0.071 but with
                # channels whose noise floor is 0.02: most of what is left is not noise.)
                break
        regs = (
            regions
            if round_no == 1
            else locate(fit_runs, ref.fit.align, ref.fit.bias, ref.fit.sims, case.model.wheelbase_m, top=10_000)
        )
        found, fits = _round(
            case,
            fit_runs,
            held,
            base_params,
            now,
            ref,
            rules,
            regs,
            ref.fit.bias if round_no > 1 else recal.bias,
            round_no,
        )
        cands += found
        top = found[0] if found else None
        library_accepted = top is not None and _accepts(top, ref, rules, bool(held), low_residual and round_no == 1)
        if not library_accepted and round_no == 1 and top is not None:
            # No single effect passes: two library effects that share the residual may pass together
            # (the library, pairs included, is tried before the dictionary of outside-physics terms).
            paired, best_pair = _joint_pairs(
                case, fit_runs, held, base_params, ref, found, fits, rules, low_residual, round_no + 1
            )
            cands += paired
            if best_pair is not None:
                pair, f, val, detail = best_pair
                now = _Model(pair, f, val, detail)
                round_no += 2
                continue
        if not library_accepted and held:
            tf, accepted = _dictionary_round(
                case, fit_runs, held, base_params, now, ref, rules, regs, floor, numerics, term_pool, round_no
            )
            cands += tf
            if accepted is not None:
                top, fits = accepted
        _log_round(round_no, now, top)
        if top is None or not _accepts(top, ref, rules, bool(held), low_residual and round_no == 1):
            break
        top.accepted = True
        f, detail = fits[top.effect]
        now = _Model(
            now.effects + [BY_NAME[top.effect] if top.effect in BY_NAME else term_pool[top.effect].effect],
            f,
            top.validation_nrmse,
            detail,
        )
        if top.effect in term_pool:
            accepted_terms.append((term_pool[top.effect], top))
        round_no += 1
    return now, cands, accepted_terms


def _later_round_reference(
    case: Case, fit_runs: list[Run], held: list[Run], base_params: list[Param], now: _Model, rules: Rules
) -> tuple[_Model, _Model]:
    """A later round's accepted model, fitted on until converged, and the reference its candidates are scored
    against: (accepted model, reference)."""
    # A later round starts from the accepted model fitted on until it has converged (the
    # recalibration's budget): otherwise a candidate's gain includes the further convergence of
    # the accepted effect's own fit (on ex02 a hand-arm element at its lower bounds "cut" 47 % on
    # top of a 2-DOF rider whose fit had stopped short), and a round is spent on what the first
    # effect, converged, already explains ...
    f, val, detail = _fit_candidate(
        case,
        fit_runs,
        held,
        now.effects,
        base_params,
        now.fit.params,
        now.fit.align,
        rules,
        n_prior=len(now.effects),
        budget=(rules.refine_fixed_nfev, rules.refine_joint_nfev),
    )
    if f.cost < now.fit.cost:
        now = _Model(now.effects, f, val, detail)
    # ... and, as in the first round, the reference the candidates are scored against is that model
    # refitted from the same start with the same budget as each of them (on ex02 a hardening law at
    # h = 0, i.e. nothing, still "cut" 35 % on top of the converged 2-DOF rider by fitting on).
    f, val, detail = _fit_candidate(
        case,
        fit_runs,
        held,
        now.effects,
        base_params,
        now.fit.params,
        now.fit.align,
        rules,
        n_prior=len(now.effects),
    )
    return now, _Model(now.effects, f, val, detail)


def _dictionary_round(
    case: Case,
    fit_runs: list[Run],
    held: list[Run],
    base_params: list[Param],
    now: _Model,
    ref: _Model,
    rules: Rules,
    regs: list[dict],
    floor: dict[str, dict[str, float]],
    numerics: dict[str, dict[str, float]],
    term_pool: dict[str, Term],
    round_no: int,
) -> tuple[list[Candidate], tuple[Candidate, dict[str, tuple[FitResult, dict]]] | None]:
    """The dictionary's terms as a round's candidates, when no library effect was accepted: (their candidates,
    the best accepted one with the round's fits, or None)."""
    # No library effect is accepted, yet the residual is above the floors, over the case or in one
    # channel (a sensor's own error lives in one channel; averaged over all it can sit under the
    # case's floors): the dictionary's terms, screened by where the residual lives, compete under
    # the same rule (tighter: held-out evidence).
    excess = max(
        excess_nrmse(ref.fit.nrmse, floor, fit_runs),
        max(channel_excess(ref.fit.nrmse, floor, numerics, fit_runs).values(), default=0.0),
    )
    if not (
        excess > rules.found_entry_excess_nrmse or _channel_well_above(ref.fit.nrmse, floor, numerics, fit_runs, rules)
    ):
        return [], None
    screened = _screened_terms(case, fit_runs, ref, now, term_pool, regs, rules)
    log.info(
        "round %d: no library effect accepted, residual beyond the noise %.3f; trying %s",
        round_no,
        excess,
        [t.name for t, _, _ in screened] or "no term",
    )
    tf, tfits = _round(
        case,
        fit_runs,
        held,
        base_params,
        now,
        ref,
        rules,
        regs,
        ref.fit.bias,
        round_no,
        terms=[(t.effect, st) for t, _, st in screened],
    )
    for c in tf:
        c.screen = next(sc for t, sc, _ in screened if t.name == c.effect)
    accepted = [c for c in tf if _accepts(c, ref, rules, bool(held), True)]
    return tf, ((accepted[0], tfits) if accepted else None)


def _log_round(round_no: int, now: _Model, top: Candidate | None) -> None:
    log.info(
        "round %d%s: best %s",
        round_no,
        f" on top of {', '.join(e.name for e in now.effects)}" if now.effects else "",
        f"{top.effect} (fit runs {top.ref_fit_nrmse:.3f} -> {top.fit_nrmse:.3f}, held-out "
        f"{top.ref_validation_nrmse:.3f} -> {top.validation_nrmse:.3f})"
        if top
        else "none",
    )


def _final_refit(
    case: Case,
    chosen: list[Effect],
    now: _Model,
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


def _validation(held: list[Run], ref_val: float, ref_detail: dict, now: _Model, floor_rms: float, rules: Rules) -> dict:
    """The diagnosis' ``validation`` block: the held-out run's NRMSE before and after, and the rule."""
    return {
        "held_out_runs": [r.id for r in held],
        "nrmse": {"recalibrated": _round_nrmse(ref_detail), "final": _round_nrmse(now.val_detail)},
        "recalibrated_nrmse": round(ref_val, 4),
        "final_nrmse": round(now.val, 4),
        "rule": (
            f"accept if delta BIC <= 0 and either fit-run RMS NRMSE falls >= {rules.accept_gain:.0%} with "
            f"held-out NRMSE <= {rules.validation_slack} x recalibrated (<= {1 - rules.low_residual_held_out_gain:g} "
            f"x when the recalibrated RMS NRMSE is below {rules.numerics_floor_nrmse}), or fit-run RMS NRMSE falls >= "
            f"{rules.held_out_fit_gain:.1%} with held-out NRMSE <= {rules.held_out_val_ratio:g} x recalibrated; "
            "further effects the same way against the accepted model"
        ),
        "noise_floor_rms_nrmse": round(floor_rms, 4),
    }
