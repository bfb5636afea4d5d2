//! Errors shared across the crate.
//!
//! Bad input (a malformed or out-of-range parameter, an unknown stage, a cyclic
//! DAG, a bad scene file) is an [`InputError`]: the binary prints it as one line
//! naming the file, the key and the allowed range, and exits with status 2
//! before anything under `results/` is touched.

use std::fmt;

/// One-line, user-facing description of bad input.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file the bad value came from (e.g. `stages/psd.toml`, `scene.toml`).
    pub file: String,
    /// The offending key, dotted (`material[0].poisson`), or empty when not applicable.
    pub key: String,
    /// What is wrong and what is allowed (`must be in [0, 0.5), got 0.6`).
    pub message: String,
}

impl InputError {
    /// Build an input error for `file`, `key` with a message saying what is allowed.
    pub fn new(file: impl Into<String>, key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { file: file.into(), key: key.into(), message: message.into() }
    }

    /// Attach a file name to a [`FieldError`] produced by a `validate` method.
    pub fn from_field(file: impl Into<String>, e: FieldError) -> Self {
        Self { file: file.into(), key: e.key, message: e.message }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.key, self.message)
        }
    }
}

impl std::error::Error for InputError {}

/// A field-level validation failure, before the file name is known.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    /// Dotted key of the offending value.
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl FieldError {
    /// A failure for `key` with `message`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: key.into(), message: message.into() }
    }

    /// Prefix the key with a parent path (`material[0]` + `poisson`).
    pub fn within(mut self, parent: &str) -> Self {
        self.key = if self.key.is_empty() { parent.to_string() } else { format!("{parent}.{}", self.key) };
        self
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

impl std::error::Error for FieldError {}

/// Types that can check their own values after deserialisation.
pub trait Validate {
    /// Return the first out-of-range value found, if any.
    fn validate(&self) -> Result<(), FieldError>;
}

/// Check `lo <= v <= hi` (closed interval), naming `key` and the range on failure.
pub fn check_closed(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), FieldError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(FieldError::new(key, format!("must be in [{lo}, {hi}], got {v}")))
    }
}

/// Check `v > 0` and finite.
pub fn check_positive(key: &str, v: f64) -> Result<(), FieldError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(key, format!("must be > 0, got {v}")))
    }
}

/// Check `v >= 0` and finite.
pub fn check_non_negative(key: &str, v: f64) -> Result<(), FieldError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(key, format!("must be >= 0, got {v}")))
    }
}

/// Check a Poisson ratio: `-1 < v < 0.5`.
pub fn check_poisson(key: &str, v: f64) -> Result<(), FieldError> {
    if v.is_finite() && v > -1.0 && v < 0.5 {
        Ok(())
    } else {
        Err(FieldError::new(key, format!("must be in (-1, 0.5), got {v}")))
    }
}

/// Check a coefficient of restitution: `0 < e <= 1`.
pub fn check_restitution(key: &str, v: f64) -> Result<(), FieldError> {
    if v.is_finite() && v > 0.0 && v <= 1.0 {
        Ok(())
    } else {
        Err(FieldError::new(key, format!("must be in (0, 1], got {v}")))
    }
}

/// Check `lo < hi` for a factor range.
pub fn check_range_order(key: &str, lo: f64, hi: f64) -> Result<(), FieldError> {
    if lo.is_finite() && hi.is_finite() && lo < hi {
        Ok(())
    } else {
        Err(FieldError::new(key, format!("low must be < high, got [{lo}, {hi}]")))
    }
}
