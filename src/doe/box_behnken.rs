//! Box–Behnken designs (Box & Behnken 1960, Technometrics 2:455–475) for 3–5 factors.
//!
//! For every pair of factors (i, j) in lexicographic order, the four runs (−,−), (+,−), (−,+),
//! (+,+) with every other factor at 0, followed by `centre_points` runs at the centre.
//! Run counts: 3 factors → 12 + c, 4 → 24 + c, 5 → 40 + c (the standard designs for these k
//! use all pairs; for k = 4, 5 Box & Behnken also give blocked variants with the same runs).

/// Coded Box–Behnken design for `k` ∈ {3, 4, 5} factors with `centre_points` centre runs.
pub fn box_behnken(k: usize, centre_points: usize) -> Result<Vec<Vec<f64>>, String> {
    if !(3..=5).contains(&k) {
        return Err(format!("Box–Behnken factor count must be 3, 4 or 5, got {k}"));
    }
    let mut runs = Vec::new();
    for i in 0..k {
        for j in i + 1..k {
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let mut r = vec![0.0; k];
                r[i] = a;
                r[j] = b;
                runs.push(r);
            }
        }
    }
    runs.extend(std::iter::repeat_n(vec![0.0; k], centre_points));
    Ok(runs)
}
