//! Hertz–Mindlin (no-slip) stiffness and damping, the paper's Eqs. 3–16 in the
//! form EDEM and LIGGGHTS (`model hertz tangential history`) implement them:
//!
//! - S_n = 2E*√(R*δ) (tangent normal stiffness), k_n = (4/3)E*√(R*δ) (secant), so
//!   F_n,el = k_n δ = (4/3)E*√R* δ^{3/2} (Eqs. 4–5, 8);
//! - S_t = 8G*√(R*δ) (Eq. 15), the tangential spring stiffness k_t = S_t;
//! - damping coefficients γ_n = −2√(5/6) β √(S_n m*), γ_t = −2√(5/6) β √(S_t m*)
//!   (Eqs. 6, 16), both ≥ 0 since β ≤ 0.

/// 2√(5/6), the damping prefactor of Eqs. 6 and 16.
pub const DAMP_PREFACTOR: f64 = 1.825_741_858_350_553_8;

/// Stiffnesses and damping coefficients of one Hertz–Mindlin contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzCoefficients {
    /// Secant normal stiffness k_n = (4/3)E* a, N/m (a = √(R*δ), or the JKR radius).
    pub kn: f64,
    /// Tangential stiffness k_t = S_t = 8G* a, N/m.
    pub kt: f64,
    /// Normal damping coefficient γ_n = −2√(5/6)β√(S_n m*), kg/s.
    pub gamma_n: f64,
    /// Tangential damping coefficient γ_t = −2√(5/6)β√(S_t m*), kg/s.
    pub gamma_t: f64,
}

/// Coefficients for contact radius `a` (Hertz: a = √(R*δ)), moduli `e_star`,
/// `g_star`, damping ratio `beta` and equivalent mass `m_eff`.
#[inline]
pub fn coefficients(a: f64, e_star: f64, g_star: f64, beta: f64, m_eff: f64) -> HertzCoefficients {
    let sn = 2.0 * e_star * a;
    let st = 8.0 * g_star * a;
    HertzCoefficients {
        kn: (4.0 / 3.0) * e_star * a,
        kt: st,
        gamma_n: -DAMP_PREFACTOR * beta * (sn * m_eff).sqrt(),
        gamma_t: -DAMP_PREFACTOR * beta * (st * m_eff).sqrt(),
    }
}

/// As [`coefficients`], with the damping prefactors of [`super::InteractionProps`]
/// (`damp_n` = −2√(5/6)β√(2E*), `damp_t` = −2√(5/6)β√(8G*)): one square root, same values.
#[inline]
pub fn coefficients_fast(a: f64, e_star: f64, g_star: f64, damp_n: f64, damp_t: f64, m_eff: f64) -> HertzCoefficients {
    let s = (a * m_eff).sqrt();
    HertzCoefficients { kn: (4.0 / 3.0) * e_star * a, kt: 8.0 * g_star * a, gamma_n: damp_n * s, gamma_t: damp_t * s }
}

/// Elastic Hertz normal force (4/3)E*√R* δ^{3/2}, N (0 for δ ≤ 0).
pub fn elastic_force(e_star: f64, r_eff: f64, delta: f64) -> f64 {
    if delta <= 0.0 {
        0.0
    } else {
        (4.0 / 3.0) * e_star * r_eff.sqrt() * delta.powf(1.5)
    }
}

/// Elastic energy stored in a Hertz normal contact, (8/15)E*√R* δ^{5/2}, J.
pub fn elastic_energy(e_star: f64, r_eff: f64, delta: f64) -> f64 {
    if delta <= 0.0 {
        0.0
    } else {
        (8.0 / 15.0) * e_star * r_eff.sqrt() * delta.powf(2.5)
    }
}
