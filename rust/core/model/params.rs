//! Plain-data parameter structs of the planar scooter–rider model.
//!
//! Coordinates are the scooter's: origin at the deck centre (where the
//! rider's feet are), x forward, z up, in the static riding attitude.
//! Every field carries its unit in its name. `validate()` checks ranges and
//! names the offending parameter by its dotted path.

use serde::{Deserialize, Serialize};

use crate::error::{require_finite, require_non_negative, require_positive, Error, Result};
use crate::model::terms::{ElementTerms, TireTerms};

/// A rigid part with its own pitch inertia about its centre of gravity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidPart {
    /// Mass, kg (> 0).
    pub mass_kg: f64,
    /// Centre-of-gravity abscissa, m.
    pub cog_x_m: f64,
    /// Centre-of-gravity height, m.
    pub cog_z_m: f64,
    /// Pitch moment of inertia about the part's own centre of gravity, kg·m² (>= 0).
    pub iyy_cog_kgm2: f64,
}

impl RigidPart {
    /// Build a part from an inertia given about the deck-centre origin
    /// (as seed 001 Tables 4–6 list them), by Steiner's theorem:
    /// `I_G = I_O − m (x_G² + z_G²)`.
    pub fn from_origin_inertia(mass_kg: f64, cog_x_m: f64, cog_z_m: f64, iyy_origin_kgm2: f64) -> Result<Self> {
        let iyy_cog_kgm2 = iyy_origin_kgm2 - mass_kg * (cog_x_m * cog_x_m + cog_z_m * cog_z_m);
        if !(iyy_cog_kgm2 >= 0.0) {
            return Err(Error::parameter(
                "iyy_origin_kgm2",
                iyy_origin_kgm2,
                format!(">= m (x² + z²) = {:.6} so that the inertia about the CoG is non-negative", iyy_origin_kgm2 - iyy_cog_kgm2),
            ));
        }
        Ok(Self { mass_kg, cog_x_m, cog_z_m, iyy_cog_kgm2 })
    }

    /// Pitch inertia about the deck-centre origin (Steiner's theorem).
    #[must_use]
    pub fn iyy_origin_kgm2(&self) -> f64 {
        self.iyy_cog_kgm2 + self.mass_kg * (self.cog_x_m * self.cog_x_m + self.cog_z_m * self.cog_z_m)
    }

    fn validate(&self, path: &str) -> Result<()> {
        require_positive(&format!("{path}.mass_kg"), self.mass_kg)?;
        require_finite(&format!("{path}.cog_x_m"), self.cog_x_m)?;
        require_finite(&format!("{path}.cog_z_m"), self.cog_z_m)?;
        require_non_negative(&format!("{path}.iyy_cog_kgm2"), self.iyy_cog_kgm2)
    }
}

/// A wheel: a point mass at its hub, rigidly attached to the frame (no
/// suspension). Its spin inertia does not enter the planar bounce/pitch
/// dynamics (it turns on a bearing), so only its mass and position matter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wheel {
    /// Mass, kg (> 0).
    pub mass_kg: f64,
    /// Hub abscissa, m; the tire contact point is directly below it.
    pub x_m: f64,
    /// Hub height, m.
    pub z_m: f64,
    /// Rolling radius, m (> 0); only an out-of-round tyre's runout uses it
    /// ([`Wheel::rolling_radius_m`] when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
}

/// CHOICE: rolling radius of a wheel that gives none, m (an 8-inch scooter tyre, as the
/// tyre enveloping's default).
pub const DEFAULT_WHEEL_RADIUS_M: f64 = 0.1;

impl Wheel {
    fn validate(&self, path: &str) -> Result<()> {
        require_positive(&format!("{path}.mass_kg"), self.mass_kg)?;
        require_finite(&format!("{path}.x_m"), self.x_m)?;
        require_finite(&format!("{path}.z_m"), self.z_m)?;
        if let Some(r) = self.radius_m {
            require_positive(&format!("{path}.radius_m"), r)?;
        }
        Ok(())
    }

    /// The rolling radius, m: `radius_m`, else [`DEFAULT_WHEEL_RADIUS_M`].
    #[must_use]
    pub fn rolling_radius_m(&self) -> f64 {
        self.radius_m.unwrap_or(DEFAULT_WHEEL_RADIUS_M)
    }
}

