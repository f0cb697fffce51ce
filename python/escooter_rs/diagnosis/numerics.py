"""The numerics floor of a case, measured from the simulator's own convergence.

The same simulation at half the RK4 step: per run and channel, the RMS of the difference over the
recording's RMS (the NRMSE the time step alone can leave). The integrate-and-dump samples and the
road are the same in both, so what differs is the step's error (RK4: the full step's error is
16/15 of the difference). The core takes a step's road as straight where it is not smooth within the
step (an obstacle's edge), so what is left is mostly the tyres' lift-off and touch-down.

:func:`numerics_level` turns the measured floor into the level below which a residual is what the
simulation can leave (``numerics_floor_ratio`` x its RMS, never under ``numerics_level_min_nrmse``).
"""

from __future__ import annotations

import numpy as np

from .align import Alignment, Variant, simulate_many
from .case import Run
from .nrmse import rms_nrmse
from .rules import Rules


def numerics_floor(runs: list[Run], variant: Variant, align: dict[str, Alignment]) -> dict[str, dict[str, float]]:
    """Per run and channel, the NRMSE between ``variant`` simulated at the diagnosis' step and at half of it."""
    import dataclasses

    fine = dataclasses.replace(variant, step_divisor=2 * variant.step_divisor)
    sims = simulate_many([(v, r, align[r.id]) for r in runs for v in (variant, fine)])
    out: dict[str, dict[str, float]] = {}
    for j, r in enumerate(runs):
        a, b = sims[2 * j], sims[2 * j + 1]
        out[r.id] = {}
        for c, y in r.channels.items():
            d = np.asarray(a[c]) - np.asarray(b[c])
            # A constant difference is absorbed by the channel's bias, as in the fit.
            out[r.id][c] = float(16.0 / 15.0 * np.sqrt(np.mean((d - d.mean()) ** 2)) / np.sqrt(np.mean(y**2)))
    return out


def numerics_level(numerics: dict[str, dict[str, float]], rules: Rules) -> float:
    """The case's numerics level, NRMSE: ``rules.numerics_floor_ratio`` x the RMS over runs and channels of the
    measured floor ``numerics`` (:func:`numerics_floor`), never below ``rules.numerics_level_min_nrmse``."""
    measured = rms_nrmse(numerics) if any(numerics.values()) else 0.0
    return max(rules.numerics_level_min_nrmse, rules.numerics_floor_ratio * measured)
