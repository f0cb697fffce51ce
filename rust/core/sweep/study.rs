//! The front door of a Monte-Carlo study: one spec in, the figures of every
//! run out, laid out by the figure table ([`crate::sweep::figures`]).
//!
//! [`run_study`] checks the whole spec, compiles every model and prepares every
//! (model, speed) pair before any run starts, then runs the realisations on the
//! batch engine ([`crate::sweep::engine`]) and stores each run's figures in
//! place. A run that fails keeps its error in place; the study goes on.

use crate::comfort::DesignMemo;
use crate::error::{Error, Result};
use crate::model::{CompiledModel, ScooterModel, SENSOR_CHANNELS};
use crate::road::enveloped::EnvelopeSpec;
use crate::sweep::engine::{run_task_groups, task_grid, BatchControl, Task};
use crate::sweep::figures::{channel_figures, wheel_figures, Source};
use crate::sweep::lane::stage_road::StageRoadChoices;
use crate::sweep::lane::LANES;
use crate::sweep::monte_carlo::{McSettings, PointRunner, RunFigures};

/// Everything that defines a study.
#[derive(Debug, Clone)]
pub struct StudySpec {
    /// The design points; they share the road realisations.
    pub models: Vec<ScooterModel>,
    /// Tyre enveloping of each model's roads (`None`: point contact), one per model.
    pub envelopes: Vec<Option<EnvelopeSpec>>,
    /// Speeds, m/s.
    pub speeds_mps: Vec<f64>,
    /// Road, step, weighting, channels, road holding, settling and the path
    /// linear models take ([`McSettings::linear_path`]).
    pub settings: McSettings,
    /// Realisations per (model, speed).
    pub n_realisations: u64,
    /// Index of the first realisation (a study continued in parts).
    pub realisation_offset: u64,
}

/// How a study runs; none of it changes the figures.
pub struct StudyControl<'a> {
    /// Worker threads (`None`: all cores).
    pub n_threads: Option<usize>,
    /// Runs per chunk between calls of `batch`.
    pub chunk: usize,
    /// Called between chunks (progress, cancellation).
    pub batch: &'a mut dyn BatchControl,
    /// The caller's weighting designs: the study takes its one design from here, or designs it
    /// and keeps it here, so a caller that runs many studies at one step designs it once.
    pub designs: &'a DesignMemo,
}

/// The figures of every run of a study, in (model, speed, realisation) order.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyFigures {
    /// (models, speeds, realisations).
    pub shape: [usize; 3],
    /// Requested sensor channels.
    pub n_channels: usize,
    /// Channel figures, laid out (model, speed, realisation, channel, figure)
    /// with the figures in [`channel_figures`] order; NaN where a run failed.
    pub channel: Vec<f64>,
    /// Wheel figures, laid out (model, speed, realisation, wheel, figure) with
    /// the figures in [`wheel_figures`] order; NaN where a run failed.
    pub wheel: Vec<f64>,
    /// Whether an exact linear path produced each run.
    pub linear_path: Vec<bool>,
    /// Each run's error, if it failed.
    pub errors: Vec<Option<String>>,
    /// Whether any run may take the harmonic (closed-form) path.
    pub harmonic_path: bool,
}

/// Sensor channel indices of `names` ([`SENSOR_CHANNELS`]).
pub fn channel_indices<S: AsRef<str>>(names: &[S]) -> Result<Vec<usize>> {
    names
        .iter()
        .map(|name| {
            let name = name.as_ref();
            SENSOR_CHANNELS.iter().position(|s| *s == name).ok_or_else(|| {
                Error::parameter("channels", format!("{name:?}"), format!("known channels ({})", SENSOR_CHANNELS.join(" | ")))
            })
        })
        .collect()
}

/// Name a model's parameter error by its place in the study (`models[1].tire_front.k_n_per_m`).
fn in_point(e: Error, point: usize) -> Error {
    match e {
        Error::Parameter { parameter, value, allowed } => {
            Error::Parameter { parameter: format!("models[{point}].{parameter}"), value, allowed }
        }
        other => other,
    }
}

