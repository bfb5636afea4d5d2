//! Drawing a NUMBER-weighted particle set from a VOLUME-weighted distribution.
//!
//! If F_V has density f_V(x) per unit x = ln D, and a particle's volume is
//! ∝ D^k, the number density per unit ln D is g(x) ∝ f_V(x)·e^(−k x). The
//! sampler tabulates g on a fine uniform grid in ln D between the cut-offs,
//! integrates it (trapezoid rule) into a number CDF and draws sizes by
//! inverse-transform sampling. With `stratified` draws, the i-th of n uniforms
//! lies in [i/n, (i+1)/n) (one-dimensional Latin hypercube), which makes the
//! sample's quantiles far less noisy than independent draws; the draws are then
//! shuffled so that the particle order carries no size trend.

use super::family::VolumeDistribution;
use rand::seq::SliceRandom;
use rand::{Rng, RngExt};

/// Numeric knobs of [`NumberSampler`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplerSettings {
    /// Volume exponent k: particle volume ∝ size^k (3: sphere diameter; 1: fibre length).
    pub volume_exponent: f64,
    /// Smallest size kept (same unit as the distribution); 0 = no cut-off.
    pub min_size: f64,
    /// Largest size kept; `f64::INFINITY` = no cut-off.
    pub max_size: f64,
    /// Volume tail mass left out of the grid at each end when there is no
    /// cut-off there (default 1e-12).
    pub tail_volume: f64,
    /// Grid points in ln D (default 20 001).
    pub grid_points: usize,
}

impl Default for SamplerSettings {
    fn default() -> Self {
        Self { volume_exponent: 3.0, min_size: 0.0, max_size: f64::INFINITY, tail_volume: 1e-12, grid_points: 20_001 }
    }
}

/// What the cut-offs remove from the distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truncation {
    /// Fraction of the volume outside [min_size, max_size].
    pub volume_dropped: f64,
    /// Fraction of the particle NUMBER outside [min_size, max_size]; NaN when
    /// the untruncated number distribution is not normalisable (infinitely many
    /// fine particles, e.g. Rosin–Rammler with shape ≤ k).
    pub number_dropped: f64,
    /// Lower edge of the sampled range.
    pub lower: f64,
    /// Upper edge of the sampled range.
    pub upper: f64,
}

/// Inverse-transform sampler of particle sizes, number-weighted.
#[derive(Debug, Clone)]
pub struct NumberSampler {
    x: Vec<f64>,
    cum: Vec<f64>,
    truncation: Truncation,
}

/// Grid on [a, b]: `n` uniform nodes, plus the distribution's breakpoints
/// inside (so the trapezoid rule never straddles a density jump).
fn grid(dist: &VolumeDistribution, a: f64, b: f64, n: usize) -> Vec<f64> {
    let h = (b - a) / (n - 1) as f64;
    let mut x: Vec<f64> = (0..n).map(|i| a + h * i as f64).collect();
    for bp in dist.breakpoints_ln() {
        if bp > a && bp < b {
            // Two nodes a hair apart: the one-sided limits of the density.
            let j = x.partition_point(|&xi| xi < bp);
            let eps = 1e-9 * h;
            x.splice(j..j, [bp - eps, bp + eps]);
        }
    }
    x.dedup();
    x
}

/// Number mass of g(x) = exp(ln f_V(x) − k x − shift) on [a, b] by the
/// trapezoid rule: the grid and the running integral.
fn tabulate(dist: &VolumeDistribution, k: f64, a: f64, b: f64, n: usize, shift: f64) -> (Vec<f64>, Vec<f64>) {
    let x = grid(dist, a, b, n);
    let g: Vec<f64> = x.iter().map(|&xi| (dist.ln_density_ln(xi.exp()) - k * xi - shift).exp()).collect();
    let mut cum = Vec::with_capacity(x.len());
    cum.push(0.0);
    for i in 1..x.len() {
        let c = cum[i - 1] + 0.5 * (x[i] - x[i - 1]) * (g[i - 1] + g[i]);
        cum.push(c);
    }
    (x, cum)
}

