//! Quasi-static tire enveloping of short obstacles: the effective road a
//! point-contact tire model should see (seed 000 §2.1–2.3).
//!
//! Model (a "vertical bed" under a rigid rim outline, documented CHOICE):
//! the undeformed tire is a circle of radius R about the hub; wherever the
//! ground pokes into it, the tread is pressed in by p(ξ) = max(0, h(ξ) −
//! y_c(ξ)), with y_c(ξ) = z − sqrt(R² − (ξ − X)²) the undeformed outline of
//! a hub at (X, z). Each unit length of penetrated tread carries k' p, so
//! the vertical force is `F(X, z) = k' ∫ p dξ`. For every hub position X
//! the hub height z(X) that carries the wheel load W solves F = W
//! (bisection: F falls monotonically with z), and
//!
//! ```text
//! h_eff(X) = z(X) − z_flat,     z_flat = R − δ0
//! ```
//!
//! δ0 is the static deflection of seed 000's quadratic law at W and the
//! inflation pressure (Table 2), and k' = W / ∫ p_flat dξ is set so the
//! flat-ground footprint carries W exactly at δ0. So load and pressure act
//! through δ0: the footprint half-length is `a = sqrt(2Rδ0 − δ0²)`
//! (62–86 mm patches for the seed 000 bench at 50–90 kg, 1.5–2.5 bar).
//! Consequences, the trends seed 000 measured: a heavier load (larger δ0)
//! reaches an obstacle's edge sooner, so engagement starts earlier; once
//! the whole footprint is on a long step the hub has risen by exactly the
//! step height (translation invariance); on a block shorter than the
//! footprint the load is carried by the block alone, which sinks in by
//! about W/(k' b), more with more load and with softer (lower-pressure)
//! tires, so the mid-obstacle height drops.

use crate::error::{require_positive, Error, Result};
use crate::model::params::TireLaw;
use crate::model::tire::static_deflection_m;
use crate::road::pchip::Pchip;
use crate::road::{Profile, Road};

/// CHOICE: wheel radius of the seed 000 bench tire (8-inch class), m
/// (FORMAT.md's example rear wheel, radius_m = 0.1).
pub const SEED000_WHEEL_RADIUS_M: f64 = 0.1;

/// Rear-wheel load of the seed 000 enveloping bench, N: scooter held at the
/// front hub, rear wheel on the sled, `deck_load_kg` on the deck centre
/// (x = 0). Lever arms and masses of seed 001 Tables 4 and 6 (frame 6.961 kg
/// at x = 0.077 m, hubs at x = 0.399 and −0.391 m, rear wheel 1.002 kg).
pub fn seed000_bench_wheel_load_n(deck_load_kg: f64) -> Result<f64> {
    crate::error::require_non_negative("deck_load_kg", deck_load_kg)?;
    let (x_f, x_r) = (0.399, -0.391);
    let share = |x: f64| (x_f - x) / (x_f - x_r);
    let kg = deck_load_kg * share(0.0) + 6.961 * share(0.077) + 1.002;
    Ok(kg * crate::units::STANDARD_GRAVITY_M_PER_S2)
}

/// Settings of the enveloping filter.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeTire {
    /// Undeformed radius R, m (> 0).
    pub radius_m: f64,
    /// Wheel load W, N (> 0).
    pub load_n: f64,
    /// Radial force law (sets δ0 at W).
    pub law: TireLaw,
}

/// Resolution of the tread discretisation, as a fraction of R (0.05 mm at
/// R = 0.1 m: the 0.5 mm block chamfers are resolved by 10 points).
const TREAD_STEPS_PER_RADIUS: usize = 2000;

impl EnvelopeTire {
    pub(crate) fn validate(&self) -> Result<f64> {
        require_positive("radius_m", self.radius_m)?;
        require_positive("load_n", self.load_n)?;
        let d0 = static_deflection_m(&self.law, self.load_n, "load_n")?;
        if d0.is_nan() || d0 >= self.radius_m {
            return Err(Error::parameter(
                "load_n",
                self.load_n,
                format!("small enough that the static deflection ({d0:.4} m) is under radius_m"),
            ));
        }
        Ok(d0)
    }

    /// Static deflection δ0, m, and footprint half-length a, m, on flat ground.
    pub fn footprint_m(&self) -> Result<(f64, f64)> {
        let d0 = self.validate()?;
        Ok((d0, (2.0 * self.radius_m * d0 - d0 * d0).sqrt()))
    }
}

/// Effective road h_eff at hub positions `x_m` (strictly increasing, >= 2)
/// over the geometric `road`, as a profile.
pub fn envelope(road: &dyn Road, tire: &EnvelopeTire, x_m: &[f64]) -> Result<Profile> {
    Profile::new(x_m.to_vec(), envelope_heights(road, tire, x_m)?)
}

/// The discretised tread of an [`EnvelopeTire`]: the undeformed outline's lift above its
/// lowest point at tread offsets `u_j = j dξ`, |j| <= `half`, and the bed constant.
///
/// The hub height carrying the load solves `A(b) = dξ Σ_j max(0, g_j − lift_j − b) = W / k'`
/// for the outline's bottom height b over ground heights g_j. A(b) is convex, piecewise
/// linear and decreasing in b, so Newton's method is exact once the contact set stops
/// changing, and from any start its first step lands on the side A ≥ W/k', after which it
/// increases monotonically to the root (the tangent of a convex function lies below it).
#[derive(Debug, Clone)]
pub struct Tread {
    /// Tread step dξ, m.
    pub step_m: f64,
    /// Points each side of the hub.
    pub half: usize,
    lift: Vec<f64>,
    /// Static deflection δ0 on flat ground, m.
    pub d0_m: f64,
    /// W / k', m² (the penetrated area that carries the load).
    target_m2: f64,
}

