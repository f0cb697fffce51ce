//! Presets: the reference scooter of seed 001 and the seed 000 configuration.
//!
//! Values and their source tables are listed beside each number; the values
//! the papers do not give are marked `CHOICE` and discussed in `docs/model.md`.

use crate::error::{Error, Result};
use crate::model::params::{BiodynamicRider, Contact, HandArm, Point, Rider, RiderPitch, RigidPart, ScooterModel, Tire, TireLaw, Wheel};
use crate::model::terms::{ElementTerms, TireTerms};

/// Rider mass of seed 001 Table 2, kg.
pub const CANO2024_RIDER_MASS_KG: f64 = 71.0;
/// Rider CoG height above the deck, seed 001 Table 2, m.
pub const CANO2024_RIDER_COG_Z_M: f64 = 0.7181;
/// Rider pitch inertia about its CoG, seed 001 Table 2, kg·m².
pub const CANO2024_RIDER_IYY_COG_KGM2: f64 = 13.0;
/// CHOICE: ankle rotational stiffness per kg of rider mass, N·m/rad/kg (both ankles).
pub const ANKLE_K_NM_PER_RAD_PER_KG: f64 = 10.0;
/// CHOICE: shoulder height as a fraction of the rider CoG height ... expressed
/// directly: shoulder height above the deck for the 1.67 m rider of seed 001
/// (0.818 × stature, Drillis & Contini segment proportions), m.
pub const SHOULDER_HEIGHT_M: f64 = 1.366;

/// Frame of seed 001 Table 4. Table 4 lists Iyy about the deck-centre
/// origin (Table 5 adds the frame's 1.354 to the driver's 49.61, itself an
/// origin value by eq. 5), so the CoG value follows by Steiner's theorem.
pub fn cano2024_frame() -> Result<RigidPart> {
    RigidPart::from_origin_inertia(6.961, 0.077, 0.172, 1.354)
}

/// Wheels of seed 001 Table 6 (rear x "-3.91" read as -0.391 m).
#[must_use]
pub fn cano2024_wheels() -> (Wheel, Wheel) {
    (Wheel { mass_kg: 3.63, x_m: 0.399, z_m: 0.06, radius_m: None }, Wheel { mass_kg: 1.002, x_m: -0.391, z_m: -0.06, radius_m: None })
}

/// CHOICE: handlebar centre (not given by either paper; FORMAT.md's example).
pub const HANDLEBAR: Point = Point { x_m: 0.45, z_m: 1.0 };

/// Seed 001's rigid rider (Table 2) of `mass_kg`. CHOICE: the pitch inertia
/// scales with mass (13 kg·m² at 71 kg: the same body shape and stature, so
/// I ∝ m); the CoG height stays Table 2's 0.7181 m above the deck.
#[must_use]
pub fn rigid_rider(mass_kg: f64) -> RigidPart {
    RigidPart {
        mass_kg,
        cog_x_m: 0.0,
        cog_z_m: CANO2024_RIDER_COG_Z_M,
        iyy_cog_kgm2: CANO2024_RIDER_IYY_COG_KGM2 * mass_kg / CANO2024_RIDER_MASS_KG,
    }
}

/// Seed 000's standing rider of `mass_kg`: Table 4 (masses, springs and
/// dampers per kg), the pitch DOF with the ankle element (inertia and ankle
/// stiffness per kg, CHOICE) and the hand-arm elements of Table 3.
#[must_use]
pub fn biodynamic_rider(mass_kg: f64) -> BiodynamicRider {
    let scale = mass_kg / CANO2024_RIDER_MASS_KG;
    let mut rider = BiodynamicRider::seed000_table4(mass_kg, 0.0);
    rider.pitch = Some(RiderPitch {
        cog_height_m: CANO2024_RIDER_COG_Z_M,
        iyy_cog_kgm2: CANO2024_RIDER_IYY_COG_KGM2 * scale,
        ankle_k_nm_per_rad: ANKLE_K_NM_PER_RAD_PER_KG * mass_kg,
        ankle_c_nms_per_rad: 0.0,
    });
    rider.hand_arm = Some(HandArm {
        k_vertical_n_per_m: 800.0,
        c_vertical_ns_per_m: 40.0,
        k_longitudinal_n_per_m: 2000.0,
        c_longitudinal_ns_per_m: 125.0,
        shoulder_height_m: SHOULDER_HEIGHT_M,
        terms: ElementTerms::default(),
    });
    rider
}

/// Which rider model a preset is built with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RiderKind {
    /// Seed 001's rigid rider (Table 2).
    Rigid,
    /// Seed 000's standing 2-DOF rider with ankle and hands.
    Biodynamic,
}

/// The user's choices on top of a preset. `None` keeps the preset's own value.
/// Every option either changes the model as documented or is refused: none is ignored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PresetOptions {
    /// Tire contact of both wheels.
    pub contact: Contact,
    /// Rider mass, kg (> 0; default 71 kg): the rider weighs this much whatever its model.
    pub rider_mass_kg: Option<f64>,
    /// Inflation pressure, bar: 1.5, 2.0 or 2.5 for seed 000's quadratic tires
    /// (default 2.5); refused for presets with linear tires.
    pub pressure_bar: Option<f64>,
    /// Swap the preset's rider model.
    pub rider: Option<RiderKind>,
}

