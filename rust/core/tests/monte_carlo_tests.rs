use escooter::comfort::Weighting;
use escooter::model::{presets, CompiledModel, Contact, ScooterModel, TireLaw};
use escooter::road::iso8608::Iso8608Spec;
use escooter::sweep::lane::kernel::Backend;
use escooter::sweep::lane::stage_road::StageRoadChoices;
use escooter::sweep::monte_carlo::{LinearPath, McSettings, PointRunner};

fn settings(linear_path: LinearPath) -> McSettings {
    settings_on(linear_path, 2e-6)
}

fn settings_on(linear_path: LinearPath, phi0_m3: f64) -> McSettings {
    let mut road = Iso8608Spec::new(phi0_m3);
    road.n_sines = 200;
    McSettings {
        road,
        seed: 7,
        length_m: 60.0,
        dt_s: 1e-3,
        weighting: Weighting::Wk,
        integration_time_s: 1.0,
        channels: vec![0, 1, 2, 3],
        linear_path,
        road_holding: true,
        settle_s: 0.0,
    }
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-9 * b.abs().max(1e-12), "{what}: {a} vs {b}");
}

/// Both exact linear paths (the stepped linear map and its closed-form
/// harmonic evaluation) and the general RK4 loop give the same figures, with
/// and without a settling time left out; under unilateral contact a run whose
/// wheel lifts off falls back to the general loop (on the rough road, where
/// seed 001's lightly damped scooter loses contact) and still agrees.
/// seed 000's biodynamic rider (10 states) on linear tires.
fn seed000_linear(contact: Contact) -> ScooterModel {
    let mut m = presets::seed000(75.0, 2.5, contact).unwrap_or_else(|e| panic!("{e}"));
    for t in [&mut m.tire_front, &mut m.tire_rear] {
        t.law = TireLaw::Linear { k_n_per_m: 1.2e5 };
    }
    m
}

#[test]
fn linear_paths_match_general_loop() {
    for (preset, contact, phi0, settle_s, expect_linear) in [
        ("cano2024", Contact::Bilateral, 2e-6, 0.0, true),
        ("cano2024", Contact::Bilateral, 2e-6, 2.5, true),
        ("cano2024", Contact::Unilateral, 5e-8, 0.0, true),
        ("cano2024", Contact::Unilateral, 2e-6, 0.0, false),
        ("seed000", Contact::Bilateral, 2e-6, 0.0, true),
        ("seed000", Contact::Unilateral, 5e-8, 0.0, true),
        ("seed000", Contact::Unilateral, 1e-4, 0.0, false),
    ] {
        let spec =
            if preset == "cano2024" { presets::cano2024(contact).unwrap_or_else(|e| panic!("{e}")) } else { seed000_linear(contact) };
        let model = CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"));
        let with = |path| McSettings { settle_s, ..settings_on(path, phi0) };
        let slow = with(LinearPath::Off);
        let b = PointRunner::new(&model, &slow, 20.0 / 3.6, &StageRoadChoices::default()).unwrap_or_else(|e| panic!("{e}"));
        for path in [LinearPath::Stepping, LinearPath::Harmonic] {
            let fast = with(path);
            let a = PointRunner::new(&model, &fast, 20.0 / 3.6, &StageRoadChoices::default()).unwrap_or_else(|e| panic!("{e}"));
            for r in 0..3 {
                let fa = a.run(r).unwrap_or_else(|e| panic!("{e}"));
                let fb = b.run(r).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(fa.linear_path, expect_linear, "{preset} {contact:?} {phi0} {path:?}: {:?}", fb.holding);
                assert!(!fb.linear_path);
                for (x, y) in fa.comfort.iter().zip(&fb.comfort) {
                    close(x.a_w_ms2, y.a_w_ms2, "a_w");
                    close(x.vdv_ms175, y.vdv_ms175, "vdv");
                    close(x.mtvv_ms2, y.mtvv_ms2, "mtvv");
                    close(x.crest_factor, y.crest_factor, "crest");
                }
                for (ha, hb) in fa.holding.iter().zip(&fb.holding) {
                    close(ha.dynamic_load_coefficient, hb.dynamic_load_coefficient, "dlc");
                    close(ha.min_force_n, hb.min_force_n, "min force");
                    assert_eq!(ha.contact_loss_share, hb.contact_loss_share);
                }
            }
        }
    }
}

/// Without road holding the comfort figures are the same bits and the
/// holding figures NaN, on every path.
#[test]
fn road_holding_can_be_left_out() {
    for contact in [Contact::Bilateral, Contact::Unilateral] {
        let model = CompiledModel::new(&presets::cano2024(contact).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|e| panic!("{e}"));
        for path in [LinearPath::Off, LinearPath::Stepping, LinearPath::Harmonic] {
            let with = settings_on(path, 5e-8);
            let without = McSettings { road_holding: false, ..with.clone() };
            let a = PointRunner::new(&model, &with, 15.0 / 3.6, &StageRoadChoices::default())
                .unwrap_or_else(|e| panic!("{e}"))
                .run(4)
                .unwrap_or_else(|e| panic!("{e}"));
            let b = PointRunner::new(&model, &without, 15.0 / 3.6, &StageRoadChoices::default())
                .unwrap_or_else(|e| panic!("{e}"))
                .run(4)
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(a.comfort, b.comfort, "{contact:?} {path:?}");
            assert!(a.holding.iter().all(|h| h.dynamic_load_coefficient.is_finite()));
            assert!(b.holding.iter().all(|h| h.dynamic_load_coefficient.is_nan() && h.min_force_n.is_nan()));
        }
    }
}

