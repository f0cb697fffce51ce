//! The stepped Monte-Carlo run: classical RK4 of the compiled model, fused
//! with the weighting filters, for several realisations at once.
//!
//! The general loop ([`crate::stepper::run`]) serves every run the package
//! simulates (any road, speed profiles, recorded histories). A Monte-Carlo
//! run needs much less: constant speed, the road at the RK4 half-step nodes
//! ([`StageRoadPlan`]), the vertical sensors at the step points. This kernel
//! integrates exactly what the general loop integrates, restricted to the
//! model's active coordinates q (n ≤ 6):
//!
//! ```text
//! q̈ = −M⁻¹K q − M⁻¹C q̇ + Σ_t M⁻¹J_tᵀ (F_t − F_t,static)
//! δ_t = δ_t,0 + h_t − J_t q,   δ̇_t = ḣ_t − J_t q̇
//! F_t = a1 δ + a2 δ|δ| + c δ̇      (linear tires: a2 = 0)
//! unilateral: F_t = max(F_t, 0) if δ_t > 0, else 0        (at every RK4 stage)
//! ```
//!
//! with the same stages, the same operation order per coordinate and the same
//! records (sensor accelerations and tire forces at each step's first stage).
//!
//! Lanes: `L` realisations advance together, each quantity held as `[f64; L]`,
//! so the stage arithmetic, the tire law (the clamp is a lane-wise select) and
//! the filter cascades run lane-wise on the CPU's vector units
//! ([`crate::sweep::lanes`]). Each lane performs exactly the operations a lone
//! realisation performs and no value crosses lanes, so a realisation's figures
//! are the same bits whatever lane or group it runs in (tests compare).

// Lane loops index several arrays in step (q[i][l], qd[i][l], …): plainer than zips.
#![allow(clippy::needless_range_loop)]
use crate::comfort::biquad::Biquad;
use crate::model::assemble::CompiledModel;
use crate::model::params::{Contact, TireLaw};
use crate::sweep::lanes::{fused_available, Fused, MulAdd, Plain};
use crate::sweep::stage_road::{CoarseRoad, NodeInputs, StageRoadPlan, StageRoadScratch, N_QUANTITIES};

/// Realisations per lane group (four f64 per 256-bit vector).
pub const LANES: usize = 4;

/// Steps per block of road nodes filled at once.
const BLOCK_STEPS: usize = 256;

/// One tire's law and statics.
#[derive(Debug, Clone, Copy)]
struct TireCoeffs {
    a1: f64,
    a2: f64,
    c: f64,
    delta0: f64,
    static_load: f64,
    unilateral: bool,
}

/// The model over its `N` active coordinates.
#[derive(Debug, Clone)]
pub struct StepModel<const N: usize> {
    stiffness: [[f64; N]; N],
    damping: [[f64; N]; N],
    tire_accel: [[f64; N]; 2],
    hub: [[f64; N]; 2],
    tire: [TireCoeffs; 2],
    sensor: [[f64; N]; 4],
    active: [usize; N],
    /// The hubs move with bounce and pitch only (their rows vanish beyond the first two).
    hubs_on_body: bool,
    /// Springs or dampers besides the tires (a rigid rider has none).
    frame: bool,
    /// A tire has a quadratic term (a2 ≠ 0).
    quadratic: bool,
}

