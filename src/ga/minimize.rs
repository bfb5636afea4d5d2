//! Bound-constrained minimisation by a real-coded genetic algorithm.
//!
//! Each generation (MATLAB `ga` layout): the `elite_count` best individuals
//! survive unchanged; of the remaining places, a fraction `crossover_fraction`
//! is filled by crossover children of two tournament-selected parents, the rest
//! by Gaussian-mutation children of one tournament-selected parent. Children
//! are clamped to the bounds. All random numbers are drawn serially from one
//! ChaCha8 stream; only the objective evaluations run in parallel, collected in
//! order, so the result is bit-identical for any thread count.

use super::params::{Crossover, GaParams};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

/// Why the run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `max_generations` reached.
    MaxGenerations,
    /// Best value changed by ≤ tolerance over `stall_generations`.
    Stall,
    /// Best value ≤ `fitness_limit`.
    FitnessLimit,
}

/// Outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct GaResult {
    /// Best point found.
    pub best_x: Vec<f64>,
    /// Objective at `best_x`.
    pub best_f: f64,
    /// Best objective per generation (index 0: the initial population).
    pub best_history: Vec<f64>,
    /// Mean objective (finite values) per generation.
    pub mean_history: Vec<f64>,
    /// Generations run after the initial population.
    pub generations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// The seed used.
    pub seed: u64,
}

/// NaN counts as the worst value.
fn key(f: f64) -> f64 {
    if f.is_nan() {
        f64::INFINITY
    } else {
        f
    }
}

fn evaluate(f: &(dyn Fn(&[f64]) -> f64 + Sync), xs: &[Vec<f64>], parallel: bool) -> Vec<f64> {
    if parallel {
        xs.par_iter().map(|x| f(x)).collect()
    } else {
        xs.iter().map(|x| f(x)).collect()
    }
}

fn tournament<R: Rng + ?Sized>(fit: &[f64], size: usize, rng: &mut R) -> usize {
    let mut best = rng.random_range(0..fit.len());
    for _ in 1..size {
        let c = rng.random_range(0..fit.len());
        if key(fit[c]) < key(fit[best]) || (key(fit[c]) == key(fit[best]) && c < best) {
            best = c;
        }
    }
    best
}

fn crossover<R: Rng + ?Sized>(op: Crossover, a: &[f64], b: &[f64], lo: &[f64], hi: &[f64], rng: &mut R) -> Vec<f64> {
    (0..a.len())
        .map(|i| {
            let v = match op {
                Crossover::Scattered => {
                    if rng.random::<bool>() {
                        a[i]
                    } else {
                        b[i]
                    }
                }
                Crossover::Blend { alpha } => {
                    let (m, n) = (a[i].min(b[i]), a[i].max(b[i]));
                    let d = n - m;
                    let u: f64 = rng.random();
                    m - alpha * d + u * (1.0 + 2.0 * alpha) * d
                }
                Crossover::Sbx { eta } => {
                    let u: f64 = rng.random();
                    let beta = if u <= 0.5 {
                        (2.0 * u).powf(1.0 / (eta + 1.0))
                    } else {
                        (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (eta + 1.0))
                    };
                    let pick: bool = rng.random();
                    let s = if pick { 1.0 } else { -1.0 };
                    0.5 * ((a[i] + b[i]) + s * beta * (a[i] - b[i]))
                }
            };
            v.clamp(lo[i], hi[i])
        })
        .collect()
}

