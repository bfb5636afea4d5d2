//! Axisymmetric explicit finite-element drop test of a ball on a plate, used to
//! compute restitution coefficients (paper Section 3.1 (5), Eq. 22, Fig. 6).

use std::path::Path;

/// Run the impact file `path` (format in DESIGN.md, "Impact files") and write
/// `history.csv` and `summary.json` into `out`. Bad input is returned as an
/// [`crate::error::InputError`] inside the `anyhow::Error`.
pub fn run_impact_file(path: &Path, out: &Path, quiet: bool) -> anyhow::Result<()> {
    let _ = (path, out, quiet);
    anyhow::bail!("repro impact: not implemented yet")
}
