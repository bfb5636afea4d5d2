//! Run the deposition scene outside the pipeline, for cost measurements and the checks
//! of the scene reductions (docs/deposition.md).
//!
//! ```text
//! cargo run --release --example deposition_scale -- PSD_DIR POWDER_CF_FRACTION SEED [key=value ...]
//! ```
//! Parameters: `stages/deposition.toml` `[scene]` and `[layer]`, overridden by
//! `scene.<key>=<toml value>` / `layer.<key>=<toml value>` arguments. μ and e per pair
//! come from the paper's Table 4 (paper_tables) so that the run needs no upstream stage;
//! rolling friction and surface energy from `[contacts]`. Prints one line of results.

use repro::scenes::deposition::layer::{self, LayerGeometry, LayerParams};
use repro::scenes::deposition::{self as dep, Contacts, DepositionParams, PairContact, Powder, Solids};
use std::time::Instant;

#[derive(serde::Deserialize)]
struct Row {
    pair: String,
    mu: f64,
    e: f64,
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(args.len() >= 4, "usage: deposition_scale PSD_DIR CF_FRACTION SEED [scene.key=value ...]");
    let psd = std::path::Path::new(&args[1]);
    let cf: f64 = args[2].parse()?;
    let seed: u64 = args[3].parse()?;
    let mut t: toml::Table = toml::from_str(&std::fs::read_to_string("stages/deposition.toml")?)?;
    for a in &args[4..] {
        let (k, v) = a.split_once('=').ok_or_else(|| anyhow::anyhow!("bad override {a}"))?;
        let (sec, key) = k.split_once('.').ok_or_else(|| anyhow::anyhow!("bad key {k}"))?;
        let val: toml::Table = toml::from_str(&format!("v = {v}"))?;
        t.get_mut(sec)
            .and_then(|s| s.as_table_mut())
            .ok_or_else(|| anyhow::anyhow!("no section {sec}"))?
            .insert(key.to_string(), val["v"].clone());
    }
    let scene: DepositionParams = t["scene"].clone().try_into()?;
    let lp: LayerParams = t["layer"].clone().try_into()?;
    let c = t["contacts"].as_table().unwrap();
    let g = |k: &str| c[k].as_float().unwrap();
    let rows: Vec<Row> = repro::paper::read_csv(std::path::Path::new("paper_tables/table04_friction_restitution.csv"))?;
    let pr = |p: &str, mu_r: f64, gamma: f64| {
        let r = rows.iter().find(|r| r.pair == p).unwrap();
        PairContact { mu: r.mu, e: r.e, mu_r, gamma }
    };
    let contacts = Contacts {
        peek_peek: pr("PEEK-PEEK", g("peek_peek_rolling"), g("peek_peek_surface_energy")),
        peek_cf: pr("CF-PEEK", g("peek_cf_rolling"), g("peek_cf_surface_energy")),
        cf_cf: pr("CF-CF", g("cf_cf_rolling"), g("cf_cf_surface_energy")),
        peek_glass: pr("PEEK-glass", g("peek_glass_rolling"), 0.0),
        cf_glass: pr("CF-glass", g("cf_glass_rolling"), 0.0),
    };
    let m = |n: &str, e: f64, nu: f64, rho: f64| repro::dem::Material {
        name: n.into(),
        density: rho,
        youngs_modulus: e,
        poisson: nu,
    };
    // pipeline.toml [materials] (paper Table 1)
    let solids = Solids {
        peek: m("peek", 3.6e9, 0.38, 1300.0),
        cf: m("cf", 15.0e9, 0.2, 1760.0),
        glass: m("glass", 61.0e9, 0.2, 2230.0),
    };
    let peek = repro::stages::psd::read_samples(&psd.join("peek_samples.csv"))?;
    let cfl = repro::stages::psd::read_samples(&psd.join("cf_samples.csv"))?;
    let powder = Powder { name: format!("cf{cf}"), cf_mass_fraction: cf };
    let t0 = Instant::now();
    let sc = dep::build(&scene, &solids, &contacts, &powder, &peek, &cfl, seed)?;
    let geom = LayerGeometry { x0: sc.plate.x0, x1: sc.plate.x1, depth: sc.plate.depth, width: sc.width };
    let steps = sc.total_steps();
    let n = sc.world.particles.len();
    let counts = sc.counts;
    let tb = t0.elapsed().as_secs_f64();
    let res = sc.run(&mut |d, t| {
        if d % 20000 == 0 {
            eprintln!("  {d}/{t} steps, {:.1} s", t0.elapsed().as_secs_f64());
        }
    })?;
    let wall = t0.elapsed().as_secs_f64();
    if let Ok(f) = std::env::var("DEPO_DUMP") {
        let mut o = String::from("x,y,z,r,m\n");
        for ((x, r), m) in res.positions.iter().zip(&res.radii).zip(&res.material) {
            o.push_str(&format!("{},{},{},{},{}\n", x[0], x[1], x[2], r, m));
        }
        std::fs::write(f, o)?;
    }
    let r = layer::read_layer(&res.positions, &res.radii, &geom, &lp)?;
    let stds: Vec<f64> = r.sections.iter().map(|s| s.std * 1e6).collect();
    let (ms, ss) = layer::mean_std(&stds);
    let h: Vec<f64> = r.sections.iter().map(|s| s.mean * 1e6).collect();
    println!(
        "cf={cf} seed={seed} peek={} fibres={} spheres={n} steps={steps} dt={:.3e} build_s={tb:.1} wall_s={wall:.1} Mps/s={:.2} sigma_um={ms:.2}±{ss:.2} sections={:?} mean_h_um={:.1} packing={:.3} fmax={:.3e}",
        counts.0,
        counts.1,
        res.dt,
        n as f64 * steps as f64 / wall / 1e6,
        stds.iter().map(|x| (x * 100.0).round() / 100.0).collect::<Vec<_>>(),
        layer::mean_std(&h).0,
        r.packing_mean,
        res.max_blade_force
    );
    Ok(())
}