/// A point in scooter coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Abscissa, m.
    pub x_m: f64,
    /// Height, m.
    pub z_m: f64,
}

/// Radial force law of a tire, as a function of deflection δ (compression > 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum TireLaw {
    /// `F = k δ` (seed 001).
    Linear {
        /// Radial stiffness, N/m (> 0).
        k_n_per_m: f64,
    },
    /// `F = a1 δ + a2 δ²` (seed 000 eq. 5, Table 2). For δ < 0 under
    /// bilateral contact the odd extension `a1 δ + a2 δ|δ|` is used so the
    /// tire keeps pulling back (a plain parabola would turn over).
    Quadratic {
        /// Linear coefficient, N/m (> 0).
        a1_n_per_m: f64,
        /// Quadratic coefficient, N/m² (>= 0).
        a2_n_per_m2: f64,
    },
}

/// Whether the tire can pull on the wheel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Contact {
    /// The spring-damper law always applies (the tire may pull).
    Bilateral,
    /// `F = max(0, F_spring + c δ')` while δ > 0, else 0: the wheel may lift off.
    #[default]
    Unilateral,
}

/// A point-contact tire under one wheel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tire {
    /// Radial force law.
    #[serde(flatten)]
    pub law: TireLaw,
    /// Radial damping, N·s/m (>= 0).
    pub c_ns_per_m: f64,
    /// Contact: bilateral or unilateral (default, physical).
    #[serde(default)]
    pub contact: Contact,
    /// Outside-physics terms (all zero by default).
    #[serde(flatten, default)]
    pub terms: TireTerms,
}

impl Tire {
    fn validate(&self, path: &str) -> Result<()> {
        match self.law {
            TireLaw::Linear { k_n_per_m } => require_positive(&format!("{path}.k_n_per_m"), k_n_per_m)?,
            TireLaw::Quadratic { a1_n_per_m, a2_n_per_m2 } => {
                require_positive(&format!("{path}.a1_n_per_m"), a1_n_per_m)?;
                require_non_negative(&format!("{path}.a2_n_per_m2"), a2_n_per_m2)?;
            }
        }
        require_non_negative(&format!("{path}.c_ns_per_m"), self.c_ns_per_m)?;
        self.terms.validate(path)
    }
}

/// Rider pitch degree of freedom of the biodynamic rider: the rider's body
/// rotates about the ankle (the attach point on the deck) as an inverted
/// pendulum, restrained by the ankle's rotational spring-damper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RiderPitch {
    /// Height of the rider's centre of gravity above the deck, m (> 0).
    pub cog_height_m: f64,
    /// Rider pitch inertia about the rider's own CoG, kg·m² (> 0).
    pub iyy_cog_kgm2: f64,
    /// Ankle rotational stiffness between deck and rider, N·m/rad (>= 0).
    pub ankle_k_nm_per_rad: f64,
    /// Ankle rotational damping, N·m·s/rad (>= 0).
    pub ankle_c_nms_per_rad: f64,
}

/// The simplified hand-arm system of seed 000 Table 3: spring-dampers in
/// parallel between the handlebar and the rider.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandArm {
    /// Vertical stiffness k_C between handlebar and the rider's upper mass, N/m (>= 0).
    pub k_vertical_n_per_m: f64,
    /// Vertical damping c_C, N·s/m (>= 0).
    pub c_vertical_ns_per_m: f64,
    /// Longitudinal stiffness k_D between handlebar and the rider's shoulder, N/m (>= 0). Without a
    /// rider pitch DOF the shoulder moves fore and aft with the feet (the rider stays upright), so the
    /// element resists the handlebar's fore-aft motion relative to the deck and acts on the scooter's pitch.
    pub k_longitudinal_n_per_m: f64,
    /// Longitudinal damping c_D, N·s/m (>= 0).
    pub c_longitudinal_ns_per_m: f64,
    /// Height of the shoulder above the deck (where the arms act on the body), m (> 0).
    pub shoulder_height_m: f64,
    /// Outside-physics terms of the vertical element (all zero by default).
    #[serde(flatten, default)]
    pub terms: ElementTerms,
}

