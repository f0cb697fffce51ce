"""Frequency-domain recalibration and candidate fits on the profile-independent descriptor.

The unknowns are the baseline's factors (diagnosis/params.py, same bounds as the time-domain
recalibration), an effect's own parameters, and each run's actual speed, which the descriptor
sees through the wheelbase delay ``wheelbase / v`` between the front and rear inputs (a run on a
road nobody measured has no start offset to fit: nothing in the descriptor depends on where the
road began). Residual: every run's weighted leave-one-channel-out residual samples
(:meth:`RunSpectra.residual`), so the cost is the sum of the runs' squared NRMSEs. One evaluation
is one core frequency response per run (~1 ms for ~600 bins) and a few FFTs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ... import _core
from ...errors import EscooterError
from ..align import Variant
from ..effects import Effect, build_with
from ..nrmse import rms_nrmse
from ..params import Param
from ..rules import DEFAULT_RULES, SpectralRules
from .descriptors import RunSpectra, mode_factor
from .transfer import AxleResponses, axle_responses

#: Parameters are fitted as log(p / p0) / LOG_UNIT, speeds in per cent of nominal.
LOG_UNIT = 0.1
SPEED_UNIT = 0.01
#: Forward-difference step in encoded units (0.01 % of a parameter): the descriptor is smooth.
STEP = 1e-3


@dataclass
class SpectralFit:
    params: dict[str, float]
    sigma: dict[str, float]
    speeds: dict[str, float]
    """Each run's fitted actual speed, m/s."""
    nrmse: dict[str, dict[str, float]]
    cost: float
    n_eval: int = 0
    fitted: list[str] = field(default_factory=list)

    def mean_nrmse(self, runs: Sequence[str] | None = None) -> float:
        return rms_nrmse(self.nrmse, runs)


