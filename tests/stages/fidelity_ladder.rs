//! The `fidelity` stage's ladder against the shipped configuration: every profile's
//! declared own model (stages/fidelity.toml `[profiles]`) equals the pb model that
//! pipeline.toml really builds for that profile (so `profile = "quick"` rungs are the quick
//! model); every rung of every profile's ladder is a valid model of that profile's chain (so a changed scene is caught here, not at run
//! time); the standard ladder contains the standard and the quick profiles' models; the JSON-path
//! overrides refuse unknown paths and wrong types; a "gamma unscaled" rung has
//! γ_sim = γ k^p exactly; bad parameters are one-line input errors. The same for the
//! deposition ladder: declared deposition models equal pipeline.toml's per profile, every
//! rung is a valid scene and each profile's ladder holds its own model.

use repro::calibration::DemModel;
use repro::pipeline::canonical::table_to_json;
use repro::pipeline::config::PipelineConfig;
use repro::stages::pb::PbParams;
use repro::studies::fidelity::deposition::{
    contacts_from, deposition_base, deposition_model, deposition_rung_model, powder_from_params, solids_from_params,
};
use repro::studies::fidelity::{apply_overrides, mean_sd, overridden_model, rung_model, FidelityParams, Overrides};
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
    // A rung's own seeds: 2..=64 distinct, like the ladder's.
    let e = parse(&good.replace("name = \"N 1500\"", "name = \"N 1500\"\nseeds = [7]")).unwrap_err();
    assert_eq!(e.key, "rungs[2].seeds", "{e}");
    let p = parse(&good.replace("name = \"N 1500\"", "name = \"N 1500\"\nseeds = [7, 8, 9]")).unwrap();
    assert_eq!(p.rungs[2].seeds(&p.seeds), &[7, 8, 9]);
    assert_eq!(p.rungs[1].seeds(&p.seeds), &p.seeds[..]);
    let e = parse(&good.replace("profile = \"quick\"", "profile = \"quik\"")).unwrap_err();
    assert!(e.key.ends_with("profile"), "{e}");
}

// ---- the deposition ladder ----

fn depo_base(cfg: &PipelineConfig, profile: &str) -> serde_json::Value {
    let p = cfg.stage_params(root(), "deposition", Some(profile)).unwrap();
    deposition_base(&table_to_json(p.table())).unwrap()
}

#[test]
fn declared_deposition_profile_models_equal_the_deposition_models_of_pipeline_toml() {
    let cfg = PipelineConfig::load(root()).unwrap();
    for run in ["quick", "standard", "paper"] {
        let base = depo_base(&cfg, run);
        let d = fidelity(&cfg, run).deposition.unwrap_or_else(|| panic!("{run}: no deposition ladder"));
        assert!(d.profiles.contains_key("quick") && d.profiles.contains_key("standard"), "{run}");
        for (q, o) in &d.profiles {
            let want = deposition_model(&depo_base(&cfg, q), &Overrides::new()).unwrap();
            let got = deposition_model(&base, o).unwrap();
            assert_eq!(got, want, "running {run}: declared deposition model of {q} differs from pipeline.toml's");
        }
    }
}

#[test]
fn every_deposition_rung_is_valid_and_the_ladders_hold_their_profiles() {
    let cfg = PipelineConfig::load(root()).unwrap();
    for run in ["quick", "standard", "paper"] {
        let base = depo_base(&cfg, run);
        let d = fidelity(&cfg, run).deposition.unwrap();
        // The powder is one of the deposition stage's.
        let sp = table_to_json(cfg.stage_params(root(), "deposition", Some(run)).unwrap().table());
        powder_from_params(&sp, &d.powder).unwrap();
        let reference = deposition_model(&base, &d.reference).unwrap();
        let rungs: Vec<_> = d
            .rungs
            .iter()
            .map(|r| deposition_rung_model(&base, &d, r).unwrap_or_else(|e| panic!("{run} / {}: {e}", r.name)).0)
            .collect();
        for (r, m) in d.rungs.iter().zip(&rungs) {
            assert!(*m != reference, "{run} / {}: identical to the reference", r.name);
        }
        let own = deposition_model(&base, &Overrides::new()).unwrap();
        assert!(rungs.contains(&own), "{run}: no deposition rung equals the {run} profile's own model");
        if run != "paper" {
            for q in ["quick", "standard"] {
                let m = deposition_model(&base, &d.profiles[q]).unwrap();
                assert!(rungs.contains(&m), "{run}: the deposition ladder lacks the {q} model");
            }
        }
    }
}

#[test]
fn deposition_overrides_set_scene_and_layer_keys_and_refuse_unknown_ones() {
    let cfg = PipelineConfig::load(root()).unwrap();
    let base = depo_base(&cfg, "standard");
    let mut o = Overrides::new();
    o.insert("scene.width_mm".into(), serde_json::json!(0.3));
    o.insert("scene.rolling".into(), serde_json::json!("epsd"));
    o.insert("layer.sections".into(), serde_json::json!(7));
    let m = deposition_model(&base, &o).unwrap();
    let b = deposition_model(&base, &Overrides::new()).unwrap();
    assert_eq!(m.scene.width_mm, 0.3);
    assert_eq!(m.layer.sections, 7);
    assert_ne!(m.scene.rolling, b.scene.rolling);
    assert_eq!(m.scene.groove_depth_mm, b.scene.groove_depth_mm);
    let mut bad = Overrides::new();
    bad.insert("scene.widht_mm".into(), serde_json::json!(0.3));
    assert!(deposition_model(&base, &bad).unwrap_err().contains("scene.widht_mm"));
    let mut bad = Overrides::new();
    bad.insert("scene.rolling".into(), serde_json::json!("spring"));
    assert!(deposition_model(&base, &bad).is_err());
    // An invalid value is refused by the scene's own validation.
    let mut bad = Overrides::new();
    bad.insert("scene.width_mm".into(), serde_json::json!(-1.0));
    assert!(deposition_model(&base, &bad).is_err());
}

