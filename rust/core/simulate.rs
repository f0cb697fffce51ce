//! One recorded run: a scooter at constant speed over a road, integrated by
//! RK4 from static equilibrium (the loop is [`crate::stepper`]), with sensor
//! outputs, optional integrate-and-dump acquisition and road-holding figures.

use crate::error::{Error, Result};
use crate::model::assemble::{dof, CompiledModel, DofVector, MAX_DOF};
use crate::model::params::Rider;
use crate::road::enveloped::{EnvelopeSpec, EnvelopedRoad};
use crate::road::{CompositeRoad, Road, SpeedProfile};
use crate::road_holding::HoldingAccumulator;
pub use crate::road_holding::WheelHolding;
use crate::stepper::{check_run, run, RunSpec, Step, StepSink};

/// Settings of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Integration step, s (> 0, inside RK4's stability region).
    pub dt_s: f64,
    /// Duration, s (> 0).
    pub duration_s: f64,
    /// Constant forward speed, m/s (> 0).
    pub speed_mps: f64,
    /// Front contact abscissa at t = 0, m.
    pub front_start_x_m: f64,
    /// Optional speed varying along the run, overriding `speed_mps`
    /// (its start position must equal `front_start_x_m`).
    pub speed_profile: Option<SpeedProfile>,
    /// Record outputs every `output_every` steps (>= 1).
    pub output_every: usize,
    /// Also record the generalised coordinates and velocities.
    pub record_states: bool,
    /// Optional perturbation of the initial coordinates (tests, free decay).
    pub initial_displacement: Option<DofVector>,
    /// Optional initial generalised velocities.
    pub initial_velocity: Option<DofVector>,
    /// Optional integrate-and-dump acquisition of the sensor channels.
    pub acquisition: Option<Acquisition>,
}

/// Integrate-and-dump acquisition (the case format's nominal DAQ): sample k
/// at `t_k = start_step·dt + k/fs` is the mean vertical acceleration over
/// `[t_k − 1/(2 fs), t_k + 1/(2 fs)]`, i.e. `(v(t_k + T/2) − v(t_k − T/2)) fs`
/// with v the sensor point's velocity. `1/(2 fs)` must be a whole number of
/// steps; before t = 0 the scooter is at rest in equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Acquisition {
    /// Sample rate, Hz (> 0).
    pub sample_rate_hz: f64,
    /// Step index of the first sample time.
    pub start_step: usize,
}

impl RunConfig {
    /// A run of `duration_s` at `speed_mps` with step `dt_s`, front
    /// contact at x = 0 at t = 0, every step recorded.
    #[must_use]
    pub fn new(dt_s: f64, duration_s: f64, speed_mps: f64) -> Self {
        Self {
            dt_s,
            duration_s,
            speed_mps,
            front_start_x_m: 0.0,
            speed_profile: None,
            output_every: 1,
            record_states: false,
            initial_displacement: None,
            initial_velocity: None,
            acquisition: None,
        }
    }

    /// Steps per half acquisition period, checked to be a whole number.
    fn half_period_steps(&self) -> Result<Option<usize>> {
        let Some(acq) = self.acquisition else { return Ok(None) };
        crate::error::require_positive("sample_rate_hz", acq.sample_rate_hz)?;
        let ratio = 0.5 / (acq.sample_rate_hz * self.dt_s);
        let steps = ratio.round();
        if steps < 1.0 || (ratio - steps).abs() > 1e-6 * ratio {
            return Err(Error::parameter(
                "dt_s",
                self.dt_s,
                format!("1 / (2 sample_rate_hz) / k for an integer k (integrate-and-dump at {} Hz)", acq.sample_rate_hz),
            ));
        }
        Ok(Some(steps as usize))
    }

    fn validate(&self) -> Result<usize> {
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(Error::parameter("dt_s", self.dt_s, "finite and > 0"));
        }
        crate::error::require_positive("duration_s", self.duration_s)?;
        crate::error::require_positive("speed_mps", self.speed_mps)?;
        crate::error::require_finite("front_start_x_m", self.front_start_x_m)?;
        if self.output_every == 0 {
            return Err(Error::parameter("output_every", 0, ">= 1"));
        }
        let steps = (self.duration_s / self.dt_s - 1e-9).ceil();
        if steps > 1e9 {
            return Err(Error::parameter("dt_s", self.dt_s, format!("large enough that duration_s / dt_s <= 1e9 (is {steps:.3e})")));
        }
        Ok(steps.max(1.0) as usize)
    }
}

