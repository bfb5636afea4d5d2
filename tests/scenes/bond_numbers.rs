//! The same powder pair has the same granular Bond number in every scene that uses the
//! calibrated contacts (repro::scenes::bond): the AOR pour and the cup (coarse-grained by
//! k, stiffness × s; both take the model's funnel table) and the deposition (real grain
//! sizes, another stiffness), on every shipped profile. Each scene's Bond number is
//! computed from what the scene itself simulates: the surface energy in its engine
//! interaction table, its fibre member spheres (CF, as drawn or built) and the D50v of the
//! PEEK size distribution it draws from (the psd samples within its own cut-offs, scaled
//! by its own k). The D50v of the few hundred grains one deposition scene actually holds is
//! printed beside it (a few % off: finite draws).

use repro::calibration::{ModelFile, ModelInputs};
use repro::dem::{InteractionTable, Particles};
use repro::pipeline::Pipeline;
use repro::scenes::bond::{bond_number, PowderPair, RepresentativeSphere, SceneSpheres};
use repro::scenes::contact_table::{ContactTable, Phase};
use repro::scenes::deposition::{self as dep, PairContact};
use repro::scenes::powder_mix::Grain;
use std::collections::BTreeMap;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Real (calibrated) surface energies of the three powder pairs, J/m².
const GAMMA: [(PowderPair, f64); 3] =
    [(PowderPair::PeekPeek, 0.005), (PowderPair::PeekCf, 0.003), (PowderPair::CfCf, 0.002)];

fn gamma(pair: PowderPair) -> f64 {
    GAMMA.iter().find(|(p, _)| *p == pair).unwrap().1
}

/// The Bond number of each powder pair in a scene: its table's simulated γ at its spheres.
fn bond_numbers(table: &InteractionTable, peek: u16, cf: u16, spheres: SceneSpheres) -> [f64; 3] {
    let g = repro::dem::SimParams::default().gravity.norm();
    PowderPair::ALL.map(|pair| {
        let (i, j) = match pair {
            PowderPair::PeekPeek => (peek, peek),
            PowderPair::PeekCf => (peek, cf),
            PowderPair::CfCf => (cf, cf),
        };
        let (a, b) = spheres.of(pair);
        bond_number(table.get(i as usize, j as usize).coeff.surface_energy, a, b, g)
    })
}

/// PEEK at the D50v of `peek_diameters`, CF at the fibre member radius `cf_radius`.
fn spheres(peek_diameters: &[f64], cf_radius: f64, densities: (f64, f64)) -> SceneSpheres {
    SceneSpheres {
        peek: RepresentativeSphere::volume_median(peek_diameters, densities.0),
        cf: RepresentativeSphere { radius: cf_radius, density: densities.1 },
    }
}

/// The psd samples (µm) within [min, max] µm, × k, in m.
fn kept_diameters(samples_um: &[f64], min_um: f64, max_um: f64, k: f64) -> Vec<f64> {
    samples_um.iter().filter(|d| **d >= min_um && **d <= max_um).map(|d| d * 1e-6 * k).collect()
}

/// The built deposition scene's spheres: PEEK free spheres, CF clump members.
fn deposition_spheres(p: &Particles, densities: (f64, f64)) -> SceneSpheres {
    let peek: Vec<f64> = (0..p.len()).filter(|&i| p.material[i] == dep::PEEK).map(|i| 2.0 * p.radius[i]).collect();
    let cf = (0..p.len()).find(|&i| p.material[i] == dep::CF).map(|i| p.radius[i]).unwrap();
    spheres(&peek, cf, densities)
}

