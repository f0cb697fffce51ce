//! Outside-physics terms: forces and road inputs that the baseline model leaves
//! out, each an ordinary parameter with default 0 (see docs/model.md,
//! "Outside-physics terms").
//!
//! Per tyre (d = deflection, compression positive; x = distance the wheel has
//! rolled since the run's start; R = the wheel's radius):
//!
//! ```text
//! h_extra(x) = runout1_m sin(x/R + runout1_phase_rad) + runout2_m sin(2x/R + runout2_phase_rad)
//! F_total    = (1 + stiffness_drift_per_s t) F_spring(d) + c d'
//!            + friction_n tanh(d' / friction_v0_m_per_s) + cubic_n_per_m3 d³
//!            + bump_stop_n_per_m max(0, d − bump_stop_gap_m)
//! ```
//!
//! The runout is extra road height under that wheel (an out-of-round wheel), the
//! others are forces in the tyre's radial deflection, inside the contact law (a
//! unilateral tyre still cannot pull). Per linear element (the compliant stem,
//! the hands' vertical element), with e its deflection:
//! `F = friction_n tanh(ė / friction_v0_m_per_s) + cubic_n_per_m3 e³`.
//!
//! With every term zero each function here returns exactly what the baseline
//! computes (the same expression, not a sum with zeros), so results stay
//! bit-identical.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, require_non_negative, Error, Result};
use crate::model::assemble::CompiledModel;
use crate::model::params::{Contact, Tire, TireLaw};
use crate::model::tire::{spring_force_n, tangent_stiffness_n_per_m, tire_force_n};

#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The outside-physics terms of one tyre (all zero: the baseline tyre).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TireTerms {
    /// Once-per-revolution radial runout amplitude, m.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub runout1_m: f64,
    /// Its phase at the run's start, rad.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub runout1_phase_rad: f64,
    /// Twice-per-revolution radial runout amplitude, m.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub runout2_m: f64,
    /// Its phase at the run's start, rad.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub runout2_phase_rad: f64,
    /// Dry-friction force in the radial deflection, N (>= 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub friction_n: f64,
    /// Rate scale of the friction's tanh, m/s (> 0 when `friction_n` != 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub friction_v0_m_per_s: f64,
    /// Cubic hardening coefficient, N/m³.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub cubic_n_per_m3: f64,
    /// Stiffness of a one-sided stop engaging beyond the gap, N/m (>= 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bump_stop_n_per_m: f64,
    /// Deflection where the stop engages, m (>= 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub bump_stop_gap_m: f64,
    /// Relative change of the spring force per second of the run, 1/s.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub stiffness_drift_per_s: f64,
}

/// The outside-physics terms of a linear element (stem, hands): forces in its deflection.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ElementTerms {
    /// Dry-friction force, N (>= 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub friction_n: f64,
    /// Rate scale of the friction's tanh, m/s (> 0 when `friction_n` != 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub friction_v0_m_per_s: f64,
    /// Cubic hardening coefficient, N/m³.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub cubic_n_per_m3: f64,
}

fn validate_friction(path: &str, friction_n: f64, v0: f64) -> Result<()> {
    require_non_negative(&format!("{path}.friction_n"), friction_n)?;
    require_non_negative(&format!("{path}.friction_v0_m_per_s"), v0)?;
    if friction_n != 0.0 && !(v0 > 0.0) {
        return Err(Error::parameter(format!("{path}.friction_v0_m_per_s"), v0, format!("> 0 m/s when {path}.friction_n != 0")));
    }
    Ok(())
}

impl TireTerms {
    /// Whether any term is non-zero.
    #[must_use]
    pub fn any(&self) -> bool {
        self.has_runout() || self.has_forces()
    }

    /// Whether the wheel is out of round.
    #[must_use]
    pub fn has_runout(&self) -> bool {
        self.runout1_m != 0.0 || self.runout2_m != 0.0
    }

    /// Whether a force term is non-zero.
    #[must_use]
    pub fn has_forces(&self) -> bool {
        self.friction_n != 0.0 || self.cubic_n_per_m3 != 0.0 || self.bump_stop_n_per_m != 0.0 || self.stiffness_drift_per_s != 0.0
    }

    /// Range checks, naming `path.key`.
    pub fn validate(&self, path: &str) -> Result<()> {
        for (key, v) in [
            ("runout1_m", self.runout1_m),
            ("runout1_phase_rad", self.runout1_phase_rad),
            ("runout2_m", self.runout2_m),
            ("runout2_phase_rad", self.runout2_phase_rad),
            ("cubic_n_per_m3", self.cubic_n_per_m3),
            ("stiffness_drift_per_s", self.stiffness_drift_per_s),
        ] {
            require_finite(&format!("{path}.{key}"), v)?;
        }
        validate_friction(path, self.friction_n, self.friction_v0_m_per_s)?;
        require_non_negative(&format!("{path}.bump_stop_n_per_m"), self.bump_stop_n_per_m)?;
        require_non_negative(&format!("{path}.bump_stop_gap_m"), self.bump_stop_gap_m)
    }

