//! The deposition ladder of the `fidelity` stage: the layer-surface σ (µm) of the blade
//! deposition scene under model reductions (domain width, time-step fraction, stiffness
//! reduction, CF size cut-off, CDT vs EPSD, relaxation cut-off, …) against the most
//! faithful deposition run the profile affords.
//!
//! The base model is the deposition stage's own: its `scene` and `layer` parameters as
//! recorded in its manifest (the canonical parameters it was built with), the pair
//! coefficients it used (`contacts.json`), the solids of its `materials` and the psd
//! stage's samples. Every rung is that model with JSON-path overrides (`"scene.width_mm"
//! = 0.3`), like the AOR ladder; a path the model lacks is an error naming it. The scene
//! code is called through its public API only (`scenes::deposition::build`, `run`,
//! `layer::read_layer`).

use super::ladder::{Ladder, Quantity, Row, Run};
use super::rungs::{apply_overrides, validate_rungs, Overrides, Rung};
use crate::artifacts::DepositionContacts;
use crate::error::{FieldError, Validate};
use crate::materials::Elastic;
use crate::pipeline::pool::thread_cpu_seconds;
use crate::scenes::deposition::layer::{self, LayerParams};
use crate::scenes::deposition::{self as dep, Contacts, DepositionParams, PairContact, Powder, Solids};
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::time::Instant;

/// Parameters of the deposition ladder (`[deposition]` of `stages/fidelity.toml`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositionLadderParams {
    /// Which of the deposition stage's `powders` (by name) the ladder runs.
    pub powder: String,
    /// Packing seeds (≥ 2): every rung and the reference run each.
    pub seeds: Vec<u64>,
    /// Overrides of the deposition model giving the reference.
    #[serde(default)]
    pub reference: Overrides,
    /// The ladder.
    pub rungs: Vec<Rung>,
    /// Each profile's own deposition model as overrides (absolute values of every key in
    /// which the profiles' deposition models differ; `tests/stages/fidelity_ladder.rs` checks
    /// them against pipeline.toml).
    #[serde(default)]
    pub profiles: BTreeMap<String, Overrides>,
}

impl Validate for DepositionLadderParams {
    fn validate(&self) -> Result<(), FieldError> {
        if self.powder.trim().is_empty() {
            return Err(FieldError::new("powder", "must name one of the deposition stage's powders"));
        }
        validate_rungs(&self.seeds, &self.rungs, &self.reference, &self.profiles)
    }
}

/// The deposition model: the scene and its layer reading.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositionModel {
    /// The scene.
    pub scene: DepositionParams,
    /// The layer reading.
    pub layer: LayerParams,
}

/// The overridable part of the deposition stage's parameters (JSON, as in its
/// manifest): `{"scene": …, "layer": …}`.
pub fn deposition_base(stage_params: &Value) -> Result<Value, String> {
    let mut m = serde_json::Map::new();
    for k in ["scene", "layer"] {
        let v = stage_params.get(k).ok_or_else(|| format!("the deposition parameters have no `{k}` table"))?;
        m.insert(k.into(), v.clone());
    }
    Ok(Value::Object(m))
}

/// `base + overrides`, type-checked (`deny_unknown_fields`) and validated.
pub fn deposition_model(base: &Value, overrides: &Overrides) -> Result<DepositionModel, String> {
    let j = apply_overrides(base, overrides)?;
    let scene: DepositionParams =
        serde_json::from_value(j["scene"].clone()).map_err(|e| format!("overridden deposition scene: {e}"))?;
    let layer: LayerParams =
        serde_json::from_value(j["layer"].clone()).map_err(|e| format!("overridden layer reading: {e}"))?;
    scene.validate().map_err(|e| format!("overridden deposition scene: {}", e.within("scene")))?;
    layer.validate().map_err(|e| format!("overridden layer reading: {}", e.within("layer")))?;
    Ok(DepositionModel { scene, layer })
}

/// A rung's model and effective overrides: `base + profiles[rung.profile] + rung.overrides`.
pub fn deposition_rung_model(
    base: &Value,
    p: &DepositionLadderParams,
    r: &Rung,
) -> Result<(DepositionModel, Overrides), String> {
    let mut o = match &r.profile {
        Some(q) => p.profiles.get(q).cloned().ok_or_else(|| format!("no [deposition.profiles.{q}] declared"))?,
        None => Overrides::new(),
    };
    o.extend(r.overrides.iter().map(|(k, v)| (k.clone(), v.clone())));
    Ok((deposition_model(base, &o)?, o))
}

