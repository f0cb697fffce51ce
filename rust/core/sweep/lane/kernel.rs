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
//! unilateral: F_t if δ_t > 0 and F_t > 0, else 0        (at every RK4 stage)
//! ```
//!
//! The tyre force is the general loop's own law
//! ([`crate::model::tire::TireCoeffs::force`]), run on lane vectors.
//!
//! with the same stages, the same operation order per coordinate and the same
//! samples (sensor accelerations and tire forces at each step's first stage),
//! reduced to the run's figures as it steps ([`crate::sweep::lane::reduce`]).
//!
//! Lanes: `L` realisations advance together in a lane vector
//! ([`crate::sweep::lane::vector`]), so the stage arithmetic, the tire law (the clamp
//! is a lane-wise select) and the filter cascades run on the CPU's vector
//! units. Each lane performs exactly the operations a lone realisation
//! performs and no value crosses lanes, so a realisation's figures are the
//! same bits whatever lane or group it runs in (tests compare).

// Lane loops index several arrays in step (q[i][l], qd[i][l], …): plainer than zips.
#![allow(clippy::needless_range_loop)]
use crate::comfort::biquad::Biquad;
use crate::comfort::{ComfortAccumulator, RunningRms};
use crate::error::Result;
use crate::model::assemble::CompiledModel;
use crate::model::tire::TireCoeffs;
use crate::road_holding::HoldingAccumulator;
use crate::sweep::lane::reduce::{LaneComfort, LaneHolding};
use crate::sweep::lane::stage_road::{CoarseRoad, GridPoint, RoadBlock, StageRoadPlan, StageRoadScratch, N_QUANTITIES};
#[cfg(target_arch = "x86_64")]
use crate::sweep::lane::vector::{fused_available, Avx8};
use crate::sweep::lane::vector::{Arr, Fused, Lanes, Plain};

/// Realisations per lane group. On x86-64, two 256-bit vectors of four f64
/// ([`Avx8`]): one vector's chain left the core idle between its dependent
/// operations. Elsewhere four, the
/// lane loops' width that the compiler keeps in registers.
#[cfg(target_arch = "x86_64")]
pub const LANES: usize = 8;
/// Realisations per lane group (lane loops of four, see the x86-64 value).
#[cfg(not(target_arch = "x86_64"))]
pub const LANES: usize = 4;

/// The exact zeros ([`StepModel::zero_mask`]) every model with the 2-DOF
/// standing rider has (coordinates z, θ, z_a, z_b, φ): the hand-arm angle φ
/// enters the rows of the frame's bounce z and the rider's z_a, z_b through
/// neither a spring nor a damper (M⁻¹K and M⁻¹C rows 0, 2, 3 vanish in
/// column 4), and the tires act on the frame only, whose mass couples to φ
/// alone (the rows of z_a and z_b get no tire force). Skipping a product with
/// an exact zero changes no value (at most a zero's sign); the kernel compiled
/// with this mask skips these ten multiply-adds a stage (of about 70 on this
/// model).
const STANDING_RIDER_ZEROS: u128 = (1 << 4) | (1 << 14) | (1 << 19) | (1 << 40) | (1 << 50) | (1 << 55) | (1 << 74) | (1 << 75);

/// Steps per block of road nodes filled at once.
const BLOCK_STEPS: usize = 256;

/// One tire's law ([`TireCoeffs`], the general loop's) and statics.
#[derive(Debug, Clone, Copy)]
struct TireAtRest {
    law: TireCoeffs,
    delta0: f64,
    static_load: f64,
}

