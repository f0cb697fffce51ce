//! The batched acquisition runs agree with `simulate`'s integrate-and-dump
//! channels (the path the Python tests check against the independent
//! reference), on the linear-map path and on the general loop.

use escooter::acquire::{acquire, acquire_many, AcquireJob};
use escooter::model::params::{HandlebarFlex, Rider};
use escooter::model::{presets, BiodynamicRider, CompiledModel, Contact, ScooterModel};
use escooter::road::{CompositeRoad, Profile, RoadItem};
use escooter::simulate::{simulate, Acquisition, RunConfig};
use escooter::Error;

/// A 10 mm x 80 mm block with 0.5 mm chamfers at x = 6 m, on flat ground from 0 to 20 m.
fn block_profile(height_m: f64) -> Profile {
    let mut x: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.01).collect();
    x.extend([6.0005, 6.0795]);
    x.sort_by(f64::total_cmp);
    let h = x.iter().map(|&x| if (6.0005..=6.0795).contains(&x) { height_m } else { 0.0 }).collect();
    Profile::new(x, h).unwrap_or_else(|e| panic!("{e}"))
}

fn compiled(spec: &ScooterModel) -> CompiledModel {
    CompiledModel::new(spec).unwrap_or_else(|e| panic!("{e}"))
}

fn job(fs: f64, n_samples: usize) -> AcquireJob {
    AcquireJob {
        model: 0,
        road: 0,
        dt_s: 1e-4,
        speed_mps: 5.3,
        front_start_x_m: 1.0,
        sample_rate_hz: fs,
        start_step: 7000,
        n_samples,
        sensor: None,
    }
}

/// `simulate`'s acquired channels for the same run.
fn reference(model: &CompiledModel, road: &Profile, j: &AcquireJob) -> Vec<Vec<f64>> {
    let mut cfg = RunConfig::new(j.dt_s, j.start_step as f64 * j.dt_s + j.n_samples as f64 / j.sample_rate_hz + 0.002, j.speed_mps);
    cfg.front_start_x_m = j.front_start_x_m;
    cfg.output_every = 1000;
    cfg.acquisition = Some(Acquisition { sample_rate_hz: j.sample_rate_hz, start_step: j.start_step });
    let composite = CompositeRoad { items: vec![RoadItem::Profile(road.clone())] };
    let out = simulate(model, &composite, &cfg).unwrap_or_else(|e| panic!("{e}"));
    out.acquired.iter().map(|c| c[..j.n_samples].to_vec()).collect()
}

fn max_rel_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let scale = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(scale > 0.5, "the run must excite the model (peak {scale})");
    a.iter().zip(b).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max) / scale
}

