//! One digital second-order section, the building block of every weighting
//! filter. Its own module so that the designers (`design`, `magfit`,
//! `refine`) and the runtime filter (`filter`) depend on it and not on each
//! other.

use nalgebra::Complex;

/// One digital second-order section `b(q)/a(q)`, q = z⁻¹, `a[0] = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator b0, b1, b2.
    pub b: [f64; 3],
    /// Denominator 1, a1, a2.
    pub a: [f64; 3],
}

impl Biquad {
    /// Complex response at normalised angular frequency `omega` (rad/sample).
    #[must_use]
    pub fn response(&self, omega: f64) -> Complex<f64> {
        let q = Complex::from_polar(1.0, -omega);
        let poly = |c: &[f64; 3]| (q * c[2] + c[1]) * q + c[0];
        poly(&self.b) / poly(&self.a)
    }

    /// Stable: both poles strictly inside the unit circle (stability triangle).
    #[must_use]
    pub fn is_stable(&self) -> bool {
        let (a1, a2) = (self.a[1], self.a[2]);
        a2.abs() < 1.0 && a1.abs() < 1.0 + a2 && self.b.iter().chain(self.a.iter()).all(|c| c.is_finite())
    }
}
