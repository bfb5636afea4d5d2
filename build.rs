//! Hashes every source file under `src/` so that each pipeline stage can derive
//! its code version from the files it is built from (see `pipeline::code_version`).
use sha2::{Digest, Sha256};
use std::fs;
use std::path::Path;

fn walk(dir: &Path, base: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = fs::read_dir(dir).expect("read src").flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            walk(&p, base, out);
        } else if p.extension().and_then(|s| s.to_str()) == Some("rs") {
            let bytes = fs::read(&p).expect("read source file");
            let rel = p.strip_prefix(base).unwrap().to_string_lossy().replace('\\', "/");
            out.push((rel, hex::encode(Sha256::digest(&bytes))));
        }
    }
}

fn main() {
    let src = Path::new("src");
    println!("cargo:rerun-if-changed=src");
    let mut files = Vec::new();
    walk(src, src, &mut files);
    let mut code = String::from("/// SHA-256 of every source file under `src/`, by path relative to `src/`.\npub static SOURCE_HASHES: &[(&str, &str)] = &[\n");
    for (p, h) in &files {
        code.push_str(&format!("    ({p:?}, {h:?}),\n"));
    }
    code.push_str("];\n");
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("source_hashes.rs");
    fs::write(out, code).unwrap();
}
