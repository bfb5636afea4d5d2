//! Case-level execution: a stage's batch of independent, serialisable jobs.
//!
//! A *case* is one run of a pure, deterministic function ([`CaseKind::run`]) on a
//! serialisable input: for the AOR chain, one DEM angle-of-repose run (the model,
//! the factor values, the seed). A stage hands a batch of cases to the
//! [`CaseRunner`] of its [`crate::pipeline::StageContext`]; the runner's
//! [`CaseExecutor`] runs them locally (rayon across cases, results in input
//! order) or on a Slurm cluster ([`crate::pipeline::slurm`]: one job array per
//! batch), and every result goes into a content-addressed case store:
//!
//! ```text
//! results/.cases/<hash>/input.toml    the case (kind, code version, input), hashed
//! results/.cases/<hash>/result.toml   its result, written to a temporary name and renamed
//! results/.cases/<hash>/error.txt     why its last run failed (removed on success)
//! results/.cases/<hash>/slurm-<job>.log   the Slurm task's output (slurm executor)
//! results/.cases/.batches/<job>/      the sbatch script and the list of its cases
//! ```
//!
//! `<hash>` is the SHA-256 of `input.toml`, which holds the case kind, the code
//! version of the calling stage and the input: a finished case is never recomputed
//! (by either executor), an interrupted run resumes with the cases still missing,
//! and a code change recomputes everything. The executor never enters a stage key
//! and cannot change a result: both executors compute every case from the decoded
//! `input.toml` and return the decoded `result.toml`.
//!
//! Files are TOML because it represents every `f64` exactly (shortest round-trip
//! text, correctly rounded parse) and also NaN and ±∞, which JSON cannot hold (a
//! NaN reads back as NaN, without its sign bit or payload); `tests/cases_store.rs`
//! checks the round trip bit for bit.
//!
//! The physics knows nothing of this: a stage's glue implements [`CaseKind`]
//! for its case type and calls [`CaseRunner::run`] (or [`current`] when it has
//! no context at hand), and the worker verb `repro case run` finds the kind by
//! name in the list the binary registers ([`KindEntry`]).

use crate::pipeline::canonical::sha256_hex;
use crate::pipeline::slurm::SlurmOptions;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// Version of the case-file recipe (bump only if the envelope changes).
pub const CASE_SCHEME: u32 = 1;
/// Directory of the case store inside `results/`.
pub const CASES_DIR: &str = ".cases";
/// The case's input file.
pub const INPUT_FILE: &str = "input.toml";
/// The case's result file.
pub const RESULT_FILE: &str = "result.toml";
/// Why the case's last run failed.
pub const ERROR_FILE: &str = "error.txt";

/// A kind of case: a pure function from a serialisable input to a serialisable output.
///
/// `run` must be deterministic (same input, same bits, whatever the thread
/// count): the store caches its results by the input's hash.
pub trait CaseKind: 'static {
    /// Unique name, stored in `input.toml` and used by `repro case run` to find the kind.
    const NAME: &'static str;
    /// The case's input.
    type Input: Serialize + DeserializeOwned + Sync;
    /// The case's result.
    type Output: Serialize + DeserializeOwned + Send;
    /// Compute one case.
    fn run(input: &Self::Input) -> anyhow::Result<Self::Output>;
}

/// A case kind with its types erased, as the worker verb needs it.
#[derive(Clone, Copy)]
pub struct KindEntry {
    /// [`CaseKind::NAME`].
    pub name: &'static str,
    run: fn(&str) -> anyhow::Result<String>,
}

impl KindEntry {
    /// The entry of kind `K`.
    pub fn of<K: CaseKind>() -> Self {
        Self { name: K::NAME, run: run_erased::<K> }
    }

    /// Run the case whose `input.toml` text is `input`; the text of its `result.toml`.
    pub fn run(&self, input: &str) -> anyhow::Result<String> {
        (self.run)(input)
    }
}

fn run_erased<K: CaseKind>(input: &str) -> anyhow::Result<String> {
    let file: InputFile<K::Input> = decode(input)?;
    anyhow::ensure!(file.kind == K::NAME, "case of kind `{}` given to kind `{}`", file.kind, K::NAME);
    encode(&ResultFile { result: K::run(&file.input)? })
}

