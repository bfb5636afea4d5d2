//! Response-surface models: the full quadratic of Eq. 24 fitted in coded units, backward
//! elimination to a reduced model, and the model printed in coded and in actual units
//! (the forms of Eqs. 26 and 25).
//!
//! Fitting is always done in coded units (−1…+1, Eq. 23) so that coefficients are comparable
//! and the design is well conditioned; actual-unit coefficients are obtained by exact
//! polynomial substitution `X = (x − x0)/Δx` ([`substitute_affine`]).

use crate::doe::coding::Factors;
use crate::stats::anova::{anova, Anova};
use crate::stats::elimination::{backward_eliminate, EliminationStep};
use crate::stats::error::StatsError;
use crate::stats::terms::{full_quadratic, Term};
use std::collections::BTreeMap;

/// A polynomial as a map from monomial to coefficient.
pub type Polynomial = BTreeMap<Term, f64>;

/// Substitute `v_f = scale[f] · w_f + offset[f]` for every variable of `poly` and expand.
pub fn substitute_affine(poly: &Polynomial, scale: &[f64], offset: &[f64]) -> Polynomial {
    let mut out = Polynomial::new();
    for (term, &c) in poly {
        // Expand each factor's (s w + o)^e, then take the Cartesian product.
        let mut partial: Vec<(Vec<u8>, f64)> = vec![(vec![0; term.powers.len()], c)];
        for (f, &e) in term.powers.iter().enumerate() {
            if e == 0 {
                continue;
            }
            let mut next = Vec::new();
            for (pw, v) in &partial {
                for k in 0..=e {
                    let binom = binomial(e as u32, k as u32);
                    let mut q = pw.clone();
                    q[f] = k;
                    next.push((q, v * binom * scale[f].powi(k as i32) * offset[f].powi((e - k) as i32)));
                }
            }
            partial = next;
        }
        for (pw, v) in partial {
            *out.entry(Term { powers: pw }).or_insert(0.0) += v;
        }
    }
    out
}

fn binomial(n: u32, k: u32) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Convert a polynomial in coded factors into one in actual factors.
pub fn coded_to_actual(poly: &Polynomial, factors: &Factors) -> Polynomial {
    let scale: Vec<f64> = factors.0.iter().map(|f| 1.0 / f.step()).collect();
    let offset: Vec<f64> = factors.0.iter().map(|f| -f.centre() / f.step()).collect();
    substitute_affine(poly, &scale, &offset)
}

/// Convert a polynomial in actual factors into one in coded factors.
pub fn actual_to_coded(poly: &Polynomial, factors: &Factors) -> Polynomial {
    let scale: Vec<f64> = factors.0.iter().map(|f| f.step()).collect();
    let offset: Vec<f64> = factors.0.iter().map(|f| f.centre()).collect();
    substitute_affine(poly, &scale, &offset)
}

/// Evaluate a polynomial at `x`.
pub fn eval(poly: &Polynomial, x: &[f64]) -> f64 {
    poly.iter().map(|(t, c)| c * t.eval(x)).sum()
}

/// Human-readable `y = c0 + c1 A + …` with `digits` significant figures.
pub fn equation(poly: &Polynomial, names: &[&str], digits: usize) -> String {
    let mut items: Vec<(&Term, &f64)> = poly.iter().collect();
    items.sort_by_key(|(t, _)| (t.degree(), std::cmp::Reverse(t.powers.clone())));
    let mut s = String::new();
    for (i, (t, c)) in items.iter().enumerate() {
        let v = format!("{:.*e}", digits.saturating_sub(1), c.abs());
        let v: f64 = v.parse().unwrap_or(c.abs());
        let num = format!("{v}");
        let sign = if **c < 0.0 { "-" } else { "+" };
        if i == 0 {
            s.push_str(if **c < 0.0 { "-" } else { "" });
        } else {
            s.push_str(&format!(" {sign} "));
        }
        s.push_str(&num);
        if !t.is_intercept() {
            s.push(' ');
            s.push_str(&t.name(names));
        }
    }
    s
}

