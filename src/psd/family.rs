//! Parametric families for a VOLUME-weighted size distribution, and their fit
//! to a few published quantiles (Table 3 prints D10, D50, D90).
//!
//! Every family is written in x = ln D. Three are offered:
//! - [`Family::LogNormal`]: ln D ~ N(ln D50, σ²). Two parameters, fitted by
//!   least squares in ln D to the quantiles (closed form); it cannot hit three
//!   quantiles unless they are log-symmetric.
//! - [`Family::RosinRammler`]: F(D) = 1 − exp(−(D/De)ⁿ) (Weibull). Two
//!   parameters, least squares in ln D (closed form, linear in ln(−ln(1−p))).
//! - [`Family::SplitLogNormal`]: a two-piece log-normal, a normal in ln D with
//!   one σ below the median and another above it. Three parameters, so it passes
//!   exactly through D10, D50 and D90; its tails are log-normal, its density
//!   jumps at the median when the two σ differ.

use super::normal::{phi_cdf, phi_pdf, phi_quantile};
use serde::{Deserialize, Serialize};

/// Which parametric family to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Log-normal in volume (2 parameters).
    LogNormal,
    /// Rosin–Rammler / Weibull in volume (2 parameters).
    RosinRammler,
    /// Two-piece log-normal in volume (3 parameters, exact through D10/D50/D90).
    SplitLogNormal,
}

impl Family {
    /// Every family, in a fixed order (for comparison tables).
    pub const ALL: [Family; 3] = [Family::LogNormal, Family::RosinRammler, Family::SplitLogNormal];

    /// The snake_case name used in parameter files and CSV outputs.
    pub fn name(self) -> &'static str {
        match self {
            Family::LogNormal => "log_normal",
            Family::RosinRammler => "rosin_rammler",
            Family::SplitLogNormal => "split_log_normal",
        }
    }
}

/// A volume-weighted size distribution; sizes in whatever unit the quantiles
/// were given in (µm throughout this crate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VolumeDistribution {
    /// ln D ~ N(ln `median`, `sigma`²).
    LogNormal {
        /// Volume median D50.
        median: f64,
        /// Standard deviation of ln D.
        sigma: f64,
    },
    /// F(D) = 1 − exp(−(D/`scale`)^`shape`).
    RosinRammler {
        /// Characteristic size De (F = 63.2 %).
        scale: f64,
        /// Spread exponent n.
        shape: f64,
    },
    /// Normal in ln D with `sigma_low` below ln `median` and `sigma_high` above.
    SplitLogNormal {
        /// Volume median D50.
        median: f64,
        /// σ of ln D below the median.
        sigma_low: f64,
        /// σ of ln D above the median.
        sigma_high: f64,
    },
}

/// Error of a fit: the quantiles cannot define the family.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FitError(pub String);

/// Ordinary least squares of y on g: returns (intercept, slope).
fn ols(g: &[f64], y: &[f64]) -> (f64, f64) {
    let n = g.len() as f64;
    let gm = g.iter().sum::<f64>() / n;
    let ym = y.iter().sum::<f64>() / n;
    let sxy: f64 = g.iter().zip(y).map(|(a, b)| (a - gm) * (b - ym)).sum();
    let sxx: f64 = g.iter().map(|a| (a - gm) * (a - gm)).sum();
    let slope = sxy / sxx;
    (ym - slope * gm, slope)
}

impl VolumeDistribution {
    /// Fit `family` to volume quantiles `(p, D_p)` (p in (0,1), D > 0, strictly
    /// increasing in both). Two-parameter families minimise the squared error
    /// in ln D; the split log-normal needs p = 0.5 among the points and fits
    /// each side's σ by least squares through the median (exact for one point a side).
    pub fn fit(family: Family, quantiles: &[(f64, f64)]) -> Result<Self, FitError> {
        if quantiles.len() < 2 {
            return Err(FitError("need at least two quantiles".into()));
        }
        for w in quantiles.windows(2) {
            if !(w[1].0 > w[0].0 && w[1].1 > w[0].1) {
                return Err(FitError(format!("quantiles must increase in p and size, got {w:?}")));
            }
        }
        for &(p, d) in quantiles {
            if !(p > 0.0 && p < 1.0 && d > 0.0 && d.is_finite()) {
                return Err(FitError(format!("quantile ({p}, {d}) must have p in (0,1) and D > 0")));
            }
        }
        let y: Vec<f64> = quantiles.iter().map(|q| q.1.ln()).collect();
        match family {
            Family::LogNormal => {
                let g: Vec<f64> = quantiles.iter().map(|q| phi_quantile(q.0)).collect();
                let (a, b) = ols(&g, &y);
                Ok(Self::LogNormal { median: a.exp(), sigma: b })
            }
            Family::RosinRammler => {
                let g: Vec<f64> = quantiles.iter().map(|q| (-(1.0 - q.0).ln()).ln()).collect();
                let (a, b) = ols(&g, &y);
                Ok(Self::RosinRammler { scale: a.exp(), shape: 1.0 / b })
            }
            Family::SplitLogNormal => {
                let med = quantiles
                    .iter()
                    .find(|q| (q.0 - 0.5).abs() < 1e-12)
                    .ok_or_else(|| FitError("split_log_normal needs the median (p = 0.5)".into()))?
                    .1;
                let mu = med.ln();
                // Least squares through the median on each side: sigma = Σ z·dx / Σ z².
                let side = |below: bool| -> Result<f64, FitError> {
                    let (mut szx, mut szz) = (0.0, 0.0);
                    for &(p, d) in quantiles {
                        if (below && p < 0.5) || (!below && p > 0.5) {
                            let z = phi_quantile(p);
                            szx += z * (d.ln() - mu);
                            szz += z * z;
                        }
                    }
                    if szz == 0.0 {
                        return Err(FitError("split_log_normal needs a quantile on each side of the median".into()));
                    }
                    Ok(szx / szz)
                };
                Ok(Self::SplitLogNormal { median: med, sigma_low: side(true)?, sigma_high: side(false)? })
            }
        }
    }