/// The envelope of `input.toml`.
#[derive(Serialize, Deserialize)]
struct InputFile<I> {
    scheme: u32,
    kind: String,
    code_version: String,
    input: I,
}

/// The envelope of `result.toml`.
#[derive(Serialize, Deserialize)]
struct ResultFile<O> {
    result: O,
}

/// The head of `input.toml`, read without knowing the input type.
#[derive(Deserialize)]
struct InputHead {
    scheme: u32,
    kind: String,
}

/// Serialise `v` (a struct or map at the top) as TOML: every `f64` exactly.
pub fn encode<T: Serialize>(v: &T) -> anyhow::Result<String> {
    toml::to_string(v).map_err(|e| anyhow::anyhow!("cannot encode a case file: {e}"))
}

/// Parse TOML written by [`encode`].
pub fn decode<T: DeserializeOwned>(text: &str) -> anyhow::Result<T> {
    toml::from_str(text).map_err(|e| anyhow::anyhow!("cannot decode a case file: {}", one_line(&e.to_string())))
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The text of `input.toml` for one case of kind `K` (what its hash is taken of).
pub fn input_text<K: CaseKind>(code_version: &str, input: &K::Input) -> anyhow::Result<String> {
    encode(&InputFile { scheme: CASE_SCHEME, kind: K::NAME.to_string(), code_version: code_version.to_string(), input })
}

/// The content hash of a case: SHA-256 (hex) of its `input.toml` text.
pub fn case_hash(input_text: &str) -> String {
    sha256_hex(input_text.as_bytes())
}

/// The kind named in an `input.toml` text.
pub fn kind_of(input_text: &str) -> anyhow::Result<String> {
    let h: InputHead = decode(input_text)?;
    anyhow::ensure!(h.scheme == CASE_SCHEME, "case scheme {} (this build reads {CASE_SCHEME})", h.scheme);
    Ok(h.kind)
}

/// Handle on the case store `results/.cases/`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaseStore {
    dir: PathBuf,
}

impl CaseStore {
    /// The case store of the `results/` directory `results`.
    pub fn in_results(results: &Path) -> Self {
        Self { dir: results.join(CASES_DIR) }
    }

    /// The case store at `dir` itself.
    pub fn at(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// The store's directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `<store>/<hash>`.
    pub fn case_dir(&self, hash: &str) -> PathBuf {
        self.dir.join(hash)
    }

    /// `<store>/.batches`, where job scripts live.
    pub fn batches_dir(&self) -> PathBuf {
        self.dir.join(".batches")
    }

    /// Write `input.toml` for the case with text `text` (unless already there); its hash.
    pub fn put_input(&self, text: &str) -> anyhow::Result<String> {
        let hash = case_hash(text);
        let dir = self.case_dir(&hash);
        let path = dir.join(INPUT_FILE);
        if std::fs::read_to_string(&path).ok().as_deref() != Some(text) {
            std::fs::create_dir_all(&dir)?;
            write_atomic(&path, text)?;
        }
        Ok(hash)
    }

    /// The text of a case's `input.toml`, checked against its hash.
    pub fn input(&self, hash: &str) -> anyhow::Result<String> {
        let path = self.case_dir(hash).join(INPUT_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        anyhow::ensure!(
            case_hash(&text) == hash,
            "{}: content does not match its hash (edited or truncated); delete the directory to re-create it",
            path.display()
        );
        Ok(text)
    }

    /// The decoded result of a finished case, if its `result.toml` exists and reads.
    pub fn result<O: DeserializeOwned>(&self, hash: &str) -> Option<O> {
        let text = std::fs::read_to_string(self.case_dir(hash).join(RESULT_FILE)).ok()?;
        decode::<ResultFile<O>>(&text).ok().map(|r| r.result)
    }

    /// Whether the case has a `result.toml`.
    pub fn has_result(&self, hash: &str) -> bool {
        self.case_dir(hash).join(RESULT_FILE).is_file()
    }

    /// Store a finished case's result text (temporary name, then rename) and clear its error.
    pub fn put_result(&self, hash: &str, text: &str) -> anyhow::Result<()> {
        let dir = self.case_dir(hash);
        std::fs::create_dir_all(&dir)?;
        write_atomic(&dir.join(RESULT_FILE), text)?;
        let _ = std::fs::remove_file(dir.join(ERROR_FILE));
        Ok(())
    }

    /// Record why a case failed (`error.txt`); it has no result, so it runs again next time.
    pub fn put_error(&self, hash: &str, message: &str) -> anyhow::Result<()> {
        let dir = self.case_dir(hash);
        std::fs::create_dir_all(&dir)?;
        write_atomic(&dir.join(ERROR_FILE), &format!("{message}\n"))
    }

    /// The recorded failure of a case, if any.
    pub fn error(&self, hash: &str) -> Option<String> {
        std::fs::read_to_string(self.case_dir(hash).join(ERROR_FILE)).ok().map(|s| s.trim_end().to_string())
    }

    /// Run the case `hash` in this process with the kind from `kinds` its
    /// `input.toml` names, and store its result (or its error). This is what
    /// the worker verb `repro case run` does on a cluster node.
    pub fn run_one(&self, hash: &str, kinds: &[KindEntry]) -> anyhow::Result<()> {
        let go = || -> anyhow::Result<String> {
            let text = self.input(hash)?;
            let kind = kind_of(&text)?;
            let entry = kinds.iter().find(|k| k.name == kind).ok_or_else(|| {
                let known: Vec<&str> = kinds.iter().map(|k| k.name).collect();
                anyhow::anyhow!("unknown case kind `{kind}`; this build runs: {}", known.join(", "))
            })?;
            catch(|| entry.run(&text))
        };
        match go() {
            Ok(result) => self.put_result(hash, &result),
            Err(e) => {
                let msg = format!("{e:#}");
                let _ = self.put_error(hash, &msg);
                Err(e.context(format!("case {hash}")))
            }
        }
    }
}

/// Run `f`, turning a panic into an error.
fn catch<T>(f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(anyhow::anyhow!("panicked: {msg}"))
        }
    }
}

