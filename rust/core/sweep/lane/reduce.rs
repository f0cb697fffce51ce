//! The figures of a lane group's runs, reduced lane-wise as the stepped kernel
//! steps, so no run's history is stored.
//!
//! Each reducer keeps per lane exactly the sums its scalar counterpart keeps,
//! updated sample by sample in the same order with the same operations
//! ([`ComfortAccumulator::push_quiet`] with its running window,
//! [`HoldingAccumulator::push`]), and hands each lane over as that
//! accumulator ([`ComfortAccumulator::from_parts`],
//! [`HoldingAccumulator::from_parts`]), whose figures are then the one rule for
//! a_w, MTVV, VDV, the crest factor and the holding figures.

use crate::comfort::ComfortAccumulator;
use crate::error::Result;
use crate::road_holding::HoldingAccumulator;
use crate::sweep::lane::vector::Lanes;

/// One weighted channel of `L` lanes: the sums of [`ComfortAccumulator`] and
/// the running window of [`crate::comfort::RunningRms`].
#[derive(Debug, Clone)]
pub struct LaneComfort<V> {
    sum_sq: V,
    sum_4: V,
    peak: V,
    window_sum_sq: V,
    max_window_sum_sq: V,
    ring: Vec<V>,
    head: usize,
    since_resum: usize,
    n: usize,
}

impl<V> LaneComfort<V> {
    /// A channel with a running window of `window` samples (at least one).
    pub fn new<const L: usize>(window: usize) -> Self
    where
        V: Lanes<L>,
    {
        let zero = V::splat(0.0);
        Self {
            sum_sq: zero,
            sum_4: zero,
            peak: zero,
            window_sum_sq: zero,
            max_window_sum_sq: zero,
            ring: vec![zero; window.max(1)],
            head: 0,
            since_resum: 0,
            n: 0,
        }
    }

    /// Add one weighted sample of every lane.
    #[inline(always)]
    pub fn push<const L: usize>(&mut self, a_w: V)
    where
        V: Lanes<L>,
    {
        let sq = a_w.mul(a_w);
        self.n += 1;
        self.sum_sq = self.sum_sq.add(sq);
        self.sum_4 = self.sum_4.add(sq.mul(sq));
        self.peak = self.peak.max(a_w.abs());
        let w = self.ring.len();
        let old = std::mem::replace(&mut self.ring[self.head], sq);
        self.head += 1;
        if self.head == w {
            self.head = 0;
        }
        self.since_resum += 1;
        if self.since_resum >= w {
            // Re-summed once per window, as the ring does, so it cannot drift.
            self.window_sum_sq = self.ring.iter().fold(V::splat(-0.0), |s, &x| s.add(x));
            self.since_resum = 0;
        } else {
            self.window_sum_sq = self.window_sum_sq.add(sq.sub(old));
        }
        self.max_window_sum_sq = self.max_window_sum_sq.max(self.window_sum_sq);
    }

    /// Lane `lane` as the accumulator that took its samples.
    pub fn lane<const L: usize>(&self, lane: usize, fs_hz: f64, integration_time_s: f64) -> Result<ComfortAccumulator>
    where
        V: Lanes<L>,
    {
        let at = |v: V| lane_of::<V, L>(v, lane);
        ComfortAccumulator::from_parts(
            fs_hz,
            integration_time_s,
            self.n,
            at(self.sum_sq),
            at(self.sum_4),
            at(self.peak),
            at(self.max_window_sum_sq),
        )
    }
}

/// One tire of `L` lanes: the sums of [`HoldingAccumulator`].
#[derive(Debug, Clone, Copy)]
pub struct LaneHolding<V> {
    sum: V,
    sum_sq: V,
    lost: V,
    min: V,
    n: usize,
}

impl<V> LaneHolding<V> {
    /// No samples yet.
    pub fn new<const L: usize>() -> Self
    where
        V: Lanes<L>,
    {
        Self { sum: V::splat(0.0), sum_sq: V::splat(0.0), lost: V::splat(0.0), min: V::splat(f64::INFINITY), n: 0 }
    }

    /// Add one force sample of every lane (the tire's static load `static_load_n`).
    #[inline(always)]
    pub fn push<const L: usize>(&mut self, force_n: V, static_load_n: f64)
    where
        V: Lanes<L>,
    {
        // Deviations from the static load: no cancellation in the variance.
        let d = force_n.sub(V::splat(static_load_n));
        self.n += 1;
        self.sum = self.sum.add(d);
        self.sum_sq = self.sum_sq.add(d.mul(d));
        // The first sample's force is the minimum so far, as min(∞, F) = F.
        self.min = self.min.min(force_n);
        self.lost = self.lost.add(force_n.ones_where_nonpositive());
    }

    /// Lane `lane` as the accumulator that took its samples.
    pub fn lane<const L: usize>(&self, lane: usize) -> HoldingAccumulator
    where
        V: Lanes<L>,
    {
        let at = |v: V| lane_of::<V, L>(v, lane);
        // The lost count is a sum of ones below 2^53: exact, and a whole number.
        HoldingAccumulator::from_parts(
            self.n,
            at(self.sum),
            at(self.sum_sq),
            at(self.lost) as usize,
            if self.n == 0 { 0.0 } else { at(self.min) },
        )
    }
}

/// Lane `lane` of `v`.
fn lane_of<V: Lanes<L>, const L: usize>(v: V, lane: usize) -> f64 {
    let mut a = [0.0; L];
    v.store(&mut a);
    a[lane]
}
