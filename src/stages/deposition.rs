//! `deposition` stage: blade deposition over a groove (paper Section 3.2, Fig. 7;
//! Section 4.4, Figs. 12–13, Table 13) for PEEK, PEEK/CF_30wt% and PEEK/CF_50wt%.
//!
//! Inputs: `psd` (peek_samples.csv, cf_samples.csv), `incline` (incline.csv: μ per
//! pair), `restitution` (restitution.csv: e per pair), `paper_tables` (Table 13; Table 4
//! when `restitution_source = "paper"`), `materials`, and — with `contacts_source = "ga"`
//! only, which then requires it among the inputs — `ga` (`ga_choice.json`: the calibrated
//! rolling friction / surface energy factors). With `contacts_source = "table10"` (the
//! default) the `[contacts]` table of `stages/deposition.toml` is used and `ga` must not be
//! an input; a mismatch is an input error (exit 2). The source is written into every output.
//!
//! Outputs: `deposition.csv` (per powder: σ mean, spread, standard error, improvement
//! over PEEK and its uncertainty), `runs.csv` (one row per section and seed),
//! `profiles.csv` (the contours), `packing_profile.csv`, `contacts.json` (the pair
//! coefficients used and where each came from), `fig12_cross_sections.svg`,
//! `fig13_std.svg`, `packing_profile.svg`, `verify.json`.

use crate::artifacts::{psd_samples, ContactFactors, DepositionContacts, GaChoice, PairContacts};
use crate::calibration::model::ModelFile;
use crate::error::{check_closed, check_positive, FieldError, InputError, Validate};
use crate::limits::CostEstimate;
use crate::materials::Elastic;
use crate::pipeline::records::VerifyRecord;
use crate::pipeline::{CheckContext, StageContext, TypedStage};
use crate::plots::{Axis, BarChart, BarSeries, Figure, Panel, Series, SeriesStyle, XyChart};
use crate::scenes::bond::{bond_number, PowderPair};
use crate::scenes::deposition::layer::{self, LayerParams};
use crate::scenes::deposition::{self as dep, Contacts, DepositionParams, PairContact, Powder, Solids};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Blade deposition over a groove.
pub struct Deposition;

/// Throughput used for the printed cost estimate: sphere-steps per CPU-second of this scene
/// (clumps, analytic walls), measured with `/usr/bin/time` on the quick scene (2.1–2.2e6
/// for PEEK and CF50; docs/deposition.md, costs).
pub const SPHERE_STEPS_PER_CPU_S: f64 = 2.0e6;

/// Cores the stage keeps busy on an idle 2-core machine (idle wall ≈ CPU time / 1.8).
pub const IDLE_CORES: f64 = 1.8;

/// One powder of the study.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowderSpec {
    /// Label as in Table 13 (`PEEK`, `PEEK/CF_30wt%`, …).
    pub name: String,
    /// CF mass fraction.
    pub cf_mass_fraction: f64,
}

/// Where restitution coefficients come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RestitutionSource {
    /// The restitution stage's restitution.csv.
    Stage,
    /// The paper's Table 4 (paper_tables).
    Paper,
}

/// Where the rolling friction and surface energy (factors X0–X7) come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactsSource {
    /// The `[contacts]` table of `stages/deposition.toml` (the paper's Table 10 values and
    /// its fixed X2–X4, X6, X7): the stage must not have `ga` among its inputs.
    Table10,
    /// The `ga` stage's `ga_choice.json` (factors it lacks stay at `[contacts]`): the stage
    /// must have `ga` among its inputs in pipeline.toml.
    Ga,
}

impl ContactsSource {
    /// The label written into deposition.csv and contacts.json.
    pub fn label(self) -> &'static str {
        match self {
            ContactsSource::Table10 => "table10",
            ContactsSource::Ga => "ga",
        }
    }
}

