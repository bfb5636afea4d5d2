//! The default cost limits (`--max-steps 1e9`, `--max-memory 8G`) let every shipped
//! profile run: the estimates of each stage's largest run, made by the same code that
//! refuses a run, are printed and checked against the defaults. `cargo test --release
//! --test stages cost_limits -- --nocapture` prints the table docs/pipeline.md quotes.

use repro::calibration::{DemModel, ModelFile, ModelInputs};
use repro::limits::{CostLimits, DEM_BYTES_PER_SPHERE, FEM_BYTES_PER_ELEMENT};
use repro::pipeline::Pipeline;
use std::collections::BTreeMap;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn line(profile: &str, what: &str, steps: f64, bytes: f64) {
    println!("{profile:<9} {what:<44} {steps:>10.3e} steps {:>12}", repro::limits::bytes(bytes));
    let l = CostLimits::default();
    assert!(steps <= l.max_steps as f64, "{profile} {what}: {steps:e} steps");
    assert!(bytes <= l.max_memory as f64, "{profile} {what}: {bytes:e} B");
}

#[test]
fn every_shipped_profile_fits_the_default_limits() {
    for profile in ["quick", "standard", "paper"] {
        let p = Pipeline::load(root(), Some(profile), repro::stages::registry()).unwrap();
        // Every stage's own check (tables, static costs: incline, restitution, stability).
        p.check_plan(p.order()).unwrap_or_else(|e| panic!("{profile}: {e}"));
        // The static costs, printed.
        let inc: repro::stages::incline::InclineParams = p.params("incline").unwrap().parse().unwrap();
        let c = inc.cost();
        line(profile, "incline: tilting plane", c.steps, c.memory);
        let rest: repro::stages::restitution::RestitutionParams = p.params("restitution").unwrap().parse().unwrap();
        for pair in &rest.pair {
            let (spec, sp) = rest.spec(pair);
            let n = spec.estimated_elements();
            let dt = sp.cfl_safety * repro::fem::solver::critical_dt(&spec.problem(), &sp);
            line(
                profile,
                &format!("restitution: FEM {}", pair.name),
                (sp.end_time / dt).ceil(),
                n * FEM_BYTES_PER_ELEMENT,
            );
        }
        // The costs known only once psd has run: the AOR chain, bulk density, fidelity.
        let (peek, cf) = crate::common::psd_samples(&p);
        let pb: repro::stages::pb::PbParams = p.params("pb").unwrap().parse().unwrap();
        // e per pair as the shipped profiles pass it downstream (Table 4, `downstream =
        // "paper"`): the damped stable step depends on it.
        let e: BTreeMap<String, f64> = [
            ("PEEK-PEEK", 0.2746),
            ("PEEK-CF", 0.2695),
            ("CF-CF", 0.0841),
            ("PEEK-glass", 0.2730),
            ("CF-glass", 0.0847),
        ]
        .map(|(k, v)| (k.to_string(), v))
        .into();
        let inputs = ModelInputs {
            solids: pb.materials,
            mu: BTreeMap::new(),
            e,
            peek_diameters_um: peek.clone(),
            cf_lengths_um: cf.clone(),
        };
        let aor = |m: &DemModel, w: f64, what: &str| {
            let mf = ModelFile { model: m.clone(), inputs: inputs.clone() };
            let c = repro::scenes::aor::estimated_cost(
                &m.scene,
                &m.reduction,
                &m.mix,
                &inputs.solids,
                &mf.powder(w),
                mf.damped_step_factor(w),
            );
            line(profile, what, c.steps, c.spheres * DEM_BYTES_PER_SPHERE);
            repro::calibration::check_cost(&mf, w, &CostLimits::default()).unwrap();
        };
        aor(&pb.model, 0.5, "pb/bbd/ga/aor_verify: AOR case, CF 50 %");
        let fid: repro::studies::fidelity::FidelityParams = p.params("fidelity").unwrap().parse().unwrap();
        let reference = repro::studies::fidelity::overridden_model(&pb.model, &fid.reference).unwrap();
        aor(&reference, fid.cf_mass_fraction, "fidelity: AOR reference");
        for r in &fid.rungs {
            let (m, _) = repro::studies::fidelity::rung_model(&pb.model, &fid, r).unwrap();
            let mf = ModelFile { model: m, inputs: inputs.clone() };
            repro::calibration::check_cost(&mf, fid.cf_mass_fraction, &CostLimits::default())
                .unwrap_or_else(|e| panic!("{profile} fidelity rung {}: {e}", r.name));
        }
        let bd: repro::stages::bulk_density::BulkDensityStageParams =
            p.params("bulk_density").unwrap().parse().unwrap();
        let mf = ModelFile { model: pb.model.clone(), inputs: inputs.clone() };
        let (spheres, _, steps) = repro::scenes::powder_bulk_density::estimated_cost(
            &bd.scene,
            &pb.model.reduction,
            &pb.model.mix,
            &inputs.solids,
            &mf.powder(0.5),
            mf.damped_step_factor(0.5),
        );
        line(profile, "bulk_density: pour, CF 50 %", steps, spheres * DEM_BYTES_PER_SPHERE);
        let dep: repro::stages::deposition::DepositionStageParams = p.params("deposition").unwrap().parse().unwrap();
        let solids = repro::scenes::deposition::Solids {
            peek: solid(&dep.materials["peek"]),
            cf: solid(&dep.materials["cf"]),
            glass: solid(&dep.materials["glass"]),
        };
        for pw in &dep.powders {
            let powder =
                repro::scenes::deposition::Powder { name: pw.name.clone(), cf_mass_fraction: pw.cf_mass_fraction };
            let n = repro::scenes::deposition::expected_spheres(&dep.scene, &solids, &powder, &peek, &cf);
            // The steps from the scene built for the first seed (not run), as the stage checks them.
            let contacts = contacts(mf.bond_reference());
            let sc =
                repro::scenes::deposition::build(&dep.scene, &solids, &contacts, &powder, &peek, &cf, dep.seeds[0])
                    .unwrap();
            let built = sc.world.particles.len() as f64;
            assert!((built / n - 1.0).abs() < 0.1, "{profile} {}: {built} spheres built, {n} expected", pw.name);
            line(profile, &format!("deposition: {}", pw.name), sc.max_steps() as f64, n * DEM_BYTES_PER_SPHERE);
        }
    }
}

fn solid(e: &repro::materials::Elastic) -> repro::dem::Material {
    repro::dem::Material { name: "m".into(), density: e.density, youngs_modulus: e.youngs_modulus, poisson: e.poisson }
}

/// Contacts of the shipped deposition parameters' order of magnitude (the cost does not
/// depend on them but through the damped time step: Table 4's e).
fn contacts(bond: repro::scenes::bond::BondReference) -> repro::scenes::deposition::Contacts {
    use repro::scenes::deposition::PairContact;
    let c = |mu: f64, e: f64| PairContact { mu, e, mu_r: 0.1, gamma: 0.01 };
    repro::scenes::deposition::Contacts {
        peek_peek: c(0.4689, 0.2746),
        peek_cf: c(0.4726, 0.2695),
        cf_cf: c(0.3833, 0.0841),
        peek_glass: c(0.1429, 0.2730),
        cf_glass: c(0.1021, 0.0847),
        bond,
    }
}