/// The model over its `N` active coordinates.
#[derive(Debug, Clone)]
pub struct StepModel<const N: usize> {
    stiffness: [[f64; N]; N],
    damping: [[f64; N]; N],
    tire_accel: [[f64; N]; 2],
    hub: [[f64; N]; 2],
    tire: [TireAtRest; 2],
    sensor: [[f64; N]; 4],
    active: [usize; N],
    /// The hubs move with bounce and pitch only (their rows vanish beyond the first two).
    hubs_on_body: bool,
    /// And with bounce at unit gain (rows `(1, x_t − x_G, 0, …)`, the frame's).
    unit_hubs: bool,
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
        if idx.len() != N || model.has_extra_terms() {
            return None;
        }
        let active: [usize; N] = std::array::from_fn(|i| idx[i]);
        let row = |v: &crate::model::DofVector| -> [f64; N] { std::array::from_fn(|i| v[active[i]]) };
        let tire = |t: usize| {
            let el = &model.tires[t];
            TireAtRest { law: TireCoeffs::of(&el.tire), delta0: el.static_deflection_m, static_load: el.static_load_n }
        };
        let stiffness: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|l| model.minv_k[(active[i], active[l])]));
        let damping: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|l| model.minv_c[(active[i], active[l])]));
        let hub = [row(&model.tires[0].hub_row), row(&model.tires[1].hub_row)];
        // Skipping exact zeros changes no bit (x + 0·y = x for finite y).
        let hubs_on_body = N >= 2 && active[0] == 0 && active[1] == 1 && hub.iter().all(|h| h[2..].iter().all(|&v| v == 0.0));
        let unit_hubs = hubs_on_body && hub.iter().all(|h| h[0] == 1.0);
        let tire_accel = [row(&model.tires[0].accel_per_newton), row(&model.tires[1].accel_per_newton)];
        let tires = [tire(0), tire(1)];
        let frame = stiffness.iter().chain(&damping).any(|r| r.iter().any(|&v| v != 0.0));
        Some(Self {
            stiffness,
            damping,
            tire_accel,
            hub,
            tire: tires,
            sensor: std::array::from_fn(|s| row(&model.sensors.vertical[s].1)),
            active,
            hubs_on_body,
            unit_hubs,
            frame,
            quadratic: tires.iter().any(|t| t.law.a2 != 0.0),
        })
    }

    /// The exact zeros: bit i·N + j of M⁻¹K, 36 + i·N + j of M⁻¹C, 72 + i of
    /// a row no tire drives.
    #[must_use]
    pub fn zero_mask(&self) -> u128 {
        // 36 bits a matrix hold the kernel's largest N, 6 (`monte_carlo::stepped_runner`).
        debug_assert!(N <= 6, "the mask holds up to 6 coordinates");
        let mut z = 0u128;
        for i in 0..N {
            for j in 0..N {
                z |= u128::from(self.stiffness[i][j] == 0.0) << (i * N + j);
                z |= u128::from(self.damping[i][j] == 0.0) << (36 + i * N + j);
            }
            z |= u128::from(self.tire_accel[0][i] == 0.0 && self.tire_accel[1][i] == 0.0) << (72 + i);
        }
        z
    }

    /// Active coordinate indices (into the model's generalised coordinates).
    #[must_use]
    pub fn active(&self) -> &[usize; N] {
        &self.active
    }

    /// q̈ and the tire forces at state (q, q̇) and road inputs `u` (heights and
    /// rates of the front and rear contact), lane-wise.
    #[inline(always)]
    fn rate<V: Lanes<L>, const L: usize, const QUAD: bool, const Z: u128>(
        &self,
        q: &[V; N],
        qd: &[V; N],
        u: &[V; N_QUANTITIES],
        qdd: &mut [V; N],
        forces: &mut [V; 2],
    ) {
        for (t, (tc, hub)) in self.tire.iter().zip(&self.hub).enumerate() {
            // The hub's displacement and rate as two half sums each, so the
            // dependency chain from the stage state is two products deep. On
            // the frame's rows, 1·q₀ + 0 is q₀: the same sums in fewer operations.
            let (w, wd) = if self.unit_hubs {
                let lever = V::splat(hub[1]);
                (q[0].add(lever.mul(q[1])), qd[0].add(lever.mul(qd[1])))
            } else if self.hubs_on_body {
                hub_dot::<V, 2, N, L>(hub, q, qd)
            } else {
                hub_dot::<V, N, N, L>(hub, q, qd)
            };
            let d = V::splat(tc.delta0).add(u[2 * t]).sub(w);
            let dd = u[2 * t + 1].sub(wd);
            // The general loop's law; linear tires (`QUAD` false, a2 = 0
            // exactly) leave out the quadratic term, which changes no bit.
            forces[t] = tc.law.force::<V, QUAD>(d, dd);
        }
        // Deviations from the static loads (exact where a force is within a
        // factor two of its static load), so q̈'s dynamic part is not rounded
        // beside the static loads' large, cancelling share.
        let df = [forces[0].sub(V::splat(self.tire[0].static_load)), forces[1].sub(V::splat(self.tire[1].static_load))];
        for i in 0..N {
            // A row no tire drives, known at compile time (Z, as [`STANDING_RIDER_ZEROS`]).
            if self.frame && Z & (1 << (72 + i)) != 0 {
                qdd[i] = V::splat(0.0).sub(self.frame_row::<V, L, Z>(i, q, qd));
                continue;
            }
            let (a0, a1) = (V::splat(self.tire_accel[0][i]), V::splat(self.tire_accel[1][i]));
            // Without frame elements `a0·df0 + (0 − 0)` is the product `a0·df0`
            // up to the sign of a zero, which no later sum or comparison sees:
            // one dependent operation less in the stage's chain.
            let first = if self.frame { a0.mul_add(df[0], V::splat(0.0).sub(self.frame_row::<V, L, Z>(i, q, qd))) } else { a0.mul(df[0]) };
            qdd[i] = a1.mul_add(df[1], first);
        }
    }

    /// Row i of M⁻¹K q + M⁻¹C q̇ as four partial sums (K over the first and the
    /// second half of q, C likewise) added at the end: four short dependency
    /// chains instead of one 2N products long, which the stage would wait on.
    #[inline(always)]
    fn frame_row<V: Lanes<L>, const L: usize, const Z: u128>(&self, i: usize, q: &[V; N], qd: &[V; N]) -> V {
        let h = N / 2;
        let mut acc = [V::splat(0.0); 4];
        for j in 0..N {
            let (k, c) = if j < h { (0, 2) } else { (1, 3) };
            // Entries known to be zero (Z) are left out when the kernel is compiled.
            if Z & (1 << (i * N + j)) == 0 {
                acc[k] = V::splat(self.stiffness[i][j]).mul_add(q[j], acc[k]);
            }
            if Z & (1 << (36 + i * N + j)) == 0 {
                acc[c] = V::splat(self.damping[i][j]).mul_add(qd[j], acc[c]);
            }
        }
        acc[0].add(acc[1]).add(acc[2].add(acc[3]))
    }
}

