//! Backward elimination of insignificant model terms.
//!
//! Repeatedly fit, find the term with the largest Type III p-value among those that may leave,
//! and drop it while that p-value exceeds `alpha`. With `hierarchy`, a term may not leave while
//! the model still holds a higher-order term containing it (e.g. `C` stays while `BC` stays),
//! which is Design-Expert's default and keeps the model invariant under factor coding.

use crate::stats::anova::{anova, Anova};
use crate::stats::error::StatsError;
use crate::stats::terms::Term;

/// One removal.
#[derive(Debug, Clone, PartialEq)]
pub struct EliminationStep {
    /// Name of the removed term.
    pub term: String,
    /// Its p-value in the model it was removed from.
    pub p_value: f64,
}

/// Result of a backward elimination.
#[derive(Debug, Clone, PartialEq)]
pub struct Elimination {
    /// The reduced model's ANOVA.
    pub anova: Anova,
    /// Terms removed, in order.
    pub removed: Vec<EliminationStep>,
}

/// Backward elimination from `terms` (first the intercept) at significance `alpha`.
pub fn backward_eliminate(
    points: &[Vec<f64>],
    y: &[f64],
    terms: &[Term],
    factor_names: &[&str],
    alpha: f64,
    hierarchy: bool,
) -> Result<Elimination, StatsError> {
    let mut current: Vec<Term> = terms.to_vec();
    let mut removed = Vec::new();
    loop {
        let a = anova(points, y, &current, factor_names)?;
        let mut worst: Option<(usize, f64)> = None;
        for (i, t) in current.iter().enumerate().skip(1) {
            if hierarchy && current.iter().any(|o| o != t && t.divides(o)) {
                continue;
            }
            let p = a.row(&a.term_names[i]).and_then(|r| r.p_value).unwrap_or(f64::NAN);
            if p.is_nan() {
                continue;
            }
            if worst.map(|(_, wp)| p > wp).unwrap_or(true) {
                worst = Some((i, p));
            }
        }
        match worst {
            Some((i, p)) if p > alpha && current.len() > 2 => {
                removed.push(EliminationStep { term: a.term_names[i].clone(), p_value: p });
                current.remove(i);
            }
            _ => return Ok(Elimination { anova: a, removed }),
        }
    }
}
