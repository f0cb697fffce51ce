//! Exact fast evaluation of a sum of sines on a uniform grid.
//!
//! On `x_k = x_b + k δ` the sum is a chirp-z transform of the line
//! coefficients `c_j = A_j e^{−iφ_j}` (Ω_j = Ω1 + j ΔΩ, θ = ΔΩ δ):
//!
//! ```text
//! G_k = Σ_j c_j e^{iΩ_j x_k} = e^{iΩ1 kδ} Σ_j a_j e^{iθ jk},   a_j = c_j e^{iΩ_j x_b}
//! jk  = (j² + k² − (k − j)²) / 2                                (Bluestein)
//! G_k = e^{iΩ1 kδ + iθk²/2} Σ_j (a_j e^{iθj²/2}) e^{−iθ(k−j)²/2}
//! h_k = Im G_k,   (dh/dx)_k = Re G'_k  with c'_j = Ω_j c_j
//! ```
//!
//! The convolution is done by FFT, block by block ([`ChirpPlan`]), so the
//! chirp phases stay small and the kernel's FFT is computed once. No approximation is made: the
//! result equals direct evaluation up to round-off (tests: < 1e-9 of
//! Σ|A_i|, about 1e-13 in practice). Cost: O(log L) per point instead of N sin/cos.
//!
//! A simulation at step dt and constant speed v queries the front contact at
//! `x0 + m v dt/2` (RK4 stages t, t + dt/2, t + dt) and the rear one at the
//! same positions minus the wheelbase: two grids of spacing `v dt / 2`
//! ([`SampledGrid`]) answer every query from the table.

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::road::chirp::ChirpPlan;
use crate::road::iso8608::Realisation;

/// A uniform grid `start_x_m + k dx_m`, k < count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// First node, m.
    pub start_x_m: f64,
    /// Spacing, m (> 0).
    pub dx_m: f64,
    /// Number of nodes (>= 1).
    pub count: usize,
}

impl GridSpec {
    /// Node `k`, m.
    #[inline]
    #[must_use]
    pub fn node_m(&self, k: usize) -> f64 {
        self.start_x_m + k as f64 * self.dx_m
    }
}

/// Height and slope of `real` on `grid` by the block chirp-z transform
/// ([`ChirpPlan`]): `h_k = Im Σ c_j e^{iΩ_j x_k}` and
/// `(dh/dx)_k = Im Σ (iΩ_j c_j) e^{iΩ_j x_k}`, `c_j = A_j e^{−iφ_j}`.
#[must_use]
pub fn sample_fast(real: &Realisation, grid: &GridSpec) -> (Vec<f64>, Vec<f64>) {
    let n = real.omega_rad_per_m.len();
    let count = grid.count;
    let mut h = vec![0.0; count];
    let mut s = vec![0.0; count];
    if n == 0 || count == 0 {
        return (h, s);
    }
    let plan = ChirpPlan::new(n, real.omega_min_rad_per_m * grid.dx_m, real.delta_omega_rad_per_m * grid.dx_m, count);
    let coef: Vec<Complex<f64>> = real
        .amplitude_m
        .iter()
        .zip(&real.phase_rad)
        .zip(&real.omega_rad_per_m)
        .map(|((&a, &p), &w)| {
            let (si, co) = (w * grid.start_x_m - p).sin_cos();
            Complex::new(co, si) * a
        })
        .collect();
    let coef_slope: Vec<Complex<f64>> = coef.iter().zip(&real.omega_rad_per_m).map(|(c, &w)| c * Complex::new(0.0, w)).collect();
    let mut scratch = plan.scratch();
    plan.eval_im(&coef, &mut h, &mut scratch);
    plan.eval_im(&coef_slope, &mut s, &mut scratch);
    (h, s)
}

/// Height and slope of `real` on `grid` by direct summation (reference path).
#[must_use]
pub fn sample_direct(real: &Realisation, grid: &GridSpec) -> (Vec<f64>, Vec<f64>) {
    (0..grid.count).map(|k| real.direct(grid.node_m(k))).unzip()
}

/// A precomputed grid of heights and slopes answering queries at its nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledGrid {
    /// The grid.
    pub grid: GridSpec,
    /// Heights at the nodes, m.
    pub h_m: Vec<f64>,
    /// Slopes at the nodes.
    pub slope: Vec<f64>,
}

/// A query within this fraction of a spacing from a node is a node query:
/// x = x0 + v t carries round-off of ~1e-16 |x|; the first-order correction
/// below leaves an error of curvature × (1e-6 dx)² / 2, far under 1e-9.
const SNAP_FRACTION: f64 = 1e-6;

impl SampledGrid {
    /// Build by the fast path.
    #[must_use]
    pub fn new(real: &Realisation, grid: GridSpec) -> Self {
        let (h_m, slope) = sample_fast(real, &grid);
        Self { grid, h_m, slope }
    }

    /// (h, slope) if `x_m` sits on a node, else `None`.
    #[inline]
    #[must_use]
    pub fn lookup(&self, x_m: f64) -> Option<(f64, f64)> {
        let u = (x_m - self.grid.start_x_m) / self.grid.dx_m;
        let k = u.round();
        if !((u - k).abs() <= SNAP_FRACTION && k >= 0.0 && (k as usize) < self.h_m.len()) {
            return None;
        }
        let k = k as usize;
        let d = x_m - self.grid.node_m(k);
        Some((self.h_m[k] + self.slope[k] * d, self.slope[k]))
    }
}
