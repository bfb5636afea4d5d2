//! Analytic contact theory used to size meshes and to validate the FEM:
//! Hertz normal impact of a sphere on a flat, first yield under Hertz pressure,
//! and Thornton's (1997) restitution of an elastic–perfectly-plastic sphere.
//!
//! Sources: K. L. Johnson, *Contact Mechanics* (1985), §3.4 (axis stresses under
//! Hertz pressure), §11.4 (impact); C. Thornton, J. Appl. Mech. 64 (1997) 383–386.

use std::f64::consts::PI;

/// Effective modulus `E* = [(1-ν1²)/E1 + (1-ν2²)/E2]^-1` (Pa). Pass `e2 = f64::INFINITY`
/// for a rigid flat.
pub fn effective_modulus(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    let c2 = if e2.is_infinite() { 0.0 } else { (1.0 - nu2 * nu2) / e2 };
    1.0 / ((1.0 - nu1 * nu1) / e1 + c2)
}

/// Hertz impact of a sphere (radius `r`, mass `m`) on a flat half-space at speed `v`
/// with effective modulus `e_star`: the closed-form peak quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzImpact {
    /// Maximum approach (overlap) δ_max (m).
    pub max_overlap: f64,
    /// Maximum contact force F_max (N).
    pub max_force: f64,
    /// Maximum contact radius a_max = √(R δ_max) (m).
    pub max_contact_radius: f64,
    /// Maximum Hertz pressure p0 = 3F/(2πa²) (Pa).
    pub max_pressure: f64,
    /// Contact duration t_c = 2.8683 (m²/(R E*² v))^(1/5) (s).
    pub duration: f64,
}

/// Closed-form Hertz impact (Johnson 1985, §11.4). The duration constant is
/// `2 √π Γ(2/5)/Γ(9/10) (15/16)^{2/5} = 2.8683`.
pub fn hertz_impact(r: f64, m: f64, e_star: f64, v: f64) -> HertzImpact {
    let max_overlap = (15.0 * m * v * v / (16.0 * e_star * r.sqrt())).powf(0.4);
    let max_force = 4.0 / 3.0 * e_star * r.sqrt() * max_overlap.powf(1.5);
    let a = (r * max_overlap).sqrt();
    let max_pressure = 3.0 * max_force / (2.0 * PI * a * a);
    // ∫0^1 dx/√(1-x^{5/2}) = 1.4716 ; t_c = 2 δ_max/v · 1.4716
    let duration = 2.0 * max_overlap / v * HERTZ_TIME_INTEGRAL;
    HertzImpact { max_overlap, max_force, max_contact_radius: a, max_pressure, duration }
}

/// `∫_0^1 dx / √(1 - x^{5/2})`, the Hertz contact-duration integral (= 1.47164).
pub const HERTZ_TIME_INTEGRAL: f64 = 1.471_636_5;

/// Ratio `max_z |σ_z − σ_r| / p0` on the axis below a Hertz pressure `p0` (Johnson
/// 1985, Eqs. 3.45): its inverse is the `p0/Y` at which the Tresca/von Mises stress
/// (equal on the axis) first reaches the yield stress `Y` (1.60 at ν = 0.3).
pub fn axis_max_shear_ratio(nu: f64) -> f64 {
    let mut best = 0.0_f64;
    // z/a from 1e-3 to 3, fine enough to locate the maximum to 1e-6.
    let n = 30_000;
    for i in 1..=n {
        let zeta = 3.0 * i as f64 / n as f64;
        let sz = -1.0 / (1.0 + zeta * zeta);
        let sr = -((1.0 + nu) * (1.0 - zeta * (1.0 / zeta).atan()) - 0.5 / (1.0 + zeta * zeta));
        best = best.max((sz - sr).abs());
    }
    best
}

/// Thornton's yield velocity `V_y = 1.56 (p_y⁵/(E*⁴ρ))^{1/2}` (sphere on a rigid or
/// elastic flat) with `p_y` the Hertz peak pressure at first yield, here
/// `p_y = Y / axis_max_shear_ratio(ν)` for yield stress `yield_stress` and the
/// sphere's Poisson ratio. The constant 1.56 is `π²/√40` (derived from Hertz).
pub fn yield_velocity(yield_stress: f64, nu: f64, e_star: f64, density: f64) -> f64 {
    let py = yield_stress / axis_max_shear_ratio(nu);
    PI * PI / 40f64.sqrt() * (py.powi(5) / (e_star.powi(4) * density)).sqrt()
}

/// Thornton (1997) restitution of an elastic–perfectly-plastic sphere at impact
/// speed `v`, yield velocity `vy`: 1 below `vy`, otherwise
/// `(6√3/5)^{1/2} [1 − r²/6]^{1/2} [r/(r + 2√(6/5 − r²/5))]^{1/4}`, `r = vy/v`.
pub fn thornton_restitution(v: f64, vy: f64) -> f64 {
    if v <= vy {
        return 1.0;
    }
    let r = vy / v;
    (6.0 * 3f64.sqrt() / 5.0).sqrt()
        * (1.0 - r * r / 6.0).sqrt()
        * (r / (r + 2.0 * (6.0 / 5.0 - r * r / 5.0).sqrt())).powf(0.25)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_yield_ratio_at_nu_03_is_johnsons_1_60() {
        // Johnson 1985 §6.2: at ν = 0.3 the axis shear peaks at τ1 = 0.31 p0
        // (depth 0.48a), so yield starts at p0 ≈ 1.60 Y (both printed to 2 digits).
        let ratio = axis_max_shear_ratio(0.3);
        assert!((ratio / 2.0 - 0.31).abs() < 0.005, "tau1/p0 = {}", ratio / 2.0);
        assert!((1.0 / ratio - 1.60).abs() < 0.02, "p0/Y = {}", 1.0 / ratio);
    }

    #[test]
    fn thornton_is_continuous_at_yield_and_tends_to_its_asymptote() {
        assert!((thornton_restitution(1.0 + 1e-9, 1.0) - 1.0).abs() < 1e-6);
        let v: f64 = 1e4;
        let asym = 1.185 * (1.0f64 / v).powf(0.25);
        assert!((thornton_restitution(v, 1.0) / asym - 1.0).abs() < 0.01);
    }

    #[test]
    fn hertz_time_integral_matches_quadrature() {
        // midpoint rule on x = 1 - s², dx = 2s ds removes the endpoint singularity
        let n = 200_000;
        let mut sum = 0.0;
        for i in 0..n {
            let s = (i as f64 + 0.5) / n as f64;
            let x: f64 = 1.0 - s * s;
            sum += 2.0 * s / (1.0 - x.powf(2.5)).sqrt() / n as f64;
        }
        assert!((sum - HERTZ_TIME_INTEGRAL).abs() < 1e-5, "{sum}");
    }
}
