//! Road-holding figures of a wheel, accumulated step by step.

/// The wheels, in the order the figures are reported.
pub const WHEELS: [&str; 2] = ["front", "rear"];

/// Road-holding figures of one wheel over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelHolding {
    /// Static load, N.
    pub static_load_n: f64,
    /// Mean tire force, N.
    pub mean_force_n: f64,
    /// Dynamic load coefficient σ(F) / F_static (dimensionless).
    pub dynamic_load_coefficient: f64,
    /// Share of the time with no force between tire and road, F <= 0 (dimensionless, 0–1).
    pub contact_loss_share: f64,
    /// Minimum tire force, N.
    pub min_force_n: f64,
}

/// Streaming accumulator of [`WheelHolding`].
#[derive(Debug, Clone, Default)]
pub struct HoldingAccumulator {
    n: usize,
    sum: f64,
    sum_sq: f64,
    lost: usize,
    min: f64,
}

impl HoldingAccumulator {
    /// An accumulator that has taken `n` samples with these sums (deviations
    /// from the static load), `lost` of them without contact and the least
    /// force `min_n`, for reducers that sum elsewhere
    /// ([`crate::sweep::lane::reduce`]).
    #[must_use]
    pub fn from_parts(n: usize, sum: f64, sum_sq: f64, lost: usize, min_n: f64) -> Self {
        Self { n, sum, sum_sq, lost, min: min_n }
    }

    /// Add one sample of tire force `force_n`.
    #[inline]
    pub fn push(&mut self, force_n: f64, static_load_n: f64) {
        // Deviations from the static load: no cancellation in the variance.
        let d = force_n - static_load_n;
        if self.n == 0 {
            self.min = force_n;
        }
        self.n += 1;
        self.sum += d;
        self.sum_sq += d * d;
        self.min = self.min.min(force_n);
        if force_n <= 0.0 {
            self.lost += 1;
        }
    }

    /// The figures so far.
    #[must_use]
    pub fn finish(&self, static_load_n: f64) -> WheelHolding {
        let n = self.n.max(1) as f64;
        let mean = self.sum / n;
        let var = (self.sum_sq / n - mean * mean).max(0.0);
        WheelHolding {
            static_load_n,
            mean_force_n: static_load_n + mean,
            dynamic_load_coefficient: var.sqrt() / static_load_n,
            contact_loss_share: self.lost as f64 / n,
            min_force_n: self.min,
        }
    }
}
