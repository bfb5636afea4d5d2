//! Canonical forms used in cache keys: parameters as sorted JSON with
//! shortest round-trip floats, and SHA-256 digests of bytes and file trees.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;

/// Convert a TOML value to JSON with every table's keys sorted.
///
/// Floats keep their exact value (serde_json prints the shortest string that
/// round-trips); non-finite floats, which JSON cannot hold, become the strings
/// `"nan"`, `"inf"`, `"-inf"`; datetimes become their TOML text. Integers stay
/// integers, so `1` and `1.0` are different parameters.
pub fn toml_to_json(v: &toml::Value) -> serde_json::Value {
    use serde_json::Value as J;
    match v {
        toml::Value::String(s) => J::String(s.clone()),
        toml::Value::Integer(i) => J::from(*i),
        toml::Value::Float(f) => {
            if f.is_finite() {
                serde_json::Number::from_f64(*f).map(J::Number).unwrap_or(J::Null)
            } else if f.is_nan() {
                J::String("nan".into())
            } else if *f > 0.0 {
                J::String("inf".into())
            } else {
                J::String("-inf".into())
            }
        }
        toml::Value::Boolean(b) => J::Bool(*b),
        toml::Value::Datetime(d) => J::String(d.to_string()),
        toml::Value::Array(a) => J::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => table_to_json(t),
    }
}

/// Convert a TOML table to a JSON object with sorted keys (see [`toml_to_json`]).
pub fn table_to_json(t: &toml::Table) -> serde_json::Value {
    let sorted: BTreeMap<&String, &toml::Value> = t.iter().collect();
    let mut m = serde_json::Map::new();
    // Inserted in sorted order, so the output is sorted whether or not
    // serde_json's `preserve_order` feature is enabled by some dependency.
    for (k, v) in sorted {
        m.insert(k.clone(), toml_to_json(v));
    }
    serde_json::Value::Object(m)
}

/// The canonical text of a JSON value: compact, keys sorted at every level.
pub fn canonical_json(v: &serde_json::Value) -> String {
    fn sort(v: &serde_json::Value) -> serde_json::Value {
        match v {
            serde_json::Value::Object(m) => {
                let sorted: BTreeMap<&String, &serde_json::Value> = m.iter().collect();
                let mut out = serde_json::Map::new();
                for (k, v) in sorted {
                    out.insert(k.clone(), sort(v));
                }
                serde_json::Value::Object(out)
            }
            serde_json::Value::Array(a) => serde_json::Value::Array(a.iter().map(sort).collect()),
            other => other.clone(),
        }
    }
    serde_json::to_string(&sort(v)).expect("JSON values always serialise")
}

/// SHA-256 of `bytes`, as lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex::encode(Sha256::digest(bytes))
}

/// SHA-256 of a file's contents, streamed, as lowercase hex.
pub fn sha256_file(path: &std::path::Path) -> std::io::Result<String> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(hex::encode(h.finalize()))
}

/// SHA-256 over a set of `(relative path, content hash)` pairs, sorted by
/// path, each field NUL-terminated: the hash of a set of files.
pub fn hash_file_set<'a>(files: impl IntoIterator<Item = (&'a str, &'a str)>) -> String {
    let mut pairs: Vec<(&str, &str)> = files.into_iter().collect();
    pairs.sort();
    let mut h = Sha256::new();
    for (path, hash) in pairs {
        h.update(path.as_bytes());
        h.update([0]);
        h.update(hash.as_bytes());
        h.update([0]);
    }
    hex::encode(h.finalize())
}

/// Dotted paths of the leaves that differ between two JSON objects (added,
/// removed or changed), sorted; arrays compare as whole values.
pub fn changed_keys(old: &serde_json::Value, new: &serde_json::Value) -> Vec<String> {
    fn walk(prefix: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        match (a, b) {
            (serde_json::Value::Object(ma), serde_json::Value::Object(mb)) => {
                let keys: std::collections::BTreeSet<&String> = ma.keys().chain(mb.keys()).collect();
                for k in keys {
                    let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    match (ma.get(k), mb.get(k)) {
                        (Some(x), Some(y)) => walk(&p, x, y, out),
                        _ => out.push(p),
                    }
                }
            }
            _ => {
                if a != b {
                    out.push(if prefix.is_empty() { "(all)".to_string() } else { prefix.to_string() });
                }
            }
        }
    }
    let mut out = Vec::new();
    walk("", old, new, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_sorted_and_floats_round_trip() {
        let t: toml::Table = toml::from_str("b = 0.1\na = { z = 1, y = 1e-300 }\nc = 1.0\n").unwrap();
        let s = canonical_json(&table_to_json(&t));
        assert_eq!(s, r#"{"a":{"y":1e-300,"z":1},"b":0.1,"c":1.0}"#);
        let t2: toml::Table = toml::from_str("c = 1.0\nb = 0.1\n[a]\nz = 1\ny = 1e-300\n").unwrap();
        assert_eq!(s, canonical_json(&table_to_json(&t2)));
    }

    #[test]
    fn integer_and_float_differ() {
        let a: toml::Table = toml::from_str("x = 1").unwrap();
        let b: toml::Table = toml::from_str("x = 1.0").unwrap();
        assert_ne!(canonical_json(&table_to_json(&a)), canonical_json(&table_to_json(&b)));
    }

    #[test]
    fn changed_keys_lists_leaves() {
        let a = serde_json::json!({"x": 1, "t": {"u": 2, "v": 3}});
        let b = serde_json::json!({"x": 1, "t": {"u": 5}, "w": 0});
        assert_eq!(changed_keys(&a, &b), vec!["t.u", "t.v", "w"]);
    }
}
