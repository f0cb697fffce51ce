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

/// The arithmetic the radial force law is written in: one value (`f64`, the
/// general loop) or several realisations at once (the lane kernel's vectors,
/// `crate::sweep::lane::vector`), so both paths run the one law.
pub trait TireArith: Copy {
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// `self · b`.
    fn mul(self, b: Self) -> Self;
    /// `self · b + c`, rounded as the type defines (`f64`: twice).
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// The unilateral tyre's force: `f` where the deflection `d > 0` and
    /// `f > 0`, else 0.
    fn push_only(f: Self, d: Self) -> Self;
}

impl TireArith for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self * b
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self * b + c
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn push_only(f: Self, d: Self) -> Self {
        if d > 0.0 {
            f.max(0.0)
        } else {
            0.0
        }
    }
}

/// A tyre's force law as coefficients: `F = a1 δ + a2 δ|δ| + c δ̇` (linear
/// tyres: a2 = 0), unilateral or not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireCoeffs {
    /// Linear spring coefficient, N/m.
    pub a1: f64,
    /// Quadratic spring coefficient, N/m² (0 for a linear tyre).
    pub a2: f64,
    /// Damping, N·s/m.
    pub c: f64,
    /// No force unless compressed, never a pull.
    pub unilateral: bool,
}

impl TireCoeffs {
    /// The coefficients of `tire`.
    #[must_use]
    pub fn of(tire: &Tire) -> Self {
        let (a1, a2) = match tire.law {
            TireLaw::Linear { k_n_per_m } => (k_n_per_m, 0.0),
            TireLaw::Quadratic { a1_n_per_m, a2_n_per_m2 } => (a1_n_per_m, a2_n_per_m2),
        };
        Self { a1, a2, c: tire.c_ns_per_m, unilateral: tire.contact == Contact::Unilateral }
    }

    /// The radial force (up positive) at deflection `d` and deflection rate
    /// `dd`. `QUAD` false leaves out the quadratic term (exact when a2 = 0:
    /// `a2·d·|d| + a1·d` is `a1·d`), a compile-time choice so a step has no
    /// branch on it.
    #[inline(always)]
    #[must_use]
    pub fn force<V: TireArith, const QUAD: bool>(&self, d: V, dd: V) -> V {
        let a1d = V::splat(self.a1).mul(d);
        let spring = if QUAD { V::splat(self.a2).mul(d).mul_add(d.abs(), a1d) } else { a1d };
        let f = V::splat(self.c).mul_add(dd, spring);
        if self.unilateral {
            V::push_only(f, d)
        } else {
            f
        }
    }
}

/// Total radial force on the wheel (up positive), N, and whether the tire
/// touches the road.
#[must_use]
#[inline]
pub fn tire_force_n(tire: &Tire, delta_m: f64, delta_rate_mps: f64) -> (f64, bool) {
    let coeffs = TireCoeffs::of(tire);
    let f = match tire.law {
        TireLaw::Linear { .. } => coeffs.force::<f64, false>(delta_m, delta_rate_mps),
        TireLaw::Quadratic { .. } => coeffs.force::<f64, true>(delta_m, delta_rate_mps),
    };
    (f, !coeffs.unilateral || delta_m > 0.0)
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