/// Prediction refused outside the coded box.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("refusing to extrapolate: factor `{factor}` at coded {coded} is outside [-1, 1] (pass allow_extrapolation to override)")]
pub struct ExtrapolationError {
    /// Name of the offending factor.
    pub factor: String,
    /// Its coded value.
    pub coded: f64,
}

/// A fitted (possibly reduced) response surface.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseSurface {
    /// Factors and their ranges (the coding of Eq. 23).
    pub factors: Factors,
    /// Names of the coded factors (`A`, `B`, `C`).
    pub coded_names: Vec<String>,
    /// ANOVA of the model in coded units.
    pub anova: Anova,
    /// Terms removed by backward elimination, in order (empty for a direct fit).
    pub removed: Vec<EliminationStep>,
}

impl ResponseSurface {
    /// Fit `terms` (coded units) to actual-unit `points` and responses `y`.
    pub fn fit(
        factors: &Factors,
        coded_names: &[&str],
        points: &[Vec<f64>],
        y: &[f64],
        terms: &[Term],
    ) -> Result<Self, StatsError> {
        let coded: Vec<Vec<f64>> = points.iter().map(|p| factors.to_coded(p)).collect();
        let a = anova(&coded, y, terms, coded_names)?;
        Ok(Self {
            factors: factors.clone(),
            coded_names: coded_names.iter().map(|s| s.to_string()).collect(),
            anova: a,
            removed: vec![],
        })
    }

    /// Fit the full quadratic model of Eq. 24.
    pub fn full_quadratic(
        factors: &Factors,
        coded_names: &[&str],
        points: &[Vec<f64>],
        y: &[f64],
    ) -> Result<Self, StatsError> {
        Self::fit(factors, coded_names, points, y, &full_quadratic(factors.0.len()))
    }

    /// Full quadratic, then backward elimination at `alpha` (hierarchical if asked).
    pub fn reduced(
        factors: &Factors,
        coded_names: &[&str],
        points: &[Vec<f64>],
        y: &[f64],
        alpha: f64,
        hierarchy: bool,
    ) -> Result<Self, StatsError> {
        let coded: Vec<Vec<f64>> = points.iter().map(|p| factors.to_coded(p)).collect();
        let e = backward_eliminate(&coded, y, &full_quadratic(factors.0.len()), coded_names, alpha, hierarchy)?;
        Ok(Self {
            factors: factors.clone(),
            coded_names: coded_names.iter().map(|s| s.to_string()).collect(),
            anova: e.anova,
            removed: e.removed,
        })
    }

    /// The model in coded units (the form of Eq. 26).
    pub fn coded_polynomial(&self) -> Polynomial {
        self.anova.terms.iter().cloned().zip(self.anova.fit.coefficients.iter().cloned()).collect()
    }

    /// The model in actual units (the form of Eq. 25).
    pub fn actual_polynomial(&self) -> Polynomial {
        coded_to_actual(&self.coded_polynomial(), &self.factors)
    }

    /// The coded equation as text.
    pub fn equation_coded(&self, digits: usize) -> String {
        let names: Vec<&str> = self.coded_names.iter().map(|s| s.as_str()).collect();
        equation(&self.coded_polynomial(), &names, digits)
    }

    /// The actual-unit equation as text.
    pub fn equation_actual(&self, digits: usize) -> String {
        equation(&self.actual_polynomial(), &self.factors.names(), digits)
    }

    /// Predict at coded point `c`; errors outside [−1, 1] unless `allow_extrapolation`.
    pub fn predict_coded(&self, c: &[f64], allow_extrapolation: bool) -> Result<f64, ExtrapolationError> {
        if !allow_extrapolation {
            for (i, &v) in c.iter().enumerate() {
                if !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&v) || v.is_nan() {
                    return Err(ExtrapolationError {
                        factor: self.coded_names.get(i).cloned().unwrap_or_default(),
                        coded: v,
                    });
                }
            }
        }
        Ok(eval(&self.coded_polynomial(), c))
    }

    /// Predict at actual point `x`; errors outside the factor ranges unless `allow_extrapolation`.
    pub fn predict_actual(&self, x: &[f64], allow_extrapolation: bool) -> Result<f64, ExtrapolationError> {
        self.predict_coded(&self.factors.to_coded(x), allow_extrapolation)
    }
}
