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

use super::particles::FREE;
use super::V3;

/// Moment of inertia of one contact partner about its contact point, I_i + m_i r_i²
/// (EPSD's rolling inertia is built from these), kg m².
///
/// A free sphere uses its own (2/5) m r². A clump member turns with its body and stores
/// an infinite sphere inertia (it must never be kicked on its own); the body's inertia
/// about the contact point depends on the rolling axis, so the member counts as a sphere
/// of its radius carrying the body's mass m (its `mass` slot): 1.4 m r². For a fibre this
/// is within a few per cent of rolling the fibre about its own axis (½ m r² + m r²), the
/// smallest of its rolling inertias, so the dashpot is never more than critical about any
/// axis. (An infinite value made the dashpot 2η√(I_r k_r) infinite: NaN at the first
/// clump–wall or clump–clump contact.)
#[inline]
pub fn inertia_about_contact(body: u32, inertia: f64, mass: f64, radius: f64) -> f64 {
    let own = if body == FREE { inertia } else { 0.4 * mass * radius * radius };
    own + mass * radius * radius
}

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