class Problem:
    """A model family (baseline + effects) against a set of prepared runs.

    Each model's front-only and rear-only responses are computed once per run (two core calls)
    and kept for the last few models, with its modes (the pole-replacing factor of the
    cross-relations): a run's speed is then a phase factor (:class:`AxleResponses`), so speed
    scans and the speed columns of the Jacobian cost no core call.
    """

    CACHE = 8

    def __init__(
        self,
        model,
        effects: Sequence[Effect],
        base_params: Sequence[Param],
        spectra: dict[str, RunSpectra],
        rules: SpectralRules = DEFAULT_RULES.spectral,
    ):
        self.build = build_with(model, list(effects))
        self.params = list(base_params) + [q for e in effects for q in e.params]
        self.spectra = spectra
        self.rules = rules
        self.n_eval = 0
        self.n_core = 0
        self._cache: dict[tuple, tuple[dict[str, AxleResponses], dict[str, np.ndarray]]] = {}

    def variant(self, p: dict[str, float]) -> Variant:
        return self.build(p)

    def _model(
        self, variant: Variant, model_json: str | None = None
    ) -> tuple[dict[str, AxleResponses], dict[str, np.ndarray]]:
        js = model_json or variant.model.to_json()
        key = (js, variant.sensor, variant.advance_s)
        if key not in self._cache:
            if len(self._cache) >= self.CACHE:
                self._cache.pop(next(iter(self._cache)))
            info = _core.model_info(js)
            modes = list(zip(info["mode_frequencies_hz"], info["mode_damping_ratios"]))
            axles, factors = {}, {}
            for rid, S in self.spectra.items():
                f = S.f_hz
                axles[rid] = axle_responses(variant, f, S.channels, S.fs, js)
                factors[rid] = mode_factor(modes, f, self.rules.pole_damping)
                self.n_core += 2
            self._cache[key] = (axles, factors)
        return self._cache[key]

    def response(
        self, variant: Variant, S: RunSpectra, speed: float, model_json: str | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(G: channels, F: tyre forces, R: the pole-replacing factor), all over ``S.f_hz``."""
        axles, factors = self._model(variant, model_json)
        G, F = axles[S.run_id].at(speed)
        return G, F, factors[S.run_id]

    def run_residual(self, variant: Variant, model_json: str, rid: str, speed: float) -> np.ndarray:
        self.n_eval += 1
        S = self.spectra[rid]
        G, _, R = self.response(variant, S, speed, model_json)
        return S.residual(G, R).ravel()

    def evaluate(
        self, p: dict[str, float], speeds: dict[str, float], runs: Sequence[str]
    ) -> tuple[dict[str, dict[str, float]], float]:
        """(NRMSE per run and channel, cost = half the sum of squared NRMSEs)."""
        v = self.variant(p)
        js = v.model.to_json()
        out = {}
        for rid in runs:
            S = self.spectra[rid]
            G, _, R = self.response(v, S, speeds[rid], js)
            out[rid] = S.nrmse(G, R)
        return out, 0.5 * float(sum(x * x for ch in out.values() for x in ch.values()))

    def safe_cost(self, p: dict[str, float], speeds: dict[str, float], runs: Sequence[str]) -> float:
        try:
            return self.evaluate(p, speeds, runs)[1]
        except (EscooterError, ArithmeticError, ValueError):
            return math.inf

    def scan_speeds(self, p: dict[str, float], speeds: dict[str, float], runs: Sequence[str]) -> dict[str, float]:
        """Each run's speed by a coarse scan over +-speed_half_range of nominal, refined by a parabola."""
        v = self.variant(p)
        js = v.model.to_json()
        out = dict(speeds)
        h = self.rules.speed_half_range
        grid = np.linspace(1 - h, 1 + h, self.rules.speed_scan_points)
        for rid in runs:
            S = self.spectra[rid]
            costs = np.array([float(np.sum(self.run_residual(v, js, rid, S.nominal_speed_mps * g) ** 2)) for g in grid])
            i = int(np.argmin(costs))
            g = grid[i]
            if 0 < i < len(grid) - 1:
                a, b, c = costs[i - 1], costs[i], costs[i + 1]
                d = a - 2 * b + c
                if d > 0:
                    g = grid[i] + 0.5 * (a - c) / d * (grid[1] - grid[0])
            out[rid] = S.nominal_speed_mps * float(g)
        return out


def _bounds(q: Param) -> tuple[float, float]:
    return math.log(q.lo / q.x0) / LOG_UNIT, math.log(q.hi / q.x0) / LOG_UNIT


def fit(
    problem: Problem,
    runs: Sequence[str],
    start: dict[str, float],
    speeds: dict[str, float],
    *,
    fit_params: bool = True,
    max_nfev: int | None = None,
) -> SpectralFit:
    """Bounded least squares (scipy trf) of the parameters and the runs' speeds, from ``start``.

    ``fit_params=False`` fits only the speeds (the held-out validation: a model frozen, its run's
    speed unknown). The Jacobian is forward differences, a speed's column evaluating only its run.
    """
    rules = problem.rules
    params = problem.params if fit_params else []
    names = [q.name for q in params]
    runs = list(runs)
    nominal = {r: problem.spectra[r].nominal_speed_mps for r in runs}
    h = rules.speed_half_range / SPEED_UNIT
    lo = [_bounds(q)[0] for q in params] + [-h] * len(runs)
    hi = [_bounds(q)[1] for q in params] + [h] * len(runs)
    fixed = dict(start)

    def decode(u: np.ndarray) -> tuple[dict[str, float], dict[str, float]]:
        p = dict(fixed)
        for q, x in zip(params, u):
            p[q.name] = q.x0 * math.exp(LOG_UNIT * x)
        sp = {r: nominal[r] * (1 + SPEED_UNIT * x) for r, x in zip(runs, u[len(params) :])}
        return p, sp

    u0 = np.array(
        [math.log(max(min(start.get(q.name, q.x0), q.hi), q.lo) / q.x0) / LOG_UNIT for q in params]
        + [(speeds[r] / nominal[r] - 1) / SPEED_UNIT for r in runs],
        dtype=float,
    )
    u0 = np.clip(u0, np.array(lo) + 1e-9, np.array(hi) - 1e-9)
    sizes = {}
    bad = None

    def per_run(p: dict[str, float], sp: dict[str, float], which: Sequence[str]) -> dict[str, np.ndarray]:
        v = problem.variant(p)
        js = v.model.to_json()
        return {r: problem.run_residual(v, js, r, sp[r]) for r in which}

    def fun(u: np.ndarray) -> np.ndarray:
        nonlocal bad
        p, sp = decode(u)
        try:
            parts = per_run(p, sp, runs)
        except (EscooterError, ArithmeticError, ValueError):
            # A parameter combination the core refuses: a large, flat residual steers the fit away.
            if bad is None:
                bad = np.full(sum(sizes.values()) or 1, 10.0)
            return bad
        for r in runs:
            sizes[r] = parts[r].size
        return np.concatenate([parts[r] for r in runs])

    def jac(u: np.ndarray) -> np.ndarray:
        f0 = fun(u)
        J = np.zeros((f0.size, u.size))
        offs = np.cumsum([0] + [sizes[r] for r in runs])
        for j in range(u.size):
            du = STEP if u[j] + STEP <= hi[j] else -STEP
            uj = u.copy()
            uj[j] += du
            if j < len(params):
                J[:, j] = (fun(uj) - f0) / du
            else:
                k = j - len(params)
                p, sp = decode(uj)
                try:
                    part = per_run(p, sp, [runs[k]])[runs[k]]
                except (EscooterError, ArithmeticError, ValueError):
                    continue
                J[offs[k] : offs[k + 1], j] = (part - f0[offs[k] : offs[k + 1]]) / du
        return J

    u, r, J = levenberg_marquardt(fun, jac, u0, np.array(lo), np.array(hi), max_iter=max_nfev or rules.max_iter)
    p, sp = decode(u)
    nrmse, cost = problem.evaluate(p, sp, runs)
    sigma = _sigma(r, J, params, runs, problem, p)
    return SpectralFit(p, sigma, sp, nrmse, cost, problem.n_eval, names)


def levenberg_marquardt(
    fun, jac, u0: np.ndarray, lo: np.ndarray, hi: np.ndarray, *, max_iter: int = 15, tol: float = 1e-6
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bounded Levenberg-Marquardt on the normal equations: (u, residual, Jacobian at u).

    A few parameters and thousands of residual samples: J^T J is tiny, where scipy's trust-region
    solvers factor the whole tall Jacobian every iteration (an SVD that threaded BLAS on a shared,
    loaded machine makes far slower). Variables at a bound whose gradient pushes outwards are
    held there for the step; the step is clipped into the box.
    """
    u = np.clip(np.asarray(u0, dtype=float), lo, hi)
    r = fun(u)
    cost = 0.5 * float(r @ r)
    lam = 1e-3
    J = jac(u)
    for _ in range(max_iter):
        g = J.T @ r
        A = J.T @ J
        free = ~(((u <= lo + 1e-12) & (g > 0)) | ((u >= hi - 1e-12) & (g < 0)))
        if not free.any():
            break
        improved = False
        while lam < 1e10:
            Af = A[np.ix_(free, free)]
            d = np.diag(Af).copy()
            step = np.zeros_like(u)
            try:
                step[free] = np.linalg.solve(Af + lam * np.diag(np.maximum(d, 1e-12 * max(1.0, d.max()))), -g[free])
            except np.linalg.LinAlgError:
                lam *= 10
                continue
            un = np.clip(u + step, lo, hi)
            rn = fun(un)
            cn = 0.5 * float(rn @ rn)
            if cn < cost:
                rel = (cost - cn) / max(cost, 1e-300)
                u, r, cost = un, rn, cn
                lam = max(lam / 3, 1e-9)
                improved = True
                break
            lam *= 4
        if not improved:
            break
        J = jac(u)
        if rel < tol or float(np.max(np.abs(step))) < 1e-6:
            break
    return u, r, J


def _sigma(
    res: np.ndarray,
    Jfull: np.ndarray,
    params: Sequence[Param],
    runs: Sequence[str],
    problem: Problem,
    p: dict[str, float],
) -> dict[str, float]:
    """Gauss-Newton 1 sigma of the parameters, with the band-limited residual's independent samples counted.

    A band of width B over T kept seconds carries 2 B T independent samples per channel; the
    decimated residual oversamples that, so the variance is RSS / (n_eff - k) (J^T J)^-1.
    """
    if not params:
        return {}
    J = Jfull[:, : len(params)]
    rss = float(np.sum(res**2))
    n_eff = 0.0
    for r in runs:
        S = problem.spectra[r]
        t0, t1 = S.kept_s
        n_eff += len(S.channels) * 2 * (S.band_hz[1] - S.band_hz[0]) * (t1 - t0)
    try:
        cov = np.linalg.pinv(J.T @ J) * rss / max(1.0, n_eff - len(params))
    except np.linalg.LinAlgError:
        return {}
    return {q.name: float(p[q.name] * LOG_UNIT * math.sqrt(max(cov[i, i], 0.0))) for i, q in enumerate(params)}


def best_start(
    problem: Problem, starts: Sequence[dict[str, float]], speeds: dict[str, float], runs: Sequence[str]
) -> tuple[dict[str, float], float]:
    """The start with the lowest cost at the given speeds."""
    costs = [problem.safe_cost(s, speeds, runs) for s in starts]
    i = int(np.argmin(costs))
    return dict(starts[i]), costs[i]


def fit_from_starts(
    problem: Problem, starts: Sequence[dict[str, float]], speeds: dict[str, float], runs: Sequence[str]
) -> SpectralFit:
    """Best start, each run's speed re-scanned for it, then the local fit of parameters and speeds."""
    p, _ = best_start(problem, starts, speeds, runs)
    sp = problem.scan_speeds(p, speeds, runs)
    f = fit(problem, runs, p, sp)
    # A fit that moved the model far can move the delay's best basin: scan once more, keep the better.
    sp2 = problem.scan_speeds(f.params, f.speeds, runs)
    if any(abs(sp2[r] / f.speeds[r] - 1) > 0.004 for r in runs):
        f2 = fit(problem, runs, f.params, sp2)
        if f2.cost < f.cost:
            f = f2
    return f


def validate(
    problem: Problem, p: dict[str, float], speeds: dict[str, float], held: Sequence[str]
) -> dict[str, dict[str, float]]:
    """Held-out runs under a frozen model: only each run's own speed (unknown for every run) is fitted."""
    out = {}
    for r in held:
        sp = problem.scan_speeds(p, speeds, [r])
        out.update(fit(problem, [r], p, sp, fit_params=False).nrmse)
    return out


def model_terms(
    variant: Variant, S: RunSpectra, speed_mps: float, rules: SpectralRules = DEFAULT_RULES.spectral
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(G, F, R) of one variant for one run, without a :class:`Problem` (one-off evaluations, tests)."""
    js = variant.model.to_json()
    info = _core.model_info(js)
    R = mode_factor(list(zip(info["mode_frequencies_hz"], info["mode_damping_ratios"])), S.f_hz, rules.pole_damping)
    G, F = axle_responses(variant, S.f_hz, S.channels, S.fs, js).at(speed_mps)
    return G, F, R
