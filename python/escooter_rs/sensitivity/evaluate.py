"""Evaluators: a matrix of parameter values in, every output at every condition out.

The analyses (:mod:`.sobol`, :mod:`.morris`, :mod:`.optimise`) only ever call
:func:`evaluate_points` with an evaluator, so the scooter model and the known-answer test
functions (:mod:`.functions`) go through the same code path: an evaluator is anything with
``outputs``, ``labels``, ``is_expectation``, ``fingerprint()`` and ``evaluate(values, n_threads)``
returning an :class:`Evaluation`.

:class:`ModelEvaluator` turns each row into a model with
:func:`escooter_rs.sweep.design.apply_factors` (the one place a factor value becomes a model) and
runs a batch of points in one call of the engine:

* method ``mc``: :func:`escooter_rs.sweep.engine.monte_carlo` with the study's seed and
  realisations ``offset .. offset + R − 1`` at every point and speed — **common random numbers**:
  realisation i is the same road everywhere, so a parameter that changes nothing changes no output
  (its Sobol indices are exactly 0), and differences between points are not road noise;
* ``spectral`` / ``linearised``: :func:`escooter_rs.sweep.spectral.spectral_a_w` and
  :func:`~escooter_rs.sweep.spectral.spectral_tire_forces` (expectations; milliseconds per point).
  ``spectral`` refuses a non-linear model; ``linearised`` records each wheel's Gaussian lift-off
  probability at every point so that the result can say how far the linearisation is from the model.

Batches run here or on Dask (:func:`escooter_rs.sweep.dask.run_batches`, the sweeps' executor):
a batch is a pure function of (evaluator, values, batch index), so the results are the same.
"""

from __future__ import annotations

import hashlib
import logging
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as check
from ..errors import ParameterError
from ..sweep import dask
from ..sweep.design import apply_factors
from ..sweep.engine import monte_carlo
from ..sweep.result import WHEELS
from ..sweep.spectral import (
    LIFTOFF_WARNING_PROBABILITY,
    SPECTRAL_ASSUMPTIONS,
    LinearisationWarning,
    nonlinearities,
    spectral_a_w,
    spectral_lines,
    spectral_tire_forces,
)
from .functions import eq13, ishigami
from .outputs import combine_over_speeds
from .spec import Study

__all__ = [
    "Evaluation",
    "ModelEvaluator",
    "FunctionEvaluator",
    "make_evaluator",
    "evaluate_points",
    "PointFailure",
    "describe",
]

log = logging.getLogger(__name__)


class PointFailure(ParameterError):
    """A sample point whose model cannot be built or run; names the point's parameter values."""


@dataclass
class Evaluation:
    """Outputs of n points: ``runs[point, condition, output, realisation]``.

    Conditions are the study's ``labels`` (each speed, then the speed-distribution aggregate).
    For an expectation (spectral path, a test function) there is one "realisation".
    ``liftoff[point, speed, wheel]``: the Gaussian probability that the tyre force falls below
    zero (spectral paths), else None. ``errors[point]``: why a point failed (its runs are NaN).
    """

    outputs: tuple[str, ...]
    labels: tuple[str, ...]
    runs: np.ndarray
    is_expectation: bool
    errors: list[str | None]
    liftoff: np.ndarray | None = None

    @property
    def values(self) -> np.ndarray:
        """The outputs (mean over realisations), shape (points, conditions, outputs)."""
        return self.runs.mean(axis=-1)

    @property
    def n_realisations(self) -> int:
        return int(self.runs.shape[-1])

    @staticmethod
    def concat(parts: Sequence[Evaluation]) -> Evaluation:
        first = parts[0]
        lift = None if first.liftoff is None else np.concatenate([p.liftoff for p in parts if p.liftoff is not None])
        return Evaluation(
            first.outputs,
            first.labels,
            np.concatenate([p.runs for p in parts]),
            first.is_expectation,
            [e for p in parts for e in p.errors],
            lift,
        )

    def first_failure(self) -> tuple[int, str] | None:
        for i, e in enumerate(self.errors):
            if e is not None:
                return i, e
        return None


