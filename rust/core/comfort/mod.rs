//! ISO 2631-1 frequency weighting and comfort measures.
//!
//! * [`weighting`]: the analog Annex A definitions (Wk, Wd, Wc, We, Wj, Wf,
//!   and BS 6841 Wb) and their exact magnitude |W(f)|;
//! * [`design`]: their digital SOS form at any fs >= 2·f2 and why it is built
//!   the way it is;
//! * [`magfit`]: per-section magnitude fit (a design candidate);
//! * [`refine`]: joint least-squares refinement of the cascade;
//! * [`memo`]: the designs a caller keeps ([`DesignMemo`]; the core keeps none);
//! * [`filter`]: the streaming filter (state carried between chunks);
//! * [`measures`]: a_w, running RMS / MTVV, VDV, crest factor, combined axes;
//! * [`meter`]: filter + measures as one streaming reducer;
//! * [`classes`]: comfort classes, the seed 001 colour, the health caution zone.

pub mod biquad;
pub mod classes;
pub mod design;
pub mod filter;
pub mod magfit;
pub mod measures;
pub mod memo;
pub mod meter;
pub mod refine;
pub mod weighting;

pub use biquad::Biquad;
pub use classes::{comfort_classes, comfort_colour, health_zone, HealthZone};
pub use design::{design, DigitalWeighting, Discretisation};
pub use filter::{SosFilter, WeightingFilter};
pub use measures::{combined_ms2, ComfortAccumulator, ComfortFigures, RunningRms};
pub use memo::DesignMemo;
pub use meter::{evaluate, evaluate_batch, frequency_weighted, frequency_weighted_batch, ComfortMeter};
pub use weighting::{Weighting, ALL_WEIGHTINGS};
