//! The scalar reducer of a run (the general loop's and the stepped linear
//! map's): each step's sensor accelerations through the weighting filters into
//! the comfort meters, and the tyre forces into the road-holding accumulators.
//! The lane kernel keeps the same sums lane-wise ([`crate::sweep::lane::reduce`]);
//! both hand over to [`run_figures`].

use super::{settle_steps, McSettings, RunFigures};
use crate::comfort::{ComfortAccumulator, WeightingFilter};
use crate::error::Result;
use crate::model::CompiledModel;
use crate::road_holding::{HoldingAccumulator, WheelHolding};
use crate::stepper::{Step, StepSink};

/// The scalar reducer of one run: weighting filters and comfort meters per
/// channel, road holding per wheel, the settling steps left out.
pub(super) struct Reducer {
    /// Steps left out of the figures at the start.
    skip: usize,
    seen: usize,
    channels: Vec<usize>,
    filters: Vec<WeightingFilter>,
    meters: Vec<ComfortAccumulator>,
    holding: [HoldingAccumulator; 2],
    static_load_n: [f64; 2],
    road_holding: bool,
}

impl Reducer {
    /// A reducer whose channels run copies of `filter` (the weighting designed
    /// once per point: the design is far dearer than a run's filtering).
    pub(super) fn new(settings: &McSettings, static_load_n: [f64; 2], filter: &WeightingFilter) -> Result<Self> {
        let fs = 1.0 / settings.dt_s;
        let mut filters = Vec::new();
        let mut meters = Vec::new();
        for _ in &settings.channels {
            filters.push(filter.clone());
            meters.push(ComfortAccumulator::new(fs, settings.integration_time_s)?);
        }
        let skip = settle_steps(settings);
        Ok(Self {
            skip,
            seen: 0,
            channels: settings.channels.clone(),
            filters,
            meters,
            holding: Default::default(),
            static_load_n,
            road_holding: settings.road_holding,
        })
    }

    #[inline]
    pub(super) fn push(&mut self, sensors: &[f64; 4], forces: [f64; 2]) {
        let keep = self.seen >= self.skip;
        self.seen += 1;
        for ((&c, f), m) in self.channels.iter().zip(self.filters.iter_mut()).zip(self.meters.iter_mut()) {
            let a_w = f.step(sensors[c]);
            if keep {
                m.push_quiet(a_w);
            }
        }
        if !keep {
            return;
        }
        for (h, (&f, &s)) in self.holding.iter_mut().zip(forces.iter().zip(self.static_load_n.iter())) {
            h.push(f, s);
        }
    }

    /// Whole weighted sequences and forces of a run (step points 0..=n).
    pub(super) fn push_sequences(&mut self, weighted_ms2: &[Vec<f64>], forces_n: Option<&[Vec<f64>; 2]>) {
        let count = weighted_ms2.first().map_or(0, Vec::len);
        let skip = self.skip.saturating_sub(self.seen).min(count);
        self.seen += count;
        for (m, w) in self.meters.iter_mut().zip(weighted_ms2) {
            m.push_record(&w[skip..]);
        }
        for (h, (f, &s)) in self.holding.iter_mut().zip(forces_n.into_iter().flatten().zip(self.static_load_n.iter())) {
            f[skip..].iter().for_each(|&v| h.push(v, s));
        }
    }

    pub(super) fn finish(&self, linear_path: bool) -> Result<RunFigures> {
        run_figures(&self.meters, &self.holding, self.static_load_n, self.road_holding, linear_path)
    }
}

/// A run's figures from its reduced channels and wheels (road-holding figures
/// NaN unless asked for).
pub(super) fn run_figures(
    meters: &[ComfortAccumulator],
    holding: &[HoldingAccumulator; 2],
    static_load_n: [f64; 2],
    road_holding: bool,
    linear_path: bool,
) -> Result<RunFigures> {
    Ok(RunFigures {
        comfort: meters.iter().map(ComfortAccumulator::figures).collect::<Result<_>>()?,
        holding: std::array::from_fn(|t| {
            let h = holding[t].finish(static_load_n[t]);
            if road_holding {
                h
            } else {
                WheelHolding {
                    mean_force_n: f64::NAN,
                    dynamic_load_coefficient: f64::NAN,
                    contact_loss_share: f64::NAN,
                    min_force_n: f64::NAN,
                    ..h
                }
            }
        }),
        linear_path,
    })
}

impl StepSink for Reducer {
    fn on_step(&mut self, model: &CompiledModel, s: &Step<'_>) {
        let sensors: [f64; 4] = std::array::from_fn(|i| model.sensors.vertical[i].1.dot(s.qdd));
        self.push(&sensors, [s.forces[0].0, s.forces[1].0]);
    }
}
