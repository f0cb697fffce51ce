"""The spectral path: expected comfort figures of the linearised model from the road's line spectrum."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import _core
from .. import _validate as check
from ..errors import ParameterError
from ..model import ScooterModel
from ..simulation import SENSOR_CHANNELS
from .result import COMFORT_FIGURES, HOLDING_FIGURES, WHEELS, MonteCarloResult

__all__ = [
    "spectral_a_w",
    "spectral_tire_forces",
    "spectral_lines",
    "spectral_study",
    "nonlinearities",
    "LinearisationWarning",
    "LIFTOFF_WARNING_PROBABILITY",
    "SPECTRAL_ASSUMPTIONS",
]


#: A Gaussian probability of a tyre force below zero above this share of the time is not
#: negligible: the linearised result then overstates what a wheel that lifts off transmits.
LIFTOFF_WARNING_PROBABILITY = 1e-3

#: What the spectral path assumes, stated in every result it gives.
SPECTRAL_ASSUMPTIONS = (
    "the model linearised about static equilibrium (tangent tyre stiffness, tyres always in contact), "
    "the steady-state response to the road's line spectrum; an expectation over the random phases, "
    "so it has no sampling error and no confidence interval"
)


class LinearisationWarning(UserWarning):
    """A linearised (spectral) result on a model whose non-linearity matters here (wheels lift off)."""


def spectral_lines(
    model: ScooterModel, road: Any, speed_kmh: float
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """The road's line frequencies (Hz) and amplitudes at ``speed_kmh`` and the model's frequency
    response there: compute once, pass as ``lines=`` to :func:`spectral_a_w` and
    :func:`spectral_tire_forces` (sensitivity studies need both at every point)."""
    omega, amp = road.lines()
    f = np.asarray(omega) * check.kmh_to_mps(speed_kmh) / (2 * np.pi)
    return f, np.asarray(amp), model.frequency_response(speed_kmh, f)


def spectral_a_w(
    model: ScooterModel,
    road: Any,
    speed_kmh: float,
    *,
    weighting: str = "Wk",
    channels: Sequence[str] = SENSOR_CHANNELS,
    lines: Any = None,
) -> dict[str, float]:
    """Expected a_w per channel of the model linearised about equilibrium:
    ``E[a_w²] = Σ_i (A_i²/2) |W(f_i)|² |H(f_i)|²`` over the road's sine lines
    (f_i = Ω_i v / 2π), exact in expectation over the random phases for the
    steady-state response of a linear model (H includes the wheelbase delay)."""
    f, amp, H = spectral_lines(model, road, speed_kmh) if lines is None else lines
    w = np.asarray(_core.weighting_magnitude(np.ascontiguousarray(f), weighting))
    return {c: float(np.sqrt(np.sum(0.5 * amp**2 * w**2 * np.abs(H[c]) ** 2))) for c in channels}


def spectral_tire_forces(
    model: ScooterModel, road: Any, speed_kmh: float, *, lines: Any = None
) -> dict[str, dict[str, float]]:
    """Per wheel: static load, the spectral std of the dynamic tyre force ``σ_F² = Σ (A_i²/2)|H_F(f_i)|²``,
    the dynamic load coefficient σ_F / F_static, and the Gaussian probability that the total
    force falls below zero, ``P = Φ(−F_static / σ_F)`` (the share of time a wheel would leave the road)."""
    from scipy.special import (
        ndtr,
    )  # the normal distribution function (scipy.stats.norm.cdf's own), without importing scipy.stats

    _f, amp, H = spectral_lines(model, road, speed_kmh) if lines is None else lines
    loads = model.info().static_load_n
    out = {}
    for w, load in zip(WHEELS, loads):
        sigma = float(np.sqrt(np.sum(0.5 * amp**2 * np.abs(H[f"{w}_tire_force_n"]) ** 2)))
        p = float(ndtr(-load / sigma)) if sigma > 0 else 0.0
        out[w] = {"static_load_n": float(load), "sigma_n": sigma, "dlc": sigma / float(load), "liftoff_probability": p}
    return out


def nonlinearities(model: ScooterModel) -> list[str]:
    """What makes ``model`` non-linear (empty for linear tyres in bilateral contact)."""
    out = []
    for name, tire in (("front", model.tire_front), ("rear", model.tire_rear)):
        if tire.contact == "unilateral":
            out.append(f"{name} tyre in unilateral contact (the wheel may leave the road)")
        if tire.law != "linear":
            out.append(f"{name} tyre law {tire.law}")
    return out


def spectral_study(
    models: list[ScooterModel],
    road: Any,
    speeds: tuple[float, ...],
    chans: tuple[str, ...],
    weighting: str,
    seed: int,
    settings: dict[str, Any],
    *,
    linearised: bool,
) -> MonteCarloResult:
    """The spectral path over models × speeds. ``linearised=False`` refuses a non-linear model
    (the result would silently be that of another model); ``True`` gives the linearised
    estimate, with each wheel's probability of leaving the road and a warning where it matters."""
    if not linearised:
        for p, m in enumerate(models):
            why = nonlinearities(m)
            if why:
                where = f" (model {p})" if len(models) > 1 else ""
                raise ParameterError(
                    "invalid parameter `method` = 'spectral': the spectral path is exact only for a linear model, "
                    f"and this one{where} is not: {'; '.join(why)}. Use method 'linearised' to get the linearised "
                    "estimate explicitly (it reports how often a wheel would leave the road), 'mc' for the model "
                    "itself, or bilateral contact and linear tyres",
                    "method",
                    "'spectral'",
                    "'mc', or 'linearised' for a non-linear model",
                )
    nan = np.full((len(models), len(speeds), 1), np.nan)
    comfort: dict[str, dict[str, np.ndarray]] = {c: {f: nan.copy() for f in COMFORT_FIGURES} for c in chans}
    holding = {w: {f: nan.copy() for f in HOLDING_FIGURES} for w in WHEELS}
    liftoff = {w: nan[..., 0].copy() for w in WHEELS}
    for p, m in enumerate(models):
        for j, v in enumerate(speeds):
            for c, a in spectral_a_w(m, road, v, weighting=weighting, channels=chans).items():
                comfort[c]["a_w_ms2"][p, j, 0] = a
            for w, t in spectral_tire_forces(m, road, v).items():
                holding[w]["dlc"][p, j, 0] = t["dlc"]
                liftoff[w][p, j] = t["liftoff_probability"]
                if linearised and nonlinearities(m) and t["liftoff_probability"] > LIFTOFF_WARNING_PROBABILITY:
                    warnings.warn(
                        f"linearised result at {v:g} km/h: the {w} tyre force falls below zero "
                        f"{100 * t['liftoff_probability']:.2g} % of the time (Gaussian estimate, σ_F = "
                        f"{t['sigma_n']:.0f} N against a static load of {t['static_load_n']:.0f} N): the wheel "
                        "leaves the road, which the linearisation ignores, so its a_w is not that of the model; use "
                        "method 'mc'",
                        LinearisationWarning,
                        stacklevel=3,
                    )
    method = "linearised" if linearised else "spectral"
    settings = {
        **settings,
        "assumptions": SPECTRAL_ASSUMPTIONS,
        "liftoff_warning_probability": LIFTOFF_WARNING_PROBABILITY,
    }
    return MonteCarloResult(
        method,
        seed,
        speeds,
        len(models),
        1,
        chans,
        comfort,
        holding,
        np.ones(nan.shape, bool),
        [None],
        settings,
        liftoff_probability=liftoff,
    )
