//! Validated parameter structs for design stages (`stages/pb.toml`, `stages/bbd.toml`).
//!
//! Parsed with `deny_unknown_fields`; `validate` names the offending key
//! (`factors[1].X5.low/high: low must be < high, got [0.02, 0.001]`).

use crate::doe::coding::Factors;
use crate::doe::plackett_burman::SUPPORTED_RUNS;
use crate::error::{FieldError, Validate};
use serde::{Deserialize, Serialize};

/// A Plackett–Burman screening design: run count and the factors (the remaining columns are dummies).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlackettBurmanParams {
    /// Number of runs N ∈ {8, 12, 16, 20, 24}.
    pub runs: usize,
    /// Factors assigned to the first columns, in order; needs at most N − 1 (paper: 8 of 11).
    pub factors: Factors,
}

impl Validate for PlackettBurmanParams {
    fn validate(&self) -> Result<(), FieldError> {
        if !SUPPORTED_RUNS.contains(&self.runs) {
            return Err(FieldError::new("runs", format!("must be one of {SUPPORTED_RUNS:?}, got {}", self.runs)));
        }
        self.factors.validate()?;
        if self.factors.0.len() > self.runs - 1 {
            return Err(FieldError::new(
                "factors",
                format!(
                    "at most {} factors fit a {}-run design, got {}",
                    self.runs - 1,
                    self.runs,
                    self.factors.0.len()
                ),
            ));
        }
        Ok(())
    }
}

/// A Box–Behnken design: 3–5 factors and the number of centre runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxBehnkenParams {
    /// The factors (3, 4 or 5).
    pub factors: Factors,
    /// Centre runs (paper: 5, implied by Table 9's residual df; at least 1 for a full quadratic).
    pub centre_points: usize,
}

impl Validate for BoxBehnkenParams {
    fn validate(&self) -> Result<(), FieldError> {
        self.factors.validate()?;
        if !(3..=5).contains(&self.factors.0.len()) {
            return Err(FieldError::new(
                "factors",
                format!("a Box–Behnken design needs 3, 4 or 5 factors, got {}", self.factors.0.len()),
            ));
        }
        if !(1..=20).contains(&self.centre_points) {
            return Err(FieldError::new("centre_points", format!("must be in [1, 20], got {}", self.centre_points)));
        }
        Ok(())
    }
}
