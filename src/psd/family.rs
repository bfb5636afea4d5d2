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
//! - [`Family::TwoPieceLogNormal`]: Fechner's two-piece normal in ln D (John 1982,
//!   Commun. Stat. 11:879–885): one σ below the *mode* and another above it, scaled so
//!   that the density is continuous. Three parameters; fitted by least squares in
//!   ln D (exact through three quantiles): for a fixed split r = σ₁/(σ₁+σ₂) the
//!   quantiles are linear in (mode, σ₁+σ₂), so r is found by a scan and a
//!   golden-section refinement of the residual. Its skew is bounded: the ratio
//!   (ln D90 − ln D50)/(ln D50 − ln D10) lies within [1/1.77, 1.77], so it fits
//!   PEEK's Table 3 quantiles (0.88) exactly but not CF's (2.35).
//! - [`Family::ShiftedLogNormal`]: the three-parameter log-normal in D,
//!   ln(D − θ) ~ N(μ, σ²) with a lower bound θ ≥ 0 (Aitchison & Brown 1957). Exact
//!   through three quantiles when they are more right-skewed than a log-normal (CF:
//!   θ ≈ 5.5 µm, close to a milled fibre's diameter); continuous density.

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
    /// Fechner two-piece log-normal (3 parameters, continuous density, exact
    /// through three quantiles).
    TwoPieceLogNormal,
    /// Three-parameter log-normal with a lower bound θ (continuous density,
    /// exact through three right-skewed quantiles).
    ShiftedLogNormal,
}

impl Family {
    /// Every family, in a fixed order (for comparison tables).
    pub const ALL: [Family; 5] = [
        Family::LogNormal,
        Family::RosinRammler,
        Family::SplitLogNormal,
        Family::TwoPieceLogNormal,
        Family::ShiftedLogNormal,
    ];