/// The one-line input error when `contacts_source` and the declared inputs disagree
/// (`ga_declared`: whether `ga` is among the stage's inputs in pipeline.toml).
pub fn check_contacts_source(source: ContactsSource, ga_declared: bool) -> Result<(), InputError> {
    match (source, ga_declared) {
        (ContactsSource::Ga, false) => Err(InputError::new(
            "stages/deposition.toml",
            "contacts_source",
            "is \"ga\" but `ga` is not among [stage.deposition] inputs in pipeline.toml (add it, or set \"table10\")",
        )),
        (ContactsSource::Table10, true) => Err(InputError::new(
            "stages/deposition.toml",
            "contacts_source",
            "is \"table10\" but `ga` is among [stage.deposition] inputs in pipeline.toml (set \"ga\", or remove the input)",
        )),
        _ => Ok(()),
    }
}

/// Verify tolerances (relative, stated before the runs).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerifyTolerances {
    /// Relative tolerance of the improvements (Table 13 simulation column).
    pub improvement: f64,
    /// Relative tolerance of the standard deviations (Table 13 simulation column).
    pub std: f64,
}

/// `stages/deposition.toml` plus `materials`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositionStageParams {
    /// Seeds (one run per seed and powder).
    pub seeds: Vec<u64>,
    /// Powders, the first is the reference (PEEK) of the improvements.
    pub powders: Vec<PowderSpec>,
    /// Restitution source.
    pub restitution_source: RestitutionSource,
    /// Source of the rolling friction / surface energy factors; must agree with whether
    /// `ga` is among the stage's inputs (checked at the start of the run, exit 2 if not).
    pub contacts_source: ContactsSource,
    /// Rolling friction / surface energy of `contacts_source = "table10"` (and the
    /// fallback of factors a `ga_choice.json` lacks).
    pub contacts: ContactFactors,
    /// The scene.
    pub scene: DepositionParams,
    /// The layer reading.
    pub layer: LayerParams,
    /// Verify tolerances.
    pub verify: VerifyTolerances,
    /// Solid properties (pipeline.toml `[materials]`).
    pub materials: BTreeMap<String, Elastic>,
}

impl Validate for DepositionStageParams {
    fn validate(&self) -> Result<(), FieldError> {
        if self.seeds.is_empty() {
            return Err(FieldError::new("seeds", "needs at least one seed"));
        }
        if self.powders.is_empty() {
            return Err(FieldError::new("powders", "needs at least one powder"));
        }
        for (i, p) in self.powders.iter().enumerate() {
            if !(p.cf_mass_fraction.is_finite() && (0.0..1.0).contains(&p.cf_mass_fraction)) {
                return Err(FieldError::new(
                    format!("powders[{i}].cf_mass_fraction"),
                    format!("must be in [0, 1), got {}", p.cf_mass_fraction),
                ));
            }
        }
        let c = &self.contacts;
        for (k, v) in [
            ("peek_peek_rolling", c.peek_peek_rolling),
            ("peek_cf_rolling", c.peek_cf_rolling),
            ("cf_cf_rolling", c.cf_cf_rolling),
            ("peek_glass_rolling", c.peek_glass_rolling),
            ("cf_glass_rolling", c.cf_glass_rolling),
            ("peek_peek_surface_energy", c.peek_peek_surface_energy),
            ("peek_cf_surface_energy", c.peek_cf_surface_energy),
            ("cf_cf_surface_energy", c.cf_cf_surface_energy),
        ] {
            check_closed(k, v, 0.0, 1.0).map_err(|e| e.within("contacts"))?;
        }
        self.scene.validate().map_err(|e| e.within("scene"))?;
        self.layer.validate().map_err(|e| e.within("layer"))?;
        check_positive("improvement", self.verify.improvement).map_err(|e| e.within("verify"))?;
        check_positive("std", self.verify.std).map_err(|e| e.within("verify"))?;
        for m in ["peek", "cf", "glass"] {
            let Some(e) = self.materials.get(m) else {
                return Err(FieldError::new(format!("materials.{m}"), "missing"));
            };
            e.validate().map_err(|x| x.within(&format!("materials.{m}")))?;
        }
        Ok(())
    }
}

