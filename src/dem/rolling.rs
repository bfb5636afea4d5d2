//! Rolling resistance torques.
//!
//! - CDT (paper Eq. 17; LIGGGHTS `rolling_model_cdt.h`): T_i = −μ_r F_el R* ω̂_r, where
//!   ω_r = ω_i − ω_j (wall: ω_i) with its component along the contact normal removed,
//!   and F_el the elastic (repulsive) normal force. It has no static state: as ω_r → 0
//!   the torque keeps its full size and flips sign every step (chatter).
//! - EPSD (Ai, Chen, Rotter & Ooi 2011, Powder Technol. 206:269–282; LIGGGHTS `epsd2`):
//!   an incremental spring M_k += −k_r ω_r dt with k_r = 2.25 k_n μ_r² R*², capped at
//!   |M_k| ≤ μ_r R* F_el (full mobilisation), plus a dashpot M_d = −η_r 2√(I_r k_r) ω_r
//!   only below the cap, with I_r = [1/(I_i + m_i r_i²) + 1/(I_j + m_j r_j²)]⁻¹.

use super::V3;

/// CDT torque on particle i (j gets the opposite), N m.
#[inline]
pub fn cdt_torque(mu_r: f64, f_el: f64, r_eff: f64, w_roll: &V3) -> V3 {
    let w = w_roll.norm();
    if w > 0.0 && f_el > 0.0 {
        w_roll * (-mu_r * f_el * r_eff / w)
    } else {
        V3::zeros()
    }
}

/// EPSD torque on particle i (j gets the opposite), updating the spring torque
/// `spring` (already projected onto the tangent plane by the caller), N m.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn epsd_torque(
    spring: &mut V3,
    mu_r: f64,
    kn: f64,
    f_el: f64,
    r_eff: f64,
    inertia_roll: f64,
    damping_ratio: f64,
    w_roll: &V3,
    dt: f64,
) -> V3 {
    let kr = 2.25 * kn * mu_r * mu_r * r_eff * r_eff;
    *spring -= w_roll * (kr * dt);
    let cap = mu_r * r_eff * f_el.max(0.0);
    let m = spring.norm();
    if m > cap {
        if m > 0.0 {
            *spring *= cap / m;
        }
        *spring
    } else {
        let cr = damping_ratio * 2.0 * (inertia_roll * kr).sqrt();
        *spring - w_roll * cr
    }
}
