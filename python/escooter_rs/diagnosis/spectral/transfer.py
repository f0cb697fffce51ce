"""Channel transfer functions of a (variant) model: the core's linearised frequency response.

``_core.frequency_response`` gives, per unit road height at the front contact (the rear one seeing
it a wheelbase later at the given speed), every vertical sensor's acceleration and both tyre forces'
deviations, for every model the library builds: rigid or 2-DOF rider, the hands' spring-damper,
the compliant stem (the handlebar channel then reads the stem mass). On top, in Python, what acts
on the acquired signal: the integrate-and-dump window, ``sinc(f / fs)``, and an effect's sensor
low-pass with its advance. Both act on every channel alike, so they cancel from the channel
ratios the descriptor uses; they matter only for absolute quantities (the road level, the tyre
forces). Tested against an independent numpy reference (tests/reference/spectral_ref.py).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ... import _core
from ..align import Variant

TIRE_FORCES = ("front_tire_force_n", "rear_tire_force_n")


def common_factor(variant: Variant, f_hz: np.ndarray, fs: float) -> np.ndarray:
    """What every channel shares after the body: integrate-and-dump mean over 1/fs and the sensor low-pass."""
    h = np.sinc(f_hz / fs).astype(complex)
    if variant.sensor is not None:
        fn, zeta = variant.sensor
        wn, w = 2 * math.pi * fn, 2 * math.pi * f_hz
        h = h * wn * wn / (wn * wn - w * w + 2j * zeta * wn * w) * np.exp(1j * w * variant.advance_s)
    return h


def _outputs(model_json: str, speed_mps: float, f_hz: np.ndarray, names: Sequence[str]) -> np.ndarray:
    out = _core.frequency_response(model_json, float(speed_mps), np.ascontiguousarray(f_hz, dtype=float))
    return np.array([out[c][0] + 1j * out[c][1] for c in names])


@dataclass(frozen=True)
class AxleResponses:
    """The responses to the front input alone and to the rear input alone (rows: channels, then the tyre forces).

    The speed enters a one-track linear model only through the rear input's delay ``wheelbase / v``,
    so ``H(f; v) = H_front(f) + H_rear(f) exp(-i 2 pi f wheelbase / v)`` for every speed: a run's speed
    is then scanned and fitted without calling the core again.
    """

    f_hz: np.ndarray
    front: np.ndarray
    rear: np.ndarray
    common: np.ndarray
    wheelbase_m: float
    n_channels: int

    def at(self, speed_mps: float, index: np.ndarray | slice = slice(None)) -> tuple[np.ndarray, np.ndarray]:
        """(G: acquired channels, m/s^2 per m of road; F: tyre force deviations, N per m) at ``speed_mps``."""
        f = self.f_hz[index]
        H = self.front[:, index] + self.rear[:, index] * np.exp(-2j * math.pi * f * self.wheelbase_m / speed_mps)
        return H[: self.n_channels] * self.common[index], H[self.n_channels :]


def axle_responses(
    variant: Variant, f_hz: np.ndarray, channels: Sequence[str], fs: float, model_json: str | None = None
) -> AxleResponses:
    """Front-only and rear-only responses from two core calls at delays ~0 and a quarter period of the top frequency.

    The frequency response is linear in the two inputs: with delays t1, t2 the core returns
    H1 = Hf + Hr e1 and H2 = Hf + Hr e2 (e = exp(-i w t)), so Hr = (H1 - H2) / (e1 - e2). With
    t2 = 1 / (4 f_max), w (t2 - t1) stays inside (0, pi / 2] over the band: well conditioned.
    """
    js = model_json or variant.model.to_json()
    f = np.ascontiguousarray(f_hz, dtype=float)
    wb = variant.model.wheelbase_m
    names = list(channels) + list(TIRE_FORCES)
    v1 = wb * 1e9
    v2 = wb * 4.0 * float(np.max(f))
    H1, H2 = _outputs(js, v1, f, names), _outputs(js, v2, f, names)
    w = 2 * math.pi * f
    e1, e2 = np.exp(-1j * w * wb / v1), np.exp(-1j * w * wb / v2)
    rear = (H1 - H2) / (e1 - e2)
    front = H1 - rear * e1
    return AxleResponses(f, front, rear, common_factor(variant, f, fs), wb, len(channels))


def responses(
    variant: Variant,
    speed_mps: float,
    f_hz: np.ndarray,
    channels: Sequence[str],
    fs: float,
    model_json: str | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(G: acquired channels x frequencies, m/s^2 per m of road; F: the two tyre force deviations, N/m), one core
    call."""
    H = _outputs(model_json or variant.model.to_json(), speed_mps, f_hz, list(channels) + list(TIRE_FORCES))
    return H[: len(channels)] * common_factor(variant, np.asarray(f_hz, dtype=float), fs), H[len(channels) :]
