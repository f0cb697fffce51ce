"""Output figures of a study (``deck_az.a_w_ms2``, ``front.contact_loss_share``) and how a figure
is combined over a speed distribution.

An output is ``<channel>.<figure>`` for a comfort figure of a sensor channel (a_w, MTVV, VDV, crest
factor) or ``<wheel>.<figure>`` for a road-holding figure (DLC, contact-loss share, minimum force).

**Over a speed distribution.** With time shares w_s (Σ w_s = 1) of riding at speed s, one
realisation's figures at the speeds combine into the figure of the whole ride, by the rule the
core's figure table gives each figure (``over_speeds``, :data:`escooter_rs.sweep.result.FIGURES`):

* ``rms`` (a_w and DLC): ``sqrt(Σ w_s x_s²)`` — both are RMS values of a stationary signal, and a mean
  square over the ride is the time-weighted mean of the mean squares (ISO 2631-1's
  energy-equivalent a_w; the DLC's static load does not depend on the speed);
* ``mean`` (contact-loss share): ``Σ w_s x_s`` (a share of time);
* ``dose4`` (VDV): ``(Σ w_s x_s⁴ T_ride / T_s)^(1/4)`` — the fourth-power dose adds over time; ``T_s`` is one
  run's duration at speed s and the ride lasts ``T_ride = Σ w_s T_s`` (the time-weighted run);
* ``max`` (MTVV and crest factor): the maximum over the speeds (a ride that spends time at
  every speed meets the worst one); ``min`` (minimum force): the minimum.

The spectral path gives only the table's ``spectral`` figures, a_w, DLC and, as contact-loss
share, the Gaussian probability that the tyre force falls below zero
(:func:`escooter_rs.sweep.spectral.spectral_tire_forces`); the other figures need the time
history (method ``mc``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..simulation import SENSOR_CHANNELS
from ..sweep.result import COMFORT_FIGURES, FIGURE_UNITS, HOLDING_FIGURES, OVER_SPEEDS, SPECTRAL_FIGURES, WHEELS

__all__ = ["Output", "parse_output", "function_output", "combine_over_speeds", "SPECTRAL_FIGURES", "WEIGHTED"]

#: The label of the speed-distribution aggregate in tables (in place of a speed).
WEIGHTED = "weighted"


@dataclass(frozen=True)
class Output:
    """One output: a channel or wheel and a figure."""

    source: str
    figure: str

    @property
    def name(self) -> str:
        return f"{self.source}.{self.figure}"

    @property
    def is_holding(self) -> bool:
        return self.figure in HOLDING_FIGURES

    @property
    def unit(self) -> str:
        return FIGURE_UNITS.get(self.figure, "1")


def parse_output(text: str, where: str = "outputs") -> Output:
    """``"deck_az.a_w_ms2"`` -> Output; an unknown channel, wheel or figure is a ParameterError naming ``where``."""
    comfort = [f"{c}.{f}" for c in SENSOR_CHANNELS for f in COMFORT_FIGURES]
    holding = [f"{w}.{f}" for w in WHEELS for f in HOLDING_FIGURES]
    allowed = (
        f"<channel>.<figure> (channels {', '.join(SENSOR_CHANNELS)}; figures {', '.join(COMFORT_FIGURES)}) or "
        f"<wheel>.<figure> (wheels {', '.join(WHEELS)}; figures {', '.join(HOLDING_FIGURES)})"
    )
    if not isinstance(text, str) or text.count(".") != 1:
        raise ParameterError(f"invalid output {text!r} in `{where}`: give {allowed}", where, repr(text), allowed)
    if text not in comfort and text not in holding:
        raise ParameterError(f"unknown output {text!r} in `{where}`: give {allowed}", where, repr(text), allowed)
    source, figure = text.split(".")
    return Output(source, figure)


def function_output(name: str) -> Output:
    """The one output of a test function (``ishigami.f``)."""
    return Output(name, "f")


def combine_over_speeds(
    figure: str, x: np.ndarray, weights: Sequence[float], durations_s: Sequence[float]
) -> np.ndarray:
    """Combine per-speed values ``x[..., s]`` into the ride's figure (module docstring's rules)."""
    w = np.asarray(weights, dtype=float)
    x = np.asarray(x, dtype=float)
    rule = OVER_SPEEDS.get(figure)
    if rule == "rms":
        return np.sqrt(np.sum(w * x**2, axis=-1))
    if rule == "mean":
        return np.sum(w * x, axis=-1)
    if rule == "dose4":
        t = np.asarray(durations_s, dtype=float)
        t_ride = float(np.sum(w * t))
        return np.sum(w * x**4 * t_ride / t, axis=-1) ** 0.25
    on = w > 0
    if rule == "max":
        return np.max(x[..., on], axis=-1)
    if rule == "min":
        return np.min(x[..., on], axis=-1)
    raise ParameterError(
        f"no rule to combine figure {figure!r} over speeds",
        "figure",
        repr(figure),
        ", ".join((*COMFORT_FIGURES, *HOLDING_FIGURES)),
    )
