//! Classical RK4 on the linear(ised) model, rewritten exactly as a linear
//! map: for `ẏ = A y + B u(t)`, one RK4 step is
//! ```text
//! y_{n+1} = P y_n + G0 u(t_n) + G½ u(t_n + h/2) + G1 u(t_n + h)
//! ```
//! with P, G0, G½, G1 obtained by applying the RK4 stages to unit vectors
//! (the step is linear in y and in the three stage inputs), so the result is
//! the same RK4 up to rounding, at the cost of a few small mat-vecs.
//!
//! u = [h_f, ḣ_f, h_r, ḣ_r]. Valid for linear tires while both tires are in
//! contact (always under bilateral contact; under unilateral contact the
//! caller checks the tire forces). Runs in which a wheel lifts off are
//! stepped with the unilateral law at every stage by
//! [`crate::sweep::lane::kernel`].

use nalgebra::{SMatrix, SVector};

use crate::model::assemble::{CompiledModel, MAX_DOF};
use crate::model::params::{Contact, TireLaw};

/// Number of road inputs.
pub const N_INPUTS: usize = 4;

/// The linear step of a model with `N` states (2 × active coordinates).
#[derive(Debug, Clone)]
pub struct LinearStep<const N: usize> {
    /// State transition P.
    pub p: SMatrix<f64, N, N>,
    /// Input maps at t, t + h/2, t + h.
    pub g: [SMatrix<f64, N, N_INPUTS>; 3],
    /// Output rows (vertical sensors): a = C y + D u.
    pub c: [SVector<f64, N>; 4],
    /// Feed-through of the road inputs into the sensor accelerations.
    pub d: [SVector<f64, N_INPUTS>; 4],
    /// Tire force deviations: ΔF_t = Cf_t y + Df_t u.
    pub cf: [SVector<f64, N>; 2],
    /// Feed-through of the road into the tire forces.
    pub df: [SVector<f64, N_INPUTS>; 2],
    /// Static tire loads, N.
    pub static_load_n: [f64; 2],
    /// Whether a lift-off check is needed (unilateral contact).
    pub unilateral: bool,
    /// Active coordinate indices, in state order.
    active: Vec<usize>,
}

/// Whether the model is linear in the road (linear tires).
#[must_use]
pub fn is_linear(model: &CompiledModel) -> bool {
    !model.has_extra_terms() && model.tires.iter().all(|t| matches!(t.tire.law, TireLaw::Linear { .. }))
}

