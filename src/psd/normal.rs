//! Standard normal helpers (CDF, density, quantile) on top of `statrs`' erfc.

use statrs::function::erf::{erfc, erfc_inv};

/// Standard normal CDF Φ(z), computed as ½·erfc(−z/√2) (no cancellation in the lower tail).
pub fn phi_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// Standard normal density φ(z).
pub fn phi_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Standard normal quantile Φ⁻¹(p) for p in (0, 1).
pub fn phi_quantile(p: f64) -> f64 {
    -std::f64::consts::SQRT_2 * erfc_inv(2.0 * p)
}
