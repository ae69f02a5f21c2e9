//! Errors from building a baseline controller. Construction fails with one of these; a
//! control step never does.

use core::fmt;

use mre_model::{real::to_f64, ModelError, Real};

/// What went wrong while building a baseline controller.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum BaselineError {
    /// The isolator, building or sampling period was rejected by the model.
    Model(ModelError),
    /// A setting is out of its range.
    Setting {
        /// Controller name (e.g. `"on-off"`).
        controller: &'static str,
        /// Field name as written in the TOML config.
        field: &'static str,
        /// What the value must satisfy.
        reason: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An iterative solver stopped before its tolerance.
    NotConverged {
        /// Which equation (e.g. `"discrete algebraic Riccati equation"`).
        what: &'static str,
        /// Iterations (doublings) made.
        iterations: u32,
        /// Relative residual reached.
        residual: f64,
    },
    /// A matrix that had to be inverted is singular (or not finite).
    Singular {
        /// Which matrix.
        what: &'static str,
    },
    /// A design gave an unstable (or not asymptotically stable) system.
    Unstable {
        /// Which system.
        what: &'static str,
        /// Spectral radius (discrete) or an upper bound of it.
        spectral_radius: f64,
    },
    /// No controller of that name in [`NAMES`](super::NAMES).
    UnknownController,
}

impl BaselineError {
    pub(crate) fn setting<T: Real>(
        controller: &'static str,
        field: &'static str,
        reason: &'static str,
        value: T,
    ) -> Self {
        BaselineError::Setting {
            controller,
            field,
            reason,
            value: to_f64(value),
        }
    }
}

impl From<ModelError> for BaselineError {
    fn from(e: ModelError) -> Self {
        BaselineError::Model(e)
    }
}

impl fmt::Display for BaselineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            BaselineError::Model(e) => write!(f, "model: {e}"),
            BaselineError::Setting {
                controller,
                field,
                reason,
                value,
            } => write!(f, "controller `{controller}`: setting `{field}` {reason}, got {value}"),
            BaselineError::NotConverged {
                what,
                iterations,
                residual,
            } => write!(
                f,
                "{what} did not converge after {iterations} iterations (relative residual {residual:e})"
            ),
            BaselineError::Singular { what } => write!(f, "{what} is singular or not finite"),
            BaselineError::Unstable {
                what,
                spectral_radius,
            } => write!(f, "{what} is not stable (spectral radius {spectral_radius})"),
            BaselineError::UnknownController => {
                write!(f, "unknown baseline controller name (known:")?;
                for n in super::NAMES {
                    write!(f, " {n}")?;
                }
                write!(f, ")")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for BaselineError {}
