"""The Monte-Carlo error of an analysis: a bootstrap over the road realisations.

With method ``mc`` each point's output is a mean over R realisations, and the realisations are
the same roads at every point (common random numbers). An index computed from these means is
the index of the "average over these R roads" model; how far that is from the index of the
expectation is estimated by resampling the realisations: draw R indices with replacement
(the same draw for every point, so the common random numbers are kept), recompute every point's
mean and the index, repeat B times. The spread of the B replicates is the index's MC error,
stated next to (and combined with) the sampling error of the analysis itself.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["bootstrap_realisations", "point_noise"]


def bootstrap_realisations(
    runs: np.ndarray, statistic: Callable[[np.ndarray], np.ndarray], n_boot: int, seed: int
) -> np.ndarray:
    """Replicates of ``statistic(values)`` with the realisations (last axis of ``runs``) resampled.

    ``runs``: (..., R); ``statistic`` maps the means (...) to an array. Returns (n_boot, *shape)."""
    R = runs.shape[-1]
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(int(n_boot)):
        idx = rng.integers(0, R, size=R)
        out.append(np.asarray(statistic(runs[..., idx].mean(axis=-1))))
    return np.stack(out)


def point_noise(runs: np.ndarray) -> dict[str, np.ndarray]:
    """Per output column: the MC standard error of the points' means relative to the spread of
    the means over the sample (``runs`` (points, ..., R)).

    ``relative_se``: median over points of SE / |mean|; ``noise_to_variance``: mean SE² over the
    variance of the means across points — what independent noise of that size would add to every
    total index (common random numbers make the actual effect far smaller)."""
    R = runs.shape[-1]
    mean = runs.mean(axis=-1)
    se = runs.std(axis=-1, ddof=1) / np.sqrt(R) if R > 1 else np.zeros_like(mean)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.median(se / np.abs(mean), axis=0)
        ratio = np.mean(se**2, axis=0) / np.var(mean, axis=0)
    return {"relative_se": rel, "noise_to_variance": ratio}
