//! Joint refinement of a digital weighting cascade: Levenberg–Marquardt on
//! the complex log error `ln(H_d/W)` against the analog definition
//! (log-magnitude, plus the phase error weighted by [`PHASE_WEIGHT`]).
//!
//! Per-section designs leave errors of a few per cent near Nyquist at
//! 200–500 Hz, because one biquad cannot follow its analog section's slope
//! right up to fs/2. Fitting all sections together lets their errors cancel:
//! the cascade then matches |W(f)| to ~0.1 % over the band. The high pass
//! (corner 0.4 Hz, three decades below Nyquist, bilinear-exact) is held fixed.
//!
//! Stability is built into the parametrisation: each denominator is
//! `a2 = tanh u`, `a1 = (1 + a2)·tanh v`, which maps R² onto the open
//! stability triangle. After the magnitude-only first stage, numerator zeros
//! outside the unit circle are reflected inside (same magnitude, minimum
//! phase) before the phase is fitted.

use nalgebra::{Complex, DMatrix, DVector};

use crate::comfort::biquad::Biquad;
use crate::comfort::weighting::Weighting;

const TAU: f64 = 2.0 * std::f64::consts::PI;
/// Weight of residuals above min(f2, 0.45 fs) (reported, not the band proper).
const ABOVE_BAND_WEIGHT: f64 = 0.25;
/// Weight of the phase error (rad) against the log-magnitude error (neper):
/// 1° of phase costs as much as 0.17 % of magnitude. Magnitude alone would
/// give the tightest |H| but phase errors of tens of degrees near Nyquist
/// (a minimum-phase IIR cannot carry the lag the analog chain accumulates
/// above fs/2), which would distort MTVV, VDV and crest factors of shocks.
pub const PHASE_WEIGHT: f64 = 0.1;
/// Iteration cap of each LM stage (design time stays ~0.1 s).
const MAX_ITERATIONS: usize = 200;

struct Problem {
    phase_weight: f64,
    fixed: Biquad,
    omegas: Vec<f64>,
    target: Vec<Complex<f64>>,
    weights: Vec<f64>,
}

fn unpack(x: &[f64]) -> Vec<Biquad> {
    x.chunks(5)
        .map(|p| {
            let a2 = p[3].tanh();
            let a1 = (1.0 + a2) * p[4].tanh();
            Biquad { b: [p[0], p[1], p[2]], a: [1.0, a1, a2] }
        })
        .collect()
}

fn pack(sections: &[Biquad]) -> Vec<f64> {
    let lim = 1.0 - 1e-12;
    sections
        .iter()
        .flat_map(|s| {
            let a2 = s.a[2].clamp(-lim, lim);
            let v = (s.a[1] / (1.0 + a2)).clamp(-lim, lim);
            [s.b[0], s.b[1], s.b[2], a2.atanh(), v.atanh()]
        })
        .collect()
}

impl Problem {
    fn residuals(&self, x: &[f64]) -> DVector<f64> {
        let secs = unpack(x);
        let n = self.omegas.len();
        let mut out = DVector::zeros(2 * n);
        for i in 0..n {
            let om = self.omegas[i];
            let h = secs.iter().fold(self.fixed.response(om), |h, s| h * s.response(om));
            let q = h / self.target[i];
            out[i] = self.weights[i] * q.norm().max(1e-300).ln();
            out[n + i] = self.phase_weight * self.weights[i] * q.arg();
        }
        out
    }
}

/// Refine `start` (first section = the fixed high pass, gain folded in) in
/// two stages: magnitude only (fast to the right |H|), then magnitude and
/// phase from there (a direct magnitude+phase fit from a per-section design
/// stalls in a local minimum with the phase far off near Nyquist).
/// `None` if it does not improve or leaves a non-finite result.
#[must_use]
pub fn refine(weighting: Weighting, fs_hz: f64, start: &[Biquad]) -> Option<Vec<Biquad>> {
    let stage1 = refine_with(weighting, fs_hz, start, 0.0)?;
    // The minimum-phase fit leads the analog chain by about one sample (the
    // lag the analog response builds up above fs/2). Start the phase stage
    // with a one-sample delay as an extra, freely refined section: it puts
    // the fit in the right basin and gives it the order to carry that lag.
    let mut with_delay = stage1.clone();
    with_delay.push(Biquad { b: [0.0, 1.0, 0.0], a: [1.0, 0.0, 0.0] });
    Some(refine_with(weighting, fs_hz, &with_delay, PHASE_WEIGHT).unwrap_or(stage1))
}

