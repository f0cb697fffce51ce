//! One Monte-Carlo run reduced to its figures as it streams:
//! ISO 8608 realisation → RK4 → ISO 2631-1 weighting → a_w, MTVV, VDV,
//! crest factor per sensor channel, and road holding per wheel. No time
//! history is kept.
//!
//! Geometry: the run starts in static equilibrium with the rear contact at
//! x = 0 (front at the wheelbase) and lasts `length_m / v`. The road is
//! tabulated by the exact fast path on the two grids the RK4 stages visit
//! (front and rear, spacing v dt / 2), so each stage reads its input by index.
//!
//! Linear-tire models take exact shortcuts of the same RK4 (child module
//! `linear`): the closed-form harmonic evaluation of the linear map
//! ([`crate::sweep::exact::harmonic`]) while both tires stay loaded. Every other run
//! (nonlinear tires; a wheel lifting off) is stepped by the lane-wise kernel
//! ([`crate::sweep::lane::kernel`], handed over by the child module `stepped`),
//! several realisations at a time on the road's stage nodes
//! ([`crate::sweep::lane::stage_road`]). The general loop's runs, and the
//! stepped linear map's, are reduced by the child module `reduce`. The figures
//! never depend on the path beyond round-off, nor on which realisations share
//! a lane group. An enveloped road is no sum of sines: its runs take the
//! stepped linear map or the general loop on the enveloped grids.

#[cfg(test)]
mod contact_change_tests;
mod linear;
mod reduce;
mod stepped;

use reduce::Reducer;
use stepped::{stepped_runner, SteppedRunner};

use crate::comfort::{ComfortFigures, DesignMemo, Weighting, WeightingFilter};
use crate::error::{require_positive, Error, Result};
use crate::model::CompiledModel;
use crate::road::envelope::Tread;
use crate::road::enveloped::{envelope_stage_grid, EnvelopeSpec};
use crate::road::fast_eval::{GridSpec, SampledGrid};
use crate::road::iso8608::{Iso8608Spec, Realisation};
use crate::road::Road;
use crate::road_holding::WheelHolding;
use crate::stepper::{check_run, run, RunSpec};
use crate::sweep::lane::kernel::{Backend, LANES};
use crate::sweep::lane::stage_road::StageRoadChoices;

/// How a run is computed. Every choice gives the same RK4 result up to
/// round-off. `Stepping` and `Harmonic` run nonlinear models, and linear ones
/// whose wheel may lift off, by the stepped kernel; `Off` runs everything by
/// the general loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearPath {
    /// The general loop ([`crate::stepper::run`]) for every model (reference).
    Off,
    /// RK4 as an exact linear map, stepped ([`crate::model::linear_rk4::LinearStep`]).
    Stepping,
    /// The same map evaluated in closed form: steady state by line gains and
    /// chirp-z, plus the start transient as a blocked free response
    /// ([`crate::sweep::exact::harmonic::HarmonicPlan`]). Fastest.
    Harmonic,
}

/// Settings shared by every run of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct McSettings {
    /// Random road.
    pub road: Iso8608Spec,
    /// Seed of the realisation family.
    pub seed: u64,
    /// Road length travelled, m.
    pub length_m: f64,
    /// RK4 step, s (also the weighting filters' sample interval).
    pub dt_s: f64,
    /// Frequency weighting of the vertical channels.
    pub weighting: Weighting,
    /// Integration time of the running RMS, s (1 s in ISO 2631-1).
    pub integration_time_s: f64,
    /// Vertical sensor indices to reduce (0 front hub, 1 rear hub, 2 deck, 3 handlebar).
    pub channels: Vec<usize>,
    /// Which exact path linear models take (results are the same up to
    /// round-off; the others are kept for checks).
    pub linear_path: LinearPath,
    /// Compute the road-holding figures (tire force statistics); without
    /// them they are NaN and a bilateral linear run skips its force sequences.
    pub road_holding: bool,
    /// Time at the start of each run left out of the figures, s (>= 0): the
    /// start from static equilibrium is not the stationary response. The
    /// filters still run through it. 0 = the whole record (the standard's a_w).
    pub settle_s: f64,
}

