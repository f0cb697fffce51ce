//! The hand-over of a (model, speed) to the lane kernel
//! ([`crate::sweep::lane::kernel`]): the kernel for the model's coordinate
//! count, its stage road plan and filter sections, and each lane group's start
//! from static equilibrium and its figures.

use super::reduce::run_figures;
use super::{settle_steps, McSettings, PointRunner, RunFigures};
use crate::comfort::biquad::Biquad;
use crate::comfort::WeightingFilter;
use crate::error::{Error, Result};
use crate::model::equilibrium::static_state;
use crate::model::CompiledModel;
use crate::road::iso8608::Realisation;
use crate::sweep::lane::kernel::{run_group, Backend, RunSetup, StepModel, LANES};
use crate::sweep::lane::stage_road::{StageRoadChoices, StageRoadPlan};

/// The stepped kernel of a model, its coordinate count erased.
pub(super) trait SteppedRunner: Send + Sync {
    /// Run the realisations `reals` of `point` (at most [`LANES`]) as one lane group.
    fn run_group(&self, point: &PointRunner<'_>, reals: &[&Realisation]) -> Vec<Result<RunFigures>>;
    /// Run on `backend` from now on.
    fn set_backend(&mut self, backend: Backend);
}

struct Stepped<const N: usize> {
    model: StepModel<N>,
    road: StageRoadPlan,
    sections: Vec<Biquad>,
    backend: Backend,
}

pub(super) fn stepped_runner(
    model: &CompiledModel,
    settings: &McSettings,
    speed_mps: f64,
    n_steps: usize,
    filter: &WeightingFilter,
    choices: &StageRoadChoices,
) -> Option<Box<dyn SteppedRunner>> {
    fn with<const N: usize>(model: &CompiledModel, road: StageRoadPlan, sections: Vec<Biquad>) -> Option<Box<dyn SteppedRunner>> {
        StepModel::<N>::new(model).map(|m| Box::new(Stepped { model: m, road, sections, backend: Backend::Best }) as Box<dyn SteppedRunner>)
    }
    let wb = model.spec.wheelbase_m();
    let road = StageRoadPlan::new(
        &settings.road.omegas_rad_per_m(),
        &settings.road.amplitudes_m(),
        speed_mps * settings.dt_s / 2.0,
        2 * n_steps + 1,
        [wb, 0.0],
        speed_mps,
        choices,
    );
    let sections = filter.design().sections.clone();
    match model.n_active() {
        2 => with::<2>(model, road, sections),
        3 => with::<3>(model, road, sections),
        4 => with::<4>(model, road, sections),
        5 => with::<5>(model, road, sections),
        6 => with::<6>(model, road, sections),
        _ => None,
    }
}

impl<const N: usize> SteppedRunner for Stepped<N> {
    fn set_backend(&mut self, backend: Backend) {
        self.backend = backend;
    }

    fn run_group(&self, point: &PointRunner<'_>, reals: &[&Realisation]) -> Vec<Result<RunFigures>> {
        let mut coarse = self.road.coarse_buffer::<LANES>();
        let mut scratch = self.road.scratch::<LANES>();
        let mut q0 = [[0.0; N]; LANES];
        let wb = point.model.spec.wheelbase_m();
        let used = reals.len().min(LANES);
        let mut starts: Vec<Result<()>> = Vec::with_capacity(used);
        for (lane, real) in reals.iter().enumerate().take(LANES) {
            self.road.evaluate_lane(real, lane, &mut coarse, &mut scratch);
            // Rest on the road under the contacts (front at wb, rear at 0), as the loops start.
            starts.push(static_state(point.model, [real.direct(wb).0, real.direct(0.0).0]).map(|q| {
                for (i, &a) in self.model.active().iter().enumerate() {
                    q0[lane][i] = q[a];
                }
            }));
        }
        // Padding lanes repeat lane 0 (their results are dropped).
        coarse.pad_lanes(used);
        for lane in used..LANES {
            q0[lane] = q0[0];
        }
        let setup = RunSetup {
            n_steps: point.n_steps,
            dt_s: point.settings.dt_s,
            channels: &point.settings.channels,
            sections: &self.sections,
            integration_time_s: point.settings.integration_time_s,
            skip: settle_steps(point.settings),
            forces: point.settings.road_holding,
        };
        let static_load = [point.model.tires[0].static_load_n, point.model.tires[1].static_load_n];
        let lanes = match run_group::<N>(self.backend, &self.model, &self.road, &coarse, &mut scratch, &q0, &setup, used) {
            Ok(lanes) => lanes,
            Err(e) => return reals.iter().map(|_| Err(e.clone())).collect(),
        };
        starts
            .into_iter()
            .zip(lanes)
            .map(|(start, lane)| {
                start?;
                if let Some(step) = lane.first_non_finite_step {
                    return Err(Error::Integration { t_s: step as f64 * point.settings.dt_s, reason: "non-finite state".into() });
                }
                run_figures(&lane.comfort, &lane.holding, static_load, point.settings.road_holding, false)
            })
            .collect()
    }
}