#[test]
fn each_powder_pair_has_one_bond_number_in_every_scene() {
    for profile in ["quick", "standard", "paper"] {
        let p = Pipeline::load(root(), Some(profile), repro::stages::registry()).unwrap();
        let (peek_um, cf_um) = crate::common::psd_samples(&p);
        let pb: repro::stages::pb::PbParams = p.params("pb").unwrap().parse().unwrap();
        let inputs = ModelInputs {
            solids: pb.materials,
            mu: BTreeMap::new(),
            e: BTreeMap::new(),
            peek_diameters_um: peek_um.clone(),
            cf_lengths_um: cf_um.clone(),
        };
        let model_file = ModelFile { model: pb.model.clone(), inputs };
        let densities = (pb.materials.peek.density, pb.materials.cf.density);

        // The AOR pour and the cup: the model's table, the grains it draws.
        let mut contacts = ContactTable::uniform(repro::dem::material::PairCoefficients {
            restitution: 0.5,
            sliding_friction: 0.5,
            rolling_friction: 0.1,
            surface_energy: 0.0,
        });
        for (pair, phases) in [
            (PowderPair::PeekPeek, (Phase::Peek, Phase::Peek)),
            (PowderPair::PeekCf, (Phase::Peek, Phase::Cf)),
            (PowderPair::CfCf, (Phase::Cf, Phase::Cf)),
        ] {
            contacts.get_mut(phases).unwrap().surface_energy = gamma(pair);
        }
        let model = model_file.powder_model(0.3, contacts);
        let table = repro::scenes::funnel::funnel_table(&model.contacts, model.materials(), model.gamma_scale());
        let d = model.median_diameter();
        let grains = model.draw(3000.0 * d * d * d, 7).unwrap();
        let mix = &pb.model.mix;
        let aor_peek_d =
            kept_diameters(&peek_um, mix.peek_min_diameter_um, mix.peek_max_diameter_um, mix.coarse_graining);
        let cf_r = grains
            .iter()
            .find_map(|g| match g {
                Grain::Fibre { r, .. } => Some(*r),
                _ => None,
            })
            .unwrap();
        let aor = bond_numbers(&table, 0, 1, spheres(&aor_peek_d, cf_r, densities));

        // The deposition, built (not run) for CF30 with the calibration's Bond reference.
        let dp: repro::stages::deposition::DepositionStageParams = p.params("deposition").unwrap().parse().unwrap();
        let solid = |e: &repro::materials::Elastic| repro::dem::Material {
            name: "m".into(),
            density: e.density,
            youngs_modulus: e.youngs_modulus,
            poisson: e.poisson,
        };
        let solids = dep::Solids {
            peek: solid(&dp.materials["peek"]),
            cf: solid(&dp.materials["cf"]),
            glass: solid(&dp.materials["glass"]),
        };
        let pc = |gamma| PairContact { mu: 0.5, e: 0.5, mu_r: 0.1, gamma };
        let dep_contacts = dep::Contacts {
            peek_peek: pc(gamma(PowderPair::PeekPeek)),
            peek_cf: pc(gamma(PowderPair::PeekCf)),
            cf_cf: pc(gamma(PowderPair::CfCf)),
            peek_glass: pc(0.0),
            cf_glass: pc(0.0),
            bond: model_file.bond_reference(),
        };
        let powder = dep::Powder { name: "PEEK/CF_30wt%".into(), cf_mass_fraction: 0.3 };
        let sc = dep::build(&dp.scene, &solids, &dep_contacts, &powder, &peek_um, &cf_um, 1).unwrap();
        let built = deposition_spheres(&sc.world.particles, densities);
        let dep_peek_d = kept_diameters(&peek_um, dp.scene.peek_min_diameter_um, dp.scene.peek_max_diameter_um, 1.0);
        let deposition =
            bond_numbers(&sc.world.table, dep::PEEK, dep::CF, spheres(&dep_peek_d, built.cf.radius, densities));
        let of_samples = RepresentativeSphere::volume_median(&dep_peek_d, densities.0);
        println!(
            "{profile:<9} deposition PEEK D50v of the samples {:.2} um, of the {} PEEK spheres built {:.2} um",
            2e6 * of_samples.radius,
            sc.counts.0,
            2e6 * built.peek.radius,
        );
        for (k, pair) in PowderPair::ALL.iter().enumerate() {
            let ratio = deposition[k] / aor[k];
            println!(
                "{profile:<9} {:<10} Bo AOR/cup {:.4e}  deposition {:.4e}  ratio {ratio:.3}",
                pair.label(),
                aor[k],
                deposition[k]
            );
            assert!((ratio - 1.0).abs() < 1e-9, "{profile} {}: deposition / AOR Bond number {ratio}", pair.label());
        }
    }
}