/// The hub rows' products with (q, q̇) over the first `K` coordinates, each as
/// the sum of two interleaved partial sums (two chains of half the length).
#[inline(always)]
fn hub_dot<V: Lanes<L>, const K: usize, const N: usize, const L: usize>(hub: &[f64; N], q: &[V; N], qd: &[V; N]) -> (V, V) {
    let mut w = [V::splat(0.0); 2];
    let mut wd = [V::splat(0.0); 2];
    for i in 0..K {
        let h = V::splat(hub[i]);
        w[i % 2] = h.mul_add(q[i], w[i % 2]);
        wd[i % 2] = h.mul_add(qd[i], wd[i % 2]);
    }
    (w[0].add(w[1]), wd[0].add(wd[1]))
}

/// What a group's run gives per lane: the reduced figures of its step points
/// `skip..=n` (no history is kept).
#[derive(Debug, Clone)]
pub struct LaneFigures {
    /// One accumulator per requested channel (Wk-weighted acceleration, m/s²).
    pub comfort: Vec<ComfortAccumulator>,
    /// The tire forces front and rear (empty accumulators unless asked).
    pub holding: [HoldingAccumulator; 2],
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
    /// Vertical sensor indices to reduce.
    pub channels: &'a [usize],
    /// The weighting's biquads (the same cascade for every channel).
    pub sections: &'a [Biquad],
    /// Running-RMS integration time (MTVV), s.
    pub integration_time_s: f64,
    /// Step points left out of the figures at the start (the settling time).
    pub skip: usize,
    /// Reduce the tire forces (road holding).
    pub forces: bool,
}