impl StudySpec {
    /// Check what the runners do not: counts and the per-model lists.
    fn validate(&self) -> Result<()> {
        self.settings.validate()?;
        if self.n_realisations == 0 {
            return Err(Error::parameter("n_realisations", 0, ">= 1"));
        }
        if self.envelopes.len() != self.models.len() {
            return Err(Error::parameter(
                "envelope",
                format!("{} entries", self.envelopes.len()),
                format!("one per model ({})", self.models.len()),
            ));
        }
        Ok(())
    }
}

/// Run the study `spec`; every (model, speed) is checked before any run starts.
pub fn run_study(spec: &StudySpec, control: StudyControl<'_>) -> Result<StudyFigures> {
    spec.validate()?;
    let settings = &spec.settings;
    let models =
        spec.models.iter().enumerate().map(|(i, m)| CompiledModel::new(m).map_err(|e| in_point(e, i))).collect::<Result<Vec<_>>>()?;
    let n_speeds = spec.speeds_mps.len();
    let mut runners = Vec::with_capacity(models.len() * n_speeds);
    // The points with the same road lines, step and wheelbase share a stage-road plan's choice.
    let choices = StageRoadChoices::default();
    // Every point weights at the same rate: one design serves them all.
    let filter = settings.weighting_filter(control.designs)?;
    for (i, model) in models.iter().enumerate() {
        for &v in &spec.speeds_mps {
            let runner = PointRunner::with_filter(model, settings, v, &choices, &filter).map_err(|e| in_point(e, i))?;
            let runner = match &spec.envelopes[i] {
                Some(envelope) => runner.with_envelope(envelope).map_err(|e| in_point(e, i))?,
                None => runner,
            };
            runners.push(runner);
        }
    }
    let tasks = task_grid(models.len(), n_speeds, spec.n_realisations);
    let mut out = StudyFigures::new([models.len(), n_speeds, spec.n_realisations as usize], settings.channels.len());
    out.harmonic_path = runners.iter().any(PointRunner::uses_harmonic_path);
    // Groups of consecutive realisations of one (model, speed): the stepped runs advance them together.
    let work = |g: &[Task]| {
        let realisations: Vec<u64> = g.iter().map(|t| t.realisation + spec.realisation_offset).collect();
        g.first().map_or_else(Vec::new, |t| runners[t.point * n_speeds + t.speed].run_batch(&realisations))
    };
    let store = |part: &[Task], results: Vec<Result<RunFigures>>| -> Result<()> {
        for (t, r) in part.iter().zip(results) {
            out.store((t.point * n_speeds + t.speed) * spec.n_realisations as usize + t.realisation as usize, r);
        }
        Ok(())
    };
    run_task_groups(&tasks, control.chunk.max(1), control.n_threads, LANES, work, store, control.batch)?;
    Ok(out)
}

impl StudyFigures {
    /// Every figure NaN, no errors.
    fn new(shape: [usize; 3], n_channels: usize) -> Self {
        let n = shape.iter().product::<usize>();
        Self {
            shape,
            n_channels,
            channel: vec![f64::NAN; n * n_channels * channel_figures().count()],
            wheel: vec![f64::NAN; n * 2 * wheel_figures().count()],
            linear_path: vec![false; n],
            errors: vec![None; n],
            harmonic_path: false,
        }
    }

    /// Put run `k`'s figures (or its error) in place.
    fn store(&mut self, k: usize, run: Result<RunFigures>) {
        let f = match run {
            Ok(f) => f,
            Err(e) => {
                self.errors[k] = Some(e.to_string());
                return;
            }
        };
        let per_channel = channel_figures().count();
        for (c, comfort) in f.comfort.iter().enumerate() {
            let base = (k * self.n_channels + c) * per_channel;
            for (slot, fig) in self.channel[base..base + per_channel].iter_mut().zip(channel_figures()) {
                if let Source::Channel(get) = fig.source {
                    *slot = get(comfort);
                }
            }
        }
        let per_wheel = wheel_figures().count();
        for (w, holding) in f.holding.iter().enumerate() {
            let base = (k * 2 + w) * per_wheel;
            for (slot, fig) in self.wheel[base..base + per_wheel].iter_mut().zip(wheel_figures()) {
                if let Source::Wheel(get) = fig.source {
                    *slot = get(holding);
                }
            }
        }
        self.linear_path[k] = f.linear_path;
    }
}
