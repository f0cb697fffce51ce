//! Batched acquisition runs: many (model × run) simulations that return only
//! the case format's integrate-and-dump sensor channels, run in parallel.
//!
//! This is what the mismatch diagnosis needs for its finite-difference
//! Jacobians, candidate starts and time-base grids: hundreds of short runs of
//! slightly different models over a few tabulated roads. Compared with
//! [`crate::simulate::simulate`] one run here
//!
//! * keeps only the sensor velocities at the acquisition window edges (no
//!   per-step channel recording),
//! * tabulates the road inputs once on the run's half-step grid by a cursor walk
//!   over the profile (the profile's own linear interpolation, no binary search
//!   per RK4 stage),
//! * stops at the last window edge,
//! * takes the exact linear-map form of RK4 ([`crate::model::linear_rk4`]) for
//!   linear-tire models, step by step: under unilateral contact a step where a
//!   tyre's spring or total force comes within [`LIFTOFF_MARGIN`] × static load
//!   of zero is taken by the general (clipping) RK4 step instead. Sharp block
//!   edges make the tyre damper force swing past zero at almost every drop-off,
//!   so a whole-run fallback would leave the linear path unused.
//!
//! The results agree with [`crate::simulate::simulate`]'s `acquired` channels up
//! to rounding (tests in `rust/core/tests/acquire_tests.rs`).
//!
//! A job may carry sensor dynamics ([`SensorLowpass`]): an analog low-pass on
//! the acceleration ahead of the dump, stepped with the RK4 step on the sensor
//! velocities (module [`sensor`]).

mod sensor;

use sensor::SensorFilterBank;
pub use sensor::SensorLowpass;

use nalgebra::SVector;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::model::assemble::{CompiledModel, DofVector, State, MAX_DOF};
use crate::model::equilibrium::static_state;
use crate::model::linear_rk4::{LinearStep, N_INPUTS};
use crate::model::linearise::{check_step_against, rk4_stability_limit};
use crate::road::Profile;
use crate::stepper::{rk4_step_resolving_contact, road_inputs, straighten_sharp_steps};

/// The linear path is left for the general loop when a tire's force (or its
/// spring part) falls below this share of its static load at a step point.
pub const LIFTOFF_MARGIN: f64 = 0.05;

/// One acquisition run: which model, which road, and the run's time base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AcquireJob {
    /// Index into the models.
    pub model: usize,
    /// Index into the roads.
    pub road: usize,
    /// RK4 step, s; `1 / (2 sample_rate_hz)` must be a whole number of steps.
    pub dt_s: f64,
    /// Constant speed, m/s.
    pub speed_mps: f64,
    /// Front contact abscissa at step 0, m (the run starts there at rest, in static equilibrium).
    pub front_start_x_m: f64,
    /// Acquisition rate, Hz.
    pub sample_rate_hz: f64,
    /// Step index of the first sample's centre.
    pub start_step: usize,
    /// Number of samples.
    pub n_samples: usize,
    /// Sensor dynamics ahead of the integrate-and-dump (`None`: an ideal sensor).
    pub sensor: Option<SensorLowpass>,
}

/// What one job gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Acquired {
    /// Integrate-and-dump sensor channels: front hub, rear hub, deck, handlebar (m/s², gravity removed).
    pub channels: [Vec<f64>; 4],
    /// Steps taken by the exact linear map (the rest by the general loop).
    pub linear_steps: usize,
    /// Steps in all.
    pub n_steps: usize,
}

/// Road inputs `(h, ḣ)` front and rear on the half-step grid `j = 0 ..= 2 n`.
struct Inputs {
    front: Vec<(f64, f64)>,
    rear: Vec<(f64, f64)>,
}

impl Inputs {
    #[inline]
    fn at(&self, j: usize) -> [(f64, f64); 2] {
        [self.front[j], self.rear[j]]
    }

    /// The inputs of step `index`'s RK4 stages (its start, middle and end), each contact's straightened where
    /// its road is not smooth within the step, as the general loop does ([`straighten_sharp_steps`]), and
    /// whether one was.
    #[inline]
    fn stages(&self, index: usize, dt: f64) -> ([[(f64, f64); 2]; 3], bool) {
        let mut stages = [self.at(2 * index), self.at(2 * index + 1), self.at(2 * index + 2)];
        let sharp = straighten_sharp_steps(&mut stages, dt);
        (stages, sharp)
    }

