//! The error type of afford-core.

use thiserror::Error;

/// Everything afford-core can refuse. Each variant names the offending input so that the
/// Python layer can raise a `ValueError` a user can act on.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// A numeric parameter is NaN, infinite or outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name as the user spells it (e.g. `"radius"`, `"objects[3].x"`).
        name: String,
        /// The value that was given, formatted.
        value: String,
        /// What the value should have been.
        reason: String,
    },
    /// Two scene objects interpenetrate.
    #[error("objects[{first}] and objects[{second}] overlap")]
    Overlap {
        /// Index of the first object.
        first: usize,
        /// Index of the second object.
        second: usize,
    },
    /// An array has the wrong length or shape.
    #[error("{name} has shape {got}, expected {expected}")]
    Shape {
        /// The array's name.
        name: String,
        /// The shape that was given.
        got: String,
        /// The shape that was expected.
        expected: String,
    },
    /// A scene or image file could not be parsed.
    #[error("could not parse {what}: {message}")]
    Parse {
        /// What was being parsed.
        what: String,
        /// The parser's message.
        message: String,
    },
    /// A long call stopped early because its caller set the cancel flag (e.g. on Ctrl-C).
    #[error("cancelled before it finished")]
    Cancelled,
}

impl CoreError {
    /// Shorthand for [`CoreError::InvalidParameter`].
    pub fn invalid(name: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        CoreError::InvalidParameter { name: name.into(), value: value.to_string(), reason: reason.into() }
    }
}

/// Checks that `value` is finite, naming it in the error.
pub(crate) fn finite(name: &str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::invalid(name, value, "must be finite"))
    }
}

/// Checks that `value` is finite and in `(0, max]`, naming it in the error.
pub(crate) fn positive_at_most(name: &str, value: f64, max: f64) -> Result<f64, CoreError> {
    finite(name, value)?;
    if value > 0.0 && value <= max {
        Ok(value)
    } else {
        Err(CoreError::invalid(name, value, format!("must be in (0, {max}]")))
    }
}
