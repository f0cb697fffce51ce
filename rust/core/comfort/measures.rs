//! Measures of a frequency-weighted acceleration a_w(t) (ISO 2631-1 §6):
//! streaming reducers that keep O(τ·fs) memory at most, never the history.
//!
//! ```text
//! a_w   = [ (1/T) ∫₀ᵀ a_w²(t) dt ]^½                       (seed 001 eq. 1)   m/s²
//! a_w(t0) = [ (1/τ) ∫_{t0−τ}^{t0} a_w²(t) dt ]^½, τ = 1 s   running RMS         m/s²
//! MTVV  = max over t0 of a_w(t0)                                              m/s²
//! VDV   = [ ∫₀ᵀ a_w⁴(t) dt ]^¼                                                 m/s^1.75
//! CF    = max |a_w(t)| / a_w                                                  1
//! ```
//!
//! Integrals are rectangle sums over the samples (dt = 1/fs). Before the
//! record starts a_w is taken as zero, so the running RMS is defined from the
//! first sample (the standard's integral over a window reaching before t = 0).
//! The window holds `round(τ·fs)` samples.

use crate::error::{require_positive, Error, Result};

/// Crest factor above which ISO 2631-1 §6.2.1 says the basic method may
/// underestimate and MTVV or VDV must be reported as well.
pub const CREST_FACTOR_LIMIT: f64 = 9.0;
/// §6.3.3: MTVV / a_w above this, the additional measure is to be reported.
pub const MTVV_RATIO_LIMIT: f64 = 1.5;
/// §6.3.3: VDV / (a_w·T^¼) above this, likewise.
pub const VDV_RATIO_LIMIT: f64 = 1.75;

/// Running RMS with linear integration over `window` samples.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningRms {
    ring: Vec<f64>,
    head: usize,
    sum_sq: f64,
    since_resum: usize,
}

impl RunningRms {
    /// Window of `integration_time_s` at `fs_hz` (at least one sample).
    pub fn new(fs_hz: f64, integration_time_s: f64) -> Result<Self> {
        Ok(Self { ring: vec![0.0; Self::window_samples(fs_hz, integration_time_s)?], head: 0, sum_sq: 0.0, since_resum: 0 })
    }

    /// Samples in the window of integration time `integration_time_s` at
    /// `fs_hz` (the one rule, also for lane-wise windows).
    pub fn window_samples(fs_hz: f64, integration_time_s: f64) -> Result<usize> {
        require_positive("fs_hz", fs_hz)?;
        require_positive("integration_time_s", integration_time_s)?;
        let n = (integration_time_s * fs_hz).round();
        if !(1.0..=1e9).contains(&n) {
            return Err(Error::parameter("integration_time_s", integration_time_s, "at least one sample and at most 1e9 samples long"));
        }
        Ok(n as usize)
    }

    /// Push one weighted sample; return the running RMS including it.
    #[inline]
    pub fn push(&mut self, a_w: f64) -> f64 {
        self.push_sum_sq(a_w);
        self.rms()
    }

    /// Push one weighted sample; return the window's sum of squares
    /// (the running RMS is `sqrt(sum / window)`, monotone in the sum, so a
    /// maximum can be taken on sums and rooted once).
    #[inline]
    pub fn push_sum_sq(&mut self, a_w: f64) -> f64 {
        let n = self.ring.len();
        let sq = a_w * a_w;
        // head < n always: a compare instead of a division per sample.
        let old = std::mem::replace(&mut self.ring[self.head], sq);
        self.head += 1;
        if self.head == n {
            self.head = 0;
        }
        self.since_resum += 1;
        if self.since_resum >= n {
            // Re-sum once per window so add/subtract round-off cannot drift.
            self.sum_sq = self.ring.iter().sum();
            self.since_resum = 0;
        } else {
            self.sum_sq += sq - old;
        }
        self.sum_sq
    }

    /// The running RMS of the current window.
    #[inline]
    #[must_use]
    pub fn rms(&self) -> f64 {
        self.rms_of(self.sum_sq)
    }

