//! The `repro` binary against hostile or careless input: every way in is checked. Each
//! case is refused before anything runs with exit status 2 and one line on stderr naming
//! the file and the key (or the row and column), and nothing is written where it should
//! not be. Cheap: no simulation runs in this file.
//!
//! Most tests copy the repository's `pipeline.toml`, `stages/` and `paper_tables/` into a
//! temporary project root and break one thing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// A copy of the repository's project (pipeline, stage parameters, paper tables).
fn project() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(repo.join("pipeline.toml"), dir.path().join("pipeline.toml")).unwrap();
    copy_dir(&repo.join("stages"), &dir.path().join("stages"));
    copy_dir(&repo.join("paper_tables"), &dir.path().join("paper_tables"));
    dir
}

fn repro(root: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_repro")).arg("--root").arg(root).args(args).output().unwrap()
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{} lacks {from:?}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

/// Exit status 2, exactly one stderr line holding every needle; returns the line.
fn assert_refused(out: &Output, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected, got: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`: {err}");
    }
    err
}

/// `repro run <stage>` on `root` is refused with `needles`, and `results/` is not created.
fn assert_run_refused(root: &Path, stage: &str, extra: &[&str], needles: &[&str]) -> String {
    let mut args = vec!["--quiet"];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["run", stage]);
    let line = assert_refused(&repro(root, &args), needles);
    assert!(!root.join("results").exists(), "results/ must not be created: {line}");
    line
}

/// Every regular file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if e.file_type().unwrap().is_dir() {
                out.extend(files_under(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

// 1. A name never becomes a path outside the build directory.

#[test]
fn traversal_names_in_restitution_pairs_are_refused() {
    // The restitution stage is the stage that derives file names from data
    // (pairs/<pair>/, fig06_<pair>.svg, energy_<pair>.svg); Table 4 gets a matching row.
    for evil in ["../../../../../EVIL", "/tmp/EVIL", "..", "a/b", ".hidden", "x\\y"] {
        let dir = project();
        let root = dir.path().join("proj");
        std::fs::create_dir_all(&root).unwrap();
        for e in ["pipeline.toml", "stages", "paper_tables"] {
            std::fs::rename(dir.path().join(e), root.join(e)).unwrap();
        }
        let toml_name = evil.replace('\\', "\\\\");
        edit(&root.join("stages/restitution.toml"), "name = \"CF-PEEK\"", &format!("name = \"{toml_name}\""));
        let t4 = root.join("paper_tables/table04_friction_restitution.csv");
        let text = std::fs::read_to_string(&t4).unwrap();
        std::fs::write(&t4, format!("{text}{evil},25.34,24.92,25.62,0.4726,1.98,0.5336,0.2695\n")).unwrap();
        let line = assert_run_refused(&root, "restitution", &[], &[]);
        assert!(line.contains("pair[0].name") || line.contains("table04"), "{line}");
        // Nothing anywhere in the temporary directory but the project itself.
        let stray: Vec<PathBuf> = files_under(dir.path()).into_iter().filter(|p| !p.starts_with(&root)).collect();
        assert!(stray.is_empty(), "{evil}: files outside the project: {stray:?}");
    }
}

// 2. A run whose cost is absurd is refused before it starts.

#[test]
fn absurd_incline_parameters_are_refused_before_running() {
    for (key, value, needle) in [
        ("youngs_modulus = 1.0e7", "youngs_modulus = 1e308", "tilting_plane.youngs_modulus"),
        ("density = 1300.0", "density = 1e308", "tilting_plane.density"),
        ("settle_time = 0.05", "settle_time = 1e308", "tilting_plane.settle_time"),
        ("tilt_rate_deg_s = 5.0", "tilt_rate_deg_s = 1e-300", "--max-steps"),
    ] {
        let dir = project();
        edit(&dir.path().join("stages/incline.toml"), key, value);
        assert_run_refused(dir.path(), "incline", &[], &["stages/incline.toml", needle]);
    }
}

#[test]
fn a_bad_seeds_rule_is_refused_naming_its_key() {
    for (file, from, to, needle) in [
        ("stages/pb.toml", "max_seeds = 1 ", "max_seeds = 0 ", "replicates.max_seeds"),
        ("stages/pb.toml", "min_seeds = 1 ", "min_seeds = 65 ", "replicates.min_seeds"),
        ("stages/bbd.toml", "target_standard_error_deg = 0.5", "target_standard_error_deg = -1", "replicates.target"),
    ] {
        let dir = project();
        edit(&dir.path().join(file), from, to);
        let stage = if file.contains("bbd") { "bbd" } else { "pb" };
        assert_run_refused(dir.path(), stage, &[], &[file, needle]);
    }
}

#[test]
fn the_step_limit_can_be_lowered_and_raised() {
    let dir = project();
    // The shipped tilting plane takes about 1e6 steps: refused under 1000, named.
    let line = assert_run_refused(dir.path(), "incline", &["--max-steps", "1000"], &["tilting_plane", "--max-steps"]);
    assert!(line.contains("tilt_rate_deg_s") && line.contains("youngs_modulus"), "the estimate names its keys: {line}");
    // A tilt rate of 1e-6 deg/s needs ~5e12 steps: refused by default, accepted when the
    // limit is raised (the check alone, through the library: the run itself would take days).
    edit(&dir.path().join("stages/incline.toml"), "tilt_rate_deg_s = 5.0", "tilt_rate_deg_s = 1e-6");
    assert_run_refused(dir.path(), "incline", &[], &["tilting_plane", "above the limit 100000000"]);
    let p = repro::pipeline::Pipeline::load(dir.path(), None, repro::stages::registry()).unwrap();
    let incline = ["incline".to_string()];
    assert!(p.check_plan(&incline).is_err());
    let raised = repro::limits::CostLimits { max_steps: 10_000_000_000_000, ..Default::default() };
    p.with_limits(raised).check_plan(&incline).expect("accepted under a raised --max-steps");
    let bad = repro(dir.path(), &["--quiet", "--max-steps", "nonsense", "status"]);
    assert_eq!(bad.status.code(), Some(2), "a bad --max-steps is a usage error");
    let bad = repro(dir.path(), &["--quiet", "--max-memory", "12Q", "status"]);
    assert_eq!(bad.status.code(), Some(2), "a bad --max-memory is a usage error");
}

fn scene_file(dir: &Path, text: &str) -> PathBuf {
    let f = dir.join("s.toml");
    std::fs::write(&f, text).unwrap();
    f
}

const SCENE: &str = r#"
[sim]
dt_rayleigh_fraction = 0.2
steps = 10
output_every = 5
[[material]]
name = "glass"
density = 2230.0
youngs_modulus = 6.1e10
poisson = 0.2
[[interaction]]
pair = ["glass", "glass"]
restitution = 0.5
sliding_friction = 0.3
[[insert]]
region = "box"
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
count = 1000000000
seed = 1
[[insert.component]]
material = "glass"
radius = 1.0e-4
"#;

#[test]
fn a_billion_sphere_insert_is_refused_without_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let f = scene_file(dir.path(), SCENE);
    let out = dir.path().join("out");
    let o = repro(dir.path(), &["scene", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_refused(&o, &["s.toml", "insert[0].count", "--max-memory"]);
    assert!(!out.exists(), "nothing written");
    // The same through solid_fraction: 0.5 of a 1 m box of 0.1 mm spheres is ~1e12 spheres.
    let f = scene_file(dir.path(), &SCENE.replace("count = 1000000000", "solid_fraction = 0.5"));
    let o = repro(dir.path(), &["scene", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_refused(&o, &["insert[0].solid_fraction", "--max-memory"]);
    // And a step count beyond the limit.
    let f = scene_file(
        dir.path(),
        &SCENE.replace("count = 1000000000", "count = 10").replace("steps = 10", "steps = 100000000000"),
    );
    let o = repro(dir.path(), &["scene", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_refused(&o, &["sim.steps", "--max-steps"]);
    // A region far too large for its spheres: the insertion grid (2.7 TiB) is refused by
    // memory, and beyond its own 2^28 cells even under a raised limit, never a panic.
    let f = scene_file(dir.path(), &SCENE.replace("count = 1000000000", "count = 10"));
    let o = repro(dir.path(), &["scene", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_refused(&o, &["insert[0].count", "insertion grid", "--max-memory"]);
    let o = repro(dir.path(), &["--max-memory", "4T", "scene", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_refused(&o, &["insert[0].region", "insertion grid", "2^28"]);
    assert!(!out.exists(), "nothing written");
}

const IMPACT: &str = r#"
[impact]
velocity = 1.98
end_time = 3.0e-5
element_size = 1.0e-5
[ball]
radius = 1.0e-3
material = "peek"
[plate]
rigid = false
material = "glass"
radius = 4.0e-3
thickness = 2.0e-3
[[material]]
name = "peek"
density = 1300.0
youngs_modulus = 3.6e9
poisson = 0.38
[[material]]
name = "glass"
density = 2230.0
youngs_modulus = 6.1e10
poisson = 0.2
"#;

#[test]
fn absurd_impact_files_are_refused_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = |text: &str| {
        let f = dir.path().join("i.toml");
        std::fs::write(&f, text).unwrap();
        repro(dir.path(), &["impact", f.to_str().unwrap(), "--out", out.to_str().unwrap()])
    };
    assert_refused(
        &run(&IMPACT.replace("youngs_modulus = 3.6e9", "youngs_modulus = 1e308")),
        &["material[0].youngs_modulus"],
    );
    assert_refused(
        &run(&IMPACT.replace("element_size = 1.0e-5", "element_size = 1e-12")),
        &["impact.element_size", "elements", "--max-memory"],
    );
    assert_refused(&run(&IMPACT.replace("end_time = 3.0e-5", "end_time = 1e3")), &["impact.end_time", "--max-steps"]);
    assert_refused(&run(&IMPACT.replace("velocity = 1.98", "velocity = 1e300")), &["impact.velocity"]);
    assert!(!out.exists(), "nothing written");
}

// 3. Data files are checked where they are read: file, row, column, range.

#[test]
fn table2_factor_ranges_are_checked_before_anything_runs() {
    let t2 = "paper_tables/table02_pb_factors.csv";
    for (from, to, needle) in [
        (
            "X0,rolling_friction,PEEK-PEEK,0.01,0.2",
            "X0,rolling_friction,PEEK-PEEK,0.3,0.2",
            "row 1 (line 11), column high",
        ),
        ("X1,rolling_friction,PEEK-CF,0.01,0.2", "X1,rolling_friction,PEEK-CF,0.2,0.2", "row 2 (line 12), column high"),
        ("X5,surface_energy,PEEK-PEEK,0.001,0.02", "X5,surface_energy,PEEK-PEEK,0.001,nan", "column high"),
        (
            "X5,surface_energy,PEEK-PEEK,0.001,0.02",
            "X5,surface_energy,PEEK-PEEK,0.001,1e9",
            "row 6 (line 16), column high",
        ),
        ("X6,surface_energy,PEEK-CF,", "X6,surface_energy,PEEK-ice,", "column pair"),
    ] {
        let dir = project();
        edit(&dir.path().join(t2), from, to);
        // pb is planned with psd, incline and restitution: nothing of them runs either.
        assert_run_refused(dir.path(), "pb", &[], &[t2, needle]);
    }
}

#[test]
fn paper_tables_with_bad_cells_are_named_by_row_and_column() {
    for (file, from, to, stage, needle) in [
        ("table04_friction_restitution.csv", "CF-CF,21.18", "CF-CF,95.0", "incline", "column alpha1_deg"),
        ("table04_friction_restitution.csv", "1.98,0.1665,0.0841", "1.98,0.1665,1.5", "restitution", "column e"),
        ("table03_psd.csv", "D50,46.702", "D50,1e9", "psd", "column peek_um"),
        ("table03_psd.csv", "D50,46.702", "D50,4.0", "psd", "column peek_um"),
        ("table05_bulk_density.csv", "PEEK,50.9169,92.4863", "PEEK,50.9169,10.0", "bulk_density", "column full_g"),
        ("table13_surface_std.csv", "PEEK,29.07", "PEEK,-29.07", "deposition", "column experiment_std"),
        ("table11_aor_experiment.csv", "41.65,41.56", "41.65,inf", "aor_verify", "column average_deg"),
        ("table07_pb_anova.csv", "Model,526.34", "Model,zz", "audit", "column sum_sq"),
    ] {
        let dir = project();
        edit(&dir.path().join("paper_tables").join(file), from, to);
        assert_run_refused(dir.path(), stage, &[], &[file, needle]);
    }
}

#[test]
fn psd_cut_offs_are_checked_against_the_distribution_at_the_check() {
    let dir = project();
    edit(&dir.path().join("stages/psd.toml"), "min_size_um = 0.0             # no cut-off", "min_size_um = 1e308");
    assert_run_refused(dir.path(), "psd", &[], &["stages/psd.toml", "peek.min_size_um", "must be in"]);
    let dir = project();
    edit(&dir.path().join("stages/psd.toml"), "min_size_um = 0.0             # no cut-off", "min_size_um = 5000.0");
    assert_run_refused(dir.path(), "psd", &[], &["stages/psd.toml", "peek.min_size_um", "leave an empty size range"]);
}

// 4. A stage file that exists as a name but cannot be read is an error naming it.

#[cfg(unix)]
#[test]
fn dangling_links_and_link_loops_are_errors_not_absent_files() {
    let dir = project();
    let f = dir.path().join("stages/incline.toml");
    std::fs::remove_file(&f).unwrap();
    std::os::unix::fs::symlink(dir.path().join("stages/nowhere.toml"), &f).unwrap();
    assert_refused(&repro(dir.path(), &["status"]), &["stages/incline.toml", "cannot read"]);
    let dir = project();
    let f = dir.path().join("stages/psd.toml");
    std::fs::remove_file(&f).unwrap();
    std::os::unix::fs::symlink("psd.toml", &f).unwrap();
    assert_refused(&repro(dir.path(), &["status"]), &["stages/psd.toml", "cannot read"]);
    assert!(!dir.path().join("results").exists());
}

// 5. The right file is blamed.

#[test]
fn errors_in_materials_blame_pipeline_toml() {
    for (from, to, needle) in [
        ("youngs_modulus = 3.6e9   # Table 1", "youngs_modulus = -3.6e9   # Table 1", "materials.peek.youngs_modulus"),
        ("density = 1300.0         # Table 1", "density = 1e308         # Table 1", "materials.peek.density"),
        ("poisson = 0.38           # Table 1", "poisson = 0.38\ncolour = 1 # Table 1", "colour"),
    ] {
        let dir = project();
        edit(&dir.path().join("pipeline.toml"), from, to);
        let line = assert_refused(&repro(dir.path(), &["status"]), &["pipeline.toml", needle]);
        assert!(!line.contains("stages/"), "blamed on a stage file: {line}");
    }
}

// 6. Output directories are checked first and named.

#[test]
fn scene_and_impact_output_directories_are_checked_first() {
    let dir = tempfile::tempdir().unwrap();
    let small =
        SCENE.replace("count = 1000000000", "count = 10").replace("max = [1.0, 1.0, 1.0]", "max = [0.01, 0.01, 0.01]");
    let scene = scene_file(dir.path(), &small);
    let impact = dir.path().join("i.toml");
    std::fs::write(&impact, IMPACT.replace("end_time = 3.0e-5", "end_time = 1.0e-6")).unwrap();
    let afile = dir.path().join("afile");
    std::fs::write(&afile, "x").unwrap();
    for (verb, input) in [("scene", &scene), ("impact", &impact)] {
        for (out, needle) in [
            (afile.clone(), "exists and is not a directory"),
            (afile.join("sub"), "is not a directory"),
            (PathBuf::from("/proc/repro-cannot-create-this"), "cannot create"),
        ] {
            let o = repro(dir.path(), &[verb, input.to_str().unwrap(), "--out", out.to_str().unwrap()]);
            assert_refused(&o, &["--out", out.to_str().unwrap(), needle]);
        }
    }
    assert_eq!(std::fs::read_to_string(&afile).unwrap(), "x", "the file is left alone");
}

// 10, 11. Small ones.

#[test]
fn a_lock_that_is_a_directory_threads_and_a_full_stdout_are_one_line_errors() {
    let dir = project();
    std::fs::create_dir_all(dir.path().join("results/.lock")).unwrap();
    assert_refused(&repro(dir.path(), &["--quiet", "run", "audit"]), &["results/.lock", "is a directory"]);
    assert_refused(&repro(dir.path(), &["--threads", "10000", "status"]), &["--threads", "[1, 1024]"]);
    #[cfg(target_os = "linux")]
    {
        let full = std::fs::File::options().write(true).open("/dev/full").unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_repro"))
            .arg("--root")
            .arg(dir.path())
            .arg("dag")
            .stdout(full)
            .output()
            .unwrap();
        assert_refused(&o, &["standard output", "No space left on device"]);
    }
}
