//! Exact evaluation of a sum of uniformly spaced complex exponentials on a
//! uniform grid, the kernel of every fast path in the package:
//!
//! ```text
//! out_k = Im Σ_j c_j e^{i ω_j k},   ω_j = ω0 + j θ,   j < N,   k < K
//! ```
//!
//! (a road `Σ A sin(Ω x − φ)` on `x_k = x_s + k δ` is `c_j = A_j e^{i(Ω_j x_s − φ_j)}`,
//! `ω0 = Ω1 δ`, `θ = ΔΩ δ`; a linear system's steady-state response to that road
//! is the same sum with `c_j` times the line's complex gain).
//!
//! Bluestein: `jk = (j² + k² − (k − j)²)/2`, so
//! `Σ_j a_j e^{iθjk} = e^{iθk²/2} Σ_j (a_j e^{iθj²/2}) e^{−iθ(k−j)²/2}`,
//! a convolution done by FFT block by block: B outputs per block of FFT size
//! L ≥ N + B − 1, the block's start `k0` folded into `a_j = c_j e^{iω_j k0}`
//! so the chirp phases stay small (θk² with k < B). The kernel's FFT, the
//! chirps and the FFT plans depend only on (N, ω0, θ, K): a [`ChirpPlan`] is
//! built once and reused for every realisation. No approximation is made: the
//! result equals direct evaluation up to round-off (tests: ~1e-13 of Σ|c_j|).

use std::sync::Arc;

use nalgebra::Complex;
use rustfft::{Fft, FftPlanner};

type C64 = Complex<f64>;

fn cis(phase: f64) -> C64 {
    let (s, c) = phase.sin_cos();
    C64::new(c, s)
}

/// Everything fixed for one (N, ω0, θ, K).
#[derive(Clone)]
pub struct ChirpPlan {
    n_lines: usize,
    count: usize,
    block: usize,
    omega0: f64,
    theta: f64,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    /// FFT of the kernel e^{−iθm²/2}, m ∈ [−(N−1), B−1], stored circularly, times 1/L.
    kernel_hat: Vec<C64>,
    /// e^{iθj²/2}, j < N.
    chirp_j: Vec<C64>,
    /// e^{i(ω0 k + θk²/2)}, k < B.
    post_k: Vec<C64>,
    scratch_len: usize,
}

impl std::fmt::Debug for ChirpPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChirpPlan")
            .field("n_lines", &self.n_lines)
            .field("count", &self.count)
            .field("block", &self.block)
            .field("fft_len", &self.kernel_hat.len())
            .finish_non_exhaustive()
    }
}

impl ChirpPlan {
    /// Plan `count` outputs of `n_lines` lines at `ω_j = omega0_rad + j theta_rad`
    /// (radians per grid step).
    #[must_use]
    pub fn new(n_lines: usize, omega0_rad: f64, theta_rad: f64, count: usize) -> Self {
        let n = n_lines.max(1);
        // FFT size ≥ 4N keeps ≥ 3/4 of each transform as output; capped by need.
        let l = (n + count.max(1) - 1).min(4 * n).max(16).next_power_of_two();
        Self::with_fft_len(n_lines, omega0_rad, theta_rad, count, l)
    }

    /// As [`Self::new`] with FFT size `fft_len` (raised to at least N + 1;
    /// for benchmarks of the block size).
    #[must_use]
    pub fn with_fft_len(n_lines: usize, omega0_rad: f64, theta_rad: f64, count: usize, fft_len: usize) -> Self {
        let n = n_lines.max(1);
        let l = fft_len.max(n + 1);
        let block = l + 1 - n;
        let mut planner = FftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(l);
        let inverse = planner.plan_fft_inverse(l);
        let mut kernel_hat = vec![C64::new(0.0, 0.0); l];
        for m in -(n as i64 - 1)..(block as i64) {
            let mf = m as f64;
            kernel_hat[m.rem_euclid(l as i64) as usize] = cis(-0.5 * theta_rad * mf * mf);
        }
        forward.process(&mut kernel_hat);
        let scale = 1.0 / l as f64;
        kernel_hat.iter_mut().for_each(|z| *z *= scale);
        let chirp_j = (0..n).map(|j| cis(0.5 * theta_rad * (j * j) as f64)).collect();
        let post_k = (0..block)
            .map(|k| {
                let kf = k as f64;
                cis(omega0_rad * kf + 0.5 * theta_rad * kf * kf)
            })
            .collect();
        let scratch_len = forward.get_inplace_scratch_len().max(inverse.get_inplace_scratch_len());
        Self { n_lines, count, block, omega0: omega0_rad, theta: theta_rad, forward, inverse, kernel_hat, chirp_j, post_k, scratch_len }
    }

