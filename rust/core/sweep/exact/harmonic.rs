//! The linear RK4 map driven by a sum of sines, evaluated exactly without
//! stepping: steady state by line gains, plus the start transient.
//!
//! A linear model's RK4 step is the linear map
//! `y_{n+1} = P y_n + G0 u_n + G½ u_{n+½} + G1 u_{n+1}` ([`LinearStep`]), and an
//! ISO 8608 road seen from the front contact `x_f(n) = x_f0 + n v dt` is
//! `u = Im Σ_j γ_j U_j e^{iω_j n}` with `γ_j = A_j e^{i(Ω_j x_f0 − φ_j)}`,
//! `ω_j = Ω_j v dt` and, per line, the input phasor
//! `U_j = [1, iΩ_j v, e^{−iΩ_j b}, iΩ_j v e^{−iΩ_j b}]` (front height and rate, rear
//! height and rate; b the wheelbase). With `z = e^{iω_j}`:
//!
//! ```text
//! y_n   = Im Σ_j γ_j Y_j z^n + P^n e_0,     (zI − P) Y_j = (G0 + G½ z^½ + G1 z) U_j
//! a_n   = C y_n + D u_n,                    A_j = C Y_j + D U_j
//! w_n   = Im Σ_j γ_j H_W(z) A_j z^n + d_n   (weighted; H_W the digital weighting)
//! ΔF_n  = Im Σ_j γ_j (Cf Y_j + Df U_j) z^n + Cf P^n e_0
//! ```
//!
//! `e_0 = y_0 − Im Σ γ_j Y_j` is the start state (rest on the road under the
//! contacts, as the stepping loops start) minus the steady state, and `d_n` the
//! weighting filter run from state `−(its steady-state state at n = 0)` on the
//! transient input `C P^n e_0`. The sums over lines are chirp-z evaluations
//! ([`ChirpPlan`], the plan shared by every realisation of a point).
//!
//! The transient is the free response of a small linear system (the map's
//! state and, per channel, the filter's), so it is linear in its start state
//! ε: its output at step `bB + k` is `Σ_i ε_b[i] M_i[k]` with `M_i` the first B
//! outputs from unit state i and `ε_{b+1} = Φ^B ε_b`, both computed once per
//! plan. Per realisation that is an AXPY per state and block, until ε has
//! decayed below 1e-16 of the response's scale (lightly damped scooters ring
//! for tens of seconds; stepping that transient cost as much as the rest).
//! Nothing is approximated: the sequences equal what stepping the map and the
//! filter gives, up to round-off (tests compare).

use nalgebra::{Complex, DMatrix, DVector, SMatrix, SVector};

use crate::comfort::biquad::Biquad;
use crate::comfort::SosFilter;
use crate::model::linear_rk4::{LinearStep, N_INPUTS};
use crate::road::chirp::{ChirpPlan, ChirpScratch};
use crate::road::iso8608::Realisation;

type C64 = Complex<f64>;

/// Decay level (relative to the response's scale) at which the transient stops.
const TRANSIENT_TOL: f64 = 1e-16;

/// Outputs per transient block.
const TRANSIENT_BLOCK: usize = 512;

/// The free response of a linear system in blocks: `cols[i][k]` is output k
/// from unit start state i, `phi_block` the state map over one block.
#[derive(Debug, Clone)]
struct BlockResponse {
    cols: Vec<Vec<f64>>,
    phi_block: DMatrix<f64>,
}

impl BlockResponse {
    /// From a step `(state) -> output` that advances the state in place.
    fn new(dim: usize, mut step: impl FnMut(&mut [f64]) -> f64) -> Self {
        let mut cols = Vec::with_capacity(dim);
        let mut phi_block = DMatrix::<f64>::zeros(dim, dim);
        for i in 0..dim {
            let mut x = vec![0.0; dim];
            x[i] = 1.0;
            cols.push((0..TRANSIENT_BLOCK).map(|_| step(&mut x)).collect());
            phi_block.set_column(i, &DVector::from_vec(x));
        }
        Self { cols, phi_block }
    }

    /// Add the free response from `x` to `out` until `x` has decayed below
    /// `tol`; returns the number of outputs covered.
    fn add_to(&self, mut x: DVector<f64>, tol: f64, out: &mut [f64]) -> usize {
        let mut start = 0;
        while start < out.len() && x.amax() > tol {
            let take = TRANSIENT_BLOCK.min(out.len() - start);
            let dst = &mut out[start..start + take];
            for (xi, col) in x.iter().zip(&self.cols) {
                for (d, m) in dst.iter_mut().zip(col) {
                    *d += xi * m;
                }
            }
            x = &self.phi_block * x;
            start += take;
        }
        start
    }
}

