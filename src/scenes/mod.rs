//! DEM scenes: the TOML scene format run by `repro scene` (documented in `docs/scene.md`) and the built-in experiments.

use std::path::Path;

/// Run the scene file `path` and write `particles.csv` and `contacts.csv`
/// (and VTK snapshots) into `out`. Bad input is returned as an
/// [`crate::error::InputError`] inside the `anyhow::Error`.
pub fn run_scene_file(path: &Path, out: &Path, quiet: bool) -> anyhow::Result<()> {
    let _ = (path, out, quiet);
    anyhow::bail!("repro scene: not implemented yet")
}
