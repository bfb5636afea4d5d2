//! Insertion: fill a region with non-overlapping spheres by random sequential
//! addition (largest first), reproducibly from a seed (ChaCha8).
//!
//! Sizes come from per-component lists (e.g. the psd stage's samples) drawn at
//! random until each component reaches its share of the solid volume, where the
//! shares follow given **mass** fractions: V_k = w_k M/ρ_k with M fixed by
//! Σ V_k = φ V_region. A fibre counts with the exact volume of the sphere line it is
//! built from ([`sample_sizes_spaced`], [`fibre_line_volume`]).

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
    /// `Some(r_f)`: the drawn sizes are fibre half-lengths and each particle is a rigid
    /// line of overlapping spheres of radius r_f ([`fibre_template`]); `None`: spheres.
    pub fibre_radius: Option<f64>,
    /// Material index.
    pub material: u16,
    /// Density, kg/m³ (for the mass → volume split).
    pub density: f64,
    /// Mass fraction w_k (normalised over the components).
    pub mass_fraction: f64,
    /// Radii to draw from (uniformly, with replacement), m.
    pub radii: Vec<f64>,
}

/// Draw (component index, size radius) until each component holds its share of
/// `solid_volume` (m³). The last particle of a component may overshoot its share by one.
/// Fibre volumes are counted as capsules ([`fibre_volume`]); [`sample_sizes_spaced`]
/// counts the volume of the sphere line the fibre is actually built from.
pub fn sample_sizes(components: &[Component], solid_volume: f64, rng: &mut ChaCha8Rng) -> Vec<(usize, f64)> {
    sample_with(components, solid_volume, rng, |_, len, rf| fibre_volume(len, rf))
}