class ModelEvaluator:
    """Evaluates the scooter model of a :class:`~.spec.Study` at rows of parameter values."""

    def __init__(self, study: Study):
        study.validate()
        self.study = study
        self.names = study.space.names
        self.outputs = tuple(o.name for o in study.outputs)
        self.labels = study.labels
        self.is_expectation = study.method != "mc"
        self.channels = tuple(dict.fromkeys(o.source for o in study.outputs if not o.is_holding)) or ("deck_az",)
        self.road_holding = any(o.is_holding for o in study.outputs)
        if study.method == "spectral":
            why = nonlinearities(study.base)
            if why:
                raise ParameterError(
                    "invalid parameter `study.method` = 'spectral': the spectral path is exact only for a linear "
                    f"model, and the base model is not: {'; '.join(why)}. Use method 'linearised' to study the "
                    "linearised model explicitly (the result then says what it assumes and how often a wheel would "
                    "leave the road), 'mc' for the model itself, or contact = \"bilateral\" with linear tyres",
                    "study.method",
                    "'spectral'",
                    "'mc', or 'linearised' for a non-linear model",
                )

    def fingerprint(self) -> str:
        return self.study.fingerprint()

    @property
    def n_realisations(self) -> int:
        return 1 if self.is_expectation else int(self.study.n_realisations)

    def models(self, values: np.ndarray) -> tuple[list[Any], list[str | None]]:
        """The model of every row (None where it cannot be built) and why not."""
        s = self.study
        models: list[Any] = []
        errors: list[str | None] = []
        for row in np.atleast_2d(values):
            point = dict(zip(self.names, map(float, row)))
            try:
                m = apply_factors(s.base, point)
                info = m.info()  # the core checks the assembled model (positive masses, stiffnesses, ...)
                if s.method == "mc":
                    limit = info.rk4_dt_limit_s
                    if not s.dt_s < limit:
                        raise ParameterError(
                            f"RK4 step dt_s = {s.dt_s:g} s is unstable for this model (limit {limit:.4g} s)",
                            "study.dt_s",
                            repr(s.dt_s),
                            f"< {limit:.4g} s",
                        )
                if s.method == "spectral" and nonlinearities(m):
                    raise ParameterError(
                        f"the model is not linear ({'; '.join(nonlinearities(m))})",
                        "study.method",
                        "'spectral'",
                        "a linear model",
                    )
            except ParameterError as e:
                models.append(None)
                errors.append(f"{_show(point)}: {e}")
                continue
            models.append(m)
            errors.append(None)
        return models, errors

    def evaluate(self, values: np.ndarray, n_threads: int | None = None) -> Evaluation:
        s = self.study
        values = np.atleast_2d(np.asarray(values, dtype=float))
        n, S, R = values.shape[0], len(s.speeds_kmh), self.n_realisations
        models, errors = self.models(values)
        per_speed = np.full((n, S, len(self.outputs), R), np.nan)
        liftoff = np.full((n, S, len(WHEELS)), np.nan) if self.is_expectation else None
        ok = [i for i, m in enumerate(models) if m is not None]
        if ok and self.is_expectation:
            for i in ok:
                self._spectral(models[i], per_speed[i], liftoff[i])  # type: ignore[index]
        elif ok:
            r = monte_carlo(
                [models[i] for i in ok],
                s.road,
                speeds_kmh=s.speeds_kmh,
                n_realisations=R,
                seed=int(s.seed),
                length_m=s.length_m,
                dt_s=s.dt_s,
                weighting=s.weighting,
                channels=self.channels,
                n_threads=n_threads,
                progress=False,
                realisation_offset=int(s.realisation_offset),
                settle_s=s.settle_s,
                road_holding=self.road_holding,
            )
            for k, o in enumerate(s.outputs):
                arr = (r.holding if o.is_holding else r.comfort)[o.source][o.figure]  # (points, speeds, R)
                per_speed[ok, :, k, :] = arr
            run_errors = np.array([e is not None for e in r.errors]).reshape(len(ok), S, R)
            for j, i in enumerate(ok):
                if run_errors[j].any():
                    first = next(e for e in r.errors[j * S * R : (j + 1) * S * R] if e is not None)
                    errors[i] = (
                        f"{_show(dict(zip(self.names, map(float, values[i]))))}: {int(run_errors[j].sum())} of "
                        f"{S * R} runs failed; first: {first}"
                    )
        runs = per_speed
        if s.weights is not None:
            durations = [s.length_m / check.kmh_to_mps(v) for v in s.speeds_kmh]
            agg = np.stack(
                [
                    combine_over_speeds(o.figure, np.moveaxis(per_speed[:, :, k, :], 1, -1), s.weights, durations)
                    for k, o in enumerate(s.outputs)
                ],
                axis=1,
            )
            runs = np.concatenate([per_speed, agg[:, None, :, :]], axis=1)
        return Evaluation(self.outputs, self.labels, runs, self.is_expectation, errors, liftoff)

    def _spectral(self, model: Any, out: np.ndarray, liftoff: np.ndarray) -> None:
        """Fill ``out[speed, output, 0]`` and ``liftoff[speed, wheel]`` for one model."""
        s = self.study
        need_forces = self.road_holding or s.method == "linearised"
        for j, v in enumerate(s.speeds_kmh):
            lines = spectral_lines(model, s.road, v)
            a_w = spectral_a_w(model, s.road, v, weighting=s.weighting, channels=self.channels, lines=lines)
            forces = spectral_tire_forces(model, s.road, v, lines=lines) if need_forces else None
            for k, o in enumerate(s.outputs):
                if o.is_holding:
                    t = forces[o.source]  # type: ignore[index]
                    out[j, k, 0] = t["dlc"] if o.figure == "dlc" else t["liftoff_probability"]
                else:
                    out[j, k, 0] = a_w[o.source]
            if forces is not None:
                liftoff[j] = [forces[w]["liftoff_probability"] for w in WHEELS]