/// Outputs of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOutput {
    /// Output times, s.
    pub t_s: Vec<f64>,
    /// Channel names (case-format names for the sensors).
    pub channel_names: Vec<String>,
    /// Channel values, one vector per name.
    pub channels: Vec<Vec<f64>>,
    /// Names of recorded states (empty unless requested).
    pub state_names: Vec<String>,
    /// Recorded states.
    pub states: Vec<Vec<f64>>,
    /// Road holding, front then rear.
    pub road_holding: [WheelHolding; 2],
    /// Number of RK4 steps taken.
    pub n_steps: usize,
    /// Integrate-and-dump sample times, s (empty without acquisition).
    pub acquired_t_s: Vec<f64>,
    /// Integrate-and-dump sensor channels, in the order of the vertical sensors.
    pub acquired: Vec<Vec<f64>>,
}

impl SimulationOutput {
    /// The channel called `name`.
    #[must_use]
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channel_names.iter().position(|n| n == name).map(|i| self.channels[i].as_slice())
    }
}

/// Records what a [`SimulationOutput`] holds.
struct Recorder {
    every: usize,
    record_states: bool,
    biodynamic: bool,
    active: Vec<usize>,
    t_s: Vec<f64>,
    channels: Vec<Vec<f64>>,
    states: Vec<Vec<f64>>,
    holding: [HoldingAccumulator; 2],
    /// Acquisition: (half period in steps, first window edge as a step index).
    acquisition: Option<(usize, i64)>,
    /// Sensor velocities at the acquisition window edges.
    edge_velocities: Vec<[f64; 4]>,
}

impl StepSink for Recorder {
    fn on_step(&mut self, model: &CompiledModel, s: &Step<'_>) {
        for (acc, (tire, f)) in self.holding.iter_mut().zip(model.tires.iter().zip(s.forces.iter())) {
            acc.push(f.0, tire.static_load_n);
        }
        if let Some((h, first_edge)) = self.acquisition {
            let velocities: [f64; 4] = std::array::from_fn(|i| model.sensors.vertical[i].1.dot(s.qd));
            if s.index == 0 && first_edge < 0 {
                // Edges before t = 0: the scooter was at rest in equilibrium.
                let n_before = ((-first_edge) as usize).div_ceil(2 * h);
                self.edge_velocities.extend(std::iter::repeat_n(velocities, n_before));
            }
            let rel = s.index as i64 - first_edge;
            if rel >= 0 && rel % (2 * h as i64) == 0 {
                self.edge_velocities.push(velocities);
            }
        }
        if s.index % self.every != 0 {
            return;
        }
        self.t_s.push(s.t_s);
        let sensors = model.sensors.vertical.iter().chain(model.sensors.longitudinal.iter()).map(|(_, row)| row.dot(s.qdd));
        let extra = [
            s.forces[0].0,
            s.forces[1].0,
            f64::from(u8::from(s.forces[0].0 > 0.0)),
            f64::from(u8::from(s.forces[1].0 > 0.0)),
            s.road[0].0,
            s.road[1].0,
        ];
        let rider = if self.biodynamic { vec![s.qdd[dof::RIDER_LOWER], s.qdd[dof::RIDER_UPPER]] } else { Vec::new() };
        for (channel, value) in self.channels.iter_mut().zip(sensors.chain(extra).chain(rider)) {
            channel.push(value);
        }
        if self.record_states {
            let n = self.active.len();
            for (j, &i) in self.active.iter().enumerate() {
                self.states[j].push(s.q[i]);
                self.states[n + j].push(s.qd[i]);
            }
        }
    }
}

/// Names of the recorded channels, in output order.
fn channel_names(model: &CompiledModel) -> Vec<String> {
    let mut names: Vec<String> =
        model.sensors.vertical.iter().chain(model.sensors.longitudinal.iter()).map(|(n, _)| (*n).to_string()).collect();
    names.extend(
        ["front_tire_force_n", "rear_tire_force_n", "front_contact", "rear_contact", "front_road_h_m", "rear_road_h_m"]
            .iter()
            .map(|s| (*s).to_string()),
    );
    if matches!(model.spec.rider, Rider::Biodynamic(_)) {
        names.push("rider_lower_az".into());
        names.push("rider_upper_az".into());
    }
    names
}

