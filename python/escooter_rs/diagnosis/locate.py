"""Where the residual lives: per run and channel, in event windows and frequency bands.

Windows come from the road under the aligned time base: the front impact, the rear impact
(one wheelbase later), the free decay after it, and the approach before. Bands split the
residual's periodogram. Each region's share is its part of the run's total residual energy
(all channels together), so shares across a case's regions can be compared.
"""

from __future__ import annotations

import numpy as np

from .align import Alignment
from .case import Run
from .nrmse import residual_scale

BANDS_HZ = [(0.0, 4.0), (4.0, 12.0), (12.0, 40.0), (40.0, 100.0), (100.0, 1e9)]
#: Names of the event windows a region can lie in (an obstacle run has the first four, a random road the last).
WINDOWS = ("approach", "front impact", "rear impact", "free decay", "random road")


def event_windows(run: Run, al: Alignment, wheelbase_m: float) -> list[tuple[str, float, float]]:
    """(name, t_start_s, t_end_s) of the run's event windows on the recording's time base."""
    T = run.n_samples / run.sample_rate_hz
    x = run.road.x_m
    x_start = run.front_wheel_start_x_m + al.speed_mps * al.tau_s
    sel = (x >= x_start) & (x <= x_start + al.speed_mps * T)
    hs = run.road.h_m[sel]
    # A lumped obstacle stands on a (nearly) flat surface: most of the track is within 1 mm of level.
    if len(hs) > 3 and np.ptp(hs) > 2e-3 and np.mean(np.abs(hs - np.median(hs)) > 1e-3) < 0.2:
        # A lumped obstacle: first and last abscissa clearly off the surface.
        xs = x[sel][np.abs(hs - np.median(hs)) > 1e-3]
        x_in, x_out = xs[0], xs[-1]
        tf = (x_in - x_start) / al.speed_mps
        tr = tf + wheelbase_m / al.speed_mps
        tr_end = (x_out + wheelbase_m - x_start) / al.speed_mps
        return [
            ("approach", 0.0, max(0.0, tf - 0.02)),
            ("front impact", max(0.0, tf - 0.02), tr - 0.02),
            ("rear impact", tr - 0.02, min(T, tr_end + 0.12)),
            ("free decay", min(T, tr_end + 0.12), T),
        ]
    return [("random road", 0.0, T)]


def locate(
    runs: list[Run],
    align: dict[str, Alignment],
    bias: dict[str, float],
    sims: dict[str, dict[str, np.ndarray]],
    wheelbase_m: float,
    top: int = 6,
) -> list[dict]:
    """The regions (run, channel, event window, dominant band) holding most of the case's residual energy.

    Residuals are weighted as in the fit (:func:`nrmse.residual_scale`), so the shares
    of all regions of a case add up to 1 over windows and bands.
    """
    regions = []
    res = {}
    for r in runs:
        for c, y in r.channels.items():
            res[(r.id, c)] = (y - sims[r.id][c] - bias[c]) / residual_scale(y)
    total = sum(float(np.sum(e**2)) for e in res.values())
    if total <= 0:
        return []
    for r in runs:
        fs = r.sample_rate_hz
        for name, t0, t1 in event_windows(r, align[r.id], wheelbase_m):
            i0, i1 = int(t0 * fs), int(np.ceil(t1 * fs))
            if i1 - i0 < 8:
                continue
            for c in r.channels:
                seg = res[(r.id, c)][i0:i1]
                energy = float(np.sum(seg**2))
                spec = np.abs(np.fft.rfft(seg)) ** 2
                f = np.fft.rfftfreq(len(seg), 1 / fs)
                band_e = [float(spec[(f >= lo) & (f < hi)].sum()) for lo, hi in BANDS_HZ]
                j = int(np.argmax(band_e))
                lo, hi = BANDS_HZ[j]
                inband = (f >= lo) & (f < hi)
                peak = float(f[inband][int(np.argmax(spec[inband]))]) if band_e[j] > 0 else 0.0
                # Transfer-function-ratio view: |recording| / |model| in this window and band (1 = the
                # model has the right gain there; > 1 the recording has energy the model lacks).
                rec_s = np.abs(np.fft.rfft(r.channels[c][i0:i1] - bias[c])) ** 2
                sim_s = np.abs(np.fft.rfft(sims[r.id][c][i0:i1])) ** 2
                ratio = float(np.sqrt(rec_s[inband].sum() / max(sim_s[inband].sum(), 1e-30)))
                regions.append(
                    {
                        "run": r.id,
                        "channel": c,
                        "event": name,
                        "t_start_s": round(t0, 4),
                        "t_end_s": round(t1, 4),
                        "band_hz": [lo, min(hi, fs / 2)],
                        "peak_hz": round(peak, 2),
                        "share_of_residual": round(energy / total * band_e[j] / max(sum(band_e), 1e-30), 4),
                        "window_share": round(energy / total, 4),
                        "tf_ratio": round(ratio, 3),
                        "energy": energy,
                    }
                )
    regions.sort(key=lambda d: -d["share_of_residual"])
    return regions[:top]


def explained(regions: list[dict], after: list[dict]) -> list[dict]:
    """``regions`` (of a model without the accepted effects) with what the final model leaves and removes in each
    window.

    ``after``: the final model's regions (same windows). Adds ``final_window_share`` (the final
    model's residual in the window, as a share of the total in ``regions``) and ``explained_share``
    (the share the final model removed there): the windows where the accepted effects act, i.e.
    where the evidence for them is.
    """
    ref = next((g for g in regions if g["window_share"] > 0), None)
    if ref is None:
        return [dict(g, final_window_share=0.0, explained_share=0.0) for g in regions]
    total = ref["energy"] / ref["window_share"]
    left = {(g["run"], g["channel"], g["event"]): g["energy"] for g in after}
    return [
        dict(
            g,
            final_window_share=round(left.get((g["run"], g["channel"], g["event"]), 0.0) / total, 4),
            explained_share=round((g["energy"] - left.get((g["run"], g["channel"], g["event"]), 0.0)) / total, 4),
        )
        for g in regions
    ]
