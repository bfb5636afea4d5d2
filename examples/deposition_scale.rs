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

#[derive(serde::Deserialize)]
struct ERow {
    pair: String,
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
    // DEPO_RESTITUTION=<restitution.csv>: e per pair from the restitution stage (as the
    // pipeline's default restitution_source = "stage"); μ stays Table 4's
    let stage_e: Vec<(String, f64)> = match std::env::var("DEPO_RESTITUTION") {
        Ok(f) => repro::paper::read_csv::<ERow>(std::path::Path::new(&f))?.into_iter().map(|r| (r.pair, r.e)).collect(),
        Err(_) => Vec::new(),
    };
    let pr = |p: &str, mu_r: f64, gamma: f64| {
        let r = rows.iter().find(|r| r.pair == p).unwrap();
        // DEPO_E=<e>: one restitution for every pair (e.g. the FEM's ≈ 0.99)
        let e0 = stage_e.iter().find(|(q, _)| q == p).map(|x| x.1).unwrap_or(r.e);
        let e = std::env::var("DEPO_E").ok().and_then(|v| v.parse().ok()).unwrap_or(e0);
        PairContact { mu: r.mu, e, mu_r, gamma }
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
    let t0 = Instant::now();
    let sc = dep::build(&scene, &solids, &contacts, &powder, &peek, &cfl, seed)?;
    let geom = sc.layer_geometry();
    let steps = sc.total_steps();
    let n = sc.world.particles.len();
    let counts = sc.counts;
    let tb = t0.elapsed().as_secs_f64();
    if std::env::var("DEPO_ESTIMATE_ONLY").is_ok() {
        println!(
            "cf={cf} seed={seed} peek={} fibres={} spheres={n} steps_min={steps} steps_max={} dt={:.3e} sphere_steps={:.3e}..{:.3e}",
            counts.0,
            counts.1,
            sc.max_steps(),
            sc.world.params.dt,
            n as f64 * steps as f64,
            n as f64 * sc.max_steps() as f64
        );
        return Ok(());
    }
    let trace = std::env::var("DEPO_TRACE").is_ok();
    let n_ids = sc.world.particles.len();
    let mut tr = Trace::new(n_ids);
    let res = sc.run_observed(
        &mut |d, t| {
            if d % 20000 == 0 {
                eprintln!("  {d}/{t} steps, {:.1} s", t0.elapsed().as_secs_f64());
            }
        },
        if trace { 1 } else { 0 },
        &mut |v| tr.observe(v),
    )?;
    if trace {
        tr.report(&res, &geom);
    }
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
        "cf={cf} seed={seed} peek={} fibres={} spheres={n} steps={} (min {steps}) dt={:.3e} build_s={tb:.1} wall_s={wall:.1} Mps/s={:.2} sigma_um={ms:.2}±{ss:.2} sections={:?} mean_h_um={:.1} packing={:.3} fmax={:.3e} strays={} sigma_with_strays_um={:.2} at_rest={} vmax_end={:.2e}",
        counts.0,
        counts.1,
        res.steps,
        res.dt,
        n as f64 * res.steps as f64 / wall / 1e6,
        stds.iter().map(|x| (x * 100.0).round() / 100.0).collect::<Vec<_>>(),
        layer::mean_std(&h).0,
        r.packing_mean,
        res.max_blade_force,
        r.strays,
        layer::mean_std(&r.sections.iter().map(|s| s.std_with_strays * 1e6).collect::<Vec<_>>()).0,
        res.at_rest,
        res.final_max_speed
    );
    Ok(())
}

/// Step, phase, position, velocity, blade edge x, blade and plate force magnitudes at a
/// sphere's largest speed.
type MaxSpeedEvent = (u64, char, [f64; 3], [f64; 3], f64, f64, f64);

/// Per-particle record of the largest speed reached and what acted on it then, plus
/// snapshots every 500 steps (stray-particle diagnosis, `DEPO_TRACE=1`).
struct Trace {
    slots: Vec<usize>,
    vmax: Vec<f64>,
    at: Vec<MaxSpeedEvent>,
    snaps: Vec<(u64, f64, Vec<[f32; 4]>)>,
    side: Vec<f64>,
    tunnels: Vec<(u64, usize, f64, f64, f64)>,
    in_plate: Vec<(u64, usize, f64, f64)>,
    max_blade_overlap: f64,
}

