//! How many packing seeds each design point of a DOE stage runs, and which ([`Replicates`],
//! `[replicates]` in `stages/pb.toml` and `stages/bbd.toml`).
//!
//! One heap is one draw of its packing: its angle scatters by degrees from seed to seed, so
//! a design point's response is the mean over seeds, with its standard error. The rule:
//! every point runs `min_seeds` seeds; then, round by round, each point whose standard
//! error is still above `target_standard_error_deg` runs one more, until `max_seeds`
//! (n = (σ_run / SE)² seeds for a point whose runs scatter by σ_run; a point can stop early
//! on a lucky sample, so `min_seeds` of 3 or more is advised). Every run is a row
//! of the stage's design table and of its ANOVA, so the replicates are the ANOVA's pure
//! error.
//!
//! **Common random numbers** (`common_random_numbers = true`): replicate r of every point
//! pours with the same seed (the stage's seed + r: the same psd draws and insertion
//! sequence), so the packing noise shared by all points cancels from their differences,
//! which is what the design estimates. A point that repeats an earlier one (the BBD's
//! centre points) takes the next block of `max_seeds` seeds, so replicated points stay
//! independent. Without it, point i's first seed is the stage's seed + i (each point its
//! own packing, as one seed per point always did) and its replicate r adds r × the number
//! of points.

use crate::error::{check_closed, FieldError, Validate};
use serde::Deserialize;

/// The seeds rule of a DOE stage.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Replicates {
    /// Seeds every design point runs first (≥ 1).
    pub min_seeds: usize,
    /// At most this many seeds per design point (≥ `min_seeds`).
    pub max_seeds: usize,
    /// A point stops adding seeds once the standard error of its mean AOR is at most this,
    /// degrees.
    pub target_standard_error_deg: f64,
    /// The same seeds at every design point (see the module documentation).
    pub common_random_numbers: bool,
}

impl Default for Replicates {
    /// One seed per point, each point its own (what a DOE stage ran before the rule).
    fn default() -> Self {
        Replicates { min_seeds: 1, max_seeds: 1, target_standard_error_deg: 0.5, common_random_numbers: false }
    }
}

impl Validate for Replicates {
    fn validate(&self) -> Result<(), FieldError> {
        if !(1..=64).contains(&self.min_seeds) {
            return Err(FieldError::new("min_seeds", format!("must be in [1, 64], got {}", self.min_seeds)));
        }
        if self.max_seeds < self.min_seeds || self.max_seeds > 64 {
            return Err(FieldError::new(
                "max_seeds",
                format!("must be in [min_seeds = {}, 64], got {}", self.min_seeds, self.max_seeds),
            ));
        }
        check_closed("target_standard_error_deg", self.target_standard_error_deg, 1e-3, 10.0)
    }
}

impl Replicates {
    /// The seed of replicate `replicate` of design point `point` (of `points`), whose
    /// coordinates repeat `copy` earlier points', from the stage's `base` seed.
    pub fn seed(&self, base: u64, point: usize, points: usize, copy: usize, replicate: usize) -> u64 {
        if self.common_random_numbers {
            base + (copy * self.max_seeds + replicate) as u64
        } else {
            base + (point + replicate * points) as u64
        }
    }
}

/// The runs of one design point: its seeds and their angles, in run order.
#[derive(Debug, Clone, PartialEq)]
pub struct PointRuns<R> {
    /// Seed and run of each replicate.
    pub runs: Vec<(u64, R)>,
    /// The angle of each replicate, degrees (the response the stage fits).
    pub angles: Vec<f64>,
}

impl<R> PointRuns<R> {
    /// Mean angle over the replicates, degrees.
    pub fn mean(&self) -> f64 {
        self.angles.iter().sum::<f64>() / self.angles.len() as f64
    }

    /// Standard error of the mean, degrees (sample standard deviation / √n; NaN for one run).
    pub fn standard_error(&self) -> f64 {
        let n = self.angles.len();
        if n < 2 {
            return f64::NAN;
        }
        let m = self.mean();
        let var = self.angles.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1) as f64;
        (var / n as f64).sqrt()
    }
}

/// Every run of `points`, point-major: (point index, seed, result).
pub fn rows<R>(points: &[PointRuns<R>]) -> Vec<(usize, u64, &R)> {
    points.iter().enumerate().flat_map(|(i, pt)| pt.runs.iter().map(move |(s, r)| (i, *s, r))).collect()
}

/// Runs a batch of (design point, seed) and returns one result per entry, in order.
pub type RunBatch<'a, R> = dyn FnMut(&[(usize, u64)]) -> anyhow::Result<Vec<R>> + 'a;

