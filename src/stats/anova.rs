//! Analysis of variance in the style of Design-Expert.
//!
//! Rows, in order: `Model`, one row per term (Type III, i.e. partial, sums of squares: the
//! increase of the residual sum of squares when that term alone is dropped from the model),
//! `Residual`, `Lack of Fit` and `Pure Error` (only when the design has replicated points and
//! lack of fit has degrees of freedom), `Cor Total`. F-values are each mean square over the
//! residual mean square (lack of fit over pure error for its row); p-values are upper tails of
//! the F distribution ([`crate::stats::fdist::f_sf`]). Summary statistics: R², adjusted R²,
//! predicted R² from PRESS, adequate precision, standard deviation and mean.

use crate::stats::error::StatsError;
use crate::stats::fdist::f_sf;
use crate::stats::least_squares::{fit, LeastSquares};
use crate::stats::terms::{design_matrix, Term};
use std::collections::BTreeMap;

/// One line of an ANOVA table.
#[derive(Debug, Clone, PartialEq)]
pub struct AnovaRow {
    /// `Model`, a term name, `Residual`, `Lack of Fit`, `Pure Error` or `Cor Total`.
    pub source: String,
    /// Sum of squares.
    pub sum_sq: f64,
    /// Degrees of freedom.
    pub df: usize,
    /// Mean square `sum_sq / df` (None when df = 0 or for `Cor Total`).
    pub mean_sq: Option<f64>,
    /// F-value (None where no test applies).
    pub f_value: Option<f64>,
    /// p-value `P(F > f_value)`.
    pub p_value: Option<f64>,
}

/// A fitted model with its ANOVA.
#[derive(Debug, Clone, PartialEq)]
pub struct Anova {
    /// The model's terms (first is the intercept).
    pub terms: Vec<Term>,
    /// Term names, aligned with `terms`.
    pub term_names: Vec<String>,
    /// The least-squares fit.
    pub fit: LeastSquares,
    /// Table rows in Design-Expert order.
    pub rows: Vec<AnovaRow>,
    /// Coefficient of determination `1 - SSE/SST`.
    pub r2: f64,
    /// Adjusted R² `1 - (SSE/df_res)/(SST/(n-1))` (NaN when df_res = 0).
    pub adj_r2: f64,
    /// Predicted R² `1 - PRESS/SST`; None when a run has leverage 1 (PRESS undefined).
    pub pred_r2: Option<f64>,
    /// PRESS, the sum of squared leave-one-out residuals `(e_i / (1 - h_ii))²`.
    pub press: Option<f64>,
    /// Adequate precision `(max ŷ - min ŷ) / sqrt(p MSE / n)`; None when MSE = 0 or df_res = 0.
    pub adeq_precision: Option<f64>,
    /// Residual standard deviation `sqrt(MSE)`.
    pub std_dev: f64,
    /// Mean response.
    pub mean: f64,
    /// Residual degrees of freedom.
    pub df_residual: usize,
    /// Residual mean square (NaN when df_res = 0).
    pub ms_residual: f64,
}

impl Anova {
    /// The row named `source`, if any.
    pub fn row(&self, source: &str) -> Option<&AnovaRow> {
        self.rows.iter().find(|r| r.source == source)
    }

    /// Coefficient of the term named `name`, if present.
    pub fn coefficient(&self, name: &str) -> Option<f64> {
        self.term_names.iter().position(|n| n == name).map(|i| self.fit.coefficients[i])
    }
}

fn ms(ss: f64, df: usize) -> Option<f64> {
    (df > 0).then(|| ss / df as f64)
}

