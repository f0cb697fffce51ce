"""Summary statistics of Monte-Carlo figures: the one implementation (mean, std, Student-t CI)."""

from __future__ import annotations

import numpy as np

__all__ = ["summarise", "t_quantile_975"]


def t_quantile_975(dof: int) -> float:
    """97.5 % quantile of Student's t with ``dof`` degrees of freedom (NaN below 1)."""
    if dof < 1:
        return float("nan")
    # scipy.special's inverse of Student's t distribution function: the same function that
    # scipy.stats.t.ppf calls, without importing scipy.stats (~1 s of a CLI call's start-up).
    from scipy.special import stdtrit

    return float(stdtrit(dof, 0.975))


def summarise(x: np.ndarray, axis: int = -1) -> dict[str, np.ndarray]:
    """Mean, sample std, 95 % CI of the mean (Student's t) and count over ``axis``, ignoring NaN (failed runs)."""
    x = np.asarray(x, dtype=float)
    n = np.sum(np.isfinite(x), axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nansum(x, axis=axis) / np.where(n > 0, n, np.nan)
        dev = np.where(np.isfinite(x), x - np.expand_dims(mean, axis), 0.0)
        std = np.sqrt(np.sum(dev**2, axis=axis) / np.where(n > 1, n - 1, np.nan))
        t = np.vectorize(t_quantile_975, otypes=[float])(np.maximum(n - 1, 0))
        half = t * std / np.sqrt(np.where(n > 0, n, np.nan))
    return {"mean": mean, "std": std, "ci95_lo": mean - half, "ci95_hi": mean + half, "n": n}
