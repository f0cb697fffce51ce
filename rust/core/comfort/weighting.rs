//! Analog frequency weightings of ISO 2631-1:1997 Annex A (and BS 6841 Wb).
//!
//! Every weighting is the product of up to four analog sections
//! (s = j·2πf, ωᵢ = 2πfᵢ):
//!
//! ```text
//! band limiting, high pass  H_h(s) = s² / (s² + √2·ω1·s + ω1²)
//! band limiting, low pass   H_l(s) = ω2² / (s² + √2·ω2·s + ω2²)
//! a–v transition            H_t(s) = (1 + s/ω3) / (1 + s/(Q4·ω4) + s²/ω4²)
//! upward step               H_s(s) = (1 + s/(Q5·ω5) + s²/ω5²) / (1 + s/(Q6·ω6) + s²/ω6²) · (ω5/ω6)²
//! W(s) = K · H_h · H_l · H_t · H_s
//! ```
//!
//! A corner written `∞` in the standard's Table A.2 is `None` here and drops
//! the corresponding factor (f3 = ∞: H_t has no zero; f4 = ∞: no H_t;
//! f5 = f6 = ∞: no H_s).

use std::fmt;

use crate::error::{Error, Result};

/// The frequency weightings this module knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Weighting {
    /// Vertical (z), seated/standing/recumbent, comfort and health.
    Wk,
    /// Horizontal (x, y), seated/standing/recumbent.
    Wd,
    /// Seat-back, x axis.
    Wc,
    /// Rotational (roll, pitch, yaw), seated.
    We,
    /// Vertical, recumbent, under the head.
    Wj,
    /// Motion sickness, vertical.
    Wf,
    /// BS 6841:1987 vertical weighting (ISO 2631-4 alternative to Wk).
    Wb,
}

/// All weightings, in documentation order.
pub const ALL_WEIGHTINGS: [Weighting; 7] =
    [Weighting::Wk, Weighting::Wd, Weighting::Wc, Weighting::We, Weighting::Wj, Weighting::Wf, Weighting::Wb];

/// Parameters of one weighting (ISO 2631-1 Table A.2; ISO 8041 for Wb).
/// Frequencies in Hz, quality factors and the gain dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightingParams {
    /// High-pass band-limiting corner, Hz.
    pub f1_hz: f64,
    /// Low-pass band-limiting corner, Hz.
    pub f2_hz: f64,
    /// Acceleration–velocity transition zero, Hz (`None` = ∞).
    pub f3_hz: Option<f64>,
    /// Acceleration–velocity transition pole pair, Hz (`None` = no transition).
    pub f4_hz: Option<f64>,
    /// Quality factor of the f4 pole pair.
    pub q4: f64,
    /// Upward step zero pair, Hz (`None` = no step).
    pub f5_hz: Option<f64>,
    /// Quality factor of the f5 pair.
    pub q5: f64,
    /// Upward step pole pair, Hz.
    pub f6_hz: Option<f64>,
    /// Quality factor of the f6 pair.
    pub q6: f64,
    /// Overall gain K.
    pub gain_k: f64,
}

impl Weighting {
    /// Parse a name (`"Wk"`, case-insensitive) or fail naming `weighting`.
    pub fn parse(name: &str) -> Result<Self> {
        ALL_WEIGHTINGS
            .iter()
            .copied()
            .find(|w| w.name().eq_ignore_ascii_case(name.trim()))
            .ok_or_else(|| Error::parameter("weighting", format!("{name:?}"), "one of Wk, Wd, Wc, We, Wj, Wf, Wb"))
    }

