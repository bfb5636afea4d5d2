//! Factor ranges and the coding of Eq. 23: `X = (x - x0) / Δx`, with `x0` the centre of the
//! range and `Δx` its half-width, so `low ↦ -1`, `high ↦ +1`.

use crate::error::{check_range_order, FieldError, Validate};
use serde::{Deserialize, Serialize};

/// One factor of a design: its name and actual-unit range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FactorRange {
    /// Factor name (`X0`, `rolling_friction_peek_peek`, …).
    pub name: String,
    /// Actual value at coded −1.
    pub low: f64,
    /// Actual value at coded +1 (must exceed `low`).
    pub high: f64,
}

impl FactorRange {
    /// A factor `name` over `[low, high]`.
    pub fn new(name: impl Into<String>, low: f64, high: f64) -> Self {
        Self { name: name.into(), low, high }
    }

    /// Centre `x0 = (low + high) / 2`.
    pub fn centre(&self) -> f64 {
        0.5 * (self.low + self.high)
    }

    /// Step `Δx = (high - low) / 2`.
    pub fn step(&self) -> f64 {
        0.5 * (self.high - self.low)
    }

    /// Coded value of an actual value (Eq. 23).
    pub fn to_coded(&self, x: f64) -> f64 {
        (x - self.centre()) / self.step()
    }

    /// Actual value of a coded value (inverse of Eq. 23).
    pub fn to_actual(&self, c: f64) -> f64 {
        self.centre() + c * self.step()
    }
}

impl Validate for FactorRange {
    fn validate(&self) -> Result<(), FieldError> {
        if self.name.trim().is_empty() {
            return Err(FieldError::new("name", "must not be empty"));
        }
        check_range_order(&self.name, self.low, self.high)
            .map_err(|e| FieldError::new(format!("{}.low/high", self.name), e.message))
    }
}

/// An ordered list of factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Factors(pub Vec<FactorRange>);

impl Factors {
    /// Names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.0.iter().map(|f| f.name.as_str()).collect()
    }

    /// Code one point (actual → coded).
    pub fn to_coded(&self, x: &[f64]) -> Vec<f64> {
        self.0.iter().zip(x).map(|(f, &v)| f.to_coded(v)).collect()
    }

    /// Decode one point (coded → actual).
    pub fn to_actual(&self, c: &[f64]) -> Vec<f64> {
        self.0.iter().zip(c).map(|(f, &v)| f.to_actual(v)).collect()
    }
}

impl Validate for Factors {
    fn validate(&self) -> Result<(), FieldError> {
        if self.0.is_empty() {
            return Err(FieldError::new("factors", "needs at least one factor"));
        }
        for (i, f) in self.0.iter().enumerate() {
            f.validate().map_err(|e| e.within(&format!("factors[{i}]")))?;
            if self.0[..i].iter().any(|g| g.name == f.name) {
                return Err(FieldError::new(
                    format!("factors[{i}].name"),
                    format!("duplicate factor name `{}`", f.name),
                ));
            }
        }
        Ok(())
    }
}
