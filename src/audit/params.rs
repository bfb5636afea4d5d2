//! Parameters of the audit (`stages/audit.toml`).

use crate::error::{check_closed, check_positive, FieldError, Validate};
use serde::{Deserialize, Serialize};

/// Knobs of the audit. Every field has a default; see `stages/audit.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuditParams {
    /// Significance level for "significant" remarks and backward elimination (paper: 0.05).
    pub alpha: f64,
    /// A recomputed value agrees when within `ulp_slack` × half a unit of the last printed
    /// digit (plus the propagated rounding of the printed inputs, where applicable). 1 = strict.
    pub ulp_slack: f64,
    /// Centre points of the Box–Behnken design under the "17 runs" hypothesis (Design-Expert's
    /// default for 3 factors is 5; Table 9's p-values imply residual df 11 = 17 − 6).
    pub bbd_centre_points: usize,
    /// Backward elimination keeps the model hierarchical (Design-Expert's default).
    pub hierarchy: bool,
}

impl Default for AuditParams {
    fn default() -> Self {
        Self { alpha: 0.05, ulp_slack: 1.0, bbd_centre_points: 5, hierarchy: true }
    }
}

impl Validate for AuditParams {
    fn validate(&self) -> Result<(), FieldError> {
        check_closed("alpha", self.alpha, 1e-6, 0.5)?;
        check_positive("ulp_slack", self.ulp_slack)?;
        check_closed("ulp_slack", self.ulp_slack, 0.0, 100.0)?;
        if !(1..=20).contains(&self.bbd_centre_points) {
            return Err(FieldError::new(
                "bbd_centre_points",
                format!("must be in [1, 20], got {}", self.bbd_centre_points),
            ));
        }
        Ok(())
    }
}
