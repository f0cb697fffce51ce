"""Road-independent evidence of non-linearity: the tyre forces the recordings imply, and coherence.

**Tyre forces.** For a linear model the road input is estimated from all channels (weighted least
squares, :meth:`RunSpectra.estimate_input`) and each tyre's force deviation follows from the
model's force response, ``dF_t = H_Ft X``. For the scooter body this is Newton's law applied to
the measured accelerations (the body's inertia and the rider's apparent mass through the model),
so it holds whatever the tyre does: where a real tyre left the road, the implied total force
``F0 + dF`` sits at zero, which a bilateral tyre (able to pull) never needs. Computed over the whole
recorded band (0.5 Hz to 0.45 fs), not only the road's, so that the flat floor of an unloaded
tyre is not smeared by the band filter; the noise this lets in is ~m x noise, a few newtons
against static loads of hundreds.

**Coherence.** A linear single-track response is fully coherent between channels up to noise;
lift-off, a hardening tyre or anything else non-linear moves energy into harmonics and lowers the
coherence. The diagnosis reports the measured coherence next to each located region.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..align import Variant
from ..case import Run
from ..rules import DEFAULT_RULES, SpectralRules
from .descriptors import RunSpectra
from .transfer import responses

#: Below this the accelerations carry too little of the displacement to estimate forces (a^2 ~ w^4 d^2);
#: a raised-cosine taper of FORCE_TAPER_HZ centred on it.
FORCE_LOW_HZ = 0.5
FORCE_TAPER_HZ = 1.0


@dataclass
class TireForces:
    run_id: str
    t_s: np.ndarray
    force_n: dict[str, np.ndarray]
    """Implied total force of each tyre ('front', 'rear'), N, over the kept window."""
    static_n: dict[str, float]

    def unloaded_s(self, share: float) -> dict[str, float]:
        """Seconds each tyre's implied force stays below ``share`` x its static load."""
        dt = float(self.t_s[1] - self.t_s[0]) if len(self.t_s) > 1 else 0.0
        return {k: float(np.sum(f < share * self.static_n[k]) * dt) for k, f in self.force_n.items()}

    def min_share(self) -> dict[str, float]:
        return {k: float(np.min(f) / self.static_n[k]) for k, f in self.force_n.items()}


def implied_tire_forces(
    run: Run, S: RunSpectra, variant: Variant, speed_mps: float, rules: SpectralRules = DEFAULT_RULES.spectral
) -> TireForces:
    """The tyre forces the recordings imply through the (linear) model, over the run's kept window."""
    fs, n = S.fs, S.n
    y = np.array([run.channels[c] for c in S.channels]) - S.bias[:, None]
    F = np.fft.rfft(y, S.npad, axis=1)
    f = np.fft.rfftfreq(S.npad, 1 / fs)
    top = 0.45 * fs
    sel = np.flatnonzero((f > FORCE_LOW_HZ - FORCE_TAPER_HZ / 2) & (f < top))
    w = np.ones(sel.size)
    fl = f[sel]
    m = fl < FORCE_LOW_HZ + FORCE_TAPER_HZ / 2
    w[m] = 0.5 - 0.5 * np.cos(np.pi * (fl[m] - (FORCE_LOW_HZ - FORCE_TAPER_HZ / 2)) / FORCE_TAPER_HZ)
    G, HF = responses(variant, speed_mps, fl, S.channels, fs)
    wt = 1.0 / S.sigma2
    gw = np.conj(G) * wt[:, None]
    X = np.sum(gw * F[:, sel], axis=0) / np.maximum(np.sum((gw * G).real, axis=0), 1e-300)
    full = np.zeros((2, f.size), dtype=complex)
    full[:, sel] = HF * X * w
    dF = np.fft.irfft(full, S.npad, axis=1)[:, :n]
    L = int(round(rules.trim_s * fs))
    static = variant.model.info().static_load_n
    t = np.arange(L, n - L) / fs
    return TireForces(
        run.id,
        t,
        {"front": static[0] + dF[0, L : n - L], "rear": static[1] + dF[1, L : n - L]},
        {"front": float(static[0]), "rear": float(static[1])},
    )


def unloading_mask(forces: TireForces, n: int, fs: float, rules: SpectralRules = DEFAULT_RULES.spectral) -> np.ndarray:
    """One flag per recorded sample: within ``unload_guard_s`` of a tyre's implied force below ``unload_share`` x
    static."""
    low = np.zeros(n, dtype=bool)
    i0 = int(round(forces.t_s[0] * fs)) if len(forces.t_s) else 0
    for k, f in forces.force_n.items():
        low[i0 : i0 + len(f)] |= f < rules.unload_share * forces.static_n[k]
    if not low.any():
        return low
    g = int(round(rules.unload_guard_s * fs))
    idx = np.flatnonzero(low)
    out = np.zeros(n + 1, dtype=int)
    np.add.at(out, np.clip(idx - g, 0, n), 1)
    np.add.at(out, np.clip(idx + g + 1, 0, n), -1)
    return np.cumsum(out)[:n] > 0


def coherence_in_band(
    run: Run, S: RunSpectra, c: str, d: str, band: tuple[float, float], rules: SpectralRules = DEFAULT_RULES.spectral
) -> float:
    """Mean magnitude-squared coherence of channels c and d over ``band`` (Welch, the rules' segment)."""
    from scipy import signal

    nper = int(min(S.n, round(rules.coherence_segment_s * S.fs)))
    f, C = signal.coherence(
        run.channels[c] - run.channels[c].mean(), run.channels[d] - run.channels[d].mean(), fs=S.fs, nperseg=nper
    )
    m = (f >= band[0]) & (f < band[1])
    return float(np.mean(C[m])) if m.any() else math.nan
