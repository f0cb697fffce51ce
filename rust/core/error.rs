//! One error type for the whole core.
//!
//! Every user-reachable failure is a variant with structured fields, so the
//! binding layer can map it to a precise Python exception (`ParameterError`
//! carries `.parameter`, `.value`, `.allowed`).

/// Errors raised by the core. Never a panic on a user-reachable path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside its allowed range.
    #[error("invalid parameter `{parameter}` = {value}: must be {allowed}")]
    Parameter {
        /// Dotted path of the parameter, e.g. `tire_front.k_n_per_m`.
        parameter: String,
        /// The offending value, as text.
        value: String,
        /// The allowed range, in words.
        allowed: String,
    },
    /// The requested step is outside RK4's stability region for the model's
    /// stiffest linearised mode.
    #[error(
        "invalid parameter `dt_s` = {dt_s}: RK4 is unstable for the model's stiffest mode \
         ({mode_hz:.1} Hz, stability limit dt_s < {dt_max_s:.3e} s); use dt_s <= {dt_suggest_s:.3e}"
    )]
    UnstableStep {
        /// Requested step, s.
        dt_s: f64,
        /// Largest stable step, s.
        dt_max_s: f64,
        /// Natural frequency of the limiting mode, Hz.
        mode_hz: f64,
        /// A step with a safety margin, s.
        dt_suggest_s: f64,
    },
    /// The road does not cover a position the run needs.
    #[error("road does not cover x = {x_m} m needed by the run (it covers [{x_min_m}, {x_max_m}] m)")]
    RoadCoverage {
        /// Position needed, m.
        x_m: f64,
        /// First covered position, m.
        x_min_m: f64,
        /// Last covered position, m.
        x_max_m: f64,
    },
    /// The static-equilibrium solve did not converge.
    #[error("static equilibrium not found: {reason}")]
    Equilibrium {
        /// Why.
        reason: String,
    },
    /// The integration produced a non-finite state.
    #[error("integration failed at t = {t_s} s: {reason}")]
    Integration {
        /// Time of failure, s.
        t_s: f64,
        /// Why.
        reason: String,
    },
    /// A numerical operation the model needs failed: a singular or indefinite
    /// matrix, a dynamic stiffness that cannot be inverted at a frequency.
    #[error("numerical failure: {what}")]
    Numerical {
        /// What failed, in words.
        what: String,
    },
    /// The caller asked the computation to stop (Ctrl-C between chunks).
    #[error("interrupted")]
    Interrupted,
    /// A caller-supplied callback (progress reporting) failed; the computation stopped.
    #[error("callback failed: {reason}")]
    Callback {
        /// The callback's own error, as text.
        reason: String,
    },
    /// A system resource could not be had (a thread pool of the requested size).
    #[error("resource unavailable: {what}")]
    Resource {
        /// What could not be had, and why.
        what: String,
    },
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::Numerical`].
    pub fn numerical(what: impl Into<String>) -> Self {
        Error::Numerical { what: what.into() }
    }

    /// Shorthand for [`Error::Parameter`].
    pub fn parameter(parameter: impl Into<String>, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        Error::Parameter { parameter: parameter.into(), value: value.to_string(), allowed: allowed.into() }
    }
}

/// Check that `value` is finite and strictly positive.
pub fn require_positive(parameter: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::parameter(parameter, value, "finite and > 0"))
    }
}

/// Check that `value` is finite and non-negative.
pub fn require_non_negative(parameter: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::parameter(parameter, value, "finite and >= 0"))
    }
}

/// Check that `value` is finite.
pub fn require_finite(parameter: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::parameter(parameter, value, "finite"))
    }
}