class FunctionEvaluator:
    """A vectorised function of the parameter values as an evaluator (known-answer checks).

    ``fn(values (n, d), names) -> (n,)``, ``(n, outputs)`` or ``(n, outputs, realisations)``; with
    realisations the result is a Monte-Carlo estimate (mean over them) and gets an MC error."""

    def __init__(
        self,
        fn: Callable[[np.ndarray, Sequence[str]], np.ndarray],
        names: Sequence[str],
        outputs: Sequence[str] = ("f",),
        *,
        labels: Sequence[str] = ("all",),
        is_expectation: bool = True,
        key: str = "",
    ):
        self.fn = fn
        self.names = tuple(names)
        self.outputs = tuple(outputs)
        self.labels = tuple(labels)
        self.is_expectation = is_expectation
        self._key = key or getattr(fn, "__qualname__", repr(fn))

    def fingerprint(self) -> str:
        return hashlib.sha256(f"{self._key}|{self.names}|{self.outputs}".encode()).hexdigest()

    def evaluate(self, values: np.ndarray, n_threads: int | None = None) -> Evaluation:
        values = np.atleast_2d(np.asarray(values, dtype=float))
        y = np.asarray(self.fn(values, self.names), dtype=float)
        n = values.shape[0]
        if y.ndim == 1:
            y = y[:, None, None]
        elif y.ndim == 2:
            y = y[:, :, None]
        if y.shape[:2] != (n, len(self.outputs)):
            raise ParameterError(
                f"the function returned shape {y.shape} for {n} points and {len(self.outputs)} outputs",
                "fn",
                str(y.shape),
                f"({n}, {len(self.outputs)}[, R])",
            )
        runs = np.repeat(y[:, None, :, :], len(self.labels), axis=1)
        errors: list[str | None] = [
            None if np.all(np.isfinite(y[i])) else f"{_show(dict(zip(self.names, values[i])))}: non-finite value"
            for i in range(n)
        ]
        return Evaluation(self.outputs, self.labels, runs, self.is_expectation and y.shape[-1] == 1, errors)