    /// The RMS a window sum of squares stands for.
    #[inline]
    #[must_use]
    pub fn rms_of(&self, sum_sq: f64) -> f64 {
        (sum_sq.max(0.0) / self.ring.len() as f64).sqrt()
    }
}

/// The figures of one weighted record.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ComfortFigures {
    /// RMS of the weighted signal, m/s².
    pub a_w_ms2: f64,
    /// Maximum transient vibration value (max of the running RMS), m/s².
    pub mtvv_ms2: f64,
    /// Vibration dose value, m/s^1.75.
    pub vdv_ms175: f64,
    /// Largest |a_w(t)|, m/s².
    pub peak_ms2: f64,
    /// Peak / a_w (dimensionless; infinite for a_w = 0 with a peak, NaN for an all-zero record is avoided: 0).
    pub crest_factor: f64,
    /// MTVV / a_w (dimensionless).
    pub mtvv_ratio: f64,
    /// VDV / (a_w·T^¼) (dimensionless).
    pub vdv_ratio: f64,
    /// Crest factor > 9 or a ratio above its §6.3.3 limit: report MTVV and VDV.
    pub additional_measures_required: bool,
    /// Record duration n/fs, s.
    pub duration_s: f64,
    /// Number of samples.
    pub n_samples: usize,
}

/// Streaming reducer of weighted samples to [`ComfortFigures`].
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortAccumulator {
    fs_hz: f64,
    n: usize,
    sum_sq: f64,
    sum_4: f64,
    peak: f64,
    /// Largest window sum of squares so far (MTVV = its running RMS).
    max_window_sum_sq: f64,
    running: RunningRms,
}

impl ComfortAccumulator {
    /// Reducer at `fs_hz` with running-RMS integration time `integration_time_s` (1 s in the standard).
    pub fn new(fs_hz: f64, integration_time_s: f64) -> Result<Self> {
        Ok(Self {
            fs_hz,
            n: 0,
            sum_sq: 0.0,
            sum_4: 0.0,
            peak: 0.0,
            max_window_sum_sq: 0.0,
            running: RunningRms::new(fs_hz, integration_time_s)?,
        })
    }

    /// An accumulator that has taken `n` samples with these sums (as
    /// [`Self::push_quiet`] keeps them), for reducers that sum elsewhere (the
    /// lane-wise kernel, [`crate::sweep::lane::reduce`]); it reports the same
    /// figures and takes no further samples' windows from before.
    pub fn from_parts(
        fs_hz: f64,
        integration_time_s: f64,
        n: usize,
        sum_sq: f64,
        sum_4: f64,
        peak: f64,
        max_window_sum_sq: f64,
    ) -> Result<Self> {
        Ok(Self { fs_hz, n, sum_sq, sum_4, peak, max_window_sum_sq, running: RunningRms::new(fs_hz, integration_time_s)? })
    }

    /// Add one weighted sample; returns the running RMS at it.
    #[inline]
    pub fn push(&mut self, a_w: f64) -> f64 {
        self.push_quiet(a_w);
        self.running.rms()
    }

    /// Add one weighted sample (as [`Self::push`], without the running RMS).
    #[inline]
    pub fn push_quiet(&mut self, a_w: f64) {
        let sq = a_w * a_w;
        self.n += 1;
        self.sum_sq += sq;
        self.sum_4 += sq * sq;
        self.peak = self.peak.max(a_w.abs());
        let w = self.running.push_sum_sq(a_w);
        self.max_window_sum_sq = self.max_window_sum_sq.max(w);
    }

