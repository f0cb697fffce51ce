//! Discretisation of the analog weightings into cascaded biquads (SOS).
//!
//! The target: a causal IIR cascade at the caller's own rate fs (>= 2·f2)
//! whose response matches the analog W(j2πf) for every f below fs/2, the
//! 100 Hz band edge included at fs = 200–500 Hz. No resampling, so the
//! filter streams chunk by chunk with two state values per section.
//!
//! Three candidates are built, and the one with the smallest score
//! `max(worst |H_d/W| − 1, 0.1·worst phase error in rad)` over the band
//! `[f1/4, min(f2, 0.45·fs)]` is kept (see [`design`]). Above f2 the result
//! is reported (docs/comfort.md), not selected on:
//!
//! * **bilinear**: each analog section through the bilinear transform,
//!   pre-warped at its own corner (f1, f2, f4, √(f5·f6)). Its only error is
//!   frequency warping, `f_a = f_c·tan(πf/fs)/tan(πf_c/fs)`, which grows like
//!   (f/fs)²: excellent at 5 kHz, poor near Nyquist at 200–500 Hz, where it
//!   forces the response to zero at fs/2 while |Wk(100 Hz)| is still 0.09.
//! * **magnitude fit**: the high pass stays bilinear (its corner is ≤ 0.4 Hz,
//!   three decades below Nyquist, so warping is negligible); every other
//!   section gets a biquad whose squared magnitude, a ratio of two cosine
//!   polynomials `B(Ω)/A(Ω)`, is fitted to the analog |H(f)|² on a log grid
//!   from corner/30 to fs/2 by Sanathanan–Koerner iterated linear least
//!   squares, then spectrally factored into a stable minimum-phase biquad.
//!   No zero is forced to Nyquist. Errors of 1–3.5 % remain near Nyquist.
//! * **joint fit** ([`crate::comfort::refine`]): the better of the two as the
//!   start of a Levenberg–Marquardt fit of all sections but the high pass
//!   together, first on log-magnitude, then on log-magnitude and phase with
//!   one extra section (started as a one-sample delay) to carry the phase lag
//!   the analog chain builds up above fs/2. Typical result: |H| within 0.5 %
//!   and phase within 12° up to 0.45·fs at fs = 200 Hz, within 0.05 % / 0.6°
//!   from 500 Hz up.
//!
//! The fits make a design far dearer than filtering a record, and a design is
//! deterministic, so a caller that weights many records at one rate keeps its
//! designs (a value, or a [`crate::comfort::DesignMemo`] it owns); this module
//! keeps nothing between calls.

use nalgebra::Complex;

use crate::comfort::biquad::Biquad;
use crate::comfort::magfit::magnitude_fit;
use crate::comfort::weighting::{AnalogSection, SectionKind, Weighting};
use crate::error::{Error, Result};

const TAU: f64 = 2.0 * std::f64::consts::PI;

/// How a digital weighting was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretisation {
    /// Bilinear transform, each section pre-warped at its corner.
    Bilinear,
    /// Bilinear high pass, magnitude-fitted other sections.
    MagnitudeFit,
    /// Either of the above, then all sections but the high pass refined
    /// together ([`crate::comfort::refine`]).
    JointFit,
}

impl Discretisation {
    /// Name for reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Discretisation::Bilinear => "bilinear-prewarped",
            Discretisation::MagnitudeFit => "magnitude-fit",
            Discretisation::JointFit => "joint-fit",
        }
    }
}

/// A weighting as a digital SOS cascade at one sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalWeighting {
    /// Which weighting.
    pub weighting: Weighting,
    /// Sample rate, Hz.
    pub fs_hz: f64,
    /// Cascade, first section first; the gain K is folded into the first.
    pub sections: Vec<Biquad>,
    /// Which discretisation won.
    pub method: Discretisation,
    /// Worst relative magnitude error over the selection band (dimensionless).
    pub band_error: f64,
    /// Worst phase error over the same band, degrees.
    pub band_phase_error_deg: f64,
}

impl DigitalWeighting {
    /// Digital complex response at `f_hz`.
    #[must_use]
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let omega = TAU * f_hz / self.fs_hz;
        self.sections.iter().fold(Complex::new(1.0, 0.0), |h, s| h * s.response(omega))
    }

    /// Digital magnitude at `f_hz` (meaningful below fs/2).
    #[must_use]
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }

    /// Coefficients as rows `[b0, b1, b2, 1, a1, a2]` (scipy's `sos` layout).
    #[must_use]
    pub fn sos_rows(&self) -> Vec<[f64; 6]> {
        self.sections.iter().map(|s| [s.b[0], s.b[1], s.b[2], s.a[0], s.a[1], s.a[2]]).collect()
    }
}