def make_evaluator(study: Study) -> Any:
    """The evaluator a study names: the model, or a test function (``evaluator = "ishigami"``)."""
    if study.evaluator == "ishigami":
        study.validate()
        return FunctionEvaluator(ishigami, study.space.names, ("ishigami.f",), key="ishigami")
    if study.evaluator == "eq13":
        study.validate()
        return Eq13Evaluator(study)
    return ModelEvaluator(study)


class Eq13Evaluator(FunctionEvaluator):
    """Seed 001's eq. 13 at the study's speeds (and over its speed distribution, combined as a_w)."""

    def __init__(self, study: Study):
        self.study = study
        super().__init__(
            self._f, study.space.names, ("eq13.f",), labels=study.labels, key=f"eq13|{study.fingerprint()}"
        )

    def _f(self, values: np.ndarray, names: Sequence[str]) -> np.ndarray:
        return eq13(values, names, self.study.speeds_kmh, self.study.base)

    def evaluate(self, values: np.ndarray, n_threads: int | None = None) -> Evaluation:
        values = np.atleast_2d(np.asarray(values, dtype=float))
        per_speed = self._f(values, self.names)  # (n, speeds)
        runs = per_speed[:, :, None, None]
        if self.study.weights is not None:
            agg = combine_over_speeds("a_w_ms2", per_speed, self.study.weights, [1.0] * per_speed.shape[1])
            runs = np.concatenate([runs, agg[:, None, None, None]], axis=1)
        errors: list[str | None] = [
            None
            if np.all(np.isfinite(per_speed[i]))
            else f"{_show(dict(zip(self.names, values[i])))}: the frame's inertia about its CoG is negative"
            for i in range(len(values))
        ]
        return Evaluation(self.outputs, self.labels, runs, True, errors)


@dataclass(frozen=True)
class _Batches:
    """What a Dask worker needs: the evaluator, the values and the batch size (sent once)."""

    evaluator: Any
    values: np.ndarray
    batch_points: int

    def fingerprint(self) -> str:
        h = hashlib.sha256(self.evaluator.fingerprint().encode())
        h.update(np.ascontiguousarray(self.values).tobytes())
        return h.hexdigest()

    def batch(self, k: int) -> np.ndarray:
        return self.values[k * self.batch_points : (k + 1) * self.batch_points]


def _run_batch(plan: _Batches, k: int, n_threads: int | None) -> Evaluation:
    return plan.evaluator.evaluate(plan.batch(k), n_threads)


