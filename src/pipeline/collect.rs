//! Collecting the records stages leave in their outputs: `verify.json`
//! (for `repro verify`) and `audit.json` (for `repro audit`).

use crate::pipeline::executor::{Pipeline, RunReport};
use crate::pipeline::records::{AuditRecord, VerifyRecord};
use anyhow::Context;
use std::path::Path;

/// File a stage writes its paper-vs-reproduced records to.
pub const VERIFY_FILE: &str = "verify.json";
/// File the audit stage writes its records to.
pub const AUDIT_FILE: &str = "audit.json";

fn read_list<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<Vec<T>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{} is not a valid record list", path.display()))
}

impl Pipeline {
    /// `(stage, records)` from the `verify.json` of every stage, in run order.
    /// With a run report, only stages that are fresh or were built in that
    /// run are read (their current builds); without one, whatever the views
    /// show (possibly stale builds: `repro verify --no-build`).
    pub fn verify_records(&self, report: Option<&RunReport>) -> anyhow::Result<Vec<(String, Vec<VerifyRecord>)>> {
        let mut out = Vec::new();
        for name in &self.order {
            let dir = match report {
                Some(r) => match r.key(name) {
                    Some(k) => self.store.entry_dir(k),
                    None => continue,
                },
                None => match self.view_dir(name) {
                    Some(d) => d,
                    None => continue,
                },
            };
            let p = dir.join(VERIFY_FILE);
            if p.is_file() {
                let recs = read_list(&p).with_context(|| format!("stage `{name}`"))?;
                out.push((name.clone(), recs));
            }
        }
        Ok(out)
    }

    /// The records of `audit.json` in the current build of stage `stage`.
    pub fn audit_records(&self, stage: &str, report: &RunReport) -> anyhow::Result<Vec<AuditRecord>> {
        let key = report.key(stage).with_context(|| format!("stage `{stage}` has no current build"))?;
        read_list(&self.store.entry_dir(key).join(AUDIT_FILE)).with_context(|| format!("stage `{stage}`"))
    }
}
