//! The streaming run loop: RK4 from static equilibrium, handing every step
//! to a [`StepSink`] so callers decide what to keep. A single recorded run
//! ([`crate::simulate::simulate`]) and a Monte-Carlo reduction use the same loop.
//!
//! Time base: the front contact is at `x_f(t) = front_start_x_m + v t`, or
//! `x0 + ∫ v dt` for a speed profile; the rear contact rolls one wheelbase
//! behind, so its input is the front's delayed by the time it takes to cover
//! the wheelbase (wheelbase / v at constant speed).

use crate::error::{Error, Result};
use crate::integrate::rk4_step_from_k1;
use crate::model::assemble::{CompiledModel, DofVector, State, MAX_DOF};
use crate::model::equilibrium::static_state;
use crate::model::linearise::check_step;
use crate::model::Contact;
use crate::road::{Road, SpeedProfile};

impl RunSpec {
    /// Front contact position (m) and speed (m/s) at `t_s`.
    #[inline]
    #[must_use]
    pub fn front_position_speed(&self, t_s: f64) -> (f64, f64) {
        match &self.speed_profile {
            Some(p) => (p.position_m(t_s), p.speed_mps(t_s)),
            None => (self.front_start_x_m + self.speed_mps * t_s, self.speed_mps),
        }
    }
}

/// What the loop needs to know about a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Integration step, s.
    pub dt_s: f64,
    /// Number of steps (the run covers `n_steps · dt_s`).
    pub n_steps: usize,
    /// Constant forward speed, m/s.
    pub speed_mps: f64,
    /// Front contact abscissa at t = 0, m.
    pub front_start_x_m: f64,
    /// Speed varying along the run (overrides `speed_mps`; positions by exact integration).
    pub speed_profile: Option<SpeedProfile>,
    /// Perturbation of the initial coordinates.
    pub initial_displacement: Option<DofVector>,
    /// Initial generalised velocities.
    pub initial_velocity: Option<DofVector>,
    /// Cut a step across which a unilateral tyre starts or stops pushing into
    /// [`CONTACT_CHANGE_SUBSTEPS`] sub-steps ([`rk4_step_resolving_contact`]). The Monte-Carlo reference
    /// loop leaves it off, as its lane kernel steps through such changes whole.
    pub resolve_contact_changes: bool,
}

/// Everything known at one step (time `t_s`), after the first RK4 stage.
#[derive(Debug)]
pub struct Step<'a> {
    /// Step index, 0..=n_steps.
    pub index: usize,
    /// Time, s.
    pub t_s: f64,
    /// Generalised coordinates.
    pub q: &'a DofVector,
    /// Generalised velocities.
    pub qd: &'a DofVector,
    /// Generalised accelerations.
    pub qdd: &'a DofVector,
    /// Tire forces (N) and contact flags, front and rear.
    pub forces: &'a [(f64, bool); 2],
    /// Road height (m) and rate (m/s) under the front and rear contacts.
    pub road: &'a [(f64, f64); 2],
}

