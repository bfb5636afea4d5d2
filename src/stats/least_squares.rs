//! Least squares by singular value decomposition, with a rank check.
//!
//! The normal equations square the condition number; the SVD does not. A design whose
//! columns are (numerically) linearly dependent is refused with [`StatsError::Singular`]
//! rather than silently fitted with a pseudo-inverse.

use crate::stats::error::StatsError;
use nalgebra::{DMatrix, DVector};

/// Relative singular-value threshold below which a direction counts as null.
pub const RANK_TOL: f64 = 1e-10;

/// A least-squares fit `y ≈ X b`.
#[derive(Debug, Clone, PartialEq)]
pub struct LeastSquares {
    /// Coefficients `b`, one per column of `X`.
    pub coefficients: Vec<f64>,
    /// Fitted values `X b`.
    pub fitted: Vec<f64>,
    /// Residuals `y - X b`.
    pub residuals: Vec<f64>,
    /// Residual sum of squares.
    pub sse: f64,
    /// Diagonal of the hat matrix `X (XᵀX)⁻¹ Xᵀ` (leverages).
    pub leverage: Vec<f64>,
    /// Number of runs.
    pub runs: usize,
    /// Number of parameters (columns).
    pub params: usize,
}

/// Fit `y ≈ X b` by SVD. Errors when there are fewer runs than columns, when the design is
/// rank deficient (relative singular value below [`RANK_TOL`]), or on NaN/inf input.
pub fn fit(x: &DMatrix<f64>, y: &[f64]) -> Result<LeastSquares, StatsError> {
    let (n, p) = x.shape();
    if y.len() != n {
        return Err(StatsError::Dimension(format!("design has {n} rows but {} responses", y.len())));
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite("design matrix".into()));
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite("responses".into()));
    }
    if p == 0 {
        return Err(StatsError::Dimension("model has no terms".into()));
    }
    if n < p {
        return Err(StatsError::TooFewRuns { runs: n, params: p });
    }
    let svd = x.clone().svd(true, true);
    let s = &svd.singular_values;
    let smax = s.iter().cloned().fold(0.0, f64::max);
    let rank = s.iter().filter(|&&v| v > RANK_TOL * smax).count();
    if smax == 0.0 || rank < p {
        return Err(StatsError::Singular { rank: if smax == 0.0 { 0 } else { rank }, params: p });
    }
    let u = svd.u.as_ref().expect("u requested");
    let vt = svd.v_t.as_ref().expect("v_t requested");
    let yv = DVector::from_column_slice(y);
    // b = V Σ⁻¹ Uᵀ y
    let uty = u.transpose() * &yv;
    let mut w = DVector::zeros(p);
    for i in 0..p {
        w[i] = uty[i] / s[i];
    }
    let b = vt.transpose() * w;
    let fitted = x * &b;
    let residuals: Vec<f64> = (0..n).map(|i| y[i] - fitted[i]).collect();
    let sse = residuals.iter().map(|r| r * r).sum();
    let leverage = (0..n).map(|i| (0..p).map(|j| u[(i, j)] * u[(i, j)]).sum()).collect();
    Ok(LeastSquares {
        coefficients: b.iter().cloned().collect(),
        fitted: fitted.iter().cloned().collect(),
        residuals,
        sse,
        leverage,
        runs: n,
        params: p,
    })
}
