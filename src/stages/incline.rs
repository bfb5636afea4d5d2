//! `incline` stage: Table 4 mu: mu = tan(mean tilt) and a DEM tilting-plane check.

use crate::error::InputError;
use crate::pipeline::{Params, Stage, StageContext};

/// Table 4 mu: mu = tan(mean tilt) and a DEM tilting-plane check.
pub struct Incline;

impl Stage for Incline {
    fn name(&self) -> &'static str {
        "incline"
    }

    fn code_deps(&self) -> &'static [&'static str] {
        &["stages/incline.rs"]
    }

    fn check(&self, _params: &Params) -> Result<(), InputError> {
        Ok(())
    }

    fn run(&self, _ctx: &StageContext) -> anyhow::Result<()> {
        anyhow::bail!("stage `incline` is not implemented yet")
    }
}