/// Run the rule over design points with coordinates `points`: `run` takes a batch of
/// (point index, seed) and returns one result per entry in order; `angle` reads a
/// result's response. `started(n)` is told each batch's size before it runs (a progress
/// bar's length). Deterministic: the batches depend only on the angles.
pub fn run_replicated<R>(
    rule: &Replicates,
    base_seed: u64,
    points: &[Vec<f64>],
    run: &mut RunBatch<'_, R>,
    angle: &dyn Fn(&R) -> f64,
    started: &mut dyn FnMut(usize),
) -> anyhow::Result<Vec<PointRuns<R>>> {
    let copies: Vec<usize> =
        (0..points.len()).map(|i| points[..i].iter().filter(|p| **p == points[i]).count()).collect();
    let mut out: Vec<PointRuns<R>> =
        (0..points.len()).map(|_| PointRuns { runs: Vec::new(), angles: Vec::new() }).collect();
    let mut batch: Vec<(usize, u64)> = Vec::new();
    for (i, &copy) in copies.iter().enumerate() {
        for r in 0..rule.min_seeds {
            batch.push((i, rule.seed(base_seed, i, points.len(), copy, r)));
        }
    }
    while !batch.is_empty() {
        started(batch.len());
        let results = run(&batch)?;
        anyhow::ensure!(results.len() == batch.len(), "{} results for {} runs", results.len(), batch.len());
        for (&(i, seed), result) in batch.iter().zip(results) {
            out[i].angles.push(angle(&result));
            out[i].runs.push((seed, result));
        }
        batch = (0..points.len())
            .filter(|&i| {
                let p = &out[i];
                let n = p.angles.len();
                let se = p.standard_error();
                let reached = se <= rule.target_standard_error_deg; // false for NaN (one run)
                n < rule.max_seeds && !reached
            })
            .map(|i| (i, rule.seed(base_seed, i, points.len(), copies[i], out[i].angles.len())))
            .collect();
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A toy response: the point's first coordinate plus seed-dependent noise of sd ≈ 1.
    fn noisy(point: &[f64], seed: u64) -> f64 {
        // a fixed pseudo-random value per seed (splitmix64), uniform in [-√3, √3): sd 1
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        point[0] + 3f64.sqrt() * (2.0 * (z as f64 / u64::MAX as f64) - 1.0)
    }

    fn run_toy(rule: &Replicates, points: &[Vec<f64>]) -> (Vec<PointRuns<f64>>, Vec<usize>) {
        let mut batches = Vec::new();
        let out = run_replicated(
            rule,
            100,
            points,
            &mut |b: &[(usize, u64)]| Ok(b.iter().map(|&(i, s)| noisy(&points[i], s)).collect()),
            &|r: &f64| *r,
            &mut |n| batches.push(n),
        )
        .unwrap();
        (out, batches)
    }

    #[test]
    fn the_default_is_one_seed_per_point_each_its_own() {
        let points: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64]).collect();
        let (out, batches) = run_toy(&Replicates::default(), &points);
        assert_eq!(batches, vec![5]);
        let seeds: Vec<u64> = out.iter().map(|p| p.runs[0].0).collect();
        assert_eq!(seeds, vec![100, 101, 102, 103, 104]);
    }

    #[test]
    fn every_point_reaches_the_target_or_the_cap() {
        let rule =
            Replicates { min_seeds: 3, max_seeds: 40, target_standard_error_deg: 0.4, common_random_numbers: false };
        let points: Vec<Vec<f64>> = (0..20).map(|i| vec![10.0 * i as f64]).collect();
        let (out, _) = run_toy(&rule, &points);
        for p in &out {
            let n = p.angles.len();
            assert!((3..=40).contains(&n));
            assert!(p.standard_error() <= 0.4 || n == 40, "n {n}, se {}", p.standard_error());
        }
        // sd 1: (1 / 0.4)² ≈ 6 seeds on average (a point may stop early on a lucky sample)
        let mean_n = out.iter().map(|p| p.angles.len()).sum::<usize>() as f64 / out.len() as f64;
        assert!((4.0..=12.0).contains(&mean_n), "mean seeds {mean_n}");
        // every seed of the stage is used once
        let mut seeds: Vec<u64> = out.iter().flat_map(|p| p.runs.iter().map(|r| r.0)).collect();
        let total = seeds.len();
        seeds.sort();
        seeds.dedup();
        assert_eq!(seeds.len(), total);
    }

    #[test]
    fn common_random_numbers_give_every_point_the_same_seeds_and_cancel_shared_noise() {
        let rule =
            Replicates { min_seeds: 3, max_seeds: 3, target_standard_error_deg: 0.5, common_random_numbers: true };
        let points = vec![vec![0.0], vec![5.0], vec![0.0]];
        let (out, _) = run_toy(&rule, &points);
        let seeds = |k: usize| out[k].runs.iter().map(|r| r.0).collect::<Vec<_>>();
        assert_eq!(seeds(0), vec![100, 101, 102]);
        assert_eq!(seeds(1), seeds(0));
        // the repeated point (a BBD centre replicate) takes the next block
        assert_eq!(seeds(2), vec![103, 104, 105]);
        // the noise is the seed's: the difference of points 0 and 1 is exact
        assert!((out[1].mean() - out[0].mean() - 5.0).abs() < 1e-12);
        assert!((out[2].mean() - out[0].mean()).abs() > 1e-6);
    }

    #[test]
    fn a_bad_rule_names_its_key() {
        let bad = Replicates { min_seeds: 3, max_seeds: 2, ..Replicates::default() };
        assert_eq!(bad.validate().unwrap_err().key, "max_seeds");
        let bad = Replicates { min_seeds: 0, ..Replicates::default() };
        assert_eq!(bad.validate().unwrap_err().key, "min_seeds");
        let bad = Replicates { target_standard_error_deg: 0.0, ..Replicates::default() };
        assert_eq!(bad.validate().unwrap_err().key, "target_standard_error_deg");
    }
}