impl Tread {
    /// The tread of `tire` at step `step_m` (<= δ0-resolving: at most the footprint half-length / 4).
    pub fn new(tire: &EnvelopeTire, step_m: f64) -> Result<Self> {
        let d0 = tire.validate()?;
        require_positive("tread_step_m", step_m)?;
        let r = tire.radius_m;
        let a = (2.0 * r * d0 - d0 * d0).sqrt();
        if step_m > 0.25 * a {
            return Err(Error::parameter(
                "tread_step_m",
                step_m,
                format!("<= a quarter of the footprint half-length ({:.4} m) so the footprint is resolved", 0.25 * a),
            ));
        }
        let half = (r / step_m).floor() as usize;
        let lift: Vec<f64> = (0..=2 * half)
            .map(|j| {
                let u = (j as f64 - half as f64) * step_m;
                r - (r * r - u * u).max(0.0).sqrt()
            })
            .collect();
        // k' = W / A_flat(δ0): the flat footprint carries W exactly at δ0 (same discretisation).
        let flat_area: f64 = lift.iter().map(|l| (d0 - l).max(0.0)).sum::<f64>() * step_m;
        Ok(Self { step_m, half, lift, d0_m: d0, target_m2: flat_area })
    }

    /// Number of ground points under the tread (2 half + 1).
    #[must_use]
    pub fn len(&self) -> usize {
        self.lift.len()
    }

    /// Whether the tread is empty (never: at least one point).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lift.is_empty()
    }

    /// Effective road height h_eff = b + δ0 over the ground heights `g` under the tread
    /// (`g.len() == self.len()`, centred on the hub); `e` is scratch of the same length.
    pub fn effective_height(&self, g: &[f64], e: &mut [f64]) -> f64 {
        let mut hi = f64::NEG_INFINITY;
        let mut lo_g = f64::INFINITY;
        let mut hi_g = f64::NEG_INFINITY;
        for ((ej, &gj), &lj) in e.iter_mut().zip(g).zip(&self.lift) {
            *ej = gj - lj;
            hi = hi.max(*ej);
            lo_g = lo_g.min(gj);
            hi_g = hi_g.max(gj);
        }
        if hi_g == lo_g {
            // Level ground under the whole outline: the flat solution, shifted (exact).
            return lo_g;
        }
        // The root lies above lo_g − δ0 (there A ≥ A_flat = W/k'), so points with e_j at or below
        // it never touch: keep the others only (in place), which shortens every iteration.
        let floor = lo_g - self.d0_m;
        let mut m = 0;
        for j in 0..e.len() {
            if e[j] > floor {
                e[m] = e[j];
                m += 1;
            }
        }
        let e = &e[..m];
        let target = self.target_m2;
        let mut b = hi - self.d0_m;
        for _ in 0..200 {
            let (mut area, mut n) = (0.0, 0usize);
            for &ej in e {
                if ej > b {
                    area += ej - b;
                    n += 1;
                }
            }
            area *= self.step_m;
            let f = area - target;
            if n == 0 {
                b -= self.d0_m;
                continue;
            }
            let step = f / (n as f64 * self.step_m);
            b += step;
            if step.abs() <= 1e-15 * (1.0 + b.abs()) || f.abs() <= 1e-14 * target {
                break;
            }
        }
        b + self.d0_m
    }
}

/// Effective road heights h_eff, m, at hub positions `x_m` (any order), the tread resolved
/// to R / 2000 (0.05 mm at R = 0.1 m: the 0.5 mm block chamfers get 10 points).
pub fn envelope_heights(road: &dyn Road, tire: &EnvelopeTire, x_m: &[f64]) -> Result<Vec<f64>> {
    envelope_heights_at_step(road, tire, x_m, tire.radius_m / TREAD_STEPS_PER_RADIUS as f64)
}

/// [`envelope_heights`] with the tread resolved to `tread_step_m`.
pub fn envelope_heights_at_step(road: &dyn Road, tire: &EnvelopeTire, x_m: &[f64], tread_step_m: f64) -> Result<Vec<f64>> {
    if let Some((i, x)) = x_m.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(Error::parameter(format!("x_m[{i}]"), x, "finite"));
    }
    let tread = Tread::new(tire, tread_step_m)?;
    let mut ground = vec![0.0; tread.len()];
    let mut scratch = vec![0.0; tread.len()];
    let h = tread.half as f64;
    Ok(x_m
        .iter()
        .map(|&x| {
            for (j, g) in ground.iter_mut().enumerate() {
                *g = road.height_slope(x + (j as f64 - h) * tread.step_m).0;
            }
            tread.effective_height(&ground, &mut scratch)
        })
        .collect())
}

/// A measured quasi-static envelope `(x, hub rise)` as a road: PCHIP
/// through the points (as seed 000 fitted its bench data), sampled on `x_m`.
pub fn measured_envelope(points_x_m: &[f64], points_rise_m: &[f64], x_m: &[f64]) -> Result<Profile> {
    let p = Pchip::new(points_x_m, points_rise_m, "envelope")?;
    Profile::new(x_m.to_vec(), x_m.iter().map(|&x| p.eval(x)).collect())
}
