//! Number ↔ volume weighting of particle sizes, and volume-weighted quantiles
//! of a sample.
//!
//! A particle of size `s` has a volume ∝ s^k, where `k` is the *volume
//! exponent*: 3 for a sphere of diameter s, 1 for a fibre of length s and fixed
//! diameter. A Mastersizer quantile is volume-weighted: D50 is the size below
//! which half the particle *volume* lies.

/// Volume weights (normalised to sum to 1) of particles of sizes `sizes`, each
/// counted once, for volume exponent `k`.
pub fn volume_weights(sizes: &[f64], k: f64) -> Vec<f64> {
    number_to_volume(sizes, &vec![1.0; sizes.len()], k)
}

/// Convert number fractions `number[i]` of size classes with representative
/// size `sizes[i]` into volume fractions (normalised to sum to 1).
pub fn number_to_volume(sizes: &[f64], number: &[f64], k: f64) -> Vec<f64> {
    assert_eq!(sizes.len(), number.len(), "sizes and fractions differ in length");
    let v: Vec<f64> = sizes.iter().zip(number).map(|(s, n)| n * s.powf(k)).collect();
    normalise(v)
}

/// Convert volume fractions `volume[i]` of size classes with representative
/// size `sizes[i]` into number fractions (normalised to sum to 1).
pub fn volume_to_number(sizes: &[f64], volume: &[f64], k: f64) -> Vec<f64> {
    assert_eq!(sizes.len(), volume.len(), "sizes and fractions differ in length");
    let n: Vec<f64> = sizes.iter().zip(volume).map(|(s, v)| v / s.powf(k)).collect();
    normalise(n)
}

fn normalise(mut v: Vec<f64>) -> Vec<f64> {
    let total: f64 = v.iter().sum();
    if total > 0.0 {
        v.iter_mut().for_each(|x| *x /= total);
    }
    v
}

/// Volume-weighted quantiles of a sample of particle sizes (each particle
/// counted once), for volume exponent `k`, at fractions `ps` in (0, 1).
///
/// The sizes are sorted; particle i gets the cumulative-volume position
/// P_i = (C_i − w_i/2)/W (mid-point rule, C_i the running sum of weights
/// w = s^k, W their total), and a quantile interpolates ln s linearly in P
/// (clamped to the smallest/largest size outside the first/last mid-point).
pub fn volume_quantiles(sizes: &[f64], k: f64, ps: &[f64]) -> Vec<f64> {
    weighted_quantiles(sizes, &sizes.iter().map(|s| s.powf(k)).collect::<Vec<_>>(), ps)
}

/// Quantiles of `values` weighted by `weights` (mid-point rule, log-linear
/// interpolation; see [`volume_quantiles`]). Values must be positive.
pub fn weighted_quantiles(values: &[f64], weights: &[f64], ps: &[f64]) -> Vec<f64> {
    assert_eq!(values.len(), weights.len(), "values and weights differ in length");
    if values.is_empty() {
        return vec![f64::NAN; ps.len()];
    }
    let mut idx: Vec<usize> = (0..values.len()).collect();
    idx.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let total: f64 = weights.iter().sum();
    let mut pos = Vec::with_capacity(idx.len());
    let mut run = 0.0;
    for &i in &idx {
        pos.push((run + 0.5 * weights[i]) / total);
        run += weights[i];
    }
    ps.iter()
        .map(|&p| {
            let j = pos.partition_point(|&q| q < p);
            if j == 0 {
                values[idx[0]]
            } else if j == pos.len() {
                values[idx[pos.len() - 1]]
            } else {
                let (p0, p1) = (pos[j - 1], pos[j]);
                let (l0, l1) = (values[idx[j - 1]].ln(), values[idx[j]].ln());
                let t = if p1 > p0 { (p - p0) / (p1 - p0) } else { 0.0 };
                (l0 + t * (l1 - l0)).exp()
            }
        })
        .collect()
}
