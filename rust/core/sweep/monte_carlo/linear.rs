//! The exact paths of a linear-tire model, for any state size: the
//! harmonic evaluation and the stepped linear map (see the parent module and
//! [`crate::sweep::exact::harmonic`]). Both give the general loop's RK4 result up to
//! round-off while both tires stay loaded; a run in which a wheel may lift
//! off is handed back (`None`) to the stepped kernel
//! ([`crate::sweep::lane::kernel`]). Which path runs depends only on the realisation.

use nalgebra::SVector;

use super::reduce::Reducer;
use super::{LinearPath, McSettings, PointRunner, RunFigures, RunRoad};
use crate::comfort::WeightingFilter;
use crate::error::Result;
use crate::model::equilibrium::static_state;
use crate::model::linear_rk4::{LinearStep, N_INPUTS};
use crate::model::CompiledModel;
use crate::road::iso8608::Realisation;
use crate::sweep::exact::harmonic::HarmonicPlan;

/// A linear model's runner, its state size erased.
pub(super) trait LinearRunner: Send + Sync {
    /// Run realisation `real` of `point`; `None` if a wheel may lift off
    /// (the linear model does not hold: the caller steps the run).
    fn run(&self, point: &PointRunner<'_>, real: &Realisation) -> Result<Option<RunFigures>>;
}

struct LinearPaths<const N: usize> {
    lin: LinearStep<N>,
    harmonic: Option<HarmonicPlan<N>>,
    /// Under unilateral contact, a wheel is expected to lift at least once a
    /// run ([`HarmonicPlan::expected_lift_offs`] > 1): every run goes to the
    /// stepped kernel without first evaluating the forces in vain.
    lifts: bool,
}

/// Expected lift-offs per run above which runs are stepped straight away.
const LIFT_OFFS_TO_STEP: f64 = 1.0;

/// The linear paths of `model` (`None` for nonlinear tires).
pub(super) fn build(
    model: &CompiledModel,
    settings: &McSettings,
    speed_mps: f64,
    n_steps: usize,
    weighting: &WeightingFilter,
) -> Result<Option<Box<dyn LinearRunner>>> {
    fn with<const N: usize>(
        model: &CompiledModel,
        settings: &McSettings,
        speed_mps: f64,
        n_steps: usize,
        weighting: &WeightingFilter,
    ) -> Result<Option<Box<dyn LinearRunner>>> {
        let Some(lin) = LinearStep::<N>::new(model, settings.dt_s) else { return Ok(None) };
        let harmonic = if settings.linear_path == LinearPath::Harmonic {
            let wb = model.spec.wheelbase_m();
            HarmonicPlan::new(
                &lin,
                &weighting.design().sections,
                &settings.channels,
                &settings.road.omegas_rad_per_m(),
                speed_mps,
                settings.dt_s,
                wb,
                wb,
                n_steps + 1,
                settings.road_holding || lin.unilateral,
            )
        } else {
            None
        };
        let duration_s = n_steps as f64 * settings.dt_s;
        let lifts = lin.unilateral
            && harmonic
                .as_ref()
                .is_some_and(|p| p.expected_lift_offs(&settings.road.amplitudes_m(), speed_mps, duration_s) > LIFT_OFFS_TO_STEP);
        Ok(Some(Box::new(LinearPaths { lin, harmonic, lifts })))
    }
    // 2 × active coordinates: rigid rider 4, biodynamic 10, with a compliant stem 12.
    match 2 * model.active.iter().filter(|&&a| a).count() {
        2 => with::<2>(model, settings, speed_mps, n_steps, weighting),
        4 => with::<4>(model, settings, speed_mps, n_steps, weighting),
        6 => with::<6>(model, settings, speed_mps, n_steps, weighting),
        8 => with::<8>(model, settings, speed_mps, n_steps, weighting),
        10 => with::<10>(model, settings, speed_mps, n_steps, weighting),
        12 => with::<12>(model, settings, speed_mps, n_steps, weighting),
        _ => Ok(None),
    }
}

impl<const N: usize> LinearRunner for LinearPaths<N> {
    fn run(&self, point: &PointRunner<'_>, real: &Realisation) -> Result<Option<RunFigures>> {
        if self.lifts {
            return Ok(None);
        }
        let static_load = self.lin.static_load_n;
        if let Some(plan) = &self.harmonic {
            let wb = point.model.spec.wheelbase_m();
            // Rest on the road under the contacts (front at wb, rear at 0), as the loops start.
            let rest = static_state(point.model, [real.direct(wb).0, real.direct(0.0).0])?;
            let Some(seq) = plan.run(real, &self.lin.state_at_rest(&rest), self.lin.unilateral, &mut plan.scratch()) else {
                return Ok(None);
            };
            let mut reducer = point.reducer(static_load)?;
            reducer.push_sequences(&seq.weighted_ms2, seq.forces_n.as_ref());
            return reducer.finish(true).map(Some);
        }
        let road = point.run_road(real.clone())?;
        let mut reducer = point.reducer(static_load)?;
        if self.run_stepped(point, &road, &mut reducer)? {
            return reducer.finish(true).map(Some);
        }
        Ok(None)
    }
}

/// The road input `[h_f, ḣ_f, h_r, ḣ_r]` at half-step node k.
fn input(road: &RunRoad, speed: f64, k: usize) -> SVector<f64, N_INPUTS> {
    SVector::<f64, N_INPUTS>::new(road.front.h_m[k], road.front.slope[k] * speed, road.rear.h_m[k], road.rear.slope[k] * speed)
}

impl<const N: usize> LinearPaths<N> {
    /// The stepped linear map; `false` (figures unusable) if a wheel would lift off.
    fn run_stepped(&self, point: &PointRunner<'_>, road: &RunRoad, reducer: &mut Reducer) -> Result<bool> {
        let (lin, n, speed) = (&self.lin, point.n_steps, point.speed_mps);
        let mut u0 = input(road, speed, 0);
        // Start at rest in static equilibrium on the road under the contacts, as
        // the general loop does (same Newton solve; exact for a linear model).
        let mut y = lin.state_at_rest(&static_state(point.model, [u0[0], u0[2]])?);
        for step in 0..=n {
            let forces = lin.tire_forces_n(&y, &u0);
            if lin.unilateral && (forces[0] <= 0.0 || forces[1] <= 0.0) {
                return Ok(false);
            }
            reducer.push(&lin.sensors(&y, &u0), forces);
            if step == n {
                break;
            }
            let uh = input(road, speed, 2 * step + 1);
            let u1 = input(road, speed, 2 * step + 2);
            y = lin.advance(&y, &u0, &uh, &u1);
            u0 = u1;
        }
        Ok(true)
    }
}
