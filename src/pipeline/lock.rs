//! The writer lock `results/.lock`: one `repro` at a time builds, cleans or
//! rewrites views. A kernel file lock (released when the process dies), so a
//! crash never leaves a stale lock behind.

use std::fs::{File, TryLockError};
use std::path::Path;

/// The lock is held by another process and the caller asked not to wait
/// (`--no-wait`). The binary exits with status 3.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LockBusy {
    /// The lock file.
    pub path: String,
}

impl std::fmt::Display for LockBusy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "another repro holds {}; retry later or drop --no-wait to wait for it", self.path)
    }
}

impl std::error::Error for LockBusy {}

/// A held lock; released on drop.
#[derive(Debug)]
pub struct ResultsLock {
    _file: File,
}

impl ResultsLock {
    /// Take the lock on `results/.lock`, creating `results/`. When another
    /// process holds it: wait, printing one line on stderr (even with
    /// `--quiet`: a silent hang would look like a bug), or, with
    /// `wait == false`, fail with [`LockBusy`].
    pub fn acquire(results: &Path, wait: bool) -> anyhow::Result<Self> {
        std::fs::create_dir_all(results)?;
        let path = results.join(".lock");
        let file = File::options().read(true).write(true).create(true).truncate(false).open(&path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                if !wait {
                    return Err(LockBusy { path: "results/.lock".into() }.into());
                }
                eprintln!("waiting for another repro holding results/.lock");
                file.lock()?;
            }
            Err(TryLockError::Error(e)) => return Err(e.into()),
        }
        Ok(Self { _file: file })
    }
}
