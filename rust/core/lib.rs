//! # escooter — vertical ride dynamics of electric kick scooters
//!
//! The pure-Rust core of the `escooter_rs` Python package: a planar lumped
//! model of scooter and rider (rigid frame in bounce and pitch, point-contact
//! tires that may lift off, rigid or 2-DOF biodynamic rider), integrated by
//! fixed-step classical RK4 over a road profile. It knows nothing of Python.
//!
//! ```
//! use escooter::model::{presets, CompiledModel, Contact};
//! use escooter::road::{CompositeRoad, Obstacle, RoadItem};
//! use escooter::simulate::{simulate, RunConfig};
//!
//! let model = CompiledModel::new(&presets::cano2024(Contact::Unilateral)?)?;
//! let road = CompositeRoad { items: vec![RoadItem::Obstacle(Obstacle::seed000_block("A", 4.275)?)] };
//! let out = simulate(&model, &road, &RunConfig::new(1e-4, 1.5, 19.0 / 3.6))?;
//! let deck = out.channel("deck_az").unwrap_or(&[]);
//! assert!(deck.iter().any(|a| a.abs() > 1.0));
//! # Ok::<(), escooter::Error>(())
//! ```

pub mod acquire;
pub mod comfort;
pub mod error;
pub mod integrate;
pub mod model;
pub mod road;
pub mod road_holding;
pub mod simulate;
pub mod stepper;
pub mod sweep;
pub mod units;

pub use error::{Error, Result};