    /// Out-of-round wheels' runout on the tabulated inputs (nothing for round wheels).
    fn add_runout(&mut self, model: &CompiledModel, job: &AcquireJob) {
        if !model.tires.iter().any(|t| t.tire.terms.has_runout()) {
            return;
        }
        for (j, (front, rear)) in self.front.iter_mut().zip(self.rear.iter_mut()).enumerate() {
            let mut pair = [*front, *rear];
            model.add_runout(&mut pair, job.speed_mps * half_step_time(j, job.dt_s), job.speed_mps);
            [*front, *rear] = pair;
        }
    }
}

/// The road inputs of a job at any time (the profile looked up, runout added), for the sub-steps of a step
/// whose tyre force is not smooth ([`rk4_step_resolving_contact`]); the tabulated [`Inputs`] serve every
/// other step.
struct RoadAt<'a> {
    model: &'a CompiledModel,
    road: &'a Profile,
    job: &'a AcquireJob,
}

impl RoadAt<'_> {
    fn at(&self, t: f64) -> [(f64, f64); 2] {
        let v = self.job.speed_mps;
        let mut pair = road_inputs(self.road, self.job.front_start_x_m + v * t, self.model.spec.wheelbase_m(), v);
        self.model.add_runout(&mut pair, v * t, v);
        pair
    }
}

/// Time of half-step `j`, written as the general loop writes it (`i dt`, `i dt + dt/2`).
#[inline]
fn half_step_time(j: usize, dt: f64) -> f64 {
    let t = (j / 2) as f64 * dt;
    if j % 2 == 1 {
        t + 0.5 * dt
    } else {
        t
    }
}

/// `(h, dh/dx)` of `profile` at increasing abscissae, by a cursor walk; the same
/// segment rule as [`Profile`]'s `height_slope` (segment i covers `[x_i, x_{i+1})`).
fn walk(profile: &Profile, xs: impl Iterator<Item = f64>, speed: f64) -> Vec<(f64, f64)> {
    let px = &profile.x_m;
    let ph = &profile.h_m;
    let n = px.len();
    let mut i = 0usize;
    xs.map(|x| {
        // Advance while the next node is <= x (positions increase along a run).
        while i + 2 < n && px[i + 1] <= x {
            i += 1;
        }
        let slope = (ph[i + 1] - ph[i]) / (px[i + 1] - px[i]);
        (ph[i] + slope * (x - px[i]), slope * speed)
    })
    .collect()
}

/// Steps per half acquisition window.
fn half_window_steps(job: &AcquireJob, path: &str) -> Result<usize> {
    crate::error::require_positive(&format!("{path}.sample_rate_hz"), job.sample_rate_hz)?;
    let ratio = 0.5 / (job.sample_rate_hz * job.dt_s);
    let steps = ratio.round();
    if steps < 1.0 || (ratio - steps).abs() > 1e-6 * ratio {
        return Err(Error::parameter(
            format!("{path}.dt_s"),
            job.dt_s,
            format!("1 / (2 sample_rate_hz) / k for an integer k (integrate-and-dump at {} Hz)", job.sample_rate_hz),
        ));
    }
    Ok(steps as usize)
}

/// Check a job against its model (and the model's RK4 stability limit) and road; returns (half window steps, number of steps).
fn check(model: &CompiledModel, stability: &Result<(f64, f64)>, road: &Profile, job: &AcquireJob, path: &str) -> Result<(usize, usize)> {
    if !(job.dt_s.is_finite() && job.dt_s > 0.0) {
        return Err(Error::parameter(format!("{path}.dt_s"), job.dt_s, "finite and > 0"));
    }
    crate::error::require_positive(&format!("{path}.speed_mps"), job.speed_mps)?;
    crate::error::require_finite(&format!("{path}.front_start_x_m"), job.front_start_x_m)?;
    if job.n_samples == 0 {
        return Err(Error::parameter(format!("{path}.n_samples"), 0, ">= 1"));
    }
    let h = half_window_steps(job, path)?;
    // Last window edge: the step where the last sample's window closes.
    let last_edge = job.start_step + h + 2 * h * (job.n_samples - 1);
    if last_edge as f64 > 1e9 {
        return Err(Error::parameter(format!("{path}.n_samples"), job.n_samples, "a run of at most 1e9 steps"));
    }
    check_step_against(stability, job.dt_s)?;
    if let Some(sensor) = &job.sensor {
        sensor.validate(&format!("{path}.sensor"))?;
    }
    let wb = model.spec.wheelbase_m();
    let (lo, hi) = (road.x_m[0], road.x_m[road.x_m.len() - 1]);
    let x_first = job.front_start_x_m - wb;
    let x_last = job.front_start_x_m + job.speed_mps * half_step_time(2 * last_edge, job.dt_s);
    for x in [x_first, x_last] {
        if !(x >= lo && x <= hi) {
            return Err(Error::RoadCoverage { x_m: x, x_min_m: lo, x_max_m: hi });
        }
    }
    Ok((h, last_edge))
}