    /// The snake_case name used in parameter files and CSV outputs.
    pub fn name(self) -> &'static str {
        match self {
            Family::LogNormal => "log_normal",
            Family::RosinRammler => "rosin_rammler",
            Family::SplitLogNormal => "split_log_normal",
            Family::TwoPieceLogNormal => "two_piece_log_normal",
            Family::ShiftedLogNormal => "shifted_log_normal",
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
    /// Density 2/(σ₁+σ₂)·φ((ln D − ln `mode`)/σᵢ) per unit ln D, σ₁ = `sigma_low`
    /// below the mode, σ₂ = `sigma_high` above (continuous at the mode).
    TwoPieceLogNormal {
        /// Mode of the density in ln D (as a size).
        mode: f64,
        /// σ₁ of ln D below the mode.
        sigma_low: f64,
        /// σ₂ of ln D above the mode.
        sigma_high: f64,
    },
    /// ln(D − `threshold`) ~ N(ln `scale`, `sigma`²), zero density below `threshold`.
    ShiftedLogNormal {
        /// Lower bound θ of the size, ≥ 0.
        threshold: f64,
        /// Median of D − θ.
        scale: f64,
        /// Standard deviation of ln(D − θ).
        sigma: f64,
    },
}

/// Fit the shifted log-normal exactly through the first, a middle and the last
/// quantile: with z the normal quantiles, (D_c − D_b)/(D_b − D_a) =
/// (e^{σ z_c} − e^{σ z_b})/(e^{σ z_b} − e^{σ z_a}) fixes σ (monotone, bisection).
fn fit_shifted(quantiles: &[(f64, f64)]) -> Result<VolumeDistribution, FitError> {
    if quantiles.len() != 3 {
        return Err(FitError("shifted_log_normal needs exactly three quantiles".into()));
    }
    let (za, zb, zc) = (phi_quantile(quantiles[0].0), phi_quantile(quantiles[1].0), phi_quantile(quantiles[2].0));
    let (da, db, dc) = (quantiles[0].1, quantiles[1].1, quantiles[2].1);
    let target = (dc - db) / (db - da);
    let ratio = |s: f64| ((s * zc).exp() - (s * zb).exp()) / ((s * zb).exp() - (s * za).exp());
    // σ → 0 gives the normal's ratio; larger σ, more right skew.
    let (mut lo, mut hi) = (1e-9, 20.0);
    if !(ratio(lo) < target && target < ratio(hi)) {
        return Err(FitError(format!(
            "shifted_log_normal: the quantiles' skew {target:.4} is outside ({:.4}, {:.4})",
            ratio(lo),
            ratio(hi)
        )));
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let sigma = 0.5 * (lo + hi);
    let scale = (db - da) / ((sigma * zb).exp() - (sigma * za).exp());
    let threshold = db - scale * (sigma * zb).exp();
    if threshold < 0.0 {
        return Err(FitError(format!(
            "shifted_log_normal: the quantiles imply a negative lower bound {threshold:.4} (less skewed than a log-normal)"
        )));
    }
    Ok(VolumeDistribution::ShiftedLogNormal { threshold, scale, sigma })
}

/// The standardised quantile of a two-piece normal with split r = σ₁/(σ₁+σ₂):
/// x(p) = mode + (σ₁+σ₂)·g_r(p).
fn two_piece_g(r: f64, p: f64) -> f64 {
    if p < r {
        r * phi_quantile(p / (2.0 * r))
    } else {
        (1.0 - r) * phi_quantile((p + 1.0 - 2.0 * r) / (2.0 * (1.0 - r)))
    }
}

/// For a fixed split r, the least-squares (mode ln, σ₁+σ₂) and the residual sum of
/// squares; `None` when the fit is degenerate or σ₁+σ₂ is not positive.
fn two_piece_at(r: f64, quantiles: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    let g: Vec<f64> = quantiles.iter().map(|q| two_piece_g(r, q.0)).collect();
    let y: Vec<f64> = quantiles.iter().map(|q| q.1.ln()).collect();
    let (a, b) = ols(&g, &y);
    if !(b > 0.0 && a.is_finite()) {
        return None;
    }
    let rss = g.iter().zip(&y).map(|(gi, yi)| (yi - a - b * gi).powi(2)).sum();
    Some((a, b, rss))
}

/// Fit the Fechner two-piece log-normal: scan r over (0, 1), refine by golden section.
fn fit_two_piece(quantiles: &[(f64, f64)]) -> Result<VolumeDistribution, FitError> {
    if quantiles.len() < 3 {
        return Err(FitError("two_piece_log_normal needs at least three quantiles".into()));
    }
    let rss = |r: f64| two_piece_at(r, quantiles).map_or(f64::INFINITY, |t| t.2);
    const SCAN: usize = 400;
    let (lo, hi) = (1e-4, 1.0 - 1e-4);
    let mut best = (f64::INFINITY, lo);
    for i in 0..=SCAN {
        let r = lo + (hi - lo) * i as f64 / SCAN as f64;
        let v = rss(r);
        if v < best.0 {
            best = (v, r);
        }
    }
    if !best.0.is_finite() {
        return Err(FitError("two_piece_log_normal: no split gives a positive spread".into()));
    }
    let step = (hi - lo) / SCAN as f64;
    let (mut a, mut b) = ((best.1 - step).max(lo), (best.1 + step).min(hi));
    let k = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (c, d) = (b - k * (b - a), a + k * (b - a));
        if rss(c) <= rss(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let r = 0.5 * (a + b);
    let (m, s, _) = two_piece_at(r, quantiles).ok_or_else(|| FitError("two_piece_log_normal: fit failed".into()))?;
    Ok(VolumeDistribution::TwoPieceLogNormal { mode: m.exp(), sigma_low: r * s, sigma_high: (1.0 - r) * s })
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
            Family::TwoPieceLogNormal => fit_two_piece(quantiles),
            Family::ShiftedLogNormal => fit_shifted(quantiles),
        }
    }

    /// The family this distribution belongs to.
    pub fn family(&self) -> Family {
        match self {
            Self::LogNormal { .. } => Family::LogNormal,
            Self::RosinRammler { .. } => Family::RosinRammler,
            Self::SplitLogNormal { .. } => Family::SplitLogNormal,
            Self::TwoPieceLogNormal { .. } => Family::TwoPieceLogNormal,
            Self::ShiftedLogNormal { .. } => Family::ShiftedLogNormal,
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
            Self::TwoPieceLogNormal { mode, sigma_low, sigma_high } => {
                vec![("mode", mode), ("sigma_ln_low", sigma_low), ("sigma_ln_high", sigma_high)]
            }
            Self::ShiftedLogNormal { threshold, scale, sigma } => {
                vec![("threshold", threshold), ("scale", scale), ("sigma_ln", sigma)]
            }
        }
    }

    /// Values of ln D where the density is not smooth (the split log-normal's
    /// median, the two-piece log-normal's mode); numeric integrators put a grid node there.
    pub fn breakpoints_ln(&self) -> Vec<f64> {
        match *self {
            Self::SplitLogNormal { median, sigma_low, sigma_high } if sigma_low != sigma_high => vec![median.ln()],
            Self::TwoPieceLogNormal { mode, sigma_low, sigma_high } if sigma_low != sigma_high => vec![mode.ln()],
            Self::ShiftedLogNormal { threshold, .. } if threshold > 0.0 => vec![threshold.ln()],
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
            Self::TwoPieceLogNormal { mode, sigma_low, sigma_high } => {
                let (x, s) = ((d / mode).ln(), sigma_low + sigma_high);
                if x < 0.0 {
                    2.0 * sigma_low / s * phi_cdf(x / sigma_low)
                } else {
                    (sigma_low - sigma_high) / s + 2.0 * sigma_high / s * phi_cdf(x / sigma_high)
                }
            }
            Self::ShiftedLogNormal { threshold, scale, sigma } => {
                if d <= threshold {
                    0.0
                } else {
                    phi_cdf(((d - threshold) / scale).ln() / sigma)
                }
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
            Self::TwoPieceLogNormal { mode, sigma_low, sigma_high } => {
                let x = (d / mode).ln();
                let s = if x < 0.0 { sigma_low } else { sigma_high };
                2.0 * phi_pdf(x / s) / (sigma_low + sigma_high)
            }
            Self::ShiftedLogNormal { threshold, scale, sigma } => {
                if d <= threshold {
                    0.0
                } else {
                    // dF/dlnD = D · dF/dD = D/(D − θ) · φ(z)/σ.
                    d / (d - threshold) * phi_pdf(((d - threshold) / scale).ln() / sigma) / sigma
                }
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
            Self::TwoPieceLogNormal { mode, sigma_low, sigma_high } => {
                let x = (d / mode).ln();
                let z = x / if x < 0.0 { sigma_low } else { sigma_high };
                -0.5 * z * z + (2.0 / (sigma_low + sigma_high)).ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
            }
            Self::ShiftedLogNormal { threshold, scale, sigma } => {
                if d <= threshold {
                    return f64::NEG_INFINITY;
                }
                let z = ((d - threshold) / scale).ln() / sigma;
                (d / (d - threshold)).ln() - 0.5 * z * z - sigma.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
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
            Self::TwoPieceLogNormal { mode, sigma_low, sigma_high } => {
                let s = sigma_low + sigma_high;
                mode * (s * two_piece_g(sigma_low / s, p)).exp()
            }
            Self::ShiftedLogNormal { threshold, scale, sigma } => threshold + scale * (sigma * phi_quantile(p)).exp(),
        }
    }
}
