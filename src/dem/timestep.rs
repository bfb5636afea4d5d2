//! Time-step scales.
//!
//! The engine uses the **standard** Rayleigh time (e.g. Thornton, *Granular
//! Dynamics, Contact Mechanics and Particle System Simulations*, 2015; EDEM and
//! LIGGGHTS use the same):
//!
//! T_R = π R √(ρ/G) / (0.1631 ν + 0.8766),
//!
//! the time a Rayleigh surface wave needs to cross a particle. The paper's Eq. 21,
//! T_R = 1.625 R_min √(ρ/E), is shown beside it ([`rayleigh_time_eq21`]) but not used:
//! for ν = 0.3 it is 3.4× smaller than the standard form (it drops the factor
//! π√(2(1+ν))/(0.1631ν+0.8766) ≈ 5.5), so a "20 % of T_R" step would be 3.4× more
//! conservative than the practice the paper cites. The dt limit is
//! [`super::SimParams::max_rayleigh_fraction`] (default 0.5) × the smallest T_R over
//! all particles.

/// Standard Rayleigh time T_R = πR√(ρ/G)/(0.1631ν+0.8766), s.
pub fn rayleigh_time(radius: f64, density: f64, youngs_modulus: f64, poisson: f64) -> f64 {
    let g = youngs_modulus / (2.0 * (1.0 + poisson));
    std::f64::consts::PI * radius * (density / g).sqrt() / (0.1631 * poisson + 0.8766)
}

/// The paper's Eq. 21, T_R = 1.625 R √(ρ/E), s (shown for comparison only).
pub fn rayleigh_time_eq21(radius: f64, density: f64, youngs_modulus: f64) -> f64 {
    1.625 * radius * (density / youngs_modulus).sqrt()
}

/// Hertz contact duration of an undamped normal impact at speed `v` (s):
/// t_c = 2.8683 (m*²/(R* E*² v))^{1/5} (Johnson 1985, §11.4).
pub fn hertz_contact_time(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.868_265_699 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

/// Hertz maximum overlap of an undamped normal impact at speed `v` (m):
/// δ_max = (15 m* v² / (16 E* √R*))^{2/5}.
pub fn hertz_max_overlap(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4)
}
