//! Parameter checks: the error every out-of-range or non-finite parameter is refused
//! with, one line naming the parameter, what it must be and what it was.

use std::fmt;

/// A parameter value that is out of range or not a number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} must be {expected}, got {value}")]
pub struct ParamError {
    /// Which parameter.
    pub name: std::borrow::Cow<'static, str>,
    /// What it must be.
    pub expected: &'static str,
    /// What it was, as text (so NaN prints as NaN).
    pub value: String,
}

impl ParamError {
    pub(crate) fn new(
        name: impl Into<std::borrow::Cow<'static, str>>,
        expected: &'static str,
        value: impl fmt::Display,
    ) -> Self {
        ParamError { name: name.into(), expected, value: value.to_string() }
    }

    /// The same error, its parameter named as part of `whole` ("object 2 material: F0
    /// must be ...").
    pub fn within(self, whole: &str) -> Self {
        ParamError { name: format!("{whole}: {}", self.name).into(), ..self }
    }
}

/// Check that `value` is finite and within `[lo, hi]`.
pub(crate) fn check_range(
    name: &'static str,
    expected: &'static str,
    value: f32,
    lo: f32,
    hi: f32,
) -> Result<f32, ParamError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(ParamError::new(name, expected, value))
    }
}
