//! Errors from building a model with bad numbers. A model never panics on them.

use core::fmt;

/// What is wrong with the numbers a model was built from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// A quantity that must be strictly positive is not (e.g. a mass, a stiffness).
    NotPositive {
        /// Which quantity, with its unit, e.g. `"mass of floor 2 (kg)"`.
        what: &'static str,
        /// Index of the element (floor or storey, 1-based), 0 for a scalar.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A quantity that must be non-negative is negative.
    Negative {
        /// Which quantity, with its unit.
        what: &'static str,
        /// Index of the element (1-based), 0 for a scalar.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A quantity is NaN or infinite.
    NotFinite {
        /// Which quantity, with its unit.
        what: &'static str,
        /// Index of the element (1-based), 0 for a scalar.
        index: usize,
    },
    /// The supported weight exceeds what the ball transfer units carry before they retract.
    Overweight {
        /// Supported weight (N).
        weight_n: f64,
        /// Largest weight the units carry (N).
        limit_n: f64,
    },
    /// A const-generic dimension does not fit (e.g. a state size that is not twice the floors).
    Dimension {
        /// What was expected.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Size given.
        got: usize,
    },
    /// A range whose lower end lies above its upper end.
    EmptyRange {
        /// Which range.
        what: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ModelError::NotPositive { what, index, value } if index > 0 => {
                write!(f, "{what} [{index}] must be > 0, got {value}")
            }
            ModelError::NotPositive { what, value, .. } => {
                write!(f, "{what} must be > 0, got {value}")
            }
            ModelError::Negative { what, index, value } if index > 0 => {
                write!(f, "{what} [{index}] must be >= 0, got {value}")
            }
            ModelError::Negative { what, value, .. } => {
                write!(f, "{what} must be >= 0, got {value}")
            }
            ModelError::NotFinite { what, index } if index > 0 => {
                write!(f, "{what} [{index}] must be finite (not NaN or inf)")
            }
            ModelError::NotFinite { what, .. } => {
                write!(f, "{what} must be finite (not NaN or inf)")
            }
            ModelError::Overweight { weight_n, limit_n } => write!(
                f,
                "supported weight {weight_n:.1} N exceeds the ball transfer units' limit of \
                 {limit_n:.1} N (4 x 1880 N): the balls retract"
            ),
            ModelError::Dimension {
                what,
                expected,
                got,
            } => {
                write!(f, "{what}: expected dimension {expected}, got {got}")
            }
            ModelError::EmptyRange { what, lo, hi } => {
                write!(f, "{what}: empty range [{lo}, {hi}]")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ModelError {}

/// Checks that `v` is finite and strictly positive.
pub(crate) fn positive<T: crate::Real>(
    what: &'static str,
    index: usize,
    v: T,
) -> Result<(), ModelError> {
    finite(what, index, v)?;
    if v <= T::zero() {
        return Err(ModelError::NotPositive {
            what,
            index,
            value: crate::real::to_f64(v),
        });
    }
    Ok(())
}

/// Checks that `v` is finite and non-negative.
pub(crate) fn non_negative<T: crate::Real>(
    what: &'static str,
    index: usize,
    v: T,
) -> Result<(), ModelError> {
    finite(what, index, v)?;
    if v < T::zero() {
        return Err(ModelError::Negative {
            what,
            index,
            value: crate::real::to_f64(v),
        });
    }
    Ok(())
}

/// Checks that `v` is finite.
pub(crate) fn finite<T: crate::Real>(
    what: &'static str,
    index: usize,
    v: T,
) -> Result<(), ModelError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::NotFinite { what, index })
    }
}
