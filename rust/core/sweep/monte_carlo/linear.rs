//! The exact paths of a linear-tire model, for any state size: the
//! harmonic evaluation, the stepped linear map, and the clamped stepping for
//! runs in which a wheel lifts off (see the parent module and
//! [`crate::sweep::harmonic`]). Every path gives the general loop's RK4
//! result up to round-off; which one runs depends only on the realisation.

use nalgebra::SVector;

use super::{LinearPath, McSettings, PointRunner, Reducer, RunFigures, RunRoad};
use crate::comfort::WeightingFilter;
use crate::error::Result;
use crate::model::equilibrium::static_state;
use crate::model::linear_rk4::{LinearStep, N_INPUTS};
use crate::model::CompiledModel;
use crate::road::iso8608::Realisation;
use crate::sweep::harmonic::HarmonicPlan;

/// A linear model's runner, its state size erased.
pub(super) trait LinearRunner: Send + Sync {
    /// Run realisation `real` of `point`.
    fn run(&self, point: &PointRunner<'_>, real: Realisation) -> Result<RunFigures>;
}

struct LinearPaths<const N: usize> {
    lin: LinearStep<N>,
    harmonic: Option<HarmonicPlan<N>>,
}

/// The linear paths of `model` (`None` for nonlinear tires).
pub(super) fn build(
    model: &CompiledModel,
    settings: &McSettings,
    speed_m_per_s: f64,
    n_steps: usize,
) -> Result<Option<Box<dyn LinearRunner>>> {
    fn with<const N: usize>(
        model: &CompiledModel,
        settings: &McSettings,
        speed_m_per_s: f64,
        n_steps: usize,
    ) -> Result<Option<Box<dyn LinearRunner>>> {
        let Some(lin) = LinearStep::<N>::new(model, settings.dt_s) else { return Ok(None) };
        let harmonic = if settings.linear_path == LinearPath::Harmonic {
            let weighting = WeightingFilter::new(settings.weighting, 1.0 / settings.dt_s)?;
            let wb = model.spec.wheelbase_m();
            HarmonicPlan::new(
                &lin,
                &weighting.design().sections,
                &settings.channels,
                &settings.road.omegas_rad_per_m(),
                speed_m_per_s,
                settings.dt_s,
                wb,
                wb,
                n_steps + 1,
                settings.road_holding || lin.unilateral,
            )
        } else {
            None
        };
        Ok(Some(Box::new(LinearPaths { lin, harmonic })))
    }
    // 2 × active coordinates: rigid rider 4, biodynamic 10, with a compliant stem 12.
    match 2 * model.active.iter().filter(|&&a| a).count() {
        2 => with::<2>(model, settings, speed_m_per_s, n_steps),
        4 => with::<4>(model, settings, speed_m_per_s, n_steps),
        6 => with::<6>(model, settings, speed_m_per_s, n_steps),
        8 => with::<8>(model, settings, speed_m_per_s, n_steps),
        10 => with::<10>(model, settings, speed_m_per_s, n_steps),
        12 => with::<12>(model, settings, speed_m_per_s, n_steps),
        _ => Ok(None),
    }
}

impl<const N: usize> LinearRunner for LinearPaths<N> {
    fn run(&self, point: &PointRunner<'_>, real: Realisation) -> Result<RunFigures> {
        let static_load = self.lin.static_load_n;
        if let Some(plan) = &self.harmonic {
            let wb = point.model.spec.wheelbase_m();
            // Rest on the road under the contacts (front at wb, rear at 0), as the loops start.
            let rest = static_state(point.model, [real.direct(wb).0, real.direct(0.0).0])?;
            if let Some(seq) = plan.run(&real, &self.lin.state_at_rest(&rest), self.lin.unilateral, &mut plan.scratch()) {
                let mut reducer = Reducer::new(point.settings, static_load)?;
                reducer.push_sequences(&seq.weighted_ms2, seq.forces_n.as_ref());
                return reducer.finish(true);
            }
            return self.run_clamped(point, &point.run_road(real)?);
        }
        let road = point.run_road(real)?;
        let mut reducer = Reducer::new(point.settings, static_load)?;
        if self.run_stepped(point, &road, &mut reducer)? {
            return reducer.finish(true);
        }
        self.run_clamped(point, &road)
    }
}

/// The road input `[h_f, ḣ_f, h_r, ḣ_r]` at half-step node k.
fn input(road: &RunRoad, speed: f64, k: usize) -> SVector<f64, N_INPUTS> {
    SVector::<f64, N_INPUTS>::new(road.front.h_m[k], road.front.slope[k] * speed, road.rear.h_m[k], road.rear.slope[k] * speed)
}

impl<const N: usize> LinearPaths<N> {
    /// The stepped linear map; `false` (figures unusable) if a wheel would lift off.
    fn run_stepped(&self, point: &PointRunner<'_>, road: &RunRoad, reducer: &mut Reducer) -> Result<bool> {
        let (lin, n, speed) = (&self.lin, point.n_steps, point.speed_m_per_s);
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

    /// The clamped stepping ([`LinearStep::advance_clamped`]): the general
    /// loop's RK4 on this model, for runs in which a wheel lifts off.
    fn run_clamped(&self, point: &PointRunner<'_>, road: &RunRoad) -> Result<RunFigures> {
        let (lin, n, speed) = (&self.lin, point.n_steps, point.speed_m_per_s);
        let mut reducer = Reducer::new(point.settings, lin.static_load_n)?;
        let mut u0 = input(road, speed, 0);
        let mut y = lin.state_at_rest(&static_state(point.model, [u0[0], u0[2]])?);
        for step in 0..=n {
            let (uh, u1) = if step < n { (input(road, speed, 2 * step + 1), input(road, speed, 2 * step + 2)) } else { (u0, u0) };
            let (next, sensors, forces) = lin.advance_clamped(&y, &u0, &uh, &u1, point.settings.dt_s);
            reducer.push(&sensors, forces);
            y = next;
            u0 = u1;
        }
        reducer.finish(false)
    }
}
