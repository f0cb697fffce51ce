"""The profile-independent descriptor of a run on a road nobody measured.

For one road track and a linear model every recorded channel is the same unknown road input x
through its own transfer function (the wheelbase delay included): ``Y_c = G_c X + N_c``. So for any
two channels the **cross-relation** ``G_d Y_c - G_c Y_d = G_d N_c - G_c N_d`` holds whatever the
road: it is noise alone for the right model and carries the model's error otherwise.

**Exact on a finite record.** Applied as filters in the time domain, ``g_d * y_c - g_c * y_d``
is exact wherever both filters see the whole of their support inside the record. The transfer
functions ring with the body's lightly damped modes (damping ratios ~0.02 for a rigid rider on
its tyres: ~1 s), but every channel shares the same poles, so both filters are first multiplied by
the common factor ``R(s) = prod_k (s^2 + 2 z_k w_k s + w_k^2) / (s^2 + 2 z0 w_k s + w_k^2)`` over the
linearised model's modes with ``z_k < z0`` (``z0 = rules.pole_damping``): it cancels the light poles
and puts well-damped ones in their place, so ``h_c = g_c * r`` lasts a fraction of a second plus
the wheelbase delay. The cross-relation residuals are computed on the whole record (low-passed
and resampled, the same for every channel), and ``trim_s`` is dropped at both ends.

**Per channel.** Channel c's residual is the combination that predicts it from the others: in the
frequency domain of the kept window (Hann), ``E_c = sum_{d != c} b_cd C_cd / R`` with
``b_cd = conj(G_d) / s_d^2 / sum_{d' != c} |G_d'|^2 / s_d'^2`` (s_d^2 channel d's white-noise level),
which is ``Y_c - G_c X_{-c}``, X_{-c} the weighted least-squares road input from the other
channels. ``NRMSE_c = ||E_c|| / ||Y_c||`` over the road's band plays the part of the time-domain
NRMSE; for a right model it is the noise floor :meth:`RunSpectra.noise_floor`, whatever the road.
(docs/diagnosis.md, "Roads nobody measured".)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..._validate import kmh_to_mps
from ...errors import RecordingFormatError
from ..case import Run
from ..rules import DEFAULT_RULES, SpectralRules


@dataclass
class RunSpectra:
    """One unmeasured run, prepared once: band, spectra of the channels, noise levels, kept window."""

    run_id: str
    channels: list[str]
    fs: float
    n: int
    nominal_speed_mps: float
    band_hz: tuple[float, float]
    npad: int
    n_dec: int
    f_all: np.ndarray
    """Frequencies of the resampled record's bins (0 .. its Nyquist frequency), where the filters act."""
    f_coarse: np.ndarray
    """A coarse grid over ``f_all`` where the model's filters are evaluated: they are smooth once the light
    poles are replaced (damping ratio >= pole_damping), and a 4-point cubic takes them to ``f_all``."""
    interp_idx: np.ndarray
    interp_w: np.ndarray
    F_all: np.ndarray
    """Low-passed FFT of each mean-removed channel (rows in ``channels`` order) on ``f_all``."""
    kept: tuple[int, int]
    """Kept window, in resampled samples."""
    window: np.ndarray
    band: np.ndarray
    """Indices of the road band's bins in the kept window's DFT."""
    f_band: np.ndarray
    Yk: np.ndarray
    """Hann-windowed DFT of each channel over the kept window, at the band's bins."""
    sigma2: np.ndarray
    """White-noise variance per sample of each channel, m^2/s^4."""
    bias: np.ndarray
    """Each channel's mean (the sensor bias: a road response has zero mean)."""
    den: np.ndarray
    """Band energy of each channel in the kept window (the NRMSE's denominator)."""
    noise_band_hz: tuple[float, float] = (0.0, 0.0)
    warnings: list[str] = field(default_factory=list)
    excluded_s: float = 0.0
    """Time of the kept window left out of the comparison (tyre unloading)."""
    harmonic_ratio: np.ndarray | None = None
    """Per channel: mean PSD from 1.1 x the band's top + 1 Hz to twice that, over the white-noise level. A linear
    response has nothing there (~1: noise alone); a non-linearity's harmonics raise it."""

    @property
    def fs_dec(self) -> float:
        return self.fs * self.n_dec / self.npad

    @property
    def kept_s(self) -> tuple[float, float]:
        return self.kept[0] / self.fs_dec, self.kept[1] / self.fs_dec

    @property
    def f_hz(self) -> np.ndarray:
        """Every frequency a model response is needed at: the coarse filter grid, then the band's bins."""
        return np.concatenate([self.f_coarse, self.f_band])

    @property
    def w2(self) -> float:
        return float(np.sum(self.window**2))

    def split(self, G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(responses on the coarse filter grid, on the band's bins) of an array over :attr:`f_hz`."""
        k = self.f_coarse.size
        return G[..., :k], G[..., k:]

    def fine(self, Hc: np.ndarray) -> np.ndarray:
        """A smooth function on the coarse grid, interpolated (cubic) onto ``f_all``."""
        return np.sum(Hc[..., self.interp_idx] * self.interp_w, axis=-1)

    def _dft(self, x: np.ndarray) -> np.ndarray:
        return np.fft.rfft(x * self.window, axis=-1)[..., self.band]

    def cross_relations(self, H_all: np.ndarray) -> dict[tuple[int, int], np.ndarray]:
        """Kept-window DFT (band bins) of ``h_d * y_c - h_c * y_d`` for every pair c < d."""
        out = {}
        k0, k1 = self.kept
        nc = len(self.channels)
        for c in range(nc):
            for d in range(c + 1, nc):
                x = np.fft.irfft(self.F_all[c] * H_all[d] - self.F_all[d] * H_all[c], self.n_dec)[k0:k1]
                out[(c, d)] = self._dft(x)
        return out

    def weights(self, G_band: np.ndarray) -> np.ndarray:
        """b[c, d, f]: the weight of channel d in the road input estimated from all channels but c."""
        w = 1.0 / self.sigma2
        p = w[:, None] * np.abs(G_band) ** 2
        tot = p.sum(axis=0)
        nc = len(self.channels)
        b = np.zeros((nc, nc, G_band.shape[1]), dtype=complex)
        for c in range(nc):
            den = np.maximum(tot - p[c], 1e-300)
            for d in range(nc):
                if d != c:
                    b[c, d] = np.conj(G_band[d]) * w[d] / den
        return b

    def loo_spectrum(self, G: np.ndarray, R: np.ndarray) -> np.ndarray:
        """Leave-one-channel-out residual spectra E_c (rows: channels) at the band's bins.

        ``G`` and ``R`` (the common pole-replacing factor) over :attr:`f_hz`.
        """
        G_c, G_band = self.split(G)
        R_c, R_band = self.split(R)
        C = self.cross_relations(self.fine(G_c * R_c[None, :]))
        b = self.weights(G_band)
        nc = len(self.channels)
        E = np.zeros((nc, self.f_band.size), dtype=complex)
        for c in range(nc):
            for d in range(nc):
                if d != c:
                    E[c] += b[c, d] * (C[(c, d)] if c < d else -C[(d, c)])
        return E / R_band[None, :]

    def residual(self, G: np.ndarray, R: np.ndarray) -> np.ndarray:
        """Weighted residual (rows: channels; real and imaginary parts): a row's sum of squares is its NRMSE^2."""
        E = self.loo_spectrum(G, R) / np.sqrt(self.den)[:, None]
        return np.concatenate([E.real, E.imag], axis=1)

    def nrmse(self, G: np.ndarray, R: np.ndarray) -> dict[str, float]:
        e = self.residual(G, R)
        return {c: float(np.sqrt(np.sum(e[i] ** 2))) for i, c in enumerate(self.channels)}

    def estimate_input(self, G_band: np.ndarray, exclude: int | None = None) -> np.ndarray:
        """Weighted least-squares road input X (kept window's DFT, band bins) from the channels (all, or all but
        one)."""
        w = 1.0 / self.sigma2
        gw = np.conj(G_band) * w[:, None]
        num, den = np.sum(gw * self.Yk, axis=0), np.sum((gw * G_band).real, axis=0)
        if exclude is not None:
            num = num - gw[exclude] * self.Yk[exclude]
            den = den - (gw[exclude] * G_band[exclude]).real
        return num / np.maximum(den, 1e-300)

    def noise_floor(self, G: np.ndarray) -> dict[str, float]:
        """Expected NRMSE of each channel if the model were exact: its noise and the others', propagated.

        E_c = N_c - G_c sum_d b_cd N_d with white N: E|E_c|^2 = (s_c^2 + |G_c|^2 sum_d |b_cd|^2 s_d^2) sum w^2
        per bin of the kept window's (Hann) DFT.
        """
        _, G_band = self.split(G)
        b = self.weights(G_band)
        out = {}
        for i, c in enumerate(self.channels):
            prop = np.sum(np.abs(b[i]) ** 2 * self.sigma2[:, None], axis=0)
            ms = np.sum(self.sigma2[i] + np.abs(G_band[i]) ** 2 * prop) * self.w2
            out[c] = float(math.sqrt(ms / self.den[i]))
        return out

    def band_time(self, S: np.ndarray) -> np.ndarray:
        """Band-limited time signals (m/s^2, kept window) of band spectra ``S`` of the windowed kept record."""
        n = self.kept[1] - self.kept[0]
        full = np.zeros((S.shape[0], n // 2 + 1), dtype=complex)
        full[:, self.band] = S
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.fft.irfft(full, n, axis=1) / np.where(self.window > 1e-3, self.window, np.nan)
        return x


def analysed_band(run: Run, rules: SpectralRules = DEFAULT_RULES.spectral) -> tuple[float, float]:
    """(low, high) Hz of a run's analysed band: the road's spatial band at the nominal speed, within the sensor's."""
    st = run.road_statistics
    assert st is not None
    v = kmh_to_mps(run.speed_kmh)
    top = min(rules.band_top_share * v * st.band_cycle_per_m[1], rules.max_band_hz, 0.4 * run.sample_rate_hz)
    low = max(rules.f_low_hz, 1.03 * v * st.band_cycle_per_m[0])
    return low, top


def mode_factor(modes: list[tuple[float, float]], f_hz: np.ndarray, z0: float) -> np.ndarray:
    """R(i 2 pi f) = prod (s^2 + 2 z w s + w^2) / (s^2 + 2 z0 w s + w^2) over the modes (f_n Hz, z) lighter than z0.

    A real pole (z = 1, from an overdamped pair) is slow only below ~1 Hz; those get (s + a) / (s + a0), a0 = 2 pi.
    """
    s = 2j * math.pi * np.asarray(f_hz, dtype=float)
    R = np.ones_like(s)
    for fn, z in modes:
        w = 2 * math.pi * fn
        if z < z0:
            R = R * (s * s + 2 * z * w * s + w * w) / (s * s + 2 * z0 * w * s + w * w)
        elif z >= 1.0 - 1e-9 and w < 2 * math.pi:
            R = R * (s + w) / (s + 2 * math.pi)
    return R


def prepare(run: Run, rules: SpectralRules = DEFAULT_RULES.spectral, exclude: np.ndarray | None = None) -> RunSpectra:
    """Spectra, band, noise levels and kept window of one unmeasured run; errors name the run's file.

    ``exclude`` (one flag per recorded sample) takes stretches out of the descriptor: where a tyre
    unloaded, the response is not the linear one the descriptor tests (pipeline: unloading mask).
    The cross-relations are still filtered over the whole record; only their comparison skips those
    stretches (the kept window's Hann window is zero there, with 0.1 s raised-cosine edges).
    """
    from scipy import signal

    chans = list(run.channels)
    if len(chans) < 2:
        raise RecordingFormatError(
            f"{run.data_path}: a run on a road that was not measured needs at least two channels "
            f"(the diagnosis compares channels with each other); it has {', '.join(chans)}",
            file=str(run.data_path),
        )
    fs, n = run.sample_rate_hz, run.n_samples
    lo, hi = analysed_band(run, rules)
    if hi - lo < 2.0:
        raise RecordingFormatError(
            f"{run.data_path}: the analysed band {lo:.2f}-{hi:.2f} Hz (road band x nominal speed, within 0.4 x sample "
            "rate) is too narrow for a spectral diagnosis",
            file=str(run.data_path),
        )
    L = int(round(rules.trim_s * fs))
    if n - 2 * L < rules.min_kept_s * fs:
        raise RecordingFormatError(
            f"{run.data_path}: {n / fs:.1f} s is too short for a run on a road that was not measured (needs "
            f"{rules.min_kept_s + 2 * rules.trim_s:.0f} s: {rules.trim_s:g} s at each end feed the channel filters)",
            file=str(run.data_path),
        )
    y = np.array([run.channels[c] for c in chans])
    bias = y.mean(axis=1)
    y = y - bias[:, None]
    npad = 1 << int(math.ceil(math.log2(n + 2 * L)))
    # Resample at fs_dec >= 3 (band top + 1 Hz) + 8 Hz, after a raised-cosine low-pass (the same for every channel,
    # so the cross-relations still hold) from the band top + 1 Hz to 0.9 x the new Nyquist frequency: several Hz
    # wide, so the low-pass lasts a small fraction of the trim.
    n_dec = min(npad, 16 * int(math.ceil((3.0 * (hi + 1.0) + 8.0) * npad / fs / 16)))
    F = np.fft.rfft(y, npad, axis=1)[:, : n_dec // 2 + 1]
    f_all = np.fft.rfftfreq(npad, 1 / fs)[: n_dec // 2 + 1]
    fp, fstop = hi + 1.0, 0.9 * 0.5 * fs * n_dec / npad
    P = np.ones_like(f_all)
    m = f_all > fp
    P[m] = 0.5 + 0.5 * np.cos(np.pi * np.clip((f_all[m] - fp) / max(fstop - fp, 1e-9), 0.0, 1.0))
    F = F * P[None, :]
    # The coarse grid of the filters (0.1 Hz: a delay of 0.2 s turns 0.13 rad a step; poles of damping
    # ratio 0.7 are Hz wide) and the 4-point Lagrange weights onto f_all.
    dfc = 0.1
    f_coarse = np.arange(0, int(math.ceil(f_all[-1] / dfc)) + 3) * dfc
    f_coarse[0] = 1e-3  # the core needs f > 0; below the band, one-sided stencils are good enough
    u = f_all / dfc
    i0 = np.clip(np.floor(u).astype(int) - 1, 0, f_coarse.size - 4)
    t = u - i0
    interp_idx = i0[:, None] + np.arange(4)[None, :]
    nodes = np.arange(4.0)
    interp_w = np.ones((f_all.size, 4))
    for j in range(4):
        for k in range(4):
            if k != j:
                interp_w[:, j] *= (t - nodes[k]) / (nodes[j] - nodes[k])
    q = npad / n_dec
    k0 = int(math.ceil(L / q))
    k1 = int(math.floor((n - L) / q))
    nk = k1 - k0
    window = np.hanning(nk)
    excluded_s = 0.0
    if exclude is not None and np.any(exclude):
        idx = np.clip(np.round((k0 + np.arange(nk)) * q).astype(int), 0, n - 1)
        keep = (~np.asarray(exclude, dtype=bool)[idx]).astype(float)
        edge = max(1, int(round(0.1 * fs / q)))
        ramp = np.hanning(2 * edge + 1)
        keep = np.minimum(keep, np.convolve(keep, ramp / ramp.sum(), mode="same"))
        window = window * keep
        excluded_s = float(np.sum(keep < 0.5) * q / fs)
    fk = np.fft.rfftfreq(nk, q / fs)
    band = np.flatnonzero((fk >= lo) & (fk <= hi))
    # White-noise level of each channel out of the road's band (only noise there for a linear model).
    nper = int(min(n, round(rules.welch_segment_s * fs)))
    fw, Pw = signal.welch(y, fs=fs, nperseg=nper, axis=1)
    warnings = []
    nb_lo, nb_hi = 1.3 * (hi + 1.0) + rules.noise_gap_hz, 0.45 * fs
    sel = (fw >= nb_lo) & (fw <= nb_hi)
    if sel.sum() < 10:
        sel = fw >= 0.8 * fw[-1]
        nb_lo, nb_hi = float(fw[sel][0]), float(fw[-1])
        warnings.append(
            f"{run.id}: no noise-only band above the road's band; noise level taken from {nb_lo:.0f}-{nb_hi:.0f} Hz"
        )
    # The median is robust to the odd harmonic of a non-linearity; for Welch's >= 10 segments its bias is a few
    # per cent.
    level = np.median(Pw[:, sel], axis=1)
    # A sensor's noise is white only up to its own bandwidth (an accelerometer's internal low-pass, an
    # anti-alias filter): beyond it the level up to 0.45 x the sample rate is that of the roll-off, under the
    # noise in the band. The octave nearest the band keeps the in-band level better; its median has the
    # larger spread (fewer bins), so the larger of the two is taken.
    near = (fw >= nb_lo) & (fw <= min(rules.noise_near_factor * nb_lo, nb_hi))
    if near.sum() >= 10:
        level = np.maximum(level, np.median(Pw[:, near], axis=1))
    sigma2 = np.maximum(level * fs / 2.0, 1e-12)
    # From beyond the road's band at the fastest actual speed (+6 % over the band top's 0.97 x nominal) to twice that.
    hb = (fw >= 1.1 * hi + 1.0) & (fw <= min(2.0 * (1.1 * hi + 1.0), 0.45 * fs))
    harmonic = np.mean(Pw[:, hb], axis=1) / (sigma2 * 2.0 / fs) if hb.any() else np.full(len(chans), np.nan)
    ydec = np.fft.irfft(F, n_dec, axis=1)[:, k0:k1] / q
    Yk = np.fft.rfft(ydec * window, axis=1)[:, band]
    # sigma2 is per original sample; the resampled kept-window DFT's noise per bin is sigma2 x sum(w^2) / q
    # (the resampled signal keeps the noise below its Nyquist frequency: variance sigma2 / q per sample).
    sigma2_dec = sigma2 / q
    den = np.sum(np.abs(Yk) ** 2, axis=1)
    return RunSpectra(
        run.id,
        chans,
        fs,
        n,
        kmh_to_mps(run.speed_kmh),
        (lo, hi),
        npad,
        n_dec,
        f_all,
        f_coarse,
        interp_idx,
        interp_w,
        F / q,
        (k0, k1),
        window,
        band,
        fk[band],
        Yk,
        sigma2_dec,
        bias,
        den,
        (nb_lo, nb_hi),
        warnings,
        excluded_s,
        harmonic,
    )
