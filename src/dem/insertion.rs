//! Insertion: fill a region with non-overlapping spheres by random sequential
//! addition (largest first), reproducibly from a seed (ChaCha8).
//!
//! Sizes come from per-component lists (e.g. the psd stage's samples) drawn at
//! random until each component reaches its share of the solid volume, where the
//! shares follow given **mass** fractions: V_k = w_k M/ρ_k with M fixed by
//! Σ V_k = φ V_region.

use super::V3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A region to fill.
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    /// Vertical (z-axis) cylinder: centre of the axis at (x, y), radius, z range.
    Cylinder {
        /// Axis position (z ignored).
        center: V3,
        /// Radius, m.
        radius: f64,
        /// Lower bound, m.
        z_min: f64,
        /// Upper bound, m.
        z_max: f64,
    },
    /// Axis-aligned box.
    Box {
        /// Lower corner, m.
        min: V3,
        /// Upper corner, m.
        max: V3,
    },
}

impl Region {
    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        match self {
            Region::Cylinder { radius, z_min, z_max, .. } => std::f64::consts::PI * radius * radius * (z_max - z_min),
            Region::Box { min, max } => (max - min).iter().product(),
        }
    }

    /// A uniform random centre for a sphere of radius `r` fully inside; `None` if it cannot fit.
    fn sample(&self, r: f64, rng: &mut ChaCha8Rng) -> Option<V3> {
        match self {
            Region::Cylinder { center, radius, z_min, z_max } => {
                let ri = radius - r;
                if ri < 0.0 || z_max - z_min < 2.0 * r {
                    return None;
                }
                let rho = ri * rng.random_range(0.0..1.0f64).sqrt();
                let th = rng.random_range(0.0..std::f64::consts::TAU);
                let z = if z_max - z_min > 2.0 * r { rng.random_range(z_min + r..z_max - r) } else { z_min + r };
                Some(V3::new(center.x + rho * th.cos(), center.y + rho * th.sin(), z))
            }
            Region::Box { min, max } => {
                let mut x = V3::zeros();
                for k in 0..3 {
                    let (lo, hi) = (min[k] + r, max[k] - r);
                    if hi < lo {
                        return None;
                    }
                    x[k] = if hi > lo { rng.random_range(lo..hi) } else { lo };
                }
                Some(x)
            }
        }
    }

    fn bounds(&self) -> (V3, V3) {
        match self {
            Region::Cylinder { center, radius, z_min, z_max } => (
                V3::new(center.x - radius, center.y - radius, *z_min),
                V3::new(center.x + radius, center.y + radius, *z_max),
            ),
            Region::Box { min, max } => (*min, *max),
        }
    }
}

/// One size population.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Material index.
    pub material: u16,
    /// Density, kg/m³ (for the mass → volume split).
    pub density: f64,
    /// Mass fraction w_k (normalised over the components).
    pub mass_fraction: f64,
    /// Radii to draw from (uniformly, with replacement), m.
    pub radii: Vec<f64>,
}

/// Draw (material, radius) until each component holds its share of `solid_volume` (m³).
/// The last particle of a component may overshoot its share by one particle.
pub fn sample_sizes(components: &[Component], solid_volume: f64, rng: &mut ChaCha8Rng) -> Vec<(u16, f64)> {
    let wsum: f64 = components.iter().map(|c| c.mass_fraction).sum();
    let denom: f64 = components.iter().map(|c| c.mass_fraction / wsum / c.density).sum();
    let total_mass = solid_volume / denom;
    let mut out = Vec::new();
    for c in components {
        let target = c.mass_fraction / wsum * total_mass / c.density;
        let mut v = 0.0;
        while v < target && !c.radii.is_empty() {
            let r = c.radii[rng.random_range(0..c.radii.len())];
            v += 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            out.push((c.material, r));
        }
    }
    out
}

/// Failure to place every sphere.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("insertion placed only {placed} of {wanted} spheres without overlap (region too full?)")]
pub struct InsertError {
    /// Spheres placed.
    pub placed: usize,
    /// Spheres requested.
    pub wanted: usize,
}

/// Place spheres of `radii` (placed largest first; the returned positions follow the
/// input order) in `region`, avoiding each other and the `existing` spheres
/// `(centre, radius)`. At most `attempts` random trials per sphere.
pub fn place(
    region: &Region,
    radii: &[f64],
    existing: &[(V3, f64)],
    seed: u64,
    attempts: usize,
) -> Result<Vec<V3>, InsertError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = radii.len();
    let r_max = radii.iter().chain(existing.iter().map(|e| &e.1)).cloned().fold(0.0, f64::max);
    let (lo, hi) = region.bounds();
    let h = (2.0 * r_max).max(1e-12);
    let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / h).floor() as usize + 1).clamp(1, 1 << 20));
    let ncell = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
    assert!(ncell < 1 << 28, "insertion grid too large");
    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); ncell];
    let cell_of = |x: &V3| -> Option<[usize; 3]> {
        let mut c = [0; 3];
        for k in 0..3 {
            let f = ((x[k] - lo[k]) / h).floor();
            if f < -1.0 || f > dims[k] as f64 {
                return None;
            }
            c[k] = (f.max(0.0) as usize).min(dims[k] - 1);
        }
        Some(c)
    };
    let lin = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    let mut placed: Vec<(V3, f64)> = Vec::with_capacity(existing.len() + n);
    for e in existing {
        if let Some(c) = cell_of(&e.0) {
            cells[lin(c)].push(placed.len() as u32);
        }
        placed.push(*e);
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| radii[b].total_cmp(&radii[a]).then(a.cmp(&b)));
    let mut pos = vec![V3::zeros(); n];
    for (done, &k) in order.iter().enumerate() {
        let r = radii[k];
        let mut ok = None;
        for _ in 0..attempts {
            let Some(x) = region.sample(r, &mut rng) else { break };
            let c = cell_of(&x).expect("sample inside region");
            let mut free = true;
            'scan: for cz in c[2].saturating_sub(1)..=(c[2] + 1).min(dims[2] - 1) {
                for cy in c[1].saturating_sub(1)..=(c[1] + 1).min(dims[1] - 1) {
                    for cx in c[0].saturating_sub(1)..=(c[0] + 1).min(dims[0] - 1) {
                        for &o in &cells[lin([cx, cy, cz])] {
                            let (y, ro) = placed[o as usize];
                            if (x - y).norm_squared() < (r + ro) * (r + ro) {
                                free = false;
                                break 'scan;
                            }
                        }
                    }
                }
            }
            if free {
                ok = Some((x, c));
                break;
            }
        }
        let Some((x, c)) = ok else { return Err(InsertError { placed: done, wanted: n }) };
        cells[lin(c)].push(placed.len() as u32);
        placed.push((x, r));
        pos[k] = x;
    }
    Ok(pos)
}