/// Minimise `f` over the box `lower ≤ x ≤ upper` from the seed `seed`.
///
/// Panics if the bounds are inconsistent or `params` are invalid (check them
/// with [`GaParams::check`] first when they come from a file).
pub fn minimize(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    lower: &[f64],
    upper: &[f64],
    params: &GaParams,
    seed: u64,
) -> GaResult {
    let n = lower.len();
    assert!(n > 0 && upper.len() == n, "lower and upper bounds must be non-empty and of equal length");
    assert!(
        lower.iter().zip(upper).all(|(l, u)| l.is_finite() && u.is_finite() && l <= u),
        "need finite lower <= upper"
    );
    if let Err(e) = params.check(n) {
        panic!("invalid GaParams: {e}");
    }
    let sz = params.sizes(n);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let range: Vec<f64> = lower.iter().zip(upper).map(|(l, u)| u - l).collect();

    let mut pop: Vec<Vec<f64>> =
        (0..sz.population).map(|_| (0..n).map(|i| lower[i] + rng.random::<f64>() * range[i]).collect()).collect();
    let mut fit = evaluate(f, &pop, params.parallel);
    let mut evaluations = pop.len();
    let stats = |fit: &[f64]| {
        let best = fit.iter().copied().map(key).fold(f64::INFINITY, f64::min);
        let fin: Vec<f64> = fit.iter().copied().filter(|v| v.is_finite()).collect();
        let mean = if fin.is_empty() { f64::NAN } else { fin.iter().sum::<f64>() / fin.len() as f64 };
        (best, mean)
    };
    let (b0, m0) = stats(&fit);
    let (mut best_history, mut mean_history) = (vec![b0], vec![m0]);
    let n_rest = sz.population - sz.elite_count;
    let n_cross = (params.crossover_fraction * n_rest as f64).round() as usize;
    let mut stop = StopReason::MaxGenerations;
    let mut generations = 0;
    let mut adapt = 1.0;

    if b0 <= params.fitness_limit {
        stop = StopReason::FitnessLimit;
    } else {
        for gen in 1..=sz.max_generations {
            let mut order: Vec<usize> = (0..pop.len()).collect();
            order.sort_by(|&a, &b| key(fit[a]).total_cmp(&key(fit[b])).then(a.cmp(&b)));
            let mut next: Vec<Vec<f64>> = order[..sz.elite_count].iter().map(|&i| pop[i].clone()).collect();
            let mut next_fit: Vec<f64> = order[..sz.elite_count].iter().map(|&i| fit[i]).collect();
            let progress = (gen - 1) as f64 / sz.max_generations as f64;
            let scale = adapt * params.mutation_scale * (1.0 - params.mutation_shrink * progress);
            let mut kids = Vec::with_capacity(n_rest);
            let mut parent_f = Vec::with_capacity(n_rest - n_cross);
            for _ in 0..n_cross {
                let a = tournament(&fit, params.tournament_size, &mut rng);
                let b = tournament(&fit, params.tournament_size, &mut rng);
                kids.push(crossover(params.crossover, &pop[a], &pop[b], lower, upper, &mut rng));
            }
            for _ in n_cross..n_rest {
                let pi = tournament(&fit, params.tournament_size, &mut rng);
                parent_f.push(fit[pi]);
                let p = &pop[pi];
                let forced = rng.random_range(0..n);
                let child: Vec<f64> = (0..n)
                    .map(|i| {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        let hit = rng.random::<f64>() < params.mutation_rate || i == forced;
                        if hit {
                            (p[i] + z * scale * range[i]).clamp(lower[i], upper[i])
                        } else {
                            p[i]
                        }
                    })
                    .collect();
                kids.push(child);
            }
            let kid_fit = evaluate(f, &kids, params.parallel);
            let successes = kid_fit[n_cross..].iter().zip(&parent_f).filter(|(c, p)| key(**c) < key(**p)).count();
            if !parent_f.is_empty() {
                adapt = if 5 * successes > parent_f.len() {
                    (adapt * params.mutation_adapt.0).min(1.0)
                } else {
                    adapt * params.mutation_adapt.1
                };
            }
            evaluations += kids.len();
            next.extend(kids);
            next_fit.extend(kid_fit);
            pop = next;
            fit = next_fit;
            let (b, m) = stats(&fit);
            best_history.push(b);
            mean_history.push(m);
            generations = gen;
            if b <= params.fitness_limit {
                stop = StopReason::FitnessLimit;
                break;
            }
            if gen >= params.stall_generations {
                let old = best_history[gen - params.stall_generations];
                if old - b <= params.function_tolerance * b.abs().max(1.0) {
                    stop = StopReason::Stall;
                    break;
                }
            }
        }
    }
    let bi = (0..pop.len()).min_by(|&a, &b| key(fit[a]).total_cmp(&key(fit[b])).then(a.cmp(&b))).expect("population");
    GaResult {
        best_x: pop[bi].clone(),
        best_f: fit[bi],
        best_history,
        mean_history,
        generations,
        evaluations,
        stop,
        seed,
    }
}
