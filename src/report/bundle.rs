//! What one upstream stage contributes to the report, read from its outputs.
//!
//! Every file is read leniently: `verify.json` and `audit.json` are parsed as
//! generic JSON (a NaN that serde wrote as `null` stays a missing value), and a
//! missing or malformed file is recorded in [`StageBundle::problems`], shown on
//! the page, instead of failing the report.

use crate::pipeline::manifest::{Manifest, MANIFEST};
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// File name of a stage's paper-vs-reproduced records.
pub const VERIFY_FILE: &str = "verify.json";
/// File name of the audit records.
pub const AUDIT_FILE: &str = "audit.json";
/// Optional Markdown notes a stage writes for the report (shown under its name).
pub const NOTES_FILE: &str = "report_notes.md";

/// One paper-vs-reproduced record (`verify.json`), values optional because a
/// non-finite number is serialised as `null`.
#[derive(Debug, Clone, PartialEq)]
pub struct VerifyRow {
    /// Paper label first, e.g. `Table 12 / PEEK / Average`.
    pub location: String,
    /// The paper's printed value.
    pub paper: Option<f64>,
    /// Our value.
    pub reproduced: Option<f64>,
    /// `(reproduced - paper)/|paper|`, or the absolute difference when `paper == 0`.
    pub rel_diff: Option<f64>,
    /// Allowed `|rel_diff|`.
    pub tolerance: Option<f64>,
    /// Within tolerance.
    pub ok: bool,
}

/// One audit record (`audit.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct AuditRow {
    /// Paper label first, e.g. `Table 7 / X0 / F-value`.
    pub location: String,
    /// The paper's printed value.
    pub paper: Option<f64>,
    /// Recomputed from the paper's own inputs.
    pub recomputed: Option<f64>,
    /// `agrees`, `disagrees` or `cannot_reproduce`.
    pub status: String,
    /// Evidence and explanation.
    pub note: String,
}

/// One SVG figure of a stage.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFile {
    /// Path inside the stage's outputs (`/`-separated).
    pub path: String,
    /// The SVG text.
    pub svg: String,
}

/// What one upstream stage contributes.
#[derive(Debug, Clone, PartialEq)]
pub struct StageBundle {
    /// Stage name.
    pub name: String,
    /// Its manifest (key, key parts, parameters, outputs, wall time), if readable.
    pub manifest: Option<Manifest>,
    /// Its `verify.json` records (empty when it has none).
    pub verify: Vec<VerifyRow>,
    /// Its `audit.json` records (empty when it has none).
    pub audit: Vec<AuditRow>,
    /// Its SVG figures, sorted by path.
    pub figures: Vec<FigureFile>,
    /// Its `report_notes.md`, if any.
    pub notes: Option<String>,
    /// Files that could not be read or parsed, one line each.
    pub problems: Vec<String>,
}

impl StageBundle {
    /// Read stage `name`'s outputs; `resolve(rel)` gives the path of output
    /// file `rel` (an error when the stage has no such output).
    pub fn load(name: &str, resolve: &dyn Fn(&str) -> anyhow::Result<PathBuf>) -> Self {
        let mut b = StageBundle {
            name: name.to_string(),
            manifest: None,
            verify: Vec::new(),
            audit: Vec::new(),
            figures: Vec::new(),
            notes: None,
            problems: Vec::new(),
        };
        let read = |rel: &str| -> Result<String, String> {
            let p = resolve(rel).map_err(|e| e.to_string())?;
            std::fs::read_to_string(&p).map_err(|e| format!("cannot read {rel}: {e}"))
        };
        let manifest = match read(MANIFEST) {
            Ok(t) => match serde_json::from_str::<Manifest>(&t) {
                Ok(m) => Some(m),
                Err(e) => {
                    b.problems.push(format!("{MANIFEST} is not a valid manifest: {e}"));
                    None
                }
            },
            Err(e) => {
                b.problems.push(e);
                None
            }
        };
        let files: Vec<String> =
            manifest.as_ref().map(|m| m.outputs.iter().map(|o| o.path.clone()).collect()).unwrap_or_default();
        b.manifest = manifest;
        for f in &files {
            if f == VERIFY_FILE {
                match read(f).and_then(|t| parse_verify(&t)) {
                    Ok(v) => b.verify = v,
                    Err(e) => b.problems.push(format!("{VERIFY_FILE}: {e}")),
                }
            } else if f == AUDIT_FILE {
                match read(f).and_then(|t| parse_audit(&t)) {
                    Ok(v) => b.audit = v,
                    Err(e) => b.problems.push(format!("{AUDIT_FILE}: {e}")),
                }
            } else if f == NOTES_FILE {
                match read(f) {
                    Ok(t) => b.notes = Some(t),
                    Err(e) => b.problems.push(e),
                }
            } else if f.to_ascii_lowercase().ends_with(".svg") {
                match read(f) {
                    Ok(svg) => b.figures.push(FigureFile { path: f.clone(), svg }),
                    Err(e) => b.problems.push(e),
                }
            }
        }
        b
    }