impl NumberSampler {
    /// Build the sampler. Errors if the settings leave an empty range.
    pub fn new(dist: &VolumeDistribution, s: &SamplerSettings) -> Result<Self, String> {
        let k = s.volume_exponent;
        if s.grid_points < 3 {
            return Err("grid_points must be >= 3".into());
        }
        let full_lo = dist.quantile(s.tail_volume).ln();
        let full_hi = dist.quantile(1.0 - s.tail_volume).ln();
        let lo = if s.min_size > 0.0 { s.min_size.ln().max(full_lo) } else { full_lo };
        let hi = if s.max_size.is_finite() { s.max_size.ln().min(full_hi) } else { full_hi };
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return Err(format!("cut-offs leave an empty size range [{}, {}]", lo.exp(), hi.exp()));
        }
        // Scale by the largest log-density on the full grid so exp() stays finite.
        let shift = {
            let n = s.grid_points;
            let h = (full_hi - full_lo) / (n - 1) as f64;
            (0..n)
                .map(|i| full_lo + h * i as f64)
                .map(|x| dist.ln_density_ln(x.exp()) - k * x)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let (x, cum) = tabulate(dist, k, lo, hi, s.grid_points, shift);
        let kept = *cum.last().expect("non-empty grid");
        // Number mass of the untruncated distribution, plus an exponential-tail
        // estimate below the grid: g ≈ g(a)·e^{s (x−a)} with local log-slope s.
        let (fx, fcum) = tabulate(dist, k, full_lo, full_hi, s.grid_points, shift);
        let ga = (dist.ln_density_ln(full_lo.exp()) - k * full_lo - shift).exp();
        let dx = fx[1] - fx[0];
        let slope = ((dist.ln_density_ln((full_lo + dx).exp()) - k * (full_lo + dx))
            - (dist.ln_density_ln(full_lo.exp()) - k * full_lo))
            / dx;
        let number_dropped = if slope <= 0.0 {
            f64::NAN
        } else {
            let total = fcum.last().expect("non-empty grid") + ga / slope;
            ((total - kept) / total).max(0.0)
        };
        // Includes the `tail_volume` left out of the grid when there is no cut-off.
        let volume_dropped = dist.cdf(lo.exp()) + (1.0 - dist.cdf(hi.exp()));
        let cum = cum.iter().map(|c| c / kept).collect();
        Ok(Self { x, cum, truncation: Truncation { volume_dropped, number_dropped, lower: lo.exp(), upper: hi.exp() } })
    }

    /// What the cut-offs removed.
    pub fn truncation(&self) -> Truncation {
        self.truncation
    }

    /// Size at number-CDF value `u` in [0, 1] (linear in ln D between grid points).
    pub fn size_at(&self, u: f64) -> f64 {
        let j = self.cum.partition_point(|&c| c < u).clamp(1, self.cum.len() - 1);
        let (c0, c1) = (self.cum[j - 1], self.cum[j]);
        let t = if c1 > c0 { ((u - c0) / (c1 - c0)).clamp(0.0, 1.0) } else { 0.0 };
        (self.x[j - 1] + t * (self.x[j] - self.x[j - 1])).exp()
    }

    /// Number-weighted CDF at size `d` (within the truncated range).
    pub fn number_cdf(&self, d: f64) -> f64 {
        let x = d.ln();
        let j = self.x.partition_point(|&xi| xi < x);
        if j == 0 {
            return 0.0;
        }
        if j == self.x.len() {
            return 1.0;
        }
        let t = (x - self.x[j - 1]) / (self.x[j] - self.x[j - 1]);
        self.cum[j - 1] + t * (self.cum[j] - self.cum[j - 1])
    }

    /// Draw `n` particle sizes. `stratified`: one uniform per stratum
    /// [i/n, (i+1)/n), then shuffled; otherwise independent uniforms.
    pub fn sample<R: Rng + ?Sized>(&self, n: usize, stratified: bool, rng: &mut R) -> Vec<f64> {
        let mut out: Vec<f64> = (0..n)
            .map(|i| {
                let u: f64 = rng.random();
                let u = if stratified { (i as f64 + u) / n as f64 } else { u };
                self.size_at(u)
            })
            .collect();
        if stratified {
            out.shuffle(rng);
        }
        out
    }
}
