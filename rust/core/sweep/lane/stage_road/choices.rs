//! The interpolation choices of the stage-road plans one caller builds,
//! remembered by their exact inputs, so that plans alike choose once.

use std::sync::{Mutex, MutexGuard, PoisonError};

use super::Choice;

/// The inputs of a plan's choice, exactly (bit patterns).
#[derive(Debug, PartialEq, Eq)]
pub(super) struct ChoiceKey {
    omega: Vec<u64>,
    amp: Vec<u64>,
    dx: u64,
    count: usize,
    lead: u64,
}

impl ChoiceKey {
    pub(super) fn new(omega: &[f64], amp: &[f64], dx_m: f64, count: usize, lead: f64) -> Self {
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
        Self { omega: bits(omega), amp: bits(amp), dx: dx_m.to_bits(), count, lead: lead.to_bits() }
    }
}

/// The choices of the plans one caller builds (the latest 32, the oldest
/// forgotten first). Choosing designs filters (tens of ms on a
/// road of a few hundred lines), and every (model, speed) point of a study
/// with the same road lines, step and wheelbase asks for the same choice, so
/// a study owns one of these for as long as it runs
/// ([`crate::sweep::study::run_study`]) and its plans share it; the lock lets
/// them be built on several threads.
#[derive(Debug, Default)]
pub struct StageRoadChoices {
    kept: Mutex<Vec<(ChoiceKey, Choice)>>,
}

impl StageRoadChoices {
    /// Choices kept (the oldest is forgotten first).
    const KEPT: usize = 32;

    /// Choices remembered.
    #[must_use]
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether none is remembered yet.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    // A poisoned lock only means another thread panicked before or after
    // pushing a finished choice: the list is whole either way.
    fn lock(&self) -> MutexGuard<'_, Vec<(ChoiceKey, Choice)>> {
        self.kept.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The choice for `key`, made by `choose` the first time it is asked for.
    pub(super) fn get_or_choose(&self, key: ChoiceKey, choose: impl FnOnce() -> Choice) -> Choice {
        if let Some((_, chosen)) = self.lock().iter().find(|(k, _)| *k == key) {
            return chosen.clone();
        }
        let chosen = choose();
        let mut kept = self.lock();
        if kept.len() >= Self::KEPT {
            kept.remove(0);
        }
        kept.push((key, chosen.clone()));
        chosen
    }
}