/// Plan and simulate one run on `road`: tabulate its random components on the
/// positions the RK4 stages visit (the exact fast path; otherwise every stage
/// would sum all the sines), and, with `envelope`, envelope each wheel's road
/// over the run's span. With a speed profile the stages do not fall on a
/// uniform grid: the road is evaluated directly.
pub fn simulate_on(
    model: &CompiledModel,
    road: &CompositeRoad,
    cfg: &RunConfig,
    envelope: Option<&EnvelopeSpec>,
) -> Result<SimulationOutput> {
    let (dt_s, speed) = (cfg.dt_s, cfg.speed_mps);
    let steps = (cfg.duration_s / dt_s).ceil();
    let tabulated;
    let road = if cfg.speed_profile.is_none() && dt_s > 0.0 && speed > 0.0 && steps.is_finite() && steps < 1e8 {
        tabulated = road.prepare_run_grids(cfg.front_start_x_m, model.spec.wheelbase_m(), speed * dt_s / 2.0, 2 * steps as usize + 2);
        &tabulated
    } else {
        road
    };
    let Some(spec) = envelope else { return simulate(model, road, cfg) };
    let treads = spec.treads(model)?;
    let x_end = match &cfg.speed_profile {
        Some(p) => p.position_m(cfg.duration_s),
        None => cfg.front_start_x_m + speed * cfg.duration_s,
    };
    let x_lo = cfg.front_start_x_m - model.spec.wheelbase_m();
    let enveloped = EnvelopedRoad::new(road, &treads, spec.hub_every, x_lo, x_end.max(cfg.front_start_x_m))?;
    simulate(model, &enveloped, cfg)
}

/// Simulate one run and record its outputs.
pub fn simulate(model: &CompiledModel, road: &dyn Road, cfg: &RunConfig) -> Result<SimulationOutput> {
    let n_steps = cfg.validate()?;
    let half_steps = cfg.half_period_steps()?;
    let spec = RunSpec {
        dt_s: cfg.dt_s,
        n_steps,
        speed_mps: cfg.speed_mps,
        front_start_x_m: cfg.front_start_x_m,
        speed_profile: cfg.speed_profile.clone(),
        initial_displacement: cfg.initial_displacement,
        initial_velocity: cfg.initial_velocity,
        resolve_contact_changes: true,
    };
    check_run(model, road, &spec)?;

    let channel_names = channel_names(model);
    let active: Vec<usize> = (0..MAX_DOF).filter(|&i| model.active[i]).collect();
    let mut state_names: Vec<String> = Vec::new();
    if cfg.record_states {
        state_names.extend(active.iter().map(|&i| dof::NAMES[i].to_string()));
        state_names.extend(active.iter().map(|&i| format!("{}_per_s", dof::NAMES[i])));
    }
    let n_out = n_steps / cfg.output_every + 1;
    let mut rec = Recorder {
        every: cfg.output_every,
        record_states: cfg.record_states,
        biodynamic: matches!(model.spec.rider, Rider::Biodynamic(_)),
        t_s: Vec::with_capacity(n_out),
        channels: vec![Vec::with_capacity(n_out); channel_names.len()],
        states: vec![Vec::with_capacity(n_out); state_names.len()],
        active,
        holding: Default::default(),
        acquisition: half_steps.zip(cfg.acquisition).map(|(h, acq)| (h, acq.start_step as i64 - h as i64)),
        edge_velocities: Vec::new(),
    };
    run(model, road, &spec, &mut rec)?;

    let mut acquired_t_s = Vec::new();
    let mut acquired = vec![Vec::new(); 4];
    if let Some(acq) = cfg.acquisition {
        let fs = acq.sample_rate_hz;
        for (k, pair) in rec.edge_velocities.windows(2).enumerate() {
            acquired_t_s.push(acq.start_step as f64 * cfg.dt_s + k as f64 / fs);
            for (i, channel) in acquired.iter_mut().enumerate() {
                channel.push((pair[1][i] - pair[0][i]) * fs);
            }
        }
    }
    Ok(SimulationOutput {
        t_s: rec.t_s,
        channel_names,
        channels: rec.channels,
        state_names,
        states: rec.states,
        road_holding: [rec.holding[0].finish(model.tires[0].static_load_n), rec.holding[1].finish(model.tires[1].static_load_n)],
        n_steps,
        acquired_t_s,
        acquired,
    })
}
