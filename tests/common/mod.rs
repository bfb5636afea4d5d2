//! Fixtures shared by the test crates (`#[path = "../common/mod.rs"] mod common;` in
//! each crate's `main.rs`; a crate uses what it needs).
#![allow(dead_code)]

pub mod dem;

use repro::scenes::aor::{DemReduction, PowderModel, Solid, Solids};
use repro::scenes::contact_table::ContactTable;
use repro::scenes::powder_mix::{MixScaling, Powder};

/// Table 1's solids (E, ν, density) for PEEK, CF and glass.
pub fn solids() -> Solids {
    Solids {
        peek: Solid { youngs_modulus: 3.6e9, poisson: 0.38, density: 1300.0 },
        cf: Solid { youngs_modulus: 15e9, poisson: 0.2, density: 1760.0 },
        glass: Solid { youngs_modulus: 61e9, poisson: 0.2, density: 2230.0 },
    }
}

/// The chain's default reductions: stiffness × 1e-4, γ rescaled (p = 1, q = 0.4), dt = 0.25 T_R, CDT.
pub fn red() -> DemReduction {
    DemReduction {
        stiffness_scale: 1e-4,
        surface_energy_cg_exponent: 1.0,
        surface_energy_stiffness_exponent: 0.4,
        dt_rayleigh_fraction: 0.25,
        dt_damping_rule: true,
        rolling_model: "cdt".into(),
    }
}

/// The scene tests' PEEK sizes: 50 diameters from 40 to 55 µm, narrow and deterministic.
fn peek_diameters_um() -> Vec<f64> {
    (0..50).map(|i| 40.0 + 0.3 * i as f64).collect()
}

/// A PEEK-only powder of [`peek_diameters_um`] (its one CF length is never drawn).
pub fn peek_powder() -> Powder {
    Powder {
        peek_diameters_um: peek_diameters_um(),
        cf_lengths_um: vec![20.0],
        cf_mass_fraction: 0.0,
        peek_density: 1300.0,
        cf_density: 1760.0,
    }
}

/// The PEEK sizes of [`peek_diameters_um`] with CF lengths from 10 to 40 µm, at CF mass
/// fraction `cf`.
pub fn peek_cf_powder(cf: f64) -> Powder {
    Powder {
        peek_diameters_um: peek_diameters_um(),
        cf_lengths_um: (0..30).map(|i| 10.0 + i as f64).collect(),
        cf_mass_fraction: cf,
        peek_density: 1300.0,
        cf_density: 1760.0,
    }
}

/// The scene tests' powder scaling: 40× coarse-graining (CF 4× more), 7 µm fibres of at
/// most `cf_max_spheres` spheres, PEEK kept from 10 to 300 µm.
pub fn mix(cf_max_spheres: usize) -> MixScaling {
    MixScaling {
        coarse_graining: 40.0,
        cf_extra_coarse_graining: 4.0,
        cf_fibre_diameter_um: 7.0,
        cf_min_length_um: 7.0,
        cf_max_spheres,
        peek_min_diameter_um: 10.0,
        peek_max_diameter_um: 300.0,
    }
}

/// The simulated powder of Table 1's solids with these reductions, samples and contacts.
pub fn model(reduction: DemReduction, mix: MixScaling, powder: Powder, contacts: ContactTable) -> PowderModel {
    PowderModel { solids: solids(), powder, contacts, reduction, mix }
}

/// The psd stage's samples (PEEK diameters, CF lengths, µm) for the pipeline `p`'s profile,
/// from a run of the stage into a temporary directory.
pub fn psd_samples(p: &repro::pipeline::Pipeline) -> (Vec<f64>, Vec<f64>) {
    use repro::pipeline::Stage;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = tempfile::tempdir().unwrap();
    let ctx = repro::pipeline::StageContext::new(
        p.params("psd").unwrap().clone(),
        out.path().to_path_buf(),
        std::collections::BTreeMap::new(),
        root.join("paper_tables"),
        true,
    );
    repro::stages::psd::Psd.run(&ctx).unwrap();
    let read = |f: &str| repro::artifacts::psd_samples::read(&out.path().join(f)).unwrap();
    (read("peek_samples.csv"), read("cf_samples.csv"))
}
