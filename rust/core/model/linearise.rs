//! Linearisation about static equilibrium: natural frequencies, damped
//! eigenvalues, and the RK4 stability limit of the step.

use nalgebra::{Complex, DMatrix};

use crate::error::{Error, Result};
use crate::model::assemble::{CompiledModel, DofMatrix};

/// One damped mode of the linearised model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Natural frequency |λ| / 2π, Hz.
    pub frequency_hz: f64,
    /// Damping ratio −Re λ / |λ|.
    pub damping_ratio: f64,
    /// Eigenvalue real part, 1/s.
    pub re: f64,
    /// Eigenvalue imaginary part (>= 0), rad/s.
    pub im: f64,
}

fn active_block(model: &CompiledModel, m: &DofMatrix) -> DMatrix<f64> {
    let idx: Vec<usize> = (0..m.nrows()).filter(|&i| model.active[i]).collect();
    DMatrix::from_fn(idx.len(), idx.len(), |r, c| m[(idx[r], idx[c])])
}

/// Linearised state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` over the active
/// coordinates (tires in contact, tangent stiffness at static deflection).
pub fn state_matrix(model: &CompiledModel) -> Result<DMatrix<f64>> {
    let (k, c) = model.linearised_matrices();
    let m = active_block(model, &model.mass);
    let k = active_block(model, &k);
    let c = active_block(model, &c);
    let n = m.nrows();
    let m_inv = m.try_inverse().ok_or_else(|| Error::numerical("singular mass matrix"))?;
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).copy_from(&DMatrix::identity(n, n));
    a.view_mut((n, 0), (n, n)).copy_from(&(-(&m_inv * k)));
    a.view_mut((n, n), (n, n)).copy_from(&(-(&m_inv * c)));
    Ok(a)
}

/// Undamped natural frequencies (Hz), ascending, from the generalised
/// symmetric problem `K φ = ω² M φ`. A negative ω² (statically unstable
/// mode) is an error naming the mode's frequency scale.
pub fn undamped_frequencies_hz(model: &CompiledModel) -> Result<Vec<f64>> {
    let (k, _) = model.linearised_matrices();
    let m = active_block(model, &model.mass);
    let k = active_block(model, &k);
    let chol = m.cholesky().ok_or_else(|| Error::numerical("mass matrix not positive definite"))?;
    let l_inv = chol.l().try_inverse().ok_or_else(|| Error::numerical("singular mass matrix"))?;
    let a = &l_inv * k * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut out = Vec::with_capacity(eig.eigenvalues.len());
    for &w2 in eig.eigenvalues.iter() {
        if w2 < 0.0 {
            return Err(Error::numerical(format!(
                "the model is statically unstable (a mode has ω² = {w2:.3e} 1/s²): \
                 raise the ankle or hand-arm stiffness so the rider does not topple"
            )));
        }
        out.push(w2.sqrt() / (2.0 * std::f64::consts::PI));
    }
    out.sort_by(f64::total_cmp);
    Ok(out)
}

/// Damped modes (one per complex-conjugate pair or real eigenvalue),
/// sorted by frequency.
pub fn modes(model: &CompiledModel) -> Result<Vec<Mode>> {
    let a = state_matrix(model)?;
    let eig = a.complex_eigenvalues();
    let mut out: Vec<Mode> = eig
        .iter()
        .filter(|l| l.im >= 0.0)
        .map(|l| {
            let norm = l.norm();
            Mode {
                frequency_hz: norm / (2.0 * std::f64::consts::PI),
                damping_ratio: if norm > 0.0 { -l.re / norm } else { 1.0 },
                re: l.re,
                im: l.im,
            }
        })
        .collect();
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(out)
}

/// Stability function of classical RK4, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24.
#[must_use]
pub fn rk4_amplification(z: Complex<f64>) -> Complex<f64> {
    let one = Complex::new(1.0, 0.0);
    one + z * (one + z * (one * 0.5 + z * (one / 6.0 + z / 24.0)))
}

/// Largest step `s` (s) for which `|R(s λ)| <= 1` holds on all of `[0, s]`.
#[must_use]
pub fn rk4_step_limit_s(lambda: Complex<f64>) -> f64 {
    let norm = lambda.norm();
    if norm == 0.0 {
        return f64::INFINITY;
    }
    // |R| along the ray: scan, then bisect the first crossing above 1.
    let s_max = 4.0 / norm;
    let n = 4000;
    let tol = 1e-9;
    let mut prev = 0.0;
    for i in 1..=n {
        let s = s_max * i as f64 / n as f64;
        if rk4_amplification(lambda * s).norm() > 1.0 + tol {
            let (mut lo, mut hi) = (prev, s);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if rk4_amplification(lambda * mid).norm() > 1.0 + tol {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return lo;
        }
        prev = s;
    }
    s_max
}

/// The RK4 stability limit of the linearised model: (limit s, the limiting
/// mode's frequency Hz).
pub fn rk4_stability_limit(model: &CompiledModel) -> Result<(f64, f64)> {
    let a = state_matrix(model)?;
    let eig = a.complex_eigenvalues();
    let mut best = (f64::INFINITY, 0.0);
    for l in eig.iter() {
        if l.re > 1e-9 * l.norm().max(1.0) {
            return Err(Error::numerical(format!(
                "the linearised model is unstable (eigenvalue {:.3e} + {:.3e}i): check the rider's ankle/hand stiffness",
                l.re, l.im
            )));
        }
        let s = rk4_step_limit_s(*l);
        if s < best.0 {
            best = (s, l.norm() / (2.0 * std::f64::consts::PI));
        }
    }
    Ok(best)
}

/// Round down to 1, 2 or 5 × 10^k.
#[must_use]
pub fn nice_floor(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let e = x.log10().floor();
    let base = 10f64.powf(e);
    let m = x / base;
    let nice = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    nice * base
}

/// Refuse a step outside the stability region before any work is done.
pub fn check_step(model: &CompiledModel, dt_s: f64) -> Result<()> {
    check_step_against(&rk4_stability_limit(model), dt_s)
}

/// [`check_step`] with the model's [`rk4_stability_limit`] already computed (an eigenvalue
/// problem: a batch of many runs of one model computes it once).
pub fn check_step_against(stability: &Result<(f64, f64)>, dt_s: f64) -> Result<()> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(Error::parameter("dt_s", dt_s, "finite and > 0"));
    }
    let (limit, mode_hz) = stability.clone()?;
    if dt_s >= limit {
        return Err(Error::UnstableStep { dt_s, dt_max_s: limit, mode_hz, dt_suggest_s: nice_floor(0.5 * limit) });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_limits_on_the_axes() {
        // Real axis: R(-2.785...) = 1; imaginary axis: 2√2.
        let real = rk4_step_limit_s(Complex::new(-1.0, 0.0));
        assert!((real - 2.785_293_563_405_282).abs() < 1e-6, "{real}");
        let imag = rk4_step_limit_s(Complex::new(0.0, 1.0));
        assert!((imag - 2.0 * 2f64.sqrt()).abs() < 1e-3, "{imag}");
    }

    #[test]
    fn nice_floor_rounds_down() {
        assert_eq!(nice_floor(0.0037), 0.002);
        assert!((nice_floor(0.07) - 0.05).abs() < 1e-15);
    }
}