    /// Names of the upstream stages this stage was built from (its key parts).
    pub fn upstream(&self) -> Vec<String> {
        self.manifest.as_ref().map(|m| m.key_parts.inputs.keys().cloned().collect()).unwrap_or_default()
    }
}

fn as_list(text: &str) -> Result<Vec<serde_json::Value>, String> {
    match serde_json::from_str::<serde_json::Value>(text) {
        Ok(serde_json::Value::Array(a)) => Ok(a),
        Ok(_) => Err("not a JSON list".into()),
        Err(e) => Err(format!("not valid JSON ({e})")),
    }
}

fn num(v: &serde_json::Value, k: &str) -> Option<f64> {
    v.get(k).and_then(|x| x.as_f64())
}

fn text(v: &serde_json::Value, k: &str) -> String {
    match v.get(k) {
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(serde_json::Value::Null) | None => String::new(),
        Some(other) => other.to_string(),
    }
}

/// Parse a `verify.json` record list leniently.
pub fn parse_verify(text_: &str) -> Result<Vec<VerifyRow>, String> {
    as_list(text_)?
        .iter()
        .enumerate()
        .map(|(i, v)| {
            if !v.is_object() || v.get("location").is_none() {
                return Err(format!("record {i} has no `location`"));
            }
            Ok(VerifyRow {
                location: text(v, "location"),
                paper: num(v, "paper"),
                reproduced: num(v, "reproduced"),
                rel_diff: num(v, "rel_diff"),
                tolerance: num(v, "tolerance"),
                ok: v.get("ok").and_then(|x| x.as_bool()).unwrap_or(false),
            })
        })
        .collect()
}

/// Parse an `audit.json` record list leniently.
pub fn parse_audit(text_: &str) -> Result<Vec<AuditRow>, String> {
    as_list(text_)?
        .iter()
        .enumerate()
        .map(|(i, v)| {
            if !v.is_object() || v.get("location").is_none() {
                return Err(format!("record {i} has no `location`"));
            }
            Ok(AuditRow {
                location: text(v, "location"),
                paper: num(v, "paper"),
                recomputed: num(v, "recomputed"),
                status: text(v, "status"),
                note: text(v, "note"),
            })
        })
        .collect()
}

/// Sort bundles so every stage comes after the upstream stages it was built
/// from (read from the manifests' key parts), ties broken by name: the same
/// set always gives the same order.
pub fn dependency_order(mut bundles: Vec<StageBundle>) -> Vec<StageBundle> {
    bundles.sort_by(|a, b| a.name.cmp(&b.name));
    let names: BTreeSet<String> = bundles.iter().map(|b| b.name.clone()).collect();
    let deps: BTreeMap<String, BTreeSet<String>> = bundles
        .iter()
        .map(|b| {
            let d = b.upstream().into_iter().filter(|u| names.contains(u) && *u != b.name).collect();
            (b.name.clone(), d)
        })
        .collect();
    let mut done: BTreeSet<String> = BTreeSet::new();
    let mut order: Vec<String> = Vec::new();
    while order.len() < names.len() {
        // The first (by name) stage whose upstreams are all placed; on a cycle
        // (impossible for a DAG's manifests) the first remaining one.
        let next = names
            .iter()
            .find(|n| !done.contains(*n) && deps[*n].iter().all(|d| done.contains(d)))
            .or_else(|| names.iter().find(|n| !done.contains(*n)))
            .expect("a remaining stage")
            .clone();
        done.insert(next.clone());
        order.push(next);
    }
    let mut by_name: BTreeMap<String, StageBundle> = bundles.into_iter().map(|b| (b.name.clone(), b)).collect();
    order.into_iter().map(|n| by_name.remove(&n).expect("present")).collect()
}
