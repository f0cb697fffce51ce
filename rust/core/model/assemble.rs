//! Assembly of the planar model into constant mass, stiffness and damping
//! matrices plus two nonlinear tire elements.
//!
//! Generalised coordinates (deviations from static equilibrium), at most
//! [`MAX_DOF`]:
//!
//! | index | symbol | meaning |
//! |---|---|---|
//! | 0 | z | bounce of the rigid body's centre of gravity G, m |
//! | 1 | θ | pitch of the rigid body, rad, nose up positive |
//! | 2 | z_A | biodynamic rider lower mass, m |
//! | 3 | z_B | biodynamic rider upper mass, m |
//! | 4 | φ | biodynamic rider pitch about the ankle, rad |
//! | 5 | z_H | handlebar mass on a compliant stem, m |
//!
//! A body point at (x, z) moves vertically by `z + (x − x_G) θ` and
//! horizontally by `−(z − z_G) θ` (small angles). Kinetic energy is
//! `½ q̇ᵀ M q̇` with M assembled from every point mass's vertical and
//! horizontal Jacobian rows, so the rigid body's pitch inertia comes out as
//! `J_G = Σ [I_i + m_i ((x_i − x_G)² + (z_i − z_G)²)]`. Linear elements are
//! written as deviations from their static preload, so gravity and preloads
//! cancel at equilibrium; the tires carry total forces, and their static
//! loads, statically determinate from the whole system's centre of
//! gravity, are subtracted. Equations of motion:
//!
//! ```text
//! M q̈ + C q̇ + K q = Σ_tires J_wᵀ (F_tire(δ, δ̇) − F_static)
//! ```
//! Inactive coordinates have unit mass and no forces, so they stay at zero.

use nalgebra::{SMatrix, SVector};

use crate::error::{Error, Result};
use crate::model::extra_terms::{static_deflection_with_terms_m, static_tangent_n_per_m, tire_force_with_terms_n};
use crate::model::params::{Rider, ScooterModel, Tire};
use crate::model::terms::ElementTerms;
use crate::model::tire::static_deflection_m;

/// Largest number of generalised coordinates.
pub const MAX_DOF: usize = 6;
/// Generalised coordinate vector.
pub type DofVector = SVector<f64, MAX_DOF>;
/// Matrix over generalised coordinates.
pub type DofMatrix = SMatrix<f64, MAX_DOF, MAX_DOF>;
/// Full state `[q; q̇]`.
pub type State = SVector<f64, { 2 * MAX_DOF }>;

/// Index of each generalised coordinate.
pub mod dof {
    /// Bounce of G.
    pub const BOUNCE: usize = 0;
    /// Pitch of the rigid body.
    pub const PITCH: usize = 1;
    /// Rider lower mass.
    pub const RIDER_LOWER: usize = 2;
    /// Rider upper mass.
    pub const RIDER_UPPER: usize = 3;
    /// Rider pitch.
    pub const RIDER_PITCH: usize = 4;
    /// Handlebar on a compliant stem.
    pub const HANDLEBAR: usize = 5;
    /// Names, for outputs.
    pub const NAMES: [&str; super::MAX_DOF] = ["z_m", "theta_rad", "z_a_m", "z_b_m", "phi_rad", "z_h_m"];
}

/// One tire element, compiled.
#[derive(Debug, Clone)]
pub struct TireElement {
    /// The tire's parameters.
    pub tire: Tire,
    /// Vertical Jacobian row of the hub.
    pub hub_row: DofVector,
    /// `M⁻¹ J_wᵀ`: acceleration per newton of tire force.
    pub accel_per_newton: DofVector,
    /// Static deflection, m.
    pub static_deflection_m: f64,
    /// Static load, N.
    pub static_load_n: f64,
    /// Tangent stiffness at the static deflection, N/m.
    pub static_stiffness_n_per_m: f64,
}

impl TireElement {
    /// Tire force (N) and contact flag for road height `h_m`, its rate
    /// `h_rate_mps`, and the state, at time `t_s` of the run.
    #[inline]
    #[must_use]
    pub fn force_n(&self, t_s: f64, h_m: f64, h_rate_mps: f64, q: &DofVector, qd: &DofVector) -> (f64, bool) {
        let delta = self.static_deflection_m + h_m - self.hub_row.dot(q);
        let delta_rate = h_rate_mps - self.hub_row.dot(qd);
        tire_force_with_terms_n(&self.tire, &self.tire.terms, delta, delta_rate, t_s)
    }
}