/// One RK4 step over nodes 2j ..= 2j + 2 of the block from (q, q̇), whose
/// q̈ at the step point is `qdd1`: as `rk4_step_from_k1`, k = (q̇ of the
/// stage, q̈ of the stage), with k1 + (k2 + k3)·2 + k4 built as the stages go.
#[inline(always)]
fn rk4_advance<V: Lanes<L>, const N: usize, const L: usize, const QUAD: bool, const Z: u128>(
    model: &StepModel<N>,
    q: &mut [V; N],
    qd: &mut [V; N],
    qdd1: &[V; N],
    buf: &RoadBlock<'_, L>,
    j: usize,
    dt: f64,
) {
    let half = 0.5 * dt;
    let (sixth, two) = (V::splat(dt / 6.0), V::splat(2.0));
    let (uh, u1) = (node::<V, L>(buf, 2 * j + 1), node::<V, L>(buf, 2 * j + 2));
    let mut forces = [V::splat(0.0); 2];
    let mut stage_q = axpy::<V, N, L>(q, qd, half);
    let mut stage_qd = axpy::<V, N, L>(qd, qdd1, half);
    let mut stage_qdd = [V::splat(0.0); N];
    model.rate::<V, L, QUAD, Z>(&stage_q, &stage_qd, &uh, &mut stage_qdd, &mut forces);
    let mut mid_q = stage_qd; // k2 + k3, position part
    let mut mid_qd = stage_qdd;
    stage_q = axpy::<V, N, L>(q, &stage_qd, half);
    stage_qd = axpy::<V, N, L>(qd, &stage_qdd, half);
    model.rate::<V, L, QUAD, Z>(&stage_q, &stage_qd, &uh, &mut stage_qdd, &mut forces);
    for i in 0..N {
        mid_q[i] = mid_q[i].add(stage_qd[i]);
        mid_qd[i] = mid_qd[i].add(stage_qdd[i]);
    }
    stage_q = axpy::<V, N, L>(q, &stage_qd, dt);
    stage_qd = axpy::<V, N, L>(qd, &stage_qdd, dt);
    model.rate::<V, L, QUAD, Z>(&stage_q, &stage_qd, &u1, &mut stage_qdd, &mut forces);
    for i in 0..N {
        // 2·(k2 + k3) is exact, so `y + 2·m` in one rounding is the sum the
        // product then the addition give.
        q[i] = mid_q[i].mul_add(two, qd[i]).add(stage_qd[i]).mul_add(sixth, q[i]);
        qd[i] = mid_qd[i].mul_add(two, qdd1[i]).add(stage_qdd[i]).mul_add(sixth, qd[i]);
    }
}

/// NaN where `x` is infinite or NaN, else 0 (x·0), so a sum of such values
/// tells whether any is not finite and cannot overflow.
#[inline(always)]
fn nan_unless_finite<V: Lanes<L>, const L: usize>(x: V) -> V {
    x.mul(V::splat(0.0))
}

