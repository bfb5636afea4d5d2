//! Many runs from different seeds, and the spread of their solutions.
//!
//! An objective like the paper's Eq. 27, (ŷ(A, B, C) − 34.23)², is zero on a
//! whole surface of the box: each seed lands on a different point of it. The
//! spread summarises how non-unique "the" GA optimum is.

use super::minimize::{minimize, GaResult};
use super::params::GaParams;

/// Per-variable statistics of the best points of several runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    /// Smallest value per variable.
    pub min: Vec<f64>,
    /// Largest value per variable.
    pub max: Vec<f64>,
    /// Mean per variable.
    pub mean: Vec<f64>,
    /// Sample standard deviation (n − 1) per variable; 0 for a single run.
    pub std: Vec<f64>,
}

/// The runs of [`minimize_many`] and their spread.
#[derive(Debug, Clone, PartialEq)]
pub struct SolutionSet {
    /// One result per seed, in seed order.
    pub runs: Vec<GaResult>,
    /// Spread of the best points.
    pub spread: Spread,
}

/// Per-variable spread of points (all of equal length, at least one).
pub fn spread(points: &[Vec<f64>]) -> Spread {
    assert!(!points.is_empty(), "spread of no points");
    let n = points[0].len();
    let m = points.len() as f64;
    let mut s =
        Spread { min: vec![f64::INFINITY; n], max: vec![f64::NEG_INFINITY; n], mean: vec![0.0; n], std: vec![0.0; n] };
    for i in 0..n {
        for p in points {
            s.min[i] = s.min[i].min(p[i]);
            s.max[i] = s.max[i].max(p[i]);
            s.mean[i] += p[i];
        }
        s.mean[i] /= m;
        if points.len() > 1 {
            let ss: f64 = points.iter().map(|p| (p[i] - s.mean[i]).powi(2)).sum();
            s.std[i] = (ss / (m - 1.0)).sqrt();
        }
    }
    s
}

/// Run [`minimize`] once per seed (serially, each run evaluating in parallel
/// if `params.parallel`), and summarise the best points.
pub fn minimize_many(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    lower: &[f64],
    upper: &[f64],
    params: &GaParams,
    seeds: &[u64],
) -> SolutionSet {
    let runs: Vec<GaResult> = seeds.iter().map(|&s| minimize(f, lower, upper, params, s)).collect();
    let spread = spread(&runs.iter().map(|r| r.best_x.clone()).collect::<Vec<_>>());
    SolutionSet { runs, spread }
}