fn refine_with(weighting: Weighting, fs_hz: f64, start: &[Biquad], phase_weight: f64) -> Option<Vec<Biquad>> {
    let (fixed, rest) = start.split_first()?;
    if rest.is_empty() {
        return None;
    }
    let p = weighting.params();
    let (lo, band_hi, hi) = (p.f1_hz / 4.0, p.f2_hz.min(0.45 * fs_hz), (4.0 * p.f2_hz).min(0.49 * fs_hz));
    let n = 300;
    let freqs: Vec<f64> = (0..n).map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64)).collect();
    let prob = Problem {
        phase_weight,
        fixed: *fixed,
        omegas: freqs.iter().map(|f| TAU * f / fs_hz).collect(),
        target: freqs.iter().map(|&f| weighting.response(f)).collect(),
        weights: freqs.iter().map(|&f| if f <= band_hi { 1.0 } else { ABOVE_BAND_WEIGHT }).collect(),
    };
    let mut x = pack(rest);
    let mut r = prob.residuals(&x);
    let mut cost = r.norm_squared();
    let start_cost = cost;
    let mut lambda = 1e-3;
    for _ in 0..MAX_ITERATIONS {
        // Forward-difference Jacobian.
        let m = x.len();
        let mut jac = DMatrix::zeros(r.len(), m);
        for j in 0..m {
            let h = 1e-7 * x[j].abs().max(1e-3);
            let mut xp = x.clone();
            xp[j] += h;
            let rp = prob.residuals(&xp);
            jac.set_column(j, &((rp - &r) / h));
        }
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * &r;
        let mut improved = false;
        while lambda < 1e12 {
            let mut a = jtj.clone();
            for k in 0..m {
                a[(k, k)] += lambda * (jtj[(k, k)] + 1e-12);
            }
            let Some(step) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let xn: Vec<f64> = x.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
            let rn = prob.residuals(&xn);
            let cn = rn.norm_squared();
            if cn.is_finite() && cn < cost {
                let rel = (cost - cn) / cost.max(1e-300);
                x = xn;
                r = rn;
                cost = cn;
                lambda = (lambda / 3.0).max(1e-12);
                improved = rel > 1e-12;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    if cost.is_nan() || cost >= start_cost {
        return None;
    }
    let mut out = vec![*fixed];
    // After a magnitude-only fit the zeros are arbitrary: take the minimum-
    // phase set. After the phase fit they are what the phase asks for (a zero
    // outside the circle is how a causal IIR adds the lag the analog chain
    // has near Nyquist), so leave them.
    out.extend(unpack(&x).into_iter().map(|s| if phase_weight == 0.0 { minimum_phase(s) } else { s }));
    out.iter().all(|s| s.is_stable()).then_some(out)
}

/// Reflect numerator zeros outside the unit circle to 1/z̄, keeping |H|.
fn minimum_phase(s: Biquad) -> Biquad {
    let [b0, b1, b2] = s.b;
    if b0 == 0.0 || !(b0.is_finite() && b1.is_finite() && b2.is_finite()) {
        return s;
    }
    // Zeros of b0 z² + b1 z + b2.
    let disc = Complex::new(b1 * b1 - 4.0 * b0 * b2, 0.0).sqrt();
    let roots = [(-b1 + disc) / (2.0 * b0), (-b1 - disc) / (2.0 * b0)];
    let mut gain = b0;
    let mut zs = [Complex::new(0.0, 0.0); 2];
    for (k, z) in roots.iter().enumerate() {
        let mag = z.norm();
        if mag > 1.0 {
            gain *= mag;
            zs[k] = z.conj().inv();
        } else {
            zs[k] = *z;
        }
    }
    let c1 = -(zs[0] + zs[1]);
    let c2 = zs[0] * zs[1];
    Biquad { b: [gain, gain * c1.re, gain * c2.re], a: s.a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflection_keeps_magnitude() {
        let s = Biquad { b: [0.2, -1.0, 0.5], a: [1.0, -0.5, 0.2] };
        let m = minimum_phase(s);
        for om in [0.1, 1.0, 2.5] {
            assert!((s.response(om).norm() - m.response(om).norm()).abs() < 1e-12);
        }
    }
}