impl McSettings {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        self.road.validate("road.")?;
        require_positive("length_m", self.length_m)?;
        require_positive("dt_s", self.dt_s)?;
        require_positive("integration_time_s", self.integration_time_s)?;
        crate::error::require_non_negative("settle_s", self.settle_s)?;
        if self.channels.is_empty() {
            return Err(Error::parameter("channels", "[]", "at least one sensor channel"));
        }
        if let Some(c) = self.channels.iter().find(|&&c| c >= 4) {
            return Err(Error::parameter("channels", c, "sensor indices 0..=3"));
        }
        Ok(())
    }

    /// The weighting filter (at rest) of every run: `weighting` at the rate 1/`dt_s`, from
    /// `designs`. A rate the weighting refuses is the step's fault, so the error names `dt_s`.
    pub fn weighting_filter(&self, designs: &DesignMemo) -> Result<WeightingFilter> {
        let (weighting, fs_hz) = (self.weighting, 1.0 / self.dt_s);
        let design = designs.get_or_design(weighting, fs_hz).map_err(|e| match e {
            Error::Parameter { parameter, allowed, .. } if parameter == "fs_hz" => {
                let min_fs_hz = weighting.min_fs_hz();
                let allowed = if fs_hz < min_fs_hz {
                    format!(
                        "<= {:e} s for {weighting}: the weighting filters at the rate 1/dt_s, which must be >= {min_fs_hz} Hz",
                        1.0 / min_fs_hz
                    )
                } else {
                    format!("a step whose rate 1/dt_s = {fs_hz} Hz suits {weighting}: {allowed}")
                };
                Error::parameter("dt_s", self.dt_s, allowed)
            }
            other => other,
        })?;
        Ok(WeightingFilter::from_design(design))
    }
}

/// Figures of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFigures {
    /// Comfort figures per requested channel, in `McSettings::channels` order.
    pub comfort: Vec<ComfortFigures>,
    /// Road holding, front then rear.
    pub holding: [WheelHolding; 2],
    /// Whether the exact linear-map path produced it.
    pub linear_path: bool,
}

/// The road of one run: its realisation and the two stage grids.
struct RunRoad {
    real: Realisation,
    front: SampledGrid,
    rear: SampledGrid,
}

impl Road for RunRoad {
    fn height_slope(&self, x_m: f64) -> (f64, f64) {
        self.front.lookup(x_m).or_else(|| self.rear.lookup(x_m)).unwrap_or_else(|| self.real.direct(x_m))
    }

    // Each contact reads its own wheel's grid, which differ once the road is
    // enveloped per tyre. Off the grids (never at constant speed) the geometric road.
    fn wheel_height_slope(&self, wheel: usize, x_m: f64) -> (f64, f64) {
        let grid = if wheel == 0 { &self.front } else { &self.rear };
        grid.lookup(x_m).unwrap_or_else(|| self.height_slope(x_m))
    }
}

/// Number of steps of a run at `speed_mps`.
pub fn n_steps(settings: &McSettings, speed_mps: f64) -> Result<usize> {
    require_positive("speed_mps", speed_mps)?;
    let steps = (settings.length_m / speed_mps / settings.dt_s).round();
    if !(1.0..=1e9).contains(&steps) {
        return Err(Error::parameter("dt_s", settings.dt_s, "such that length_m / speed / dt_s is between 1 and 1e9 steps"));
    }
    Ok(steps as usize)
}

/// Step points left out of a run's figures at its start (the settling time).
fn settle_steps(settings: &McSettings) -> usize {
    (settings.settle_s / settings.dt_s).round() as usize
}

/// Everything fixed for one (model, speed) pair.
pub struct PointRunner<'a> {
    model: &'a CompiledModel,
    settings: &'a McSettings,
    speed_mps: f64,
    n_steps: usize,
    /// The exact paths of a linear-tire model (any state size), if allowed.
    linear: Option<Box<dyn linear::LinearRunner>>,
    /// The stepped kernel (unless the general loop is asked for).
    stepped: Option<Box<dyn SteppedRunner>>,
    /// The weighting filter at rest.
    filter: WeightingFilter,
    /// Tyre enveloping of each run's road, per wheel ([`PointRunner::with_envelope`]).
    envelope: Option<([Tread; 2], usize)>,
}