/// The standing 2-DOF rider (Matsumoto & Griffin 2003, as tuned in seed 000
/// Table 4): deck point -(k_A, c_A)- m_A -(k_B, c_B)- m_B, vertical.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BiodynamicRider {
    /// Abscissa of the feet on the deck, m.
    pub attach_x_m: f64,
    /// Lower mass m_A, kg (> 0).
    pub m_a_kg: f64,
    /// Upper mass m_B, kg (> 0).
    pub m_b_kg: f64,
    /// Lower stiffness k_A (deck to m_A), N/m (> 0).
    pub k_a_n_per_m: f64,
    /// Upper stiffness k_B (m_A to m_B), N/m (> 0).
    pub k_b_n_per_m: f64,
    /// Lower damping c_A, N·s/m (>= 0).
    pub c_a_ns_per_m: f64,
    /// Upper damping c_B, N·s/m (>= 0).
    pub c_b_ns_per_m: f64,
    /// Optional rider pitch DOF with the ankle element.
    #[serde(default)]
    pub pitch: Option<RiderPitch>,
    /// Optional hand-arm elements.
    #[serde(default)]
    pub hand_arm: Option<HandArm>,
    /// Outside-physics terms of the legs (the lower element, deck to m_A; all zero by default).
    #[serde(flatten, default)]
    pub terms: ElementTerms,
}

/// Seed 000 Table 4: m_A per kg of rider mass, as printed.
pub const TABLE4_M_A_PER_KG: f64 = 0.554;
/// Seed 000 Table 4: m_B per kg of rider mass, as printed (m_A + m_B = 1.01 M there).
pub const TABLE4_M_B_PER_KG: f64 = 0.456;

impl BiodynamicRider {
    /// Seed 000 Table 4, scaled by rider mass `mass_kg`.
    #[must_use]
    pub fn seed000_table4(mass_kg: f64, attach_x_m: f64) -> Self {
        // Table 4 prints m_A = 0.554 M and m_B = 0.456 M, which sum to 1.01 M: a
        // rounding of the paper's. READING: keep the printed 0.554 : 0.456 split
        // and normalise it so the rider weighs M (a rider of `mass_kg` puts
        // mass_kg · g on the deck); springs and dampers are per kg as printed.
        let total = TABLE4_M_A_PER_KG + TABLE4_M_B_PER_KG;
        Self {
            attach_x_m,
            m_a_kg: TABLE4_M_A_PER_KG / total * mass_kg,
            m_b_kg: TABLE4_M_B_PER_KG / total * mass_kg,
            k_a_n_per_m: 4.39e3 * mass_kg,
            k_b_n_per_m: 5.53e2 * mass_kg,
            c_a_ns_per_m: 3.99 * mass_kg,
            c_b_ns_per_m: 4.37 * mass_kg,
            pitch: None,
            hand_arm: None,
            terms: ElementTerms::default(),
        }
    }

    /// Total rider mass m_A + m_B, kg.
    #[must_use]
    pub fn total_mass_kg(&self) -> f64 {
        self.m_a_kg + self.m_b_kg
    }

    fn validate(&self, path: &str) -> Result<()> {
        require_finite(&format!("{path}.attach_x_m"), self.attach_x_m)?;
        require_positive(&format!("{path}.m_a_kg"), self.m_a_kg)?;
        require_positive(&format!("{path}.m_b_kg"), self.m_b_kg)?;
        require_positive(&format!("{path}.k_a_n_per_m"), self.k_a_n_per_m)?;
        require_positive(&format!("{path}.k_b_n_per_m"), self.k_b_n_per_m)?;
        require_non_negative(&format!("{path}.c_a_ns_per_m"), self.c_a_ns_per_m)?;
        require_non_negative(&format!("{path}.c_b_ns_per_m"), self.c_b_ns_per_m)?;
        self.terms.validate(path)?;
        if let Some(p) = &self.pitch {
            require_positive(&format!("{path}.pitch.cog_height_m"), p.cog_height_m)?;
            require_positive(&format!("{path}.pitch.iyy_cog_kgm2"), p.iyy_cog_kgm2)?;
            require_non_negative(&format!("{path}.pitch.ankle_k_nm_per_rad"), p.ankle_k_nm_per_rad)?;
            require_non_negative(&format!("{path}.pitch.ankle_c_nms_per_rad"), p.ankle_c_nms_per_rad)?;
        }
        if let Some(h) = &self.hand_arm {
            require_non_negative(&format!("{path}.hand_arm.k_vertical_n_per_m"), h.k_vertical_n_per_m)?;
            require_non_negative(&format!("{path}.hand_arm.c_vertical_ns_per_m"), h.c_vertical_ns_per_m)?;
            require_non_negative(&format!("{path}.hand_arm.k_longitudinal_n_per_m"), h.k_longitudinal_n_per_m)?;
            require_non_negative(&format!("{path}.hand_arm.c_longitudinal_ns_per_m"), h.c_longitudinal_ns_per_m)?;
            require_positive(&format!("{path}.hand_arm.shoulder_height_m"), h.shoulder_height_m)?;
            h.terms.validate(&format!("{path}.hand_arm"))?;
        }
        Ok(())
    }
}