    /// The runout's road height (m) and its rate (m/s) after rolling `distance_m` at `speed_m_per_s`.
    #[inline]
    #[must_use]
    pub fn runout_m(&self, radius_m: f64, distance_m: f64, speed_m_per_s: f64) -> (f64, f64) {
        let a1 = distance_m / radius_m + self.runout1_phase_rad;
        let a2 = 2.0 * distance_m / radius_m + self.runout2_phase_rad;
        let h = self.runout1_m * a1.sin() + self.runout2_m * a2.sin();
        let rate = speed_m_per_s / radius_m * (self.runout1_m * a1.cos() + 2.0 * self.runout2_m * a2.cos());
        (h, rate)
    }

    /// The rate-independent static part of the force at deflection `delta_m` (t = 0): spring, cubic and stop.
    #[inline]
    fn static_extra_n(&self, delta_m: f64) -> f64 {
        self.cubic_n_per_m3 * delta_m * delta_m * delta_m + self.bump_stop_n_per_m * (delta_m - self.bump_stop_gap_m).max(0.0)
    }

    /// Tangent of [`Self::static_extra_n`], N/m.
    #[inline]
    fn static_extra_tangent_n_per_m(&self, delta_m: f64) -> f64 {
        3.0 * self.cubic_n_per_m3 * delta_m * delta_m + if delta_m > self.bump_stop_gap_m { self.bump_stop_n_per_m } else { 0.0 }
    }
}

impl ElementTerms {
    /// Whether any term is non-zero.
    #[must_use]
    pub fn any(&self) -> bool {
        self.friction_n != 0.0 || self.cubic_n_per_m3 != 0.0
    }

    /// Range checks, naming `path.key`.
    pub fn validate(&self, path: &str) -> Result<()> {
        require_finite(&format!("{path}.cubic_n_per_m3"), self.cubic_n_per_m3)?;
        validate_friction(path, self.friction_n, self.friction_v0_m_per_s)
    }

    /// Force in the element's deflection `e_m` at rate `e_rate_m_per_s`, N (resisting positive e).
    #[inline]
    #[must_use]
    pub fn force_n(&self, e_m: f64, e_rate_m_per_s: f64) -> f64 {
        let friction = if self.friction_n == 0.0 { 0.0 } else { self.friction_n * (e_rate_m_per_s / self.friction_v0_m_per_s).tanh() };
        friction + self.cubic_n_per_m3 * e_m * e_m * e_m
    }

    /// The friction's small-motion damping `friction_n / friction_v0_m_per_s`, N·s/m.
    #[must_use]
    pub fn linear_damping_ns_per_m(&self) -> f64 {
        if self.friction_n == 0.0 {
            0.0
        } else {
            self.friction_n / self.friction_v0_m_per_s
        }
    }
}

/// Radial force on the wheel (N, up positive) and contact flag of `tire` with its terms, at time `t_s`.
#[inline]
#[must_use]
pub fn tire_force_with_terms_n(tire: &Tire, terms: &TireTerms, delta_m: f64, delta_rate_m_per_s: f64, t_s: f64) -> (f64, bool) {
    if !terms.has_forces() {
        return tire_force_n(tire, delta_m, delta_rate_m_per_s);
    }
    let spring = spring_force_n(&tire.law, delta_m) * (1.0 + terms.stiffness_drift_per_s * t_s);
    let friction = if terms.friction_n == 0.0 { 0.0 } else { terms.friction_n * (delta_rate_m_per_s / terms.friction_v0_m_per_s).tanh() };
    let f = spring + tire.c_ns_per_m * delta_rate_m_per_s + friction + terms.static_extra_n(delta_m);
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

/// Add each out-of-round wheel's runout to the road inputs `[(h, ḣ) front, (h, ḣ) rear]`
/// after the wheels have rolled `distance_m` (both roll the same distance) at `speed_m_per_s`.
#[inline]
pub fn add_runout(model: &CompiledModel, inputs: &mut [(f64, f64); 2], distance_m: f64, speed_m_per_s: f64) {
    for (w, tire) in model.tires.iter().enumerate() {
        if tire.tire.terms.has_runout() {
            let (h, rate) = tire.tire.terms.runout_m(model.wheel_radius_m[w], distance_m, speed_m_per_s);
            inputs[w].0 += h;
            inputs[w].1 += rate;
        }
    }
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
        assert!(err.contains("tire_front.friction_v0_m_per_s"), "{err}");
        let Ok(mut model) = cano2024(Contact::Unilateral) else { return };
        model.tire_rear.terms.bump_stop_n_per_m = -1.0;
        let err = model.validate().err().map(|e| e.to_string()).unwrap_or_default();
        assert!(err.contains("tire_rear.bump_stop_n_per_m"), "{err}");
    }
}
