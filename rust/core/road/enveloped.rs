//! Tyre enveloping on any road: the quasi-static filter of [`super::envelope`] applied to
//! a whole road (profiles, measured CRG sections, ISO 8608 realisations, obstacles), per
//! wheel, as a road-side transformation.
//!
//! The ground is sampled once on a uniform tread grid of step dξ (ISO 8608 components by
//! the exact chirp-z fast path), and the hub height that carries the wheel's static load is
//! solved at every `hub_every`-th node ([`Tread::effective_height`]):
//!
//! ```text
//! A(b) = dξ Σ_j max(0, g(X + j dξ) − lift_j − b) = W / k',   lift_j = R − sqrt(R² − (j dξ)²)
//! h_eff(X) = b(X) + δ0
//! ```
//!
//! with W the wheel's static load in the model, δ0 its static deflection under the model's
//! tyre law, k' calibrated so the flat footprint carries W at δ0, R the tyre radius. The
//! effective road of each wheel is then a linearly interpolated profile on the hub grid
//! ([`EnvelopedRoad`]), and a contact queries its own wheel's profile
//! ([`Road::wheel_height_slope`]).
//!
//! What this does to a spectrum: the filter averages the ground over the contact patch
//! (length 2a), so wavelengths shorter than about 2a are attenuated (a moving average of
//! length L has |H| = |sinc(L/λ)|), and features narrower than the patch are bridged.

use serde::{Deserialize, Serialize};

use crate::error::{require_positive, Error, Result};
use crate::model::CompiledModel;
use crate::road::envelope::{EnvelopeTire, Tread};
use crate::road::fast_eval::{sample_fast, GridSpec, SampledGrid};
use crate::road::iso8608::Realisation;
use crate::road::{CompositeRoad, Profile, Road, RoadItem};

/// CHOICE: default tyre radius, m, when the caller gives none (an 8-inch scooter tyre,
/// the seed 000 bench's; FORMAT.md's example wheels have radius_m 0.127 front, 0.1 rear).
pub const DEFAULT_WHEEL_RADIUS_M: f64 = 0.1;

fn default_radii() -> [f64; 2] {
    [DEFAULT_WHEEL_RADIUS_M; 2]
}
fn default_tread() -> f64 {
    1e-3
}
fn default_every() -> usize {
    2
}

/// How a run envelopes its road (JSON `{"radius_m": [front, rear], "tread_step_m": 0.001, "hub_every": 2}`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    /// Undeformed tyre radius, front then rear, m.
    #[serde(default = "default_radii")]
    pub radius_m: [f64; 2],
    /// Tread (ground sampling) step dξ, m: resolves the footprint and the ground's shortest
    /// features (1 mm: a 60-90 mm scooter footprint gets 60-90 points).
    #[serde(default = "default_tread")]
    pub tread_step_m: f64,
    /// The effective road is solved at every `hub_every`-th tread node and interpolated
    /// linearly between (it is smooth on the scale of the footprint).
    #[serde(default = "default_every")]
    pub hub_every: usize,
}

impl Default for EnvelopeSpec {
    fn default() -> Self {
        Self { radius_m: default_radii(), tread_step_m: default_tread(), hub_every: default_every() }
    }
}

impl EnvelopeSpec {
    /// Check ranges.
    pub fn validate(&self) -> Result<()> {
        for (i, r) in self.radius_m.iter().enumerate() {
            require_positive(&format!("envelope.radius_m[{i}]"), *r)?;
        }
        require_positive("envelope.tread_step_m", self.tread_step_m)?;
        if self.hub_every == 0 || self.hub_every > 1000 {
            return Err(Error::parameter("envelope.hub_every", self.hub_every, "between 1 and 1000"));
        }
        Ok(())
    }

    /// The tyres of `model`: its static wheel loads and tyre laws, these radii.
    pub fn tires(&self, model: &CompiledModel) -> Result<[EnvelopeTire; 2]> {
        self.validate()?;
        Ok(std::array::from_fn(|w| EnvelopeTire {
            radius_m: self.radius_m[w],
            load_n: model.tires[w].static_load_n,
            law: model.tires[w].tire.law.clone(),
        }))
    }