/// Rider model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum Rider {
    /// Rider joined rigidly to the frame (seed 001).
    Rigid(RigidPart),
    /// Standing 2-DOF impedance rider (seed 000).
    Biodynamic(BiodynamicRider),
}

/// A compliant stem: the handlebar as a point mass on a vertical
/// spring-damper to the frame's handlebar point (a bending mode at tens of Hz).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandlebarFlex {
    /// Moving handlebar mass, kg (> 0), taken out of the frame's mass.
    pub mass_kg: f64,
    /// Stem bending stiffness at the handlebar, N/m (> 0).
    pub k_n_per_m: f64,
    /// Damping, N·s/m (>= 0).
    pub c_ns_per_m: f64,
    /// Outside-physics terms of the stem (all zero by default).
    #[serde(flatten, default)]
    pub terms: ElementTerms,
}

/// The whole planar scooter–rider model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScooterModel {
    /// Frame without wheels (seed 001 Table 4), inertia about its own CoG.
    pub frame: RigidPart,
    /// Front wheel (seed 001 Table 6).
    pub front_wheel: Wheel,
    /// Rear wheel (seed 001 Table 6).
    pub rear_wheel: Wheel,
    /// Front tire.
    pub tire_front: Tire,
    /// Rear tire.
    pub tire_rear: Tire,
    /// Rider.
    pub rider: Rider,
    /// Handlebar centre (sensor and hand-arm attach point), m.
    pub handlebar: Point,
    /// Optional compliant stem.
    #[serde(default)]
    pub handlebar_flex: Option<HandlebarFlex>,
    /// Gravity, m/s² (> 0).
    #[serde(default = "default_gravity")]
    pub gravity_m_per_s2: f64,
}

fn default_gravity() -> f64 {
    crate::units::STANDARD_GRAVITY_M_PER_S2
}

impl ScooterModel {
    /// Check every parameter; the error names the first offending one.
    pub fn validate(&self) -> Result<()> {
        self.frame.validate("frame")?;
        self.front_wheel.validate("front_wheel")?;
        self.rear_wheel.validate("rear_wheel")?;
        if !(self.front_wheel.x_m > self.rear_wheel.x_m) {
            return Err(Error::parameter(
                "front_wheel.x_m",
                self.front_wheel.x_m,
                format!("> rear_wheel.x_m = {} (positive wheelbase)", self.rear_wheel.x_m),
            ));
        }
        self.tire_front.validate("tire_front")?;
        self.tire_rear.validate("tire_rear")?;
        match &self.rider {
            Rider::Rigid(r) => r.validate("rider")?,
            Rider::Biodynamic(b) => b.validate("rider")?,
        }
        require_finite("handlebar.x_m", self.handlebar.x_m)?;
        require_finite("handlebar.z_m", self.handlebar.z_m)?;
        if let Some(f) = &self.handlebar_flex {
            require_positive("handlebar_flex.mass_kg", f.mass_kg)?;
            require_positive("handlebar_flex.k_n_per_m", f.k_n_per_m)?;
            require_non_negative("handlebar_flex.c_ns_per_m", f.c_ns_per_m)?;
            f.terms.validate("handlebar_flex")?;
            if !(f.mass_kg < self.frame.mass_kg) {
                return Err(Error::parameter("handlebar_flex.mass_kg", f.mass_kg, "< frame.mass_kg"));
            }
        }
        require_positive("gravity_m_per_s2", self.gravity_m_per_s2)
    }

    /// Wheelbase (front hub x − rear hub x), m.
    #[must_use]
    pub fn wheelbase_m(&self) -> f64 {
        self.front_wheel.x_m - self.rear_wheel.x_m
    }
}