/// Receives every step of a run.
pub trait StepSink {
    /// Called at steps 0, 1, ..., n_steps in order.
    fn on_step(&mut self, model: &CompiledModel, step: &Step<'_>);
}

/// Road inputs `[(h, ḣ) front, (h, ḣ) rear]` for the front contact at `x_front_m`.
#[inline]
#[must_use]
pub fn road_inputs(road: &dyn Road, x_front_m: f64, wheelbase_m: f64, speed: f64) -> [(f64, f64); 2] {
    let (hf, sf) = road.wheel_height_slope(0, x_front_m);
    let (hr, sr) = road.wheel_height_slope(1, x_front_m - wheelbase_m);
    [(hf, sf * speed), (hr, sr * speed)]
}

/// Checks done before any work: step stability and road coverage.
pub fn check_run(model: &CompiledModel, road: &dyn Road, spec: &RunSpec) -> Result<()> {
    check_step(model, spec.dt_s)?;
    let wheelbase = model.spec.wheelbase_m();
    let (lo, hi) = road.coverage_m();
    let x_first = spec.front_position_speed(0.0).0 - wheelbase;
    let x_last = spec.front_position_speed(spec.n_steps as f64 * spec.dt_s).0;
    for x in [x_first, x_last] {
        if !(x >= lo && x <= hi) {
            return Err(Error::RoadCoverage { x_m: x, x_min_m: lo, x_max_m: hi });
        }
    }
    Ok(())
}

/// Run the loop, feeding `sink`. Call [`check_run`] first (once per model and road).
pub fn run(model: &CompiledModel, road: &dyn Road, spec: &RunSpec, sink: &mut dyn StepSink) -> Result<()> {
    let wheelbase = model.spec.wheelbase_m();
    let dt = spec.dt_s;
    let x_start = spec.front_position_speed(0.0).0;
    let inputs_at = |t: f64| {
        let (x, v) = spec.front_position_speed(t);
        let mut inputs = road_inputs(road, x, wheelbase, v);
        model.add_runout(&mut inputs, x - x_start, v);
        inputs
    };

    let start = inputs_at(0.0);
    let mut q0 = static_state(model, [start[0].0, start[1].0])?;
    if let Some(d) = spec.initial_displacement {
        q0 += d;
    }
    let mut y = State::zeros();
    y.fixed_rows_mut::<MAX_DOF>(0).copy_from(&q0);
    if let Some(vel) = spec.initial_velocity {
        y.fixed_rows_mut::<MAX_DOF>(MAX_DOF).copy_from(&vel);
    }
    for index in 0..=spec.n_steps {
        let t = index as f64 * dt;
        let inputs = inputs_at(t);
        let q: DofVector = y.fixed_rows::<MAX_DOF>(0).into_owned();
        let qd: DofVector = y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned();
        let (qdd, forces) = model.accelerations(t, &q, &qd, &inputs);
        if !(qdd.iter().all(|a| a.is_finite()) && q.iter().all(|a| a.is_finite())) {
            return Err(Error::Integration { t_s: t, reason: "non-finite state".into() });
        }
        sink.on_step(model, &Step { index, t_s: t, q: &q, qd: &qd, qdd: &qdd, forces: &forces, road: &inputs });
        if index == spec.n_steps {
            break;
        }
        let half = 0.5 * dt;
        let mut stages = [inputs, inputs_at(t + half), inputs_at(t + dt)];
        let sharp = straighten_sharp_steps(&mut stages, dt);
        // The evaluation that produced the outputs is RK4's first stage (again, on the straightened road, where
        // a contact's road was not smooth within the step).
        let (qdd1, forces1) = if sharp { model.accelerations(t, &q, &qd, &stages[0]) } else { (qdd, forces) };
        y = if spec.resolve_contact_changes {
            rk4_step_resolving_contact(model, t, &y, dt, &qdd1, &forces1, &stages, sharp, &inputs_at)
        } else {
            rk4_stage_step(model, t, &y, dt, &qdd1, &stages)
        };
    }
    Ok(())
}

/// Sub-steps a step is cut into where a unilateral tyre starts or stops pushing within it.
pub const CONTACT_CHANGE_SUBSTEPS: usize = 8;

/// The state derivative `[q̇; q̈]` from `q̇` and `q̈`.
#[inline]
fn derivative_of(qd: &DofVector, qdd: &DofVector) -> State {
    let mut k = State::zeros();
    k.fixed_rows_mut::<MAX_DOF>(0).copy_from(qd);
    k.fixed_rows_mut::<MAX_DOF>(MAX_DOF).copy_from(qdd);
    k
}

/// One RK4 step from `y` at `t` on its stage road inputs (start, middle, end), `qdd1` the q̈ of its first
/// stage: the second and third stages read the middle inputs, the fourth the end's.
#[must_use]
pub fn rk4_stage_step(model: &CompiledModel, t: f64, y: &State, dt: f64, qdd1: &DofVector, stages: &[[(f64, f64); 2]; 3]) -> State {
    let k1 = derivative_of(&y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned(), qdd1);
    let derivative =
        |ts: f64, y: &State| -> State { model.state_derivative(ts, y, if ts < t + 0.75 * dt { &stages[1] } else { &stages[2] }) };
    rk4_step_from_k1(t, y, dt, &k1, derivative)
}

/// Whether each tyre pushes on the road: a unilateral tyre where its force is positive, a bilateral one always.
#[inline]
fn pushing(model: &CompiledModel, forces: &[(f64, bool); 2]) -> [bool; 2] {
    std::array::from_fn(|i| model.tires[i].tire.contact != Contact::Unilateral || forces[i].0 > 0.0)
}

/// [`rk4_stage_step`] for a model with a unilateral tyre, except on a step where its force is not smooth:
///
/// * `sharp` (a contact's road was straightened across an edge, [`straighten_sharp_steps`]): the straight
///   line keeps a linear element's impulse exact, but a unilateral tyre clips its force at zero, and at a
///   drop-off the straightened rate (the edge's rise over a whole step) clips a whole step's spring force
///   where the real edge clips only its own crossing time; or
/// * a unilateral tyre's pushing state at one of the step's later stages differs from the first stage's
///   (`forces1`): a lift-off or touch-down within the step, across which RK4's error is of first order in
///   the step, not fourth.
///
/// Such a step is taken again as [`CONTACT_CHANGE_SUBSTEPS`] RK4 sub-steps on the road itself (`road_at`:
/// the inputs at a time), each sub-step straightened where its own road is not smooth: only the sub-step
/// holding the edge or the kink keeps the low-order error, at an eighth of the step. A brief lift-off that
/// starts and ends between two stages goes unseen (it is shorter than a step).
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn rk4_step_resolving_contact(
    model: &CompiledModel,
    t: f64,
    y: &State,
    dt: f64,
    qdd1: &DofVector,
    forces1: &[(f64, bool); 2],
    stages: &[[(f64, f64); 2]; 3],
    sharp: bool,
    road_at: &dyn Fn(f64) -> [(f64, f64); 2],
) -> State {
    if model.tires.iter().all(|c| c.tire.contact != Contact::Unilateral) {
        return rk4_stage_step(model, t, y, dt, qdd1, stages);
    }
    if !sharp {
        let start = pushing(model, forces1);
        let mut changed = false;
        let k1 = derivative_of(&y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned(), qdd1);
        let derivative = |ts: f64, y: &State| -> State {
            let q: DofVector = y.fixed_rows::<MAX_DOF>(0).into_owned();
            let qd: DofVector = y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned();
            let (qdd, forces) = model.accelerations(ts, &q, &qd, if ts < t + 0.75 * dt { &stages[1] } else { &stages[2] });
            changed |= pushing(model, &forces) != start;
            derivative_of(&qd, &qdd)
        };
        let whole = rk4_step_from_k1(t, y, dt, &k1, derivative);
        if !changed {
            return whole;
        }
    }
    let n = CONTACT_CHANGE_SUBSTEPS;
    let h = dt / n as f64;
    let mut ys = *y;
    for j in 0..n {
        let ts = t + j as f64 * h;
        let mut sub = [road_at(ts), road_at(ts + 0.5 * h), road_at(ts + h)];
        straighten_sharp_steps(&mut sub, h);
        let q: DofVector = ys.fixed_rows::<MAX_DOF>(0).into_owned();
        let qd: DofVector = ys.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned();
        let qdd = model.accelerations(ts, &q, &qd, &sub[0]).0;
        ys = rk4_stage_step(model, ts, &ys, h, &qdd, &sub);
    }
    ys
}

/// Height mismatch (m) between a step's road height change and Simpson's rule on its road rate above which the
/// road is not smooth within the step. A smooth road leaves ~1e-15 m at the core's steps; an obstacle's edge
/// crossed within a step leaves millimetres.
pub const SHARP_STEP_TOL_M: f64 = 1e-6;

/// Road inputs at a step's start, middle and end, with each contact whose road is not smooth within the step
/// replaced by the straight line between the step's ends (height linear in time, rate the mean rate).
///
/// RK4 weighs the road's rate at its stages by 1/6, 2/3, 1/6 (Simpson's rule). An edge shorter than a step
/// (a 0.5 mm chamfer crossed in 0.1 ms) is a pulse of rate that the stages catch or miss by where the edge
/// falls within the step: the damper's impulse c ∫ḣ dt, and with it the response, jitters with the edge's
/// sub-step phase, and halving the step does not make it converge. On the straight line the impulse is the
/// exact c Δh whatever the phase; a smooth road is left as it is (bit for bit). Returns whether any contact
/// was straightened.
pub fn straighten_sharp_steps(stages: &mut [[(f64, f64); 2]; 3], dt: f64) -> bool {
    let mut any = false;
    let [start, mid, end] = stages;
    for ((s, m), e) in start.iter_mut().zip(mid.iter_mut()).zip(end.iter_mut()) {
        let simpson = dt / 6.0 * (s.1 + 4.0 * m.1 + e.1);
        let rise = e.0 - s.0;
        if (simpson - rise).abs() > SHARP_STEP_TOL_M {
            let rate = rise / dt;
            *s = (s.0, rate);
            *m = (0.5 * (s.0 + e.0), rate);
            *e = (e.0, rate);
            any = true;
        }
    }
    any
}
