//! Road inputs: the ground height under a contact point as a function of
//! track abscissa x (m), with its slope dh/dx (the tire damper sees
//! ḣ = dh/dx · v).
//!
//! Everything here is geometry; the rear contact rolls over the same track
//! one wheelbase behind the front one (see [`crate::simulate`]).

pub mod batch;
pub mod chirp;
pub mod envelope;
pub mod enveloped;
pub mod fast_eval;
pub mod iso8608;
pub mod iso_item;
pub mod obstacle;
pub mod pchip;
pub mod profile;
pub mod rng;
pub mod speed;

pub use iso8608::{Convention, Iso8608Spec};
pub use iso_item::{Iso8608Item, Iso8608ItemSpec};
pub use obstacle::Obstacle;
pub use profile::Profile;
pub use speed::SpeedProfile;

use serde::{Deserialize, Serialize};

use crate::error::Result;

/// A ground profile.
pub trait Road: Sync {
    /// Height (m, up positive) and slope dh/dx at `x_m`.
    fn height_slope(&self, x_m: f64) -> (f64, f64);
    /// Height and slope under wheel `wheel` (0 front, 1 rear) at `x_m`: the geometric road
    /// unless the road depends on the tyre that rolls over it (enveloping, see [`enveloped`]).
    fn wheel_height_slope(&self, wheel: usize, x_m: f64) -> (f64, f64) {
        let _ = wheel;
        self.height_slope(x_m)
    }
    /// Interval of x the road is defined on (m).
    fn coverage_m(&self) -> (f64, f64) {
        (f64::NEG_INFINITY, f64::INFINITY)
    }
}

/// One component of a composite road.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RoadItem {
    /// An analytic obstacle.
    Obstacle(Obstacle),
    /// A tabulated profile.
    Profile(Profile),
    /// An ISO 8608 random-road realisation (sum of sines).
    Iso8608(Iso8608Item),
}

/// A road made of components whose heights add (e.g. an obstacle on a
/// tabulated profile). An empty composite is flat ground.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CompositeRoad {
    /// Components.
    pub items: Vec<RoadItem>,
}

impl CompositeRoad {
    /// Validate every component.
    pub fn validate(&self) -> Result<()> {
        for (i, item) in self.items.iter().enumerate() {
            match item {
                RoadItem::Obstacle(o) => o.validate(&format!("road.items[{i}]"))?,
                RoadItem::Profile(p) => p.validate(&format!("road.items[{i}]"))?,
                RoadItem::Iso8608(r) => r.validate(&format!("road.items[{i}]"))?,
            }
        }
        Ok(())
    }
}

impl Road for CompositeRoad {
    fn height_slope(&self, x_m: f64) -> (f64, f64) {
        let mut h = 0.0;
        let mut s = 0.0;
        for item in &self.items {
            let (hi, si) = match item {
                RoadItem::Obstacle(o) => o.height_slope(x_m),
                RoadItem::Profile(p) => p.height_slope(x_m),
                RoadItem::Iso8608(r) => r.height_slope(x_m),
            };
            h += hi;
            s += si;
        }
        (h, s)
    }

    fn coverage_m(&self) -> (f64, f64) {
        self.items.iter().fold((f64::NEG_INFINITY, f64::INFINITY), |(lo, hi), item| match item {
            RoadItem::Obstacle(_) | RoadItem::Iso8608(_) => (lo, hi),
            RoadItem::Profile(p) => {
                let (a, b) = p.coverage_m();
                (lo.max(a), hi.min(b))
            }
        })
    }
}
