"""Constrained design optimisation, a Pareto front, and the optimum re-evaluated against the reference.

**Optimiser.** ``scipy.optimize.differential_evolution`` (a maintained global, derivative-free
optimiser) over the parameters' bounds, with every constraint as a ``NonlinearConstraint`` and
discrete parameters (``pressure_bar`` levels) as integer variables (its ``integrality``). Each
generation is evaluated in one batch (``vectorized=True``), i.e. one call of the engine for the
whole population. A point whose model cannot be built (e.g. a negative frame inertia) is
infeasible (a validity constraint), never a crash. The DE optimum is then polished over the
continuous parameters by COBYLA (derivative-free, constrained) and the polish kept only if it is
feasible and better.

**Noise.** With method ``mc`` the objective is the mean over the same R roads at every point
(common random numbers): a deterministic function of the design (sample-average approximation),
so the optimiser is not chasing road noise. Its minimum is optimistically biased for those roads
(the optimiser's curse), so the optimum and the reference design are **re-evaluated** by Monte
Carlo of the model itself on ``reevaluate.n_realisations`` *other* roads (realisation indices after
those used by the optimisation), both on the same roads (common random numbers): the improvement
``100 (a_ref − a_opt) / a_ref`` is computed per road and reported with its 95 % t interval.
With method ``spectral`` / ``linearised`` the re-evaluation also checks the linearisation: it is
the model itself (unilateral contact, its tyre law) that is simulated.

**Pareto front** (two objectives, e.g. comfort against road holding) by the ε-constraint method:
minimise f1 subject to f2 <= ε for ``points`` values of ε from f2 at f1's optimum down to f2's own
minimum (plus the problem's constraints); each front point is a DE run warm-started from the
previous one's population, and is re-evaluated like the optimum. The non-dominated feasible points
among everything evaluated are reported too (``explored``).
"""

from __future__ import annotations

import dataclasses
import logging
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..sweep.design import apply_factors
from ..sweep.stats import summarise
from .evaluate import ModelEvaluator, describe, evaluate_points
from .problem import Problem, Target, quantity
from .space import ParameterSpace
from .spec import Study

__all__ = ["OptimiseResult", "optimise", "pareto_mask"]

log = logging.getLogger(__name__)


def pareto_mask(f: np.ndarray) -> np.ndarray:
    """Rows of ``f`` (n, 2), both minimised, that no other row dominates (NaN rows never are)."""
    f = np.asarray(f, dtype=float)
    ok = np.all(np.isfinite(f), axis=1)
    mask = np.zeros(len(f), bool)
    idx = np.flatnonzero(ok)
    order = idx[np.lexsort((f[idx, 1], f[idx, 0]))]
    best = np.inf
    for i in order:
        if f[i, 1] < best:
            mask[i] = True
            best = f[i, 1]
    return mask