/// Write `text` to `path` through a temporary file in the same directory and a rename,
/// so that a reader sees the whole file or none.
pub fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("file");
    let host = std::env::var("HOSTNAME").unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{host}.{}.tmp", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// Where a batch of cases runs.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum CaseExecutor {
    /// In this process, rayon across cases (the default).
    #[default]
    Local,
    /// On a Slurm cluster: one `sbatch --array` job per batch of pending cases.
    Slurm(SlurmOptions),
}

impl CaseExecutor {
    /// `local` or `slurm`.
    pub fn name(&self) -> &'static str {
        match self {
            CaseExecutor::Local => "local",
            CaseExecutor::Slurm(_) => "slurm",
        }
    }
}

/// What a stage uses to run its cases: the executor, the case store and the
/// stage's code version (part of every case hash).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseRunner {
    executor: CaseExecutor,
    store: Option<CaseStore>,
    code_version: String,
    quiet: bool,
}

impl Default for CaseRunner {
    fn default() -> Self {
        Self::direct()
    }
}

impl CaseRunner {
    /// Run cases in this process without a store (outside a pipeline run: a
    /// stage called directly by a test or an example). Nothing is cached.
    pub fn direct() -> Self {
        Self { executor: CaseExecutor::Local, store: None, code_version: String::new(), quiet: true }
    }

    /// A runner with a store; `code_version` enters every case hash.
    pub fn new(executor: CaseExecutor, store: CaseStore, code_version: impl Into<String>, quiet: bool) -> Self {
        Self { executor, store: Some(store), code_version: code_version.into(), quiet }
    }

    /// The executor.
    pub fn executor(&self) -> &CaseExecutor {
        &self.executor
    }

    /// The case store, if any.
    pub fn store(&self) -> Option<&CaseStore> {
        self.store.as_ref()
    }

    /// The code version entering the case hashes.
    pub fn code_version(&self) -> &str {
        &self.code_version
    }

    /// Whether messages are suppressed.
    pub fn quiet(&self) -> bool {
        self.quiet
    }