/// The pair coefficients of the deposition stage's `contacts.json` (`pairs.<pair>.mu`,
/// `e`, `rolling_friction`, `surface_energy`: real, unscaled values).
pub fn contacts_from(c: &DepositionContacts) -> Result<Contacts, String> {
    c.bond_reference.validate().map_err(|e| format!("contacts.json: bond_reference.{e}"))?;
    let pair = |name: &str| -> Result<PairContact, String> {
        let p = c.pair(name).map_err(|e| e.to_string())?;
        Ok(PairContact { mu: p.mu, e: p.e, mu_r: p.rolling_friction, gamma: p.surface_energy })
    };
    Ok(Contacts {
        peek_peek: pair("PEEK-PEEK")?,
        peek_cf: pair("CF-PEEK")?,
        cf_cf: pair("CF-CF")?,
        peek_glass: pair("PEEK-glass")?,
        cf_glass: pair("CF-glass")?,
        bond: c.bond_reference,
    })
}

/// Solids of the deposition stage's `materials` parameter.
pub fn solids_from_params(stage_params: &Value) -> Result<Solids, String> {
    let m: BTreeMap<String, Elastic> = serde_json::from_value(stage_params["materials"].clone())
        .map_err(|e| format!("deposition parameters, materials: {e}"))?;
    let get = |n: &str| -> Result<crate::dem::Material, String> {
        let e = m.get(n).ok_or_else(|| format!("deposition parameters: no materials.{n}"))?;
        Ok(crate::dem::Material {
            name: n.into(),
            density: e.density,
            youngs_modulus: e.youngs_modulus,
            poisson: e.poisson,
        })
    };
    Ok(Solids { peek: get("peek")?, cf: get("cf")?, glass: get("glass")? })
}

/// The powder named `name` among the deposition stage's `powders`.
pub fn powder_from_params(stage_params: &Value, name: &str) -> Result<Powder, String> {
    let list = stage_params["powders"].as_array().ok_or("deposition parameters: no `powders` list")?;
    let known: Vec<&str> = list.iter().filter_map(|p| p["name"].as_str()).collect();
    let p = list
        .iter()
        .find(|p| p["name"].as_str() == Some(name))
        .ok_or_else(|| format!("the deposition stage has no powder {name:?} (it has {known:?})"))?;
    let cf = p["cf_mass_fraction"].as_f64().ok_or("powders[].cf_mass_fraction is not a number")?;
    Ok(Powder { name: name.into(), cf_mass_fraction: cf })
}

/// Everything a deposition run needs besides its model.
pub struct DepositionInputs {
    /// Solids.
    pub solids: Solids,
    /// Pair coefficients.
    pub contacts: Contacts,
    /// The powder.
    pub powder: Powder,
    /// PEEK diameters, µm (psd samples).
    pub peek_diameters_um: Vec<f64>,
    /// CF lengths, µm (psd samples).
    pub cf_lengths_um: Vec<f64>,
}

/// One measured deposition run: the ladder run plus the scene's own figures.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositionRun {
    /// The ladder's view (σ in µm, costs).
    pub run: Run,
    /// Spheres.
    pub spheres: usize,
    /// Time step, s.
    pub dt: f64,
    /// Steps.
    pub steps: u64,
    /// Whether the layer came to rest before the relaxation limit.
    pub at_rest: bool,
    /// Strays excluded from the contour.
    pub strays: usize,
    /// Packing fraction of the layer.
    pub packing: f64,
}

