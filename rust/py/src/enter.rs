//! The one way into long core computations: with the GIL released and
//! panics caught, so a bug surfaces as `EscooterError`, never as
//! `PanicException` (a `BaseException` that `except Exception` misses).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, PoisonError};

use pyo3::prelude::*;

use crate::errors::{BindingError, EscooterError};

/// A Python error raised while the core ran (in a progress callback, or
/// Ctrl-C seen by `check_signals` between chunks). The core only learns that
/// it must stop ([`escooter::Error::Callback`], [`escooter::Error::Interrupted`]);
/// the Python error itself is kept here and raised as it is once the core has
/// returned, so a failing callback surfaces as its own exception.
#[derive(Default)]
pub struct PendingPyErr(Mutex<Option<PyErr>>);

impl PendingPyErr {
    /// Keep `e` (the first one wins: it is what stopped the computation).
    pub fn keep(&self, e: PyErr) {
        let mut slot = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        if slot.is_none() {
            *slot = Some(e);
        }
    }

    fn take(&self) -> Option<PyErr> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner).take()
    }
}

/// [`run_detached`] for work that calls back into Python: an error kept in
/// `pending` takes precedence over the core error it caused.
pub fn run_detached_with<T, F>(py: Python<'_>, pending: &PendingPyErr, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> escooter::Result<T> + Send,
{
    run_detached(py, work).map_err(|e| pending.take().unwrap_or(e))
}

/// Run `work` detached from the interpreter; map core errors and panics.
pub fn run_detached<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> escooter::Result<T> + Send,
{
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(work)));
    match outcome {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(e)) => Err(BindingError(e).into()),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            Err(EscooterError::new_err(format!("internal error in the Rust core ({what}); please report it")))
        }
    }
}