    /// The treads of `model`'s two tyres.
    pub fn treads(&self, model: &CompiledModel) -> Result<[Tread; 2]> {
        let [f, r] = self.tires(model)?;
        let named = |t: &EnvelopeTire, w: &str| {
            Tread::new(t, self.tread_step_m).map_err(|e| match e {
                Error::Parameter { parameter, value, allowed } => {
                    Error::Parameter { parameter: format!("envelope.{w}.{parameter}"), value, allowed }
                }
                other => other,
            })
        };
        Ok([named(&f, "front")?, named(&r, "rear")?])
    }
}

/// Effective heights at the hub nodes `half + k·every` of a uniformly sampled `ground`
/// (spacing = the tread step), k = 0, 1, ... while the tread stays on the samples.
#[must_use]
pub fn envelope_uniform(ground: &[f64], tread: &Tread, every: usize) -> Vec<f64> {
    let n = tread.len();
    if ground.len() < n {
        return Vec::new();
    }
    let mut scratch = vec![0.0; n];
    (0..=(ground.len() - n) / every).map(|k| tread.effective_height(&ground[k * every..k * every + n], &mut scratch)).collect()
}

/// Heights of `road` on `grid`, ISO 8608 components by the exact fast path.
#[must_use]
pub fn sample_composite(road: &CompositeRoad, grid: &GridSpec) -> Vec<f64> {
    let mut h = vec![0.0; grid.count];
    for item in &road.items {
        match item {
            RoadItem::Iso8608(r) => {
                if let Ok(real) = r.realisation("road") {
                    let (hi, _) = sample_fast(real, grid);
                    h.iter_mut().zip(hi).for_each(|(a, b)| *a += b);
                }
            }
            RoadItem::Obstacle(o) => h.iter_mut().enumerate().for_each(|(k, a)| *a += o.height_slope(grid.node_m(k)).0),
            RoadItem::Profile(p) => h.iter_mut().enumerate().for_each(|(k, a)| *a += p.height_slope(grid.node_m(k)).0),
        }
    }
    h
}

/// The tread grid that covers hub positions `[x_lo, x_hi]` (plus one hub step) and its hub span.
fn tread_grid(tread: &Tread, every: usize, x_lo: f64, x_hi: f64) -> (GridSpec, f64) {
    let d = tread.step_m;
    let hubs = ((x_hi - x_lo) / (d * every as f64)).ceil() as usize + 2;
    let start = x_lo - d * every as f64 - tread.half as f64 * d;
    (GridSpec { start_x_m: start, dx_m: d, count: hubs * every + 2 * tread.half + 1 }, start + tread.half as f64 * d)
}

/// The effective road of one wheel over hub positions `[x_lo, x_hi]`, from a ground sampler.
fn enveloped_profile(sample: &dyn Fn(&GridSpec) -> Vec<f64>, tread: &Tread, every: usize, x_lo: f64, x_hi: f64) -> Result<Profile> {
    let (grid, first_hub) = tread_grid(tread, every, x_lo, x_hi);
    if grid.count > 1 << 28 {
        return Err(Error::parameter("envelope.tread_step_m", tread.step_m, "coarse enough that the run needs < 2^28 ground samples"));
    }
    let h = envelope_uniform(&sample(&grid), tread, every);
    let step = tread.step_m * every as f64;
    let x = (0..h.len()).map(|k| first_hub + k as f64 * step).collect();
    Profile::new(x, h)
}

/// A road as two wheels see it through their tyres: one effective profile per wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopedRoad {
    /// Front wheel's effective road.
    pub front: Profile,
    /// Rear wheel's effective road.
    pub rear: Profile,
}