impl Default for PresetOptions {
    fn default() -> Self {
        Self { contact: Contact::Unilateral, rider_mass_kg: None, pressure_bar: None, rider: None }
    }
}

/// The preset names, in help order.
pub const PRESET_NAMES: [&str; 2] = ["cano2024", "seed000"];

/// A preset by name with the user's options (the one place the options' rules live).
pub fn preset(name: &str, options: &PresetOptions) -> Result<ScooterModel> {
    let mass = options.rider_mass_kg.unwrap_or(CANO2024_RIDER_MASS_KG);
    crate::error::require_positive("rider_mass_kg", mass)?;
    let mut model = match name {
        "cano2024" => {
            if let Some(p) = options.pressure_bar {
                return Err(Error::parameter(
                    "pressure_bar",
                    p,
                    "omitted: the cano2024 preset has linear tires (seed 001 Table 6, 1.3e5 / 1.2e5 N/m) with no \
                     pressure law; use the seed000 preset (quadratic tires at 1.5, 2.0, 2.5 bar) or set \
                     tire_front.k_n_per_m / tire_rear.k_n_per_m in a model file",
                ));
            }
            let mut m = cano2024(options.contact)?;
            m.rider = Rider::Rigid(rigid_rider(mass));
            m
        }
        "seed000" => seed000(mass, options.pressure_bar.unwrap_or(2.5), options.contact)?,
        other => {
            return Err(Error::parameter("preset", format!("{other:?}"), format!("one of {}", PRESET_NAMES.join(", "))));
        }
    };
    match options.rider {
        Some(RiderKind::Rigid) => model.rider = Rider::Rigid(rigid_rider(mass)),
        Some(RiderKind::Biodynamic) => model.rider = Rider::Biodynamic(biodynamic_rider(mass)),
        None => {}
    }
    Ok(model)
}

/// Seed 001's reference scooter with its 71 kg rigid rider and linear tires
/// (front 1.3e5 N/m at 60 psi, rear 1.2e5 N/m at 50 psi, 100 N·s/m).
pub fn cano2024(contact: Contact) -> Result<ScooterModel> {
    let (front_wheel, rear_wheel) = cano2024_wheels();
    Ok(ScooterModel {
        frame: cano2024_frame()?,
        front_wheel,
        rear_wheel,
        tire_front: Tire { law: TireLaw::Linear { k_n_per_m: 1.3e5 }, c_ns_per_m: 100.0, contact, terms: TireTerms::default() },
        tire_rear: Tire { law: TireLaw::Linear { k_n_per_m: 1.2e5 }, c_ns_per_m: 100.0, contact, terms: TireTerms::default() },
        rider: Rider::Rigid(rigid_rider(CANO2024_RIDER_MASS_KG)),
        handlebar: HANDLEBAR,
        handlebar_flex: None,
        gravity_m_per_s2: crate::units::STANDARD_GRAVITY_M_PER_S2,
    })
}

/// Quadratic tire law of seed 000 Table 2 at an inflation pressure of
/// 1.5, 2.0 or 2.5 bar, in SI (a1 N/mm → N/m, a2 N/mm² → N/m²).
pub fn seed000_tire_law(pressure_bar: f64) -> Result<TireLaw> {
    let table = [(1.5, 15.8, 4.16), (2.0, 35.4, 3.37), (2.5, 49.2, 3.34)];
    table
        .iter()
        .find(|(p, _, _)| (p - pressure_bar).abs() < 1e-9)
        .map(|&(_, a1, a2)| TireLaw::Quadratic {
            a1_n_per_m: crate::units::n_per_mm_to_n_per_m(a1),
            a2_n_per_m2: crate::units::n_per_mm2_to_n_per_m2(a2),
        })
        .ok_or_else(|| Error::parameter("pressure_bar", pressure_bar, "one of 1.5, 2.0, 2.5 (seed 000 Table 2)"))
}

/// CHOICE: radial damping of the quadratic (seed 000) tires, N·s/m.
pub const SEED000_TIRE_C_NS_PER_M: f64 = 100.0;

/// Seed 000: the seed 001 frame and wheels, the biodynamic rider of Table 4
/// scaled by `rider_mass_kg` with the ankle element and the hand-arm
/// elements of Table 3, quadratic tires at `pressure_bar`.
pub fn seed000(rider_mass_kg: f64, pressure_bar: f64, contact: Contact) -> Result<ScooterModel> {
    crate::error::require_positive("rider_mass_kg", rider_mass_kg)?;
    let (front_wheel, rear_wheel) = cano2024_wheels();
    let law = seed000_tire_law(pressure_bar)?;
    let rider = biodynamic_rider(rider_mass_kg);
    Ok(ScooterModel {
        frame: cano2024_frame()?,
        front_wheel,
        rear_wheel,
        tire_front: Tire { law: law.clone(), c_ns_per_m: SEED000_TIRE_C_NS_PER_M, contact, terms: TireTerms::default() },
        tire_rear: Tire { law, c_ns_per_m: SEED000_TIRE_C_NS_PER_M, contact, terms: TireTerms::default() },
        rider: Rider::Biodynamic(rider),
        handlebar: HANDLEBAR,
        handlebar_flex: None,
        gravity_m_per_s2: crate::units::STANDARD_GRAVITY_M_PER_S2,
    })
}
