//! Sensor dynamics ahead of the integrate-and-dump: a second-order analog
//! low-pass on each channel's acceleration.
//!
//! A real accelerometer (and its DAQ's anti-alias stage) filters the
//! continuous acceleration before it is averaged over a sample window. The
//! filter is linear with unit gain at DC and starts at rest, so filtering the
//! acceleration equals filtering the sensor velocity, and the dump of the
//! filtered acceleration is the filtered velocity's difference across the
//! window. The velocity is known at every RK4 step; between steps it is taken
//! as linear (first-order hold), and the filter is stepped by the exact
//! discretisation of that hold. At a 1e-4 s step this is far finer than any
//! sample rate of a recording, and, unlike a digital filter on the dumped
//! samples, it does not depend on how well the samples resolve an impact.

use nalgebra::{Matrix2, SMatrix, Vector2};

use crate::error::{Error, Result};

/// `H(s) = w² / (s² + 2 ζ w s + w²)` with `w = 2π natural_hz`, on every channel.
///
/// ζ ≈ 0.71 is a Butterworth; a large ζ splits it into a pole near
/// `natural_hz / (2ζ)` and a far one, i.e. close to a first-order sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorLowpass {
    /// Natural frequency, Hz.
    pub natural_hz: f64,
    /// Damping ratio.
    pub zeta: f64,
}

impl SensorLowpass {
    /// Check the fields (finite, > 0), naming them under `path`.
    pub fn validate(&self, path: &str) -> Result<()> {
        crate::error::require_positive(&format!("{path}.natural_hz"), self.natural_hz)?;
        crate::error::require_positive(&format!("{path}.zeta"), self.zeta)?;
        Ok(())
    }
}

/// The filter stepped at the RK4 step, one state per channel.
pub(crate) struct SensorFilterBank {
    phi: Matrix2<f64>,
    /// Response to the step's starting input held constant ...
    gamma_hold: Vector2<f64>,
    /// ... and to its rise over the step (first-order hold).
    gamma_ramp: Vector2<f64>,
    state: [Vector2<f64>; 4],
    input: [f64; 4],
}

impl SensorFilterBank {
    /// A bank at rest at input `v0` (its steady state: output = input).
    pub(crate) fn new(spec: &SensorLowpass, dt_s: f64, v0: [f64; 4]) -> Result<Self> {
        spec.validate("sensor")?;
        let w = 2.0 * std::f64::consts::PI * spec.natural_hz;
        let a = Matrix2::new(0.0, 1.0, -w * w, -2.0 * spec.zeta * w);
        let b = Vector2::new(0.0, w * w);
        // Van Loan: the augmented state [x, u, u1 - u0] with u' = (u1 - u0) / T is linear, so
        // exp of [[A T, B T, 0], [0, 0, 1], [0, 0, 0]] holds Phi = e^{AT} and the responses to
        // the starting input held over the step and to its rise over the step.
        let mut m = SMatrix::<f64, 4, 4>::zeros();
        m.fixed_view_mut::<2, 2>(0, 0).copy_from(&(a * dt_s));
        m.fixed_view_mut::<2, 1>(0, 2).copy_from(&(b * dt_s));
        m[(2, 3)] = 1.0;
        let e = m.exp();
        let phi: Matrix2<f64> = e.fixed_view::<2, 2>(0, 0).into_owned();
        let gamma_hold: Vector2<f64> = e.fixed_view::<2, 1>(0, 2).into_owned();
        let gamma_ramp: Vector2<f64> = e.fixed_view::<2, 1>(0, 3).into_owned();
        if !(phi.iter().chain(gamma_hold.iter()).chain(gamma_ramp.iter()).all(|x| x.is_finite())) {
            return Err(Error::parameter("sensor.natural_hz", spec.natural_hz, "a filter that can be discretised at the RK4 step"));
        }
        Ok(Self { phi, gamma_hold, gamma_ramp, state: v0.map(|v| Vector2::new(v, 0.0)), input: v0 })
    }

    /// Advance one step to the new inputs (the sensor velocities at the step's end); returns the filtered velocities.
    pub(crate) fn step(&mut self, v: [f64; 4]) -> [f64; 4] {
        for ((x, u), &v1) in self.state.iter_mut().zip(self.input.iter_mut()).zip(v.iter()) {
            *x = self.phi * *x + self.gamma_hold * *u + self.gamma_ramp * (v1 - *u);
            *u = v1;
        }
        self.output()
    }

    /// The filtered velocities now.
    pub(crate) fn output(&self) -> [f64; 4] {
        std::array::from_fn(|c| self.state[c][0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steady-state response to a sine is |H(jw)| and arg H(jw) of the analog filter.
    #[test]
    fn sine_response_is_the_analog_filters() {
        let dt = 1e-4;
        for (fn_hz, zeta, f_hz) in [(60.0, 0.7, 25.0), (60.0, 0.3, 60.0), (300.0, 4.0, 80.0), (8000.0, 2.0, 100.0)] {
            let spec = SensorLowpass { natural_hz: fn_hz, zeta };
            let mut bank = SensorFilterBank::new(&spec, dt, [0.0; 4]).unwrap_or_else(|e| panic!("{e}"));
            let w = 2.0 * std::f64::consts::PI * f_hz;
            let wn = 2.0 * std::f64::consts::PI * fn_hz;
            // H(jw) = wn^2 / (wn^2 - w^2 + 2 j zeta wn w)
            let (re, im) = (wn * wn - w * w, 2.0 * zeta * wn * w);
            let mag = wn * wn / (re * re + im * im).sqrt();
            let phase = -im.atan2(re);
            let n = (2.0 / dt) as usize;
            let mut max_err = 0.0f64;
            for i in 1..=n {
                let t = i as f64 * dt;
                let y = bank.step([(w * t).sin(), 0.0, 0.0, 0.0])[0];
                if t > 1.5 {
                    max_err = max_err.max((y - mag * (w * t + phase).sin()).abs());
                }
            }
            // First-order hold of a sine sampled at 10 kHz: error ~ (w dt)^2 / 12.
            assert!(max_err < 2e-3 * mag.max(1e-3) + 1e-6, "fn {fn_hz} zeta {zeta} f {f_hz}: {max_err}");
        }
    }

    #[test]
    fn rest_stays_at_rest() {
        let spec = SensorLowpass { natural_hz: 40.0, zeta: 0.7 };
        let mut bank = SensorFilterBank::new(&spec, 1e-4, [0.3, -1.0, 0.0, 2.0]).unwrap_or_else(|e| panic!("{e}"));
        for _ in 0..1000 {
            let y = bank.step([0.3, -1.0, 0.0, 2.0]);
            assert!((y[0] - 0.3).abs() < 1e-12 && (y[1] + 1.0).abs() < 1e-12 && (y[3] - 2.0).abs() < 1e-12);
        }
    }
}
