//! The one validation error of the library: which field broke which rule.

use thiserror::Error;

/// Input rejected where it enters: the JSON path (or CLI flag) of the field and the rule it broke.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field}: {rule}")]
pub struct ValidationError {
    pub field: String,
    pub rule: String,
}

impl ValidationError {
    pub fn new(field: impl Into<String>, rule: impl Into<String>) -> Self {
        Self { field: field.into(), rule: rule.into() }
    }
}

/// `Err(ValidationError)` in one call.
pub fn invalid<T>(field: impl Into<String>, rule: impl Into<String>) -> Result<T, ValidationError> {
    Err(ValidationError::new(field, rule))
}
