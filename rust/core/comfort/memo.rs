//! A memo of weighting designs that its owner keeps and passes on.
//!
//! [`design`] is deterministic and far dearer than filtering a record, so a
//! caller that weights many records at one rate (the Python binding, a study)
//! designs each (weighting, fs) once through a [`DesignMemo`] it owns. The
//! core itself keeps no memo: what a call returns depends on its arguments only.

use std::collections::HashMap;
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::comfort::design::{check_fs, design, DigitalWeighting};
use crate::comfort::weighting::Weighting;
use crate::error::Result;

/// Designs kept per (weighting, fs), shared by reference between threads.
///
/// ```
/// use escooter::comfort::{design, DesignMemo, Weighting};
/// let memo = DesignMemo::default();
/// let a = memo.get_or_design(Weighting::Wk, 250.0)?;
/// let b = memo.get_or_design(Weighting::Wk, 250.0)?;
/// assert_eq!((a, memo.n_designed()), (b, 1));
/// # Ok::<(), escooter::Error>(())
/// ```
#[derive(Debug, Default)]
pub struct DesignMemo {
    kept: Mutex<Kept>,
}

#[derive(Debug, Default)]
struct Kept {
    designs: HashMap<(Weighting, u64), DigitalWeighting>,
    n_designed: usize,
}

impl DesignMemo {
    /// The design of `weighting` at `fs_hz`: the kept one, or a fresh [`design`]
    /// that is then kept. A rate [`design`] refuses is refused and nothing is kept.
    pub fn get_or_design(&self, weighting: Weighting, fs_hz: f64) -> Result<DigitalWeighting> {
        check_fs(weighting, fs_hz)?;
        let key = (weighting, fs_hz.to_bits());
        if let Some(d) = self.lock().designs.get(&key) {
            return Ok(d.clone());
        }
        // Designed outside the lock, so designs of other rates go on in parallel; two
        // threads asking for the same new key may both design it (the same value).
        let d = design(weighting, fs_hz)?;
        let mut kept = self.lock();
        kept.n_designed += 1;
        Ok(kept.designs.entry(key).or_insert(d).clone())
    }

    /// Designs kept.
    #[must_use]
    pub fn len(&self) -> usize {
        self.lock().designs.len()
    }

    /// Whether none is kept yet.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How many designs this memo has run (a get of a kept design runs none).
    #[must_use]
    pub fn n_designed(&self) -> usize {
        self.lock().n_designed
    }

    // A poisoned lock only means another thread panicked before or after
    // inserting a finished design: the map is whole either way.
    fn lock(&self) -> MutexGuard<'_, Kept> {
        self.kept.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unwrap<T>(r: Result<T>) -> T {
        r.unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn a_kept_design_is_bit_identical_to_a_fresh_one() {
        let memo = DesignMemo::default();
        for (w, fs) in [(Weighting::Wk, 200.0), (Weighting::Wd, 1000.0), (Weighting::Wb, 250.0)] {
            let fresh = unwrap(design(w, fs));
            let first = unwrap(memo.get_or_design(w, fs));
            let again = unwrap(memo.get_or_design(w, fs));
            for d in [&first, &again] {
                let bits = |x: &DigitalWeighting| x.sos_rows().iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(d), bits(&fresh), "{w} at {fs} Hz");
                assert_eq!((d.method, d.band_error.to_bits()), (fresh.method, fresh.band_error.to_bits()));
            }
        }
    }

    #[test]
    fn a_second_get_does_not_design_again() {
        let memo = DesignMemo::default();
        assert!(memo.is_empty());
        let _ = unwrap(memo.get_or_design(Weighting::Wk, 200.0));
        let _ = unwrap(memo.get_or_design(Weighting::Wk, 200.0));
        assert_eq!((memo.len(), memo.n_designed()), (1, 1));
        // Another rate or another weighting is another design.
        let _ = unwrap(memo.get_or_design(Weighting::Wk, 400.0));
        let _ = unwrap(memo.get_or_design(Weighting::Wd, 200.0));
        let _ = unwrap(memo.get_or_design(Weighting::Wk, 200.0));
        assert_eq!((memo.len(), memo.n_designed()), (3, 3));
    }

    #[test]
    fn a_refused_rate_is_refused_and_not_kept() {
        let memo = DesignMemo::default();
        assert!(memo.get_or_design(Weighting::Wd, 199.0).is_err());
        assert_eq!((memo.len(), memo.n_designed()), (0, 0));
    }
}