impl Validate for Table13Row {
    fn validate(&self) -> Result<(), FieldError> {
        check_positive("experiment_std", self.experiment_std)?;
        check_positive("simulation_std", self.simulation_std)?;
        for (k, v) in [
            ("experiment_improvement_pct", self.experiment_improvement_pct),
            ("simulation_improvement_pct", self.simulation_improvement_pct),
        ] {
            if let Some(v) = v {
                check_closed(k, v, -1000.0, 100.0)?;
            }
        }
        Ok(())
    }
}

/// Table 4 e (the `restitution_source = "paper"` source).
#[derive(Deserialize)]
struct Table4E {
    pair: String,
    e: f64,
}

impl Validate for Table4E {
    fn validate(&self) -> Result<(), FieldError> {
        crate::error::check_name("pair", &self.pair)?;
        crate::error::check_restitution("e", self.e)
    }
}

#[derive(Deserialize)]
struct PairMu {
    pair: String,
    mu: f64,
}

#[derive(Deserialize)]
struct PairE {
    pair: String,
    e: f64,
}

#[derive(Deserialize)]
struct Table13Row {
    powder: String,
    experiment_std: f64,
    experiment_improvement_pct: Option<f64>,
    simulation_std: f64,
    simulation_improvement_pct: Option<f64>,
}

fn solid(name: &str, e: &Elastic) -> crate::dem::Material {
    crate::dem::Material { name: name.into(), density: e.density, youngs_modulus: e.youngs_modulus, poisson: e.poisson }
}

/// One run's readings.
struct RunOut {
    powder: usize,
    seed: u64,
    reading: layer::LayerReading,
    result: dep::DepositionResult,
}

