//! The slowest test (1.5 min alone on an idle 2-core machine, more beside the other tests):
//! `repro all --profile quick` in a temporary copy of the project completes and writes
//! verify records for Tables 5-12. Run it alone with `cargo test --release --test chain_quick`.

use std::path::Path;
use std::process::Command;

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn quick_profile_runs_the_whole_pipeline_with_verify_records_for_tables_5_to_12() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    for d in ["stages", "paper_tables"] {
        copy_dir(&src.join(d), &dir.path().join(d));
    }
    std::fs::copy(src.join("pipeline.toml"), dir.path().join("pipeline.toml")).unwrap();
    let exe = env!("CARGO_BIN_EXE_repro");
    let st =
        Command::new(exe).args(["all", "--profile", "quick", "--quiet", "--root"]).arg(dir.path()).status().unwrap();
    assert!(st.success(), "repro all --profile quick failed: {st}");
    let out =
        Command::new(exe).args(["verify", "--json", "--profile", "quick", "--root"]).arg(dir.path()).output().unwrap();
    // Exit 1 means some record is outside its tolerance (expected: the DEM disagrees with
    // the paper); 2 would be bad input.
    assert!(out.status.code() == Some(0) || out.status.code() == Some(1), "{:?}", out.status);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let locs: Vec<String> =
        v.as_array().unwrap().iter().map(|r| r["location"].as_str().unwrap_or("").to_string()).collect();
    // Table 10 is checked below: its rows exist only for the paper's factors that our PB
    // also chose (which factors pass depends on the quick profile's DEM realisation).
    for t in ["Table 5 /", "Table 6 /", "Table 7 /", "Table 11 /", "Table 12 /", "Eq. 27 /"] {
        assert!(locs.iter().any(|l| l.starts_with(t)), "no verify record for {t}");
    }
    // Tables 8-9 are comparable only when our PB picked the paper's X0, X1, X5.
    let sig: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results/pb/pb_significant.json")).unwrap())
            .unwrap();
    let chosen: Vec<String> = serde_json::from_value(sig["bbd_factors"].clone()).unwrap();
    // Table 10 rows exist for the paper's X0, X1, X5: a record for each we also chose.
    if chosen.iter().any(|s| ["X0", "X1", "X5"].contains(&s.as_str())) {
        assert!(locs.iter().any(|l| l.starts_with("Table 10 /")), "no verify record for Table 10");
    }
    if sig["bbd_factors"] == serde_json::json!(["X0", "X1", "X5"]) {
        for t in ["Table 8 /", "Table 9 /"] {
            assert!(locs.iter().any(|l| l.starts_with(t)), "no verify record for {t}");
        }
    }
}
