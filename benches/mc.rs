//! Criterion benchmarks of the Monte-Carlo path: road generation per
//! realisation, one chirp-z evaluation by FFT size, filter per run, one
//! whole realisation per path, and a batch on all cores, side by side.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use escooter::comfort::{Weighting, WeightingFilter};
use escooter::model::{presets, CompiledModel, Contact};
use escooter::road::chirp::ChirpPlan;
use escooter::road::fast_eval::{GridSpec, SampledGrid};
use escooter::road::iso8608::Iso8608Spec;
use escooter::sweep::lane::kernel::LANES;
use escooter::sweep::lane::stage_road::StageRoadChoices;
use escooter::sweep::monte_carlo::{LinearPath, McSettings, PointRunner};
use escooter::sweep::{run_tasks, task_grid};
use nalgebra::Complex;

fn settings() -> McSettings {
    let mut road = Iso8608Spec::new(2e-6);
    road.n_sines = 200;
    McSettings {
        road,
        seed: 1,
        length_m: 300.0,
        dt_s: 1e-3,
        weighting: Weighting::Wk,
        integration_time_s: 1.0,
        channels: vec![2],
        linear_path: LinearPath::Harmonic,
        road_holding: true,
        settle_s: 0.0,
    }
}

fn bench_mc(c: &mut Criterion) {
    let s = settings();
    let v = 25.0 / 3.6;
    let mut group = c.benchmark_group("monte_carlo");
    group.sample_size(10);
    let Ok(real) = s.road.realise(1, 0) else { return };
    let n = (300.0 / v / 1e-3) as usize;
    let grid = GridSpec { start_x_m: 0.0, dx_m: v * 1e-3 / 2.0, count: 2 * n + 1 };
    group.throughput(Throughput::Elements(grid.count as u64));
    group.bench_function("road_grid_per_realisation", |b| b.iter(|| SampledGrid::new(&real, grid)));
    // One chirp-z evaluation of a run's n + 1 step points, by FFT size.
    let coef: Vec<Complex<f64>> = real.amplitude_m.iter().zip(&real.phase_rad).map(|(&a, &p)| Complex::from_polar(a, -p)).collect();
    group.throughput(Throughput::Elements(n as u64 + 1));
    for fft_len in [512, 1024, 2048, 4096] {
        let plan = ChirpPlan::with_fft_len(
            coef.len(),
            real.omega_min_rad_per_m * 2.0 * grid.dx_m,
            real.delta_omega_rad_per_m * 2.0 * grid.dx_m,
            n + 1,
            fft_len,
        );
        let mut scratch = plan.scratch();
        let mut out = vec![0.0; n + 1];
        group.bench_function(format!("chirp_eval_run_steps/fft{fft_len}"), |b| b.iter(|| plan.eval_im(&coef, &mut out, &mut scratch)));
    }
    if let Ok(mut f) = WeightingFilter::new(Weighting::Wk, 1000.0) {
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function("wk_filter_per_realisation", |b| b.iter(|| x.iter().map(|&a| f.step(a)).sum::<f64>()));
    }
    for contact in [Contact::Bilateral, Contact::Unilateral] {
        let Ok(spec) = presets::cano2024(contact) else { continue };
        let Ok(model) = CompiledModel::new(&spec) else { continue };
        let Ok(runner) = PointRunner::new(&model, &s, v, &StageRoadChoices::default()) else { continue };
        group.throughput(Throughput::Elements(1));
        group.bench_function(format!("realisation_300m_25kmh/{contact:?}"), |b| b.iter(|| runner.run(3)));
        if contact == Contact::Bilateral {
            // The peers' work (benches/python_peers.py): the deck's a_w only.
            let deck_only = McSettings { road_holding: false, ..s.clone() };
            let Ok(runner) = PointRunner::new(&model, &deck_only, v, &StageRoadChoices::default()) else { continue };
            group.bench_function("realisation_300m_25kmh/Bilateral_deck_a_w_only", |b| b.iter(|| runner.run(3)));
            // A batch through the engine on all cores (rayon), as monte_carlo runs it.
            let tasks = task_grid(1, 1, 256);
            group.throughput(Throughput::Elements(tasks.len() as u64));
            group.bench_function("batch_256_realisations_all_cores/Bilateral_deck_a_w_only", |b| {
                b.iter(|| {
                    let mut sum = 0.0;
                    let _ = run_tasks(
                        &tasks,
                        64,
                        None,
                        |t| runner.run(t.realisation),
                        |_, results| {
                            sum += results.iter().flatten().map(|f| f.comfort[0].a_w_ms2).sum::<f64>();
                            Ok(())
                        },
                        &mut (),
                    );
                    sum
                })
            });
            group.throughput(Throughput::Elements(1));
        }
    }
    group.finish();
}

/// The stepped paths: the lane-wise kernel on one lane group of
/// [`LANES`] realisations (the unit it runs in) for the works where no linear
/// shortcut applies, against the general loop on the same runs. ISO
/// amplitudes, Φ(Ω0) = 2e-6 m³, N = 200, 300 m at 25 km/h, deck a_w only.
fn bench_stepped(c: &mut Criterion) {
    let mut s = settings();
    s.road_holding = false;
    let v = 25.0 / 3.6;
    let mut group = c.benchmark_group("stepped");
    group.sample_size(10);
    let models = [
        ("cano2024_unilateral", presets::cano2024(Contact::Unilateral)),
        ("seed000_2bar_quadratic", presets::seed000(75.0, 2.0, Contact::Unilateral)),
    ];
    for (name, spec) in models {
        let Ok(spec) = spec else { continue };
        let Ok(model) = CompiledModel::new(&spec) else { continue };
        let general = McSettings { linear_path: LinearPath::Off, ..s.clone() };
        let (Ok(fast), Ok(slow)) = (
            PointRunner::new(&model, &s, v, &StageRoadChoices::default()),
            PointRunner::new(&model, &general, v, &StageRoadChoices::default()),
        ) else {
            continue;
        };
        // One lane group (LANES realisations) against the general loop on the same runs.
        let reals: Vec<u64> = (0..LANES as u64).collect();
        group.throughput(Throughput::Elements(LANES as u64));
        group.bench_function(format!("lane_group/{name}"), |b| b.iter(|| fast.run_batch(&reals)));
        group.bench_function(format!("general_loop_same_runs/{name}"), |b| b.iter(|| slow.run_batch(&reals)));
    }
    group.finish();
}

criterion_group!(benches, bench_mc, bench_stepped);
criterion_main!(benches);