/// Everything fixed for one (model, weighting, channels, speed, dt, run length).
#[derive(Debug, Clone)]
pub struct HarmonicPlan<const N: usize> {
    chirp: ChirpPlan,
    omega_line_rad_per_m: Vec<f64>,
    front_start_x_m: f64,
    /// Steady-state state phasor per line (for γ = 1).
    state_gain: Vec<SVector<C64, N>>,
    /// Weighted output gain per requested channel and line.
    channel_gain: Vec<Vec<C64>>,
    /// Steady-state filter state phasors per channel, line and section.
    filter_state_gain: Vec<Vec<Vec<[C64; 2]>>>,
    /// Tire force deviation gain per wheel and line.
    force_gain: [Vec<C64>; 2],
    /// Free response of (map state, channel's filter state) per channel.
    channel_transient: Vec<BlockResponse>,
    /// Free response of the tire forces to the map state (if forces are planned).
    force_transient: Option<[BlockResponse; 2]>,
    static_load_n: [f64; 2],
    n_sections: usize,
}

/// The sequences of one run at its step points n = 0..=n_steps.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicRun {
    /// Weighted acceleration per requested channel, m/s².
    pub weighted_ms2: Vec<Vec<f64>>,
    /// Total tire forces, front and rear, N (if planned).
    pub forces_n: Option<[Vec<f64>; 2]>,
    /// Step points the transient covered (it had decayed below 1e-16 after them).
    pub transient_steps: usize,
}

/// Steady-state phasors of a DF2T cascade: per section (state 0, state 1)
/// before the sample, and the cascade's output, for input phasor `x`.
fn sos_phasors(sections: &[Biquad], omega: f64, x: C64) -> (Vec<[C64; 2]>, C64) {
    let z = C64::from_polar(1.0, omega);
    let mut v = x;
    let mut states = Vec::with_capacity(sections.len());
    for s in sections {
        let y = s.response(omega) * v;
        // y_n = b0 x_n + s0_n;  s1_{n+1} = b2 x_n − a2 y_n.
        states.push([y - v * s.b[0], (v * s.b[2] - y * s.a[2]) / z]);
        v = y;
    }
    (states, v)
}

