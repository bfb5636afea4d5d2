//! Loaders for the paper's tables, transcribed by hand into `paper_tables/`.
//!
//! Every CSV there starts with `#` comment lines saying where in the paper the
//! numbers come from and what is odd in the print; [`read_csv`] skips them.
//! These values are *data*: inputs for the audit and targets for `verify`,
//! never expected outputs embedded in code.

use serde::de::DeserializeOwned;
use std::path::Path;

/// Read every row of a `#`-commented CSV into `T`.
pub fn read_csv<T: DeserializeOwned>(path: &Path) -> anyhow::Result<Vec<T>> {
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for r in rdr.deserialize() {
        rows.push(r.map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?);
    }
    Ok(rows)
}