impl<'a> PointRunner<'a> {
    /// Check the step and prepare the linear path and the stepped kernel, whose
    /// stage-road plan looks its interpolation up in, or adds it to, `choices`
    /// (one per study, shared by its points).
    pub fn new(model: &'a CompiledModel, settings: &'a McSettings, speed_mps: f64, choices: &StageRoadChoices) -> Result<Self> {
        settings.validate()?;
        // A memo of its own: this runner's one design is all it would keep.
        let filter = settings.weighting_filter(&DesignMemo::default())?;
        Self::with_filter(model, settings, speed_mps, choices, &filter)
    }

    /// [`Self::new`] with the weighting filter (at rest) made already, of
    /// `settings.weighting` at 1/`settings.dt_s`: a study designs it once for
    /// all its points ([`crate::sweep::study::run_study`], [`McSettings::weighting_filter`]).
    pub fn with_filter(
        model: &'a CompiledModel,
        settings: &'a McSettings,
        speed_mps: f64,
        choices: &StageRoadChoices,
        filter: &WeightingFilter,
    ) -> Result<Self> {
        settings.validate()?;
        let d = filter.design();
        if d.weighting != settings.weighting || d.fs_hz != 1.0 / settings.dt_s {
            return Err(Error::parameter(
                "filter",
                format!("{} at {} Hz", d.weighting, d.fs_hz),
                format!("the settings' weighting {} at 1/dt_s = {} Hz", settings.weighting, 1.0 / settings.dt_s),
            ));
        }
        let n = n_steps(settings, speed_mps)?;
        if settings.settle_s >= n as f64 * settings.dt_s {
            return Err(Error::parameter("settle_s", settings.settle_s, format!("< the run's duration {:.3} s", n as f64 * settings.dt_s)));
        }
        let spec = RunSpec {
            dt_s: settings.dt_s,
            n_steps: n,
            speed_mps,
            front_start_x_m: model.spec.wheelbase_m(),
            speed_profile: None,
            initial_displacement: None,
            initial_velocity: None,
            resolve_contact_changes: false,
        };
        // Flat stand-in: the random road is defined everywhere.
        check_run(model, &crate::road::CompositeRoad::default(), &spec)?;
        let (linear, stepped) = if settings.linear_path == LinearPath::Off {
            (None, None)
        } else {
            (linear::build(model, settings, speed_mps, n, filter)?, stepped_runner(model, settings, speed_mps, n, filter, choices))
        };
        Ok(Self { model, settings, speed_mps, n_steps: n, linear, stepped, filter: filter.clone(), envelope: None })
    }

    /// A fresh reducer of one run.
    fn reducer(&self, static_load_n: [f64; 2]) -> Result<Reducer> {
        Reducer::new(self.settings, static_load_n, &self.filter)
    }

    /// Envelope every run's road through the model's tyres (static wheel
    /// loads, tyre laws, `spec`'s radii; `crate::road::enveloped`). The enveloped road is no
    /// sum of sines, so neither the harmonic path nor the lane-wise kernel (whose stage road
    /// is the sum of sines, [`crate::sweep::lane::stage_road::StageRoadPlan`]) can take it: a linear model is stepped
    /// instead, and every other run goes through the general loop on the enveloped grids
    /// ([`Self::uses_harmonic_path`] says which).
    pub fn with_envelope(mut self, spec: &EnvelopeSpec) -> Result<Self> {
        self.envelope = Some((spec.treads(self.model)?, spec.hub_every));
        self.stepped = None;
        if self.settings.linear_path == LinearPath::Harmonic {
            let stepped = McSettings { linear_path: LinearPath::Stepping, ..self.settings.clone() };
            self.linear = linear::build(self.model, &stepped, self.speed_mps, self.n_steps, &self.filter)?;
        }
        Ok(self)
    }

    /// Run the stepped kernel on `backend` (tests compare the backends; runs
    /// take [`Backend::Best`]).
    #[must_use]
    pub fn with_stepped_backend(mut self, backend: Backend) -> Self {
        if let Some(s) = &mut self.stepped {
            s.set_backend(backend);
        }
        self
    }

