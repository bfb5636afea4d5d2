//! Volumes of a sphere cut by horizontal planes and by a vertical circular cylinder.
//!
//! A sphere between two horizontal planes is exact (spherical caps). A sphere cut by the
//! side of a vertical cylinder has no elementary closed form (it is an elliptic
//! integral); it is integrated over horizontal slices, each slice being the exact
//! intersection area of two circles (a lens), with composite Gauss–Legendre quadrature
//! in the polar angle θ (height u = r sin θ), its panels split where the slice circle
//! starts or stops being cut. With the
//! default 8 panels of 5 points between breakpoints the relative error is below 1e-6
//! (see the tests against the closed forms that exist: centred spheres and half-spaces).

use std::f64::consts::PI;

/// Volume of a sphere of radius `r` centred at height `zc` lying between the planes
/// z = `za` and z = `zb` (za ≤ zb). Exact.
pub fn sphere_slab_volume(zc: f64, r: f64, za: f64, zb: f64) -> f64 {
    let lo = (za - zc).clamp(-r, r);
    let hi = (zb - zc).clamp(-r, r);
    if hi <= lo {
        return 0.0;
    }
    // cumulative volume below height u (relative to the centre)
    let f = |u: f64| PI * (r * r * u - u * u * u / 3.0);
    f(hi) - f(lo)
}

/// Area of the intersection of two circles of radii `a` and `b` whose centres are `d` apart. Exact.
pub fn circle_intersection_area(a: f64, b: f64, d: f64) -> f64 {
    if a <= 0.0 || b <= 0.0 || d >= a + b {
        return 0.0;
    }
    if d <= (a - b).abs() {
        let m = a.min(b);
        return PI * m * m;
    }
    let ca = ((d * d + a * a - b * b) / (2.0 * d * a)).clamp(-1.0, 1.0);
    let cb = ((d * d + b * b - a * a) / (2.0 * d * b)).clamp(-1.0, 1.0);
    let k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b);
    a * a * ca.acos() + b * b * cb.acos() - 0.5 * k.max(0.0).sqrt()
}

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Volume of the sphere (centre `c`, radius `r`) inside the vertical cylinder of radius
/// `rc` around the axis through (`axis_x`, `axis_y`), between z = `za` and z = `zb`.
///
/// Exact when the sphere is entirely inside or outside the cylinder's side (caps only);
/// otherwise slice quadrature with `panels` Gauss–Legendre panels between breakpoints.
#[allow(clippy::too_many_arguments)]
pub fn sphere_cylinder_volume(
    c: [f64; 3],
    r: f64,
    axis_x: f64,
    axis_y: f64,
    rc: f64,
    za: f64,
    zb: f64,
    panels: usize,
) -> f64 {
    let rho = (c[0] - axis_x).hypot(c[1] - axis_y);
    if rho + r <= rc {
        return sphere_slab_volume(c[2], r, za, zb);
    }
    if rho >= rc + r {
        return 0.0;
    }
    let lo = (za - c[2]).clamp(-r, r);
    let hi = (zb - c[2]).clamp(-r, r);
    if hi <= lo {
        return 0.0;
    }
    // slice radius a(u) = sqrt(r² − u²); the lens changes form where a = |rc − rho|
    // (one disc starts to stick out of the other) and where a = rc + rho (a slice disc
    // wide enough to hold the whole cylinder section): split the quadrature there.
    let mut breaks = vec![lo, hi];
    for t in [(rc - rho).abs(), rc + rho] {
        if t < r {
            let u = (r * r - t * t).sqrt();
            for v in [-u, u] {
                if v > lo && v < hi {
                    breaks.push(v);
                }
            }
        }
    }
    breaks.sort_by(f64::total_cmp);
    // integrate in θ with u = r sin θ: the slice radius a = r cos θ is then smooth at the
    // sphere's poles, where a(u) has a square-root end
    let panels = panels.max(1);
    let mut vol = 0.0;
    for w in breaks.windows(2) {
        let (t0, t1) = ((w[0] / r).clamp(-1.0, 1.0).asin(), (w[1] / r).clamp(-1.0, 1.0).asin());
        let hstep = (t1 - t0) / panels as f64;
        for p in 0..panels {
            let mid = t0 + (p as f64 + 0.5) * hstep;
            for &(x, wt) in &GL5 {
                let th = mid + 0.5 * hstep * x;
                let a = r * th.cos();
                vol += 0.5 * hstep * wt * a * circle_intersection_area(a, rc, rho);
            }
        }
    }
    vol
}
