use escooter::model::linearise::{check_step, undamped_frequencies_hz};
use escooter::model::{presets, CompiledModel, Contact, RigidPart};
use escooter::road::{CompositeRoad, Obstacle, RoadItem};
use escooter::simulate::{simulate, RunConfig};
use escooter::Error;

fn cano() -> CompiledModel {
    let spec = presets::cano2024(Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
    CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn steiner_conversion_of_table5_frame_inertia() {
    // Table 4/5: Iyy = 1.354 kg m² about the deck-centre origin.
    let frame = presets::cano2024_frame().unwrap_or_else(|e| panic!("{e}"));
    let expected = 1.354 - 6.961 * (0.077f64.powi(2) + 0.172f64.powi(2));
    assert!((frame.iyy_cog_kgm2 - expected).abs() < 1e-12);
    assert!((frame.iyy_origin_kgm2() - 1.354).abs() < 1e-12);
    // Table 5's driver: 13 + 71·0.7181² = 49.61 about the origin (eq. 5).
    let driver = RigidPart { mass_kg: 71.0, cog_x_m: 0.0, cog_z_m: 0.7181, iyy_cog_kgm2: 13.0 };
    assert!((driver.iyy_origin_kgm2() - 49.61).abs() < 0.005);
    // A negative CoG inertia is refused.
    assert!(RigidPart::from_origin_inertia(6.961, 0.077, 0.172, 0.1).is_err());
}

#[test]
fn static_loads_balance_weight_and_moment() {
    let m = cano();
    let (f, r) = (m.tires[0].static_load_n, m.tires[1].static_load_n);
    assert!((f + r - m.total_mass_kg * 9.81).abs() < 1e-9);
    let moment = f * (0.399 - m.total_cog_x_m) + r * (-0.391 - m.total_cog_x_m);
    assert!(moment.abs() < 1e-9);
}

#[test]
fn equilibrium_is_a_fixed_point_on_flat_ground() {
    let m = cano();
    let out = simulate(&m, &CompositeRoad::default(), &RunConfig::new(1e-3, 2.0, 5.0)).unwrap_or_else(|e| panic!("{e}"));
    for c in ["deck_az", "front_hub_az", "rear_hub_az", "handlebar_az"] {
        let a = out.channel(c).unwrap_or(&[]);
        assert!(a.iter().all(|v| v.abs() < 1e-12), "{c}");
    }
}

#[test]
fn unstable_step_is_refused_with_a_suggestion() {
    let m = cano();
    match check_step(&m, 0.1) {
        Err(Error::UnstableStep { dt_suggest_s, dt_max_s, .. }) => {
            assert!(dt_suggest_s < dt_max_s);
            assert!(check_step(&m, dt_suggest_s).is_ok());
        }
        other => panic!("expected UnstableStep, got {other:?}"),
    }
}

#[test]
fn frequencies_are_in_the_expected_range() {
    let f = undamped_frequencies_hz(&cano()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.len(), 2);
    assert!(f[0] > 5.0 && f[1] < 12.0, "{f:?}");
    let s = presets::seed000(75.0, 2.5, Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
    let f = undamped_frequencies_hz(&CompiledModel::new(&s).unwrap_or_else(|e| panic!("{e}"))).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.len(), 5);
}

#[test]
fn obstacle_pass_excites_front_then_rear() {
    let m = cano();
    let road = CompositeRoad { items: vec![RoadItem::Obstacle(Obstacle::seed000_block("A", 4.275).unwrap_or_else(|e| panic!("{e}")))] };
    let v = 19.0 / 3.6;
    let out = simulate(&m, &road, &RunConfig::new(1e-4, 1.5, v)).unwrap_or_else(|e| panic!("{e}"));
    let t = &out.t_s;
    let first = |name: &str, threshold: f64| {
        let a = out.channel(name).unwrap_or(&[]);
        let i = a.iter().position(|x| *x > threshold).unwrap_or(usize::MAX);
        t.get(i).copied().unwrap_or(f64::NAN)
    };
    // Front impact: the front hub jumps up as the tire meets the block.
    let tf = first("front_hub_az", 5.0);
    assert!((tf - 4.275 / v).abs() < 0.005, "front impact at {tf}");
    // Rear impact: the rear tire force jumps to over 2.5× static one wheelbase later
    // (the pitch response to the front impact alone stays well below that).
    let rear_static = m.tires[1].static_load_n;
    let tr = first("rear_tire_force_n", 2.5 * rear_static);
    assert!((tr - tf - 0.79 / v).abs() < 0.005, "rear impact {tr} vs front {tf}");
}

#[test]
fn fore_aft_hand_element_without_rider_pitch_is_a_pitch_spring_about_the_deck() {
    // seed 000 with the rider's pitch DOF removed: the rider stays upright and moves fore and aft
    // with its feet, so k_D, c_D act on the relative fore-aft displacement z_h θ of the handlebar:
    // the pitch row gains k_D z_h² and c_D z_h², and nothing else changes.
    let mut spec = presets::seed000(75.0, 2.0, Contact::Unilateral).unwrap_or_else(|e| panic!("{e}"));
    let escooter::model::Rider::Biodynamic(rider) = &mut spec.rider else { panic!("seed000 has a biodynamic rider") };
    rider.pitch = None;
    let (kd, cd) = rider
        .hand_arm
        .as_ref()
        .map(|h| (h.k_longitudinal_n_per_m, h.c_longitudinal_ns_per_m))
        .unwrap_or_else(|| panic!("seed000 has hands"));
    let with = CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"));
    let escooter::model::Rider::Biodynamic(rider) = &mut spec.rider else { unreachable!() };
    if let Some(h) = rider.hand_arm.as_mut() {
        h.k_longitudinal_n_per_m = 0.0;
        h.c_longitudinal_ns_per_m = 0.0;
    }
    let without = CompiledModel::new(&spec).unwrap_or_else(|e| panic!("{e}"));
    let zh = spec.handlebar.z_m;
    let dk = with.stiffness - without.stiffness;
    let dc = with.damping - without.damping;
    assert!((dk[(1, 1)] - kd * zh * zh).abs() < 1e-9 * kd, "{dk}");
    assert!((dc[(1, 1)] - cd * zh * zh).abs() < 1e-9 * cd, "{dc}");
    assert!(dk.iter().map(|v| v.abs()).sum::<f64>() - dk[(1, 1)].abs() < 1e-9, "{dk}");
    assert!(dc.iter().map(|v| v.abs()).sum::<f64>() - dc[(1, 1)].abs() < 1e-9, "{dc}");
}
