"""The one rule for summing NRMSEs up: the root mean square over runs and channels, and how diagnosis.json rounds
them. A leaf module (numpy only), so that every fit type and result can use it."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np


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
