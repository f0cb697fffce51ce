"""The spectral path: expected comfort figures of the linearised model from the road's line spectrum."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .. import _core
from .. import _validate as check
from ..model import ScooterModel
from ..simulation import SENSOR_CHANNELS
from .result import COMFORT_FIGURES, HOLDING_FIGURES, WHEELS, MonteCarloResult

__all__ = ["spectral_a_w", "spectral_study"]


def spectral_a_w(model: ScooterModel, road: Any, speed_kmh: float, *, weighting: str = "Wk", channels: Sequence[str] = SENSOR_CHANNELS) -> dict[str, float]:
    """Expected a_w per channel of the model linearised about equilibrium:
    ``E[a_w²] = Σ_i (A_i²/2) |W(f_i)|² |H(f_i)|²`` over the road's sine lines
    (f_i = Ω_i v / 2π), exact in expectation over the random phases for the
    steady-state response of a linear model (H includes the wheelbase delay)."""
    omega, amp = road.lines()
    v = check.kmh_to_ms(speed_kmh)
    f = np.asarray(omega) * v / (2 * np.pi)
    w = np.asarray(_core.weighting_magnitude(np.ascontiguousarray(f), weighting))
    H = model.frequency_response(speed_kmh, f)
    return {c: float(np.sqrt(np.sum(0.5 * np.asarray(amp) ** 2 * w**2 * np.abs(H[c]) ** 2))) for c in channels}


def spectral_study(models: list[ScooterModel], road: Any, speeds: tuple[float, ...], chans: tuple[str, ...], weighting: str, seed: int, settings: dict[str, Any]) -> MonteCarloResult:
    nan = np.full((len(models), len(speeds), 1), np.nan)
    comfort: dict[str, dict[str, np.ndarray]] = {c: {f: nan.copy() for f in COMFORT_FIGURES} for c in chans}
    for p, m in enumerate(models):
        for j, v in enumerate(speeds):
            for c, a in spectral_a_w(m, road, v, weighting=weighting, channels=chans).items():
                comfort[c]["a_w_ms2"][p, j, 0] = a
    holding = {w: {f: nan.copy() for f in HOLDING_FIGURES} for w in WHEELS}
    return MonteCarloResult("spectral", seed, speeds, len(models), 1, chans, comfort, holding, np.ones(nan.shape, bool), [None], settings)
