//! `contacts.json` of the deposition stage: the pair coefficients it ran with, where each
//! came from, and the Bond numbers its surface energies keep ([`crate::scenes::bond`]).

use super::{f64_or_nan, read_json, write_sorted_json};
use crate::scenes::bond::BondReference;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// `contacts.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepositionContacts {
    /// `table10` or `ga`: where the rolling friction and surface energy came from.
    pub contacts_source: String,
    /// The factors X0–X7 used.
    pub factors: ContactFactors,
    /// Where each factor came from, by symbol.
    pub factor_source: BTreeMap<String, String>,
    /// Where the sliding friction came from.
    pub mu_source: String,
    /// Where the restitution came from.
    pub e_source: String,
    /// Why the glass pairs have no surface energy.
    pub glass_surface_energy: String,
    /// The Bond numbers per J/m² of calibrated surface energy the powder pairs keep
    /// (those of the scene the surface energies were calibrated in).
    pub bond_reference: BondReference,
    /// Which scene `bond_reference` is that of.
    pub bond_reference_source: String,
    /// The coefficients per pair label (`PEEK-PEEK`, `CF-PEEK`, `CF-CF`, `PEEK-glass`, `CF-glass`).
    pub pairs: BTreeMap<String, PairContacts>,
}

/// One pair's coefficients (real, unscaled values, and the simulated surface energy).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairContacts {
    /// Sliding friction.
    #[serde(deserialize_with = "f64_or_nan")]
    pub mu: f64,
    /// Restitution.
    #[serde(deserialize_with = "f64_or_nan")]
    pub e: f64,
    /// Rolling friction.
    #[serde(deserialize_with = "f64_or_nan")]
    pub rolling_friction: f64,
    /// Surface energy, J/m².
    #[serde(deserialize_with = "f64_or_nan")]
    pub surface_energy: f64,
    /// The surface energy the stage's scene uses (its reference Bond number at its own
    /// grain sizes), J/m².
    #[serde(deserialize_with = "f64_or_nan")]
    pub surface_energy_simulated: f64,
    /// The pair's Bond number in the stage's scene (powder pairs; 0 for the glass pairs).
    #[serde(deserialize_with = "f64_or_nan")]
    pub bond_number: f64,
}

impl DepositionContacts {
    /// Read `contacts.json`.
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        read_json(path)
    }

    /// Write `contacts.json`.
    pub fn write(&self, path: &Path) -> anyhow::Result<()> {
        write_sorted_json(path, self)
    }

    /// The coefficients of pair `label`.
    pub fn pair(&self, label: &str) -> anyhow::Result<&PairContacts> {
        self.pairs.get(label).ok_or_else(|| anyhow::anyhow!("contacts.json has no pair {label}"))
    }
}

/// The calibrated / fixed rolling friction and surface energy (real values; the
/// paper's factors X0–X7 of Table 2): the deposition stage's `[contacts]` and the
/// `factors` of its `contacts.json`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactFactors {
    /// X0, PEEK–PEEK rolling friction.
    pub peek_peek_rolling: f64,
    /// X1, PEEK–CF rolling friction.
    pub peek_cf_rolling: f64,
    /// X2, CF–CF rolling friction.
    pub cf_cf_rolling: f64,
    /// X3, PEEK–glass rolling friction.
    pub peek_glass_rolling: f64,
    /// X4, CF–glass rolling friction.
    pub cf_glass_rolling: f64,
    /// X5, PEEK–PEEK surface energy, J/m².
    pub peek_peek_surface_energy: f64,
    /// X6, PEEK–CF surface energy, J/m².
    pub peek_cf_surface_energy: f64,
    /// X7, CF–CF surface energy, J/m².
    pub cf_cf_surface_energy: f64,
}

impl ContactFactors {
    /// Set factor `Xk` (k = 0…7; 7 and above: X7).
    pub fn set_factor(&mut self, k: usize, v: f64) {
        match k {
            0 => self.peek_peek_rolling = v,
            1 => self.peek_cf_rolling = v,
            2 => self.cf_cf_rolling = v,
            3 => self.peek_glass_rolling = v,
            4 => self.cf_glass_rolling = v,
            5 => self.peek_peek_surface_energy = v,
            6 => self.peek_cf_surface_energy = v,
            _ => self.cf_cf_surface_energy = v,
        }
    }
}
