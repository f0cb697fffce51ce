//! Criterion benchmarks of the core's time stepping.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use escooter::model::{presets, CompiledModel, Contact, State};
use escooter::road::{CompositeRoad, Obstacle, RoadItem};
use escooter::simulate::{simulate, RunConfig};

fn bench_rk4(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4");
    for (name, spec) in
        [("cano2024", presets::cano2024(Contact::Unilateral)), ("seed000", presets::seed000(75.0, 2.5, Contact::Unilateral))]
    {
        let Ok(spec) = spec else { continue };
        let Ok(model) = CompiledModel::new(&spec) else { continue };
        let road = [(0.001, 0.01), (0.0, 0.0)];
        let y = State::from_element(1e-4);
        group.throughput(Throughput::Elements(1));
        group.bench_function(format!("step/{name}"), |b| {
            b.iter(|| escooter::integrate::rk4_step(0.0, &y, 1e-3, |_, y| model.state_derivative(0.0, y, &road)))
        });
        let road = CompositeRoad {
            items: vec![RoadItem::Obstacle(Obstacle::Block { start_x_m: 4.0, length_m: 0.08, height_m: 0.01, chamfer_m: 0.0005 })],
        };
        let cfg = RunConfig::new(1e-4, 1.0, 19.0 / 3.6);
        group.throughput(Throughput::Elements(10_000));
        group.bench_function(format!("obstacle_run_1s/{name}"), |b| b.iter(|| simulate(&model, &road, &cfg)));
    }
    // The exact linear rewrite of RK4 for the linear-tire model, side by side.
    if let Ok(spec) = presets::cano2024(Contact::Bilateral) {
        if let Ok(model) = CompiledModel::new(&spec) {
            if let Some(lin) = escooter::model::linear_rk4::LinearStep::<4>::new(&model, 1e-3) {
                let y = nalgebra::SVector::<f64, 4>::from_element(1e-4);
                let u = nalgebra::SVector::<f64, 4>::new(0.001, 0.01, 0.0, 0.0);
                group.throughput(Throughput::Elements(1));
                group.bench_function("step/cano2024_linear_map", |b| b.iter(|| lin.advance(&y, &u, &u, &u)));
                let y8 = State::from_element(1e-4);
                let road = [(0.001, 0.01), (0.0, 0.0)];
                group.bench_function("step/cano2024_general", |b| {
                    b.iter(|| escooter::integrate::rk4_step(0.0, &y8, 1e-3, |_, y| model.state_derivative(0.0, y, &road)))
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, bench_rk4);
criterion_main!(benches);
