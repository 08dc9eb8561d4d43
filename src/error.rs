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

/// The rule a name given twice in one JSON object breaks. A deserializer that refuses a repeated
/// key says `"<name>" is given twice`, so that the API can answer it as the invalid field
/// `<path>.<name>` (a rule of the content, 422) rather than as malformed JSON (400).
pub const GIVEN_TWICE: &str = "is given twice";

/// The name a deserializer's message says is given twice, if it says so.
pub fn repeated_key(message: &str) -> Option<&str> {
    let rest = message.strip_prefix('"')?;
    let (name, after) = rest.split_once('"')?;
    after.trim_start().starts_with(GIVEN_TWICE).then_some(name)
}

/// A number as a message shows it: as written for everyday magnitudes, in scientific notation for
/// the extreme ones (`1e308`, `5e-324`), which Rust's plain `{}` would spell out in hundreds of digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shown(pub f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v.is_finite() && v != 0.0 && !(1e-4..1e9).contains(&v.abs()) { write!(f, "{v:e}") } else { write!(f, "{v}") }
    }
}

#[cfg(test)]
mod tests {
    use super::Shown;

    #[test]
    fn extreme_numbers_are_shown_short() {
        assert_eq!(Shown(1e308).to_string(), "1e308");
        assert_eq!(Shown(5e-324).to_string(), "5e-324");
        assert_eq!(Shown(13_700.5).to_string(), "13700.5");
        assert_eq!(Shown(-1.0).to_string(), "-1");
        assert_eq!(Shown(0.0).to_string(), "0");
        assert_eq!(Shown(f64::NAN).to_string(), "NaN");
        assert_eq!(Shown(f64::INFINITY).to_string(), "inf");
    }
}
