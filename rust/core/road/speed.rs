//! Position along the track for a speed that varies along the run.
//!
//! A speed profile v(t) given at times t_i, linear in between and held
//! outside, integrates exactly (trapezoids) to the front contact position
//! `x_f(t) = x0 + ∫0^t v dτ`; the rear contact is at `x_f(t) − wheelbase`, so
//! its input is the front's delayed by the time the scooter needs to cover
//! one wheelbase (wheelbase / v only while v is constant).
//!
//! Proposed use by the simulation: replace `x0 + v t` by
//! `SpeedProfile::position_m(t)` and `ḣ = dh/dx · v` by
//! `dh/dx · SpeedProfile::speed_mps(t)`.

use crate::error::{Error, Result};

/// Piecewise-linear speed against time.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    t_s: Vec<f64>,
    v_mps: Vec<f64>,
    /// Position at each t_i relative to t = 0 (cumulative trapezoids), m.
    x_at_m: Vec<f64>,
    start_x_m: f64,
}

impl SpeedProfile {
    /// Build from times (strictly increasing, first 0) and speeds (> 0), and
    /// the front contact position at t = 0.
    pub fn new(t_s: Vec<f64>, v_mps: Vec<f64>, start_x_m: f64) -> Result<Self> {
        if t_s.is_empty() || t_s.len() != v_mps.len() {
            return Err(Error::parameter(
                "speed_mps",
                format!("length {}", v_mps.len()),
                format!("the same non-zero length as t_s ({})", t_s.len()),
            ));
        }
        if t_s[0] != 0.0 {
            return Err(Error::parameter("t_s[0]", t_s[0], "0"));
        }
        crate::error::require_finite("start_x_m", start_x_m)?;
        for (i, (&t, &v)) in t_s.iter().zip(&v_mps).enumerate() {
            crate::error::require_positive(&format!("speed_mps[{i}]"), v)?;
            if !t.is_finite() || (i > 0 && t <= t_s[i - 1]) {
                return Err(Error::parameter(format!("t_s[{i}]"), t, "finite and strictly increasing"));
            }
        }
        let mut x_at_m = vec![0.0];
        for i in 1..t_s.len() {
            let prev = x_at_m[i - 1];
            x_at_m.push(prev + 0.5 * (v_mps[i] + v_mps[i - 1]) * (t_s[i] - t_s[i - 1]));
        }
        Ok(Self { t_s, v_mps, x_at_m, start_x_m })
    }

    fn segment(&self, t: f64) -> usize {
        self.t_s.partition_point(|&ti| ti <= t).saturating_sub(1)
    }

    /// Speed at `t_s`, m/s.
    #[must_use]
    pub fn speed_mps(&self, t_s: f64) -> f64 {
        let i = self.segment(t_s);
        if i + 1 >= self.t_s.len() {
            return self.v_mps[i];
        }
        let f = ((t_s - self.t_s[i]) / (self.t_s[i + 1] - self.t_s[i])).clamp(0.0, 1.0);
        self.v_mps[i] + f * (self.v_mps[i + 1] - self.v_mps[i])
    }

    /// Front contact position at `t_s` (>= 0), m: exact integral of v.
    #[must_use]
    pub fn position_m(&self, t_s: f64) -> f64 {
        let i = self.segment(t_s);
        let tau = t_s - self.t_s[i];
        let v0 = self.v_mps[i];
        let accel = if i + 1 < self.t_s.len() { (self.v_mps[i + 1] - v0) / (self.t_s[i + 1] - self.t_s[i]) } else { 0.0 };
        self.start_x_m + self.x_at_m[i] + v0 * tau + 0.5 * accel * tau * tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_acceleration_integrates_exactly() {
        let p = SpeedProfile::new(vec![0.0, 2.0], vec![2.0, 6.0], 1.0);
        let Ok(p) = p else { panic!("valid profile refused") };
        // x = 1 + 2t + t² at t = 1.5 (a = 2 m/s²), and held speed after 2 s.
        assert!((p.position_m(1.5) - (1.0 + 3.0 + 2.25)).abs() < 1e-12);
        assert!((p.position_m(3.0) - (1.0 + 8.0 + 6.0)).abs() < 1e-12);
        assert!((p.speed_mps(1.0) - 4.0).abs() < 1e-12);
    }
}