impl TypedStage for Deposition {
    type Params = DepositionStageParams;
    const NAME: &'static str = "deposition";
    const CODE_DEPS: &'static [&'static str] = &[
        "stages/deposition.rs",
        "materials.rs",
        "scenes/deposition",
        "scenes/air.rs",
        "scenes/bond.rs",
        "scenes/powder_model.rs",
        "scenes/powder_mix.rs",
        "calibration/model.rs",
        "scenes/aor.rs",
        "scenes/contact_table.rs",
        "scenes/factory.rs",
        "scenes/funnel.rs",
        "scenes/heap.rs",
        "scenes/rough_base.rs",
        "measure/angle_of_repose.rs",
        "measure/continuum_cone.rs",
        "dem",
        "measure/surface_profile.rs",
        "measure/packing_profile.rs",
        "measure/sphere_volume.rs",
        "plots",
        "measure/mod.rs",
        "paper",
        "pipeline/manifest.rs",
        "pipeline/records.rs",
        "artifacts/mod.rs",
        "artifacts/contacts.rs",
        "artifacts/ga_choice.rs",
        "artifacts/psd_samples.rs",
    ];

    fn check_inputs_parsed(&self, prm: &DepositionStageParams, ctx: &CheckContext) -> Result<(), InputError> {
        crate::paper::read_checked::<Table13Row>(&ctx.paper_table("table13_surface_std.csv"))?;
        if prm.restitution_source == RestitutionSource::Paper {
            crate::paper::read_checked::<Table4E>(&ctx.paper_table("table04_friction_restitution.csv"))?;
        }
        Ok(())
    }

    fn execute(&self, ctx: &StageContext, prm: DepositionStageParams) -> anyhow::Result<()> {
        // `ga` declared ⇔ its store directory is visible (every build holds manifest.json).
        let ga_declared = ctx.input("ga", crate::pipeline::manifest::MANIFEST).is_ok();
        check_contacts_source(prm.contacts_source, ga_declared)?;
        let peek_d = psd_samples::read(&ctx.input("psd", "peek_samples.csv")?)?;
        let cf_l = psd_samples::read(&ctx.input("psd", "cf_samples.csv")?)?;
        // μ per pair from the incline stage.
        let mus: Vec<PairMu> = crate::paper::read_csv(&ctx.input("incline", "incline.csv")?)?;
        let mu_of = |p: &str| -> anyhow::Result<f64> {
            mus.iter().find(|r| r.pair == p).map(|r| r.mu).ok_or_else(|| anyhow::anyhow!("incline.csv has no pair {p}"))
        };
        // e per pair.
        let es: Vec<PairE> = match prm.restitution_source {
            RestitutionSource::Stage => crate::paper::read_csv(&ctx.input("restitution", "restitution.csv")?)?,
            RestitutionSource::Paper => {
                crate::paper::read_checked::<Table4E>(&ctx.paper_table("table04_friction_restitution.csv"))?
                    .into_iter()
                    .map(|r| PairE { pair: r.pair, e: r.e })
                    .collect()
            }
        };
        let e_of = |p: &str| -> anyhow::Result<f64> {
            es.iter().find(|r| r.pair == p).map(|r| r.e).ok_or_else(|| anyhow::anyhow!("no restitution for pair {p}"))
        };
        // Rolling friction and surface energy: ga if declared, else [contacts].
        let mut table = prm.contacts;
        let mut source = BTreeMap::new();
        for k in 0..8 {
            source.insert(format!("X{k}"), "stages/deposition.toml [contacts]".to_string());
        }
        if prm.contacts_source == ContactsSource::Ga {
            let f = GaChoice::read(&ctx.input("ga", "ga_choice.json")?)?.factor_values();
            anyhow::ensure!(!f.is_empty(), "ga_choice.json holds none of the factors X0..X7");
            for (k, x) in f {
                table.set_factor(k, x);
                source.insert(format!("X{k}"), "ga stage (ga_choice.json)".to_string());
            }
        }
        let pc = |pair: &str, mu_r: f64, gamma: f64| -> anyhow::Result<PairContact> {
            Ok(PairContact { mu: mu_of(pair)?, e: e_of(pair)?, mu_r, gamma })
        };
        let solids = Solids {
            peek: solid("peek", &prm.materials["peek"]),
            cf: solid("cf", &prm.materials["cf"]),
            glass: solid("glass", &prm.materials["glass"]),
        };
        // The Bond numbers the surface energies keep (crate::scenes::bond): the
        // calibration scene's for our own calibration; Table 10's are real surface
        // energies of real-sized grains, so this scene's own at γ as given.
        let (bond, bond_source) = match prm.contacts_source {
            ContactsSource::Ga => (
                ModelFile::read(&ctx.input("ga", "model.json")?)?.bond_reference(),
                "the calibration's AOR scene (ga/model.json)",
            ),
            ContactsSource::Table10 => (
                dep::own_bond_reference(&prm.scene, &solids, &peek_d),
                "this scene at the given surface energies (Table 10: real grains)",
            ),
        };
        let contacts = Contacts {
            peek_peek: pc("PEEK-PEEK", table.peek_peek_rolling, table.peek_peek_surface_energy)?,
            peek_cf: pc("CF-PEEK", table.peek_cf_rolling, table.peek_cf_surface_energy)?,
            cf_cf: pc("CF-CF", table.cf_cf_rolling, table.cf_cf_surface_energy)?,
            peek_glass: pc("PEEK-glass", table.peek_glass_rolling, 0.0)?,
            cf_glass: pc("CF-glass", table.cf_glass_rolling, 0.0)?,
            bond,
        };
        // contacts.json
        {
            let simulated = dep::simulated_surface_energies(&prm.scene, &solids, &contacts, &peek_d);
            let spheres = dep::scene_spheres(&prm.scene, &solids, &peek_d);
            let g = crate::dem::SimParams::default().gravity.norm();
            let pair = |label: &str, c: &PairContact| {
                let powder_pair = PowderPair::ALL.into_iter().find(|p| p.label() == label);
                let gamma_sim = simulated.iter().find(|(p, _)| Some(*p) == powder_pair).map_or(c.gamma, |(_, g)| *g);
                let bond_number = powder_pair.map_or(0.0, |p| {
                    let (a, b) = spheres.of(p);
                    bond_number(gamma_sim, a, b, g)
                });
                PairContacts {
                    mu: c.mu,
                    e: c.e,
                    rolling_friction: c.mu_r,
                    surface_energy: c.gamma,
                    surface_energy_simulated: gamma_sim,
                    bond_number,
                }
            };
            DepositionContacts {
                contacts_source: prm.contacts_source.label().into(),
                factors: table,
                factor_source: source.clone(),
                mu_source: "incline stage (incline.csv)".into(),
                e_source: match prm.restitution_source {
                    RestitutionSource::Stage => "restitution stage (restitution.csv)",
                    RestitutionSource::Paper => "paper Table 4 (paper_tables)",
                }
                .into(),
                glass_surface_energy: "0 (no glass factor in the paper's Table 2)".into(),
                bond_reference: bond,
                bond_reference_source: bond_source.into(),
                pairs: [
                    ("PEEK-PEEK", &contacts.peek_peek),
                    ("CF-PEEK", &contacts.peek_cf),
                    ("CF-CF", &contacts.cf_cf),
                    ("PEEK-glass", &contacts.peek_glass),
                    ("CF-glass", &contacts.cf_glass),
                ]
                .into_iter()
                .map(|(label, c)| (label.to_string(), pair(label, c)))
                .collect(),
            }
            .write(&ctx.out("contacts.json")?)?;
        }
        let source_label = prm.contacts_source.label();

        // Build every scene first (cheap) to size the progress bar; each one's memory is
        // checked before it is built (expected sphere count), its steps once it is built
        // (the exact step budget), all before the first run.
        let file = ctx.params().source();
        let mut scenes = Vec::new();
        for (ip, p) in prm.powders.iter().enumerate() {
            let powder = Powder { name: p.name.clone(), cf_mass_fraction: p.cf_mass_fraction };
            let n = dep::expected_spheres(&prm.scene, &solids, &powder, &peek_d, &cf_l);
            let how = |what: String| {
                CostEstimate {
                steps: 0.0,
                memory: n * crate::limits::DEM_BYTES_PER_SPHERE,
                detail: format!(
                    "powder {}: {n:.3e} spheres expected from groove_depth_mm x groove_length_mm x width_mm x powder_excess; {what}",
                    p.name
                ),
            }
            };
            ctx.limits().check(&how("steps not yet known".into()), file, "scene")?;
            for &seed in &prm.seeds {
                let sc = dep::build(&prm.scene, &solids, &contacts, &powder, &peek_d, &cf_l, seed)?;
                let est = CostEstimate {
                    steps: sc.max_steps() as f64,
                    ..how(format!("dt {:.3e} s over settle_time_s, the sweep and relax_max_time_s", sc.world.params.dt))
                };
                ctx.limits().check(&est, file, "scene")?;
                scenes.push((ip, seed, sc));
            }
        }
        let total: u64 = scenes.iter().map(|s| s.2.max_steps()).sum();
        // Cost estimate before anything runs (docs/deposition.md: costs).
        let work: f64 = scenes.iter().map(|s| s.2.max_steps() as f64 * s.2.world.particles.len() as f64).sum();
        let low: f64 = scenes.iter().map(|s| s.2.total_steps() as f64 * s.2.world.particles.len() as f64).sum();
        if !ctx.quiet() {
            let cpu_min = |w: f64| w / SPHERE_STEPS_PER_CPU_S / 60.0;
            eprintln!(
                "  deposition: {} runs, {:.2e}–{:.2e} sphere-steps: estimated {:.1}–{:.1} CPU-min at {:.1e} sphere-steps per CPU-s, i.e. {:.1}–{:.1} min on an idle 2-core machine (longer when it is shared)",
                scenes.len(),
                low,
                work,
                cpu_min(low),
                cpu_min(work),
                SPHERE_STEPS_PER_CPU_S,
                cpu_min(low) / IDLE_CORES,
                cpu_min(work) / IDLE_CORES
            );
        }
        // Two runs at a time, each alone on one thread (`pipeline::pool`): at these sizes
        // the engine's own two threads give 1.2-1.3x, two whole runs ~2x. Same bits.
        let pb = ctx.progress(total, "deposition runs");
        let done = std::sync::atomic::AtomicU64::new(0);
        let results = crate::pipeline::pool::run_isolated(
            scenes,
            rayon::current_num_threads(),
            &|_, (ip, seed, sc)| {
                let (geom, steps) = (sc.layer_geometry(), sc.max_steps());
                let mut last = 0u64;
                let result = sc.run(&mut |d, _| {
                    let all = done.fetch_add(d - last, std::sync::atomic::Ordering::Relaxed) + d - last;
                    last = d;
                    pb.set_position(all);
                });
                // A run that ends at rest before its last step: count the rest as done.
                let all = done.fetch_add(steps.saturating_sub(last), std::sync::atomic::Ordering::Relaxed);
                pb.set_position(all + steps.saturating_sub(last));
                (ip, seed, geom, result)
            },
            &|| {},
        );
        let mut runs = Vec::new();
        for (ip, seed, geom, result) in results {
            let result = result?;
            let reading = layer::read_layer(&result.positions, &result.radii, &geom, &prm.layer)
                .map_err(|e| anyhow::anyhow!("layer reading ({} seed {seed}): {e}", prm.powders[ip].name))?;
            runs.push(RunOut { powder: ip, seed, reading, result });
        }
        pb.finish_and_clear();
        write_outputs(ctx, &prm, &runs, source_label)
    }
}