impl EnvelopedRoad {
    /// Envelope `road` for hub positions `[x_lo, x_hi]` (both wheels). The ground must be
    /// defined a tyre radius beyond them.
    pub fn new(road: &CompositeRoad, treads: &[Tread; 2], every: usize, x_lo: f64, x_hi: f64) -> Result<Self> {
        let (lo, hi) = road.coverage_m();
        for t in treads {
            let reach = t.half as f64 * t.step_m + 2.0 * every as f64 * t.step_m;
            for x in [x_lo - reach, x_hi + reach] {
                if !(x >= lo && x <= hi) {
                    return Err(Error::RoadCoverage { x_m: x, x_min_m: lo, x_max_m: hi });
                }
            }
        }
        let sample = |g: &GridSpec| sample_composite(road, g);
        Ok(Self {
            front: enveloped_profile(&sample, &treads[0], every, x_lo, x_hi)?,
            rear: enveloped_profile(&sample, &treads[1], every, x_lo, x_hi)?,
        })
    }
}

impl Road for EnvelopedRoad {
    /// Not wheel-specific: the front wheel's effective road (queries come through
    /// [`Road::wheel_height_slope`]).
    fn height_slope(&self, x_m: f64) -> (f64, f64) {
        self.front.height_slope(x_m)
    }

    fn wheel_height_slope(&self, wheel: usize, x_m: f64) -> (f64, f64) {
        if wheel == 0 {
            self.front.height_slope(x_m)
        } else {
            self.rear.height_slope(x_m)
        }
    }

    fn coverage_m(&self) -> (f64, f64) {
        let (a, b) = self.front.coverage_m();
        let (c, d) = self.rear.coverage_m();
        (a.max(c), b.min(d))
    }
}

/// Replace the heights and slopes of a run's stage grid with the wheel's effective road
/// over realisation `real` (the Monte-Carlo engine's road, see `crate::sweep::monte_carlo`).
pub fn envelope_stage_grid(real: &Realisation, grid: &mut SampledGrid, tread: &Tread, every: usize) -> Result<()> {
    let g = grid.grid;
    let x_hi = g.node_m(g.count.saturating_sub(1));
    let profile = enveloped_profile(&|spec: &GridSpec| sample_fast(real, spec).0, tread, every, g.start_x_m, x_hi)?;
    for k in 0..g.count {
        let (h, s) = profile.height_slope(g.node_m(k));
        grid.h_m[k] = h;
        grid.slope[k] = s;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::TireLaw;
    use crate::road::Obstacle;

    fn tire() -> EnvelopeTire {
        EnvelopeTire { radius_m: 0.1, load_n: 400.0, law: TireLaw::Linear { k_n_per_m: 1e5 } }
    }

    #[test]
    fn flat_ground_stays_flat_and_a_long_step_rises_by_its_height() {
        let t = Tread::new(&tire(), 1e-3).unwrap_or_else(|e| panic!("{e}"));
        let ground: Vec<f64> = (0..2000).map(|k| if k >= 1000 { 0.01 } else { 0.0 }).collect();
        let h = envelope_uniform(&ground, &t, 1);
        assert!(h[0].abs() < 1e-12, "{}", h[0]);
        assert!((h[h.len() - 1] - 0.01).abs() < 1e-12, "{}", h[h.len() - 1]);
        // Monotone rise across the step, no overshoot.
        assert!(h.windows(2).all(|w| w[1] >= w[0] - 1e-12));
    }

    #[test]
    fn uniform_path_equals_the_query_path() {
        let road = CompositeRoad {
            items: vec![RoadItem::Obstacle(Obstacle::Block { start_x_m: 1.0, length_m: 0.02, height_m: 0.01, chamfer_m: 0.0005 })],
        };
        let t = Tread::new(&tire(), 1e-3).unwrap_or_else(|e| panic!("{e}"));
        let x: Vec<f64> = (0..200).map(|k| 0.9 + k as f64 * 1e-3).collect();
        let by_query = crate::road::envelope::envelope_heights_at_step(&road, &tire(), &x, 1e-3).unwrap_or_default();
        let env = EnvelopedRoad::new(&road, &[t.clone(), t], 1, 0.9, 1.1).unwrap_or_else(|e| panic!("{e}"));
        for (xi, hq) in x.iter().zip(&by_query) {
            let (hu, _) = env.wheel_height_slope(1, *xi);
            assert!((hu - hq).abs() < 1e-9, "x {xi}: {hu} vs {hq}");
        }
    }
}
