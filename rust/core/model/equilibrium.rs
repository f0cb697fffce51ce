//! Static equilibrium on a road whose heights under the two contacts at the
//! start are not zero.
//!
//! With every linear element written as a deviation from its preload, the
//! static problem in the deviations q is
//! `R(q) = −K q + Σ J_wᵀ (F_spring(δ0 + h − J_w q) − F_static) = 0`,
//! solved by Newton's method with the tires' tangent stiffness. On flat
//! ground (h = 0) the solution is q = 0, which is how every run starts on the
//! flat lead-in the case format prescribes.

use crate::error::{Error, Result};
use crate::model::assemble::{CompiledModel, DofMatrix, DofVector, MAX_DOF};
use crate::model::extra_terms::{static_force_n, static_tangent_n_per_m};

/// Static deviations q for road heights `h_m = [front, rear]` under the
/// contacts.
pub fn static_state(model: &CompiledModel, h_m: [f64; 2]) -> Result<DofVector> {
    let mut q = DofVector::zeros();
    if h_m == [0.0, 0.0] {
        return Ok(q);
    }
    let scale = model.tires.iter().map(|t| t.static_load_n).fold(0.0, f64::max);
    for _ in 0..100 {
        let mut residual = -(model.stiffness * q);
        let mut jacobian = -model.stiffness;
        for (tire, &h) in model.tires.iter().zip(h_m.iter()) {
            let delta = tire.static_deflection_m + h - tire.hub_row.dot(&q);
            residual += tire.hub_row * (static_force_n(&tire.tire.law, &tire.tire.terms, delta) - tire.static_load_n);
            jacobian -= tire.hub_row * tire.hub_row.transpose() * static_tangent_n_per_m(&tire.tire.law, &tire.tire.terms, delta);
        }
        for i in 0..MAX_DOF {
            if !model.active[i] {
                jacobian[(i, i)] = 1.0;
                residual[i] = 0.0;
            }
        }
        if residual.amax() <= 1e-12 * scale {
            return Ok(q);
        }
        let step = solve(&jacobian, &residual)?;
        q -= step;
    }
    Err(Error::Equilibrium { reason: format!("Newton did not converge for road heights {h_m:?} m") })
}

fn solve(a: &DofMatrix, b: &DofVector) -> Result<DofVector> {
    a.lu().solve(b).ok_or_else(|| Error::Equilibrium { reason: "singular tangent stiffness".into() })
}
