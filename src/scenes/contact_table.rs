//! The PEEK / CF / glass contact table of the powder model: one set of
//! coefficients (e, μ, μ_r, γ) per material pair, as the paper's Table 4 (μ, e)
//! and Table 2 (μ_r, γ) list them, mapped onto the engine's
//! [`InteractionTable`].
//!
//! Material indices are fixed: 0 = PEEK, 1 = CF, 2 = glass (the plate, funnel and cup).

use crate::dem::material::{InteractionTable, Material, PairCoefficients};

/// One of the three solids of the scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Phase {
    /// PEEK powder particles (material index 0).
    Peek,
    /// Carbon-fibre clumps (material index 1).
    Cf,
    /// The glass plate / walls (material index 2).
    Glass,
}

impl Phase {
    /// Material index in the engine's table.
    pub fn index(self) -> u16 {
        match self {
            Phase::Peek => 0,
            Phase::Cf => 1,
            Phase::Glass => 2,
        }
    }

    /// Parse `PEEK`, `CF`, `glass` (case-insensitive).
    pub fn parse(s: &str) -> Option<Phase> {
        match s.trim().to_ascii_lowercase().as_str() {
            "peek" => Some(Phase::Peek),
            "cf" => Some(Phase::Cf),
            "glass" => Some(Phase::Glass),
            _ => None,
        }
    }
}

/// The five powder pairs of the paper (Table 4 / Table 2), in a fixed order.
pub const PAIRS: [(Phase, Phase); 5] = [
    (Phase::Peek, Phase::Peek),
    (Phase::Peek, Phase::Cf),
    (Phase::Cf, Phase::Cf),
    (Phase::Peek, Phase::Glass),
    (Phase::Cf, Phase::Glass),
];

/// Parse a pair label such as `CF-PEEK`, `PEEK-glass` into a sorted pair.
pub fn parse_pair(label: &str) -> Option<(Phase, Phase)> {
    let (a, b) = label.split_once('-')?;
    let (a, b) = (Phase::parse(a)?, Phase::parse(b)?);
    Some(if a <= b { (a, b) } else { (b, a) })
}

/// Canonical label of a sorted pair (`PEEK-CF`, `CF-glass`, …) as in Table 2.
pub fn pair_label(p: (Phase, Phase)) -> &'static str {
    match p {
        (Phase::Peek, Phase::Peek) => "PEEK-PEEK",
        (Phase::Peek, Phase::Cf) | (Phase::Cf, Phase::Peek) => "PEEK-CF",
        (Phase::Cf, Phase::Cf) => "CF-CF",
        (Phase::Peek, Phase::Glass) | (Phase::Glass, Phase::Peek) => "PEEK-glass",
        (Phase::Cf, Phase::Glass) | (Phase::Glass, Phase::Cf) => "CF-glass",
        (Phase::Glass, Phase::Glass) => "glass-glass",
    }
}

/// Coefficients of every pair (real, unscaled values: the scene applies its
/// stiffness / coarse-graining rescaling of γ).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTable {
    /// Coefficients of the five powder pairs, in the order of [`PAIRS`].
    pub pairs: [PairCoefficients; 5],
}

impl ContactTable {
    /// A table with every pair set to `c`.
    pub fn uniform(c: PairCoefficients) -> Self {
        Self { pairs: [c; 5] }
    }

    /// Mutable coefficients of pair `p` (either order); `None` for glass–glass.
    pub fn get_mut(&mut self, p: (Phase, Phase)) -> Option<&mut PairCoefficients> {
        let p = if p.0 <= p.1 { p } else { (p.1, p.0) };
        PAIRS.iter().position(|&q| q == p).map(|k| &mut self.pairs[k])
    }

    /// Coefficients of pair `p` (either order). Glass–glass never touches in these
    /// scenes; it gets the PEEK–glass coefficients so the table is complete.
    pub fn get(&self, p: (Phase, Phase)) -> PairCoefficients {
        let p = if p.0 <= p.1 { p } else { (p.1, p.0) };
        match PAIRS.iter().position(|&q| q == p) {
            Some(k) => self.pairs[k],
            None => self.pairs[3],
        }
    }

    /// The engine's table for materials `[peek, cf, glass]` (already scaled), with
    /// every surface energy multiplied by `gamma_scale`.
    pub fn interaction_table(&self, materials: [Material; 3], gamma_scale: f64) -> InteractionTable {
        let phases = [Phase::Peek, Phase::Cf, Phase::Glass];
        InteractionTable::new(materials.to_vec(), |i, j| {
            let mut c = self.get((phases[i], phases[j]));
            c.surface_energy *= gamma_scale;
            c
        })
    }
}