    /// Add a whole weighted record to a fresh accumulator, faster than
    /// sample by sample: four partial sums (so the figures may differ from
    /// [`Self::push`]'s by round-off, ~1e-16 relative), and the running window's
    /// outgoing samples read from the record instead of a ring; the window sum
    /// is re-summed once per window as the ring does, so it cannot drift.
    /// An accumulator that already holds samples takes the record sample by sample.
    pub fn push_record(&mut self, a: &[f64]) {
        if self.n != 0 {
            self.push_chunk(a);
            return;
        }
        let mut sq = [0.0_f64; 4];
        let mut q4 = [0.0_f64; 4];
        let mut peak = [0.0_f64; 4];
        let mut lanes = a.chunks_exact(4);
        for c in &mut lanes {
            for l in 0..4 {
                let s2 = c[l] * c[l];
                sq[l] += s2;
                q4[l] += s2 * s2;
                let m = c[l].abs();
                peak[l] = if m > peak[l] { m } else { peak[l] };
            }
        }
        let mut sum_sq = (sq[0] + sq[1]) + (sq[2] + sq[3]);
        let mut sum_4 = (q4[0] + q4[1]) + (q4[2] + q4[3]);
        let mut pk = peak[0].max(peak[1]).max(peak[2].max(peak[3]));
        for &x in lanes.remainder() {
            let s2 = x * x;
            sum_sq += s2;
            sum_4 += s2 * s2;
            pk = pk.max(x.abs());
        }
        // Running window: the sum of the last w squares (zeros before the start),
        // re-summed at the same samples as the ring re-sums.
        let w = self.running.ring.len();
        let mut window = 0.0_f64;
        let mut max_window = 0.0_f64;
        let mut in_window = 0;
        for (i, &x) in a.iter().enumerate() {
            in_window += 1;
            if in_window == w {
                window = a[i + 1 - w..=i].iter().map(|v| v * v).sum();
                in_window = 0;
            } else {
                let old = if i >= w { a[i - w] } else { 0.0 };
                window += x * x - old * old;
            }
            max_window = if window > max_window { window } else { max_window };
        }
        self.n = a.len();
        self.sum_sq = sum_sq;
        self.sum_4 = sum_4;
        self.peak = pk;
        self.max_window_sum_sq = max_window;
        // The ring as streaming leaves it, so later pushes continue the window.
        let r = &mut self.running;
        r.ring.fill(0.0);
        let start = a.len().saturating_sub(w);
        for (i, x) in a.iter().enumerate().skip(start) {
            r.ring[i % w] = x * x;
        }
        r.head = a.len() % w;
        r.since_resum = in_window;
        r.sum_sq = window;
    }

    /// Add a chunk of weighted samples.
    pub fn push_chunk(&mut self, chunk: &[f64]) {
        for &a in chunk {
            self.push_quiet(a);
        }
    }

    /// Figures so far. An empty record is an error naming `a`.
    pub fn figures(&self) -> Result<ComfortFigures> {
        if self.n == 0 {
            return Err(Error::parameter("a", "an empty record", "at least one sample"));
        }
        let dt = 1.0 / self.fs_hz;
        let duration_s = self.n as f64 * dt;
        let a_w = (self.sum_sq / self.n as f64).sqrt();
        let vdv = (self.sum_4 * dt).powf(0.25);
        let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { 0.0 };
        let crest = ratio(self.peak, a_w);
        let mtvv = self.running.rms_of(self.max_window_sum_sq);
        let mtvv_ratio = ratio(mtvv, a_w);
        let vdv_ratio = ratio(vdv, a_w * duration_s.powf(0.25));
        Ok(ComfortFigures {
            a_w_ms2: a_w,
            mtvv_ms2: mtvv,
            vdv_ms175: vdv,
            peak_ms2: self.peak,
            crest_factor: crest,
            mtvv_ratio,
            vdv_ratio,
            additional_measures_required: crest > CREST_FACTOR_LIMIT || mtvv_ratio > MTVV_RATIO_LIMIT || vdv_ratio > VDV_RATIO_LIMIT,
            duration_s,
            n_samples: self.n,
        })
    }
}

#[cfg(test)]
mod record_tests {
    use super::*;