/// Build, run and read one deposition run; a build or engine failure is returned as a
/// stopped run (σ NaN, the message), never as an error.
pub fn run_one(m: &DepositionModel, inp: &DepositionInputs, seed: u64) -> DepositionRun {
    let (c0, t0) = (thread_cpu_seconds(), Instant::now());
    let r = (|| -> anyhow::Result<(dep::DepositionResult, layer::LayerReading)> {
        let sc = dep::build(
            &m.scene,
            &inp.solids,
            &inp.contacts,
            &inp.powder,
            &inp.peek_diameters_um,
            &inp.cf_lengths_um,
            seed,
        )?;
        let geom = sc.layer_geometry();
        let res = sc.run(&mut |_, _| {})?;
        let reading = layer::read_layer(&res.positions, &res.radii, &geom, &m.layer)
            .map_err(|e| anyhow::anyhow!("layer reading: {e}"))?;
        Ok((res, reading))
    })();
    let wall = t0.elapsed().as_secs_f64();
    let cpu = thread_cpu_seconds() - c0;
    match r {
        Ok((res, reading)) => {
            let sig: Vec<f64> = reading.sections.iter().map(|s| s.std * 1e6).collect();
            DepositionRun {
                run: Run {
                    seed,
                    value: layer::mean_std(&sig).0,
                    wall_s: wall,
                    cpu_s: cpu,
                    particle_steps: res.spheres as f64 * res.steps as f64,
                    error: None,
                },
                spheres: res.spheres,
                dt: res.dt,
                steps: res.steps,
                at_rest: res.at_rest,
                strays: reading.strays,
                packing: reading.packing_mean,
            }
        }
        Err(e) => DepositionRun {
            run: Run {
                seed,
                value: f64::NAN,
                wall_s: wall,
                cpu_s: cpu,
                particle_steps: f64::NAN,
                error: Some(format!("{e:#}").replace(['\n', '"', ','], " ")),
            },
            spheres: 0,
            dt: f64::NAN,
            steps: 0,
            at_rest: false,
            strays: 0,
            packing: f64::NAN,
        },
    }
}

/// A rung of the deposition ladder, measured.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositionRung {
    /// Name (`reference` first).
    pub name: String,
    /// Effective overrides.
    pub overrides: Overrides,
    /// Its model.
    pub model: DepositionModel,
    /// Per seed.
    pub runs: Vec<DepositionRun>,
}

/// The measured rungs as a generic ladder, each marked with the declared profiles whose
/// model equals its model.
pub fn depo_ladder(rungs: &[DepositionRung], profiles: &[(String, DepositionModel)], powder: &str) -> Ladder {
    Ladder {
        quantity: Quantity {
            scene: format!("Deposition scene ({powder})"),
            name: "σ".into(),
            unit: "µm".into(),
            csv_stem: "sigma".into(),
            csv_unit: "um".into(),
        },
        rows: rungs
            .iter()
            .map(|r| Row {
                name: r.name.clone(),
                overrides: r.overrides.clone(),
                runs: r.runs.iter().map(|c| c.run.clone()).collect(),
                profiles: profiles.iter().filter(|(_, m)| *m == r.model).map(|(n, _)| n.clone()).collect(),
            })
            .collect(),
    }
}

/// The per-run CSV of the deposition ladder.
pub fn runs_csv(rungs: &[DepositionRung]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from(
        "rung,seed,sigma_um,wall_s,cpu_s,particle_steps,spheres,steps,dt_s,at_rest,strays,packing_fraction,error\n",
    );
    for r in rungs {
        for c in &r.runs {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},\"{}\"",
                r.name,
                c.run.seed,
                c.run.value,
                c.run.wall_s,
                c.run.cpu_s,
                c.run.particle_steps,
                c.spheres,
                c.steps,
                c.dt,
                c.at_rest,
                c.strays,
                c.packing,
                c.run.error.as_deref().unwrap_or("")
            );
        }
    }
    s
}

/// Extra per-rung CSV columns (spheres, dt, runs at rest, mean strays).
pub fn extra_columns(rungs: &[DepositionRung], row: &Row) -> Vec<(String, String)> {
    let r = rungs.iter().find(|r| r.name == row.name).expect("every row is a rung");
    let ok: Vec<&DepositionRun> = r.runs.iter().filter(|c| c.run.error.is_none()).collect();
    let strays =
        if ok.is_empty() { f64::NAN } else { ok.iter().map(|c| c.strays as f64).sum::<f64>() / ok.len() as f64 };
    vec![
        ("spheres".into(), r.runs[0].spheres.to_string()),
        ("dt_s".into(), r.runs[0].dt.to_string()),
        ("at_rest_runs".into(), r.runs.iter().filter(|c| c.at_rest).count().to_string()),
        ("strays_per_run".into(), strays.to_string()),
    ]
}
