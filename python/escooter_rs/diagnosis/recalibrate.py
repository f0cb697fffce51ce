"""Bounded least squares of model parameters and per-run time base against the recordings.

The residual of run r, channel c is ``(rec - sim - bias_c) / (RMS(rec_rc) sqrt(n_r))``, so the
cost is the sum of squared NRMSEs: every run and channel counts the same whatever its
length or level. The per-channel bias (shared by the runs of a case, FORMAT.md) is
linear, so it is solved exactly inside the residual (variable projection).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._validate import kmh_to_mps
from .align import Alignment, Variant, nominal_speed_range_mps, reference_x_m, simulate_many
from .case import Case, Run
from .nrmse import bias_weight, residual_scale, rms_nrmse
from .params import Param
from .rules import DEFAULT_RULES, Rules

#: Encoded unit of the event-time shift (its bounds: ``Rules.fit_tref_half_range_s``; the speed's:
#: ``Rules.fit_speed_span``).
TAU_SCALE_S = 0.01
#: Encoded units: factors as log(f) / LOG_UNIT, offsets in TAU_SCALE_S. With DIFF_STEP the finite
#: differences move a factor by 0.5 % and an offset by 0.5 ms. The offset step must span several RK4
#: steps: the simulated residual jitters by a few per cent with the sub-step phase of sharp obstacle
#: edges (period = one step), and a smaller step would differentiate that jitter.
LOG_UNIT = 0.1
DIFF_STEP = 0.05
#: Owner of a Jacobian column whose parameter belongs to a run outside the fit.
_ABSENT = object()


@dataclass
class FitResult:
    params: dict[str, float]
    sigma: dict[str, float]
    align: dict[str, Alignment]
    bias: dict[str, float]
    nrmse: dict[str, dict[str, float]]
    sims: dict[str, dict[str, np.ndarray]] = field(repr=False, default_factory=dict)
    cost: float = 0.0
    n_eval: int = 0
    corr: dict[str, dict[str, float]] = field(default_factory=dict)
    """Correlation of the fitted parameters (Gauss-Newton), name -> name -> rho."""

    def mean_nrmse(self, runs: Sequence[str] | None = None) -> float:
        return rms_nrmse(self.nrmse, runs)


def _require_scipy():
    try:
        import scipy.optimize  # noqa: F401
    except ImportError as e:  # pragma: no cover - scipy is in the test extra
        raise ImportError("escooter diagnose needs scipy (pip install scipy)") from e
    import scipy.optimize

    return scipy.optimize


def evaluate(
    case: Case,
    runs: Sequence[Run],
    variant: Variant,
    align: dict[str, Alignment],
    bias: dict[str, float] | None = None,
    mask: dict[str, np.ndarray] | None = None,
):
    """Simulate ``runs``; return (bias, nrmse per run/channel, sims, stacked weighted residual)."""
    sims = dict(zip([r.id for r in runs], simulate_many([(variant, r, align[r.id]) for r in runs])))
    return residuals(runs, sims, bias, mask)


def evaluate_many(
    case: Case,
    runs: Sequence[Run],
    trials: Sequence[tuple[Variant, dict[str, Alignment]]],
    bias: dict[str, float] | None = None,
):
    """:func:`evaluate` for many (variant, time bases) at once: one batch of simulations."""
    sims = simulate_many([(v, r, al[r.id]) for v, al in trials for r in runs])
    out = []
    for i in range(len(trials)):
        part = sims[i * len(runs) : (i + 1) * len(runs)]
        out.append(residuals(runs, dict(zip([r.id for r in runs], part)), bias))
    return out


def residuals(
    runs: Sequence[Run],
    sims: dict[str, dict[str, np.ndarray]],
    bias: dict[str, float] | None = None,
    mask: dict[str, np.ndarray] | None = None,
):
    """(bias, nrmse per run/channel, sims, stacked weighted residual) of simulated channels against the recordings.

    ``mask``: per run, the samples (boolean) the residual is restricted to (the weights and the
    NRMSE's denominator stay those of the whole run, so a masked cost is part of the unmasked one).
    """
    recs = {r.id: r.channels for r in runs}
    if bias is None:
        num: dict[str, float] = {}
        den: dict[str, float] = {}
        for r in runs:
            for c, y in recs[r.id].items():
                w = bias_weight(y)
                num[c] = num.get(c, 0.0) + w * np.sum(y - sims[r.id][c])
                den[c] = den.get(c, 0.0) + w * len(y)
        bias = {c: num[c] / den[c] for c in num}
    parts, nrmse = [], {}
    for r in runs:
        nrmse[r.id] = {}
        for c, y in recs[r.id].items():
            e = y - sims[r.id][c] - bias[c]
            rms = np.sqrt(np.mean(y**2))
            if mask is not None and r.id in mask:
                e = e[mask[r.id]]
                nrmse[r.id][c] = float(np.sqrt(np.mean(e**2)) / rms) if len(e) else 0.0
            else:
                nrmse[r.id][c] = float(np.sqrt(np.mean(e**2)) / rms)
            parts.append(e / residual_scale(y))
    return bias, nrmse, sims, np.concatenate(parts)


def speed_bounds(run: Run, speed_mps: float, rules: Rules = DEFAULT_RULES) -> tuple[float, float]:
    """(lowest, highest) speed a fit may give ``run``, m/s: within ``rules.fit_speed_span`` of its current
    ``speed_mps`` and within ``rules.speed_nominal_span`` of its nominal speed (FORMAT.md: the actual speed is
    within about 3 % of nominal).

    Without the nominal bound, a run the model cannot fit (an impact it gets wrong) drifts from fit to
    fit, each allowed its span: the residual falls by pulling the mismatched impacts apart (a lift-off
    run fitted at 17.5 km/h for a nominal 22). Where the current speed is already outside, the nominal
    range alone bounds the fit, so the run is pulled back into it.
    """
    lo_n, hi_n = nominal_speed_range_mps(run, rules)
    lo, hi = max(lo_n, speed_mps * (1 - rules.fit_speed_span)), min(hi_n, speed_mps * (1 + rules.fit_speed_span))
    return (lo, hi) if hi - lo > 1e-6 * kmh_to_mps(run.speed_kmh) else (lo_n, hi_n)


def _enc(p: Param, v: float, lg: bool) -> float:
    """A parameter's value in the fit's coordinates: log space for a factor, else scaled to its range."""
    if lg:
        return float(np.log(v)) / LOG_UNIT
    return v / p.scale if p.scale > 0 else (v - p.lo) / (p.hi - p.lo)


def _dec(p: Param, u: float, lg: bool) -> float:
    """The inverse of :func:`_enc`."""
    if lg:
        return float(np.exp(u * LOG_UNIT))
    return u * p.scale if p.scale > 0 else p.lo + u * (p.hi - p.lo)


def _time_base_coordinates(
    runs: Sequence[Run], align0: dict[str, Alignment], rules: Rules
) -> tuple[list[float], list[float], list[float]]:
    """Each run's two time-base coordinates (log speed factor, event-time shift): start, lower and upper bounds."""
    x0: list[float] = []
    lo: list[float] = []
    hi: list[float] = []
    for r in runs:
        lo_v, hi_v = speed_bounds(r, align0[r.id].speed_mps, rules)
        x0 += [0.0, 0.0]
        lo += [np.log(lo_v / align0[r.id].speed_mps) / LOG_UNIT, -rules.fit_tref_half_range_s / TAU_SCALE_S]
        hi += [np.log(hi_v / align0[r.id].speed_mps) / LOG_UNIT, rules.fit_tref_half_range_s / TAU_SCALE_S]
    return x0, lo, hi


def _forward_jacobian(
    x: np.ndarray,
    f0: np.ndarray,
    base_sims: dict,
    unpack: Callable,
    build: Callable[[dict[str, float]], Variant],
    params: Sequence[Param],
    ng: int,
    hi_a: np.ndarray,
    owner_of: list,
    runs: Sequence[Run],
    bias: dict[str, float] | None,
    mask: dict[str, np.ndarray] | None,
) -> np.ndarray:
    """Forward differences, every column's simulations in one batch (a time-base column re-simulates only its
    run)."""
    steps, items, owners = [], [], []
    J = np.zeros((len(f0), len(x)))
    for i in range(len(x)):
        # An angle's step is absolute (the residual is periodic in it); the others' relative.
        h = DIFF_STEP if i < ng and params[i].scale > 0 else DIFF_STEP * max(1.0, abs(float(x[i])))
        if x[i] + h > hi_a[i]:
            h = -h
        xi = x.copy()
        xi[i] += h
        steps.append(h)
        p, al = unpack(xi)
        v = build(p)
        owner = owner_of[i]
        if owner is None:
            owners.append(None)
            items += [(v, r, al[r.id]) for r in runs]
        elif owner is not _ABSENT:
            owners.append(owner)
            items.append((v, owner, al[owner.id]))
        else:
            owners.append(_ABSENT)  # a parameter of a run this fit does not see: a zero column
    sims = simulate_many(items)
    k = 0
    for i, r in enumerate(owners):
        if r is _ABSENT:
            continue
        if r is None:
            col = {q.id: sims[k + j] for j, q in enumerate(runs)}
            k += len(runs)
        else:
            col = dict(base_sims, **{r.id: sims[k]})
            k += 1
        J[:, i] = (residuals(runs, col, bias, mask)[3] - f0) / steps[i]
    return J


def fit(
    case: Case,
    runs: Sequence[Run],
    params: Sequence[Param],
    build: Callable[[dict[str, float]], Variant],
    align0: dict[str, Alignment],
    *,
    fit_align: bool = True,
    start: dict[str, float] | None = None,
    max_nfev: int = 30,
    bias: dict[str, float] | None = None,
    rules: Rules = DEFAULT_RULES,
    mask: dict[str, np.ndarray] | None = None,
) -> FitResult:
    """Least squares over ``params`` (and, if ``fit_align``, each run's speed and offset).

    ``bias``: the per-channel bias held fixed (e.g. a validation run judged with the fit's bias);
    None solves it inside the residual.
    """
    opt = _require_scipy()
    names = [p.name for p in params]
    # Factors are fitted in log space (scale-free), additive parameters linearly scaled to their range.
    logp = [p.lo > 0 for p in params]
    x0 = [_enc(p, (start or {}).get(p.name, p.x0), lg) for p, lg in zip(params, logp)]
    lo = [_enc(p, p.lo, lg) for p, lg in zip(params, logp)]
    hi = [_enc(p, p.hi, lg) for p, lg in zip(params, logp)]
    ng = len(x0)
    # Per run: log speed factor and the shift of the time t_ref at which the front contact passes
    # x_ref (see reference_x_m); tau = (x_ref - x_start) / v - t_ref.
    xref = {r.id: reference_x_m(r) for r in runs}
    tref0 = {r.id: (xref[r.id] - r.front_wheel_start_x_m) / align0[r.id].speed_mps - align0[r.id].tau_s for r in runs}
    if fit_align:
        x0_t, lo_t, hi_t = _time_base_coordinates(runs, align0, rules)
        x0 += x0_t
        lo += lo_t
        hi += hi_t
    x0 = np.clip(np.array(x0), np.array(lo) + 1e-9, np.array(hi) - 1e-9)

    def unpack(x):
        p = {n: _dec(pp, x[i], lg) for i, (n, pp, lg) in enumerate(zip(names, params, logp))}
        al = dict(align0)
        if fit_align:
            for j, r in enumerate(runs):
                v = align0[r.id].speed_mps * float(np.exp(x[ng + 2 * j] * LOG_UNIT))
                t_ref = tref0[r.id] + float(x[ng + 2 * j + 1]) * TAU_SCALE_S
                al[r.id] = Alignment(v, (xref[r.id] - r.front_wheel_start_x_m) / v - t_ref)
        return p, al

    count = [0]
    last: dict[str, object] = {}

    def fun(x):
        key = x.tobytes()
        if last.get("key") != key:
            count[0] += 1
            p, al = unpack(x)
            b, nr, sims, res = evaluate(case, runs, build(p), al, bias=bias, mask=mask)
            last.update(key=key, sims=sims, res=res)
        return last["res"]

    def jac(x):
        f0 = fun(x)
        base_sims = last["sims"]
        assert isinstance(base_sims, dict)
        J = _forward_jacobian(x, f0, base_sims, unpack, build, params, ng, hi_a, owner_of, runs, bias, mask)
        count[0] += len(x)
        return J

    hi_a = np.array(hi, dtype=float)
    # Which runs a column moves: a shared parameter all, a run's own parameter or time base that run.
    by_id = {r.id: r for r in runs}
    owner_of: list = [None if p.run is None else by_id.get(p.run, _ABSENT) for p in params]
    if fit_align:
        owner_of += [r for r in runs for _ in range(2)]
    if len(x0):
        sol = opt.least_squares(fun, x0, jac=jac, bounds=(lo, hi), x_scale=1.0, max_nfev=max_nfev, method="trf")
        x = sol.x
        J = np.asarray(sol.jac)
        res = sol.fun
    else:
        x = x0
        J = np.zeros((0, 0))
        res = fun(x)
    p, al = unpack(x)
    bias, nrmse, sims, res = evaluate(case, runs, build(p), al, bias=bias, mask=mask)
    sigma, corr = _sigma(J, res, ng, names, params, logp, p)
    return FitResult(p, sigma, al, bias, nrmse, sims, float(0.5 * np.sum(res**2)), count[0], corr)


def _sigma(J, res, ng, names, params, logp, p) -> tuple[dict[str, float], dict[str, dict[str, float]]]:
    """1-sigma and the correlation of the model parameters from the Gauss-Newton covariance.

    Optimistic: the residual samples are correlated over ~10 samples (an impact response), while the
    covariance treats them as independent, so the true uncertainty is about sqrt(10) x larger. The
    correlations are what the data cannot tell apart (e.g. a tyre's stiffness against the rider's mass).
    """
    out: dict[str, float] = {}
    corr: dict[str, dict[str, float]] = {}
    if J.size == 0 or ng == 0:
        return out, corr
    dof = max(1, len(res) - J.shape[1])
    s2 = float(np.sum(res**2)) / dof
    try:
        cov = np.linalg.pinv(J.T @ J) * s2
    except np.linalg.LinAlgError:  # pragma: no cover
        return out, corr
    for i, (n, pp, lg) in enumerate(zip(names, params, logp)):
        su = float(np.sqrt(max(cov[i, i], 0.0)))
        out[n] = p[n] * su * LOG_UNIT if lg else su * (pp.scale if pp.scale > 0 else pp.hi - pp.lo)
    d = np.sqrt(np.maximum(np.diag(cov)[:ng], 1e-300))
    for i, a in enumerate(names):
        corr[a] = {b: float(np.clip(cov[i, j] / (d[i] * d[j]), -1.0, 1.0)) for j, b in enumerate(names)}
    return out, corr