fn models() -> Vec<(&'static str, ScooterModel)> {
    let rigid = presets::cano2024(Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
    let mut flex = rigid.clone();
    flex.handlebar_flex = Some(HandlebarFlex {
        mass_kg: 0.45,
        k_n_per_m: 0.45 * (2.0 * std::f64::consts::PI * 29.0f64).powi(2),
        c_ns_per_m: 3.3,
        terms: Default::default(),
    });
    let mut bio = rigid.clone();
    bio.rider = Rider::Biodynamic(BiodynamicRider::seed000_table4(75.0, 0.0));
    let mut bilateral = rigid.clone();
    bilateral.tire_front.contact = Contact::Bilateral;
    bilateral.tire_rear.contact = Contact::Bilateral;
    let quadratic = presets::seed000(75.0, 2.0, Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
    vec![("rigid", rigid), ("flex", flex), ("bio", bio), ("bilateral", bilateral), ("quadratic", quadratic)]
}

#[test]
fn acquired_channels_equal_simulate() {
    let road = block_profile(0.010);
    for (name, spec) in models() {
        let model = compiled(&spec);
        for fs in [200.0, 500.0, 1000.0] {
            let j = job(fs, (1.6 * fs) as usize);
            let want = reference(&model, &road, &j);
            for linear in [true, false] {
                let got = acquire(&model, &road, &j, linear).unwrap_or_else(|e| panic!("{name}: {e}"));
                // Linear tires that stay in contact take the linear map; the quadratic law cannot.
                let d = max_rel_diff(&got.channels, &want);
                assert!(d < 1e-9, "{name} at {fs} Hz (linear path allowed: {linear}): relative difference {d:e}");
                // Linear tires take the linear map on most steps (bilateral: all); the quadratic law never.
                let share = got.linear_steps as f64 / got.n_steps as f64;
                match (linear, name) {
                    (false, _) | (_, "quadratic") => assert_eq!(got.linear_steps, 0, "{name}"),
                    (true, "bilateral") => assert_eq!(got.linear_steps, got.n_steps, "{name}"),
                    _ => assert!(share > 0.5, "{name}: linear share {share}"),
                }
            }
        }
    }
}

/// A wheel that leaves the ground: the linear path must hand over to the general loop.
#[test]
fn liftoff_falls_back_to_the_general_loop() {
    let road = block_profile(0.030);
    let spec = presets::cano2024(Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
    let model = compiled(&spec);
    let j = AcquireJob { speed_mps: 7.0, ..job(500.0, 800) };
    let want = reference(&model, &road, &j);
    let got = acquire(&model, &road, &j, true).unwrap_or_else(|e| panic!("{e}"));
    // Free fall (gravity removed: -9.81 m/s^2) is visible on the front hub.
    assert!(want[0].iter().any(|&a| a < -9.0), "the wheel must be airborne in this run");
    // Linear steps in contact, general ones around the flights.
    assert!(got.linear_steps > 1000 && got.linear_steps < got.n_steps - 1000, "{} of {}", got.linear_steps, got.n_steps);
    assert!(max_rel_diff(&got.channels, &want) < 1e-9);
}

#[test]
fn batch_keeps_job_order_and_reports_errors_per_job() {
    let road = block_profile(0.010);
    let specs = models();
    let compiled: Vec<CompiledModel> = specs.iter().map(|(_, s)| compiled(s)).collect();
    let mut jobs: Vec<AcquireJob> = (0..compiled.len()).map(|m| AcquireJob { model: m, ..job(500.0, 600) }).collect();
    jobs.push(AcquireJob { model: 9, ..job(500.0, 10) });
    jobs.push(AcquireJob { dt_s: 3e-4, ..job(500.0, 10) });
    jobs.push(AcquireJob { front_start_x_m: 19.5, ..job(500.0, 600) });
    let out = acquire_many(&compiled, std::slice::from_ref(&road), &jobs, Some(2), true).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.len(), jobs.len());
    for (m, res) in out.iter().take(compiled.len()).enumerate() {
        let got = res.as_ref().unwrap_or_else(|e| panic!("{e}"));
        let alone = acquire(&compiled[m], &road, &jobs[m], true).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(got, &alone, "job {m} out of order");
    }
    let msg = |i: usize| out[i].as_ref().err().map(ToString::to_string).unwrap_or_default();
    assert!(matches!(&out[5], Err(Error::Parameter { parameter, .. }) if parameter == "jobs[5].model"), "{}", msg(5));
    assert!(matches!(&out[6], Err(Error::Parameter { parameter, .. }) if parameter == "jobs[6].dt_s"), "{}", msg(6));
    assert!(matches!(&out[7], Err(Error::RoadCoverage { .. })), "{}", msg(7));
    assert!(acquire_many(&compiled, &[road], &jobs[..1], Some(0), true).is_err());
}

/// Sensor dynamics: a filter far above every mode changes nothing, the linear
/// path and the general loop filter alike, and bad fields are named.
#[test]
fn sensor_lowpass_paths_and_limits() {
    use escooter::acquire::SensorLowpass;
    let road = block_profile(0.01);
    let spec = presets::cano2024(Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
    let model = compiled(&spec);
    let plain = job(500.0, 800);
    let ideal = acquire(&model, &road, &plain, true).unwrap_or_else(|e| panic!("{e}"));
    let far = AcquireJob { sensor: Some(SensorLowpass { natural_hz: 1.0e5, zeta: 0.7 }), ..plain };
    let got = acquire(&model, &road, &far, true).unwrap_or_else(|e| panic!("{e}"));
    let d = max_rel_diff(got.channels.as_ref(), ideal.channels.as_ref());
    assert!(d < 2e-3, "a 100 kHz sensor must read as an ideal one: {d}");

    let slow = AcquireJob { sensor: Some(SensorLowpass { natural_hz: 60.0, zeta: 0.7 }), ..plain };
    let lin = acquire(&model, &road, &slow, true).unwrap_or_else(|e| panic!("{e}"));
    let gen = acquire(&model, &road, &slow, false).unwrap_or_else(|e| panic!("{e}"));
    assert!(lin.linear_steps > 0 && gen.linear_steps == 0);
    let d = max_rel_diff(lin.channels.as_ref(), gen.channels.as_ref());
    assert!(d < 1e-8, "linear path and general loop must filter alike: {d}");
    // A 60 Hz sensor rounds the impact peaks off.
    let peak = |a: &[Vec<f64>]| a[0].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak(&lin.channels) < 0.9 * peak(&ideal.channels), "{} vs {}", peak(&lin.channels), peak(&ideal.channels));

    for (field, s) in
        [("natural_hz", SensorLowpass { natural_hz: -1.0, zeta: 0.7 }), ("zeta", SensorLowpass { natural_hz: 60.0, zeta: f64::NAN })]
    {
        let bad = AcquireJob { sensor: Some(s), ..plain };
        let out = acquire_many(std::slice::from_ref(&model), std::slice::from_ref(&road), &[plain, bad], Some(1), true)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(out[0].is_ok());
        let msg = out[1].as_ref().err().map(|e| e.to_string()).unwrap_or_default();
        assert!(msg.contains(&format!("jobs[1].sensor.{field}")), "{msg}");
    }
}
