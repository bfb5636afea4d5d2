//! A stage's code version, derived from the source files it is built from.
//!
//! `build.rs` hashes every file under `src/`; a stage lists the files and
//! directories it depends on ([`crate::pipeline::Stage::code_deps`]), and its
//! code version is the SHA-256 of the matching (path, hash) pairs. Editing any
//! of those files changes the version and so the stage's cache key, without
//! anyone bumping a number.

use sha2::{Digest, Sha256};

include!(concat!(env!("OUT_DIR"), "/source_hashes.rs"));

/// Whether `path` (relative to `src/`) is selected by `dep`: an exact file
/// (`stages/psd.rs`) or a directory prefix (`dem`, `dem/`).
fn matches(path: &str, dep: &str) -> bool {
    let dep = dep.trim_end_matches('/');
    path == dep || path.starts_with(&format!("{dep}/"))
}

/// SHA-256 (hex) over the sorted (path, content hash) pairs selected by `deps`.
///
/// Panics if a dependency matches no source file: a typo there would silently
/// freeze a stage's cache key. [`try_code_version`] returns that as an error.
pub fn code_version(deps: &[&str]) -> String {
    try_code_version(deps).unwrap_or_else(|e| panic!("{e}"))
}

/// Like [`code_version`], but a dependency that matches no source file is an
/// error naming it instead of a panic.
pub fn try_code_version(deps: &[&str]) -> Result<String, String> {
    let mut h = Sha256::new();
    for dep in deps {
        let hit = SOURCE_HASHES.iter().any(|(path, _)| matches(path, dep));
        if !hit {
            return Err(format!("code dependency `{dep}` matches no file under src/"));
        }
    }
    for (path, hash) in SOURCE_HASHES {
        if deps.iter().any(|d| matches(path, d)) {
            h.update(path.as_bytes());
            h.update([0]);
            h.update(hash.as_bytes());
            h.update([0]);
        }
    }
    Ok(hex::encode(h.finalize()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selects_files_and_directories() {
        assert!(matches("dem/contact.rs", "dem"));
        assert!(matches("dem/contact.rs", "dem/"));
        assert!(!matches("demo.rs", "dem"));
        assert!(matches("stages/psd.rs", "stages/psd.rs"));
    }

    #[test]
    fn differs_between_dependency_sets() {
        assert_ne!(code_version(&["error.rs"]), code_version(&["error.rs", "pipeline"]));
        assert_eq!(code_version(&["error.rs"]), code_version(&["error.rs"]));
        assert!(try_code_version(&["no/such/file.rs"]).is_err());
    }
}