impl Trace {
    fn new(n: usize) -> Self {
        Self {
            slots: Vec::new(),
            vmax: vec![0.0; n],
            at: vec![(0, '-', [0.0; 3], [0.0; 3], 0.0, 0.0, 0.0); n],
            snaps: Vec::new(),
            side: vec![f64::NAN; n],
            tunnels: Vec::new(),
            in_plate: Vec::new(),
            max_blade_overlap: 0.0,
        }
    }
    fn observe(&mut self, v: &dep::StepView) {
        let w = v.world;
        w.slots_by_id(&mut self.slots);
        let p = &w.particles;
        let ph = match v.phase {
            dep::Phase::Settle => 's',
            dep::Phase::Sweep => 'b',
            dep::Phase::Relax => 'r',
        };
        let b = v.walls.blade;
        let (ux, uz) = b.direction();
        let g = v.walls.plate;
        for (id, &s) in self.slots.iter().enumerate() {
            let x = p.pos[s];
            let (px, pz) = (x.x - b.x_edge, x.z - b.gap);
            let t = px * ux + pz * uz;
            let side = px * uz - pz * ux;
            let r = p.radius[s];
            if t > 0.0 && t < b.length {
                if side.abs() < r {
                    self.max_blade_overlap = self.max_blade_overlap.max((r - side.abs()) / r);
                }
                if self.side[id] > 0.0 && side <= 0.0 {
                    self.tunnels.push((v.step, id, x.x, x.z, b.x_edge));
                }
            }
            self.side[id] = if t > 0.0 && t < b.length { side } else { f64::NAN };
            if x.z < -g.depth || (x.z < 0.0 && (x.x < g.x0 || x.x > g.x1)) {
                self.in_plate.push((v.step, id, x.x, x.z));
            }
            let sp = p.vel[s].norm();
            if sp > self.vmax[id] && ph != 's' {
                self.vmax[id] = sp;
                let x = p.pos[s];
                let u = p.vel[s];
                self.at[id] = (
                    v.step,
                    ph,
                    [x.x, x.y, x.z],
                    [u.x, u.y, u.z],
                    v.walls.blade.x_edge,
                    v.walls.blade_force_on[id].norm(),
                    v.walls.plate_force_on[id].norm(),
                );
            }
        }
        if v.step.is_multiple_of(500) {
            let snap = self
                .slots
                .iter()
                .map(|&s| [p.pos[s].x as f32, p.pos[s].z as f32, p.vel[s].norm() as f32, p.body[s] as f32])
                .collect();
            self.snaps.push((v.step, v.walls.blade.x_edge, snap));
        }
    }
    fn report(&self, res: &dep::DepositionResult, g: &LayerGeometry) {
        let n = res.positions.len();
        let mut strays = Vec::new();
        for id in 0..n {
            let (x, r) = (res.positions[id], res.radii[id]);
            if x[0] + r > g.x0 && x[0] - r < g.x1 && x[2] - r > 0.0 {
                strays.push(id);
            }
        }
        let sp: Vec<f64> = {
            let mut v = self.vmax.clone();
            v.sort_by(f64::total_cmp);
            v
        };
        eprintln!(
            "TRACE strays={} of {n}; vmax quantiles 50%={:.3} 90%={:.3} 99%={:.3} max={:.3} m/s",
            strays.len(),
            sp[n / 2],
            sp[n * 9 / 10],
            sp[n * 99 / 100],
            sp[n - 1]
        );
        eprintln!(
            "TRACE blade tunnels (centre crossed the blade from the powder side) = {}; centre-inside-plate samples = {}; max blade overlap/r = {:.3}",
            self.tunnels.len(),
            self.in_plate.len(),
            self.max_blade_overlap
        );
        let tid: std::collections::BTreeSet<usize> = self.tunnels.iter().map(|t| t.1).collect();
        eprintln!(
            "TRACE strays that tunnelled: {} of {}",
            strays.iter().filter(|i| tid.contains(i)).count(),
            strays.len()
        );
        for t in self.tunnels.iter().take(10) {
            eprintln!(
                "TRACE   tunnel step {} id {} at ({:.1},{:.1})um blade edge {:.1}um",
                t.0,
                t.1,
                t.2 * 1e6,
                t.3 * 1e6,
                t.4 * 1e6
            );
        }
        for t in self.in_plate.iter().take(5) {
            eprintln!("TRACE   in plate step {} id {} at ({:.1},{:.1})um", t.0, t.1, t.2 * 1e6, t.3 * 1e6);
        }
        let mut vs: Vec<f64> = strays.iter().map(|&i| self.vmax[i]).collect();
        vs.sort_by(f64::total_cmp);
        if !vs.is_empty() {
            eprintln!("TRACE stray vmax median {:.3} m/s", vs[vs.len() / 2]);
        }
        for &id in strays.iter().take(40) {
            let a = &self.at[id];
            // highest point in the snapshots and the first snapshot it is above the plate over the groove
            let (mut zmax, mut zstep) = (f32::MIN, 0);
            for (st, _, sn) in &self.snaps {
                if sn[id][1] > zmax {
                    zmax = sn[id][1];
                    zstep = *st;
                }
            }
            eprintln!(
                "TRACE id={id} r={:.1}um final x={:.1} z={:.1}um | vmax={:.3} at step {} ({}) pos=({:.1},{:.1})um v=({:.3},{:.3},{:.3}) blade_edge_x={:.1}um Fblade={:.2e} Fplate={:.2e} | zmax={:.1}um at step {zstep}",
                res.radii[id] * 1e6,
                res.positions[id][0] * 1e6,
                res.positions[id][2] * 1e6,
                self.vmax[id],
                a.0,
                a.1,
                a.2[0] * 1e6,
                a.2[2] * 1e6,
                a.3[0],
                a.3[1],
                a.3[2],
                a.4 * 1e6,
                a.5,
                a.6,
                zmax * 1e6
            );
            let path: Vec<String> = self
                .snaps
                .iter()
                .step_by((self.snaps.len() / 40).max(1))
                .map(|(st, xe, sn)| format!("{st}:{:.0},{:.0}|{:.0}", sn[id][0] * 1e6, sn[id][1] * 1e6, xe * 1e6))
                .collect();
            eprintln!("TRACE   path (step:x,z|blade_x) {}", path.join(" "));
        }
    }
}