    /// The family this distribution belongs to.
    pub fn family(&self) -> Family {
        match self {
            Self::LogNormal { .. } => Family::LogNormal,
            Self::RosinRammler { .. } => Family::RosinRammler,
            Self::SplitLogNormal { .. } => Family::SplitLogNormal,
        }
    }

    /// Named parameters, for output tables.
    pub fn parameters(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Self::LogNormal { median, sigma } => vec![("median", median), ("sigma_ln", sigma)],
            Self::RosinRammler { scale, shape } => vec![("scale", scale), ("shape", shape)],
            Self::SplitLogNormal { median, sigma_low, sigma_high } => {
                vec![("median", median), ("sigma_ln_low", sigma_low), ("sigma_ln_high", sigma_high)]
            }
        }
    }

    /// Values of ln D where the density is not smooth (the split log-normal's
    /// median); numeric integrators put a grid node there.
    pub fn breakpoints_ln(&self) -> Vec<f64> {
        match *self {
            Self::SplitLogNormal { median, sigma_low, sigma_high } if sigma_low != sigma_high => vec![median.ln()],
            _ => Vec::new(),
        }
    }

    /// Cumulative volume fraction below size `d`.
    pub fn cdf(&self, d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        match *self {
            Self::LogNormal { median, sigma } => phi_cdf((d / median).ln() / sigma),
            Self::RosinRammler { scale, shape } => -(-(d / scale).powf(shape)).exp_m1(),
            Self::SplitLogNormal { median, sigma_low, sigma_high } => {
                let x = (d / median).ln();
                phi_cdf(x / if x < 0.0 { sigma_low } else { sigma_high })
            }
        }
    }

    /// Volume density per unit ln D, dF/d(ln D), at size `d`.
    pub fn density_ln(&self, d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        match *self {
            Self::LogNormal { median, sigma } => phi_pdf((d / median).ln() / sigma) / sigma,
            Self::RosinRammler { scale, shape } => {
                let t = (d / scale).powf(shape);
                shape * t * (-t).exp()
            }
            Self::SplitLogNormal { median, sigma_low, sigma_high } => {
                let x = (d / median).ln();
                let s = if x < 0.0 { sigma_low } else { sigma_high };
                phi_pdf(x / s) / s
            }
        }
    }

    /// Natural log of [`Self::density_ln`], finite far into the tails where the
    /// density itself underflows.
    pub fn ln_density_ln(&self, d: f64) -> f64 {
        match *self {
            Self::LogNormal { median, sigma } => {
                let z = (d / median).ln() / sigma;
                -0.5 * z * z - sigma.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
            }
            Self::RosinRammler { scale, shape } => {
                let lt = shape * (d / scale).ln();
                shape.ln() + lt - lt.exp()
            }
            Self::SplitLogNormal { median, sigma_low, sigma_high } => {
                let x = (d / median).ln();
                let s = if x < 0.0 { sigma_low } else { sigma_high };
                let z = x / s;
                -0.5 * z * z - s.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
            }
        }
    }

    /// Volume quantile: the size below which a fraction `p` of the volume lies.
    pub fn quantile(&self, p: f64) -> f64 {
        match *self {
            Self::LogNormal { median, sigma } => median * (sigma * phi_quantile(p)).exp(),
            Self::RosinRammler { scale, shape } => scale * (-(-p).ln_1p()).powf(1.0 / shape),
            Self::SplitLogNormal { median, sigma_low, sigma_high } => {
                let z = phi_quantile(p);
                median * (z * if z < 0.0 { sigma_low } else { sigma_high }).exp()
            }
        }
    }
}