def evaluate_points(
    evaluator: Any,
    values: np.ndarray,
    *,
    batch_points: int = 256,
    client: Any = None,
    n_threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    fail_fast: bool = True,
) -> Evaluation:
    """Evaluate every row of ``values`` (n, d) in batches, here or on a Dask ``client``.

    ``fail_fast``: a point that cannot be built or run is a :class:`PointFailure` naming its values
    (a variance decomposition needs every point); otherwise it stays NaN with its error.
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    plan = _Batches(evaluator, values, int(batch_points))
    n_batches = -(-values.shape[0] // plan.batch_points)
    parts: dict[int, Evaluation] = {}
    done = 0

    def keep(k: int, ev: Evaluation) -> None:
        nonlocal done
        if fail_fast:
            bad = ev.first_failure()
            if bad is not None:
                raise PointFailure(
                    f"sample point {k * plan.batch_points + bad[0]} failed: {bad[1]}. Every point of the parameter "
                    "box must give a valid model: narrow the ranges (for the frame inertia, frame_iyy_cog_kgm2 is "
                    "valid for any mass and CoG; frame_iyy_origin_kgm2 is not)",
                    "parameters",
                    bad[1],
                    "ranges whose every combination is a valid model",
                )
        parts[k] = ev
        done += ev.runs.shape[0]
        if progress is not None:
            progress(done, values.shape[0])

    if client is not None:
        for k, ev in dask.run_batches(client, _run_batch, plan, list(range(n_batches)), n_threads=n_threads):
            keep(k, ev)
    else:
        for k in range(n_batches):
            keep(k, _run_batch(plan, k, n_threads))
    return Evaluation.concat([parts[k] for k in range(n_batches)])


def _show(point: dict[str, float]) -> str:
    return "{" + ", ".join(f"{k} = {v:.6g}" for k, v in point.items()) + "}"


def describe(evaluator: Any, evaluation: Evaluation) -> dict[str, Any]:
    """What an evaluation assumes, in words and numbers (every result carries it).

    Spectral paths: the assumptions of the linearisation and, per speed and wheel, the range over
    the sample of the Gaussian probability that the tyre force falls below zero; a linearised
    result on a model that is not linear gets a :class:`LinearisationWarning` when a wheel would
    leave the road more than ``LIFTOFF_WARNING_PROBABILITY`` of the time somewhere in the sample.
    Monte Carlo: realisations, seed, common random numbers and the points' MC noise."""
    if isinstance(evaluator, Eq13Evaluator):
        return {
            "evaluator": "eq13",
            "method": "exact",
            "assumptions": (
                "seed 001's eq. 13 as printed (decimal commas read as 373.537 and 215.027) on the frame + driver "
                "solid of eqs. 2-5"
            ),
        }
    if not isinstance(evaluator, ModelEvaluator):
        return {
            "evaluator": "function",
            "method": "exact" if evaluation.is_expectation else "mc",
            "assumptions": "a test function with known indices",
            "n_realisations": evaluation.n_realisations,
        }
    study = evaluator.study
    doc: dict[str, Any] = {"evaluator": "model", "method": study.method, "nonlinearities": nonlinearities(study.base)}
    if study.method == "mc":
        doc["assumptions"] = (
            f"Monte Carlo of the model itself: {study.n_realisations} road realisations per point and speed (seed "
            f"{study.seed}, indices "
            f"{study.realisation_offset}..{study.realisation_offset + study.n_realisations - 1}), the same roads at "
            "every point (common random numbers); the indices' MC error is a bootstrap over the realisations"
        )
        doc["n_realisations"] = int(study.n_realisations)
        return doc
    doc["assumptions"] = SPECTRAL_ASSUMPTIONS
    lift = evaluation.liftoff
    if lift is not None and np.isfinite(lift).any():
        rng = {}
        worst = 0.0
        for j, v in enumerate(study.speeds_kmh):
            for w_i, w in enumerate(WHEELS):
                col = lift[:, j, w_i]
                col = col[np.isfinite(col)]
                if col.size:
                    rng[f"{v:g} km/h {w}"] = [float(col.min()), float(col.max())]
                    worst = max(worst, float(col.max()))
        doc["liftoff_probability_range"] = rng
        doc["liftoff_probability_max"] = worst
        if study.method == "linearised" and doc["nonlinearities"]:
            doc["assumptions"] += (
                f"; the model is not linear ({'; '.join(doc['nonlinearities'])}): these are the indices of its "
                f"linearisation, whose tyres would pull on the road up to {100 * worst:.3g} % of the time in this "
                "sample (Gaussian estimate)"
            )
            if worst > LIFTOFF_WARNING_PROBABILITY:
                warnings.warn(
                    f"linearised study: somewhere in the sample a tyre force falls below zero {100 * worst:.3g} % of "
                    f"the time (Gaussian estimate, above {100 * LIFTOFF_WARNING_PROBABILITY:g} %): there the wheel "
                    "leaves the road, which the linearisation ignores; check the result with method 'mc'",
                    LinearisationWarning,
                    stacklevel=3,
                )
    return doc
