//! Unit conventions. The core works in SI throughout (m, kg, s, N, rad);
//! conversions happen once, at the edge, with these helpers.

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.81;

/// N/mm → N/m (seed 000 Table 2 gives a1 in N/mm).
#[must_use]
pub fn n_per_mm_to_n_per_m(value: f64) -> f64 {
    value * 1e3
}

/// N/mm² → N/m² (seed 000 Table 2 gives a2 in N/mm²).
#[must_use]
pub fn n_per_mm2_to_n_per_m2(value: f64) -> f64 {
    value * 1e6
}
