"""The fits the selection makes: recalibration, refinement, a candidate's fit under held-out validation.

Also what the selection scores them with: the information criterion and the noise floor
(docs/diagnosis.md, section 5).
"""

from __future__ import annotations

import math

import numpy as np

from .align import Alignment, Variant, coarse_align_many, rest_bias, simulate_many
from .case import Case, Run
from .effects import Effect, build_with
from .nrmse import rms_nrmse
from .params import Param
from .recalibrate import FitResult, evaluate_many, fit, residuals
from .rules import DEFAULT_RULES, Rules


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

    Neither stretch is noise alone where something the model lacks acts all the time (a wheel out of round
    shakes the scooter on every metre): the quietest stretch then holds that vibration, and the floor would
    hide the very physics the diagnosis looks for. So each stretch is also read by its second differences,
    which white measurement noise passes with variance 6 sigma^2 while a vibration far below the sampling
    rate hardly passes at all (a 14 Hz vibration sampled at 500 Hz reads at 1.3 % of its size); the floor is
    the smaller reading. This assumes the noise is white up to the sampling rate (an accelerometer's own
    noise after its anti-alias filter); a noise shaped by a low-pass far below it reads lower, which makes the
    diagnosis search more, never accept more: every term still has to improve the held-out run.
    """
    m = rules.noise_window_samples
    stride = max(1, rules.noise_window_stride)

    def quietest_std(y: np.ndarray) -> float:
        w = np.lib.stride_tricks.sliding_window_view(y, min(len(y), m))[::stride]
        return float(np.min(np.std(w, axis=1)))

    def sigma(y: np.ndarray) -> float:
        s = quietest_std(y)
        if len(y) > 2:
            s = min(s, quietest_std(np.diff(y, 2)) / np.sqrt(6.0))
        return s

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


class Hopeless(Exception):
    """A candidate whose every start is far worse than the reference: not worth a fit (carries the best cost)."""


def fit_candidate(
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
        raise Hopeless(costs[order[0]])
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
    fit_ids = {r.id for r in fit_runs}
    own_fit = [q for q in params if q.run in fit_ids]
    for i in dict.fromkeys(picks):
        p_i, al_i = trials[i][0], align
        if own_fit:
            # The fit runs' own angles (a runout) from a grid, each with a fresh coarse time base under the
            # candidate: the recalibrated one may be far off where the term is a large part of the signal.
            angles, al_i = scan_periodic(case, fit_runs, own_fit, build, p_i, align, None, rules)
            p_i = {**p_i, **angles}
        # A candidate may move the impacts' timing (e.g. a soft rider): re-estimate each run's time
        # base, but keep the recalibrated one where it still fits better.
        al_i = realign(case, build(p_i), realigned, al_i, rules)
        f_i = fit(case, fit_runs, params, build, al_i, start=p_i, fit_align=False, max_nfev=fixed_nfev, rules=rules)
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
        start_h, align = scan_periodic(case, held, own_held, build, f.params, align, f.bias, rules)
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
    return f, rms_nrmse(val), val


#: Grid of a periodic parameter's starts (an angle) before a held-out run's validation fit.
PERIODIC_SCAN_POINTS = 12


def scan_periodic(
    case: Case,
    runs: list[Run],
    params: list[Param],
    build,
    p: dict[str, float],
    align: dict[str, Alignment],
    bias,
    rules: Rules = DEFAULT_RULES,
) -> tuple[dict[str, float], dict[str, Alignment]]:
    """Start of each periodic parameter of ``params`` (an angle, ``Param.scale`` > 0) and of the time base of
    its run (of ``runs`` for a parameter of no run): the best of a grid over one period, each grid point tried
    at the current time base and at a fresh coarse one under the model at that angle. ``bias`` None: solved
    with each trial (a fit's start); else held (a validation).

    A fit from one start can stop at the wrong one of a twice-per-revolution term's two minima, or
    crawl from the far side of the circle. And the current time base is the recalibrated model's, which lacks
    the periodic term: where that term is a large part of the signal (a wheel's runout, half of it) the
    recalibration can hold a run's speed far off (a held-out run at its 6 % bound for a true 2 % off nominal),
    and the validation fit's few evaluations do not bring it back. Costs two simulations and one coarse
    alignment per grid point and parameter.
    """
    start = {q.name: p.get(q.name, q.x0) for q in params}
    align = dict(align)
    biases = {r.id: rest_bias(r, rules.rest_bias_samples) for r in runs}
    for q in params:
        if q.scale <= 0:
            continue
        # A run's own parameter moves that run alone.
        own = [r for r in runs if r.id == q.run] or runs
        grid = np.linspace(-math.pi, math.pi, PERIODIC_SCAN_POINTS, endpoint=False)
        variants = [build({**p, **start, q.name: float(g)}) for g in grid]
        coarse = coarse_align_many([(v, r, biases[r.id], None) for v in variants for r in own], rules)
        n = len(own)
        trials: list[tuple[Variant, dict[str, Alignment]]] = []
        for i, v in enumerate(variants):
            trials.append((v, align))
            trials.append((v, {**align, **{r.id: coarse[i * n + j] for j, r in enumerate(own)}}))
        costs = [float(np.sum(r[3] ** 2)) for r in evaluate_many(case, own, trials, bias)]
        k = int(np.argmin(costs))
        start[q.name] = float(grid[k // 2])
        align = trials[k][1]
    return start, align


def fitted_param_count(e: Effect, fit_runs: list[Run]) -> int:
    """An effect's parameters that a fit on ``fit_runs`` moves (a held-out run's own ones excluded)."""
    ids = {r.id for r in fit_runs}
    return sum(1 for q in e.params if q.run is None or q.run in ids)