impl<const N: usize> HarmonicPlan<N> {
    /// Plan for `count` step points of runs whose front contact starts at
    /// `front_start_x_m` and moves at `speed_mps`, rear `wheelbase_m` behind;
    /// `sections` the digital weighting applied to the vertical sensors
    /// `channels` (indices into `lin.c`); tire forces too if `with_forces`.
    /// `None` when a line resonates with the map (|z| = 1 eigenvalue:
    /// undamped models), left to the stepping path.
    #[allow(clippy::too_many_arguments)]
    #[must_use]
    pub fn new(
        lin: &LinearStep<N>,
        sections: &[Biquad],
        channels: &[usize],
        omega_line_rad_per_m: &[f64],
        speed_mps: f64,
        dt_s: f64,
        front_start_x_m: f64,
        wheelbase_m: f64,
        count: usize,
        with_forces: bool,
    ) -> Option<Self> {
        let n_lines = omega_line_rad_per_m.len();
        let step_m = speed_mps * dt_s;
        let omega0 = omega_line_rad_per_m.first().map_or(0.0, |w| w * step_m);
        // The lines are uniformly spaced; the spacing from the ends (round-off
        // of one line over N − 1 gaps, not of one gap times N).
        let theta =
            if n_lines > 1 { (omega_line_rad_per_m[n_lines - 1] - omega_line_rad_per_m[0]) / (n_lines - 1) as f64 * step_m } else { 0.0 };
        let to_c = |m: &SMatrix<f64, N, N_INPUTS>| m.map(|v| C64::new(v, 0.0));
        let g: [SMatrix<C64, N, N_INPUTS>; 3] = [to_c(&lin.g[0]), to_c(&lin.g[1]), to_c(&lin.g[2])];
        let p_c = lin.p.map(|v| C64::new(v, 0.0));
        let mut state_gain = Vec::with_capacity(n_lines);
        let mut channel_gain = vec![Vec::with_capacity(n_lines); channels.len()];
        let mut filter_state_gain = vec![Vec::with_capacity(n_lines); channels.len()];
        let mut force_gain = [Vec::with_capacity(n_lines), Vec::with_capacity(n_lines)];
        for &big_omega in omega_line_rad_per_m {
            let w = big_omega * step_m;
            let z = C64::from_polar(1.0, w);
            let delay = C64::from_polar(1.0, -big_omega * wheelbase_m);
            let rate = C64::new(0.0, big_omega * speed_mps);
            let u = SVector::<C64, N_INPUTS>::from_column_slice(&[C64::new(1.0, 0.0), rate, delay, rate * delay]);
            let rhs = (g[0] + g[1] * C64::from_polar(1.0, 0.5 * w) + g[2] * z) * u;
            // Plan-time only: a dynamic LU (const-generic LU needs typenum bounds).
            let a = DMatrix::<C64>::from_fn(N, N, |r, c| if r == c { z - p_c[(r, c)] } else { -p_c[(r, c)] });
            let y = SVector::<C64, N>::from_column_slice(a.lu().solve(&DVector::from_column_slice(rhs.as_slice()))?.as_slice());
            if !y.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
                return None;
            }
            let dot = |row: &SVector<f64, N>, v: &SVector<C64, N>| row.iter().zip(v.iter()).map(|(r, x)| x * *r).sum::<C64>();
            let dot_u = |row: &SVector<f64, N_INPUTS>| row.iter().zip(u.iter()).map(|(r, x)| x * *r).sum::<C64>();
            for (ch, &s) in channels.iter().enumerate() {
                let accel = dot(&lin.c[s], &y) + dot_u(&lin.d[s]);
                let (states, out) = sos_phasors(sections, w, accel);
                channel_gain[ch].push(out);
                filter_state_gain[ch].push(states);
            }
            for (gain, (cf, df)) in force_gain.iter_mut().zip(lin.cf.iter().zip(&lin.df)) {
                gain.push(dot(cf, &y) + dot_u(df));
            }
            state_gain.push(y);
        }
        let n_sections = sections.len();
        let advance = |x: &mut [f64]| {
            let e = lin.p * SVector::<f64, N>::from_column_slice(&x[..N]);
            x[..N].copy_from_slice(e.as_slice());
        };
        let channel_transient = channels
            .iter()
            .map(|&s| {
                BlockResponse::new(N + 2 * n_sections, |x| {
                    let e = SVector::<f64, N>::from_column_slice(&x[..N]);
                    let state = x[N..].chunks(2).map(|c| [c[0], c[1]]).collect();
                    let mut filter = SosFilter::with_state(sections.to_vec(), state);
                    let out = filter.step(lin.c[s].dot(&e));
                    for (dst, src) in x[N..].chunks_mut(2).zip(filter.state()) {
                        dst.copy_from_slice(src);
                    }
                    advance(x);
                    out
                })
            })
            .collect();
        let force_transient = with_forces.then(|| {
            [0, 1].map(|t| {
                BlockResponse::new(N, |x| {
                    let out = lin.cf[t].dot(&SVector::<f64, N>::from_column_slice(x));
                    advance(x);
                    out
                })
            })
        });
        Some(Self {
            chirp: ChirpPlan::new(n_lines, omega0, theta, count),
            omega_line_rad_per_m: omega_line_rad_per_m.to_vec(),
            front_start_x_m,
            state_gain,
            channel_gain,
            filter_state_gain,
            force_gain,
            channel_transient,
            force_transient,
            static_load_n: lin.static_load_n,
            n_sections,
        })
    }

    /// Expected number of times a tire's steady-state force deviation falls
    /// to minus its static load (where a unilateral wheel lifts) over a run of
    /// `duration_s`, for the road's line amplitudes `amplitude_m` at
    /// `speed_mps`, by Rice's formula for a Gaussian process:
    /// `ν = T/(2π) · σ_Ḟ/σ_F · exp(−F_s²/(2σ_F²))` with `σ_F² = Σ A_j²|g_j|²/2`,
    /// `σ_Ḟ² = Σ A_j²|g_j|² (Ω_j v)²/2` (g_j the line's force gain). The larger of
    /// the two tires; 0 without force gains. Independent of the phases, so a
    /// choice made on it is the same for every realisation.
    #[must_use]
    pub fn expected_lift_offs(&self, amplitude_m: &[f64], speed_mps: f64, duration_s: f64) -> f64 {
        let mut worst = 0.0_f64;
        for (gains, &load) in self.force_gain.iter().zip(&self.static_load_n) {
            let (mut var, mut var_rate) = (0.0, 0.0);
            for ((g, &a), &w) in gains.iter().zip(amplitude_m).zip(&self.omega_line_rad_per_m) {
                let p = 0.5 * a * a * g.norm_sqr();
                var += p;
                var_rate += p * (w * speed_mps).powi(2);
            }
            if var > 0.0 {
                let rate = (var_rate / var).sqrt() / (2.0 * std::f64::consts::PI);
                worst = worst.max(duration_s * rate * (-load * load / (2.0 * var)).exp());
            }
        }
        worst
    }

    /// Working memory (one per thread).
    #[must_use]
    pub fn scratch(&self) -> ChirpScratch {
        self.chirp.scratch()
    }

    /// The sequences of realisation `real` for a run that starts at rest in
    /// state `y0` (the stepping loops' start). With `stop_if_a_wheel_lifts`,
    /// `None` as soon as the forces show a step with a tire force <= 0 (the
    /// linear model does not hold there), before the channels are evaluated.
    #[must_use]
    pub fn run(
        &self,
        real: &Realisation,
        y0: &SVector<f64, N>,
        stop_if_a_wheel_lifts: bool,
        scratch: &mut ChirpScratch,
    ) -> Option<HarmonicRun> {
        let count = self.chirp.count();
        let gamma: Vec<C64> = real
            .amplitude_m
            .iter()
            .zip(&real.phase_rad)
            .zip(&self.omega_line_rad_per_m)
            .map(|((&a, &p), &w)| C64::from_polar(a, w * self.front_start_x_m - p))
            .collect();
        let mut coef = vec![C64::new(0.0, 0.0); gamma.len()];
        let mut eval = |gain: &[C64], out: &mut [f64]| -> f64 {
            let mut scale = 0.0;
            for ((c, g), k) in coef.iter_mut().zip(&gamma).zip(gain) {
                *c = g * k;
                scale += c.norm();
            }
            self.chirp.eval_im(&coef, out, scratch);
            scale
        };

        // Start transient of the map: e_0 = y0 − y_ss(0).
        let mut y_ss = SVector::<f64, N>::zeros();
        let mut scale_e = 0.0_f64;
        for (g, y) in gamma.iter().zip(&self.state_gain) {
            let gy = y * *g;
            y_ss += gy.map(|v| v.im);
            scale_e += gy.iter().map(|v| v.norm()).fold(0.0, f64::max);
        }
        let e0 = y0 - y_ss;
        let scale_e = scale_e.max(e0.amax()).max(f64::MIN_POSITIVE);
        let mut transient_steps = 0;

        let mut forces_n = None;
        if let Some(responses) = &self.force_transient {
            let mut forces = [vec![0.0; count], vec![0.0; count]];
            for (t, (out, response)) in forces.iter_mut().zip(responses).enumerate() {
                eval(&self.force_gain[t], out);
                let steps = response.add_to(DVector::from_column_slice(e0.as_slice()), TRANSIENT_TOL * scale_e, out);
                transient_steps = transient_steps.max(steps);
                let s = self.static_load_n[t];
                out.iter_mut().for_each(|f| *f += s);
                if stop_if_a_wheel_lifts && out.iter().any(|&f| f <= 0.0) {
                    return None;
                }
            }
            forces_n = Some(forces);
        }

        // Channels: steady state, then the transient of (map, filter) from
        // (e_0, minus the filter's steady-state state at n = 0).
        let n_channels = self.channel_gain.len();
        let mut weighted_ms2 = vec![vec![0.0; count]; n_channels];
        for (ch, (gain, out)) in self.channel_gain.iter().zip(weighted_ms2.iter_mut()).enumerate() {
            let scale_w = eval(gain, out);
            let mut x = DVector::<f64>::zeros(N + 2 * self.n_sections);
            x.rows_mut(0, N).copy_from(&e0);
            for (g, states) in gamma.iter().zip(&self.filter_state_gain[ch]) {
                for (s, ph) in states.iter().enumerate() {
                    x[N + 2 * s] -= (ph[0] * g).im;
                    x[N + 2 * s + 1] -= (ph[1] * g).im;
                }
            }
            let scale = scale_e.max(scale_w).max(x.amax());
            let steps = self.channel_transient[ch].add_to(x, TRANSIENT_TOL * scale, out);
            transient_steps = transient_steps.max(steps);
        }
        Some(HarmonicRun { weighted_ms2, forces_n, transient_steps })
    }
}
