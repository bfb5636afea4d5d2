//! JKR adhesion exactly as the paper prints it (Eqs. 18–19, EDEM's form):
//!
//! F(a) = 4E*a³/(3R*) − 4√(πγE*) a^{3/2}   (positive = repulsive),
//! δ(a) = a²/R* − √(4πγa/E*),
//!
//! with a the contact radius and γ the surface energy in J/m². Compared with
//! Johnson's JKR written with the work of adhesion w (F = 4E*a³/(3R) − √(8πwE*a³),
//! δ = a²/R − √(2πwa/E*)), these are the same curve with **w = 2γ**.
//!
//! Derived from Eqs. 18–19 (see `docs/dem.md`):
//! - δ(a) has its minimum at a_c = (πγR*²/(4E*))^{1/3}: the neck breaks there, at
//!   δ_c = −(3/4)(4π²γ²R*/E*²)^{1/3} (= −(3/4)(π²w²R*/E*²)^{1/3});
//! - the largest tension along the curve (force-controlled pull-off) is
//!   F_po = 3πγR* (= (3/2)πwR*), reached at a = (9πγR*²/(4E*))^{1/3} with δ > δ_c;
//! - the tension at rupture (displacement-controlled, what a DEM contact feels last)
//!   is (5/3)πγR*;
//! - at first touch (δ = 0, a_0 = (4πγR*²/E*)^{1/3}) the force jumps to −(8/3)πγR*.
//!
//! Contact convention in the engine: a JKR contact forms when the surfaces touch
//! (δ ≥ 0, no long-range attraction on approach), then follows the curve, also for
//! δ < 0, until δ < δ_c, where it breaks and the history is reset.

use std::f64::consts::PI;

/// c = √(4πγ/E*) of Eq. 19, m^{1/2}.
#[inline]
fn c_coef(gamma: f64, e_star: f64) -> f64 {
    (4.0 * PI * gamma / e_star).sqrt()
}

/// δ(a) of Eq. 19, m.
pub fn overlap_of_radius(a: f64, gamma: f64, e_star: f64, r_eff: f64) -> f64 {
    a * a / r_eff - c_coef(gamma, e_star) * a.sqrt()
}

/// F(a) of Eq. 18, N, positive repulsive.
pub fn force_of_radius(a: f64, gamma: f64, e_star: f64, r_eff: f64) -> f64 {
    4.0 * e_star * a * a * a / (3.0 * r_eff) - 4.0 * (PI * gamma * e_star).sqrt() * a.powf(1.5)
}

/// Contact radius at neck rupture, a_c = (πγR*²/(4E*))^{1/3}, m.
pub fn critical_radius(gamma: f64, e_star: f64, r_eff: f64) -> f64 {
    (PI * gamma * r_eff * r_eff / (4.0 * e_star)).cbrt()
}

/// Overlap at neck rupture δ_c = −(3/4)(4π²γ²R*/E*²)^{1/3} (≤ 0), m.
pub fn critical_overlap(gamma: f64, e_star: f64, r_eff: f64) -> f64 {
    -0.75 * (4.0 * PI * PI * gamma * gamma * r_eff / (e_star * e_star)).cbrt()
}

/// Force-controlled pull-off force F_po = 3πγR* (magnitude), N.
pub fn pull_off_force(gamma: f64, r_eff: f64) -> f64 {
    3.0 * PI * gamma * r_eff
}

/// Contact radius a(δ) on the stable branch a ≥ a_c, for δ ≥ δ_c (m).
///
/// Solves s⁴/R* − c s = δ for s = √a by Newton's method from an upper bound
/// (the function is convex and increasing on the branch, so the iteration
/// decreases monotonically onto the root).
pub fn contact_radius(delta: f64, gamma: f64, e_star: f64, r_eff: f64) -> f64 {
    let c = c_coef(gamma, e_star);
    if c == 0.0 {
        return (r_eff * delta.max(0.0)).sqrt();
    }
    let s_c = critical_radius(gamma, e_star, r_eff).sqrt();
    let mut s = (2.0 * r_eff * c).cbrt().max((2.0 * r_eff * delta.max(0.0)).sqrt().sqrt());
    for _ in 0..60 {
        let f = s * s * s * s / r_eff - c * s - delta;
        let df = 4.0 * s * s * s / r_eff - c;
        if df <= 0.0 {
            break;
        }
        let ds = f / df;
        let s_new = (s - ds).max(s_c);
        if (s - s_new).abs() <= 1e-15 * s {
            s = s_new;
            break;
        }
        s = s_new;
    }
    s * s
}

/// Work needed to pull a JKR contact apart from first touch (δ = 0) to rupture
/// (δ_c): W = ∫_{δ_c}^{0} |F| dδ along Eqs. 18–19 (J), by Gauss–Legendre quadrature
/// in a. With no damping, a pair approaching at v sticks iff ½m*v² < W.
pub fn separation_work(gamma: f64, e_star: f64, r_eff: f64) -> f64 {
    // a runs from a_c (δ_c) to a_0 (δ = 0); dδ/da = 2a/R − c/(2√a).
    let c = c_coef(gamma, e_star);
    let a_c = critical_radius(gamma, e_star, r_eff);
    let a_0 = (4.0 * PI * gamma * r_eff * r_eff / e_star).cbrt();
    const NODES: [(f64, f64); 5] = [
        (0.0, 0.568_888_888_888_888_9),
        (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
        (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
        (0.906_179_845_938_664, 0.236_926_885_056_189_1),
    ];
    let panels = 200;
    let h = (a_0 - a_c) / panels as f64;
    let mut w = 0.0;
    for k in 0..panels {
        let mid = a_c + (k as f64 + 0.5) * h;
        for (x, wt) in NODES {
            let a = mid + 0.5 * h * x;
            let ddelta = 2.0 * a / r_eff - 0.5 * c / a.sqrt();
            w += wt * 0.5 * h * (-force_of_radius(a, gamma, e_star, r_eff)) * ddelta;
        }
    }
    w
}
