"""Where the profile-independent residual lives: run, channel (against the others), frequency band.

Each region is one run's leave-one-channel-out residual of one channel in one band, with its
share of the case's residual energy (weighted as in the fit, so the shares of a case add up to 1),
the band's peak frequency, the channel it is compared against most (the largest weight in the
input estimate: the pair whose transmissibility is off), the ratio of the recorded to the
predicted energy (``tf_ratio``: > 1 the recording has energy the model's ratios do not give it),
and the pair's measured coherence (below ~0.9 in a band well above the noise: non-linearity).
The keys are the time-domain regions' (``run``, ``channel``, ``event``, ``t_start_s``, ``t_end_s``,
``band_hz``, ``peak_hz``, ``share_of_residual``, ``tf_ratio``) plus ``channel_pair`` and ``coherence``.
"""

from __future__ import annotations

import numpy as np

from ..case import Run
from ..locate import BANDS_HZ
from .descriptors import RunSpectra
from .nonlinear import coherence_in_band

#: The time-domain name of a random-road window (so the effects' signatures match); "road" says it was not measured.
EVENT = "random road"


def locate_spectral(
    runs: list[Run], spectra: dict[str, RunSpectra], terms: dict[str, tuple[np.ndarray, np.ndarray]], top: int = 6
) -> list[dict]:
    """Regions (run, channel, band) holding most of the case's residual energy, largest first.

    ``terms``: per run, the model's (G, R) over the run's frequencies (:meth:`RunSpectra.f_hz`).
    """
    parts = []
    total = 0.0
    for r in runs:
        S = spectra[r.id]
        G, R = terms[r.id]
        E = S.loo_spectrum(G, R)
        w = np.abs(E) ** 2 / S.den[:, None]
        total += float(w.sum())
        parts.append((r, S, S.split(G)[1], w))
    if total <= 0:
        return []
    regions = []
    for r, S, Gb, w in parts:
        wt = 1.0 / S.sigma2
        for i, c in enumerate(S.channels):
            pred = np.abs(Gb[i] * np.conj(Gb) * wt[:, None])
            pred[i] = 0.0
            X = S.estimate_input(Gb, exclude=i)
            for lo, hi in BANDS_HZ:
                m = (S.f_band >= lo) & (S.f_band < hi)
                if not m.any():
                    continue
                e = float(w[i, m].sum())
                if e <= 0:
                    continue
                band = (max(lo, S.band_hz[0]), min(hi, S.band_hz[1]))
                k = int(np.argmax(w[i, m]))
                d = int(np.argmax(pred[:, m].sum(axis=1)))
                ratio = float(
                    np.sqrt(np.sum(np.abs(S.Yk[i, m]) ** 2) / max(np.sum(np.abs(Gb[i, m] * X[m]) ** 2), 1e-300))
                )
                t0, t1 = S.kept_s
                regions.append(
                    {
                        "run": r.id,
                        "channel": c,
                        "channel_pair": [c, S.channels[d]],
                        "event": EVENT,
                        "road": "not measured",
                        "t_start_s": round(t0, 3),
                        "t_end_s": round(t1, 3),
                        "band_hz": [round(band[0], 2), round(band[1], 2)],
                        "peak_hz": round(float(S.f_band[m][k]), 2),
                        "share_of_residual": round(e / total, 4),
                        "tf_ratio": round(ratio, 3),
                        "_coh": (r, S, c, S.channels[d], band),
                    }
                )
    regions.sort(key=lambda g: -g["share_of_residual"])
    for j, g in enumerate(regions):
        r, S, c, d, band = g.pop("_coh")
        if j < top:
            g["coherence"] = round(coherence_in_band(r, S, c, d, band), 4)
    return regions[:top]