    /// Run every case of `inputs` (or take its stored result); results in input
    /// order. `done(n)` is called as `n` more cases are finished (cached ones
    /// included). On failure the error names the first failed case (input
    /// order), its hash and, on Slurm, its log; the others' results are kept.
    pub fn run<K: CaseKind>(&self, inputs: &[K::Input], done: &(dyn Fn(u64) + Sync)) -> anyhow::Result<Vec<K::Output>> {
        let Some(store) = &self.store else {
            // No store: exactly the historical path (rayon, one case per task).
            let out: Vec<anyhow::Result<K::Output>> = inputs
                .par_iter()
                .with_max_len(1)
                .map(|i| {
                    let r = K::run(i);
                    done(1);
                    r
                })
                .collect();
            return out.into_iter().collect();
        };
        let mut hashes = Vec::with_capacity(inputs.len());
        for i in inputs {
            hashes.push(store.put_input(&input_text::<K>(&self.code_version, i)?)?);
        }
        let mut results: Vec<Option<K::Output>> = hashes.iter().map(|h| store.result::<K::Output>(h)).collect();
        let cached = results.iter().filter(|r| r.is_some()).count();
        if cached > 0 {
            done(cached as u64);
        }
        let mut pending: Vec<usize> = (0..inputs.len()).filter(|&k| results[k].is_none()).collect();
        // Identical inputs in one batch: run once.
        let mut seen = std::collections::BTreeSet::new();
        pending.retain(|&k| seen.insert(hashes[k].clone()));
        if !self.quiet && cached > 0 && !pending.is_empty() {
            eprintln!("  {} of {} cases already in {}", cached, inputs.len(), store.dir().display());
        }
        let mut failures: Vec<(usize, String)> = Vec::new();
        if !pending.is_empty() {
            match &self.executor {
                CaseExecutor::Local => {
                    let errs: Vec<Option<String>> = pending
                        .par_iter()
                        .with_max_len(1)
                        .map(|&k| {
                            let r = store.input(&hashes[k]).and_then(|text| {
                                let file: InputFile<K::Input> = decode(&text)?;
                                let out = catch(|| K::run(&file.input))?;
                                store.put_result(&hashes[k], &encode(&ResultFile { result: out })?)
                            });
                            done(1);
                            r.err().map(|e| {
                                let msg = format!("{e:#}");
                                let _ = store.put_error(&hashes[k], &msg);
                                msg
                            })
                        })
                        .collect();
                    failures.extend(pending.iter().zip(errs).filter_map(|(&k, e)| e.map(|e| (k, e))));
                }
                CaseExecutor::Slurm(opts) => {
                    let todo: Vec<String> = pending.iter().map(|&k| hashes[k].clone()).collect();
                    let failed = crate::pipeline::slurm::run_batch(opts, store, K::NAME, &todo, self.quiet, done)?;
                    for (hash, why) in failed {
                        if let Some(&k) = pending.iter().find(|&&k| hashes[k] == hash) {
                            failures.push((k, why));
                        }
                    }
                }
            }
        }
        failures.sort();
        if let Some((k, why)) = failures.first() {
            let more =
                if failures.len() > 1 { format!(" ({} cases failed in all)", failures.len()) } else { String::new() };
            let dir = store.case_dir(&hashes[*k]);
            anyhow::bail!(
                "case {} of {} failed{more}: {why}; case directory {}; retry it alone with `repro case run {}`, \
                 or run the stage again to rerun only the cases without a result",
                k + 1,
                inputs.len(),
                dir.display(),
                dir.display()
            );
        }
        let mut out = Vec::with_capacity(inputs.len());
        for (k, h) in hashes.iter().enumerate() {
            let r = match results[k].take() {
                Some(r) => r,
                None => store.result::<K::Output>(h).ok_or_else(|| {
                    anyhow::anyhow!(
                        "case {}: finished but {} does not read",
                        k + 1,
                        store.case_dir(h).join(RESULT_FILE).display()
                    )
                })?,
            };
            out.push(r);
        }
        Ok(out)
    }
}

thread_local! {
    static CURRENT: RefCell<Option<CaseRunner>> = const { RefCell::new(None) };
}

/// The runner of the stage running on this thread ([`scope`]), or
/// [`CaseRunner::direct`] outside one. For glue that has no
/// [`crate::pipeline::StageContext`] at hand (e.g. a helper with a fixed signature).
pub fn current() -> CaseRunner {
    CURRENT.with(|c| c.borrow().clone()).unwrap_or_default()
}

/// Run `f` with `runner` as this thread's [`current`] runner (restored after, even on panic).
pub fn scope<R>(runner: &CaseRunner, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<CaseRunner>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let old = self.0.take();
            CURRENT.with(|c| *c.borrow_mut() = old);
        }
    }
    let old = CURRENT.with(|c| c.borrow_mut().replace(runner.clone()));
    let _restore = Restore(old);
    f()
}