/// Outside-physics terms of a linear element (stem, hands), compiled.
#[derive(Debug, Clone)]
pub struct ElementTermsCompiled {
    /// The element's deflection row: e = row · q.
    pub row: DofVector,
    /// `M⁻¹ row`: acceleration per newton in the element.
    pub accel_per_newton: DofVector,
    /// The terms (at least one non-zero).
    pub terms: ElementTerms,
}

/// Named sensor rows (vertical and, where the model has it, longitudinal).
#[derive(Debug, Clone)]
pub struct SensorRows {
    /// Vertical rows: front hub, rear hub, deck centre, handlebar.
    pub vertical: [(&'static str, DofVector); 4],
    /// Longitudinal rows: front hub, handlebar.
    pub longitudinal: [(&'static str, DofVector); 2],
}

/// The assembled model: what the integrator and analyses use.
#[derive(Debug, Clone)]
pub struct CompiledModel {
    /// The parameters it was built from.
    pub spec: ScooterModel,
    /// Which coordinates are active.
    pub active: [bool; MAX_DOF],
    /// Mass matrix M.
    pub mass: DofMatrix,
    /// Stiffness matrix of the linear elements K.
    pub stiffness: DofMatrix,
    /// Damping matrix of the linear elements C.
    pub damping: DofMatrix,
    /// `M⁻¹ K`.
    pub minv_k: DofMatrix,
    /// `M⁻¹ C`.
    pub minv_c: DofMatrix,
    /// Front and rear tire.
    pub tires: [TireElement; 2],
    /// Rigid body: mass (kg), CoG x and z (m), pitch inertia about G (kg·m²).
    pub body_mass_kg: f64,
    /// Rigid body CoG abscissa, m.
    pub body_cog_x_m: f64,
    /// Rigid body CoG height, m.
    pub body_cog_z_m: f64,
    /// Rigid body pitch inertia about its CoG, kg·m².
    pub body_iyy_cog_kgm2: f64,
    /// Whole system mass, kg.
    pub total_mass_kg: f64,
    /// Whole system CoG abscissa, m.
    pub total_cog_x_m: f64,
    /// Sensor rows.
    pub sensors: SensorRows,
    /// Rolling radius of the front and rear wheel, m (the runout's R).
    pub wheel_radius_m: [f64; 2],
    /// Linear elements carrying non-zero outside-physics terms (empty for a baseline model).
    pub element_terms: Vec<ElementTermsCompiled>,
}

fn unit(i: usize) -> DofVector {
    let mut v = DofVector::zeros();
    v[i] = 1.0;
    v
}

struct Part {
    mass_kg: f64,
    x_m: f64,
    z_m: f64,
    iyy_cog_kgm2: f64,
}

impl CompiledModel {
    /// Validate and assemble `spec`.
    pub fn new(spec: &ScooterModel) -> Result<Self> {
        spec.validate()?;
        let g = spec.gravity_m_per_s2;
        let mut active = [false; MAX_DOF];
        active[dof::BOUNCE] = true;
        active[dof::PITCH] = true;

        // Parts of the rigid body. With a compliant stem the handlebar mass
        // is taken out of the frame (Steiner) and moves on its own.
        let mut frame =
            Part { mass_kg: spec.frame.mass_kg, x_m: spec.frame.cog_x_m, z_m: spec.frame.cog_z_m, iyy_cog_kgm2: spec.frame.iyy_cog_kgm2 };
        if let Some(flex) = &spec.handlebar_flex {
            let (m, mh) = (frame.mass_kg, flex.mass_kg);
            let (hx, hz) = (spec.handlebar.x_m, spec.handlebar.z_m);
            let rest = m - mh;
            let x = (m * frame.x_m - mh * hx) / rest;
            let z = (m * frame.z_m - mh * hz) / rest;
            let origin = frame.iyy_cog_kgm2 + m * (frame.x_m.powi(2) + frame.z_m.powi(2)) - mh * (hx * hx + hz * hz);
            let iyy = origin - rest * (x * x + z * z);
            if !(iyy >= 0.0) {
                return Err(Error::parameter(
                    "handlebar_flex.mass_kg",
                    mh,
                    "small enough that the remaining frame keeps a non-negative pitch inertia",
                ));
            }
            frame = Part { mass_kg: rest, x_m: x, z_m: z, iyy_cog_kgm2: iyy };
            active[dof::HANDLEBAR] = true;
        }
        let mut parts = vec![
            frame,
            Part { mass_kg: spec.front_wheel.mass_kg, x_m: spec.front_wheel.x_m, z_m: spec.front_wheel.z_m, iyy_cog_kgm2: 0.0 },
            Part { mass_kg: spec.rear_wheel.mass_kg, x_m: spec.rear_wheel.x_m, z_m: spec.rear_wheel.z_m, iyy_cog_kgm2: 0.0 },
        ];
        if let Rider::Rigid(r) = &spec.rider {
            parts.push(Part { mass_kg: r.mass_kg, x_m: r.cog_x_m, z_m: r.cog_z_m, iyy_cog_kgm2: r.iyy_cog_kgm2 });
        }
        let body_mass_kg: f64 = parts.iter().map(|p| p.mass_kg).sum();
        let x_g = parts.iter().map(|p| p.mass_kg * p.x_m).sum::<f64>() / body_mass_kg;
        let z_g = parts.iter().map(|p| p.mass_kg * p.z_m).sum::<f64>() / body_mass_kg;
        let body_iyy: f64 = parts.iter().map(|p| p.iyy_cog_kgm2 + p.mass_kg * ((p.x_m - x_g).powi(2) + (p.z_m - z_g).powi(2))).sum();

        // Rows of body points.
        let vertical_row = |x: f64| unit(dof::BOUNCE) + unit(dof::PITCH) * (x - x_g);
        let horizontal_row = |z: f64| unit(dof::PITCH) * (-(z - z_g));

        let mut mass = DofMatrix::zeros();
        let mut stiffness = DofMatrix::zeros();
        let mut damping = DofMatrix::zeros();
        mass[(dof::BOUNCE, dof::BOUNCE)] = body_mass_kg;
        mass[(dof::PITCH, dof::PITCH)] = body_iyy;
        let mut element_rows: Vec<(DofVector, ElementTerms)> = Vec::new();
        let mut add_element = |row: DofVector, k: f64, c: f64| {
            stiffness += row * row.transpose() * k;
            damping += row * row.transpose() * c;
        };

        // Handlebar point, rigid or on its stem.
        let handlebar_frame_row = vertical_row(spec.handlebar.x_m);
        let handlebar_row = if let Some(flex) = &spec.handlebar_flex {
            mass[(dof::HANDLEBAR, dof::HANDLEBAR)] = flex.mass_kg;
            let hx = horizontal_row(spec.handlebar.z_m);
            mass += hx * hx.transpose() * flex.mass_kg;
            add_element(unit(dof::HANDLEBAR) - handlebar_frame_row, flex.k_n_per_m, flex.c_ns_per_m);
            if flex.terms.any() {
                element_rows.push((unit(dof::HANDLEBAR) - handlebar_frame_row, flex.terms));
            }
            unit(dof::HANDLEBAR)
        } else {
            handlebar_frame_row
        };

        let mut total_mass_kg = body_mass_kg + spec.handlebar_flex.as_ref().map_or(0.0, |f| f.mass_kg);
        let mut total_moment = body_mass_kg * x_g + spec.handlebar_flex.as_ref().map_or(0.0, |f| f.mass_kg * spec.handlebar.x_m);

        if let Rider::Biodynamic(b) = &spec.rider {
            active[dof::RIDER_LOWER] = true;
            active[dof::RIDER_UPPER] = true;
            mass[(dof::RIDER_LOWER, dof::RIDER_LOWER)] = b.m_a_kg;
            mass[(dof::RIDER_UPPER, dof::RIDER_UPPER)] = b.m_b_kg;
            let deck = vertical_row(b.attach_x_m);
            add_element(unit(dof::RIDER_LOWER) - deck, b.k_a_n_per_m, b.c_a_ns_per_m);
            if b.terms.any() {
                element_rows.push((unit(dof::RIDER_LOWER) - deck, b.terms));
            }
            add_element(unit(dof::RIDER_UPPER) - unit(dof::RIDER_LOWER), b.k_b_n_per_m, b.c_b_ns_per_m);
            let m_r = b.total_mass_kg();
            total_mass_kg += m_r;
            total_moment += m_r * b.attach_x_m;
            let ankle_horizontal = horizontal_row(0.0);
            if let Some(p) = &b.pitch {
                active[dof::RIDER_PITCH] = true;
                // Rider as an inverted pendulum on the ankle: horizontal
                // motion of its CoG, own pitch inertia, ankle spring, and the
                // toppling (negative) stiffness of gravity, −m g h.
                let cog_horizontal = ankle_horizontal - unit(dof::RIDER_PITCH) * p.cog_height_m;
                mass += cog_horizontal * cog_horizontal.transpose() * m_r;
                mass[(dof::RIDER_PITCH, dof::RIDER_PITCH)] += p.iyy_cog_kgm2;
                add_element(unit(dof::RIDER_PITCH) - unit(dof::PITCH), p.ankle_k_nm_per_rad, p.ankle_c_nms_per_rad);
                add_element(unit(dof::RIDER_PITCH), -m_r * g * p.cog_height_m, 0.0);
            }
            if let Some(h) = &b.hand_arm {
                add_element(unit(dof::RIDER_UPPER) - handlebar_row, h.k_vertical_n_per_m, h.c_vertical_ns_per_m);
                if h.terms.any() {
                    element_rows.push((unit(dof::RIDER_UPPER) - handlebar_row, h.terms));
                }
                // Fore-aft element between the handlebar and the shoulder. Without a rider pitch DOF
                // the rider stays upright and moves fore and aft with its feet on the deck (φ ≡ 0),
                // so the element resists the handlebar's motion relative to the deck, z_h θ: it acts
                // on the scooter's pitch alone.
                let shoulder =
                    if b.pitch.is_some() { ankle_horizontal - unit(dof::RIDER_PITCH) * h.shoulder_height_m } else { ankle_horizontal };
                let bar = horizontal_row(spec.handlebar.z_m);
                add_element(bar - shoulder, h.k_longitudinal_n_per_m, h.c_longitudinal_ns_per_m);
            }
        }
        for (i, is_active) in active.iter().enumerate() {
            if !is_active {
                mass[(i, i)] = 1.0;
            }
        }
        let total_cog_x_m = total_moment / total_mass_kg;

        let mass_inv = mass.try_inverse().ok_or_else(|| Error::numerical("singular mass matrix"))?;
        let minv_k = mass_inv * stiffness;
        let minv_c = mass_inv * damping;

        // Static wheel loads from the whole system's statics.
        let (xf, xr) = (spec.front_wheel.x_m, spec.rear_wheel.x_m);
        let weight = total_mass_kg * g;
        let front_load = weight * (total_cog_x_m - xr) / (xf - xr);
        let rear_load = weight - front_load;
        let make_tire = |tire: &Tire, x: f64, load: f64, name: &str| -> Result<TireElement> {
            let d0 = static_deflection_m(&tire.law, load, &format!("{name}.static_load_n"))?;
            let d0 = static_deflection_with_terms_m(&tire.law, &tire.terms, load, d0, name)?;
            let hub_row = vertical_row(x);
            Ok(TireElement {
                tire: tire.clone(),
                hub_row,
                accel_per_newton: mass_inv * hub_row,
                static_deflection_m: d0,
                static_load_n: load,
                static_stiffness_n_per_m: static_tangent_n_per_m(&tire.law, &tire.terms, d0),
            })
        };
        let tires = [make_tire(&spec.tire_front, xf, front_load, "tire_front")?, make_tire(&spec.tire_rear, xr, rear_load, "tire_rear")?];
        let sensors = SensorRows {
            // In the order of SENSOR_CHANNELS: front hub, rear hub, deck centre, handlebar.
            vertical: [
                (super::SENSOR_CHANNELS[0], vertical_row(xf)),
                (super::SENSOR_CHANNELS[1], vertical_row(xr)),
                (super::SENSOR_CHANNELS[2], vertical_row(0.0)),
                (super::SENSOR_CHANNELS[3], handlebar_row),
            ],
            longitudinal: [("front_hub_ax", horizontal_row(spec.front_wheel.z_m)), ("handlebar_ax", horizontal_row(spec.handlebar.z_m))],
        };
        Ok(Self {
            spec: spec.clone(),
            active,
            mass,
            stiffness,
            damping,
            minv_k,
            minv_c,
            tires,
            body_mass_kg,
            body_cog_x_m: x_g,
            body_cog_z_m: z_g,
            body_iyy_cog_kgm2: body_iyy,
            total_mass_kg,
            total_cog_x_m,
            sensors,
            wheel_radius_m: [spec.front_wheel.rolling_radius_m(), spec.rear_wheel.rolling_radius_m()],
            element_terms: element_rows
                .into_iter()
                .map(|(row, terms)| ElementTermsCompiled { row, accel_per_newton: mass_inv * row, terms })
                .collect(),
        })
    }
    /// Add each out-of-round wheel's runout to the road inputs `[(h, ḣ) front, (h, ḣ) rear]`
    /// after the wheels have rolled `distance_m` (both roll the same distance) at `speed_mps`.
    #[inline]
    pub fn add_runout(&self, inputs: &mut [(f64, f64); 2], distance_m: f64, speed_mps: f64) {
        for (w, tire) in self.tires.iter().enumerate() {
            if tire.tire.terms.has_runout() {
                let (h, rate) = tire.tire.terms.runout_m(self.wheel_radius_m[w], distance_m, speed_mps);
                inputs[w].0 += h;
                inputs[w].1 += rate;
            }
        }
    }

    /// Whether any outside-physics term is non-zero (the fast linear and lane-wise paths decline such a model).
    #[must_use]
    pub fn has_extra_terms(&self) -> bool {
        !self.element_terms.is_empty() || self.tires.iter().any(|t| t.tire.terms.any())
    }

    /// Number of active coordinates.
    #[must_use]
    pub fn n_active(&self) -> usize {
        self.active.iter().filter(|a| **a).count()
    }

    /// Generalised accelerations and tire forces at time `t_s` of the run for road inputs
    /// `road = [(h, ḣ) front, (h, ḣ) rear]`.
    #[inline]
    #[must_use]
    pub fn accelerations(&self, t_s: f64, q: &DofVector, qd: &DofVector, road: &[(f64, f64); 2]) -> (DofVector, [(f64, bool); 2]) {
        let mut qdd = -(self.minv_k * q) - self.minv_c * qd;
        let mut forces = [(0.0, true); 2];
        for (i, tire) in self.tires.iter().enumerate() {
            let (f, contact) = tire.force_n(t_s, road[i].0, road[i].1, q, qd);
            qdd += tire.accel_per_newton * (f - tire.static_load_n);
            forces[i] = (f, contact);
        }
        for el in &self.element_terms {
            qdd -= el.accel_per_newton * el.terms.force_n(el.row.dot(q), el.row.dot(qd));
        }
        (qdd, forces)
    }

    /// State derivative `[q̇; q̈]` at time `t_s`.
    #[inline]
    #[must_use]
    pub fn state_derivative(&self, t_s: f64, y: &State, road: &[(f64, f64); 2]) -> State {
        let q: DofVector = y.fixed_rows::<MAX_DOF>(0).into_owned();
        let qd: DofVector = y.fixed_rows::<MAX_DOF>(MAX_DOF).into_owned();
        let (qdd, _) = self.accelerations(t_s, &q, &qd, road);
        let mut dy = State::zeros();
        dy.fixed_rows_mut::<MAX_DOF>(0).copy_from(&qd);
        dy.fixed_rows_mut::<MAX_DOF>(MAX_DOF).copy_from(&qdd);
        dy
    }

    /// Total stiffness and damping of the model linearised about static
    /// equilibrium (tires in contact, tangent stiffness).
    #[must_use]
    pub fn linearised_matrices(&self) -> (DofMatrix, DofMatrix) {
        let mut k = self.stiffness;
        let mut c = self.damping;
        for t in &self.tires {
            k += t.hub_row * t.hub_row.transpose() * t.static_stiffness_n_per_m;
            c += t.hub_row * t.hub_row.transpose() * t.tire.c_ns_per_m;
            let friction = t.tire.terms;
            if friction.friction_n != 0.0 {
                // Dry friction F tanh(δ'/v0) is a damper F / v0 for small motion.
                c += t.hub_row * t.hub_row.transpose() * (friction.friction_n / friction.friction_v0_mps);
            }
        }
        for el in &self.element_terms {
            c += el.row * el.row.transpose() * el.terms.linear_damping_ns_per_m();
        }
        (k, c)
    }
}