/// Step the block that starts at `step` (state `q`, `qd`) again and record,
/// for each lane without one yet, the first step point whose state or q̈ is
/// not finite (the steps of [`run_body`], without the records).
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn first_non_finite<V: Lanes<L>, const N: usize, const L: usize, const QUAD: bool, const Z: u128>(
    model: &StepModel<N>,
    buf: &RoadBlock<'_, L>,
    step: usize,
    block: usize,
    n: usize,
    mut q: [V; N],
    mut qd: [V; N],
    dt: f64,
    first_bad: &mut [Option<usize>; L],
) {
    let mut qdd1 = [V::splat(0.0); N];
    let mut forces = [V::splat(0.0); 2];
    for j in 0..=block {
        let at = step + j;
        if j == block && at < n {
            break;
        }
        model.rate::<V, L, QUAD, Z>(&q, &qd, &node::<V, L>(buf, 2 * j), &mut qdd1, &mut forces);
        let mut probe = V::splat(0.0);
        for i in 0..N {
            probe = probe.add(nan_unless_finite(q[i]).add(nan_unless_finite(qdd1[i])));
        }
        let mut lanes = [0.0; L];
        probe.store(&mut lanes);
        for (bad, x) in first_bad.iter_mut().zip(lanes) {
            if bad.is_none() && !x.is_finite() {
                *bad = Some(at);
            }
        }
        if at == n {
            break;
        }
        rk4_advance::<V, N, L, QUAD, Z>(model, &mut q, &mut qd, &qdd1, buf, j, dt);
    }
}

#[inline(always)]
fn axpy<V: Lanes<L>, const N: usize, const L: usize>(y: &[V; N], x: &[V; N], a: f64) -> [V; N] {
    let mut out = *y;
    for i in 0..N {
        out[i] = x[i].mul_add(V::splat(a), y[i]);
    }
    out
}

/// The road inputs of node k of a block as lane vectors (front height and
/// rate, rear height and rate).
#[inline(always)]
fn node<V: Lanes<L>, const L: usize>(road: &RoadBlock<'_, L>, k: usize) -> [V; N_QUANTITIES] {
    let (f, r) = (&road.front[k], &road.rear[k]);
    [V::load(&f[0]), V::load(&f[1]), V::load(&r[0]), V::load(&r[1])]
}