    /// The whole-record fast path gives the streaming figures (to round-off)
    /// and leaves the window so that later pushes continue it.
    #[test]
    fn push_record_matches_streaming() {
        let a: Vec<f64> = (0..5003).map(|i| ((i as f64) * 0.013).sin() * (1.0 + 0.3 * ((i as f64) * 0.0007).cos())).collect();
        let tail: Vec<f64> = (0..777).map(|i| 2.0 * ((i as f64) * 0.05).cos()).collect();
        let mut stream = ComfortAccumulator::new(100.0, 1.0).unwrap_or_else(|e| panic!("{e}"));
        let mut record = stream.clone();
        a.iter().chain(&tail).for_each(|&x| {
            stream.push(x);
        });
        record.push_record(&a);
        record.push_chunk(&tail);
        let (x, y) = (stream.figures().unwrap_or_else(|e| panic!("{e}")), record.figures().unwrap_or_else(|e| panic!("{e}")));
        for (u, v) in [(x.a_w_ms2, y.a_w_ms2), (x.vdv_ms175, y.vdv_ms175), (x.mtvv_ms2, y.mtvv_ms2), (x.peak_ms2, y.peak_ms2)] {
            assert!((u - v).abs() <= 1e-13 * u, "{u} vs {v}");
        }
        assert_eq!(x.n_samples, y.n_samples);
    }
}

/// Combined value of several axes, `a_v = (Σ kᵢ² a_wᵢ²)^½` (ISO 2631-1
/// eq. 9), m/s². Lengths must match; values finite and >= 0.
pub fn combined_ms2(a_w_ms2: &[f64], k: &[f64]) -> Result<f64> {
    if a_w_ms2.len() != k.len() || a_w_ms2.is_empty() {
        return Err(Error::parameter(
            "k",
            format!("{} factors for {} axes", k.len(), a_w_ms2.len()),
            "one factor per axis, at least one axis",
        ));
    }
    let mut s = 0.0;
    for (i, (&a, &ki)) in a_w_ms2.iter().zip(k).enumerate() {
        if !(a.is_finite() && a >= 0.0) {
            return Err(Error::parameter(format!("a_w_ms2[{i}]"), a, "finite and >= 0"));
        }
        if !(ki.is_finite() && ki >= 0.0) {
            return Err(Error::parameter(format!("k[{i}]"), ki, "finite and >= 0"));
        }
        s += (ki * a).powi(2);
    }
    Ok(s.sqrt())
}

/// k factors (x, y, z) of ISO 2631-1 §7.2.3/§8.2.3: health, seated.
pub const K_HEALTH_SEATED: [f64; 3] = [1.4, 1.4, 1.0];
/// k factors (x, y, z) for comfort, standing or seated floor/seat surface.
pub const K_COMFORT: [f64; 3] = [1.0, 1.0, 1.0];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_signal_figures() {
        let mut acc = ComfortAccumulator::new(100.0, 1.0).unwrap_or_else(|e| panic!("{e}"));
        acc.push_chunk(&[2.0; 300]);
        let f = acc.figures().unwrap_or_else(|e| panic!("{e}"));
        assert!((f.a_w_ms2 - 2.0).abs() < 1e-12);
        assert!((f.mtvv_ms2 - 2.0).abs() < 1e-12);
        assert!((f.vdv_ms175 - (16.0f64 * 3.0).powf(0.25)).abs() < 1e-12);
        assert!((f.crest_factor - 1.0).abs() < 1e-12);
        assert!(!f.additional_measures_required);
    }

    #[test]
    fn an_isolated_shock_triggers_the_crest_factor_rule() {
        let mut acc = ComfortAccumulator::new(100.0, 1.0).unwrap_or_else(|e| panic!("{e}"));
        let mut x = vec![0.01; 10_000];
        x[5000] = 10.0;
        acc.push_chunk(&x);
        let f = acc.figures().unwrap_or_else(|e| panic!("{e}"));
        assert!(f.crest_factor > 9.0 && f.additional_measures_required);
        // The 1 s window holding the shock: sqrt((99·1e-4 + 100)/100).
        assert!((f.mtvv_ms2 - ((99.0 * 1e-4 + 100.0) / 100.0f64).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn combined_value_with_k_factors() {
        let v = combined_ms2(&[0.3, 0.4, 1.0], &K_HEALTH_SEATED).unwrap_or(f64::NAN);
        assert!((v - ((1.4f64 * 0.3).powi(2) + (1.4f64 * 0.4).powi(2) + 1.0).sqrt()).abs() < 1e-12);
        assert!(combined_ms2(&[0.3], &K_COMFORT).is_err());
    }
}
