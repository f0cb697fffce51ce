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
//!            + friction_n tanh(d' / friction_v0_mps) + cubic_n_per_m3 d³
//!            + bump_stop_n_per_m max(0, d − bump_stop_gap_m)
//! ```
//!
//! The runout is extra road height under that wheel (an out-of-round wheel), the
//! others are forces in the tyre's radial deflection, inside the contact law (a
//! unilateral tyre still cannot pull). Per linear element (the compliant stem,
//! the hands' vertical element), with e its deflection:
//! `F = friction_n tanh(ė / friction_v0_mps) + cubic_n_per_m3 e³`.
//!
//! With every term zero each function here returns exactly what the baseline
//! computes (the same expression, not a sum with zeros), so results stay
//! bit-identical.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, require_non_negative, Error, Result};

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
    pub friction_v0_mps: f64,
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
    pub friction_v0_mps: f64,
    /// Cubic hardening coefficient, N/m³.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub cubic_n_per_m3: f64,
}

fn validate_friction(path: &str, friction_n: f64, v0: f64) -> Result<()> {
    require_non_negative(&format!("{path}.friction_n"), friction_n)?;
    require_non_negative(&format!("{path}.friction_v0_mps"), v0)?;
    if friction_n != 0.0 && !(v0 > 0.0) {
        return Err(Error::parameter(format!("{path}.friction_v0_mps"), v0, format!("> 0 m/s when {path}.friction_n != 0")));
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
        validate_friction(path, self.friction_n, self.friction_v0_mps)?;
        require_non_negative(&format!("{path}.bump_stop_n_per_m"), self.bump_stop_n_per_m)?;
        require_non_negative(&format!("{path}.bump_stop_gap_m"), self.bump_stop_gap_m)
    }

    /// The runout's road height (m) and its rate (m/s) after rolling `distance_m` at `speed_mps`.
    #[inline]
    #[must_use]
    pub fn runout_m(&self, radius_m: f64, distance_m: f64, speed_mps: f64) -> (f64, f64) {
        let a1 = distance_m / radius_m + self.runout1_phase_rad;
        let a2 = 2.0 * distance_m / radius_m + self.runout2_phase_rad;
        let h = self.runout1_m * a1.sin() + self.runout2_m * a2.sin();
        let rate = speed_mps / radius_m * (self.runout1_m * a1.cos() + 2.0 * self.runout2_m * a2.cos());
        (h, rate)
    }

    /// The rate-independent static part of the force at deflection `delta_m` (t = 0): spring, cubic and stop.
    #[inline]
    pub(crate) fn static_extra_n(&self, delta_m: f64) -> f64 {
        self.cubic_n_per_m3 * delta_m * delta_m * delta_m + self.bump_stop_n_per_m * (delta_m - self.bump_stop_gap_m).max(0.0)
    }

    /// Tangent of [`Self::static_extra_n`], N/m.
    #[inline]
    pub(crate) fn static_extra_tangent_n_per_m(&self, delta_m: f64) -> f64 {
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
        validate_friction(path, self.friction_n, self.friction_v0_mps)
    }

    /// Force in the element's deflection `e_m` at rate `e_rate_mps`, N (resisting positive e).
    #[inline]
    #[must_use]
    pub fn force_n(&self, e_m: f64, e_rate_mps: f64) -> f64 {
        let friction = if self.friction_n == 0.0 { 0.0 } else { self.friction_n * (e_rate_mps / self.friction_v0_mps).tanh() };
        friction + self.cubic_n_per_m3 * e_m * e_m * e_m
    }

    /// The friction's small-motion damping `friction_n / friction_v0_mps`, N·s/m.
    #[must_use]
    pub fn linear_damping_ns_per_m(&self) -> f64 {
        if self.friction_n == 0.0 {
            0.0
        } else {
            self.friction_n / self.friction_v0_mps
        }
    }
}
