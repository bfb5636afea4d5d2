//! Plackett–Burman two-level screening designs.
//!
//! Construction (Plackett & Burman 1946, Biometrika 33:305–325): the first row is a generator of
//! N − 1 signs; rows 2…N − 1 are its successive cyclic shifts to the right (each row's last sign
//! moves to the front); the last row is all −. Generators used:
//!
//! | N | generator | source |
//! |---|---|---|
//! | 8 | `+++−+−−` | PB 1946 |
//! | 12 | `++−+++−−−+−` | PB 1946 (the paper's Table 6) |
//! | 16 | `++++−+−++−−+−−−` | **not** PB's own (PB 1946 take N = 16 as the 2⁴ factorial); this is the cyclic row of Montgomery's *Design and Analysis of Experiments* table, a maximal-length (m-)sequence of x⁴ + x + 1, which gives an orthogonal cyclic design |
//! | 20 | `++−−++++−+−+−−−−++−` | PB 1946 |
//! | 24 | `+++++−+−++−−++−−+−+−−−−` | PB 1946 |
//!
//! Orthogonality of every column pair is checked by [`PbDesign::is_orthogonal`] and by tests.

use crate::stats::anova::{anova, Anova};
use crate::stats::error::StatsError;
use crate::stats::terms::main_effects;

/// Supported run counts.
pub const SUPPORTED_RUNS: [usize; 5] = [8, 12, 16, 20, 24];

/// The generator row for `n` runs, or None if unsupported.
pub fn generator(n: usize) -> Option<Vec<i8>> {
    let s = match n {
        8 => "+++-+--",
        12 => "++-+++---+-",
        16 => "++++-+-++--+---",
        20 => "++--++++-+-+----++-",
        24 => "+++++-+-++--++--+-+----",
        _ => return None,
    };
    Some(s.chars().map(|c| if c == '+' { 1 } else { -1 }).collect())
}

/// A Plackett–Burman design: `rows[r][c]` ∈ {−1, +1}, N rows, N − 1 columns.
#[derive(Debug, Clone, PartialEq)]
pub struct PbDesign {
    /// Coded levels, one row per run.
    pub rows: Vec<Vec<i8>>,
}

/// The cyclic Plackett–Burman design with `n` runs (n ∈ [`SUPPORTED_RUNS`]).
pub fn plackett_burman(n: usize) -> Result<PbDesign, String> {
    let g =
        generator(n).ok_or_else(|| format!("Plackett–Burman run count must be one of {SUPPORTED_RUNS:?}, got {n}"))?;
    let m = n - 1;
    let mut rows = Vec::with_capacity(n);
    for r in 0..m {
        rows.push((0..m).map(|c| g[(c + m - r) % m]).collect());
    }
    rows.push(vec![-1; m]);
    Ok(PbDesign { rows })
}

impl PbDesign {
    /// Number of runs.
    pub fn runs(&self) -> usize {
        self.rows.len()
    }

    /// Number of columns (N − 1).
    pub fn columns(&self) -> usize {
        self.rows.first().map(|r| r.len()).unwrap_or(0)
    }

    /// Every column balanced (N/2 each sign) and every pair of columns orthogonal.
    pub fn is_orthogonal(&self) -> bool {
        let m = self.columns();
        for a in 0..m {
            if self.rows.iter().map(|r| r[a] as i32).sum::<i32>() != 0 {
                return false;
            }
            for b in a + 1..m {
                if self.rows.iter().map(|r| r[a] as i32 * r[b] as i32).sum::<i32>() != 0 {
                    return false;
                }
            }
        }
        true
    }

    /// Whether the rows equal `other` in order (as printed, e.g. a paper's coded table).
    pub fn same_rows(&self, other: &[Vec<i8>]) -> bool {
        self.rows == other
    }

    /// Split the columns: the first `k` hold factors, the remaining N − 1 − k are dummies.
    /// Returns (factor columns, dummy columns) as coded f64 rows.
    pub fn split(&self, k: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let f = self.rows.iter().map(|r| r[..k].iter().map(|&v| v as f64).collect()).collect();
        let d = self.rows.iter().map(|r| r[k..].iter().map(|&v| v as f64).collect()).collect();
        (f, d)
    }
}

/// Main-effect ANOVA of a two-level screening design: `y ~ 1 + factors`, with the dummy
/// columns left out of the model so that their sums of squares form the residual (error).
/// For an orthogonal design this equals fitting the dummies and pooling their SS as error.
/// `coded` holds the factor columns only (±1).
pub fn main_effect_anova(coded: &[Vec<f64>], y: &[f64], names: &[&str]) -> Result<Anova, StatsError> {
    let k = coded.first().map(|r| r.len()).unwrap_or(0);
    anova(coded, y, &main_effects(k), names)
}