/// A realisation is a pure function of (seed, index): rerunning gives the same bits.
#[test]
fn runs_are_reproducible() {
    let model =
        CompiledModel::new(&presets::cano2024(Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|e| panic!("{e}"));
    let s = settings(LinearPath::Harmonic);
    let p = PointRunner::new(&model, &s, 5.0, &StageRoadChoices::default()).unwrap_or_else(|e| panic!("{e}"));
    let x = p.run(11).unwrap_or_else(|e| panic!("{e}"));
    let y = p.run(11).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(x, y);
    let z = p.run(12).unwrap_or_else(|e| panic!("{e}"));
    assert_ne!(x.comfort[2].a_w_ms2, z.comfort[2].a_w_ms2);
}

/// The works no linear shortcut takes: seed 000's quadratic unilateral tires
/// (10 states) on a road rough enough to lift a wheel, and cano 2024
/// unilateral; each with its road's Φ(Ω0), m³.
fn stepped_works() -> [(&'static str, CompiledModel, f64); 2] {
    let compiled = |spec| CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"));
    [
        ("seed000 quadratic", compiled(presets::seed000(75.0, 2.0, Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"))), 1e-4),
        ("cano2024 unilateral", compiled(presets::cano2024(Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"))), 2e-6),
    ]
}

/// The stepped kernel's lane vectors: the CPU's 256-bit FMA registers give the
/// same bits as the lane loops with fused multiply-add (the same operations in
/// the same order), and the lane loops rounding twice agree to round-off, on
/// lifting and non-linear runs (with road holding and every channel).
#[test]
fn stepped_backends_agree() {
    for (name, model, phi0) in stepped_works() {
        let s = settings_on(LinearPath::Harmonic, phi0);
        let run = |b: Backend| {
            let p = PointRunner::new(&model, &s, 25.0 / 3.6, &StageRoadChoices::default())
                .unwrap_or_else(|e| panic!("{e}"))
                .with_stepped_backend(b);
            p.run_batch(&(0..11).collect::<Vec<u64>>()).into_iter().map(|r| r.unwrap_or_else(|e| panic!("{e}"))).collect::<Vec<_>>()
        };
        let (best, fused, plain) = (run(Backend::Best), run(Backend::ArrayFused), run(Backend::Plain));
        if escooter::sweep::lane::vector::fused_available() {
            assert_eq!(best, fused, "{name}: the vector registers changed the bits");
        }
        for (x, y) in fused.iter().zip(&plain) {
            for (a, b) in x.comfort.iter().zip(&y.comfort) {
                close(a.a_w_ms2, b.a_w_ms2, "a_w (rounding once vs twice)");
            }
        }
    }
}

/// The lane-wise stepped kernel against the general loop where no linear
/// shortcut applies: seed 000's quadratic unilateral tires (10 states) on a
/// road rough enough to lift a wheel, and cano 2024 unilateral; a
/// realisation's figures do not depend on the lane group it ran in.
#[test]
fn stepped_kernel_matches_general_loop_on_nonlinear_and_lifting_runs() {
    for (name, model, phi0) in stepped_works() {
        let mut lifted = false;
        // With and without a settling time left out of the figures (the kernel reduces as it steps).
        for settle_s in [0.0, 0.75] {
            let (slow, fast) = (
                McSettings { settle_s, ..settings_on(LinearPath::Off, phi0) },
                McSettings { settle_s, ..settings_on(LinearPath::Harmonic, phi0) },
            );
            let b = PointRunner::new(&model, &slow, 25.0 / 3.6, &StageRoadChoices::default()).unwrap_or_else(|e| panic!("{e}"));
            let a = PointRunner::new(&model, &fast, 25.0 / 3.6, &StageRoadChoices::default()).unwrap_or_else(|e| panic!("{e}"));
            let batch = a.run_batch(&[0, 1, 2, 3, 4]);
            for (r, fa) in batch.into_iter().enumerate() {
                let fa = fa.unwrap_or_else(|e| panic!("{e}"));
                let fb = b.run(r as u64).unwrap_or_else(|e| panic!("{e}"));
                assert!(!fa.linear_path, "{name}: no linear shortcut applies");
                // Alone (lane group of one) it is the same bits as in the batch of five.
                assert_eq!(a.run(r as u64).unwrap_or_else(|e| panic!("{e}")), fa, "{name} {r}: lane group changed the bits");
                for (x, y) in fa.comfort.iter().zip(&fb.comfort) {
                    close(x.a_w_ms2, y.a_w_ms2, "a_w");
                    close(x.vdv_ms175, y.vdv_ms175, "vdv");
                    close(x.mtvv_ms2, y.mtvv_ms2, "mtvv");
                }
                for (ha, hb) in fa.holding.iter().zip(&fb.holding) {
                    close(ha.dynamic_load_coefficient, hb.dynamic_load_coefficient, "dlc");
                    assert_eq!(ha.contact_loss_share, hb.contact_loss_share, "{name} {r}");
                    lifted |= ha.contact_loss_share > 0.0;
                    close(ha.min_force_n, hb.min_force_n, "min force");
                }
                assert_eq!(fa.comfort[0].n_samples, fb.comfort[0].n_samples, "{name}: samples after the settling time");
            }
        }
        assert!(lifted, "{name}: the road should lift a wheel");
    }
}