/// Per-powder statistics (µm).
struct PowderStats {
    mean: f64,
    spread: f64,
    se: f64,
    n: usize,
    improvement: f64,
    improvement_u: f64,
    height: f64,
    packing: f64,
    /// Mean σ of the contour with the strays (µm).
    with_strays: f64,
    /// Mean number of strays per run.
    strays: f64,
}

fn stats(prm: &DepositionStageParams, runs: &[RunOut]) -> Vec<PowderStats> {
    let mut out: Vec<PowderStats> = Vec::new();
    for ip in 0..prm.powders.len() {
        let rs: Vec<&RunOut> = runs.iter().filter(|r| r.powder == ip).collect();
        let all: Vec<f64> = rs.iter().flat_map(|r| r.reading.sections.iter().map(|s| s.std * 1e6)).collect();
        let (mean, spread) = layer::mean_std(&all);
        // standard error: over seed means when there are several seeds (sections of one
        // layer are correlated), else over the sections of the one run
        let se = if rs.len() > 1 {
            let per: Vec<f64> = rs
                .iter()
                .map(|r| layer::mean_std(&r.reading.sections.iter().map(|s| s.std * 1e6).collect::<Vec<_>>()).0)
                .collect();
            layer::mean_std(&per).1 / (per.len() as f64).sqrt()
        } else {
            spread / (all.len() as f64).sqrt()
        };
        let height = layer::mean_std(
            &rs.iter().flat_map(|r| r.reading.sections.iter().map(|s| s.mean * 1e6)).collect::<Vec<_>>(),
        )
        .0;
        let packing = layer::mean_std(&rs.iter().map(|r| r.reading.packing_mean).collect::<Vec<_>>()).0;
        let with_strays = layer::mean_std(
            &rs.iter().flat_map(|r| r.reading.sections.iter().map(|s| s.std_with_strays * 1e6)).collect::<Vec<_>>(),
        )
        .0;
        let strays = layer::mean_std(&rs.iter().map(|r| r.reading.strays as f64).collect::<Vec<_>>()).0;
        let (improvement, improvement_u) =
            if ip == 0 { (0.0, 0.0) } else { layer::improvement(out[0].mean, out[0].se, mean, se) };
        out.push(PowderStats {
            mean,
            spread,
            se,
            n: all.len(),
            improvement,
            improvement_u,
            height,
            packing,
            with_strays,
            strays,
        });
    }
    out
}

