//! Tire radial force laws and contact conditions.
//!
//! Deflection δ is compression-positive: `δ = δ0 + h(x_contact) − w_hub`,
//! with δ0 the static deflection, h the road height under the contact point
//! and w the hub's vertical displacement from static equilibrium.

use crate::error::{Error, Result};
use crate::model::params::{Contact, Tire, TireLaw};

/// Spring part of the radial force at deflection `delta_m`, N.
#[must_use]
#[inline]
pub fn spring_force_n(law: &TireLaw, delta_m: f64) -> f64 {
    match *law {
        TireLaw::Linear { k_n_per_m } => k_n_per_m * delta_m,
        // Odd extension for δ < 0 so a bilateral quadratic tire keeps pulling back.
        TireLaw::Quadratic { a1_n_per_m, a2_n_per_m2 } => a1_n_per_m * delta_m + a2_n_per_m2 * delta_m * delta_m.abs(),
    }
}

/// Tangent radial stiffness dF/dδ at deflection `delta_m`, N/m (seed 000 eq. 6).
#[must_use]
#[inline]
pub fn tangent_stiffness_n_per_m(law: &TireLaw, delta_m: f64) -> f64 {
    match *law {
        TireLaw::Linear { k_n_per_m } => k_n_per_m,
        TireLaw::Quadratic { a1_n_per_m, a2_n_per_m2 } => a1_n_per_m + 2.0 * a2_n_per_m2 * delta_m.abs(),
    }
}

/// Total radial force on the wheel (up positive), N, and whether the tire
/// touches the road.
#[must_use]
#[inline]
pub fn tire_force_n(tire: &Tire, delta_m: f64, delta_rate_m_per_s: f64) -> (f64, bool) {
    let f = spring_force_n(&tire.law, delta_m) + tire.c_ns_per_m * delta_rate_m_per_s;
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

/// Static deflection δ0 carrying `load_n`: solves `F(δ0) = load_n`.
pub fn static_deflection_m(law: &TireLaw, load_n: f64, parameter: &str) -> Result<f64> {
    if !(load_n > 0.0) {
        return Err(Error::parameter(parameter, load_n, "> 0 N static wheel load (the centre of gravity must lie between the wheels)"));
    }
    Ok(match *law {
        TireLaw::Linear { k_n_per_m } => load_n / k_n_per_m,
        TireLaw::Quadratic { a1_n_per_m, a2_n_per_m2 } => {
            if a2_n_per_m2 == 0.0 {
                load_n / a1_n_per_m
            } else {
                // Stable root of a2 δ² + a1 δ − F = 0 (no cancellation).
                2.0 * load_n / (a1_n_per_m + (a1_n_per_m * a1_n_per_m + 4.0 * a2_n_per_m2 * load_n).sqrt())
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_static_deflection_solves_the_law() {
        let law = TireLaw::Quadratic { a1_n_per_m: 49.2e3, a2_n_per_m2: 3.34e6 };
        let d = static_deflection_m(&law, 425.0, "load").unwrap_or(f64::NAN);
        assert!((spring_force_n(&law, d) - 425.0).abs() < 1e-9);
    }

    #[test]
    fn unilateral_tire_cannot_pull() {
        let tire =
            Tire { law: TireLaw::Linear { k_n_per_m: 1e5 }, c_ns_per_m: 100.0, contact: Contact::Unilateral, terms: Default::default() };
        assert_eq!(tire_force_n(&tire, -1e-3, 0.0), (0.0, false));
        // In contact but separating fast: the damper would pull, the tire does not.
        assert_eq!(tire_force_n(&tire, 1e-4, -10.0), (0.0, true));
    }
}
