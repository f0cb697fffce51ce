//! Mapping of core errors to the Python hierarchy of `escooter_rs.errors`.

use pyo3::import_exception;
use pyo3::prelude::*;

import_exception!(escooter_rs.errors, EscooterError);
import_exception!(escooter_rs.errors, ParameterError);
import_exception!(escooter_rs.errors, IntegrationError);

/// Newtype so core errors convert into `PyErr` (orphan rule).
pub struct BindingError(pub escooter::Error);

impl From<escooter::Error> for BindingError {
    fn from(e: escooter::Error) -> Self {
        Self(e)
    }
}

impl From<BindingError> for PyErr {
    fn from(e: BindingError) -> Self {
        let message = e.0.to_string();
        match e.0 {
            escooter::Error::Parameter { parameter, value, allowed } => ParameterError::new_err((message, parameter, value, allowed)),
            escooter::Error::UnstableStep { dt_s, dt_suggest_s, .. } => {
                ParameterError::new_err((message, "dt_s".to_string(), dt_s.to_string(), format!("<= {dt_suggest_s:.3e}")))
            }
            escooter::Error::RoadCoverage { x_m, x_min_m, x_max_m } => {
                ParameterError::new_err((message, "road".to_string(), x_m.to_string(), format!("covered x in [{x_min_m}, {x_max_m}] m")))
            }
            escooter::Error::Integration { t_s, .. } => IntegrationError::new_err((message, t_s)),
            escooter::Error::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err(message),
            _ => EscooterError::new_err(message),
        }
    }
}
