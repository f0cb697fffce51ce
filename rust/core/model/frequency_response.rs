//! Frequency response of the model linearised about static equilibrium,
//! from road height to each output, including the wheelbase delay.
//!
//! A road `h(x) = e^{iΩx}` travelled at speed v gives the front contact
//! `h_f(t) = e^{iωt}` (ω = Ωv) and the rear one `e^{iω(t − τ)}`, τ = wheelbase/v.
//! With tangent tire stiffness k_t and damping c_t (tires in contact):
//! ```text
//! (−ω² M + iω C + K) Q = Σ_t J_tᵀ (k_t + iω c_t) e^{−iω τ_t}
//! a_s = −ω² J_s Q,        ΔF_t = (k_t + iω c_t)(e^{−iω τ_t} − J_t Q)
//! ```
//! (K, C include the tires.) For linear, bilateral models this is exact; it is
//! the transfer function H of the spectral comfort oracle `E[a_w²] = ∫|W H|² S df`.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{require_positive, Error, Result};
use crate::model::assemble::{CompiledModel, MAX_DOF};

/// Complex responses at one frequency: vertical sensors (m/s² per m of
/// road), longitudinal sensors, then the two tire force deviations (N per m).
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// One value per output, in [`output_names`] order.
    pub values: Vec<Complex<f64>>,
}

/// Names of the outputs of [`road_response`].
#[must_use]
pub fn output_names(model: &CompiledModel) -> Vec<String> {
    let mut n: Vec<String> =
        model.sensors.vertical.iter().chain(model.sensors.longitudinal.iter()).map(|(s, _)| (*s).to_string()).collect();
    n.push("front_tire_force_n".into());
    n.push("rear_tire_force_n".into());
    n
}

/// Road-to-output frequency response at `frequency_hz` for speed `speed_mps`.
pub fn road_response(model: &CompiledModel, speed_mps: f64, frequency_hz: &[f64]) -> Result<Vec<Response>> {
    require_positive("speed_mps", speed_mps)?;
    let idx: Vec<usize> = (0..MAX_DOF).filter(|&i| model.active[i]).collect();
    let n = idx.len();
    let (k, c) = model.linearised_matrices();
    let sub = |m: &crate::model::DofMatrix| DMatrix::from_fn(n, n, |r, col| Complex::new(m[(idx[r], idx[col])], 0.0));
    let (m_c, k_c, c_c) = (sub(&model.mass), sub(&k), sub(&c));
    let restrict = |v: &crate::model::DofVector| DVector::from_fn(n, |r, _| Complex::new(v[idx[r]], 0.0));
    let delays = [0.0, model.spec.wheelbase_m() / speed_mps];
    let mut out = Vec::with_capacity(frequency_hz.len());
    for (i, &f) in frequency_hz.iter().enumerate() {
        if !(f.is_finite() && f > 0.0) {
            return Err(Error::parameter(format!("frequency_hz[{i}]"), f, "finite and > 0"));
        }
        let w = 2.0 * std::f64::consts::PI * f;
        let iw = Complex::new(0.0, w);
        let dynamic = &k_c + &c_c * iw - &m_c * Complex::new(w * w, 0.0);
        let mut rhs = DVector::<Complex<f64>>::zeros(n);
        let mut drive = [Complex::new(0.0, 0.0); 2];
        for (t, tire) in model.tires.iter().enumerate() {
            let z = Complex::new(tire.static_stiffness_n_per_m, w * tire.tire.c_ns_per_m);
            drive[t] = (-iw * delays[t]).exp();
            rhs += restrict(&tire.hub_row) * (z * drive[t]);
        }
        let q = dynamic.lu().solve(&rhs).ok_or_else(|| Error::numerical(format!("singular dynamic stiffness at {f} Hz")))?;
        let mut values = Vec::new();
        for (_, row) in model.sensors.vertical.iter().chain(model.sensors.longitudinal.iter()) {
            values.push(restrict(row).dot(&q) * Complex::new(-w * w, 0.0));
        }
        for (t, tire) in model.tires.iter().enumerate() {
            let z = Complex::new(tire.static_stiffness_n_per_m, w * tire.tire.c_ns_per_m);
            values.push(z * (drive[t] - restrict(&tire.hub_row).dot(&q)));
        }
        out.push(Response { frequency_hz: f, values });
    }
    Ok(out)
}
