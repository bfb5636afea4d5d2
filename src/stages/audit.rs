//! `audit` stage: The paper's derived numbers recomputed from its own inputs.

use crate::error::InputError;
use crate::pipeline::{Params, Stage, StageContext};

/// The paper's derived numbers recomputed from its own inputs.
pub struct Audit;

impl Stage for Audit {
    fn name(&self) -> &'static str {
        "audit"
    }

    fn code_deps(&self) -> &'static [&'static str] {
        &["stages/audit.rs"]
    }

    fn check(&self, _params: &Params) -> Result<(), InputError> {
        Ok(())
    }

    fn run(&self, _ctx: &StageContext) -> anyhow::Result<()> {
        anyhow::bail!("stage `audit` is not implemented yet")
    }
}
