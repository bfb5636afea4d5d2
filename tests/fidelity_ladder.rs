//! The `fidelity` stage's ladder against the shipped configuration: every profile's
//! declared own model (stages/fidelity.toml `[profiles]`) equals the pb model that
//! pipeline.toml really builds for that profile (so `profile = "quick"` rungs are the quick
//! model); every rung of every profile's ladder is a valid model of that profile's chain (so a changed scene is caught here, not at run
//! time); the standard ladder contains the standard and the quick profiles' models; the JSON-path
//! overrides refuse unknown paths and wrong types; a "gamma unscaled" rung has
//! γ_sim = γ k^p exactly; bad parameters are one-line input errors.

use repro::pipeline::config::PipelineConfig;
use repro::stages::calibration::DemModel;
use repro::stages::fidelity::{apply_overrides, mean_sd, overridden_model, rung_model, FidelityParams, Overrides};
use repro::stages::pb::PbParams;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn pb_model(cfg: &PipelineConfig, profile: &str) -> DemModel {
    let p: PbParams = cfg.stage_params(root(), "pb", Some(profile)).unwrap().parse().unwrap();
    p.model
}

fn fidelity(cfg: &PipelineConfig, profile: &str) -> FidelityParams {
    cfg.stage_params(root(), "fidelity", Some(profile)).unwrap().parse().unwrap()
}

#[test]
fn declared_profile_models_equal_the_pb_models_of_pipeline_toml() {
    let cfg = PipelineConfig::load(root()).unwrap();
    let names = ["quick", "standard", "paper"];
    for run in names {
        let base = pb_model(&cfg, run);
        let f = fidelity(&cfg, run);
        assert!(f.profiles.contains_key("quick") && f.profiles.contains_key("standard"), "{run}: profiles missing");
        for (q, o) in &f.profiles {
            let want = pb_model(&cfg, q);
            let got = overridden_model(&base, o).unwrap();
            assert_eq!(got, want, "running {run}: declared model of profile {q} differs from its pb model");
        }
    }
}

#[test]
fn every_rung_of_every_profile_is_a_valid_model_and_the_ladders_hold_their_profiles() {
    let cfg = PipelineConfig::load(root()).unwrap();
    for run in ["quick", "standard", "paper"] {
        let base = pb_model(&cfg, run);
        let f = fidelity(&cfg, run);
        let reference = overridden_model(&base, &f.reference).unwrap();
        let rungs: Vec<DemModel> = f
            .rungs
            .iter()
            .map(|r| rung_model(&base, &f, r).unwrap_or_else(|e| panic!("{run} / {}: {e}", r.name)).0)
            .collect();
        // Each rung differs from the reference (else it measures nothing).
        for (r, m) in f.rungs.iter().zip(&rungs) {
            assert!(*m != reference, "{run} / {}: identical to the reference", r.name);
        }
        // A rung named "gamma unscaled" has gamma_sim = gamma k^p (no stiffness factor).
        for (r, m) in f.rungs.iter().zip(&rungs) {
            if r.name.contains("gamma unscaled") {
                let k = m.mix.coarse_graining;
                let want = k.powf(m.reduction.surface_energy_cg_exponent);
                approx::assert_relative_eq!(m.reduction.gamma_scale(k), want, max_relative = 1e-12);
                assert!(m.reduction.stiffness_scale < 1.0);
            }
        }
        let own = f.profiles.get(run).map(|o| overridden_model(&base, o).unwrap()).unwrap_or_else(|| base.clone());
        // The quick ladder runs the cheaper cylinder scene (docs/fidelity.md): only the
        // standard ladder is required to hold its own model and the quick one.
        if run == "standard" {
            assert!(rungs.contains(&own), "{run}: no rung equals the {run} profile's own model");
        }
        if run == "standard" {
            let quick = overridden_model(&base, &f.profiles["quick"]).unwrap();
            assert!(rungs.contains(&quick), "standard ladder lacks the quick model");
        }
    }
}

#[test]
fn overrides_set_existing_paths_and_refuse_unknown_ones() {
    let cfg = PipelineConfig::load(root()).unwrap();
    let base = pb_model(&cfg, "standard");
    let mut o = Overrides::new();
    o.insert("scene.particles".into(), serde_json::json!(777.0));
    o.insert("reduction.rolling_model".into(), serde_json::json!("epsd"));
    let m = overridden_model(&base, &o).unwrap();
    assert_eq!(m.scene.particles, 777.0);
    assert_eq!(m.reduction.rolling_model, "epsd");
    assert_eq!(m.mix, base.mix);

    let mut bad = Overrides::new();
    bad.insert("scene.particels".into(), serde_json::json!(1.0));
    let e = overridden_model(&base, &bad).unwrap_err();
    assert!(e.contains("scene.particels"), "{e}");
    let mut bad = Overrides::new();
    bad.insert("scene.particles.x".into(), serde_json::json!(1.0));
    assert!(apply_overrides(&serde_json::to_value(&base).unwrap(), &bad).is_err());
    let mut bad = Overrides::new();
    bad.insert("reduction.rolling_model".into(), serde_json::json!("cdtx"));
    assert!(overridden_model(&base, &bad).unwrap_err().contains("rolling_model"));
    let mut bad = Overrides::new();
    bad.insert("scene.particles".into(), serde_json::json!("many"));
    assert!(overridden_model(&base, &bad).is_err());
}

#[test]
fn mean_and_sample_sd_match_the_textbook_values() {
    let (m, s) = mean_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
    assert_eq!(m, 5.0);
    approx::assert_relative_eq!(s, (32.0f64 / 7.0).sqrt(), max_relative = 1e-12);
    assert!(mean_sd(&[1.0]).1.is_nan());
}

#[test]
fn bad_parameters_are_input_errors() {
    let good = std::fs::read_to_string(root().join("stages/fidelity.toml")).unwrap();
    let parse = |text: &str| {
        let t: toml::Table = toml::from_str(text).unwrap();
        repro::pipeline::Params::new(t, "stages/fidelity.toml").parse::<FidelityParams>()
    };
    assert!(parse(&good).is_ok());
    let e = parse(&good.replace("seeds = [5001, 5002]", "seeds = [5001]")).unwrap_err();
    assert_eq!(e.key, "seeds");
    let e = parse(&good.replace("point = \"ga\"", "point = \"gaa\"")).unwrap_err();
    assert_eq!(e.key, "point");
    let e = parse(&good.replace("name = \"N 1500\"", "name = \"k 60\"")).unwrap_err();
    assert!(e.key.starts_with("rungs["), "{e}");
    let e = parse(&good.replace("profile = \"quick\"", "profile = \"quik\"")).unwrap_err();
    assert!(e.key.ends_with("profile"), "{e}");
}
