//! `psd` stage: Table 3, Fig. 9: fit and sample the PEEK and CF size distributions.

use crate::error::InputError;
use crate::pipeline::{Params, Stage, StageContext};

/// Table 3, Fig. 9: fit and sample the PEEK and CF size distributions.
pub struct Psd;

impl Stage for Psd {
    fn name(&self) -> &'static str {
        "psd"
    }

    fn code_deps(&self) -> &'static [&'static str] {
        &["stages/psd.rs"]
    }

    fn check(&self, _params: &Params) -> Result<(), InputError> {
        Ok(())
    }

    fn run(&self, _ctx: &StageContext) -> anyhow::Result<()> {
        anyhow::bail!("stage `psd` is not implemented yet")
    }
}