fn write_outputs(ctx: &StageContext, prm: &DepositionStageParams, runs: &[RunOut], source: &str) -> anyhow::Result<()> {
    let st = stats(prm, runs);
    let mut csv = String::from(
        "powder,cf_mass_fraction,sigma_um_mean,sigma_um_spread,sigma_um_se,n_readings,improvement_pct,improvement_u_pct,mean_height_um,packing_fraction,contacts_source,sigma_with_strays_um_mean,strays_per_run\n",
    );
    for (p, s) in prm.powders.iter().zip(&st) {
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            p.name,
            p.cf_mass_fraction,
            s.mean,
            s.spread,
            s.se,
            s.n,
            s.improvement * 100.0,
            s.improvement_u * 100.0,
            s.height,
            s.packing,
            source,
            s.with_strays,
            s.strays
        )?;
    }
    std::fs::write(ctx.out("deposition.csv")?, csv)?;
    let mut rcsv = String::from(
        "powder,seed,section,y_um,sigma_um,sigma_detrended_um,mean_height_um,covered_fraction,packing_fraction,above_plate,peek_spheres,fibres,spheres,steps,dt_s,max_blade_force_n,sigma_with_strays_um,strays,at_rest,final_max_speed_m_s,blade_press_force_n,max_blade_lift_um,blade_lifted_steps\n",
    );
    let mut prof = String::from("powder,seed,section,x_um,height_um\n");
    let mut pack = String::from("powder,seed,z_um,fraction\n");
    for r in runs {
        let name = &prm.powders[r.powder].name;
        for (k, s) in r.reading.sections.iter().enumerate() {
            writeln!(
                rcsv,
                "{name},{},{k},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.seed,
                s.y * 1e6,
                s.std * 1e6,
                s.std_detrended * 1e6,
                s.mean * 1e6,
                s.covered,
                r.reading.packing_mean,
                r.reading.above_plate,
                r.result.counts.0,
                r.result.counts.1,
                r.result.spheres,
                r.result.steps,
                r.result.dt,
                r.result.max_blade_force,
                s.std_with_strays * 1e6,
                r.reading.strays,
                r.result.at_rest,
                r.result.final_max_speed,
                r.result.press_force,
                r.result.max_blade_lift * 1e6,
                r.result.lifted_steps
            )?;
            for (x, h) in s.x.iter().zip(&s.height) {
                writeln!(prof, "{name},{},{k},{},{}", r.seed, x * 1e6, h * 1e6)?;
            }
        }
        for (z, f) in r.reading.packing_z.iter().zip(&r.reading.packing) {
            writeln!(pack, "{name},{},{},{}", r.seed, z * 1e6, f)?;
        }
    }
    std::fs::write(ctx.out("runs.csv")?, rcsv)?;
    std::fs::write(ctx.out("profiles.csv")?, prof)?;
    std::fs::write(ctx.out("packing_profile.csv")?, pack)?;

    // Paper values.
    let t13: Vec<Table13Row> = crate::paper::read_checked(&ctx.paper_table("table13_surface_std.csv"))?;
    let paper = |name: &str| t13.iter().find(|r| r.powder == name);

    // Fig. 12: the central section of the first seed of each powder.
    let mut panels = Vec::new();
    for (ip, p) in prm.powders.iter().enumerate() {
        if let Some(r) = runs.iter().find(|r| r.powder == ip) {
            let mid = r.reading.sections.len() / 2;
            let s = &r.reading.sections[mid];
            let pts: Vec<(f64, f64)> = s.x.iter().zip(&s.height).map(|(x, h)| (x * 1e3, h * 1e6)).collect();
            let depth_um = prm.scene.groove_depth_mm * 1e3;
            let chart = XyChart::new(
                format!("{} (seed {}, y = {:.0} µm): σ = {:.2} µm", p.name, r.seed, s.y * 1e6, s.std * 1e6),
                Axis::linear("x along the groove (mm)"),
                Axis::linear("surface height (µm, plate top = 0)").with_range(-depth_um.min(200.0), 60.0),
            )
            .with_series(Series::new("surface contour", pts, SeriesStyle::Line).with_colour(ip));
            panels.push(Panel::Xy(chart));
        }
    }
    Figure::new(panels, 1).write_svg(&ctx.out("fig12_cross_sections.svg")?)?;

    // Fig. 13: experiment and simulation (paper) beside ours.
    let groups: Vec<String> = prm.powders.iter().map(|p| p.name.clone()).collect();
    let pv = |f: fn(&Table13Row) -> f64| groups.iter().map(|g| paper(g).map(f).unwrap_or(f64::NAN)).collect::<Vec<_>>();
    let chart = BarChart {
        title: "Fig. 13: standard deviation of the surface contour".into(),
        groups: groups.clone(),
        x_label: "powder".into(),
        y: Axis::linear("standard deviation (µm)"),
        series: vec![
            BarSeries { label: "paper experiment".into(), values: pv(|r| r.experiment_std), errors: None, paper: true },
            BarSeries { label: "paper simulation".into(), values: pv(|r| r.simulation_std), errors: None, paper: true },
            BarSeries {
                label: "this DEM (±1 spread)".into(),
                values: st.iter().map(|s| s.mean).collect(),
                errors: Some(st.iter().map(|s| s.spread).collect()),
                paper: false,
            },
        ],
    };
    crate::plots::write(&ctx.out("fig13_std.svg")?, &chart.to_svg(crate::plots::style::PANEL_SIZE)?)?;

    // Packing profile (first seed per powder).
    let mut chart = XyChart::new(
        "Layer packing fraction against height",
        Axis::linear("solid fraction"),
        Axis::linear("height (µm, plate top = 0)"),
    );
    for (ip, p) in prm.powders.iter().enumerate() {
        if let Some(r) = runs.iter().find(|r| r.powder == ip) {
            let pts = r.reading.packing.iter().zip(&r.reading.packing_z).map(|(f, z)| (*f, z * 1e6)).collect();
            chart = chart.with_series(
                Series::new(format!("{} (mean {:.3})", p.name, r.reading.packing_mean), pts, SeriesStyle::LineMarkers)
                    .with_colour(ip),
            );
        }
    }
    crate::plots::write(&ctx.out("packing_profile.svg")?, &chart.to_svg(crate::plots::style::PANEL_SIZE)?)?;

    // Verify records.
    let mut rec = Vec::new();
    for (p, s) in prm.powders.iter().zip(&st) {
        let Some(row) = paper(&p.name) else { continue };
        rec.push(VerifyRecord::new(
            format!("Table 13 / {} / Simulation (std)", p.name),
            row.simulation_std,
            s.mean,
            prm.verify.std,
        ));
        if let Some(imp) = row.simulation_improvement_pct {
            rec.push(VerifyRecord::new(
                format!("Table 13 / {} / Simulation improvement (%)", p.name),
                imp,
                s.improvement * 100.0,
                prm.verify.improvement,
            ));
        }
        if let Some(imp) = row.experiment_improvement_pct {
            rec.push(VerifyRecord::new(
                format!("Table 13 / {} / Experiment improvement (%)", p.name),
                imp,
                s.improvement * 100.0,
                prm.verify.improvement,
            ));
        }
    }
    // Ordering σ_PEEK > σ_CF30 > σ_CF50 (paper: 1 = holds).
    if st.len() >= 2 {
        let ordered = st.windows(2).all(|w| w[0].mean > w[1].mean);
        rec.push(VerifyRecord::new(
            "Table 13 / std ordering (decreasing with CF fraction)",
            1.0,
            if ordered { 1.0 } else { 0.0 },
            0.0,
        ));
    }
    ctx.write_verify(&rec)
}
