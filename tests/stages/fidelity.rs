//! The `fidelity` stage end to end through the real executor, on toy `pb` / `ga`
//! upstreams (a tiny cylinder-scene model and a contact point): every output is written,
//! one CSV row per rung and one per run, the reference has zero error, the rung whose
//! model equals a declared profile model is marked with it, and the AORs are the same on
//! a forced rebuild (wall times are not: the stated exception).

use repro::calibration::{ModelFile, ModelInputs};
use repro::error::InputError;
use repro::pipeline::config::PipelineConfig;
use repro::pipeline::{Params, Pipeline, RunOptions, Stage, StageContext};
use repro::scenes::contact_table::{pair_label, PAIRS};
use repro::stages::pb::PbParams;
use std::collections::BTreeMap;
use std::path::Path;

type Writer = fn(&StageContext) -> anyhow::Result<()>;
struct Toy(&'static str, Writer);

impl Stage for Toy {
    fn name(&self) -> &'static str {
        self.0
    }
    fn code_deps(&self) -> &'static [&'static str] {
        &["error.rs"]
    }
    fn check(&self, _: &Params) -> Result<(), InputError> {
        Ok(())
    }
    fn run(&self, ctx: &StageContext) -> anyhow::Result<()> {
        (self.1)(ctx)
    }
}

fn write_pb(ctx: &StageContext) -> anyhow::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = PipelineConfig::load(root)?;
    let p: PbParams = cfg.stage_params(root, "pb", Some("standard"))?.parse()?;
    let mut model = p.model;
    model.scene.particles = 40.0;
    let m: BTreeMap<String, f64> = PAIRS.iter().map(|&q| (pair_label(q).to_string(), 0.4)).collect();
    let e: BTreeMap<String, f64> = PAIRS.iter().map(|&q| (pair_label(q).to_string(), 0.5)).collect();
    let inputs = ModelInputs {
        solids: p.materials,
        mu: m,
        e,
        peek_diameters_um: (0..50).map(|i| 40.0 + i as f64 * 0.2).collect(),
        cf_lengths_um: vec![30.0; 20],
    };
    ModelFile { model, inputs }.write(&ctx.out("model.json")?)
}

fn write_ga(_: &StageContext) -> anyhow::Result<()> {
    Ok(())
}

const PARAMS: &str = r#"
cf_mass_fraction = 0.0
seeds = [1, 2]
point = "centre"
[reference]
"scene.method" = "cylinder"
"scene.max_time" = 0.05
"scene.min_time" = 0.01
"reduction.dt_rayleigh_fraction" = 0.2
[[rungs]]
name = "tiny"
overrides = { "scene.method" = "cylinder", "scene.max_time" = 0.05, "scene.min_time" = 0.01 }
[[rungs]]
name = "tiny N 25"
overrides = { "scene.method" = "cylinder", "scene.max_time" = 0.05, "scene.min_time" = 0.01, "scene.particles" = 25.0 }
[profiles.toy]
"scene.method" = "cylinder"
"scene.max_time" = 0.05
"scene.min_time" = 0.01
"#;

fn load(dir: &Path) -> Pipeline {
    let reg: Vec<Box<dyn Stage>> =
        vec![Box::new(Toy("pb", write_pb)), Box::new(Toy("ga", write_ga)), Box::new(repro::stages::fidelity::Fidelity)];
    Pipeline::load(dir, None, reg).unwrap().with_options(RunOptions { quiet: true, wait_for_lock: true })
}

