//! The manifest written beside every stored build (`manifest.json`).

use crate::pipeline::canonical::{hash_file_set, sha256_file};
use crate::pipeline::key::KeyParts;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the manifest inside a store entry.
pub const MANIFEST: &str = "manifest.json";

/// One output file of a build.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputFile {
    /// Path relative to the build directory, `/`-separated.
    pub path: String,
    /// SHA-256 of the contents (hex).
    pub sha256: String,
    /// Size in bytes.
    pub size: u64,
}

/// Provenance of one build: what it was made from and what it holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Stage name.
    pub stage: String,
    /// The cache key (also the store directory name).
    pub key: String,
    /// The parts the key was computed from.
    pub key_parts: KeyParts,
    /// The canonical parameters (for `repro status` to name changed keys).
    pub params: serde_json::Value,
    /// Every output file, sorted by path.
    pub outputs: Vec<OutputFile>,
    /// Hash of the output set ([`hash_file_set`] over `outputs`): what
    /// downstream keys use, so identical bytes give identical downstream keys.
    pub output_set_hash: String,
    /// Wall time of the stage's `run`, seconds.
    pub wall_time_s: f64,
    /// `repro <version>` that made the build.
    pub tool_version: String,
}

/// The tool version recorded in manifests.
pub fn tool_version() -> String {
    format!("repro {}", env!("CARGO_PKG_VERSION"))
}

/// List and hash every regular file under `dir` (except a top-level
/// `manifest.json`), sorted by relative path. Symlinks and other special files
/// are an error: a build must be self-contained.
pub fn scan_outputs(dir: &Path) -> std::io::Result<Vec<OutputFile>> {
    scan(dir, Some(MANIFEST))
}

/// List and hash every regular file under `dir`, skipping a top-level file
/// named `skip`.
fn scan(dir: &Path, skip: Option<&str>) -> std::io::Result<Vec<OutputFile>> {
    fn walk(dir: &Path, rel: &str, skip: Option<&str>, out: &mut Vec<OutputFile>) -> std::io::Result<()> {
        for e in std::fs::read_dir(dir)? {
            let e = e?;
            let name = e.file_name().to_string_lossy().into_owned();
            let r = if rel.is_empty() { name.clone() } else { format!("{rel}/{name}") };
            let ft = e.file_type()?;
            if ft.is_dir() {
                walk(&e.path(), &r, None, out)?;
            } else if ft.is_file() {
                if Some(r.as_str()) == skip {
                    continue;
                }
                let size = e.metadata()?.len();
                out.push(OutputFile { path: r, sha256: sha256_file(&e.path())?, size });
            } else {
                return Err(std::io::Error::other(format!("output `{r}` is not a regular file")));
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, "", skip, &mut out)?;
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

/// The output-set hash of a list of output files.
pub fn output_set_hash(outputs: &[OutputFile]) -> String {
    hash_file_set(outputs.iter().map(|o| (o.path.as_str(), o.sha256.as_str())))
}

/// Hash of a source directory (e.g. `paper_tables/`): sorted relative file
/// names and contents. A missing directory hashes as the empty set.
pub fn directory_hash(dir: &Path) -> std::io::Result<String> {
    if !dir.exists() {
        return Ok(hash_file_set(std::iter::empty()));
    }
    Ok(output_set_hash(&scan(dir, None)?))
}
