//! The planar scooter–rider model: parameters, presets, tires, assembly,
//! static equilibrium and linearisation. See `docs/model.md`.

pub mod apparent_mass;
pub mod assemble;
pub mod equilibrium;
pub mod extra_terms;
pub mod frequency_response;
pub mod linear_rk4;
pub mod linearise;
pub mod params;
pub mod presets;
pub mod terms;
pub mod tire;

pub use assemble::{dof, CompiledModel, DofMatrix, DofVector, State, MAX_DOF};

/// The sensor channels every run reports, in the case format's column order
/// (FORMAT.md): vertical accelerations, m/s², gravity removed. The one list;
/// the binding exports it as `escooter_rs._core.SENSOR_CHANNELS`.
pub const SENSOR_CHANNELS: [&str; 4] = ["front_hub_az", "rear_hub_az", "deck_az", "handlebar_az"];
pub use params::*;