/// Differences of the edge velocities, times fs: the samples.
fn dump(edges: &[[f64; 4]], fs: f64, linear_steps: usize, n_steps: usize) -> Acquired {
    Acquired { channels: std::array::from_fn(|c| edges.windows(2).map(|p| (p[1][c] - p[0][c]) * fs).collect()), linear_steps, n_steps }
}

/// Edge step index of window edge k (may be negative: before the run, at rest).
#[inline]
fn edge_step(job: &AcquireJob, h: usize, k: usize) -> i64 {
    job.start_step as i64 - h as i64 + (2 * h * k) as i64
}

/// What the sensors read at each step: the velocities themselves, or through the sensor filter.
struct Sensed {
    filter: Option<SensorFilterBank>,
}

impl Sensed {
    fn new(job: &AcquireJob, v0: [f64; 4]) -> Result<Self> {
        Ok(Self { filter: job.sensor.as_ref().map(|s| SensorFilterBank::new(s, job.dt_s, v0)).transpose()? })
    }

    /// The sensed velocities at step `index` (`v` = the velocities there), advancing the filter from the step before.
    #[inline]
    fn at(&mut self, index: usize, v: impl Fn() -> [f64; 4]) -> Option<[f64; 4]> {
        match &mut self.filter {
            None => None,
            Some(f) if index == 0 => Some(f.output()),
            Some(f) => Some(f.step(v())),
        }
    }
}

/// The general loop (any tire law, any contact).
fn run_general(model: &CompiledModel, inputs: &Inputs, exact: &RoadAt<'_>, job: &AcquireJob, h: usize, n: usize) -> Result<Acquired> {
    let dt = job.dt_s;
    let start = inputs.at(0);
    let q0 = static_state(model, [start[0].0, start[1].0])?;
    let mut y = State::zeros();
    y.fixed_rows_mut::<MAX_DOF>(0).copy_from(&q0);
    let rows = &model.sensors.vertical;
    let velocities = |qd: &DofVector| -> [f64; 4] { std::array::from_fn(|c| rows[c].1.dot(qd)) };
    let mut sensed = Sensed::new(job, velocities(&y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned()))?;
    let mut edges: Vec<[f64; 4]> = Vec::with_capacity(job.n_samples + 1);
    let mut next_edge = 0usize;
    for index in 0..=n {
        let q: DofVector = y.fixed_rows::<MAX_DOF>(0).into_owned();
        let qd: DofVector = y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned();
        if !(q.iter().all(|a| a.is_finite()) && qd.iter().all(|a| a.is_finite())) {
            return Err(Error::Integration { t_s: index as f64 * dt, reason: "non-finite state".into() });
        }
        let filtered = sensed.at(index, || velocities(&qd));
        while next_edge <= job.n_samples && edge_step(job, h, next_edge) <= index as i64 {
            // Edges at or before this step (before step 0: at rest) take this step's velocities.
            if edge_step(job, h, next_edge) == index as i64 || index == 0 {
                edges.push(filtered.unwrap_or_else(|| velocities(&qd)));
            }
            next_edge += 1;
        }
        if index == n {
            break;
        }
        y = general_step(model, &y, index, dt, inputs.stages(index, dt), exact);
    }
    Ok(dump(&edges, job.sample_rate_hz, 0, n))
}

/// Expand the linear path's state over the active coordinates to the full state.
fn expand<const N: usize>(y: &SVector<f64, N>, active: &[usize]) -> State {
    let n = active.len();
    let mut full = State::zeros();
    for (k, &i) in active.iter().enumerate() {
        full[i] = y[k];
        full[MAX_DOF + i] = y[n + k];
    }
    full
}

fn contract<const N: usize>(full: &State, active: &[usize]) -> SVector<f64, N> {
    let n = active.len();
    let mut y = SVector::<f64, N>::zeros();
    for (k, &i) in active.iter().enumerate() {
        y[k] = full[i];
        y[n + k] = full[MAX_DOF + i];
    }
    y
}