impl<const N: usize> LinearStep<N> {
    /// Build for step `dt_s`; `None` if the model is not linear or its
    /// active state size is not N.
    #[must_use]
    pub fn new(model: &CompiledModel, dt_s: f64) -> Option<Self> {
        if !is_linear(model) {
            return None;
        }
        let idx: Vec<usize> = (0..MAX_DOF).filter(|&i| model.active[i]).collect();
        let n = idx.len();
        if 2 * n != N {
            return None;
        }
        let (k, c) = model.linearised_matrices();
        let m_inv = model.mass.try_inverse()?;
        let (minv_k, minv_c) = (m_inv * k, m_inv * c);
        // Continuous-time A and B over the active coordinates.
        let mut a = SMatrix::<f64, N, N>::zeros();
        let mut b = SMatrix::<f64, N, N_INPUTS>::zeros();
        for r in 0..n {
            a[(r, n + r)] = 1.0;
            for col in 0..n {
                a[(n + r, col)] = -minv_k[(idx[r], idx[col])];
                a[(n + r, n + col)] = -minv_c[(idx[r], idx[col])];
            }
        }
        for (t, tire) in model.tires.iter().enumerate() {
            let g = m_inv * tire.hub_row;
            for r in 0..n {
                b[(n + r, 2 * t)] = g[idx[r]] * tire.static_stiffness_n_per_m;
                b[(n + r, 2 * t + 1)] = g[idx[r]] * tire.tire.c_ns_per_m;
            }
        }
        let h = dt_s;
        let step = |y: &SVector<f64, N>, u: [&SVector<f64, N_INPUTS>; 3]| -> SVector<f64, N> {
            let k1 = a * y + b * u[0];
            let k2 = a * (y + k1 * (h / 2.0)) + b * u[1];
            let k3 = a * (y + k2 * (h / 2.0)) + b * u[1];
            let k4 = a * (y + k3 * h) + b * u[2];
            y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
        };
        let zero_u = SVector::<f64, N_INPUTS>::zeros();
        let mut p = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            let mut e = SVector::<f64, N>::zeros();
            e[j] = 1.0;
            p.set_column(j, &step(&e, [&zero_u, &zero_u, &zero_u]));
        }
        let mut g = [SMatrix::<f64, N, N_INPUTS>::zeros(); 3];
        let zero_y = SVector::<f64, N>::zeros();
        for (stage, gs) in g.iter_mut().enumerate() {
            for j in 0..N_INPUTS {
                let mut e = SVector::<f64, N_INPUTS>::zeros();
                e[j] = 1.0;
                let mut u = [&zero_u, &zero_u, &zero_u];
                u[stage] = &e;
                gs.set_column(j, &step(&zero_y, u));
            }
        }
        let restrict = |row: &crate::model::DofVector| {
            let mut v = SVector::<f64, N>::zeros();
            for r in 0..n {
                v[r] = row[idx[r]];
            }
            v
        };
        let mut c_rows = [SVector::<f64, N>::zeros(); 4];
        let mut d_rows = [SVector::<f64, N_INPUTS>::zeros(); 4];
        for (s, (_, row)) in model.sensors.vertical.iter().enumerate() {
            let rq = restrict(row);
            // a = row · q̈ = row · (acceleration block of A y + B u).
            for col in 0..N {
                c_rows[s][col] = (0..n).map(|r| rq[r] * a[(n + r, col)]).sum();
            }
            for col in 0..N_INPUTS {
                d_rows[s][col] = (0..n).map(|r| rq[r] * b[(n + r, col)]).sum();
            }
        }
        let mut cf = [SVector::<f64, N>::zeros(); 2];
        let mut df = [SVector::<f64, N_INPUTS>::zeros(); 2];
        for (t, tire) in model.tires.iter().enumerate() {
            let rq = restrict(&tire.hub_row);
            for r in 0..n {
                cf[t][r] = -tire.static_stiffness_n_per_m * rq[r];
                cf[t][n + r] = -tire.tire.c_ns_per_m * rq[r];
            }
            df[t][2 * t] = tire.static_stiffness_n_per_m;
            df[t][2 * t + 1] = tire.tire.c_ns_per_m;
        }
        Some(Self {
            p,
            g,
            c: c_rows,
            d: d_rows,
            cf,
            df,
            static_load_n: [model.tires[0].static_load_n, model.tires[1].static_load_n],
            unilateral: model.tires.iter().any(|t| t.tire.contact == Contact::Unilateral),
            active: idx,
        })
    }

    /// The state `[q; q̇]` of generalised coordinates `q` at rest.
    #[must_use]
    pub fn state_at_rest(&self, q: &crate::model::DofVector) -> SVector<f64, N> {
        let mut y = SVector::<f64, N>::zeros();
        for (r, &i) in self.active.iter().enumerate() {
            y[r] = q[i];
        }
        y
    }

    /// One step.
    #[inline]
    #[must_use]
    pub fn advance(
        &self,
        y: &SVector<f64, N>,
        u0: &SVector<f64, N_INPUTS>,
        uh: &SVector<f64, N_INPUTS>,
        u1: &SVector<f64, N_INPUTS>,
    ) -> SVector<f64, N> {
        self.p * y + self.g[0] * u0 + self.g[1] * uh + self.g[2] * u1
    }

    /// Vertical sensor accelerations at a step.
    #[inline]
    #[must_use]
    pub fn sensors(&self, y: &SVector<f64, N>, u: &SVector<f64, N_INPUTS>) -> [f64; 4] {
        std::array::from_fn(|s| self.c[s].dot(y) + self.d[s].dot(u))
    }

    /// Total tire forces at a step, N.
    #[inline]
    #[must_use]
    pub fn tire_forces_n(&self, y: &SVector<f64, N>, u: &SVector<f64, N_INPUTS>) -> [f64; 2] {
        std::array::from_fn(|t| self.static_load_n[t] + self.cf[t].dot(y) + self.df[t].dot(u))
    }
}
