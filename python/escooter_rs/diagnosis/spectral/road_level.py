"""The road level a run implies through the model: the one thing the absolute spectra add.

With the model's channel responses G_c, the road input estimated from all channels has the
one-sided PSD ``S_x(f) = 2 |X(f)|^2 / (n fs)`` (less its noise part). An ISO 8608 road of level
``Gd(n0)`` (n0 = 0.1 cycle/m) and waviness w, travelled at v, has ``S_h(f) = Gd(n0) (f / (v n0))^-w / v``;
the run's level is the median over its band of ``S_x / S_h(Gd = 1)``. The case states only the
class letter, so this is a consistency check, not a fit: a level far outside the stated class
means the class is wrong or the channels' absolute gain is (a sensor sensitivity, or the road's
spectrum is not the stated power law); the descriptor is unaffected by either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..case import ISO8608_CLASSES, Run
from .descriptors import RunSpectra

N0 = 0.1
#: ISO 8608 upper limit of class A's Gd(n0), m^3; each further class x 4.
CLASS_A_UPPER_M3 = 32e-6
#: The estimate may lie this factor outside the stated class before a warning (model error, waviness).
MARGIN = 2.0


def class_of(gd0: float) -> str:
    if not gd0 > 0:
        return "A"
    i = int(math.floor(math.log(gd0 / CLASS_A_UPPER_M3, 4.0))) + 1
    return ISO8608_CLASSES[min(len(ISO8608_CLASSES) - 1, max(0, i))]


def class_range(letter: str) -> tuple[float, float]:
    i = ISO8608_CLASSES.index(letter)
    return (0.0 if i == 0 else CLASS_A_UPPER_M3 * 4.0 ** (i - 1)), CLASS_A_UPPER_M3 * 4.0**i


@dataclass
class RoadLevel:
    run_id: str
    stated_class: str
    gd_n0_m3: float
    estimated_class: str
    consistent: bool
    warning: str = ""

    def to_json(self) -> dict:
        return {
            "stated_class": self.stated_class,
            "gd_n0_m3": float(f"{self.gd_n0_m3:.3g}"),
            "estimated_class": self.estimated_class,
            "consistent_with_stated_class": self.consistent,
        }


def road_level(run: Run, S: RunSpectra, G: np.ndarray, speed_mps: float) -> RoadLevel:
    """``G`` over the run's frequencies (:attr:`RunSpectra.f_hz`)."""
    st = run.road_statistics
    assert st is not None
    _, Gb = S.split(G)
    X = S.estimate_input(Gb)
    # Kept window's Hann DFT at the resampled rate: E|X|^2 = S_two-sided fs_dec sum w^2 (and its noise part).
    noise = S.w2 / np.maximum(np.sum(np.abs(Gb) ** 2 / S.sigma2[:, None], axis=0), 1e-300)
    Sx = 2.0 * np.maximum(np.abs(X) ** 2 - noise, 0.0) / (S.fs_dec * S.w2)
    unit = (S.f_band / (speed_mps * N0)) ** (-st.waviness) / speed_mps
    gd0 = float(np.median(Sx / unit)) if S.f_band.size else math.nan
    est = class_of(gd0)
    lo, hi = class_range(st.iso8608_class)
    ok = lo / MARGIN <= gd0 <= hi * MARGIN
    warn = (
        ""
        if ok
        else (
            f"{run.id}: the road level the recordings imply through the final model, Gd(n0) = {gd0:.2e} m^3 (class "
            f"{est}), is outside the stated class {st.iso8608_class}: the class, the channels' absolute gain or the "
            "road's spectral shape differs from what the case says (the diagnosis compares channels with each other "
            "and does not use it)"
        )
    )
    return RoadLevel(run.id, st.iso8608_class, gd0, est, ok, warn)