/// Linear-tire models with `N` states: each step is the exact linear map where
/// both tyres stay loaded, a general RK4 step where one may be unloading.
///
/// Under unilateral contact a step is linear only if both tyres' total and
/// spring forces exceed [`LIFTOFF_MARGIN`] × static load at the step's start and
/// end state, each with the start, middle and end road inputs; otherwise the
/// general step (which clips the force) is taken from the same state.
fn run_linear<const N: usize>(
    model: &CompiledModel,
    inputs: &Inputs,
    exact: &RoadAt<'_>,
    job: &AcquireJob,
    h: usize,
    n: usize,
) -> Result<Option<Acquired>> {
    let Some(lin) = LinearStep::<N>::new(model, job.dt_s) else { return Ok(None) };
    let active: Vec<usize> = (0..MAX_DOF).filter(|&i| model.active[i]).collect();
    let nq = active.len();
    let dt = job.dt_s;
    // Sensor velocity rows and the tires' spring-force rows over the state [q; q̇].
    let vel_rows: [SVector<f64, N>; 4] = std::array::from_fn(|c| {
        let mut r = SVector::<f64, N>::zeros();
        for (k, &i) in active.iter().enumerate() {
            r[nq + k] = model.sensors.vertical[c].1[i];
        }
        r
    });
    let spring_rows: [SVector<f64, N>; 2] = std::array::from_fn(|t| {
        let mut r = SVector::<f64, N>::zeros();
        for (k, &i) in active.iter().enumerate() {
            r[k] = -model.tires[t].static_stiffness_n_per_m * model.tires[t].hub_row[i];
        }
        r
    });
    let k_tire = [model.tires[0].static_stiffness_n_per_m, model.tires[1].static_stiffness_n_per_m];
    let margin = [LIFTOFF_MARGIN * lin.static_load_n[0], LIFTOFF_MARGIN * lin.static_load_n[1]];
    // The state's share of each tyre's total and spring force, computed once per state: the check
    // below asks for them under three road inputs at both ends of every step, and as dot products
    // per (state, input) pair they cost more than the step itself.
    let state_parts =
        |y: &SVector<f64, N>| -> [f64; 4] { [lin.cf[0].dot(y), lin.cf[1].dot(y), spring_rows[0].dot(y), spring_rows[1].dot(y)] };
    // The same sums as LinearStep::tire_forces_n (static + state part + input part), in the same order.
    let loaded = |parts: &[f64; 4], u: &SVector<f64, N_INPUTS>| {
        (0..2).all(|t| {
            lin.static_load_n[t] + parts[t] + lin.df[t].dot(u) > margin[t]
                && lin.static_load_n[t] + parts[2 + t] + k_tire[t] * u[2 * t] > margin[t]
        })
    };
    let u = |[(hf, sf), (hr, sr)]: [(f64, f64); 2]| SVector::<f64, N_INPUTS>::new(hf, sf, hr, sr);
    let start = inputs.at(0);
    let mut y = lin.state_at_rest(&static_state(model, [start[0].0, start[1].0])?);
    let mut parts = state_parts(&y);
    let velocities = |y: &SVector<f64, N>| -> [f64; 4] { std::array::from_fn(|c| vel_rows[c].dot(y)) };
    let mut sensed = Sensed::new(job, velocities(&y))?;
    let mut edges: Vec<[f64; 4]> = Vec::with_capacity(job.n_samples + 1);
    let mut next_edge = 0usize;
    let mut linear_steps = 0usize;
    for index in 0..=n {
        let filtered = sensed.at(index, || velocities(&y));
        while next_edge <= job.n_samples && edge_step(job, h, next_edge) <= index as i64 {
            if edge_step(job, h, next_edge) == index as i64 || index == 0 {
                edges.push(filtered.unwrap_or_else(|| velocities(&y)));
            }
            next_edge += 1;
        }
        if index == n {
            break;
        }
        let (stages, sharp) = inputs.stages(index, dt);
        let (u0, uh, u1) = (u(stages[0]), u(stages[1]), u(stages[2]));
        let next = lin.advance(&y, &u0, &uh, &u1);
        // A sharp step under unilateral contact is the general step's (its sub-steps on the road itself).
        let linear_ok = !lin.unilateral
            || (!sharp && {
                let next_parts = state_parts(&next);
                let ok = [&u0, &uh, &u1].iter().all(|u| loaded(&parts, u) && loaded(&next_parts, u));
                parts = next_parts;
                ok
            });
        if linear_ok {
            y = next;
            linear_steps += 1;
        } else {
            y = contract(&general_step(model, &expand(&y, &active), index, dt, (stages, sharp), exact), &active);
            if lin.unilateral {
                parts = state_parts(&y);
            }
        }
        if !y.iter().all(|a| a.is_finite()) {
            return Err(Error::Integration { t_s: (index + 1) as f64 * dt, reason: "non-finite state".into() });
        }
    }
    Ok(Some(dump(&edges, job.sample_rate_hz, linear_steps, n)))
}

