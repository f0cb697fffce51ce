//! The lane kernel: [`LANES`] realisations of one (model, speed) stepped
//! together, for the runs no exact linear shortcut takes (nonlinear tyres, a
//! wheel that may lift off).
//!
//! Reading order:
//!
//! 1. [`kernel`]: classical RK4 of the model over its active coordinates,
//!    fused with the weighting filters, lane-wise.
//! 2. [`stage_road`]: the road at the nodes the RK4 stages visit, for all
//!    lanes at once (exact evaluation on coarse nodes, interpolation filters
//!    between them, [`stage_road::interp_filters`]).
//! 3. [`reduce`]: the figures reduced lane-wise as the kernel steps.
//! 4. [`vector`]: the lane arithmetic both share, and the CPU dispatch.

pub mod kernel;
pub mod reduce;
pub mod stage_road;
pub mod vector;

pub use kernel::{Backend, LANES};
