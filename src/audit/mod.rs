//! The paper checked against itself: every derived number recomputed from the inputs it prints.
//!
//! [`run`] takes the transcribed tables ([`inputs::PaperInputs`]) and returns one
//! [`AuditRecord`] per check plus recomputed tables; it knows nothing of the pipeline (the
//! `audit` stage loads the tables and writes the files). Where the paper's numbers cannot be
//! reproduced as printed, hypotheses are tested by refitting (see [`response_surface`]).
//!
//! - [`measurements`]: Tables 4, 5, 11, 12, 13.
//! - [`screening`]: Tables 6, 7.
//! - [`response_surface`]: Tables 8, 9, 10, Eqs. 25, 26.
//! - [`rayleigh`]: Eq. 21.

pub mod compare;
pub mod inputs;
pub mod measurements;
pub mod params;
pub mod printed;
pub mod rayleigh;
pub mod report;
pub mod response_surface;
pub mod screening;

pub use inputs::PaperInputs;
pub use params::AuditParams;

use crate::pipeline::records::AuditRecord;
use crate::stats::anova::Anova;

/// Everything the audit produces.
pub struct AuditOutput {
    /// One record per check, in paper order.
    pub records: Vec<AuditRecord>,
    /// Recomputed Table 7 (main-effect ANOVA of Table 6).
    pub table7: Anova,
    /// Recomputed Table 9 under the primary hypothesis.
    pub table9: Anova,
    /// Table 9's model under the alternative readings of Table 8.
    pub table9_alternatives: Vec<(String, Anova)>,
    /// Eq. 25/26 comparison rows: term, Eq. 26 printed, Eq. 26 recomputed, Eq. 25 printed,
    /// Eq. 25 from the fit, Eq. 25 from the printed Eq. 26.
    pub equations: Vec<(String, f64, f64, f64, f64, f64)>,
}

/// Run every check.
pub fn run(inp: &PaperInputs, p: &AuditParams) -> anyhow::Result<AuditOutput> {
    let mut records = Vec::new();
    records.extend(measurements::table4(inp, p));
    records.extend(measurements::table5(inp, p));
    records.extend(screening::table6(inp)?);
    let (t7, table7) = screening::table7(inp, p)?;
    records.extend(t7);
    let rsm = response_surface::audit(inp, p)?;
    records.extend(rsm.records);
    records.extend(measurements::tables11_12(inp, p)?);
    records.extend(measurements::table13(inp, p)?);
    records.extend(rayleigh::eq21(inp, p)?);
    Ok(AuditOutput {
        records,
        table7,
        table9: rsm.primary,
        table9_alternatives: rsm.alternatives,
        equations: rsm.equations,
    })
}
