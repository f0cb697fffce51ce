"""Variance-based global sensitivity: Sobol' first-order and total indices (SALib).

Sampling is SALib's Saltelli scheme on a scrambled Sobol' sequence (``SALib.sample.sobol``):
N base rows A and B and, per parameter i, A with column i from B (A_B^i): N (d + 2) evaluations.
The estimators are SALib's (``SALib.analyze.sobol``; Saltelli et al. 2010 for S1, Jansen 1999 for
ST)::

    S_i  = mean(f(B) (f(A_B^i) − f(A))) / V,      ST_i = ½ mean((f(A) − f(A_B^i))²) / V

with V the variance of f over A and B. Two errors are stated for every index:

* **sampling** — SALib's bootstrap over the N rows: the error of estimating the indices of the
  evaluated function from N rows (half-width of the 95 % interval, normal approximation);
* **Monte Carlo** (method ``mc``) — a bootstrap over the road realisations (:mod:`.mcerror`):
  the error of the evaluated function (a mean over R roads) as a stand-in for its expectation.

The 95 % interval given is S ± sqrt(h_sampling² + h_mc²) (the two resamplings are independent).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._extras import require
from .evaluate import Evaluation, describe, evaluate_points
from .mcerror import bootstrap_realisations, point_noise
from .space import ParameterSpace
from .spec import SobolSettings

__all__ = ["SobolResult", "sobol_indices"]

#: Normal quantile of the 95 % intervals (SALib's conf_level = 0.95).
Z95 = 1.959963984540054


def _salib() -> tuple[Any, Any]:
    require("SALib", "sensitivity analysis (Sobol' and Morris)")
    from SALib.analyze import sobol as analyze
    from SALib.sample import sobol as sample

    return sample, analyze


@dataclass
class SobolResult:
    """Sobol' indices per output, condition (speed or ``weighted``) and parameter.

    Arrays have shape (outputs, conditions, parameters): ``S1``, ``ST`` (estimates),
    ``S1_sampling``, ``ST_sampling`` (95 % half-widths, SALib's bootstrap over rows),
    ``S1_mc``, ``ST_mc`` (95 % half-widths of the bootstrap over realisations; NaN for an
    expectation). ``S2`` (outputs, conditions, parameters, parameters) with ``second_order``.
    ``mean`` and ``variance`` of each output over the sample (outputs, conditions).
    """

    names: tuple[str, ...]
    outputs: tuple[str, ...]
    labels: tuple[str, ...]
    S1: np.ndarray
    ST: np.ndarray
    S1_sampling: np.ndarray
    ST_sampling: np.ndarray
    S1_mc: np.ndarray
    ST_mc: np.ndarray
    mean: np.ndarray
    variance: np.ndarray
    unit_samples: np.ndarray
    samples: np.ndarray
    evaluation: Evaluation
    settings: SobolSettings
    notes: dict[str, Any]
    elapsed_s: float
    S2: np.ndarray | None = None
    S2_sampling: np.ndarray | None = None
    constant: list[str] = field(default_factory=list)

    @property
    def n_evaluations(self) -> int:
        return int(self.samples.shape[0])

    def half_width(self, which: str) -> np.ndarray:
        """Combined 95 % half-width of ``S1`` or ``ST``: sqrt(sampling² + MC²)."""
        s = getattr(self, f"{which}_sampling")
        m = np.nan_to_num(getattr(self, f"{which}_mc"), nan=0.0)
        return np.sqrt(s**2 + m**2)

    def to_pandas(self) -> Any:
        """One row per (output, condition, parameter): estimates, the two half-widths, the 95 % interval."""
        import pandas as pd

        rows = []
        for o, out in enumerate(self.outputs):
            for c, lab in enumerate(self.labels):
                for p, name in enumerate(self.names):
                    row = {"output": out, "speed": lab, "parameter": name}
                    for which in ("S1", "ST"):
                        est = float(getattr(self, which)[o, c, p])
                        h = float(self.half_width(which)[o, c, p])
                        row.update(
                            {
                                which: est,
                                f"{which}_ci95_lo": est - h,
                                f"{which}_ci95_hi": est + h,
                                f"{which}_sampling_half_width": float(getattr(self, f"{which}_sampling")[o, c, p]),
                                f"{which}_mc_half_width": float(getattr(self, f"{which}_mc")[o, c, p]),
                            }
                        )
                    row["output_mean"] = float(self.mean[o, c])
                    row["output_variance"] = float(self.variance[o, c])
                    rows.append(row)
        df = pd.DataFrame(rows)
        df.attrs.update({"analysis": "sobol", "n_evaluations": self.n_evaluations, "method": self.notes.get("method")})
        return df

    def dataset(self) -> Any:
        """An ``xarray.Dataset`` with dimensions output, speed, parameter."""
        xr = require("xarray", "SobolResult.dataset()")
        dims = ("output", "speed", "parameter")
        data = {k: (dims, getattr(self, k)) for k in ("S1", "ST", "S1_sampling", "ST_sampling", "S1_mc", "ST_mc")}
        data["output_mean"] = (dims[:2], self.mean)
        data["output_variance"] = (dims[:2], self.variance)
        return xr.Dataset(
            data,
            coords={"output": list(self.outputs), "speed": list(self.labels), "parameter": list(self.names)},
            attrs={
                "analysis": "sobol",
                "n_evaluations": self.n_evaluations,
                "n_base": self.settings.n_base,
                "method": str(self.notes.get("method")),
            },
        )

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "analysis": "sobol",
            "n_base": self.settings.n_base,
            "n_evaluations": self.n_evaluations,
            "second_order": self.settings.second_order,
            "parameters": list(self.names),
            "elapsed_s": self.elapsed_s,
            "notes": self.notes,
            "constant_outputs": self.constant,
            "indices": [],
        }
        for o, out in enumerate(self.outputs):
            for c, lab in enumerate(self.labels):
                entry: dict[str, Any] = {
                    "output": out,
                    "speed": lab,
                    "mean": float(self.mean[o, c]),
                    "variance": float(self.variance[o, c]),
                    "parameters": {},
                }
                for p, name in enumerate(self.names):
                    entry["parameters"][name] = {
                        which: {
                            "estimate": float(getattr(self, which)[o, c, p]),
                            "ci95": [
                                float(getattr(self, which)[o, c, p] - self.half_width(which)[o, c, p]),
                                float(getattr(self, which)[o, c, p] + self.half_width(which)[o, c, p]),
                            ],
                            "sampling_half_width": float(getattr(self, f"{which}_sampling")[o, c, p]),
                            "mc_half_width": float(getattr(self, f"{which}_mc")[o, c, p]),
                        }
                        for which in ("S1", "ST")
                    }
                if self.S2 is not None:
                    entry["S2"] = {
                        f"{a}×{b}": float(self.S2[o, c, i, j])
                        for i, a in enumerate(self.names)
                        for j, b in enumerate(self.names)
                        if j > i
                    }
                doc["indices"].append(entry)
        return doc


def sobol_indices(
    evaluator: Any,
    space: ParameterSpace,
    settings: SobolSettings | None = None,
    *,
    batch_points: int = 256,
    client: Any = None,
    n_threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SobolResult:
    """Sobol' indices of every output of ``evaluator`` over ``space`` (see the module docstring)."""
    t0 = time.perf_counter()
    settings = settings or SobolSettings()
    settings.check()
    sample, analyze = _salib()
    problem = space.salib_problem()
    unit = sample.sample(
        problem,
        int(settings.n_base),
        calc_second_order=bool(settings.second_order),
        scramble=True,
        seed=int(settings.seed),
    )
    values = space.values(unit)
    ev = evaluate_points(
        evaluator, values, batch_points=batch_points, client=client, n_threads=n_threads, progress=progress
    )
    notes = describe(evaluator, ev)
    Y = ev.values  # (n, conditions, outputs)
    n_out, L, D = len(ev.outputs), len(ev.labels), space.dimension
    shape = (n_out, L, D)
    res = {k: np.full(shape, np.nan) for k in ("S1", "ST", "S1_sampling", "ST_sampling", "S1_mc", "ST_mc")}
    S2 = np.full((n_out, L, D, D), np.nan) if settings.second_order else None
    S2c = np.full((n_out, L, D, D), np.nan) if settings.second_order else None
    constant = []
    for o in range(n_out):
        for c in range(L):
            y = Y[:, c, o]
            if np.ptp(y) <= np.finfo(float).eps * max(1.0, float(np.max(np.abs(y)))):
                constant.append(f"{ev.outputs[o]} at {ev.labels[c]}")
                res["S1"][o, c] = res["ST"][o, c] = 0.0
                res["S1_sampling"][o, c] = res["ST_sampling"][o, c] = 0.0
                continue
            si = analyze.analyze(
                problem,
                y,
                calc_second_order=bool(settings.second_order),
                num_resamples=int(settings.bootstrap),
                conf_level=0.95,
                seed=int(settings.seed),
            )
            res["S1"][o, c], res["ST"][o, c] = si["S1"], si["ST"]
            res["S1_sampling"][o, c], res["ST_sampling"][o, c] = si["S1_conf"], si["ST_conf"]
            if S2 is not None and S2c is not None:
                S2[o, c], S2c[o, c] = si["S2"], si["S2_conf"]
    if not ev.is_expectation:
        reps = bootstrap_realisations(
            ev.runs,
            lambda v: _point_estimates(analyze, v, D, int(settings.n_base), bool(settings.second_order)),
            settings.mc_bootstrap,
            settings.seed + 1,
        )
        half = Z95 * np.nanstd(reps, axis=0, ddof=1)  # (L, n_out, 2, D)
        res["S1_mc"] = np.moveaxis(half[:, :, 0, :], 0, 1)
        res["ST_mc"] = np.moveaxis(half[:, :, 1, :], 0, 1)
        noise = point_noise(ev.runs)
        notes["point_relative_se_median"] = {
            f"{ev.outputs[o]} at {ev.labels[c]}": float(noise["relative_se"][c, o])
            for o in range(n_out)
            for c in range(L)
        }
        notes["noise_to_variance"] = {
            f"{ev.outputs[o]} at {ev.labels[c]}": float(noise["noise_to_variance"][c, o])
            for o in range(n_out)
            for c in range(L)
        }
    return SobolResult(
        space.names,
        ev.outputs,
        ev.labels,
        **res,
        mean=np.moveaxis(Y.mean(axis=0), 0, 1),
        variance=np.moveaxis(Y.var(axis=0), 0, 1),
        unit_samples=unit,
        samples=values,
        evaluation=ev,
        settings=settings,
        notes=notes,
        elapsed_s=time.perf_counter() - t0,
        S2=S2,
        S2_sampling=S2c,
        constant=constant,
    )


def _point_estimates(analyze: Any, values: np.ndarray, D: int, N: int, second_order: bool) -> np.ndarray:
    """SALib's S1 and ST estimators (no bootstrap) for every condition and output: (L, n_out, 2, D)."""
    n, L, n_out = values.shape
    out = np.full((L, n_out, 2, D), np.nan)
    for c in range(L):
        for o in range(n_out):
            y = values[:, c, o]
            if np.ptp(y) <= np.finfo(float).eps * max(1.0, float(np.max(np.abs(y)))):
                out[c, o] = 0.0
                continue
            # Centred and scaled as SALib's analyze() does, so the estimates are the same.
            A, B, AB, _BA = analyze.separate_output_values((y - y.mean()) / y.std(), D, N, second_order)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out[c, o, 0] = [analyze.first_order(A, AB[:, j], B) for j in range(D)]
                out[c, o, 1] = [analyze.total_order(A, AB[:, j], B) for j in range(D)]
    return out