/// As [`sample_sizes`], counting each fibre of component k by the volume of the rigid
/// sphere line [`fibre_template`] builds with centre spacing `spacing[k]` × r_f
/// ([`fibre_line_volume`]), so the realised mass fractions equal the requested ones
/// (the capsule count of [`sample_sizes`] makes fibres ~5 % light at spacing 1).
pub fn sample_sizes_spaced(
    components: &[Component],
    spacing: &[f64],
    solid_volume: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<(usize, f64)> {
    sample_with(components, solid_volume, rng, |k, len, rf| fibre_line_volume(len, rf, spacing[k]))
}

fn sample_with(
    components: &[Component],
    solid_volume: f64,
    rng: &mut ChaCha8Rng,
    fibre: impl Fn(usize, f64, f64) -> f64,
) -> Vec<(usize, f64)> {
    let wsum: f64 = components.iter().map(|c| c.mass_fraction).sum();
    let denom: f64 = components.iter().map(|c| c.mass_fraction / wsum / c.density).sum();
    let total_mass = solid_volume / denom;
    let mut out = Vec::new();
    for (ci, c) in components.iter().enumerate() {
        let target = c.mass_fraction / wsum * total_mass / c.density;
        let mut v = 0.0;
        while v < target && !c.radii.is_empty() {
            let r = c.radii[rng.random_range(0..c.radii.len())];
            v += match c.fibre_radius {
                None => 4.0 / 3.0 * std::f64::consts::PI * r * r * r,
                Some(rf) => fibre(ci, 2.0 * r, rf),
            };
            out.push((ci, r));
        }
    }
    out
}

/// Volume of a fibre of length `len` and radius `rf` (a capsule; the sphere line of
/// [`fibre_template`] differs from it by its shallow waists), m³.
pub fn fibre_volume(len: f64, rf: f64) -> f64 {
    let core = (len - 2.0 * rf).max(0.0);
    std::f64::consts::PI * rf * rf * core + 4.0 / 3.0 * std::f64::consts::PI * rf * rf * rf
}

/// Exact volume of the union of the spheres [`fibre_template`]`(len, rf, spacing)` builds:
/// n equal spheres on a line with centre distance s ≤ 2r_f. The union's cross-section at
/// any point is that of the nearest centre, so it is one whole sphere (the two end halves)
/// plus, per gap, 2∫₀^{s/2} π(r_f² − x²) dx = π(r_f² s − s³/12), m³.
/// (The capsule of [`fibre_volume`] has π r_f² s per gap: the waists lose s²/(12 r_f²)
/// of the cylindrical part, 8.3 % at s = r_f.)
pub fn fibre_line_volume(len: f64, rf: f64, spacing: f64) -> f64 {
    let t = fibre_template(len, rf, spacing);
    let sphere = 4.0 / 3.0 * std::f64::consts::PI * rf * rf * rf;
    if t.len() < 2 {
        return sphere;
    }
    let s = (t[1].0 - t[0].0).norm();
    sphere + (t.len() - 1) as f64 * std::f64::consts::PI * (rf * rf * s - s * s * s / 12.0)
}

/// A fibre of length `len` as spheres of radius `rf` along x, centred at the origin, with
/// centre spacing at most `spacing × rf` (ends at ±(len/2 − rf)); one sphere if len ≤ 2rf.
pub fn fibre_template(len: f64, rf: f64, spacing: f64) -> Vec<(V3, f64)> {
    let core = (len - 2.0 * rf).max(0.0);
    let n = ((core / (spacing * rf)).ceil() as usize).max(1) + 1;
    if core == 0.0 {
        return vec![(V3::zeros(), rf)];
    }
    (0..n).map(|k| (V3::new(-0.5 * core + core * k as f64 / (n - 1) as f64, 0.0, 0.0), rf)).collect()
}

/// Place rigid bodies (`templates`: spheres about the template origin) in `region` by
/// random sequential addition with uniformly random orientations, largest bounding
/// radius first, avoiding `existing` spheres and each other. Returns (origin,
/// orientation) per template, in input order.
pub fn place_bodies(
    region: &Region,
    templates: &[Vec<(V3, f64)>],
    existing: &[(V3, f64)],
    seed: u64,
    attempts: usize,
) -> Result<Vec<(V3, nalgebra::UnitQuaternion<f64>)>, InsertError> {
    use nalgebra::{Quaternion, UnitQuaternion};
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = templates.len();
    let bound: Vec<f64> = templates.iter().map(|t| t.iter().map(|(x, r)| x.norm() + r).fold(0.0, f64::max)).collect();
    let r_max = templates.iter().flatten().map(|s| s.1).chain(existing.iter().map(|e| e.1)).fold(0.0, f64::max);
    let (lo, hi) = region.bounds();
    let h = (2.0 * r_max).max(1e-12);
    let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / h).floor() as usize + 1).clamp(1, 1 << 20));
    let ncell = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
    assert!(ncell < 1 << 28, "insertion grid too large");
    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); ncell];
    let cell_of = |x: &V3| -> [usize; 3] {
        [0, 1, 2].map(|k| ((((x[k] - lo[k]) / h).floor()).max(0.0) as usize).min(dims[k] - 1))
    };
    let lin = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    let mut placed: Vec<(V3, f64)> = Vec::new();
    for e in existing {
        cells[lin(cell_of(&e.0))].push(placed.len() as u32);
        placed.push(*e);
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| bound[b].total_cmp(&bound[a]).then(a.cmp(&b)));
    let mut out = vec![(V3::zeros(), UnitQuaternion::identity()); n];
    for (done, &k) in order.iter().enumerate() {
        let mut ok = None;
        'try_: for _ in 0..attempts {
            let Some(x0) = region.sample(bound[k], &mut rng) else { break };
            // Uniform random rotation (normalised Gaussian quaternion).
            let g: [f64; 4] =
                std::array::from_fn(|_| rand_distr::Distribution::sample(&rand_distr::StandardNormal, &mut rng));
            let q = UnitQuaternion::from_quaternion(Quaternion::new(g[0], g[1], g[2], g[3]));
            for (m, rm) in &templates[k] {
                let x = x0 + q * m;
                let c = cell_of(&x);
                for cz in c[2].saturating_sub(1)..=(c[2] + 1).min(dims[2] - 1) {
                    for cy in c[1].saturating_sub(1)..=(c[1] + 1).min(dims[1] - 1) {
                        for cx in c[0].saturating_sub(1)..=(c[0] + 1).min(dims[0] - 1) {
                            for &o in &cells[lin([cx, cy, cz])] {
                                let (y, ro) = placed[o as usize];
                                if (x - y).norm_squared() < (rm + ro) * (rm + ro) {
                                    continue 'try_;
                                }
                            }
                        }
                    }
                }
            }
            ok = Some((x0, q));
            break;
        }
        let Some((x0, q)) = ok else { return Err(InsertError { placed: done, wanted: n }) };
        for (m, rm) in &templates[k] {
            let x = x0 + q * m;
            cells[lin(cell_of(&x))].push(placed.len() as u32);
            placed.push((x, *rm));
        }
        out[k] = (x0, q);
    }
    Ok(out)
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
