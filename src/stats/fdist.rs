//! Upper tail of the F distribution, the p-value of an ANOVA F test.

use statrs::distribution::{ContinuousCDF, FisherSnedecor};

/// `P(F > x)` for an F distribution with `d1` and `d2` degrees of freedom.
///
/// Uses statrs' `FisherSnedecor::sf` (the regularised incomplete beta of the upper tail), never
/// `1 - cdf`, which loses every digit below about 1e-7. Returns NaN for non-positive degrees of
/// freedom or a NaN `x`; `x <= 0` gives 1 and `x = +inf` gives 0.
pub fn f_sf(x: f64, d1: f64, d2: f64) -> f64 {
    if x.is_nan() || d1.is_nan() || d2.is_nan() || d1 <= 0.0 || d2 <= 0.0 {
        return f64::NAN;
    }
    if x <= 0.0 {
        return 1.0;
    }
    if x == f64::INFINITY {
        return 0.0;
    }
    match FisherSnedecor::new(d1, d2) {
        Ok(f) => f.sf(x),
        Err(_) => f64::NAN,
    }
}
