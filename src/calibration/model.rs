//! The one DEM model of the calibration chain ([`DemModel`]: AOR scene, reductions,
//! powder scaling, heap reading), declared once in `stages/pb.toml` and carried
//! downstream in `model.json` ([`ModelFile`]) together with the measured inputs it was
//! built from ([`ModelInputs`]: psd samples, μ per pair from `incline`, e per pair from
//! `restitution`, Table 1 solids), so that calibration and verification cannot drift apart.

use crate::artifacts::psd_samples;
use crate::error::{check_positive, FieldError, Validate};
use crate::measure::AorParams;
use crate::scenes::aor::{AorScene, DemReduction, PowderModel, Solids};
use crate::scenes::bond::BondReference;
use crate::scenes::contact_table::{pair_label, parse_pair, ContactTable, Phase, PAIRS};
use crate::scenes::powder_mix::{MixScaling, Powder};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The DEM model of the calibration chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemModel {
    /// AOR scene geometry and schedule.
    pub scene: AorScene,
    /// Stiffness / surface-energy / time-step reductions.
    pub reduction: DemReduction,
    /// Powder scaling (coarse-graining, CF fibre, cut-offs).
    pub mix: MixScaling,
    /// Heap reading (lengths in units of d, the median scaled PEEK diameter).
    pub reading: AorParams,
    /// Engine throughput used for the printed run-time estimate, particle-steps/s per core.
    pub throughput: f64,
}

impl Validate for DemModel {
    fn validate(&self) -> Result<(), FieldError> {
        self.scene.validate().map_err(|e| e.within("scene"))?;
        self.reduction.validate().map_err(|e| e.within("reduction"))?;
        self.mix.validate().map_err(|e| e.within("mix"))?;
        self.reading.validate().map_err(|e| e.within("reading"))?;
        check_positive("throughput", self.throughput)
    }
}

/// Everything measured upstream that a case needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelInputs {
    /// Table 1 solids.
    pub solids: Solids,
    /// Sliding friction per pair label (incline stage).
    pub mu: BTreeMap<String, f64>,
    /// Restitution per pair label (restitution stage).
    pub e: BTreeMap<String, f64>,
    /// PEEK diameters, µm (psd stage).
    pub peek_diameters_um: Vec<f64>,
    /// CF lengths, µm (psd stage).
    pub cf_lengths_um: Vec<f64>,
}

/// `model.json`: the model and its inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// The DEM model.
    pub model: DemModel,
    /// Its measured inputs.
    pub inputs: ModelInputs,
}

impl ModelFile {
    /// Read `model.json`.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        Ok(serde_json::from_str(&std::fs::read_to_string(path)?)?)
    }

    /// Write `model.json` (deterministic: sorted maps, shortest floats).
    pub fn write(&self, path: &Path) -> anyhow::Result<()> {
        std::fs::write(path, serde_json::to_string(self)? + "\n")?;
        Ok(())
    }

    /// The simulated powder at CF mass fraction `w` with the contacts `contacts`.
    pub fn powder_model(&self, w: f64, contacts: ContactTable) -> PowderModel {
        PowderModel {
            solids: self.inputs.solids,
            powder: self.powder(w),
            contacts,
            reduction: self.model.reduction.clone(),
            mix: self.model.mix.clone(),
        }
    }

    /// The damped stable-step factor of the runs at CF mass fraction `w`
    /// ([`crate::dem::timestep::damped_step_factor`]): that of the most damped powder
    /// pair the case holds (the CF pairs only when `w > 0`), with e from the inputs as
    /// [`super::factors::contact_table`] takes it.
    pub fn damped_step_factor(&self, w: f64) -> f64 {
        PAIRS
            .iter()
            .filter(|p| w > 0.0 || (p.0 != Phase::Cf && p.1 != Phase::Cf))
            .filter_map(|p| self.inputs.e.get(pair_label(*p)))
            .map(|&e| crate::dem::timestep::damped_step_factor(e.clamp(1e-6, 1.0)))
            .fold(1.0, f64::min)
    }

    /// The Bond numbers the calibration scene gives the powder pairs, per J/m² of the
    /// calibrated surface energy: what every other scene keeps ([`crate::scenes::bond`]).
    pub fn bond_reference(&self) -> BondReference {
        crate::scenes::powder_model::bond_reference(&self.model.reduction, &self.model.mix, &self.powder(0.0))
    }

    /// The powder at CF mass fraction `w`.
    pub fn powder(&self, w: f64) -> Powder {
        Powder {
            peek_diameters_um: self.inputs.peek_diameters_um.clone(),
            cf_lengths_um: self.inputs.cf_lengths_um.clone(),
            cf_mass_fraction: w,
            peek_density: self.inputs.solids.peek.density,
            cf_density: self.inputs.solids.cf.density,
        }
    }
}

/// Read `pair` → `col` from a per-pair CSV, keyed by the canonical pair label.
pub fn read_pair_column(path: &Path, col: &str) -> anyhow::Result<BTreeMap<String, f64>> {
    let mut r = csv::ReaderBuilder::new().comment(Some(b'#')).from_path(path)?;
    let h = r.headers()?.clone();
    let kp = h
        .iter()
        .position(|x| x.trim() == "pair")
        .ok_or_else(|| anyhow::anyhow!("{}: no column `pair`", path.display()))?;
    let kv = h
        .iter()
        .position(|x| x.trim() == col)
        .ok_or_else(|| anyhow::anyhow!("{}: no column `{col}`", path.display()))?;
    let mut out = BTreeMap::new();
    for rec in r.records() {
        let rec = rec?;
        let label = rec.get(kp).unwrap_or("");
        let p = parse_pair(label).ok_or_else(|| anyhow::anyhow!("{}: unknown pair `{label}`", path.display()))?;
        out.insert(pair_label(p).to_string(), rec.get(kv).unwrap_or("").trim().parse::<f64>()?);
    }
    Ok(out)
}

impl ModelInputs {
    /// Gather the model inputs from the upstream stages psd, incline and restitution;
    /// `input(stage, file)` is the path of an upstream output
    /// ([`crate::pipeline::StageContext::input`]).
    pub fn load(solids: Solids, input: &dyn Fn(&str, &str) -> anyhow::Result<PathBuf>) -> anyhow::Result<Self> {
        let peek = psd_samples::read(&input("psd", "peek_samples.csv")?)?;
        let cf = psd_samples::read(&input("psd", "cf_samples.csv")?)?;
        let mu = read_pair_column(&input("incline", "incline.csv")?, "mu")?;
        let e = read_pair_column(&input("restitution", "restitution.csv")?, "e")?;
        for p in PAIRS {
            let l = pair_label(p);
            anyhow::ensure!(mu.contains_key(l), "incline.csv has no pair {l}");
            anyhow::ensure!(e.contains_key(l), "restitution.csv has no pair {l}");
        }
        Ok(ModelInputs { solids, mu, e, peek_diameters_um: peek, cf_lengths_um: cf })
    }
}
