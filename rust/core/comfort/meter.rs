//! The streaming reducer a Monte-Carlo run feeds: raw acceleration in,
//! comfort figures out, no history kept (memory: the filter state and the
//! 1 s running-RMS window).

use crate::comfort::design::DigitalWeighting;
use crate::comfort::filter::WeightingFilter;
use crate::comfort::measures::{ComfortAccumulator, ComfortFigures};
use crate::comfort::weighting::Weighting;
use crate::error::{Error, Result};

/// Weighting filter + measures, fed chunk by chunk.
///
/// ```
/// use escooter::comfort::{ComfortMeter, Weighting};
/// let fs = 1000.0;
/// let mut m = ComfortMeter::new(Weighting::Wk, fs, 1.0)?;
/// for k in 0..20 {
///     let chunk: Vec<f64> = (0..500).map(|i| ((k * 500 + i) as f64 * 2.0 * std::f64::consts::PI * 6.3 / fs).sin()).collect();
///     m.push(&chunk)?;
/// }
/// let f = m.figures()?;
/// // a_w of a unit sine at 6.3 Hz is |Wk(6.3)|/√2 (transient aside).
/// assert!((f.a_w_ms2 / (Weighting::Wk.magnitude(6.3) / 2f64.sqrt()) - 1.0).abs() < 0.02);
/// # Ok::<(), escooter::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ComfortMeter {
    filter: WeightingFilter,
    acc: ComfortAccumulator,
    n_seen: usize,
}

impl ComfortMeter {
    /// Meter for `weighting` at `fs_hz`, running RMS over `integration_time_s` (1 s in ISO 2631-1).
    pub fn new(weighting: Weighting, fs_hz: f64, integration_time_s: f64) -> Result<Self> {
        Self::from_design(crate::comfort::design::design(weighting, fs_hz)?, integration_time_s)
    }

    /// Meter of a design already made, at its own rate: nothing is designed again.
    pub fn from_design(design: DigitalWeighting, integration_time_s: f64) -> Result<Self> {
        let acc = ComfortAccumulator::new(design.fs_hz, integration_time_s)?;
        Ok(Self { filter: WeightingFilter::from_design(design), acc, n_seen: 0 })
    }

    /// The weighting filter (design and state).
    #[must_use]
    pub fn filter(&self) -> &WeightingFilter {
        &self.filter
    }

    /// Feed raw samples (m/s²). A non-finite sample is an error naming its
    /// index in the whole record; nothing of the chunk is consumed then.
    pub fn push(&mut self, chunk: &[f64]) -> Result<()> {
        check_finite("a", chunk, self.n_seen)?;
        for &a in chunk {
            let w = self.filter.step(a);
            self.acc.push(w);
        }
        self.n_seen += chunk.len();
        Ok(())
    }

    /// Feed raw samples and return (weighted, running RMS) for each.
    pub fn push_traced(&mut self, chunk: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
        check_finite("a", chunk, self.n_seen)?;
        let mut weighted = Vec::with_capacity(chunk.len());
        let mut running = Vec::with_capacity(chunk.len());
        for &a in chunk {
            let w = self.filter.step(a);
            weighted.push(w);
            running.push(self.acc.push(w));
        }
        self.n_seen += chunk.len();
        Ok((weighted, running))
    }

    /// Figures of everything fed so far.
    pub fn figures(&self) -> Result<ComfortFigures> {
        self.acc.figures()
    }
}

/// Error naming the first non-finite sample, `name[offset + i]`.
pub fn check_finite(name: &str, a: &[f64], offset: usize) -> Result<()> {
    match a.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::parameter(format!("{name}[{}]", offset + i), a[i], "finite (no NaN or inf samples)")),
        None => Ok(()),
    }
}

/// Figures of one whole record, weighted by `design` at its rate.
pub fn evaluate(a_ms2: &[f64], design: &DigitalWeighting, integration_time_s: f64) -> Result<ComfortFigures> {
    let mut m = ComfortMeter::from_design(design.clone(), integration_time_s)?;
    m.push(a_ms2)?;
    m.figures()
}

/// The record weighted by `design` (filter at rest at the first sample).
pub fn frequency_weighted(a_ms2: &[f64], design: &DigitalWeighting) -> Result<Vec<f64>> {
    check_finite("a", a_ms2, 0)?;
    let mut f = WeightingFilter::from_design(design.clone());
    Ok(f.process(a_ms2))
}

/// Validate a row-major batch of `n_signals` records of `n_samples` each,
/// naming the first bad sample as `a[row, col]`.
fn check_batch(a_ms2: &[f64], n_samples: usize) -> Result<usize> {
    if n_samples == 0 || a_ms2.len() % n_samples != 0 {
        return Err(Error::parameter(
            "a",
            format!("{} values in rows of {n_samples}", a_ms2.len()),
            "a non-empty 2-D array (signals × samples)",
        ));
    }
    if let Some(i) = a_ms2.iter().position(|v| !v.is_finite()) {
        return Err(Error::parameter(format!("a[{}, {}]", i / n_samples, i % n_samples), a_ms2[i], "finite (no NaN or inf samples)"));
    }
    Ok(a_ms2.len() / n_samples)
}

/// Figures of many records at once (rows of a row-major array), in parallel
/// over rows; each row is independent, so the result does not depend on the
/// number of threads.
pub fn evaluate_batch(a_ms2: &[f64], n_samples: usize, design: &DigitalWeighting, integration_time_s: f64) -> Result<Vec<ComfortFigures>> {
    use rayon::prelude::*;
    check_batch(a_ms2, n_samples)?;
    // Validate the parameters once, before spawning work.
    let template = ComfortMeter::from_design(design.clone(), integration_time_s)?;
    a_ms2
        .par_chunks(n_samples)
        .map(|row| {
            let mut m = template.clone();
            m.push(row)?;
            m.figures()
        })
        .collect()
}

/// Weight many records at once by `design` (rows of a row-major array).
pub fn frequency_weighted_batch(a_ms2: &[f64], n_samples: usize, design: &DigitalWeighting) -> Result<Vec<f64>> {
    use rayon::prelude::*;
    check_batch(a_ms2, n_samples)?;
    let template = WeightingFilter::from_design(design.clone());
    let mut out = a_ms2.to_vec();
    out.par_chunks_mut(n_samples).for_each(|row| template.clone().process_mut(row));
    Ok(out)
}