/// Fit `terms` to (`points`, `y`) and build the ANOVA table. `terms[0]` must be the intercept.
/// `factor_names` name the factors for the term rows (`A`, `B`… or `X0`, `X1`…).
pub fn anova(points: &[Vec<f64>], y: &[f64], terms: &[Term], factor_names: &[&str]) -> Result<Anova, StatsError> {
    if terms.first().map(|t| !t.is_intercept()).unwrap_or(true) {
        return Err(StatsError::Dimension("the first model term must be the intercept".into()));
    }
    if points.iter().any(|p| p.len() != terms[0].powers.len()) {
        return Err(StatsError::Dimension("points and terms have different numbers of factors".into()));
    }
    let x = design_matrix(points, terms);
    let full = fit(&x, y)?;
    let n = y.len();
    let p = terms.len();
    let mean = y.iter().sum::<f64>() / n as f64;
    let sst: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
    let sse = full.sse;
    let df_res = n - p;
    let ms_res = if df_res > 0 { sse / df_res as f64 } else { f64::NAN };
    let test = |ss: f64, df: usize| -> (Option<f64>, Option<f64>, Option<f64>) {
        let m = ms(ss, df);
        if df_res == 0 || m.is_none() || ms_res <= 0.0 {
            return (m, None, None);
        }
        let f = m.unwrap() / ms_res;
        (m, Some(f), Some(f_sf(f, df as f64, df_res as f64)))
    };

    let names: Vec<String> = terms.iter().map(|t| t.name(factor_names)).collect();
    let mut rows = Vec::new();
    let ss_model = (sst - sse).max(0.0);
    let (m, f, pv) = test(ss_model, p - 1);
    rows.push(AnovaRow { source: "Model".into(), sum_sq: ss_model, df: p - 1, mean_sq: m, f_value: f, p_value: pv });
    for (drop, name) in names.iter().enumerate().skip(1) {
        let keep: Vec<usize> = (0..p).filter(|&c| c != drop).collect();
        let xr = x.select_columns(keep.iter());
        let reduced = fit(&xr, y)?;
        let ss = (reduced.sse - sse).max(0.0);
        let (m, f, pv) = test(ss, 1);
        rows.push(AnovaRow { source: name.clone(), sum_sq: ss, df: 1, mean_sq: m, f_value: f, p_value: pv });
    }
    rows.push(AnovaRow {
        source: "Residual".into(),
        sum_sq: sse,
        df: df_res,
        mean_sq: ms(sse, df_res),
        f_value: None,
        p_value: None,
    });

    // Pure error from replicated design points (exact coordinate equality).
    let mut groups: BTreeMap<Vec<u64>, Vec<f64>> = BTreeMap::new();
    for (pt, &v) in points.iter().zip(y) {
        groups.entry(pt.iter().map(|c| c.to_bits()).collect()).or_default().push(v);
    }
    let df_pe = n - groups.len();
    let ss_pe: f64 = groups
        .values()
        .map(|g| {
            let m = g.iter().sum::<f64>() / g.len() as f64;
            g.iter().map(|v| (v - m) * (v - m)).sum::<f64>()
        })
        .sum();
    if df_pe > 0 && df_res > df_pe {
        let df_lof = df_res - df_pe;
        let ss_lof = (sse - ss_pe).max(0.0);
        let ms_lof = ss_lof / df_lof as f64;
        let ms_pe = ss_pe / df_pe as f64;
        let (f, pv) = if ms_pe > 0.0 {
            let f = ms_lof / ms_pe;
            (Some(f), Some(f_sf(f, df_lof as f64, df_pe as f64)))
        } else {
            (None, None)
        };
        rows.push(AnovaRow {
            source: "Lack of Fit".into(),
            sum_sq: ss_lof,
            df: df_lof,
            mean_sq: Some(ms_lof),
            f_value: f,
            p_value: pv,
        });
        rows.push(AnovaRow {
            source: "Pure Error".into(),
            sum_sq: ss_pe,
            df: df_pe,
            mean_sq: Some(ms_pe),
            f_value: None,
            p_value: None,
        });
    }
    rows.push(AnovaRow {
        source: "Cor Total".into(),
        sum_sq: sst,
        df: n - 1,
        mean_sq: None,
        f_value: None,
        p_value: None,
    });

    let r2 = if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN };
    let adj_r2 = if df_res > 0 && sst > 0.0 { 1.0 - (sse / df_res as f64) / (sst / (n - 1) as f64) } else { f64::NAN };
    let press = if full.leverage.iter().all(|&h| h < 1.0 - 1e-10) {
        Some(full.residuals.iter().zip(&full.leverage).map(|(e, h)| (e / (1.0 - h)).powi(2)).sum::<f64>())
    } else {
        None
    };
    let pred_r2 = press.filter(|_| sst > 0.0).map(|pr| 1.0 - pr / sst);
    let adeq_precision = if df_res > 0 && ms_res > 0.0 {
        let hi = full.fitted.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let lo = full.fitted.iter().cloned().fold(f64::INFINITY, f64::min);
        Some((hi - lo) / (p as f64 * ms_res / n as f64).sqrt())
    } else {
        None
    };
    Ok(Anova {
        terms: terms.to_vec(),
        term_names: names,
        fit: full,
        rows,
        r2,
        adj_r2,
        pred_r2,
        press,
        adeq_precision,
        std_dev: ms_res.sqrt(),
        mean,
        df_residual: df_res,
        ms_residual: ms_res,
    })
}
