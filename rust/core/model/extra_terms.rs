//! How the outside-physics terms of [`crate::model::terms`] enter the model: the
//! tyre force with its terms, its static force and tangent, the static deflection
//! they give (the runout's road input is [`crate::model::assemble::CompiledModel::add_runout`]).

use crate::error::{Error, Result};
use crate::model::params::{Contact, Tire, TireLaw};
use crate::model::terms::TireTerms;
use crate::model::tire::{spring_force_n, tangent_stiffness_n_per_m, tire_force_n};

/// Radial force on the wheel (N, up positive) and contact flag of `tire` with its terms, at time `t_s`.
#[inline]
#[must_use]
pub fn tire_force_with_terms_n(tire: &Tire, terms: &TireTerms, delta_m: f64, delta_rate_mps: f64, t_s: f64) -> (f64, bool) {
    if !terms.has_forces() {
        return tire_force_n(tire, delta_m, delta_rate_mps);
    }
    let spring = spring_force_n(&tire.law, delta_m) * (1.0 + terms.stiffness_drift_per_s * t_s);
    let friction = if terms.friction_n == 0.0 { 0.0 } else { terms.friction_n * (delta_rate_mps / terms.friction_v0_mps).tanh() };
    let f = spring + tire.c_ns_per_m * delta_rate_mps + friction + terms.static_extra_n(delta_m);
    match tire.contact {
        Contact::Bilateral => (f, true),
        Contact::Unilateral => {
            if delta_m > 0.0 {
                (f.max(0.0), true)
            } else {
                (0.0, false)
            }
        }
    }
}

/// Static (rate-free, t = 0) radial force at deflection `delta_m`, N.
#[inline]
#[must_use]
pub fn static_force_n(law: &TireLaw, terms: &TireTerms, delta_m: f64) -> f64 {
    if terms.has_forces() {
        spring_force_n(law, delta_m) + terms.static_extra_n(delta_m)
    } else {
        spring_force_n(law, delta_m)
    }
}

/// Tangent of [`static_force_n`], N/m.
#[inline]
#[must_use]
pub fn static_tangent_n_per_m(law: &TireLaw, terms: &TireTerms, delta_m: f64) -> f64 {
    if terms.has_forces() {
        tangent_stiffness_n_per_m(law, delta_m) + terms.static_extra_tangent_n_per_m(delta_m)
    } else {
        tangent_stiffness_n_per_m(law, delta_m)
    }
}

/// Static deflection carrying `load_n` with the terms' cubic and stop: `baseline` is the
/// tyre law's own solution, refined by Newton's method on the monotone total force.
pub fn static_deflection_with_terms_m(law: &TireLaw, terms: &TireTerms, load_n: f64, baseline_m: f64, path: &str) -> Result<f64> {
    if terms.cubic_n_per_m3 == 0.0 && terms.bump_stop_n_per_m == 0.0 {
        return Ok(baseline_m);
    }
    // The total force is increasing and convex-or-kinked for a hardening term; a softening
    // cubic may turn it over, which is refused below. Bisection bracket [0, baseline]: every
    // hardening term makes the deflection smaller.
    let f = |d: f64| static_force_n(law, terms, d) - load_n;
    let (mut lo, mut hi) = (0.0_f64, baseline_m.max(1e-12));
    while f(hi) < 0.0 {
        hi *= 2.0;
        if hi > 1.0 {
            return Err(Error::parameter(
                format!("{path}.cubic_n_per_m3"),
                terms.cubic_n_per_m3,
                format!("a tyre force that reaches the static load {load_n:.1} N below 1 m of deflection"),
            ));
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi.max(1e-9) {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Contact;
    use crate::model::presets::cano2024;

    #[test]
    fn zero_terms_give_the_baseline_force_bit_for_bit() {
        let tire = Tire {
            law: TireLaw::Quadratic { a1_n_per_m: 4.9e4, a2_n_per_m2: 3.3e6 },
            c_ns_per_m: 80.0,
            contact: Contact::Unilateral,
            terms: TireTerms::default(),
        };
        for (d, r) in [(1e-3, 0.2), (5e-3, -0.3), (-1e-3, 0.0)] {
            assert_eq!(tire_force_with_terms_n(&tire, &tire.terms, d, r, 3.0), tire_force_n(&tire, d, r));
        }
    }

    #[test]
    fn bump_stop_static_deflection_solves_the_total_law() {
        // Linear tyre k, stop k_s beyond gap g, load W > k g: δ0 = (W + k_s g) / (k + k_s).
        let (k, ks, g, w) = (1.0e5, 4.0e5, 2.0e-3, 400.0);
        let terms = TireTerms { bump_stop_n_per_m: ks, bump_stop_gap_m: g, ..TireTerms::default() };
        let d = static_deflection_with_terms_m(&TireLaw::Linear { k_n_per_m: k }, &terms, w, w / k, "t").unwrap_or(f64::NAN);
        assert!((d - (w + ks * g) / (k + ks)).abs() < 1e-12, "{d}");
    }

    #[test]
    fn friction_needs_a_rate_scale() {
        let terms = TireTerms { friction_n: 20.0, ..TireTerms::default() };
        let err = terms.validate("tire_front").err().map(|e| e.to_string()).unwrap_or_default();
        assert!(err.contains("tire_front.friction_v0_mps"), "{err}");
        let Ok(mut model) = cano2024(Contact::Unilateral) else { return };
        model.tire_rear.terms.bump_stop_n_per_m = -1.0;
        let err = model.validate().err().map(|e| e.to_string()).unwrap_or_default();
        assert!(err.contains("tire_rear.bump_stop_n_per_m"), "{err}");
    }
}