/// Run the lanes of a group: lane l starts at rest at coordinates `q0[l]`
/// (active ones) on the road `coarse` holds (lane l); the figures of the
/// first `used` lanes come back (the rest are padding).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn run_body<V: Lanes<L>, const N: usize, const L: usize, const QUAD: bool, const Z: u128>(
    model: &StepModel<N>,
    road: &StageRoadPlan,
    coarse: &CoarseRoad<L>,
    scratch: &mut StageRoadScratch<L>,
    q0: &[[f64; N]; L],
    setup: &RunSetup<'_>,
    used: usize,
) -> Result<Vec<LaneFigures>> {
    let n = setup.n_steps;
    let dt = setup.dt_s;
    let mut q: [V; N] = std::array::from_fn(|i| V::load(&std::array::from_fn(|l| q0[l][i])));
    let mut qd = [V::splat(0.0); N];
    let n_ch = setup.channels.len();
    let n_sec = setup.sections.len();
    // Filter state per channel and section: [s0, s1] lane-wise.
    let mut filt = vec![[V::splat(0.0); 2]; n_ch * n_sec];
    let fs_hz = 1.0 / dt;
    let window = RunningRms::window_samples(fs_hz, setup.integration_time_s)?;
    let mut comfort: Vec<LaneComfort<V>> = (0..n_ch).map(|_| LaneComfort::new::<L>(window)).collect();
    let mut holding = [LaneHolding::<V>::new::<L>(); 2];
    let static_load = [model.tire[0].static_load, model.tire[1].static_load];
    road.reset(scratch);
    // The front contact's interpolated nodes, on the heap: 2 × 256 + 1 of L lanes.
    #[allow(clippy::useless_vec)]
    let mut front_buf: Vec<GridPoint<L>> = vec![[[0.0; L]; 2]; 2 * BLOCK_STEPS + 1];
    let mut qdd1 = [V::splat(0.0); N];
    let mut forces = [V::splat(0.0); 2];
    let mut first_bad: [Option<usize>; L] = [None; L];
    let mut step = 0;
    loop {
        // This block advances `block` steps over nodes 2·step ..= 2·(step + block).
        let block = BLOCK_STEPS.min(n - step);
        let buf = road.fill_body::<V::Round, L>(coarse, 2 * step, &mut front_buf[..2 * block + 1], scratch);
        let (q_start, qd_start) = (q, qd);
        for j in 0..=block {
            let at = step + j;
            if j == block && at < n {
                // The block's last node starts the next block.
                break;
            }
            let u0 = node::<V, L>(&buf, 2 * j);
            model.rate::<V, L, QUAD, Z>(&q, &qd, &u0, &mut qdd1, &mut forces);
            let keep = at >= setup.skip;
            for (ch, &sensor) in setup.channels.iter().enumerate() {
                let row = &model.sensor[sensor];
                let mut x = V::splat(0.0);
                for i in 0..N {
                    x = V::splat(row[i]).mul_add(qdd1[i], x);
                }
                for (sec, z) in setup.sections.iter().zip(&mut filt[ch * n_sec..(ch + 1) * n_sec]) {
                    // Transposed direct form II, as `SosFilter::step`.
                    let y = V::splat(sec.b[0]).mul_add(x, z[0]);
                    let z0 = V::splat(sec.b[1]).mul_add(x, V::splat(-sec.a[1]).mul_add(y, z[1]));
                    let z1 = V::splat(sec.b[2]).mul_add(x, V::splat(-sec.a[2]).mul(y));
                    *z = [z0, z1];
                    x = y;
                }
                if keep {
                    comfort[ch].push::<L>(x);
                }
            }
            if setup.forces && keep {
                for t in 0..2 {
                    holding[t].push::<L>(forces[t], static_load[t]);
                }
            }
            if at == n {
                break;
            }
            rk4_advance::<V, N, L, QUAD, Z>(model, &mut q, &mut qd, &qdd1, &buf, j, dt);
        }
        // A non-finite value stays non-finite (every later state is a sum with
        // it), so a block whose end state is finite had none; otherwise the
        // block is stepped again from its start to find the first one.
        let mut probe = V::splat(0.0);
        for i in 0..N {
            probe = probe.add(nan_unless_finite(q[i]).add(nan_unless_finite(qd[i])));
            if step + block == n {
                probe = probe.add(nan_unless_finite(qdd1[i]));
            }
        }
        if probe.any_non_finite() {
            let mut lanes = [0.0; L];
            probe.store(&mut lanes);
            // Only for a lane not yet marked (a marked lane stays non-finite).
            if first_bad.iter().zip(lanes).any(|(bad, x)| bad.is_none() && !x.is_finite()) {
                first_non_finite::<V, N, L, QUAD, Z>(model, &buf, step, block, n, q_start, qd_start, dt, &mut first_bad);
            }
        }
        step += block;
        if step >= n {
            break;
        }
    }
    (0..used.min(L))
        .map(|l| {
            Ok(LaneFigures {
                comfort: comfort.iter().map(|c| c.lane::<L>(l, fs_hz, setup.integration_time_s)).collect::<Result<_>>()?,
                holding: [holding[0].lane::<L>(l), holding[1].lane::<L>(l)],
                first_non_finite_step: first_bad[l],
            })
        })
        .collect()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,fma")]
#[allow(clippy::too_many_arguments)]
fn run_fused<const N: usize, const QUAD: bool, const Z: u128>(
    model: &StepModel<N>,
    road: &StageRoadPlan,
    coarse: &CoarseRoad<LANES>,
    scratch: &mut StageRoadScratch<LANES>,
    q0: &[[f64; N]; LANES],
    setup: &RunSetup<'_>,
    used: usize,
) -> Result<Vec<LaneFigures>> {
    run_body::<Avx8, N, LANES, QUAD, Z>(model, road, coarse, scratch, q0, setup, used)
}

/// Which lane vector runs a group: the CPU's 256-bit FMA vectors where it has
/// them, else lane loops rounding twice ([`crate::sweep::lane::vector`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// [`Avx8`] if the CPU has AVX + FMA, else [`Backend::Plain`].
    Best,
    /// `[f64; LANES]` lane loops, fused multiply-add (the same bits as [`Avx8`]; for tests).
    ArrayFused,
    /// `[f64; LANES]` lane loops, multiply then add.
    Plain,
}