#[test]
fn stage_writes_the_ladder_table_chart_and_notes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let src = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(dir.join("stages")).unwrap();
    std::fs::create_dir_all(dir.join("paper_tables")).unwrap();
    std::fs::copy(src.join("paper_tables/table02_pb_factors.csv"), dir.join("paper_tables/table02_pb_factors.csv"))
        .unwrap();
    std::fs::write(
        dir.join("pipeline.toml"),
        "[stage.pb]\ninputs = []\n[stage.ga]\ninputs = []\n[stage.fidelity]\ninputs = [\"pb\", \"ga\", \"paper_tables\"]\n",
    )
    .unwrap();
    std::fs::write(dir.join("stages/fidelity.toml"), PARAMS).unwrap();
    let r = load(dir).run_all().unwrap();
    assert!(r.is_ok(), "{:?}", r.failures());
    let out = dir.join("results/fidelity");
    let csv = std::fs::read_to_string(out.join("fidelity.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    assert!(rows[0].starts_with("reference,"));
    let runs = std::fs::read_to_string(out.join("fidelity_runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 3 * 2, "{runs}");
    // Reference error is exactly 0; the "tiny" rung is the declared toy profile's model.
    let hdr: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| hdr.iter().position(|h| *h == name).unwrap();
    let cells = |row: &str| -> Vec<String> {
        // overrides are quoted and contain no commas inside quotes except '; ' separators
        let mut v = Vec::new();
        let mut cur = String::new();
        let mut q = false;
        for ch in row.chars() {
            match ch {
                '"' => q = !q,
                ',' if !q => v.push(std::mem::take(&mut cur)),
                c => cur.push(c),
            }
        }
        v.push(cur);
        v
    };
    let r0 = cells(rows[0]);
    assert_eq!(r0[col("abs_error_deg")], "0");
    let r1 = cells(rows[1]);
    assert_eq!(r1[col("profile")], "toy", "{csv}");
    let svg = std::fs::read_to_string(out.join("fidelity_pareto.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("Pareto front") && svg.contains("CPU time"));
    assert!(svg.contains("particle-steps per run"), "the deterministic cost panel");
    // Cost counts every simulated sphere, not only those the reading keeps.
    let rh: Vec<&str> = runs.lines().next().unwrap().split(',').collect();
    let rc = |name: &str| rh.iter().position(|h| *h == name).unwrap();
    for l in runs.lines().skip(1) {
        let c = cells(l);
        let (n, heap): (usize, usize) = (c[rc("spheres")].parse().unwrap(), c[rc("heap_spheres")].parse().unwrap());
        let steps: f64 = c[rc("particle_steps")].parse().unwrap();
        assert!(n >= heap && n > 0 && steps >= n as f64, "{l}");
    }
    let notes = std::fs::read_to_string(out.join("report_notes.md")).unwrap();
    assert!(notes.contains("| tiny N 25 |") && notes.contains("**toy**: rung `tiny`"), "{notes}");
    // The AORs (not the times) are identical on a forced rebuild.
    let aor = |s: &str| -> Vec<String> { s.lines().skip(1).map(|l| cells(l)[2].clone()).collect() };
    let before = aor(&runs);
    let r = load(dir).run(&["fidelity".into()], true).unwrap();
    assert!(r.built("fidelity"));
    let again = std::fs::read_to_string(out.join("fidelity_runs.csv")).unwrap();
    assert_eq!(aor(&again), before);
}

// ---- the deposition ladder on toy `deposition` / `psd` upstreams ----

fn write_psd(ctx: &StageContext) -> anyhow::Result<()> {
    let peek: String = (0..200).map(|i| format!("{}\n", 40.0 + (i % 20) as f64)).collect();
    std::fs::write(ctx.out("peek_samples.csv")?, format!("size_um\n{peek}"))?;
    std::fs::write(ctx.out("cf_samples.csv")?, "size_um\n40\n60\n")?;
    Ok(())
}

fn write_contacts(ctx: &StageContext) -> anyhow::Result<()> {
    use repro::artifacts::{ContactFactors, DepositionContacts, PairContacts};
    let pair = PairContacts {
        mu: 0.5,
        e: 0.5,
        rolling_friction: 0.1,
        surface_energy: 0.0,
        surface_energy_simulated: 0.0,
        bond_number: 0.0,
    };
    DepositionContacts {
        contacts_source: "table10".into(),
        factors: ContactFactors {
            peek_peek_rolling: 0.1,
            peek_cf_rolling: 0.1,
            cf_cf_rolling: 0.1,
            peek_glass_rolling: 0.1,
            cf_glass_rolling: 0.1,
            peek_peek_surface_energy: 0.0,
            peek_cf_surface_energy: 0.0,
            cf_cf_surface_energy: 0.0,
        },
        factor_source: Default::default(),
        mu_source: "toy".into(),
        e_source: "toy".into(),
        glass_surface_energy: "0".into(),
        bond_reference: repro::scenes::bond::BondReference { peek_peek: 1.0, peek_cf: 1.0, cf_cf: 1.0 },
        bond_reference_source: "toy".into(),
        pairs: ["PEEK-PEEK", "CF-PEEK", "CF-CF", "PEEK-glass", "CF-glass"]
            .iter()
            .map(|l| (l.to_string(), pair))
            .collect(),
    }
    .write(&ctx.out("contacts.json")?)
}

/// A tiny PEEK deposition (0.1 mm groove, short relaxation): the stage's own scene
/// parameters (stages/deposition.toml, shrunk), so that the run takes about a second.
fn toy_deposition_params() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = PipelineConfig::load(root).unwrap();
    let mut t = cfg.stage_params(root, "deposition", Some("quick")).unwrap().table().clone();
    let scene = t.get_mut("scene").unwrap().as_table_mut().unwrap();
    for (k, v) in
        [("groove_depth_mm", 0.1), ("groove_length_mm", 0.2), ("relax_max_time_s", 0.002), ("settle_time_s", 0.001)]
    {
        scene.insert(k.into(), toml::Value::Float(v));
    }
    toml::to_string(&t).unwrap()
}

const DEPO_LADDER: &str = r#"
[deposition]
powder = "PEEK"
seeds = [1, 2]
reference = { "scene.dt_rayleigh_fraction" = 0.2 }
rungs = [
    { name = "toy depo", profile = "toy" },
    { name = "toy E x 4", overrides = { "scene.youngs_scale" = 2.0e-5 } },
]
[deposition.profiles.toy]
"scene.groove_depth_mm" = 0.1
"#;

#[test]
fn stage_writes_the_deposition_ladder_from_the_deposition_stage_model() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let src = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::create_dir_all(dir.join("stages")).unwrap();
    std::fs::create_dir_all(dir.join("paper_tables")).unwrap();
    std::fs::copy(src.join("paper_tables/table02_pb_factors.csv"), dir.join("paper_tables/table02_pb_factors.csv"))
        .unwrap();
    std::fs::write(
        dir.join("pipeline.toml"),
        "[stage.pb]\ninputs = []\n[stage.ga]\ninputs = []\n[stage.psd]\ninputs = []\n[stage.deposition]\ninputs = []\n[stage.fidelity]\ninputs = [\"pb\", \"ga\", \"paper_tables\", \"deposition\", \"psd\"]\n",
    )
    .unwrap();
    std::fs::write(dir.join("stages/fidelity.toml"), format!("{PARAMS}{DEPO_LADDER}")).unwrap();
    std::fs::write(dir.join("stages/deposition.toml"), toy_deposition_params()).unwrap();
    let reg: Vec<Box<dyn Stage>> = vec![
        Box::new(Toy("pb", write_pb)),
        Box::new(Toy("ga", write_ga)),
        Box::new(Toy("psd", write_psd)),
        Box::new(Toy("deposition", write_contacts)),
        Box::new(repro::stages::fidelity::Fidelity),
    ];
    let p = Pipeline::load(dir, None, reg).unwrap().with_options(RunOptions { quiet: true, wait_for_lock: true });
    let r = p.run_all().unwrap();
    assert!(r.is_ok(), "{:?}", r.failures());
    let out = dir.join("results/fidelity");
    let csv = std::fs::read_to_string(out.join("deposition_fidelity.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let hdr: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| hdr.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    assert_eq!(rows[0][0], "reference");
    let runs = std::fs::read_to_string(out.join("deposition_fidelity_runs.csv")).unwrap();
    assert_eq!(rows[0][col("abs_error_um")], "0", "{runs}");
    // The toy profile's declared model (groove 0.1 mm) is the base model: rung "toy depo".
    assert_eq!(rows[1][0], "toy depo");
    assert_eq!(rows[1][col("profile")], "toy", "{csv}");
    assert_eq!(rows[2][col("profile")], "", "{csv}");
    // Every run produced a finite, positive sigma and a cost.
    let runs = std::fs::read_to_string(out.join("deposition_fidelity_runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 3 * 2, "{runs}");
    for l in runs.lines().skip(1) {
        let c: Vec<&str> = l.split(',').collect();
        let sigma: f64 = c[2].parse().unwrap();
        let steps: f64 = c[5].parse().unwrap();
        assert!(sigma.is_finite() && sigma > 0.0 && steps > 0.0, "{l}");
    }
    // A 4x stiffer scene takes more steps (T_R ∝ E^-1/2) from the same seed.
    let steps_of = |rung: &str| -> f64 {
        runs.lines().find(|l| l.starts_with(&format!("{rung},1,"))).unwrap().split(',').nth(7).unwrap().parse().unwrap()
    };
    assert!(steps_of("toy E x 4") > 1.5 * steps_of("toy depo"), "{runs}");
    let svg = std::fs::read_to_string(out.join("deposition_pareto.svg")).unwrap();
    assert!(svg.contains("Deposition scene") && svg.contains("Pareto front"));
    let notes = std::fs::read_to_string(out.join("report_notes.md")).unwrap();
    assert!(notes.contains("### Deposition scene") && notes.contains("**toy**: rung `toy depo`"), "{notes}");
    // The summary names the toy profile's position on the deposition ladder, per cost measure.
    assert!(notes.contains("### Where the profiles sit"), "{notes}");
    let line = notes
        .lines()
        .find(|l| l.starts_with("- Deposition scene (PEEK) — **toy** (`toy depo`)"))
        .expect("summary line");
    assert!(line.contains("wall time: ") && line.contains("CPU time: ") && line.contains("particle-steps: "), "{line}");
}
