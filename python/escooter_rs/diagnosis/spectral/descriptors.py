"""The profile-independent descriptor of a run on a road nobody measured.

For one road track and a linear model every recorded channel is the same unknown road input x
through its own transfer function (the wheelbase delay included): ``Y_c(f) = G_c(f) X(f) + N_c(f)``.
The descriptor of channel c is how well the model predicts it *from the other channels*, with no
road at all: the input is estimated from the others by weighted least squares,

    X_{-c} = sum_{d != c} conj(G_d) Y_d / s_d^2  /  sum_{d != c} |G_d|^2 / s_d^2,

(s_d^2 the white-noise level of channel d), and the leave-one-channel-out residual
``E_c = Y_c - G_c X_{-c}`` depends on the model only through the channel ratios G_c / G_d: the
road's level and spectrum, and anything that acts on every channel alike, cancel. Back in the time
domain, the residual is band-limited to the road's band and its ends are trimmed (the channel
filters and the band filter reach ``trim_s``): inside, it is exactly the channels' noise filtered
by the model, so a right linear model leaves the noise floor :meth:`RunSpectra.noise_floor`
and nothing else. ``NRMSE_c = ||e_c|| / ||y_c||`` over the kept window plays the part of the
time-domain NRMSE (docs/diagnosis.md, "Roads nobody measured").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...errors import RecordingFormatError
from ..case import Run
from .rules import RULES, SpectralRules


@dataclass
class RunSpectra:
    """One unmeasured run, prepared once: band, FFT of the channels, noise levels, kept window."""

    run_id: str
    channels: list[str]
    fs: float
    n: int
    nominal_speed_mps: float
    band_hz: tuple[float, float]
    npad: int
    n_dec: int
    bins: np.ndarray
    """Indices (on the padded FFT grid) of the bins inside the tapered band."""
    f_hz: np.ndarray
    taper: np.ndarray
    Y: np.ndarray
    """FFT of each mean-removed channel (rows in ``channels`` order) at ``bins``."""
    sigma2: np.ndarray
    """White-noise variance per sample of each channel, m^2/s^4."""
    bias: np.ndarray
    """Each channel's mean (the sensor bias: a road response has zero mean)."""
    kept: tuple[int, int]
    """Kept window in decimated samples."""
    den: np.ndarray
    """Energy of each band-limited channel in the kept window (the NRMSE's denominator)."""
    noise_band_hz: tuple[float, float] = (0.0, 0.0)
    warnings: list[str] = field(default_factory=list)

    @property
    def fs_dec(self) -> float:
        return self.fs * self.n_dec / self.npad

    @property
    def kept_s(self) -> tuple[float, float]:
        return self.kept[0] / self.fs_dec, self.kept[1] / self.fs_dec

    def estimate_input(self, G: np.ndarray, exclude: int | None = None) -> np.ndarray:
        """Weighted least-squares estimate of the road input X(f) from the channels (all, or all but ``exclude``)."""
        w = 1.0 / self.sigma2
        gw = np.conj(G) * w[:, None]
        num, den = np.sum(gw * self.Y, axis=0), np.sum((gw * G).real, axis=0)
        if exclude is not None:
            num = num - gw[exclude] * self.Y[exclude]
            den = den - (gw[exclude] * G[exclude]).real
        return num / np.maximum(den, 1e-300)

    def loo_spectrum(self, G: np.ndarray) -> np.ndarray:
        """Leave-one-channel-out residual spectra E_c = Y_c - G_c X_{-c} (rows: channels)."""
        w = 1.0 / self.sigma2
        gw = np.conj(G) * w[:, None]
        num_all = np.sum(gw * self.Y, axis=0)
        den_all = np.sum((gw * G).real, axis=0)
        num = num_all[None, :] - gw * self.Y
        den = den_all[None, :] - (gw * G).real
        return self.Y - G * num / np.maximum(den, 1e-300)

    def to_time(self, S: np.ndarray) -> np.ndarray:
        """Band-limited, decimated time signals of spectra ``S`` (rows) over the kept window."""
        full = np.zeros((S.shape[0], self.n_dec // 2 + 1), dtype=complex)
        full[:, self.bins] = S * self.taper
        return np.fft.irfft(full, self.n_dec, axis=1)[:, self.kept[0]:self.kept[1]]

    def residual(self, G: np.ndarray) -> np.ndarray:
        """Weighted residual (rows: channels): the sum of its squares over a row is that channel's NRMSE^2."""
        return self.to_time(self.loo_spectrum(G)) / np.sqrt(self.den)[:, None]

    def nrmse(self, G: np.ndarray) -> dict[str, float]:
        e = self.residual(G)
        return {c: float(np.sqrt(np.sum(e[i] ** 2))) for i, c in enumerate(self.channels)}

    def noise_floor(self, G: np.ndarray) -> dict[str, float]:
        """Expected NRMSE of each channel if the model were exact: its noise and the others', propagated.

        E_c = N_c - G_c sum_d a_cd N_d with white N: E|E_c|^2 = n (s_c^2 + sum_d |a_cd|^2 s_d^2) per bin,
        through the same band taper, decimation and trim as the residual.
        """
        w = 1.0 / self.sigma2
        out = {}
        for i, c in enumerate(self.channels):
            others = [j for j in range(len(self.channels)) if j != i]
            den = np.sum([(w[j] * np.abs(G[j]) ** 2) for j in others], axis=0)
            prop = np.sum([np.abs(G[i] * np.conj(G[j]) * w[j] / np.maximum(den, 1e-300)) ** 2 * self.sigma2[j] for j in others], axis=0)
            power = self.n * (self.sigma2[i] + prop) * self.taper**2
            # Parseval through irfft(., n_dec): mean square over the data span = 2 sum / n_dec^2 x npad / n.
            ms = 2.0 * np.sum(power) / self.n_dec**2 * self.npad / self.n
            out[c] = float(math.sqrt(ms * (self.kept[1] - self.kept[0]) / self.den[i]))
        return out


def analysed_band(run: Run, rules: SpectralRules = RULES) -> tuple[float, float]:
    """(low, high) Hz of a run's analysed band: the road's spatial band at the nominal speed, within the sensor's."""
    st = run.road_statistics
    assert st is not None
    v = run.speed_kmh / 3.6
    top = min(rules.band_top_share * v * st.band_cycle_per_m[1], rules.max_band_hz, 0.4 * run.sample_rate_hz)
    low = max(rules.f_low_hz, 1.03 * v * st.band_cycle_per_m[0])
    return low, top


def prepare(run: Run, rules: SpectralRules = RULES) -> RunSpectra:
    """FFT, band, noise levels and kept window of one unmeasured run; errors name the run's file."""
    from scipy import signal

    chans = list(run.channels)
    if len(chans) < 2:
        raise RecordingFormatError(f"{run.data_path}: a run on a road that was not measured needs at least two channels "
                                   f"(the diagnosis compares channels with each other); it has {', '.join(chans)}", file=str(run.data_path))
    fs, n = run.sample_rate_hz, run.n_samples
    lo, hi = analysed_band(run, rules)
    if hi - lo < 2 * rules.taper_hz:
        raise RecordingFormatError(f"{run.data_path}: the analysed band {lo:.2f}-{hi:.2f} Hz (road band x nominal speed, within 0.4 x sample rate) "
                                   "is too narrow for a spectral diagnosis", file=str(run.data_path))
    L = int(round(rules.trim_s * fs))
    if n - 2 * L < rules.min_kept_s * fs:
        raise RecordingFormatError(f"{run.data_path}: {n / fs:.1f} s is too short for a run on a road that was not measured "
                                   f"(needs {rules.min_kept_s + 2 * rules.trim_s:.0f} s: {rules.trim_s:g} s at each end feed the channel filters)",
                                   file=str(run.data_path))
    y = np.array([run.channels[c] for c in chans])
    bias = y.mean(axis=1)
    y = y - bias[:, None]
    npad = 1 << int(math.ceil(math.log2(n + 2 * L)))
    # Resample the band-limited signals at ~2.5 x the tapered band's top: the least squares then
    # carries no more residual samples than the band holds independent ones (x 1.25).
    n_dec = min(npad, 16 * int(math.ceil(2.5 * (hi + rules.taper_hz) * npad / fs / 16)))
    F = np.fft.rfft(y, npad, axis=1)
    f = np.fft.rfftfreq(npad, 1 / fs)[: n_dec // 2 + 1]
    B = np.zeros_like(f)
    B[(f >= lo) & (f <= hi)] = 1.0
    t = rules.taper_hz
    m = (f > lo - t) & (f < lo)
    B[m] = 0.5 - 0.5 * np.cos(np.pi * (f[m] - (lo - t)) / t)
    m = (f > hi) & (f < hi + t)
    B[m] = 0.5 + 0.5 * np.cos(np.pi * (f[m] - hi) / t)
    bins = np.flatnonzero(B > 0)
    # White-noise level of each channel out of the road's band (only noise there for a linear model).
    nper = int(min(n, round(rules.welch_segment_s * fs)))
    fw, P = signal.welch(y, fs=fs, nperseg=nper, axis=1)
    warnings = []
    nb_lo, nb_hi = 1.3 * (hi + rules.taper_hz) + rules.noise_gap_hz, 0.45 * fs
    sel = (fw >= nb_lo) & (fw <= nb_hi)
    if sel.sum() < 10:
        sel = fw >= 0.8 * fw[-1]
        nb_lo, nb_hi = float(fw[sel][0]), float(fw[-1])
        warnings.append(f"{run.id}: no noise-only band above the road's band; noise level taken from {nb_lo:.0f}-{nb_hi:.0f} Hz")
    # The median is robust to the odd harmonic of a non-linearity; for Welch's >= 10 segments its bias is a few per cent.
    sigma2 = np.median(P[:, sel], axis=1) * fs / 2.0
    sigma2 = np.maximum(sigma2, 1e-12)
    q = npad / n_dec
    k0 = int(math.ceil(L / q))
    k1 = int(math.floor((n - L) / q))
    S = RunSpectra(run.id, chans, fs, n, run.speed_kmh / 3.6, (lo, hi), npad, n_dec, bins, f[bins], B[bins], F[:, bins], sigma2, bias,
                   (k0, k1), np.ones(len(chans)), (nb_lo, nb_hi), warnings)
    S.den = np.sum(S.to_time(S.Y) ** 2, axis=1)
    return S