impl<const N: usize> StepModel<N> {
    /// The model restricted to its active coordinates; `None` if there are not N.
    #[must_use]
    pub fn new(model: &CompiledModel) -> Option<Self> {
        let idx: Vec<usize> = (0..model.active.len()).filter(|&i| model.active[i]).collect();
        if idx.len() != N {
            return None;
        }
        let active: [usize; N] = std::array::from_fn(|i| idx[i]);
        let row = |v: &crate::model::DofVector| -> [f64; N] { std::array::from_fn(|i| v[active[i]]) };
        let tire = |t: usize| {
            let el = &model.tires[t];
            let (a1, a2) = match el.tire.law {
                TireLaw::Linear { k_n_per_m } => (k_n_per_m, 0.0),
                TireLaw::Quadratic { a1_n_per_m, a2_n_per_m2 } => (a1_n_per_m, a2_n_per_m2),
            };
            TireCoeffs {
                a1,
                a2,
                c: el.tire.c_ns_per_m,
                delta0: el.static_deflection_m,
                static_load: el.static_load_n,
                unilateral: el.tire.contact == Contact::Unilateral,
            }
        };
        let stiffness: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|l| model.minv_k[(active[i], active[l])]));
        let damping: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|l| model.minv_c[(active[i], active[l])]));
        let hub = [row(&model.tires[0].hub_row), row(&model.tires[1].hub_row)];
        // Skipping exact zeros changes no bit (x + 0·y = x for finite y).
        let hubs_on_body = N >= 2 && active[0] == 0 && active[1] == 1 && hub.iter().all(|h| h[2..].iter().all(|&v| v == 0.0));
        let frame = stiffness.iter().chain(&damping).any(|r| r.iter().any(|&v| v != 0.0));
        Some(Self {
            stiffness,
            damping,
            tire_accel: [row(&model.tires[0].accel_per_newton), row(&model.tires[1].accel_per_newton)],
            hub,
            tire: [tire(0), tire(1)],
            sensor: std::array::from_fn(|s| row(&model.sensors.vertical[s].1)),
            active,
            hubs_on_body,
            frame,
            quadratic: [tire(0), tire(1)].iter().any(|t| t.a2 != 0.0),
        })
    }

    /// Active coordinate indices (into the model's generalised coordinates).
    #[must_use]
    pub fn active(&self) -> &[usize; N] {
        &self.active
    }

    /// q̈ and the tire forces at state (q, q̇) and road inputs `u`. Every loop
    /// runs over the lanes innermost, so each line is one vector operation.
    #[inline(always)]
    fn rate<M: MulAdd, const L: usize, const QUAD: bool>(
        &self,
        q: &[[f64; L]; N],
        qd: &[[f64; L]; N],
        u: &NodeInputs<L>,
        qdd: &mut [[f64; L]; N],
        forces: &mut [[f64; L]; 2],
    ) {
        for (t, (tc, hub)) in self.tire.iter().zip(&self.hub).enumerate() {
            // The hub's displacement and rate as two half sums each, so the
            // dependency chain from the stage state is two products deep.
            let (w, wd) = if self.hubs_on_body { hub_dot::<M, 2, N, L>(hub, q, qd) } else { hub_dot::<M, N, N, L>(hub, q, qd) };
            for l in 0..L {
                let d = tc.delta0 + u[2 * t][l] - w[l];
                let dd = u[2 * t + 1][l] - wd[l];
                // Linear tires (`QUAD` false, a2 = 0 exactly): a2·d·|d| + a1·d
                // = a1·d, so skipping the term changes no bit. A compile-time
                // choice: a run-time one inside the lane loop stops the
                // vectorisation (measured 25 % slower).
                let spring = if QUAD { M::mul_add(tc.a2 * d, d.abs(), tc.a1 * d) } else { tc.a1 * d };
                let f = M::mul_add(tc.c, dd, spring);
                // The clamp as a select: no force unless compressed, never a pull.
                let clamped = if d > 0.0 { f.max(0.0) } else { 0.0 };
                forces[t][l] = if tc.unilateral { clamped } else { f };
            }
        }
        let mut df = [[0.0; L]; 2];
        for t in 0..2 {
            for l in 0..L {
                df[t][l] = forces[t][l] - self.tire[t].static_load;
            }
        }
        for i in 0..N {
            let kq = if self.frame { self.frame_row::<M, L>(i, q, qd) } else { [0.0; L] };
            for l in 0..L {
                qdd[i][l] = M::mul_add(self.tire_accel[1][i], df[1][l], M::mul_add(self.tire_accel[0][i], df[0][l], -kq[l]));
            }
        }
    }

    /// Row i of M⁻¹K q + M⁻¹C q̇ as four partial sums (K over the first and the
    /// second half of q, C likewise) added at the end: four short dependency
    /// chains instead of one 2N products long, which the stage would wait on.
    #[inline(always)]
    fn frame_row<M: MulAdd, const L: usize>(&self, i: usize, q: &[[f64; L]; N], qd: &[[f64; L]; N]) -> [f64; L] {
        let h = N / 2;
        let mut acc = [[0.0; L]; 4];
        for j in 0..N {
            let (k, c) = if j < h { (0, 2) } else { (1, 3) };
            for l in 0..L {
                acc[k][l] = M::mul_add(self.stiffness[i][j], q[j][l], acc[k][l]);
                acc[c][l] = M::mul_add(self.damping[i][j], qd[j][l], acc[c][l]);
            }
        }
        std::array::from_fn(|l| (acc[0][l] + acc[1][l]) + (acc[2][l] + acc[3][l]))
    }
}

