//! What the Monte-Carlo runs leave out by stepping through a unilateral tyre's lift-off and
//! touch-down whole: the general loop with `resolve_contact_changes` off (the computation the
//! lane kernel is held equal to) against the same loop with it on (the steps across a change of
//! contact taken as sub-steps, on the exact road), at the runs' own step, on roads rough enough
//! to lift a wheel.

use super::{LinearPath, McSettings, PointRunner, RunFigures};
use crate::comfort::Weighting;
use crate::model::{presets, CompiledModel, Contact};
use crate::road::iso8608::Iso8608Spec;
use crate::sweep::lane::stage_road::StageRoadChoices;

/// Both figures of one realisation: stepped through whole, and resolved.
fn both(runner: &PointRunner, realisation: u64) -> (RunFigures, RunFigures) {
    let real = runner.settings.road.realise(runner.settings.seed, realisation).unwrap_or_else(|e| panic!("{e}"));
    let road = runner.run_road(real).unwrap_or_else(|e| panic!("{e}"));
    let whole = runner.run_general_on(&road, false).unwrap_or_else(|e| panic!("{e}"));
    let resolved = runner.run_general_on(&road, true).unwrap_or_else(|e| panic!("{e}"));
    (whole, resolved)
}

/// Runs that lift a wheel: the mean figures over 40 realisations (weighted RMS of the deck and the
/// handlebar, the front wheel's dynamic load coefficient and its share of time without contact) at
/// the default Monte-Carlo step of 1 ms move by little when each lift-off and touch-down is resolved.
/// A single realisation may move by more: a hopping wheel's run can be chaotic, its figures then
/// converge at no step, and only the ensemble's mean means something (docs/model.md has both).
#[test]
fn stepping_through_a_lift_off_whole_moves_the_mean_figures_little() {
    let compiled = |spec| CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"));
    let works = [
        ("seed000 quadratic", compiled(presets::seed000(75.0, 2.0, Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"))), 1e-4),
        ("cano2024 unilateral", compiled(presets::cano2024(Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"))), 2e-6),
    ];
    let n: u32 = 40;
    for (name, model, phi0_m3) in &works {
        let mut road = Iso8608Spec::new(*phi0_m3);
        road.n_sines = 200;
        let settings = McSettings {
            road,
            seed: 7,
            length_m: 60.0,
            dt_s: 1e-3,
            weighting: Weighting::Wk,
            integration_time_s: 1.0,
            channels: vec![0, 1],
            linear_path: LinearPath::Off,
            road_holding: true,
            settle_s: 0.0,
        };
        let runner = PointRunner::new(model, &settings, 25.0 / 3.6, &StageRoadChoices::default()).unwrap_or_else(|e| panic!("{e}"));
        // [whole, resolved] x [deck a_w, bar a_w, front DLC, front contact-loss share], means.
        let mut mean = [[0.0_f64; 4]; 2];
        for r in 0..n {
            let (whole, resolved) = both(&runner, u64::from(r));
            for (m, f) in mean.iter_mut().zip([&whole, &resolved]) {
                let figures =
                    [f.comfort[0].a_w_ms2, f.comfort[1].a_w_ms2, f.holding[0].dynamic_load_coefficient, f.holding[0].contact_loss_share];
                for (acc, x) in m.iter_mut().zip(figures) {
                    *acc += x / f64::from(n);
                }
            }
        }
        let [w, s] = mean;
        println!("{name}: means stepped whole {w:.4?}, resolved {s:.4?}");
        assert!(s[3] > 0.01, "{name}: the road should lift the front wheel");
        for (k, what) in ["deck a_w", "bar a_w", "front DLC"].iter().enumerate() {
            assert!((w[k] - s[k]).abs() < 0.015 * s[k], "{name}: {what} moved from {} to {}", w[k], s[k]);
        }
        assert!((w[3] - s[3]).abs() < 0.005, "{name}: contact-loss share moved from {} to {}", w[3], s[3]);
    }
}