class _Cache:
    """Evaluates design points once each (in batches) and remembers target outputs, static quantities and validity."""

    def __init__(
        self,
        evaluator: Any,
        study: Study,
        problem: Problem,
        space: ParameterSpace,
        *,
        batch_points: int,
        client: Any,
        n_threads: int | None,
    ):
        self.evaluator, self.study, self.problem, self.space = evaluator, study, problem, space
        self.batch_points, self.client, self.n_threads = batch_points, client, n_threads
        self.targets = problem.targets
        self.quantities = [c.quantity for c in problem.constraints if c.quantity is not None]
        self.store: dict[bytes, tuple[np.ndarray, np.ndarray, bool]] = {}
        self.order: list[np.ndarray] = []
        self.liftoff_max = 0.0
        self.notes: dict[str, Any] = {}

    def _index(self, t: Target) -> tuple[int, int]:
        return self.evaluator.labels.index(t.speed), self.evaluator.outputs.index(t.output)

    def rows(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        values = np.asarray(values, dtype=float).reshape(-1, self.space.dimension)
        keys = [np.ascontiguousarray(r).tobytes() for r in values]
        todo = [i for i, k in enumerate(keys) if k not in self.store]
        todo = list(dict.fromkeys(todo))
        if todo:
            uniq = {keys[i]: i for i in todo}
            rows = values[list(uniq.values())]
            ev = evaluate_points(
                self.evaluator,
                rows,
                batch_points=self.batch_points,
                client=self.client,
                n_threads=self.n_threads,
                fail_fast=False,
            )
            if ev.liftoff is not None and np.isfinite(ev.liftoff).any():
                self.liftoff_max = max(self.liftoff_max, float(np.nanmax(ev.liftoff)))
            if not self.notes:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    self.notes = describe(self.evaluator, ev)
            for j, (k, row) in enumerate(zip(uniq, rows)):
                tv = np.array([ev.values[j, c, o] for c, o in map(self._index, self.targets)])
                valid = ev.errors[j] is None and bool(np.all(np.isfinite(tv)))
                qv = np.full(len(self.quantities), np.nan)
                if valid and self.quantities:
                    model = apply_factors(self.study.base, self.space.point(row))
                    qv = np.array([quantity(model, q) for q in self.quantities])
                self.store[k] = (tv, qv, valid)
                self.order.append(np.asarray(row, dtype=float))
        out = [self.store[k] for k in keys]
        tv = np.array([o[0] for o in out]).reshape(len(out), len(self.targets))
        qv = np.array([o[1] for o in out]).reshape(len(out), len(self.quantities))
        return tv, qv, np.array([o[2] for o in out], dtype=bool)

    def target(self, t: Target, tv: np.ndarray) -> np.ndarray:
        return tv[:, self.targets.index(t)]

    def history(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        X = np.array(self.order).reshape(len(self.order), self.space.dimension)
        return (X, *self.rows(X))


@dataclass
class OptimiseResult:
    """The optimum, its re-evaluation against the reference, the Pareto front and what was explored."""

    names: tuple[str, ...]
    problem: Problem
    optimum: dict[str, float]
    reference: dict[str, float]
    objective_value: float
    feasible: bool
    constraint_values: dict[str, float]
    optimiser: dict[str, Any]
    reevaluation: Any  # pandas DataFrame
    history: Any  # pandas DataFrame
    response: Any  # pandas DataFrame: 1-D cuts through the optimum
    notes: dict[str, Any]
    elapsed_s: float
    pareto: Any = None  # pandas DataFrame
    explored_front: Any = None  # pandas DataFrame
    timings_s: dict[str, float] = field(default_factory=dict)

    def improvement(self, target: Target | None = None) -> dict[str, Any]:
        """The re-evaluated improvement of the optimum over the reference at a target (default the objective)."""
        t = target or self.problem.objective
        df = self.reevaluation
        row = df[(df.design == "optimum") & (df.output == t.output) & (df.speed == t.speed)].iloc[0]
        return {
            k: float(row[k])
            for k in (
                "mean",
                "ci95_lo",
                "ci95_hi",
                "reference_mean",
                "reference_ci95_lo",
                "reference_ci95_hi",
                "improvement_pct",
                "improvement_ci95_lo",
                "improvement_ci95_hi",
            )
        }

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "analysis": "optimise",
            "objective": dataclasses.asdict(self.problem.objective),
            "constraints": [c.label for c in self.problem.constraints],
            "parameters": list(self.names),
            "optimum": self.optimum,
            "reference": self.reference,
            "objective_value": self.objective_value,
            "feasible": self.feasible,
            "constraint_values": self.constraint_values,
            "optimiser": self.optimiser,
            "improvement": self.improvement(),
            "reevaluation": self.reevaluation.to_dict(orient="records"),
            "notes": self.notes,
            "elapsed_s": self.elapsed_s,
            "timings_s": self.timings_s,
        }
        if self.pareto is not None:
            doc["pareto"] = self.pareto.to_dict(orient="records")
        return doc


def _variables(space: ParameterSpace) -> tuple[list[tuple[float, float]], np.ndarray]:
    """DE bounds per parameter (level index for a discrete one) and which are integers."""
    bounds, integ = [], []
    for p in space.parameters:
        if p.levels is not None:
            bounds.append((0.0, float(len(p.levels) - 1)))
            integ.append(True)
        else:
            bounds.append((float(p.low), float(p.high)))
            integ.append(False)
    return bounds, np.array(integ)


def _to_values(space: ParameterSpace, x: np.ndarray) -> np.ndarray:
    """DE variables (S, D) -> parameter values (S, D)."""
    x = np.atleast_2d(np.asarray(x, dtype=float)).copy()
    for j, p in enumerate(space.parameters):
        if p.levels is not None:
            idx = np.clip(np.rint(x[:, j]).astype(int), 0, len(p.levels) - 1)
            x[:, j] = np.asarray(p.levels, dtype=float)[idx]
    return x


def _minimise(
    cache: _Cache, problem: Problem, objective: Target, extra: tuple[Target, float] | None, *, init: Any, seed: int
) -> tuple[np.ndarray, Any]:
    """One constrained DE run (+ COBYLA polish): the best design's values and scipy's result."""
    from scipy.optimize import NonlinearConstraint, differential_evolution, minimize

    space = cache.space
    bounds, integ = _variables(space)
    cons = list(problem.constraints)
    lows = np.array([-np.inf if c.low is None else c.low for c in cons] + ([-np.inf] if extra else []) + [-np.inf])
    highs = np.array([np.inf if c.high is None else c.high for c in cons] + ([extra[1]] if extra else []) + [0.0])

    def constraint_values(x: np.ndarray) -> np.ndarray:
        single = np.ndim(x) == 1
        X = _to_values(space, np.asarray(x).T if not single else x)
        tv, qv, valid = cache.rows(X)
        cols = []
        qi = 0
        for c in cons:
            if c.target is not None:
                v = cache.target(c.target, tv)
            else:
                v = qv[:, qi]
                qi += 1
            # An invalid point is caught by the validity constraint; keep its other values inside their bounds.
            cols.append(np.where(valid, v, c.low if c.low is not None else (c.high if c.high is not None else 0.0)))
        if extra is not None:
            cols.append(np.where(valid, cache.target(extra[0], tv), extra[1]))
        cols.append(np.where(valid, 0.0, 1.0))
        out = np.array(cols)
        return out[:, 0] if single else out

    def f(x: np.ndarray) -> np.ndarray:
        single = np.ndim(x) == 1
        X = _to_values(space, np.asarray(x).T if not single else x)
        tv, _qv, valid = cache.rows(X)
        v = np.where(valid, cache.target(objective, tv), np.inf)
        return v[0] if single else v

    s = problem.optimiser
    nlc = NonlinearConstraint(constraint_values, lows, highs)
    with warnings.catch_warnings():
        # DE warns when no feasible point is found yet; feasibility is reported in the result.
        warnings.simplefilter("ignore", UserWarning)
        res = differential_evolution(
            f,
            bounds,
            constraints=[nlc],
            integrality=integ if integ.any() else None,
            vectorized=True,
            updating="deferred",
            popsize=int(s.popsize),
            maxiter=int(s.maxiter),
            tol=float(s.tol),
            rng=int(seed),
            polish=False,
            init=init,
        )
    best = np.asarray(res.x, dtype=float)
    if s.polish and not integ.all():
        free = ~integ
        lo = np.array([b[0] for b in bounds])[free]
        hi = np.array([b[1] for b in bounds])[free]

        def sub(z: np.ndarray) -> np.ndarray:
            # COBYLA may step outside the bounds; the design never does.
            x = best.copy()
            x[free] = np.clip(z, lo, hi)
            return x

        cob_cons = [
            {"type": "ineq", "fun": (lambda z, k=k: highs[k] - constraint_values(sub(z))[k])}
            for k in range(len(highs))
            if np.isfinite(highs[k])
        ]
        cob_cons += [
            {"type": "ineq", "fun": (lambda z, k=k: constraint_values(sub(z))[k] - lows[k])}
            for k in range(len(lows))
            if np.isfinite(lows[k])
        ]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pol = minimize(
                lambda z: float(f(sub(z))),
                best[free],
                method="COBYLA",
                constraints=cob_cons,
                bounds=list(zip(lo, hi)),
                options={"maxiter": 40 * int(free.sum()), "rhobeg": 0.05 * float(np.min(hi - lo))},
            )
        cand = sub(pol.x)
        cv = constraint_values(cand)
        if np.all(cv >= lows - 1e-12) and np.all(cv <= highs + 1e-12) and f(cand) < f(best):
            best = cand
    return best, res


def optimise(
    study: Study,
    problem: Problem,
    *,
    client: Any = None,
    n_threads: int | None = None,
    progress: Callable[[str], None] | None = None,
    response_points: int = 9,
) -> OptimiseResult:
    """Minimise ``problem.objective`` over ``study.space`` under the constraints (module docstring)."""
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    evaluator = ModelEvaluator(study)
    space = study.space
    cache = _Cache(
        evaluator, study, problem, space, batch_points=study.batch_points, client=client, n_threads=n_threads
    )
    say = progress or (lambda _msg: None)
    # The reference design (the base model's own values) is re-evaluated at the end: check it first.
    reference = _reference_design(study)
    say(f"optimising {problem.objective.label} over {space.dimension} parameters (method {study.method})")
    x_opt, res = _minimise(cache, problem, problem.objective, None, init="latinhypercube", seed=problem.optimiser.seed)
    timings["optimise_s"] = time.perf_counter() - t0
    opt_values = _to_values(space, x_opt)[0]
    tv, qv, valid = cache.rows(opt_values)
    cons_values, feasible = _constraints_at(cache, problem, tv, qv, bool(valid[0]))
    if not feasible:
        log.warning(
            "the optimiser found no design that satisfies every constraint; the result is the least infeasible one"
        )
    optimum = space.point(opt_values)

    front_rows: list[np.ndarray] = []
    if problem.pareto is not None:
        t1 = time.perf_counter()
        front_rows = _pareto_designs(cache, problem, problem.pareto, x_opt, res, say)
        timings["pareto_s"] = time.perf_counter() - t1

    # Re-evaluation: Monte Carlo of the model itself on roads the optimisation did not use.
    t2 = time.perf_counter()
    offset = study.realisation_offset + (study.n_realisations if study.method == "mc" else 0)
    mc_study = dataclasses.replace(
        study, method="mc", n_realisations=int(problem.reevaluate.n_realisations), realisation_offset=int(offset)
    )
    mc_eval = ModelEvaluator(mc_study)
    designs = [("reference", np.array([reference[n] for n in space.names])), ("optimum", opt_values)] + [
        (f"pareto_{i}", r) for i, r in enumerate(front_rows)
    ]
    say(
        f"re-evaluating {len(designs)} designs by Monte Carlo ({mc_study.n_realisations} roads, indices "
        f"{offset}..{offset + mc_study.n_realisations - 1}, common to all)"
    )
    reeval = _reevaluate(mc_eval, problem, designs, client=client, n_threads=n_threads)
    timings["reevaluate_s"] = time.perf_counter() - t2
    pareto_df = None if problem.pareto is None else _pareto_table(cache, problem.pareto, front_rows, reeval)

    # 1-D response through the optimum along each parameter.
    t3 = time.perf_counter()
    response = _response(cache, opt_values, response_points)
    timings["response_s"] = time.perf_counter() - t3

    X, tvh, qvh, validh = cache.history()
    hist = _history_table(cache, X, tvh, qvh, validh)
    explored = None
    if problem.pareto is not None:
        explored = _explored_front(cache, problem, problem.pareto, hist, tvh, qvh, validh)

    notes = dict(cache.notes)
    if study.method != "mc":
        notes["liftoff_probability_max_explored"] = cache.liftoff_max
    notes["reevaluation"] = (
        f"Monte Carlo of the model itself, {mc_study.n_realisations} roads (seed {study.seed}, indices "
        f"{offset}..{offset + mc_study.n_realisations - 1}), the same for every design"
    )
    info = {
        "method": "scipy.optimize.differential_evolution + COBYLA polish",
        "nfev": int(cache_len(cache)),
        "nit": int(res.nit),
        "message": str(res.message),
        "maxiter": problem.optimiser.maxiter,
        "popsize": problem.optimiser.popsize,
        "seed": problem.optimiser.seed,
    }
    return OptimiseResult(
        space.names,
        problem,
        optimum,
        reference,
        float(cache.target(problem.objective, tv)[0]),
        feasible,
        cons_values,
        info,
        reeval,
        hist,
        response,
        notes,
        time.perf_counter() - t0,
        pareto_df,
        explored,
        timings,
    )


def _reference_design(study: Study) -> dict[str, float]:
    """The base model's own parameter values; an error where it has none for a parameter."""
    reference = study.space.reference(study.base)
    bad_ref = [n for n, v in reference.items() if not np.isfinite(v)]
    if bad_ref:
        raise ParameterError(
            f"the base model has no value for parameter(s) {bad_ref}: the reference design is undefined",
            "parameters",
            repr(bad_ref),
            "parameters the base model has",
        )
    return reference


def _constraints_at(
    cache: _Cache, problem: Problem, tv: np.ndarray, qv: np.ndarray, valid: bool
) -> tuple[dict[str, float], bool]:
    """Each constraint's value at one design (rows ``tv``, ``qv``) and whether the design meets them all."""
    cons_values: dict[str, float] = {}
    qi = 0
    feasible = valid
    for c in problem.constraints:
        v = float(cache.target(c.target, tv)[0]) if c.target is not None else float(qv[0, qi])
        if c.target is None:
            qi += 1
        cons_values[c.label] = v
        feasible &= (c.low is None or v >= c.low - 1e-12) and (c.high is None or v <= c.high + 1e-12)
    return cons_values, feasible


def _pareto_designs(
    cache: _Cache,
    problem: Problem,
    pareto: tuple[Target, Target],
    x_opt: np.ndarray,
    res: Any,
    say: Callable[[str], None],
) -> list[np.ndarray]:
    """The designs of the Pareto front: each objective's minimum and ε-constraint points between them."""
    space = cache.space
    f1, f2 = pareto
    say(f"Pareto front of {f1.label} against {f2.label}: {problem.pareto_points} points")
    a, res_a = (
        (x_opt, res)
        if f1 == problem.objective
        else _minimise(cache, problem, f1, None, init="latinhypercube", seed=problem.optimiser.seed)
    )
    b, _res_b = _minimise(cache, problem, f2, None, init="latinhypercube", seed=problem.optimiser.seed + 1)
    ta, _, _ = cache.rows(_to_values(space, a))
    tb, _, _ = cache.rows(_to_values(space, b))
    e_hi, e_lo = float(cache.target(f2, ta)[0]), float(cache.target(f2, tb)[0])
    front_rows = [_to_values(space, a)[0]]
    init: Any = getattr(res_a, "population", "latinhypercube")
    for k, eps in enumerate(np.linspace(e_hi, e_lo, problem.pareto_points)[1:-1]):
        xk, rk = _minimise(cache, problem, f1, (f2, float(eps)), init=init, seed=problem.optimiser.seed + 2 + k)
        front_rows.append(_to_values(space, xk)[0])
        init = getattr(rk, "population", "latinhypercube")
    front_rows.append(_to_values(space, b)[0])
    return front_rows


def _reevaluate(
    mc_eval: ModelEvaluator,
    problem: Problem,
    designs: list[tuple[str, np.ndarray]],
    *,
    client: Any,
    n_threads: int | None,
) -> Any:
    """Monte Carlo of every design on ``mc_study``'s roads: a table of each target against the reference."""
    import pandas as pd

    ev = evaluate_points(
        mc_eval,
        np.array([d[1] for d in designs]),
        batch_points=len(designs),
        client=client,
        n_threads=n_threads,
        fail_fast=False,
    )
    names = mc_eval.study.space.names
    rows = []
    for i, (name, vals) in enumerate(designs):
        for t in problem.targets:
            c, o = mc_eval.labels.index(t.speed), mc_eval.outputs.index(t.output)
            runs = ev.runs[i, c, o]
            ref = ev.runs[0, c, o]
            s = summarise(runs)
            sr = summarise(ref)
            with np.errstate(invalid="ignore", divide="ignore"):
                imp = summarise(100.0 * (ref - runs) / ref)
                diff = summarise(runs - ref)
            rows.append(
                {
                    "design": name,
                    "output": t.output,
                    "speed": t.speed,
                    "mean": float(s["mean"]),
                    "ci95_lo": float(s["ci95_lo"]),
                    "ci95_hi": float(s["ci95_hi"]),
                    "reference_mean": float(sr["mean"]),
                    "reference_ci95_lo": float(sr["ci95_lo"]),
                    "reference_ci95_hi": float(sr["ci95_hi"]),
                    "difference": float(diff["mean"]),
                    "difference_ci95_lo": float(diff["ci95_lo"]),
                    "difference_ci95_hi": float(diff["ci95_hi"]),
                    "improvement_pct": float(imp["mean"]),
                    "improvement_ci95_lo": float(imp["ci95_lo"]),
                    "improvement_ci95_hi": float(imp["ci95_hi"]),
                    "n_realisations": int(s["n"]),
                    "error": ev.errors[i],
                    **{n: float(v) for n, v in zip(names, vals)},
                }
            )
    return pd.DataFrame(rows)


def _pareto_table(cache: _Cache, pareto: tuple[Target, Target], front_rows: list[np.ndarray], reeval: Any) -> Any:
    """The Pareto front: each point's two objectives as optimised and by Monte Carlo, and its design."""
    import pandas as pd

    space = cache.space
    f1, f2 = pareto
    tvf, _, _ = cache.rows(np.array(front_rows))
    prow = []
    for i, r in enumerate(front_rows):
        mc1 = reeval[(reeval.design == f"pareto_{i}") & (reeval.output == f1.output) & (reeval.speed == f1.speed)].iloc[
            0
        ]
        mc2 = reeval[(reeval.design == f"pareto_{i}") & (reeval.output == f2.output) & (reeval.speed == f2.speed)].iloc[
            0
        ]
        prow.append(
            {
                "point": i,
                "f1": float(cache.target(f1, tvf)[i]),
                "f2": float(cache.target(f2, tvf)[i]),
                "f1_mc_mean": float(mc1["mean"]),
                "f1_mc_ci95_lo": float(mc1.ci95_lo),
                "f1_mc_ci95_hi": float(mc1.ci95_hi),
                "f2_mc_mean": float(mc2["mean"]),
                "f2_mc_ci95_lo": float(mc2.ci95_lo),
                "f2_mc_ci95_hi": float(mc2.ci95_hi),
                **{n: float(v) for n, v in zip(space.names, r)},
            }
        )
    pareto_df = pd.DataFrame(prow)
    pareto_df.attrs.update({"f1": f1.label, "f2": f2.label})
    return pareto_df


def _response(cache: _Cache, opt_values: np.ndarray, response_points: int) -> Any:
    """The targets along each parameter through the optimum (its levels, or ``response_points`` between bounds)."""
    import pandas as pd

    cut_rows, cut_meta = [], []
    for j, p in enumerate(cache.space.parameters):
        grid = (
            np.asarray(p.levels, dtype=float)
            if p.levels is not None
            else np.linspace(p.low, p.high, int(response_points))
        )
        for g in grid:
            r = opt_values.copy()
            r[j] = g
            cut_rows.append(r)
            cut_meta.append((p.name, float(g)))
    tvc, _, validc = cache.rows(np.array(cut_rows))
    return pd.DataFrame(
        [
            {
                "parameter": n,
                "value": g,
                "valid": bool(validc[i]),
                **{t.label: float(tvc[i, k]) for k, t in enumerate(cache.targets)},
            }
            for i, (n, g) in enumerate(cut_meta)
        ]
    )


def _history_table(cache: _Cache, X: np.ndarray, tvh: np.ndarray, qvh: np.ndarray, validh: np.ndarray) -> Any:
    """Every design evaluated, with its targets, quantities and validity."""
    import pandas as pd

    hist = pd.DataFrame(X, columns=list(cache.space.names))
    for k, t in enumerate(cache.targets):
        hist[t.label] = tvh[:, k]
    for k, q in enumerate(cache.quantities):
        hist[q] = qvh[:, k]
    hist["valid"] = validh
    return hist


def _explored_front(
    cache: _Cache,
    problem: Problem,
    pareto: tuple[Target, Target],
    hist: Any,
    tvh: np.ndarray,
    qvh: np.ndarray,
    validh: np.ndarray,
) -> Any:
    """The non-dominated feasible designs among all those evaluated, by the first Pareto objective."""
    f1, f2 = pareto
    feas = validh.copy()
    qi = 0
    for c in problem.constraints:
        v = tvh[:, cache.targets.index(c.target)] if c.target is not None else qvh[:, qi]
        if c.target is None:
            qi += 1
        feas &= (np.nan_to_num(v, nan=np.inf) >= (-np.inf if c.low is None else c.low)) & (
            np.nan_to_num(v, nan=np.inf) <= (np.inf if c.high is None else c.high)
        )
    fpair = np.column_stack([tvh[:, cache.targets.index(f1)], tvh[:, cache.targets.index(f2)]])
    fpair[~feas] = np.nan
    return hist[pareto_mask(fpair)].sort_values(f1.label).reset_index(drop=True)


def cache_len(cache: _Cache) -> int:
    """Distinct designs evaluated."""
    return len(cache.store)
