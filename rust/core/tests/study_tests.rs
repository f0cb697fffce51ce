//! The study front door lays every run's figures out as the figure table says,
//! whatever the threads and chunks.

use escooter::comfort::{DesignMemo, Weighting, WeightingFilter};
use escooter::model::{presets, CompiledModel, Contact};
use escooter::road::iso8608::Iso8608Spec;
use escooter::sweep::figures::{channel_figures, wheel_figures, FIGURES};
use escooter::sweep::lane::stage_road::StageRoadChoices;
use escooter::sweep::monte_carlo::{LinearPath, McSettings, PointRunner};
use escooter::sweep::study::{run_study, StudyControl, StudySpec};

fn spec() -> StudySpec {
    let mut road = Iso8608Spec::new(2e-5);
    road.n_sines = 100;
    let models =
        [presets::cano2024(Contact::Bilateral), presets::cano2024(Contact::Unilateral), presets::seed000(75.0, 2.0, Contact::Unilateral)]
            .into_iter()
            .map(|m| m.unwrap_or_else(|e| panic!("{e}")))
            .collect::<Vec<_>>();
    StudySpec {
        envelopes: vec![None; models.len()],
        models,
        speeds_mps: vec![3.0, 6.0],
        settings: McSettings {
            road,
            seed: 3,
            length_m: 20.0,
            dt_s: 1e-3,
            weighting: Weighting::Wk,
            integration_time_s: 1.0,
            channels: vec![2, 0],
            linear_path: LinearPath::Harmonic,
            road_holding: true,
            settle_s: 0.0,
        },
        n_realisations: 5,
        realisation_offset: 2,
    }
}

/// Each run of the study holds, at its place in the layout, the figures the
/// point's own runner gives for that realisation, read field by field.
#[test]
fn study_lays_out_each_runs_figures_by_the_table() {
    let spec = spec();
    let out = run_study(&spec, StudyControl { n_threads: Some(2), chunk: 3, batch: &mut (), designs: &DesignMemo::default() })
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.shape, [3, 2, 5]);
    let (per_channel, per_wheel) = (channel_figures().count(), wheel_figures().count());
    assert_eq!(per_channel + per_wheel, FIGURES.len());
    for (p, m) in spec.models.iter().enumerate() {
        let model = CompiledModel::new(m).unwrap_or_else(|e| panic!("{e}"));
        for (s, &v) in spec.speeds_mps.iter().enumerate() {
            let runner = PointRunner::new(&model, &spec.settings, v, &StageRoadChoices::default()).unwrap_or_else(|e| panic!("{e}"));
            for r in 0..5 {
                let k = (p * 2 + s) * 5 + r;
                let f = runner.run(r as u64 + 2).unwrap_or_else(|e| panic!("{e}"));
                assert!(out.errors[k].is_none());
                assert_eq!(out.linear_path[k], f.linear_path);
                for (c, comfort) in f.comfort.iter().enumerate() {
                    let got = &out.channel[(k * 2 + c) * per_channel..][..per_channel];
                    let want = [comfort.a_w_ms2, comfort.mtvv_ms2, comfort.vdv_ms175, comfort.crest_factor];
                    assert_eq!(got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), want.map(f64::to_bits).to_vec(), "run {k} channel {c}");
                }
                for (w, h) in f.holding.iter().enumerate() {
                    let got = &out.wheel[(k * 2 + w) * per_wheel..][..per_wheel];
                    let want = [h.dynamic_load_coefficient, h.contact_loss_share, h.min_force_n];
                    assert_eq!(got.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), want.map(f64::to_bits).to_vec(), "run {k} wheel {w}");
                }
            }
        }
    }
    assert!(out.harmonic_path);
}

/// A model's bad parameter is named by its place in the study.
#[test]
fn a_bad_model_is_named_by_its_place() {
    let mut spec = spec();
    spec.models[1].tire_rear.c_ns_per_m = -1.0;
    let e = run_study(&spec, StudyControl { n_threads: Some(1), chunk: 8, batch: &mut (), designs: &DesignMemo::default() })
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(e.contains("models[1].tire_rear"), "{e}");
}

/// A study designs its weighting once for all its points, in the caller's memo, and a second
/// study at the same step takes that design without designing again.
#[test]
fn a_study_designs_once_in_the_callers_memo() {
    let mut spec = spec();
    spec.n_realisations = 1;
    let designs = DesignMemo::default();
    for _ in 0..2 {
        let out = run_study(&spec, StudyControl { n_threads: Some(1), chunk: 8, batch: &mut (), designs: &designs });
        assert!(out.is_ok_and(|o| o.errors.iter().all(Option::is_none)));
        assert_eq!((designs.len(), designs.n_designed()), (1, 1));
    }
}

/// A runner given a filter of another weighting or rate than its settings' refuses it.
#[test]
fn a_runner_refuses_a_filter_its_settings_do_not_ask_for() {
    let spec = spec();
    let model = CompiledModel::new(&spec.models[0]).unwrap_or_else(|e| panic!("{e}"));
    let fs_hz = 1.0 / spec.settings.dt_s;
    for (w, fs) in [(Weighting::Wd, fs_hz), (spec.settings.weighting, fs_hz / 2.0)] {
        let filter = WeightingFilter::new(w, fs).unwrap_or_else(|e| panic!("{e}"));
        let e = PointRunner::with_filter(&model, &spec.settings, 5.0, &StageRoadChoices::default(), &filter).err().map(|e| e.to_string());
        assert!(e.as_deref().is_some_and(|e| e.contains("filter") && e.contains("dt_s")), "{e:?}");
    }
}

/// A step too long for the weighting's rate is named as the study's own option, `dt_s`.
#[test]
fn a_step_too_long_for_the_weighting_names_dt_s() {
    let mut spec = spec();
    spec.settings.dt_s = 6e-3;
    let e = run_study(&spec, StudyControl { n_threads: Some(1), chunk: 8, batch: &mut (), designs: &DesignMemo::default() }).err();
    let e = e.map(|e| e.to_string()).unwrap_or_default();
    // Wk's rate must be >= 200 Hz (twice its f2 = 100 Hz, ISO 2631-1 Table A.2), so dt_s <= 5 ms.
    assert!(e.contains("`dt_s`") && e.contains("<= 5e-3 s"), "{e}");
}