    /// Canonical name, e.g. `"Wk"`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::Wc => "Wc",
            Weighting::We => "We",
            Weighting::Wj => "Wj",
            Weighting::Wf => "Wf",
            Weighting::Wb => "Wb",
        }
    }

    /// The standard's parameter values.
    #[must_use]
    pub fn params(self) -> WeightingParams {
        let band = |f3, f4, q4, f5, q5, f6, q6, k| WeightingParams {
            f1_hz: 0.4,
            f2_hz: 100.0,
            f3_hz: f3,
            f4_hz: f4,
            q4,
            f5_hz: f5,
            q5,
            f6_hz: f6,
            q6,
            gain_k: k,
        };
        match self {
            Weighting::Wk => band(Some(12.5), Some(12.5), 0.63, Some(2.37), 0.91, Some(3.35), 0.91, 1.0),
            Weighting::Wd => band(Some(2.0), Some(2.0), 0.63, None, 0.0, None, 0.0, 1.0),
            Weighting::Wc => band(Some(8.0), Some(8.0), 0.63, None, 0.0, None, 0.0, 1.0),
            Weighting::We => band(Some(1.0), Some(1.0), 0.63, None, 0.0, None, 0.0, 1.0),
            Weighting::Wj => band(None, None, 0.0, Some(3.75), 0.91, Some(5.32), 0.91, 1.0),
            // BS 6841 Wb as listed in ISO 8041 (with its gain 1.024).
            Weighting::Wb => band(Some(16.0), Some(16.0), 0.55, Some(2.5), 0.9, Some(4.0), 0.95, 1.024),
            Weighting::Wf => WeightingParams {
                f1_hz: 0.08,
                f2_hz: 0.63,
                f3_hz: None,
                f4_hz: Some(0.25),
                q4: 0.86,
                f5_hz: Some(0.0625),
                q5: 0.80,
                f6_hz: Some(0.1),
                q6: 0.80,
                gain_k: 1.0,
            },
        }
    }

    /// The analog sections, each a ratio of polynomials in s of degree <= 2.
    #[must_use]
    pub fn sections(self) -> Vec<AnalogSection> {
        let p = self.params();
        let w = |f: f64| 2.0 * std::f64::consts::PI * f;
        let sqrt2 = std::f64::consts::SQRT_2;
        let (w1, w2) = (w(p.f1_hz), w(p.f2_hz));
        let mut out = vec![
            AnalogSection { kind: SectionKind::HighPass, num: [1.0, 0.0, 0.0], den: [1.0, sqrt2 * w1, w1 * w1], corner_hz: p.f1_hz },
            AnalogSection { kind: SectionKind::LowPass, num: [0.0, 0.0, w2 * w2], den: [1.0, sqrt2 * w2, w2 * w2], corner_hz: p.f2_hz },
        ];
        if let Some(f4) = p.f4_hz {
            let w4 = w(f4);
            // (1 + s/ω3) ω4² / (s² + ω4 s/Q4 + ω4²)
            let num = match p.f3_hz {
                Some(f3) => [0.0, w4 * w4 / w(f3), w4 * w4],
                None => [0.0, 0.0, w4 * w4],
            };
            out.push(AnalogSection { kind: SectionKind::Transition, num, den: [1.0, w4 / p.q4, w4 * w4], corner_hz: f4 });
        }
        if let (Some(f5), Some(f6)) = (p.f5_hz, p.f6_hz) {
            let (w5, w6) = (w(f5), w(f6));
            // The (ω5/ω6)² factor cancels the normalisations: unit gain at high f.
            out.push(AnalogSection {
                kind: SectionKind::Step,
                num: [1.0, w5 / p.q5, w5 * w5],
                den: [1.0, w6 / p.q6, w6 * w6],
                corner_hz: (f5 * f6).sqrt(),
            });
        }
        out
    }

    /// Analog complex response W(j2πf) as (re, im).
    #[must_use]
    pub fn response(self, f_hz: f64) -> nalgebra::Complex<f64> {
        let s = nalgebra::Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        self.sections().iter().fold(nalgebra::Complex::new(self.params().gain_k, 0.0), |h, sec| h * sec.response(s))
    }

    /// Analog magnitude |W(f)| (dimensionless) at `f_hz` >= 0.
    #[must_use]
    pub fn magnitude(self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }

    /// Lowest sample rate the digital filters accept: twice f2, so the whole
    /// band-limited range lies below Nyquist (200 Hz for Wk, Wd, ...).
    #[must_use]
    pub fn min_fs_hz(self) -> f64 {
        2.0 * self.params().f2_hz
    }
}

impl fmt::Display for Weighting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which factor of the chain a section is (decides how it is discretised).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SectionKind {
    /// H_h.
    HighPass,
    /// H_l.
    LowPass,
    /// H_t.
    Transition,
    /// H_s.
    Step,
}

/// One analog second-order section `num(s) / den(s)`, coefficients highest
/// power first (`[s², s, 1]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalogSection {
    /// Which factor.
    pub kind: SectionKind,
    /// Numerator coefficients of s², s, 1.
    pub num: [f64; 3],
    /// Denominator coefficients of s², s, 1.
    pub den: [f64; 3],
    /// Characteristic frequency (pre-warping point), Hz.
    pub corner_hz: f64,
}

impl AnalogSection {
    /// Complex response at complex frequency `s`.
    #[must_use]
    pub fn response(&self, s: nalgebra::Complex<f64>) -> nalgebra::Complex<f64> {
        let poly = |c: &[f64; 3]| (s * c[0] + c[1]) * s + c[2];
        poly(&self.num) / poly(&self.den)
    }

    /// Squared magnitude at `f_hz`.
    #[must_use]
    pub fn magnitude_sq(&self, f_hz: f64) -> f64 {
        self.response(nalgebra::Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz)).norm_sqr()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wd_at_10_hz_is_0_2017_not_0_212() {
        // A widely copied table has 0.212 (docs/comfort.md); the formula gives 0.2017.
        assert!((Weighting::Wd.magnitude(10.0) - 0.2017).abs() < 5e-4);
    }

    #[test]
    fn wk_peak_near_6_hz_above_one() {
        let m = Weighting::Wk.magnitude(6.3);
        assert!((m - 1.054).abs() < 0.003, "{m}");
    }

    #[test]
    fn parse_names_and_rejects_unknown() {
        assert_eq!(Weighting::parse("wk").ok(), Some(Weighting::Wk));
        assert!(matches!(Weighting::parse("Wz"), Err(Error::Parameter { ref parameter, .. }) if parameter == "weighting"));
    }
}
