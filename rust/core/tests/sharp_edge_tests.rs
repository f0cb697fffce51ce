//! Sharp obstacle edges: the response converges with the step and does not depend on where an edge falls
//! within a step (the general loop and the acquisition path straighten a step's road where it is not smooth).
//!
//! Bilateral tyres isolate the road's sampling (the tyre force stays smooth in the state). Unilateral tyres add
//! the clipping of the force at lift-off and touch-down, whose steps the loops cut into sub-steps
//! (`stepper::rk4_step_resolving_contact`): the error left at a fixed step is bounded here.

use escooter::acquire::{acquire, AcquireJob};
use escooter::model::{presets, CompiledModel, Contact};
use escooter::road::{CompositeRoad, Profile, RoadItem};
use escooter::simulate::{simulate, Acquisition, RunConfig};

const SPEED_MPS: f64 = 5.3;
const FS_HZ: f64 = 500.0;
const START_STEP_AT_1E4: usize = 7000;
const N_SAMPLES: usize = 600;

/// A 20 mm x 80 mm block with 0.5 mm chamfers starting at `x0_m`, on flat ground from 0 to 20 m.
fn block(x0_m: f64) -> Profile {
    let edges = [x0_m, x0_m + 0.0005, x0_m + 0.0795, x0_m + 0.08];
    let mut x: Vec<f64> =
        (0..=2000).map(|i| i as f64 * 0.01).filter(|x| (x - x0_m).abs() > 0.002 && (x - x0_m - 0.08).abs() > 0.002).collect();
    x.extend(edges);
    x.sort_by(f64::total_cmp);
    let h = x.iter().map(|&x| if (edges[1]..=edges[2]).contains(&x) { 0.02 } else { 0.0 }).collect();
    Profile::new(x, h).unwrap_or_else(|e| panic!("{e}"))
}

fn model(contact: Contact) -> CompiledModel {
    CompiledModel::new(&presets::cano2024(contact).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|e| panic!("{e}"))
}

/// The four acquired channels of a run over `road` at step `dt_s` (the same sample times at every step).
fn channels(model: &CompiledModel, road: &Profile, dt_s: f64) -> Vec<Vec<f64>> {
    let per = (1e-4 / dt_s).round() as usize;
    let start_step = START_STEP_AT_1E4 * per;
    let mut cfg = RunConfig::new(dt_s, start_step as f64 * dt_s + N_SAMPLES as f64 / FS_HZ + 0.002, SPEED_MPS);
    cfg.front_start_x_m = 1.0;
    cfg.output_every = 100_000;
    cfg.acquisition = Some(Acquisition { sample_rate_hz: FS_HZ, start_step });
    let composite = CompositeRoad { items: vec![RoadItem::Profile(road.clone())] };
    let out = simulate(model, &composite, &cfg).unwrap_or_else(|e| panic!("{e}"));
    out.acquired.iter().map(|c| c[..N_SAMPLES].to_vec()).collect()
}

/// RMS over channels of the RMS difference, over the reference's RMS.
fn nrmse(a: &[Vec<f64>], reference: &[Vec<f64>]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(reference) {
        num += x.iter().zip(y).map(|(p, q)| (p - q).powi(2)).sum::<f64>();
        den += y.iter().map(|q| q * q).sum::<f64>();
    }
    (num / den).sqrt()
}

#[test]
fn a_sharp_edge_converges_with_the_step() {
    let m = model(Contact::Bilateral);
    let road = block(6.0);
    let fine = channels(&m, &road, 1.25e-5);
    let at_step = nrmse(&channels(&m, &road, 1e-4), &fine);
    let at_half = nrmse(&channels(&m, &road, 5e-5), &fine);
    // Point-sampled edges left 2-8 % here, jittering with the edge's phase.
    assert!(at_step < 1e-3, "NRMSE at 1e-4 s against 1.25e-5 s: {at_step}");
    assert!(at_half < at_step, "halving the step must bring it closer: {at_half} vs {at_step}");
}

/// NRMSE at the diagnosis' step against a fine one, over four placements of the block within a step's travel.
fn worst_over_edge_phases(m: &CompiledModel) -> f64 {
    let travel_m = SPEED_MPS * 1e-4;
    [0.0, 0.25, 0.5, 0.75]
        .iter()
        .map(|f| {
            let road = block(6.0 + f * travel_m);
            nrmse(&channels(m, &road, 1e-4), &channels(m, &road, 1.25e-5))
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_response_does_not_depend_on_the_edge_phase_within_a_step() {
    let worst = worst_over_edge_phases(&model(Contact::Bilateral));
    assert!(worst < 1e-3, "worst NRMSE over edge phases: {worst}");
}

#[test]
fn lift_off_over_a_sharp_edge_stays_bounded() {
    // The wheel leaves the road at the block's drop: point-sampled edges left 0.77-0.92 here, straightened
    // whole steps 0.24 (the clipped force at the drop held for a whole step, the kinks first order), with the
    // lift-off's and the edges' steps cut into sub-steps 0.03.
    let worst = worst_over_edge_phases(&model(Contact::Unilateral));
    assert!(worst < 0.06, "worst NRMSE over edge phases with lift-off: {worst}");
}

#[test]
fn the_acquisition_path_straightens_as_the_general_loop_does() {
    let m = model(Contact::Unilateral);
    let road = block(6.0);
    let job = AcquireJob {
        model: 0,
        road: 0,
        dt_s: 1e-4,
        speed_mps: SPEED_MPS,
        front_start_x_m: 1.0,
        sample_rate_hz: FS_HZ,
        start_step: START_STEP_AT_1E4,
        n_samples: N_SAMPLES,
        sensor: None,
    };
    let reference = channels(&m, &road, 1e-4);
    for linear in [true, false] {
        let got = acquire(&m, &road, &job, linear).unwrap_or_else(|e| panic!("{e}"));
        let d = nrmse(&got.channels, &reference);
        assert!(d < 1e-9, "acquire (linear path allowed: {linear}) against simulate: {d}");
    }
}