/// The hub rows' products with (q, q̇) over the first `K` coordinates, each as
/// the sum of two interleaved partial sums (two chains of half the length).
#[inline(always)]
fn hub_dot<M: MulAdd, const K: usize, const N: usize, const L: usize>(
    hub: &[f64; N],
    q: &[[f64; L]; N],
    qd: &[[f64; L]; N],
) -> ([f64; L], [f64; L]) {
    let mut w = [[0.0; L]; 2];
    let mut wd = [[0.0; L]; 2];
    for i in 0..K {
        for l in 0..L {
            w[i % 2][l] = M::mul_add(hub[i], q[i][l], w[i % 2][l]);
            wd[i % 2][l] = M::mul_add(hub[i], qd[i][l], wd[i % 2][l]);
        }
    }
    (std::array::from_fn(|l| w[0][l] + w[1][l]), std::array::from_fn(|l| wd[0][l] + wd[1][l]))
}

/// What a group's run records, per lane: the weighted channels and (if asked) the tire forces
/// at step points 0..=n.
#[derive(Debug, Clone, Default)]
pub struct LaneRecord {
    /// Weighted acceleration per requested channel, m/s².
    pub weighted_ms2: Vec<Vec<f64>>,
    /// Tire forces front and rear, N (empty unless asked).
    pub forces_n: [Vec<f64>; 2],
    /// First step with a non-finite state, if any.
    pub first_non_finite_step: Option<usize>,
}

/// A run's fixed settings: steps, step size, the channels and their weighting.
#[derive(Debug, Clone)]
pub struct RunSetup<'a> {
    /// Steps (the record has n + 1 samples).
    pub n_steps: usize,
    /// RK4 step, s.
    pub dt_s: f64,
    /// Vertical sensor indices to record.
    pub channels: &'a [usize],
    /// The weighting's biquads (the same cascade for every channel).
    pub sections: &'a [Biquad],
    /// Record the tire forces.
    pub forces: bool,
}

#[inline(always)]
fn axpy<M: MulAdd, const N: usize, const L: usize>(y: &[[f64; L]; N], x: &[[f64; L]; N], a: f64) -> [[f64; L]; N] {
    std::array::from_fn(|i| std::array::from_fn(|l| M::mul_add(x[i][l], a, y[i][l])))
}