/// One general (clipping) RK4 step `index` from `y` on its stages' road inputs, a step across which a
/// unilateral tyre starts or stops pushing cut into sub-steps as the general loop does
/// ([`rk4_step_resolving_contact`]).
fn general_step(
    model: &CompiledModel,
    y: &State,
    index: usize,
    dt: f64,
    (stages, sharp): ([[(f64, f64); 2]; 3], bool),
    exact: &RoadAt<'_>,
) -> State {
    let t = index as f64 * dt;
    let q: DofVector = y.fixed_rows::<MAX_DOF>(0).into_owned();
    let qd: DofVector = y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned();
    let (qdd, forces) = model.accelerations(t, &q, &qd, &stages[0]);
    rk4_step_resolving_contact(model, t, y, dt, &qdd, &forces, &stages, sharp, &|ts| exact.at(ts))
}

/// Simulate one job; `allow_linear_path` = false forces the general loop (checks).
pub fn acquire(model: &CompiledModel, road: &Profile, job: &AcquireJob, allow_linear_path: bool) -> Result<Acquired> {
    acquire_checked(model, &rk4_stability_limit(model), road, job, allow_linear_path, "job")
}

fn acquire_checked(
    model: &CompiledModel,
    stability: &Result<(f64, f64)>,
    road: &Profile,
    job: &AcquireJob,
    allow_linear_path: bool,
    path: &str,
) -> Result<Acquired> {
    let (h, n) = check(model, stability, road, job, path)?;
    let wb = model.spec.wheelbase_m();
    let x = |j: usize| job.front_start_x_m + job.speed_mps * half_step_time(j, job.dt_s);
    let mut inputs =
        Inputs { front: walk(road, (0..=2 * n).map(x), job.speed_mps), rear: walk(road, (0..=2 * n).map(|j| x(j) - wb), job.speed_mps) };
    inputs.add_runout(model, job);
    let exact = RoadAt { model, road, job };
    if allow_linear_path {
        let n_states = 2 * model.active.iter().filter(|a| **a).count();
        let lin = match n_states {
            4 => run_linear::<4>(model, &inputs, &exact, job, h, n)?,
            6 => run_linear::<6>(model, &inputs, &exact, job, h, n)?,
            8 => run_linear::<8>(model, &inputs, &exact, job, h, n)?,
            10 => run_linear::<10>(model, &inputs, &exact, job, h, n)?,
            12 => run_linear::<12>(model, &inputs, &exact, job, h, n)?,
            _ => None,
        };
        if let Some(out) = lin {
            return Ok(out);
        }
    }
    run_general(model, &inputs, &exact, job, h, n)
}

/// Run every job on `threads` threads (all cores when `None`), results in job
/// order. A job's failure (bad index, unstable step, road coverage) is its own
/// `Err`, naming `jobs[i]`; the others still run.
pub fn acquire_many(
    models: &[CompiledModel],
    roads: &[Profile],
    jobs: &[AcquireJob],
    threads: Option<usize>,
    allow_linear_path: bool,
) -> Result<Vec<Result<Acquired>>> {
    let work = |stability: &[Result<(f64, f64)>], (i, job): (usize, &AcquireJob)| -> Result<Acquired> {
        let path = format!("jobs[{i}]");
        let model = models
            .get(job.model)
            .ok_or_else(|| Error::parameter(format!("{path}.model"), job.model, format!("< {} (number of models)", models.len())))?;
        let road = roads
            .get(job.road)
            .ok_or_else(|| Error::parameter(format!("{path}.road"), job.road, format!("< {} (number of roads)", roads.len())))?;
        acquire_checked(model, &stability[job.model], road, job, allow_linear_path, &path)
    };
    let compute = || {
        // Each model's stability limit once (its eigenvalues), not once per job: a Jacobian's
        // time-base columns run one model over several time bases.
        let stability: Vec<Result<(f64, f64)>> = models.par_iter().map(rk4_stability_limit).collect();
        jobs.par_iter().enumerate().map(|ij| work(&stability, ij)).collect::<Vec<_>>()
    };
    match threads {
        Some(0) => Err(Error::parameter("n_threads", 0, ">= 1")),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| Error::Resource { what: format!("thread pool of {t} threads: {e}") })?;
            Ok(pool.install(compute))
        }
        None => Ok(compute()),
    }
}