/// Highest sample rate a weighting is designed at. Far above any accelerometer's; beyond it the
/// corner frequencies are a vanishing fraction of fs and the fitted design's iterations lose their
/// footing (at 1e100 Hz they do not end), so such a rate is refused rather than attempted.
pub const MAX_FS_HZ: f64 = 1e9;

/// Check the sample rate for a weighting: finite, >= 2·f2 and <= [`MAX_FS_HZ`].
pub fn check_fs(weighting: Weighting, fs_hz: f64) -> Result<()> {
    let min = weighting.min_fs_hz();
    if fs_hz > MAX_FS_HZ && fs_hz.is_finite() {
        return Err(Error::parameter(
            "fs_hz",
            fs_hz,
            format!("<= {MAX_FS_HZ:e} Hz (decimate a record sampled faster before weighting it)"),
        ));
    }
    if fs_hz.is_finite() && fs_hz >= min {
        Ok(())
    } else {
        Err(Error::parameter(
            "fs_hz",
            fs_hz,
            format!(">= {min} Hz for {weighting} (twice its band-limiting low-pass corner f2 = {} Hz)", min / 2.0),
        ))
    }
}

/// Design the digital cascade of `weighting` at `fs_hz` (see the module docs).
///
/// Each call designs afresh; keep the result, or a [`crate::comfort::DesignMemo`],
/// to weight many records at one rate.
pub fn design(weighting: Weighting, fs_hz: f64) -> Result<DigitalWeighting> {
    check_fs(weighting, fs_hz)?;
    let sections = weighting.sections();
    let gain = weighting.params().gain_k;
    let bilinear_all: Vec<Biquad> = sections.iter().map(|s| bilinear(s, fs_hz)).collect();
    let fitted: Option<Vec<Biquad>> =
        sections.iter().map(|s| if s.kind == SectionKind::HighPass { Some(bilinear(s, fs_hz)) } else { magnitude_fit(s, fs_hz) }).collect();
    let mut candidates = vec![finish(weighting, fs_hz, gain, bilinear_all, Discretisation::Bilinear)];
    if let Some(f) = fitted {
        candidates.push(finish(weighting, fs_hz, gain, f, Discretisation::MagnitudeFit));
    }
    // Joint refinement of the cascade, from the candidate with the better |H|.
    let start = candidates.iter().min_by(|a, b| a.band_error.total_cmp(&b.band_error));
    let refined: Vec<DigitalWeighting> = start
        .into_iter()
        .filter_map(|c| crate::comfort::refine::refine(weighting, fs_hz, &c.sections))
        .map(|r| {
            let mut d = DigitalWeighting {
                weighting,
                fs_hz,
                sections: r,
                method: Discretisation::JointFit,
                band_error: f64::INFINITY,
                band_phase_error_deg: f64::INFINITY,
            };
            d.band_error = band_error(&d);
            d
        })
        .collect();
    candidates.extend(refined);
    let mut best = candidates
        .into_iter()
        .filter(|c| c.sections.iter().all(Biquad::is_stable))
        .min_by(|a, b| score(a).total_cmp(&score(b)))
        .ok_or_else(|| Error::parameter("fs_hz", fs_hz, format!("a sample rate at which {weighting} has a stable digital form")))?;
    best.band_error = band_error(&best);
    best.band_phase_error_deg = band_phase_error_rad(&best).to_degrees();
    if !best.sections.iter().all(Biquad::is_stable) {
        return Err(Error::parameter("fs_hz", fs_hz, format!("a sample rate at which {weighting} has a stable digital form")));
    }
    Ok(best)
}

fn finish(weighting: Weighting, fs_hz: f64, gain: f64, mut sections: Vec<Biquad>, method: Discretisation) -> DigitalWeighting {
    if let Some(first) = sections.first_mut() {
        first.b.iter_mut().for_each(|b| *b *= gain);
    }
    let mut d = DigitalWeighting { weighting, fs_hz, sections, method, band_error: f64::INFINITY, band_phase_error_deg: f64::INFINITY };
    d.band_error = band_error(&d);
    d
}

