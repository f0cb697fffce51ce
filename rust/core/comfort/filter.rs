//! Streaming SOS filter with carried state.
//!
//! Transposed direct form II per section. The state is two numbers per
//! section, so memory does not grow with record length, and processing a
//! record in chunks performs exactly the same floating-point operations in the
//! same order as processing it whole: results are bit-identical.

use crate::comfort::biquad::Biquad;
use crate::comfort::design::{design, DigitalWeighting};
use crate::comfort::weighting::Weighting;
use crate::error::Result;

/// A cascade of biquads with its state.
#[derive(Debug, Clone, PartialEq)]
pub struct SosFilter {
    sections: Vec<Biquad>,
    state: Vec<[f64; 2]>,
}

impl SosFilter {
    /// A filter at rest (zero state).
    #[must_use]
    pub fn new(sections: Vec<Biquad>) -> Self {
        let state = vec![[0.0; 2]; sections.len()];
        Self { sections, state }
    }

    /// A filter in a given state (one `[s0, s1]` per section; missing sections at rest).
    #[must_use]
    pub fn with_state(sections: Vec<Biquad>, mut state: Vec<[f64; 2]>) -> Self {
        state.resize(sections.len(), [0.0; 2]);
        Self { sections, state }
    }

    /// The state, one `[s0, s1]` per section.
    #[must_use]
    pub fn state(&self) -> &[[f64; 2]] {
        &self.state
    }

    /// Filter one sample.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        let mut v = x;
        for (s, z) in self.sections.iter().zip(self.state.iter_mut()) {
            let y = s.b[0] * v + z[0];
            z[0] = s.b[1] * v - s.a[1] * y + z[1];
            z[1] = s.b[2] * v - s.a[2] * y;
            v = y;
        }
        v
    }

    /// Filter a chunk in place, carrying the state to the next call.
    pub fn process_mut(&mut self, chunk: &mut [f64]) {
        for x in chunk.iter_mut() {
            *x = self.step(*x);
        }
    }

    /// Filter a chunk into a new vector, carrying the state.
    #[must_use]
    pub fn process(&mut self, chunk: &[f64]) -> Vec<f64> {
        chunk.iter().map(|&x| self.step(x)).collect()
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.state.iter_mut().for_each(|z| *z = [0.0; 2]);
    }
}

/// A frequency-weighting filter: the digital design plus its streaming state.
///
/// ```
/// use escooter::comfort::{Weighting, WeightingFilter};
/// let mut f = WeightingFilter::new(Weighting::Wk, 1000.0)?;
/// let a: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.01).sin()).collect();
/// let mut whole = f.clone();
/// let y_whole = whole.process(&a);
/// let mut y = f.process(&a[..777]);
/// y.extend(f.process(&a[777..]));
/// assert_eq!(y, y_whole);
/// # Ok::<(), escooter::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WeightingFilter {
    design: DigitalWeighting,
    sos: SosFilter,
}

impl WeightingFilter {
    /// Design `weighting` at `fs_hz` (>= 2·f2, e.g. 200 Hz for Wk).
    pub fn new(weighting: Weighting, fs_hz: f64) -> Result<Self> {
        Ok(Self::from_design(design(weighting, fs_hz)?))
    }

    /// A filter at rest of a design already made (kept, or from a
    /// [`crate::comfort::DesignMemo`]): nothing is designed again.
    #[must_use]
    pub fn from_design(design: DigitalWeighting) -> Self {
        let sos = SosFilter::new(design.sections.clone());
        Self { design, sos }
    }

    /// The digital design in use.
    #[must_use]
    pub fn design(&self) -> &DigitalWeighting {
        &self.design
    }

    /// Weight one sample, m/s² in and out.
    #[inline]
    pub fn step(&mut self, a_ms2: f64) -> f64 {
        self.sos.step(a_ms2)
    }

    /// Weight a chunk (state carried).
    #[must_use]
    pub fn process(&mut self, chunk: &[f64]) -> Vec<f64> {
        self.sos.process(chunk)
    }

    /// Weight a chunk in place (state carried).
    pub fn process_mut(&mut self, chunk: &mut [f64]) {
        self.sos.process_mut(chunk);
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        self.sos.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impulse_response_decays_and_chunks_match() {
        let mut f = WeightingFilter::new(Weighting::Wd, 200.0).unwrap_or_else(|e| panic!("{e}"));
        let mut x = vec![0.0; 4000];
        x[0] = 1.0;
        let mut g = f.clone();
        let whole = f.process(&x);
        let mut parts = Vec::new();
        for c in x.chunks(37) {
            parts.extend(g.process(c));
        }
        assert_eq!(whole, parts);
        assert!(whole[3990..].iter().all(|v| v.abs() < 1e-3));
    }
}