/// Run the lanes of a group: lane l starts at rest at coordinates `q0[l]`
/// (active ones) on the road `coarse` holds (lane l), and its record goes to
/// `records[l]`. Lanes beyond `records.len()` are padding.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn run_body<M: MulAdd, const N: usize, const L: usize, const QUAD: bool>(
    model: &StepModel<N>,
    road: &StageRoadPlan,
    coarse: &CoarseRoad<L>,
    scratch: &mut StageRoadScratch<L>,
    q0: &[[f64; N]; L],
    setup: &RunSetup<'_>,
    records: &mut [LaneRecord],
) {
    let n = setup.n_steps;
    let dt = setup.dt_s;
    let half = 0.5 * dt;
    let sixth = dt / 6.0;
    let mut q: [[f64; L]; N] = std::array::from_fn(|i| std::array::from_fn(|l| q0[l][i]));
    let mut qd = [[0.0; L]; N];
    let n_ch = setup.channels.len();
    let n_sec = setup.sections.len();
    // Filter state per channel and section: [s0, s1] lane-wise.
    let mut filt = vec![[[0.0; L]; 2]; n_ch * n_sec];
    for rec in records.iter_mut() {
        rec.weighted_ms2.resize(n_ch, Vec::new());
        for w in &mut rec.weighted_ms2 {
            w.clear();
            w.reserve(n + 1);
        }
        for f in &mut rec.forces_n {
            f.clear();
            if setup.forces {
                f.reserve(n + 1);
            }
        }
        rec.first_non_finite_step = None;
    }
    let lanes_used = records.len().min(L);
    road.reset(scratch);
    // On the heap: 2 × 256 + 1 nodes of L lanes.
    #[allow(clippy::useless_vec)]
    let mut nodes = vec![[[0.0; L]; N_QUANTITIES]; 2 * BLOCK_STEPS + 1];
    // The block's records, lane-wise, appended to the lanes' records at its end.
    let mut out_w = vec![[0.0; L]; n_ch * (BLOCK_STEPS + 1)];
    let mut out_f = vec![[[0.0; L]; 2]; if setup.forces { BLOCK_STEPS + 1 } else { 0 }];
    let mut qdd1 = [[0.0; L]; N];
    let mut forces = [[0.0; L]; 2];
    let mut scratch_f = [[0.0; L]; 2];
    let mut first_bad = [f64::INFINITY; L];
    let mut step = 0;
    loop {
        // This block advances `block` steps over nodes 2·step ..= 2·(step + block).
        let block = BLOCK_STEPS.min(n - step);
        let buf = &mut nodes[..2 * block + 1];
        road.fill_body::<M, L>(coarse, 2 * step, buf, scratch);
        let mut recorded = 0;
        for j in 0..=block {
            let at = step + j;
            if j == block && at < n {
                // The block's last node starts the next block.
                break;
            }
            let u0 = &buf[2 * j];
            model.rate::<M, L, QUAD>(&q, &qd, u0, &mut qdd1, &mut forces);
            // Records at the step point (the first stage). A non-finite state has
            // a non-finite sum; the first such step is kept lane-wise (a select).
            let mut sum = [0.0; L];
            for i in 0..N {
                for l in 0..L {
                    sum[l] += q[i][l] + qdd1[i][l];
                }
            }
            for l in 0..L {
                let fresh = !sum[l].is_finite() && first_bad[l] == f64::INFINITY;
                first_bad[l] = if fresh { at as f64 } else { first_bad[l] };
            }
            for (ch, &sensor) in setup.channels.iter().enumerate() {
                let row = &model.sensor[sensor];
                let mut x = [0.0; L];
                for i in 0..N {
                    for l in 0..L {
                        x[l] = M::mul_add(row[i], qdd1[i][l], x[l]);
                    }
                }
                for (sec, z) in setup.sections.iter().zip(&mut filt[ch * n_sec..(ch + 1) * n_sec]) {
                    // Transposed direct form II, as `SosFilter::step`, a lane-wise line each.
                    let y: [f64; L] = std::array::from_fn(|l| M::mul_add(sec.b[0], x[l], z[0][l]));
                    let z0: [f64; L] = std::array::from_fn(|l| M::mul_add(sec.b[1], x[l], M::mul_add(-sec.a[1], y[l], z[1][l])));
                    let z1: [f64; L] = std::array::from_fn(|l| M::mul_add(sec.b[2], x[l], -sec.a[2] * y[l]));
                    *z = [z0, z1];
                    x = y;
                }
                out_w[ch * (BLOCK_STEPS + 1) + j] = x;
            }
            if setup.forces {
                out_f[j] = forces;
            }
            recorded = j + 1;
            if at == n {
                break;
            }
            let (uh, u1) = (&buf[2 * j + 1], &buf[2 * j + 2]);
            // RK4 as `rk4_step_from_k1`, k = (q̇ of the stage, q̈ of the stage),
            // with the weighted sum k1 + (k2 + k3)·2 + k4 built as the stages go.
            let mut stage_q = axpy::<M, N, L>(&q, &qd, half);
            let mut stage_qd = axpy::<M, N, L>(&qd, &qdd1, half);
            let mut stage_qdd = [[0.0; L]; N];
            model.rate::<M, L, QUAD>(&stage_q, &stage_qd, uh, &mut stage_qdd, &mut scratch_f);
            let mut mid_q = stage_qd; // k2 + k3, position part
            let mut mid_qd = stage_qdd;
            stage_q = axpy::<M, N, L>(&q, &stage_qd, half);
            stage_qd = axpy::<M, N, L>(&qd, &stage_qdd, half);
            model.rate::<M, L, QUAD>(&stage_q, &stage_qd, uh, &mut stage_qdd, &mut scratch_f);
            for i in 0..N {
                for l in 0..L {
                    mid_q[i][l] += stage_qd[i][l];
                    mid_qd[i][l] += stage_qdd[i][l];
                }
            }
            stage_q = axpy::<M, N, L>(&q, &stage_qd, dt);
            stage_qd = axpy::<M, N, L>(&qd, &stage_qdd, dt);
            model.rate::<M, L, QUAD>(&stage_q, &stage_qd, u1, &mut stage_qdd, &mut scratch_f);
            for i in 0..N {
                for l in 0..L {
                    q[i][l] = M::mul_add(qd[i][l] + mid_q[i][l] * 2.0 + stage_qd[i][l], sixth, q[i][l]);
                    qd[i][l] = M::mul_add(qdd1[i][l] + mid_qd[i][l] * 2.0 + stage_qdd[i][l], sixth, qd[i][l]);
                }
            }
        }
        for (l, rec) in records.iter_mut().enumerate().take(lanes_used) {
            for (ch, w) in rec.weighted_ms2.iter_mut().enumerate() {
                w.extend(out_w[ch * (BLOCK_STEPS + 1)..ch * (BLOCK_STEPS + 1) + recorded].iter().map(|x| x[l]));
            }
            if setup.forces {
                for (t, f) in rec.forces_n.iter_mut().enumerate() {
                    f.extend(out_f[..recorded].iter().map(|x| x[t][l]));
                }
            }
        }
        step += block;
        if step >= n {
            break;
        }
    }
    for (rec, &bad) in records.iter_mut().zip(&first_bad) {
        rec.first_non_finite_step = bad.is_finite().then_some(bad as usize);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,fma")]
#[allow(clippy::too_many_arguments)]
fn run_fused<const N: usize, const L: usize, const QUAD: bool>(
    model: &StepModel<N>,
    road: &StageRoadPlan,
    coarse: &CoarseRoad<L>,
    scratch: &mut StageRoadScratch<L>,
    q0: &[[f64; N]; L],
    setup: &RunSetup<'_>,
    records: &mut [LaneRecord],
) {
    run_body::<Fused, N, L, QUAD>(model, road, coarse, scratch, q0, setup, records);
}

/// Run a lane group (lane l from coordinates `q0[l]` on the road `coarse`
/// holds, recording into `records[l]`), compiled for AVX + FMA where the CPU
/// has them ([`crate::sweep::lanes`]).
pub fn run_group<const N: usize, const L: usize>(
    model: &StepModel<N>,
    road: &StageRoadPlan,
    coarse: &CoarseRoad<L>,
    scratch: &mut StageRoadScratch<L>,
    q0: &[[f64; N]; L],
    setup: &RunSetup<'_>,
    records: &mut [LaneRecord],
) {
    #[cfg(target_arch = "x86_64")]
    if fused_available() {
        // SAFETY: the CPU has AVX and FMA (checked just above), the only
        // requirement `run_fused`'s target features add.
        unsafe {
            if model.quadratic {
                run_fused::<N, L, true>(model, road, coarse, scratch, q0, setup, records);
            } else {
                run_fused::<N, L, false>(model, road, coarse, scratch, q0, setup, records);
            }
        }
        return;
    }
    if model.quadratic {
        run_body::<Plain, N, L, true>(model, road, coarse, scratch, q0, setup, records);
    } else {
        run_body::<Plain, N, L, false>(model, road, coarse, scratch, q0, setup, records);
    }
}
