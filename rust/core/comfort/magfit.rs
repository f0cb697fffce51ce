//! Per-section magnitude fit (candidate 2 of [`crate::comfort::design`]).
//!
//! For one analog section H(s), a biquad whose squared magnitude
//! `B(Ω)/A(Ω)`, with B and A cosine polynomials of degree 2, matches |H|²
//! on a log grid from corner/30 to fs/2: Sanathanan–Koerner iterated linear
//! least squares on the relative error, then spectral factorisation of B and
//! A into minimum-phase, stable polynomials. No zero is forced onto Nyquist,
//! which is what keeps the 100 Hz band edge at fs = 200 Hz.

use nalgebra::{Complex, DMatrix, DVector};

use crate::comfort::biquad::Biquad;
use crate::comfort::weighting::AnalogSection;

const TAU: f64 = 2.0 * std::f64::consts::PI;

/// Frequencies of the fit grid for a section, Hz.
fn fit_grid(sec: &AnalogSection, fs_hz: f64) -> Vec<f64> {
    let (lo, hi) = (sec.corner_hz / 30.0, 0.4999 * fs_hz);
    let n = 600;
    (0..n).map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64)).collect()
}

/// Sanathanan–Koerner fit of |H|² = B(Ω)/A(Ω) with B, A cosine polynomials of
/// degree 2, then spectral factorisation. `None` if the fit is not usable.
#[must_use]
pub fn magnitude_fit(sec: &AnalogSection, fs_hz: f64) -> Option<Biquad> {
    let grid = fit_grid(sec, fs_hz);
    let omegas: Vec<f64> = grid.iter().map(|f| TAU * f / fs_hz).collect();
    let target: Vec<f64> = grid.iter().map(|&f| sec.magnitude_sq(f)).collect();
    let n = grid.len();
    let mut a_prev = vec![1.0; n];
    let mut x = DVector::zeros(5);
    for _ in 0..10 {
        // Row: (φ·β − T·(φ1 α1 + φ2 α2)) / (T·A_prev) = T / (T·A_prev).
        let m = DMatrix::from_fn(n, 5, |i, j| {
            let (om, t) = (omegas[i], target[i]);
            let phi = [1.0, 2.0 * om.cos(), 2.0 * (2.0 * om).cos()];
            let v = if j < 3 { phi[j] } else { -t * phi[j - 2] };
            v / (t * a_prev[i])
        });
        let rhs = DVector::from_fn(n, |i, _| 1.0 / a_prev[i]);
        x = m.svd(true, true).solve(&rhs, 1e-14).ok()?;
        // Next weights 1/A: an intermediate A may dip below zero near a
        // zero of the target; its magnitude (floored) still weights well.
        for (i, &om) in omegas.iter().enumerate() {
            let a = 1.0 + 2.0 * x[3] * om.cos() + 2.0 * x[4] * (2.0 * om).cos();
            a_prev[i] = a.abs().max(1e-9);
        }
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    let num = spectral_factor([x[0], x[1], x[2]])?;
    let den = spectral_factor([1.0, x[3], x[4]])?;
    let unit = Biquad { b: num, a: den };
    // Gain: geometric-mean match of magnitudes over the grid.
    let log_gain = omegas.iter().zip(&target).map(|(&om, &t)| 0.5 * t.ln() - unit.response(om).norm().ln()).sum::<f64>() / n as f64;
    let g = log_gain.exp();
    let bq = Biquad { b: [num[0] * g, num[1] * g, num[2] * g], a: den };
    (bq.is_stable() && g.is_finite()).then_some(bq)
}

/// Monic polynomial `[1, c1, c2]` in q whose |·|² on the unit circle is
/// proportional to `β0 + 2β1 cos Ω + 2β2 cos 2Ω`, with both roots in |z| <= 1.
#[must_use]
pub fn spectral_factor(beta: [f64; 3]) -> Option<[f64; 3]> {
    let [b0, b1, b2] = beta;
    // With w = z + 1/z (= 2 cos Ω on the circle): β2 w² + β1 w + (β0 − 2β2).
    let scale = b0.abs() + b1.abs() + b2.abs();
    if scale.is_nan() || scale <= 0.0 || !scale.is_finite() {
        return None;
    }
    let ws: Vec<Complex<f64>> = if b2.abs() < 1e-13 * scale {
        if b1.abs() < 1e-13 * scale {
            vec![]
        } else {
            vec![Complex::new(-(b0 - 2.0 * b2) / b1, 0.0)]
        }
    } else {
        quadratic_roots(b2, b1, b0 - 2.0 * b2).to_vec()
    };
    let mut zs: Vec<Complex<f64>> = ws
        .into_iter()
        .map(|w| {
            // A real root inside (−2, 2) would make |B|² change sign; snap it
            // to the nearest edge (a zero at z = ±1), the closest valid factor.
            let w = if w.im.abs() <= 1e-12 * (1.0 + w.re.abs()) && w.re.abs() <= 2.0 { Complex::new(2.0 * w.re.signum(), 0.0) } else { w };
            let r = quadratic_roots_c(w);
            if r[0].norm() <= r[1].norm() {
                r[0]
            } else {
                r[1]
            }
        })
        .collect();
    zs.resize(2, Complex::new(0.0, 0.0));
    let c1 = -(zs[0] + zs[1]);
    let c2 = zs[0] * zs[1];
    // Real coefficients expected (conjugate or real pairs); reject otherwise.
    if c1.im.abs() > 1e-9 * (1.0 + c1.re.abs()) || c2.im.abs() > 1e-9 * (1.0 + c2.re.abs()) {
        return None;
    }
    Some([1.0, c1.re, c2.re])
}

/// Roots of a real quadratic a x² + b x + c (a ≠ 0), numerically stable.
fn quadratic_roots(a: f64, b: f64, c: f64) -> [Complex<f64>; 2] {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let r1 = q / a;
        let r2 = if q != 0.0 { c / q } else { -b / a - r1 };
        [Complex::new(r1, 0.0), Complex::new(r2, 0.0)]
    } else {
        let (re, im) = (-b / (2.0 * a), (-disc).sqrt() / (2.0 * a));
        [Complex::new(re, im), Complex::new(re, -im)]
    }
}

/// Roots of z² − w z + 1 = 0 for complex w (a reciprocal pair).
fn quadratic_roots_c(w: Complex<f64>) -> [Complex<f64>; 2] {
    let d = (w * w - 4.0).sqrt();
    let (r1, r2) = ((w + d) * 0.5, (w - d) * 0.5);
    // Recompute the small root from the product (= 1) to avoid cancellation.
    if r1.norm() >= r2.norm() {
        [r1, r1.inv()]
    } else {
        [r2.inv(), r2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectral_factor_recovers_known_biquad() {
        // b = 1 − 1.2 q + 0.5 q²: β0 = 1 + 1.44 + 0.25, β1 = −1.2 − 0.6, β2 = 0.5.
        let f = spectral_factor([2.69, -1.8, 0.5]).unwrap_or([0.0; 3]);
        assert!((f[1] + 1.2).abs() < 1e-12 && (f[2] - 0.5).abs() < 1e-12, "{f:?}");
    }
}
