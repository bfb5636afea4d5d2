//! Diagnosis of the deposition jam: follow one particle (and its clump) step by step
//! before a blow-up and print its contacts, overlaps, forces and the stability number
//! ω·dt of its stiffest contact (docs/deposition.md, "The jam").
//!
//! ```text
//! cargo run --release --example deposition_jam -- PSD_DIR CF_FRACTION SEED ID FROM_STEP [scene.key=value ...]
//! ```
//! μ and e per pair from the paper's Table 4 (`DEPO_E=<e>`: one e for every pair);
//! rolling friction and surface energy from `stages/deposition.toml [contacts]`.

use repro::dem::V3;
use repro::scenes::deposition::walls::blade_feature;
use repro::scenes::deposition::{self as dep, Contacts, DepositionParams, PairContact, Powder, Solids};

#[derive(serde::Deserialize)]
struct Row {
    pair: String,
    mu: f64,
    e: f64,
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(
        args.len() >= 6,
        "usage: deposition_jam PSD_DIR CF_FRACTION SEED ID FROM_STEP [scene.key=value ...]"
    );
    let psd = std::path::Path::new(&args[1]);
    let cf: f64 = args[2].parse()?;
    let seed: u64 = args[3].parse()?;
    let track: usize = args[4].parse()?;
    let from: u64 = args[5].parse()?;
    let mut t: toml::Table = toml::from_str(&std::fs::read_to_string("stages/deposition.toml")?)?;
    for a in &args[6..] {
        let (k, v) = a.split_once('=').ok_or_else(|| anyhow::anyhow!("bad override {a}"))?;
        let (sec, key) = k.split_once('.').ok_or_else(|| anyhow::anyhow!("bad key {k}"))?;
        let val: toml::Table = toml::from_str(&format!("v = {v}"))?;
        t.get_mut(sec)
            .and_then(|s| s.as_table_mut())
            .ok_or_else(|| anyhow::anyhow!("no section {sec}"))?
            .insert(key.to_string(), val["v"].clone());
    }
    let scene: DepositionParams = t["scene"].clone().try_into()?;
    let c = t["contacts"].as_table().unwrap();
    let g = |k: &str| c[k].as_float().unwrap();
    let rows: Vec<Row> = repro::paper::read_csv(std::path::Path::new("paper_tables/table04_friction_restitution.csv"))?;
    let pr = |p: &str, mu_r: f64, gamma: f64| {
        let r = rows.iter().find(|r| r.pair == p).unwrap();
        let e = std::env::var("DEPO_E").ok().and_then(|v| v.parse().ok()).unwrap_or(r.e);
        // DEPO_E_GLASS=<e>: e of the glass pairs (plate, blade) only
        let e = if p.ends_with("glass") {
            std::env::var("DEPO_E_GLASS").ok().and_then(|v| v.parse().ok()).unwrap_or(e)
        } else {
            e
        };
        PairContact { mu: r.mu, e, mu_r, gamma }
    };
    let m = |n: &str, e: f64, nu: f64, rho: f64| repro::dem::Material {
        name: n.into(),
        density: rho,
        youngs_modulus: e,
        poisson: nu,
    };
    let solids = Solids {
        peek: m("peek", 3.6e9, 0.38, 1300.0),
        cf: m("cf", 15.0e9, 0.2, 1760.0),
        glass: m("glass", 61.0e9, 0.2, 2230.0),
    };
    let peek = repro::artifacts::psd_samples::read(&psd.join("peek_samples.csv"))?;
    let cfl = repro::artifacts::psd_samples::read(&psd.join("cf_samples.csv"))?;
    let contacts = Contacts {
        peek_peek: pr("PEEK-PEEK", g("peek_peek_rolling"), g("peek_peek_surface_energy")),
        peek_cf: pr("CF-PEEK", g("peek_cf_rolling"), g("peek_cf_surface_energy")),
        cf_cf: pr("CF-CF", g("cf_cf_rolling"), g("cf_cf_surface_energy")),
        peek_glass: pr("PEEK-glass", g("peek_glass_rolling"), 0.0),
        cf_glass: pr("CF-glass", g("cf_glass_rolling"), 0.0),
        // Table 10's surface energies, as given (real grains, real sizes)
        bond: dep::own_bond_reference(&scene, &solids, &peek),
    };
    let powder = Powder { name: format!("cf{cf}"), cf_mass_fraction: cf };
    let sc = dep::build(&scene, &solids, &contacts, &powder, &peek, &cfl, seed)?;
    let dt = sc.world.params.dt;
    eprintln!("dt = {dt:.3e} s, spheres = {}", sc.world.particles.len());
    let mut slots = Vec::new();
    let mut lines: Vec<String> = Vec::new();
    let res = sc.run_observed(&mut |_, _| {}, 1, &mut |v| {
        if v.step < from {
            return;
        }
        let w = v.world;
        w.slots_by_id(&mut slots);
        let p = &w.particles;
        let s = slots[track];
        let (x, r) = (p.pos[s], p.radius[s]);
        let b = v.walls.blade;
        let db = blade_feature(&b, x.x, x.z).map(|(d, _)| (r - d) / r).unwrap_or(f64::NAN);
        let pl = v.walls.plate;
        // overlap / r with the plate's faces near the centre
        let face = [x.z, x.z + pl.depth, x.x - pl.x0, pl.x1 - x.x];
        let e1 = (x.x - pl.x1).hypot(x.z);
        // neighbour contacts: count and largest overlap / r
        let (mut nc, mut dmax, mut omega_dt) = (0, 0.0f64, 0.0f64);
        let body = p.body[s];
        for j in 0..p.len() {
            if j == s || (p.body[j] == body && body != repro::dem::particles::FREE) {
                continue;
            }
            let d = (p.pos[j] - x).norm();
            let ov = p.radius[j] + r - d;
            if ov > 0.0 {
                nc += 1;
                dmax = dmax.max(ov / r);
                let props = w.table.get(p.material[s] as usize, p.material[j] as usize);
                let reff = r * p.radius[j] / (r + p.radius[j]);
                let meff = p.mass[s] * p.mass[j] / (p.mass[s] + p.mass[j]);
                let sn = 2.0 * props.e_star * (reff * ov).sqrt();
                omega_dt = omega_dt.max((sn / meff).sqrt() * dt);
            }
        }
        let props_w = w.table.get(p.material[s] as usize, dep::GLASS as usize);
        let ob = if db > 0.0 { (2.0 * props_w.e_star * (r * db * r).sqrt() / p.mass[s]).sqrt() * dt } else { 0.0 };
        let (bm, bv) = if body != repro::dem::particles::FREE {
            (w.bodies.mass[body as usize], w.bodies.vel[body as usize])
        } else {
            (p.mass[s], V3::zeros())
        };
        lines.push(format!(
            "{} {:?} edge_x={:.2}um x=({:.2},{:.2},{:.2})um |v|={:.4} v=({:.4},{:.4},{:.4}) |w|={:.1} body={} mb/m={:.1} vb=({:.3},{:.3}) blade_ov/r={:.3} faces(z,zb,x0,x1)/r=({:.2},{:.2},{:.2},{:.2}) edge1/r={:.2} Fb={:.2e} Fp={:.2e} Fblade_tot=({:.2e},{:.2e}) nbr={} max_nbr_ov/r={:.3} wdt_pair={:.3} wdt_blade={:.3}",
            v.step,
            v.phase,
            b.x_edge * 1e6,
            x.x * 1e6,
            x.y * 1e6,
            x.z * 1e6,
            p.vel[s].norm(),
            p.vel[s].x,
            p.vel[s].y,
            p.vel[s].z,
            p.omega[s].norm(),
            body as i64,
            bm / p.mass[s],
            bv.x,
            bv.z,
            db,
            face[0] / r,
            face[1] / r,
            face[2] / r,
            face[3] / r,
            e1 / r,
            v.walls.blade_force_on[track].norm(),
            v.walls.plate_force_on[track].norm(),
            v.walls.blade_force.x,
            v.walls.blade_force.z,
            nc,
            dmax,
            omega_dt,
            ob
        ));
    });
    let every: usize = std::env::var("JAM_EVERY").ok().and_then(|v| v.parse().ok()).unwrap_or(10);
    let n = lines.len();
    for (i, l) in lines.iter().enumerate() {
        if i % every == 0 || i + 60 >= n {
            println!("{l}");
        }
    }
    match res {
        Ok(r) => println!(
            "finished: {} steps, max blade force {:.3e} N, press force {:.3e} N, max lift {:.2} um, lifted {} steps, at_rest {}",
            r.steps,
            r.max_blade_force,
            r.press_force,
            r.max_blade_lift * 1e6,
            r.lifted_steps,
            r.at_rest
        ),
        Err(e) => println!("ERROR {e}"),
    }
    Ok(())
}