#[test]
fn deposition_inputs_are_read_from_the_stage_records_or_refused() {
    let cfg = PipelineConfig::load(root()).unwrap();
    let sp = table_to_json(cfg.stage_params(root(), "deposition", Some("standard")).unwrap().table());
    assert!(powder_from_params(&sp, "PEEK/CF_99wt%").unwrap_err().contains("PEEK/CF_99wt%"));
    let s = solids_from_params(&sp).unwrap();
    assert!(s.cf.youngs_modulus > s.peek.youngs_modulus);
    // contacts.json as the deposition stage writes it, then read back through its type.
    let pair = |mu: f64| {
        serde_json::json!({"mu": mu, "e": 0.5, "rolling_friction": 0.1, "surface_energy": 0.002,
        "surface_energy_simulated": 0.0001, "bond_number": 0.5})
    };
    let factors: serde_json::Map<String, serde_json::Value> = [
        "peek_peek_rolling",
        "peek_cf_rolling",
        "cf_cf_rolling",
        "peek_glass_rolling",
        "cf_glass_rolling",
        "peek_peek_surface_energy",
        "peek_cf_surface_energy",
        "cf_cf_surface_energy",
    ]
    .iter()
    .map(|k| (k.to_string(), serde_json::json!(0.1)))
    .collect();
    let mut j = serde_json::json!({"contacts_source": "table10", "factors": factors, "factor_source": {},
        "mu_source": "m", "e_source": "e", "glass_surface_energy": "0",
        "bond_reference": {"peek_peek": 40.0, "peek_cf": 60.0, "cf_cf": 90.0}, "bond_reference_source": "toy",
        "pairs": {"PEEK-PEEK": pair(0.1), "CF-PEEK": pair(0.2), "CF-CF": pair(0.3),
        "PEEK-glass": pair(0.4), "CF-glass": pair(0.5)}});
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("contacts.json");
    let read = |j: &serde_json::Value| {
        std::fs::write(&path, j.to_string()).unwrap();
        repro::artifacts::DepositionContacts::read(&path)
    };
    let c = contacts_from(&read(&j).unwrap()).unwrap();
    assert_eq!((c.peek_peek.mu, c.peek_cf.mu, c.cf_cf.mu, c.peek_glass.mu, c.cf_glass.mu), (0.1, 0.2, 0.3, 0.4, 0.5));
    assert_eq!(c.cf_cf.gamma, 0.002);
    assert_eq!((c.bond.peek_peek, c.bond.peek_cf, c.bond.cf_cf), (40.0, 60.0, 90.0));
    // A pair missing is refused naming it; a coefficient that is not a number, at reading.
    let mut missing = read(&j).unwrap();
    missing.pairs.remove("CF-CF");
    assert!(contacts_from(&missing).unwrap_err().contains("CF-CF"));
    let mut no_bond = read(&j).unwrap();
    no_bond.bond_reference.cf_cf = 0.0;
    assert!(contacts_from(&no_bond).unwrap_err().contains("cf_cf"));
    j["pairs"]["CF-CF"]["e"] = serde_json::json!("high");
    assert!(read(&j).unwrap_err().to_string().contains("contacts.json"));
}

#[test]
fn a_bad_deposition_ladder_is_an_input_error() {
    let good = std::fs::read_to_string(root().join("stages/fidelity.toml")).unwrap();
    let parse = |text: &str| {
        let t: toml::Table = toml::from_str(text).unwrap();
        repro::pipeline::Params::new(t, "stages/fidelity.toml").parse::<FidelityParams>()
    };
    let e = parse(&good.replace("seeds = [1, 2, 3]", "seeds = [1]")).unwrap_err();
    assert_eq!(e.key, "deposition.seeds");
    let e = parse(&good.replace("name = \"E x 2e-5\"", "name = \"EPSD\"")).unwrap_err();
    assert!(e.key.starts_with("deposition.rungs["), "{e}");
    let e = parse(&good.replace("powder = \"PEEK/CF_30wt%\"", "powder = \" \"")).unwrap_err();
    assert_eq!(e.key, "deposition.powder");
}

#[test]
fn an_empty_aor_ladder_is_allowed_only_beside_a_deposition_ladder() {
    let parse = |text: &str| {
        let t: toml::Table = toml::from_str(text).unwrap();
        repro::pipeline::Params::new(t, "stages/fidelity.toml").parse::<FidelityParams>()
    };
    let head = "cf_mass_fraction = 0.3\nseeds = [1, 2]\npoint = \"ga\"\nrungs = []\n";
    assert_eq!(parse(head).unwrap_err().key, "rungs");
    let depo = "[deposition]\npowder = \"PEEK\"\nseeds = [1, 2]\nrungs = [{ name = \"a\", overrides = { \"scene.width_mm\" = 0.3 } }]\n";
    let p = parse(&format!("{head}{depo}")).unwrap();
    assert!(p.rungs.is_empty() && p.deposition.is_some());
}
