//! `repro impact` file handling: outputs, validation, time-step check.
use repro::error::InputError;
use repro::fem::run_impact_file;
use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn peek_on_glass_example_runs() {
    let dir = tempfile::tempdir().unwrap();
    let ex = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/impact_peek_glass.toml");
    let t0 = std::time::Instant::now();
    run_impact_file(&ex, dir.path(), true).unwrap();
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    println!("{:.2?} {s:#}", t0.elapsed());
}