/// Run a lane group (lane l from coordinates `q0[l]` on the road `coarse`
/// holds) on `backend`: the figures of its first `used` lanes.
#[allow(clippy::too_many_arguments)]
pub fn run_group<const N: usize>(
    backend: Backend,
    model: &StepModel<N>,
    road: &StageRoadPlan,
    coarse: &CoarseRoad<LANES>,
    scratch: &mut StageRoadScratch<LANES>,
    q0: &[[f64; N]; LANES],
    setup: &RunSetup<'_>,
    used: usize,
) -> Result<Vec<LaneFigures>> {
    macro_rules! on {
        ($f:ident :: <$v:ty>) => {
            if model.quadratic {
                $f::<$v, N, LANES, true, 0>(model, road, coarse, scratch, q0, setup, used)
            } else {
                $f::<$v, N, LANES, false, 0>(model, road, coarse, scratch, q0, setup, used)
            }
        };
    }
    match backend {
        Backend::Best => {
            #[cfg(target_arch = "x86_64")]
            if fused_available() {
                // SAFETY: the CPU has AVX and FMA (checked just above), the only
                // requirement `run_fused`'s target features (and `Avx8`) add.
                return unsafe {
                    if model.quadratic && N == 5 && model.zero_mask() & STANDING_RIDER_ZEROS == STANDING_RIDER_ZEROS {
                        run_fused::<N, true, STANDING_RIDER_ZEROS>(model, road, coarse, scratch, q0, setup, used)
                    } else if model.quadratic {
                        run_fused::<N, true, 0>(model, road, coarse, scratch, q0, setup, used)
                    } else {
                        run_fused::<N, false, 0>(model, road, coarse, scratch, q0, setup, used)
                    }
                };
            }
            on!(run_body::<Arr<Plain, LANES>>)
        }
        Backend::ArrayFused => on!(run_body::<Arr<Fused, LANES>>),
        Backend::Plain => on!(run_body::<Arr<Plain, LANES>>),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comfort::{Weighting, WeightingFilter};
    use crate::model::{presets, Contact};
    use crate::road::iso8608::Iso8608Spec;
    use crate::sweep::lane::stage_road::StageRoadChoices;

    /// The seed000 preset (2-DOF standing rider) has the zeros the kernel's
    /// skipping variant assumes, so its runs take that variant (whose bits
    /// `stepped_backends_agree` compares with the dense lane loops').
    #[test]
    fn the_standing_rider_has_the_zeros_the_kernel_skips() {
        let spec = presets::seed000(75.0, 2.0, Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
        let model =
            StepModel::<5>::new(&CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|| panic!("five coordinates"));
        assert_eq!(model.zero_mask() & STANDING_RIDER_ZEROS, STANDING_RIDER_ZEROS);
        // And the mask names only zeros: the dense rows are not all skipped.
        assert_ne!(model.zero_mask() & 1, 1, "M⁻¹K[0][0] is the frame's bounce stiffness");
    }

    /// The first step that reads a NaN road node is the one named, lane by
    /// lane, in whichever block it falls (the kernel checks once a block and
    /// steps that block again): a step point j reads nodes 2j .. 2j + 2, so a
    /// first NaN at node k makes step point ⌈k/2⌉ the first non-finite one (at
    /// node 2j + 1 through the state after the step). Bilateral tires, whose
    /// force passes a NaN on; a lane started from a NaN state is named at 0.
    #[test]
    fn the_first_non_finite_step_is_named_per_lane() {
        let spec = presets::cano2024(Contact::Bilateral).unwrap_or_else(|e| panic!("{e}"));
        let compiled = CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"));
        let model = StepModel::<2>::new(&compiled).unwrap_or_else(|| panic!("cano 2024 has two active coordinates"));
        let (v, dt, n_steps) = (25.0 / 3.6, 1e-3, 1100);
        let mut road_spec = Iso8608Spec::new(2e-6);
        road_spec.n_sines = 200;
        let reals: Vec<_> = (0..LANES as u64).map(|i| road_spec.realise(9, i).unwrap_or_else(|e| panic!("{e}"))).collect();
        let plan = StageRoadPlan::new(
            &reals[0].omega_rad_per_m,
            &reals[0].amplitude_m,
            v * dt / 2.0,
            2 * n_steps + 1,
            [spec.wheelbase_m(), 0.0],
            v,
            &StageRoadChoices::default(),
        );
        assert!(plan.layout().0 > 1, "the road should be interpolated");
        let mut coarse = plan.coarse_buffer::<LANES>();
        let mut scratch = plan.scratch::<LANES>();
        for (lane, r) in reals.iter().enumerate() {
            plan.evaluate_lane(r, lane, &mut coarse, &mut scratch);
        }
        // NaN at one coarse node of lanes 1.., spread over the grid (the
        // grid reaches beyond the nodes read on both sides, so some may be
        // read by no step).
        let grid = coarse.grid_mut(0);
        let n_coarse = grid.len();
        for lane in 1..LANES {
            grid[n_coarse * (30 + 7 * lane) / 100][0][lane] = f64::NAN;
        }
        // The oracle: scan the nodes the kernel reads for each lane's first NaN.
        let mut first_nan = [None::<usize>; LANES];
        plan.reset(&mut scratch);
        let mut front = vec![[[0.0; LANES]; 2]; 2 * BLOCK_STEPS + 1];
        let mut first = 0;
        while first + 1 < plan.count() {
            let last = (first + 2 * BLOCK_STEPS).min(plan.count() - 1);
            let got = plan.fill_body::<Fused, LANES>(&coarse, first, &mut front[..=last - first], &mut scratch);
            for (k, (f, r)) in got.front.iter().zip(got.rear).enumerate() {
                for (lane, slot) in first_nan.iter_mut().enumerate() {
                    if slot.is_none() && [f[0][lane], f[1][lane], r[0][lane], r[1][lane]].iter().any(|x| x.is_nan()) {
                        *slot = Some(first + k);
                    }
                }
            }
            first = last;
        }
        let mut want: Vec<Option<usize>> = first_nan.iter().map(|k| k.map(|k| k.div_ceil(2))).collect();
        let mut q0 = [[0.0; 2]; LANES];
        q0[0][1] = f64::NAN;
        want[0] = Some(0);
        let blocks: Vec<usize> = want.iter().flatten().map(|s| s / BLOCK_STEPS).collect();
        assert!((0..4).all(|b| blocks.contains(&b)), "NaN steps {want:?} should fall in every block");
        let sections = WeightingFilter::new(Weighting::Wk, 1.0 / dt).unwrap_or_else(|e| panic!("{e}")).design().sections.clone();
        let setup = RunSetup { n_steps, dt_s: dt, channels: &[0], sections: &sections, integration_time_s: 1.0, skip: 0, forces: false };
        for backend in [Backend::Best, Backend::Plain] {
            let lanes = run_group::<2>(backend, &model, &plan, &coarse, &mut scratch, &q0, &setup, LANES).unwrap_or_else(|e| panic!("{e}"));
            let got: Vec<Option<usize>> = lanes.iter().map(|l| l.first_non_finite_step).collect();
            assert_eq!(got, want, "{backend:?}");
        }
    }
}
