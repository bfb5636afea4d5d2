//! Insertion: no overlaps, inside the region, reproducible from the seed, mass fractions
//! respected, fibres as rigid clumps.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use repro::dem::insertion::{place, sample_sizes, Component, Region};
use repro::dem::V3;
use repro::scenes::load_scene;

#[test]
fn spheres_fill_a_cylinder_without_overlap_reproducibly() {
    let region = Region::Cylinder { center: V3::zeros(), radius: 5e-3, z_min: 0.0, z_max: 1e-2 };
    let comps = vec![
        Component {
            fibre_radius: None,
            material: 0,
            density: 1300.0,
            mass_fraction: 0.7,
            radii: vec![2e-4, 3e-4, 4e-4],
        },
        Component { fibre_radius: None, material: 1, density: 1760.0, mass_fraction: 0.3, radii: vec![1e-4, 1.5e-4] },
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let sizes = sample_sizes(&comps, 0.3 * region.volume(), &mut rng);
    let radii: Vec<f64> = sizes.iter().map(|s| s.1).collect();
    let a = place(&region, &radii, &[], 42, 10000).unwrap();
    let b = place(&region, &radii, &[], 42, 10000).unwrap();
    assert_eq!(a, b, "same seed, same positions");
    for (i, x) in a.iter().enumerate() {
        let r = radii[i];
        assert!((x.x * x.x + x.y * x.y).sqrt() + r <= 5e-3 + 1e-15 && x.z >= r && x.z <= 1e-2 - r);
        for (j, y) in a.iter().enumerate().skip(i + 1) {
            assert!((x - y).norm() >= r + radii[j], "overlap {i} {j}");
        }
    }
    let mass = |c: usize| -> f64 {
        sizes
            .iter()
            .filter(|s| s.0 == c)
            .map(|s| comps[c].density * 4.0 / 3.0 * std::f64::consts::PI * s.1.powi(3))
            .sum()
    };
    let w1 = mass(1) / (mass(0) + mass(1));
    assert!((w1 - 0.3).abs() < 0.02, "mass fraction {w1}");
}

#[test]
fn fibres_and_spheres_insert_as_clumps_at_their_mass_fractions() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"
[sim]
dt_rayleigh_fraction = 0.2
steps = 1
output_every = 1
[[material]]
name = "peek"
density = 1300.0
youngs_modulus = 1e7
poisson = 0.38
[[material]]
name = "cf"
density = 1760.0
youngs_modulus = 4e7
poisson = 0.2
[[interaction]]
pair = ["peek", "peek"]
restitution = 0.27
sliding_friction = 0.47
[[interaction]]
pair = ["peek", "cf"]
restitution = 0.27
sliding_friction = 0.47
[[interaction]]
pair = ["cf", "cf"]
restitution = 0.08
sliding_friction = 0.38
[[insert]]
region = "box"
min = [0.0, 0.0, 0.0]
max = [3e-4, 3e-4, 3e-4]
solid_fraction = 0.15
seed = 5
[[insert.component]]
material = "peek"
mass_fraction = 0.7
sizes_csv = "peek.csv"
[[insert.component]]
material = "cf"
mass_fraction = 0.3
sizes_csv = "cf.csv"
fibre_diameter = 7e-6
"#;
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    std::fs::write(dir.path().join("peek.csv"), "size_um\n40\n50\n60\n").unwrap();
    std::fs::write(dir.path().join("cf.csv"), "size_um\n30\n60\n90\n").unwrap();
    let mut s = load_scene(&dir.path().join("s.toml")).unwrap();
    let w = &s.world;
    // The fibre volume counts capsules; the sphere line has waists, so the realised
    // fibre mass fraction falls a few per cent short of the requested 0.3.
    assert!(w.bodies.len() > 10, "fibres become clumps: {}", w.bodies.len());
    let p = &w.particles;
    let sphere_mass: f64 = (0..p.len()).filter(|&i| p.body[i] == repro::dem::particles::FREE).map(|i| p.mass[i]).sum();
    let fibre_mass: f64 = w.bodies.mass.iter().sum();
    let wf = fibre_mass / (sphere_mass + fibre_mass);
    println!("{} spheres, {} fibres, fibre mass fraction {wf:.3}", p.len() - w.bodies.member_id.len(), w.bodies.len());
    assert!((wf - 0.3).abs() < 0.05, "fibre mass fraction {wf}");
    for _ in 0..20 {
        s.world.step().unwrap();
    }
}
