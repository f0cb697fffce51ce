//! ISO 2631-1 weighting and measures, through the public core API.

use escooter::comfort::{
    design, evaluate, frequency_weighted, ComfortMeter, DesignMemo, DigitalWeighting, Weighting, WeightingFilter, ALL_WEIGHTINGS,
};
use escooter::Error;

fn sine(f_hz: f64, fs_hz: f64, duration_s: f64, amplitude: f64) -> Vec<f64> {
    let n = (duration_s * fs_hz).round() as usize;
    (0..n).map(|i| amplitude * (2.0 * std::f64::consts::PI * f_hz * i as f64 / fs_hz).sin()).collect()
}

fn designed(weighting: Weighting, fs_hz: f64) -> DigitalWeighting {
    design(weighting, fs_hz).unwrap_or_else(|e| panic!("{e}"))
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// ISO 2631-1 Table 3 (×1000) at nominal band frequencies, typed in by hand
/// (Wd 10 Hz = 202, not the 212 of a widely copied transcription).
const TABLE3: [(f64, f64, f64); 12] = [
    // (f_hz, Wk, Wd)
    (0.1, 31.2, 62.4),
    (0.5, 418.0, 853.0),
    (1.0, 482.0, 1011.0),
    (2.0, 531.0, 890.0),
    (4.0, 967.0, 512.0),
    (6.3, 1054.0, 323.0),
    (10.0, 988.0, 202.0),
    (16.0, 768.0, 125.0),
    (31.5, 405.0, 63.2),
    (50.0, 246.0, 38.8),
    (63.0, 186.0, 29.5),
    (80.0, 132.0, 21.1),
];

#[test]
fn analog_definition_reproduces_table3_to_rounding() {
    for (f, wk, wd) in TABLE3 {
        assert!((Weighting::Wk.magnitude(f) * 1000.0 / wk - 1.0).abs() < 0.006, "Wk {f}");
        assert!((Weighting::Wd.magnitude(f) * 1000.0 / wd - 1.0).abs() < 0.006, "Wd {f}");
    }
}

#[test]
fn digital_filters_within_half_a_decibel_of_table3_below_0_45_fs() {
    let half_db = 10f64.powf(0.5 / 20.0) - 1.0;
    for fs in [200.0, 1000.0, 5000.0] {
        let (dk, dd) = match (design(Weighting::Wk, fs), design(Weighting::Wd, fs)) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(e), _) | (_, Err(e)) => panic!("{e}"),
        };
        for (f, wk, wd) in TABLE3.iter().copied().filter(|(f, _, _)| *f < 0.45 * fs) {
            assert!((dk.magnitude(f) * 1000.0 / wk - 1.0).abs() < half_db + 0.005, "Wk {f} Hz at {fs}");
            assert!((dd.magnitude(f) * 1000.0 / wd - 1.0).abs() < half_db + 0.005, "Wd {f} Hz at {fs}");
        }
    }
}

#[test]
fn sinusoid_rms_is_amplitude_times_weight_over_root_two() {
    for w in ALL_WEIGHTINGS {
        let p = w.params();
        // A frequency inside the band of each weighting (Wf's is below 1 Hz).
        let f = (p.f1_hz * p.f2_hz).sqrt();
        let fs = 400.0;
        let duration = 60.0f64.max(40.0 / f);
        let a = sine(f, fs, duration, 3.0);
        let y = frequency_weighted(&a, &designed(w, fs)).unwrap_or_else(|e| panic!("{e}"));
        let tail = &y[y.len() / 2..];
        let expected = 3.0 * w.magnitude(f) / 2f64.sqrt();
        assert!((rms(tail) / expected - 1.0).abs() < 0.03, "{w} at {f} Hz: {} vs {expected}", rms(tail));
    }
}

#[test]
fn meter_chunked_equals_whole_bitwise() {
    let a: Vec<f64> = (0..20_000).map(|i| ((i * 7919) % 1000) as f64 / 500.0 - 1.0).collect();
    let whole = evaluate(&a, &designed(Weighting::Wk, 1000.0), 1.0).unwrap_or_else(|e| panic!("{e}"));
    let mut m = ComfortMeter::new(Weighting::Wk, 1000.0, 1.0).unwrap_or_else(|e| panic!("{e}"));
    for c in a.chunks(313) {
        m.push(c).unwrap_or_else(|e| panic!("{e}"));
    }
    assert_eq!(m.figures().ok(), Some(whole));
    let mut f = WeightingFilter::new(Weighting::Wb, 250.0).unwrap_or_else(|e| panic!("{e}"));
    let mut g = f.clone();
    let y: Vec<f64> = a.chunks(1000).flat_map(|c| f.process(c)).collect();
    assert_eq!(y, g.process(&a));
}

#[test]
fn errors_name_the_parameter() {
    let mut a = vec![0.0; 100];
    a[42] = f64::NAN;
    let wk = designed(Weighting::Wk, 1000.0);
    match evaluate(&a, &wk, 1.0) {
        Err(Error::Parameter { parameter, .. }) => assert_eq!(parameter, "a[42]"),
        other => panic!("{other:?}"),
    }
    assert!(matches!(evaluate(&[], &wk, 1.0), Err(Error::Parameter { .. })));
    assert!(matches!(WeightingFilter::new(Weighting::Wd, 199.0), Err(Error::Parameter { ref parameter, .. }) if parameter == "fs_hz"));
    assert!(
        matches!(ComfortMeter::new(Weighting::Wd, 200.0, -1.0), Err(Error::Parameter { ref parameter, .. }) if parameter == "integration_time_s")
    );
}

#[test]
fn a_memo_s_design_weights_as_a_fresh_design_does() {
    // The memo changes the time only: every output of a filter or meter made from a kept
    // design is bit-identical to one that designs for itself.
    let memo = DesignMemo::default();
    let a: Vec<f64> = (0..5000).map(|i| ((i * 7919) % 1000) as f64 / 500.0 - 1.0).collect();
    for (w, fs) in [(Weighting::Wk, 200.0), (Weighting::Wd, 500.0)] {
        let kept = || memo.get_or_design(w, fs).unwrap_or_else(|e| panic!("{e}"));
        let mut fresh = WeightingFilter::new(w, fs).unwrap_or_else(|e| panic!("{e}"));
        let mut from_memo = WeightingFilter::from_design(kept());
        assert_eq!(
            fresh.process(&a).iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            from_memo.process(&a).iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        let mut m_fresh = ComfortMeter::new(w, fs, 1.0).unwrap_or_else(|e| panic!("{e}"));
        let mut m_memo = ComfortMeter::from_design(kept(), 1.0).unwrap_or_else(|e| panic!("{e}"));
        for m in [&mut m_fresh, &mut m_memo] {
            m.push(&a).unwrap_or_else(|e| panic!("{e}"));
        }
        assert_eq!(m_fresh.figures().ok(), m_memo.figures().ok(), "{w} at {fs} Hz");
    }
    assert_eq!(memo.n_designed(), 2);
}
