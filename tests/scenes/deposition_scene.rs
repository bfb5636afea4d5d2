//! A tiny deposition run: the blade leaves a layer in the groove whose surface lies at
//! the groove's top (gap 0: the glass slides on the plate) and whose packing is that of
//! a poured powder; the CF charge is built of multi-sphere fibres at the requested mass
//! fraction.

use repro::dem::Material;
use repro::scenes::bond::BondReference;
use repro::scenes::deposition::layer::{read_layer, LayerParams, StrayRule};
use repro::scenes::deposition::{self as dep, Contacts, DepositionParams, PairContact, Powder, Solids, CF};

fn scene() -> DepositionParams {
    let text = std::fs::read_to_string("stages/deposition.toml").unwrap();
    let t: toml::Table = toml::from_str(&text).unwrap();
    let mut p: DepositionParams = t["scene"].clone().try_into().unwrap();
    p.groove_depth_mm = 0.12;
    p.groove_length_mm = 0.3;
    p.width_mm = 0.12;
    p.heap_length_mm = 0.3;
    p.youngs_scale = 5.0e-6;
    p.dt_rayleigh_fraction = 0.45;
    p.peek_max_diameter_um = 60.0;
    p
}

fn solids() -> Solids {
    let m =
        |n: &str, e: f64, nu: f64, rho: f64| Material { name: n.into(), density: rho, youngs_modulus: e, poisson: nu };
    Solids {
        peek: m("peek", 3.6e9, 0.38, 1300.0),
        cf: m("cf", 15e9, 0.2, 1760.0),
        glass: m("glass", 61e9, 0.2, 2230.0),
    }
}

/// The test pairs; their surface energies simulated at a tenth of the real grains' Bond
/// numbers (a weakly cohesive powder) in the scene `p` builds from `peek_sizes_um`.
fn contacts(p: &DepositionParams, peek_sizes_um: &[f64]) -> Contacts {
    let c = |mu, e, mu_r, gamma| PairContact { mu, e, mu_r, gamma };
    let spheres = dep::scene_spheres(p, &solids(), peek_sizes_um);
    Contacts {
        bond: BondReference::of_scene(&spheres, 0.1, 9.81),
        peek_peek: c(0.47, 0.5, 0.13, 0.005),
        peek_cf: c(0.47, 0.5, 0.16, 0.001),
        cf_cf: c(0.38, 0.5, 0.01, 0.001),
        peek_glass: c(0.14, 0.5, 0.01, 0.0),
        cf_glass: c(0.10, 0.5, 0.01, 0.0),
    }
}

#[test]
fn tiny_run_fills_the_groove_to_its_top() {
    let p = scene();
    let sizes: Vec<f64> = (0..50).map(|i| 30.0 + 0.4 * i as f64).collect(); // 30–50 µm
    let powder = Powder { name: "PEEK".into(), cf_mass_fraction: 0.0 };
    let sc = dep::build(&p, &solids(), &contacts(&p, &sizes), &powder, &sizes, &[40.0], 7).unwrap();
    let geom = sc.layer_geometry();
    let res = sc.run(&mut |_, _| {}).unwrap();
    let lp = LayerParams {
        sections: 3,
        section_margin_mm: 0.03,
        wall_margin_um: 20.0,
        spacing_um: 1.0,
        packing_bins: 3,
        strays: StrayRule::Exclude,
    };
    let r = read_layer(&res.positions, &res.radii, &geom, &lp).unwrap();
    let d = 40e-6;
    for s in &r.sections {
        // a filled groove: the surface in the upper half of the groove (a sweep that drags
        // the groove's content along, as at 0.2 m/s in docs/deposition.md, leaves it half
        // empty), never above the plate by more than a radius (nothing passes under a
        // blade sliding on the plate)
        let depth = p.groove_depth_mm * 1e-3;
        assert!(s.mean > -0.5 * depth && s.mean < 0.5 * d, "section y = {}: mean height {} m", s.y, s.mean);
        assert!(s.covered > 0.9, "holes down to the bottom: covered {}", s.covered);
    }
    // a poured, scraped layer: between random loose and random close packing (corrected
    // for the wall-excluded volume of a groove only 3 diameters deep)
    assert!(r.packing_mean > 0.35 && r.packing_mean < 0.64, "packing {}", r.packing_mean);
    // every particle is accounted for: in the groove, on the plate or riding ahead
    assert!(res.positions.iter().all(|x| x[2] > -p.groove_depth_mm * 1e-3 && x[1] > 0.0 && x[1] < p.width_mm * 1e-3));
}