    /// Number of outputs.
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }

    /// Working memory for [`Self::eval_im`] (one per thread, reusable).
    #[must_use]
    pub fn scratch(&self) -> ChirpScratch {
        ChirpScratch {
            buf: vec![C64::new(0.0, 0.0); self.kernel_hat.len()],
            fft: vec![C64::new(0.0, 0.0); self.scratch_len],
            pre: vec![C64::new(0.0, 0.0); self.n_lines],
        }
    }

    /// `out[k] = Im Σ_j coef[j] e^{iω_j k}` for `k < min(count, out.len())`.
    /// `coef` must hold `n_lines` values (missing ones count as zero).
    pub fn eval_im(&self, coef: &[C64], out: &mut [f64], scratch: &mut ChirpScratch) {
        let count = self.count.min(out.len());
        let n = self.n_lines.min(coef.len());
        if n == 0 {
            out[..count].iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        let ChirpScratch { buf, fft, pre } = scratch;
        pre.resize(n, C64::new(0.0, 0.0));
        for ((p, c), cj) in pre.iter_mut().zip(coef).zip(&self.chirp_j) {
            *p = c * cj;
        }
        let mut k0 = 0;
        while k0 < count {
            // a_j = c_j e^{iω_j k0} e^{iθj²/2}; e^{iθ j k0} by recurrence in j,
            // anchored exactly at every block (error ≤ N ulp, no drift over blocks).
            let lead = cis(self.omega0 * k0 as f64);
            let step = cis(self.theta * k0 as f64);
            let mut rot = lead;
            for (b, p) in buf[..n].iter_mut().zip(pre.iter()) {
                *b = p * rot;
                rot *= step;
            }
            buf[n..].fill(C64::new(0.0, 0.0));
            self.forward.process_with_scratch(buf, fft);
            for (z, kv) in buf.iter_mut().zip(&self.kernel_hat) {
                *z *= kv;
            }
            self.inverse.process_with_scratch(buf, fft);
            let take = self.block.min(count - k0);
            // Im(b p) = b.re p.im + b.im p.re: half a complex product.
            for ((o, b), p) in out[k0..k0 + take].iter_mut().zip(&buf[..take]).zip(&self.post_k) {
                *o = b.re * p.im + b.im * p.re;
            }
            k0 += take;
        }
    }
}

/// Reusable buffers of one evaluation.
#[derive(Debug, Clone)]
pub struct ChirpScratch {
    buf: Vec<C64>,
    fft: Vec<C64>,
    /// c_j e^{iθj²/2}.
    pre: Vec<C64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn direct(coef: &[C64], omega0: f64, theta: f64, k: usize) -> f64 {
        coef.iter().enumerate().map(|(j, c)| (c * cis((omega0 + j as f64 * theta) * k as f64)).im).sum()
    }

    #[test]
    fn equals_direct_summation_across_blocks() {
        for (n, count) in [(1usize, 5usize), (7, 300), (200, 5000), (33, 1)] {
            let coef: Vec<C64> = (0..n).map(|j| C64::new((j as f64 * 0.7).sin(), (j as f64 * 1.3).cos())).collect();
            let (omega0, theta) = (0.0123, 0.00071);
            let plan = ChirpPlan::new(n, omega0, theta, count);
            let mut out = vec![0.0; count];
            plan.eval_im(&coef, &mut out, &mut plan.scratch());
            let bound: f64 = coef.iter().map(|c| c.norm()).sum();
            for k in (0..count).step_by(7).chain([count - 1]) {
                let err = (out[k] - direct(&coef, omega0, theta, k)).abs();
                assert!(err < 1e-12 * bound, "n {n} count {count} k {k}: {err}");
            }
        }
    }
}
