//! `restitution` stage: Table 4 e, Fig. 6: axisymmetric explicit FEM drop test.

use crate::error::InputError;
use crate::pipeline::{Params, Stage, StageContext};

/// Table 4 e, Fig. 6: axisymmetric explicit FEM drop test.
pub struct Restitution;

impl Stage for Restitution {
    fn name(&self) -> &'static str {
        "restitution"
    }

    fn code_deps(&self) -> &'static [&'static str] {
        &["stages/restitution.rs"]
    }

    fn check(&self, _params: &Params) -> Result<(), InputError> {
        Ok(())
    }

    fn run(&self, _ctx: &StageContext) -> anyhow::Result<()> {
        anyhow::bail!("stage `restitution` is not implemented yet")
    }
}