#[test]
fn cf_charge_is_made_of_fibres_at_the_mass_fraction() {
    let mut p = scene();
    p.fibre_diameter_um = 10.0;
    p.fibre_min_length_um = 10.0;
    let powder = Powder { name: "PEEK/CF_30wt%".into(), cf_mass_fraction: 0.3 };
    let sc = dep::build(&p, &solids(), &contacts(&p, &[40.0]), &powder, &[40.0], &[30.0], 3).unwrap();
    let w = &sc.world;
    // a 30 µm fibre of 10 µm spheres at 5 µm spacing: 1 + (30 − 10)/5 = 5 members
    assert_eq!(w.bodies.len(), sc.counts.1);
    for b in 0..w.bodies.len() {
        assert_eq!(w.bodies.member_start[b + 1] - w.bodies.member_start[b], 5);
    }
    let m_cf: f64 = w.bodies.mass.iter().sum();
    let p_ = &w.particles;
    let m_peek: f64 = (0..p_.len()).filter(|&i| p_.material[i] != CF).map(|i| p_.mass[i]).sum();
    let w_cf = m_cf / (m_cf + m_peek);
    // sized by spherocylinder volume; the union of the spheres is a little smaller, and
    // each component may overshoot by one particle
    assert!((w_cf - 0.3).abs() < 0.03, "CF mass fraction {w_cf}");
}

#[test]
fn tiny_cf_run_is_bit_identical_with_one_and_two_threads() {
    let mut p = scene();
    p.fibre_diameter_um = 20.0;
    p.fibre_min_length_um = 20.0;
    p.groove_length_mm = 0.2;
    p.heap_length_mm = 0.2;
    p.dt_rayleigh_fraction = 0.3; // 0.45 blows up with fibres (docs/deposition.md)
    let powder = Powder { name: "PEEK/CF_30wt%".into(), cf_mass_fraction: 0.3 };
    let sizes: Vec<f64> = (0..50).map(|i| 30.0 + 0.4 * i as f64).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let sc = dep::build(&p, &solids(), &contacts(&p, &sizes), &powder, &sizes, &[30.0, 60.0], 5).unwrap();
            sc.run(&mut |_, _| {}).unwrap()
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.counts.1 > 0, "the charge holds fibres");
    assert_eq!(a.positions, b.positions);
}

#[test]
fn the_blade_scrapes_and_every_sphere_is_accounted_for() {
    // A rigid gap-0 blade lets nothing pass under its edge but the groove's content: every
    // sphere that ends upstream crossed the edge's line inside the groove (and was thrown out
    // of it behind the blade when the jam under the edge let go, docs/deposition.md: the jam).
    let run = scrape(dep::BladeMount::Rigid);
    assert_eq!(run.lift, 0.0);
    assert!(
        run.crossed_above.is_empty(),
        "spheres crossed the rigid blade's edge above the plate: {:?}",
        run.crossed_above
    );
    for id in &run.behind {
        assert!(run.crossed_in_groove.contains(id), "sphere {id} ended upstream without crossing the blade's line");
    }
    // a blade pressed by hand may ride up over a jam and let a sphere pass under it, never
    // more than it lifted
    let run = scrape(dep::BladeMount::Pressed);
    assert!(run.behind.is_empty() || run.lift > 0.0, "{:?} spheres left behind, the blade never lifted", run.behind);
    assert!(run.lift < 50e-6, "the pressed blade rode up {} µm (more than a diameter)", run.lift * 1e6);
    let slack = 0.5 * 30e-6 / 2.0 + run.lift;
    assert!(
        run.crossed_above.iter().all(|&(_, top)| top < slack),
        "crossed above the lifted edge: {:?}",
        run.crossed_above
    );
}

/// What one tiny scrape did.
struct Scrape {
    /// Ids of the spheres that ended upstream of the groove, on the plate.
    behind: Vec<usize>,
    /// The blade's largest lift (m).
    lift: f64,
    /// Ids of the spheres that crossed the edge's line from ahead to behind with their top
    /// below the edge + half the smallest radius (within the groove, under the edge).
    crossed_in_groove: Vec<usize>,
    /// (id, height of the top above the edge) of the spheres that crossed it higher.
    crossed_above: Vec<(usize, f64)>,
}

