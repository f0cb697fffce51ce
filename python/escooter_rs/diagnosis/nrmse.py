"""The one rule for NRMSEs: how a channel's residual is scaled (the fit's weight), how NRMSEs are summed up (the
root mean square over runs and channels), and how diagnosis.json rounds them. A leaf module (numpy only), so that
every fit type and result can use it."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np


def residual_scale(recording: np.ndarray) -> float:
    """What a channel's residual is divided by in every fit and screen: the recording's RMS x sqrt(its samples).

    The squares of the scaled residual then sum to the channel's NRMSE squared, so every channel of every run
    counts alike in a cost, whatever its level and length.
    """
    return float(np.sqrt(np.mean(recording**2))) * float(np.sqrt(len(recording)))


def bias_weight(recording: np.ndarray) -> float:
    """A channel's weight in the least-squares bias over runs: 1 / residual_scale^2, from the mean square itself."""
    return 1.0 / (float(np.mean(recording**2)) * len(recording))


def rms(values: Iterable[float]) -> float:
    """Root mean square of ``values`` (NaN for none)."""
    vals = list(values)
    return float(np.sqrt(np.mean(np.square(vals)))) if vals else float("nan")


def rms_nrmse(nrmse: dict[str, dict[str, float]], runs: Iterable[str] | None = None) -> float:
    """RMS of the per-run, per-channel ``nrmse`` over ``runs`` (run ids; None: every run) and their channels."""
    keep = None if runs is None else set(runs)
    return rms(v for r, ch in nrmse.items() if keep is None or r in keep for v in ch.values())


def round_nrmse(d: dict[str, dict[str, float]]) -> dict[str, dict[str, float]]:
    """Per-run, per-channel NRMSE values rounded as diagnosis.json writes them."""
    return {r: {c: round(v, 4) for c, v in ch.items()} for r, ch in d.items()}