    /// Whether runs may take the harmonic (closed-form) path: a linear model, no enveloping.
    #[must_use]
    pub fn uses_harmonic_path(&self) -> bool {
        self.linear.is_some() && self.envelope.is_none() && self.settings.linear_path == LinearPath::Harmonic
    }

    /// Run realisation `realisation` and reduce it.
    pub fn run(&self, realisation: u64) -> Result<RunFigures> {
        self.run_batch(&[realisation])
            .pop()
            .unwrap_or_else(|| Err(Error::Numerical { what: "internal: the runner returned no result".into() }))
    }

    /// Run several realisations, in order: those the stepped kernel takes go
    /// through it [`LANES`] at a time. Each result is the same whatever the
    /// batch it came in.
    pub fn run_batch(&self, realisations: &[u64]) -> Vec<Result<RunFigures>> {
        let mut out: Vec<Option<Result<RunFigures>>> = (0..realisations.len()).map(|_| None).collect();
        let mut queue: Vec<(usize, Realisation)> = Vec::new();
        for (i, &r) in realisations.iter().enumerate() {
            let real = match self.settings.road.realise(self.settings.seed, r) {
                Ok(real) => real,
                Err(e) => {
                    out[i] = Some(Err(e));
                    continue;
                }
            };
            if let Some(paths) = &self.linear {
                match paths.run(self, &real) {
                    Ok(Some(figures)) => {
                        out[i] = Some(Ok(figures));
                        continue;
                    }
                    Ok(None) => {}
                    Err(e) => {
                        out[i] = Some(Err(e));
                        continue;
                    }
                }
            }
            if self.stepped.is_some() {
                queue.push((i, real));
            } else {
                out[i] = Some(self.run_road(real).and_then(|road| self.run_general_on(&road, false)));
            }
        }
        if let Some(stepped) = &self.stepped {
            for group in queue.chunks(LANES) {
                let reals: Vec<&Realisation> = group.iter().map(|(_, r)| r).collect();
                for ((i, _), res) in group.iter().zip(stepped.run_group(self, &reals)) {
                    out[*i] = Some(res);
                }
            }
        }
        out.into_iter()
            .map(|r| r.unwrap_or_else(|| Err(Error::Numerical { what: "internal: a run was left without a result".into() })))
            .collect()
    }

    /// The realisation tabulated on the two grids the RK4 stages visit.
    fn run_road(&self, real: Realisation) -> Result<RunRoad> {
        let wb = self.model.spec.wheelbase_m();
        let dx = self.speed_mps * self.settings.dt_s / 2.0;
        let count = 2 * self.n_steps + 1;
        let mut road = RunRoad {
            front: SampledGrid::new(&real, GridSpec { start_x_m: wb, dx_m: dx, count }),
            rear: SampledGrid::new(&real, GridSpec { start_x_m: 0.0, dx_m: dx, count }),
            real,
        };
        if let Some(([front, rear], every)) = &self.envelope {
            envelope_stage_grid(&road.real, &mut road.front, front, *every)?;
            envelope_stage_grid(&road.real, &mut road.rear, rear, *every)?;
        }
        Ok(road)
    }

    /// The general loop on `road`. `resolve_contact_changes` stays off for the runs (the lane kernel,
    /// which the tests hold equal to this loop, steps through a lift-off whole); on only where a test
    /// measures what that costs.
    fn run_general_on(&self, road: &RunRoad, resolve_contact_changes: bool) -> Result<RunFigures> {
        let wb = self.model.spec.wheelbase_m();
        let static_load = [self.model.tires[0].static_load_n, self.model.tires[1].static_load_n];
        let mut reducer = self.reducer(static_load)?;
        let spec = RunSpec {
            dt_s: self.settings.dt_s,
            n_steps: self.n_steps,
            speed_mps: self.speed_mps,
            front_start_x_m: wb,
            speed_profile: None,
            initial_displacement: None,
            initial_velocity: None,
            resolve_contact_changes,
        };
        run(self.model, road, &spec, &mut reducer)?;
        reducer.finish(false)
    }
}