/// One tiny PEEK run; returns the spheres left upstream and the blade's largest lift.
fn scrape(mount: dep::BladeMount) -> Scrape {
    // During the sweep no sphere centre lies over the groove within one diameter behind the
    // blade's edge and higher than the edge + one diameter (the blade scrapes; a sphere
    // leaking through or under the blade would be seen there). At the end every sphere is
    // in the groove, carried past it (downstream, ahead of where the blade stopped), left
    // upstream on the plate, or counted as a stray; and the run ends at rest.
    let mut p = scene();
    p.blade_mount = mount;
    let sizes: Vec<f64> = (0..50).map(|i| 30.0 + 0.4 * i as f64).collect();
    let powder = Powder { name: "PEEK".into(), cf_mass_fraction: 0.0 };
    let sc = dep::build(&p, &solids(), &contacts(&p, &sizes), &powder, &sizes, &[40.0], 11).unwrap();
    let geom = sc.layer_geometry();
    let d_max = 50e-6;
    let mut worst: f64 = f64::NEG_INFINITY;
    let mut slots = Vec::new();
    let (mut crossed_in_groove, mut crossed_above) = (Vec::new(), Vec::new());
    // the last observation of each sphere ahead of the edge's line: the top above the edge
    let mut last_ahead: Vec<Option<f64>> = Vec::new();
    let half_smallest_radius = 0.5 * 30e-6 / 2.0;
    let res = sc
        .run_observed(&mut |_, _| {}, 10, &mut |v| {
            if v.phase != dep::Phase::Sweep {
                return;
            }
            let xe = v.walls.blade.x_edge;
            v.world.slots_by_id(&mut slots);
            let pp = &v.world.particles;
            last_ahead.resize(slots.len(), None);
            for (id, &s) in slots.iter().enumerate() {
                let x = pp.pos[s];
                let top = x.z + pp.radius[s] - v.walls.blade.gap;
                if x.x > xe {
                    last_ahead[id] = Some(top);
                } else if let Some(top_ahead) = last_ahead[id].take() {
                    // the sphere passed the edge's line since the last look: how high was it?
                    if top_ahead.min(top) < half_smallest_radius {
                        crossed_in_groove.push(id);
                    } else {
                        crossed_above.push((id, top_ahead.min(top)));
                    }
                }
                if x.x > geom.x0 && x.x < geom.x1 && x.x < xe && x.x > xe - d_max {
                    worst = worst.max(x.z - (v.walls.blade.gap + 2.0 * pp.radius[s]));
                }
            }
        })
        .unwrap();
    assert!(worst < 0.0, "a sphere {worst} m above edge + one diameter just behind the blade");
    assert!(res.at_rest, "not at rest: {} m/s", res.final_max_speed);
    let lp = LayerParams {
        sections: 3,
        section_margin_mm: 0.03,
        wall_margin_um: 20.0,
        spacing_um: 1.0,
        packing_bins: 3,
        strays: StrayRule::Exclude,
    };
    let r = read_layer(&res.positions, &res.radii, &geom, &lp).unwrap();
    let (mut groove, mut ahead, mut stray) = (0, 0, 0);
    let mut behind = Vec::new();
    for (id, (x, &rad)) in res.positions.iter().zip(&res.radii).enumerate() {
        let over = x[0] + rad > geom.x0 && x[0] - rad < geom.x1;
        if over && x[2] - rad > geom.blade_gap {
            stray += 1;
        } else if over {
            groove += 1;
        } else if x[0] >= geom.x1 {
            ahead += 1;
        } else {
            behind.push(id);
        }
    }
    assert_eq!(groove + ahead + behind.len() + stray, res.positions.len());
    assert_eq!(stray, r.strays);
    assert!(groove > 0 && ahead > 0, "groove {groove}, carried {ahead}");
    Scrape { behind, lift: res.max_blade_lift, crossed_in_groove, crossed_above }
}

#[test]
fn still_air_is_optional_and_its_values_are_checked() {
    use repro::error::Validate;
    use repro::scenes::air::Air;
    let mut p = scene();
    assert_eq!(p.air, None, "stages/deposition.toml runs in vacuum");
    p.air = Some(Air { density: 1.2, viscosity: 1.81e-5 });
    assert!(p.validate().is_ok());
    p.air = Some(Air { density: -1.2, viscosity: 1.81e-5 });
    let e = p.validate().unwrap_err();
    assert_eq!(e.key, "air.density", "{e}");
    p.air = Some(Air { density: 1.2, viscosity: f64::NAN });
    assert_eq!(p.validate().unwrap_err().key, "air.viscosity");
}