/// Worst relative magnitude error over `[f1/4, min(f2, 0.45 fs)]`, 200 log points.
#[must_use]
pub fn band_error(d: &DigitalWeighting) -> f64 {
    let p = d.weighting.params();
    let (lo, hi) = (p.f1_hz / 4.0, p.f2_hz.min(0.45 * d.fs_hz));
    let n = 200;
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .map(|f| (d.magnitude(f) / d.weighting.magnitude(f) - 1.0).abs())
        .fold(0.0, |m: f64, e| if e.is_nan() { f64::INFINITY } else { m.max(e) })
}

/// Selection score: the worse of the magnitude error and the phase error in
/// radians times [`crate::comfort::refine::PHASE_WEIGHT`] (so 1° of phase
/// counts as 0.17 % of magnitude), both over the band.
fn score(d: &DigitalWeighting) -> f64 {
    d.band_error.max(crate::comfort::refine::PHASE_WEIGHT * band_phase_error_rad(d))
}

/// Worst phase error (rad) against the analog chain over the same band.
#[must_use]
pub fn band_phase_error_rad(d: &DigitalWeighting) -> f64 {
    let p = d.weighting.params();
    let (lo, hi) = (p.f1_hz / 4.0, p.f2_hz.min(0.45 * d.fs_hz));
    let n = 200;
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .map(|f| (d.response(f) / d.weighting.response(f)).arg().abs())
        .fold(0.0, |m: f64, e| if e.is_nan() { f64::INFINITY } else { m.max(e) })
}

/// Bilinear transform of one section, pre-warped at its corner (clamped to
/// 0.45 fs so the tangent stays finite).
#[must_use]
pub fn bilinear(sec: &AnalogSection, fs_hz: f64) -> Biquad {
    let fw = sec.corner_hz.min(0.45 * fs_hz);
    let ww = TAU * fw;
    let c = ww / (ww / (2.0 * fs_hz)).tan();
    // s = c (1−q)/(1+q); multiply through by (1+q)².
    let map = |p: &[f64; 3]| {
        let (s2, s1, s0) = (p[0] * c * c, p[1] * c, p[2]);
        [s2 + s1 + s0, -2.0 * s2 + 2.0 * s0, s2 - s1 + s0]
    };
    let (b, a) = (map(&sec.num), map(&sec.den));
    let a0 = a[0];
    Biquad { b: [b[0] / a0, b[1] / a0, b[2] / a0], a: [1.0, a[1] / a0, a[2] / a0] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_matches_analog_at_prewarp_point() {
        let sec = Weighting::Wk.sections()[2];
        let bq = bilinear(&sec, 1000.0);
        let fw = sec.corner_hz;
        let dig = bq.response(TAU * fw / 1000.0).norm();
        assert!((dig / sec.magnitude_sq(fw).sqrt() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn design_rejects_low_fs_naming_the_parameter() {
        let e = design(Weighting::Wk, 150.0);
        assert!(matches!(e, Err(Error::Parameter { ref parameter, .. }) if parameter == "fs_hz"));
        assert!(design(Weighting::Wk, f64::NAN).is_err());
    }

    #[test]
    fn design_refuses_rates_above_the_maximum_instead_of_iterating() {
        for fs in [MAX_FS_HZ * 1.0001, 1e100, f64::MAX] {
            let e = design(Weighting::Wk, fs);
            assert!(matches!(e, Err(Error::Parameter { ref parameter, .. }) if parameter == "fs_hz"), "{fs}: {e:?}");
        }
        assert!(design(Weighting::Wd, MAX_FS_HZ).is_ok());
    }

    #[test]
    fn every_weighting_designs_stably_at_200_hz_and_5_khz() {
        for w in crate::comfort::weighting::ALL_WEIGHTINGS {
            for fs in [200.0, 1000.0, 5000.0] {
                let d = design(w, fs).unwrap_or_else(|e| panic!("{w} {fs}: {e}"));
                assert!(d.sections.iter().all(Biquad::is_stable));
                assert!(d.band_error < 0.01, "{w} at {fs}: {} ({:?})", d.band_error, d.method);
                // Wj (flat to its 100 Hz band edge) keeps more phase error at 200 Hz.
                let max_deg = if fs < 500.0 {
                    if w == Weighting::Wj {
                        80.0
                    } else {
                        15.0
                    }
                } else {
                    1.0
                };
                assert!(d.band_phase_error_deg < max_deg, "{w} at {fs}: {} deg", d.band_phase_error_deg);
            }
        }
    }
}
