"""Morris screening (elementary effects) for many parameters, with SALib.

r trajectories of d + 1 points on a p-level grid of the unit cube (``SALib.sample.morris``); each
step changes one parameter by Δ = p / (2 (p − 1)) and gives one elementary effect
EE_i = (f(x + Δ e_i) − f(x)) / Δ. ``SALib.analyze.morris`` reports per parameter μ* = mean |EE_i|
(the importance; Campolongo et al. 2007), σ = std EE_i (non-linearity and interactions) and μ*'s
95 % half-width by bootstrap over trajectories. Effects are per unit of the parameter's range
(the unit cube), so they compare across parameters of different units; a parameter with μ* ≈ 0
can be fixed. As for Sobol' indices, method ``mc`` adds a bootstrap over the road realisations
(:mod:`.mcerror`) and the combined half-width is sqrt(sampling² + MC²).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._extras import require
from .evaluate import Evaluation, describe, evaluate_points
from .mcerror import bootstrap_realisations
from .sobol import Z95
from .space import ParameterSpace
from .spec import MorrisSettings

__all__ = ["MorrisResult", "morris_screening"]


def _salib() -> tuple[Any, Any]:
    require("SALib", "sensitivity analysis (Sobol' and Morris)")
    from SALib.analyze import morris as analyze
    from SALib.sample import morris as sample

    return sample, analyze


@dataclass
class MorrisResult:
    """μ*, μ, σ per output, condition and parameter (arrays (outputs, conditions, parameters));
    ``mu_star_sampling`` and ``mu_star_mc`` are 95 % half-widths (bootstrap over trajectories,
    over realisations; the latter NaN for an expectation)."""

    names: tuple[str, ...]
    outputs: tuple[str, ...]
    labels: tuple[str, ...]
    mu_star: np.ndarray
    mu: np.ndarray
    sigma: np.ndarray
    mu_star_sampling: np.ndarray
    mu_star_mc: np.ndarray
    unit_samples: np.ndarray
    samples: np.ndarray
    evaluation: Evaluation
    settings: MorrisSettings
    notes: dict[str, Any]
    elapsed_s: float

    @property
    def n_evaluations(self) -> int:
        return int(self.samples.shape[0])

    def half_width(self) -> np.ndarray:
        return np.sqrt(self.mu_star_sampling**2 + np.nan_to_num(self.mu_star_mc, nan=0.0) ** 2)

    def to_pandas(self) -> Any:
        import pandas as pd

        rows = []
        h = self.half_width()
        for o, out in enumerate(self.outputs):
            for c, lab in enumerate(self.labels):
                for p, name in enumerate(self.names):
                    m = float(self.mu_star[o, c, p])
                    rows.append(
                        {
                            "output": out,
                            "speed": lab,
                            "parameter": name,
                            "mu_star": m,
                            "mu_star_ci95_lo": m - float(h[o, c, p]),
                            "mu_star_ci95_hi": m + float(h[o, c, p]),
                            "mu": float(self.mu[o, c, p]),
                            "sigma": float(self.sigma[o, c, p]),
                            "mu_star_sampling_half_width": float(self.mu_star_sampling[o, c, p]),
                            "mu_star_mc_half_width": float(self.mu_star_mc[o, c, p]),
                        }
                    )
        df = pd.DataFrame(rows)
        df.attrs.update({"analysis": "morris", "n_evaluations": self.n_evaluations})
        return df

    def dataset(self) -> Any:
        xr = require("xarray", "MorrisResult.dataset()")
        dims = ("output", "speed", "parameter")
        data = {k: (dims, getattr(self, k)) for k in ("mu_star", "mu", "sigma", "mu_star_sampling", "mu_star_mc")}
        return xr.Dataset(
            data,
            coords={"output": list(self.outputs), "speed": list(self.labels), "parameter": list(self.names)},
            attrs={"analysis": "morris", "n_evaluations": self.n_evaluations},
        )

    def to_json(self) -> dict[str, Any]:
        h = self.half_width()
        doc: dict[str, Any] = {
            "analysis": "morris",
            "trajectories": self.settings.trajectories,
            "levels": self.settings.levels,
            "n_evaluations": self.n_evaluations,
            "parameters": list(self.names),
            "elapsed_s": self.elapsed_s,
            "notes": self.notes,
            "effects": [],
        }
        for o, out in enumerate(self.outputs):
            for c, lab in enumerate(self.labels):
                doc["effects"].append(
                    {
                        "output": out,
                        "speed": lab,
                        "parameters": {
                            name: {
                                "mu_star": float(self.mu_star[o, c, p]),
                                "mu_star_ci95": [
                                    float(self.mu_star[o, c, p] - h[o, c, p]),
                                    float(self.mu_star[o, c, p] + h[o, c, p]),
                                ],
                                "mu": float(self.mu[o, c, p]),
                                "sigma": float(self.sigma[o, c, p]),
                            }
                            for p, name in enumerate(self.names)
                        },
                    }
                )
        return doc


def morris_screening(
    evaluator: Any,
    space: ParameterSpace,
    settings: MorrisSettings | None = None,
    *,
    batch_points: int = 256,
    client: Any = None,
    n_threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> MorrisResult:
    """Morris screening of every output of ``evaluator`` over ``space`` (see the module docstring)."""
    t0 = time.perf_counter()
    settings = settings or MorrisSettings()
    settings.check()
    sample, analyze = _salib()
    problem = space.salib_problem()
    unit = sample.sample(problem, int(settings.trajectories), num_levels=int(settings.levels), seed=int(settings.seed))
    values = space.values(unit)
    ev = evaluate_points(
        evaluator, values, batch_points=batch_points, client=client, n_threads=n_threads, progress=progress
    )
    notes = describe(evaluator, ev)
    n_out, L, D = len(ev.outputs), len(ev.labels), space.dimension

    def effects(Y: np.ndarray, resamples: int) -> np.ndarray:
        out = np.zeros((4, L, n_out, D))
        for c in range(L):
            for o in range(n_out):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)
                    si = analyze.analyze(
                        problem,
                        unit,
                        Y[:, c, o],
                        num_resamples=resamples,
                        conf_level=0.95,
                        num_levels=int(settings.levels),
                        seed=int(settings.seed),
                    )
                out[:, c, o] = [si["mu_star"], si["mu"], si["sigma"], si["mu_star_conf"]]
        return out

    est = effects(ev.values, int(settings.bootstrap))
    mc = np.full((n_out, L, D), np.nan)
    if not ev.is_expectation:
        reps = bootstrap_realisations(ev.runs, lambda v: effects(v, 2)[0], settings.mc_bootstrap, settings.seed + 1)
        mc = np.moveaxis(Z95 * reps.std(axis=0, ddof=1), 0, 1)

    def ocd(a: np.ndarray) -> np.ndarray:
        return np.moveaxis(a, 0, 1)

    return MorrisResult(
        space.names,
        ev.outputs,
        ev.labels,
        ocd(est[0]),
        ocd(est[1]),
        ocd(est[2]),
        ocd(est[3]),
        mc,
        unit,
        values,
        ev,
        settings,
        notes,
        time.perf_counter() - t0,
    )
