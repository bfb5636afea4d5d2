//! Solid (packing) fraction of a layer as a function of height.
//!
//! Horizontal slabs of thickness (z1 − z0)/n_bins over an axis-aligned x–y window. In z
//! each sphere is cut exactly into the slabs (spherical caps); in x–y a sphere belongs
//! to the window when its centre does (an approximation whose error is the volume of the
//! spheres straddling the window's sides: choose a window many diameters wide, or with
//! its sides on periodic or wall boundaries).

use super::sphere_volume::sphere_slab_volume;
use super::{check_len, MeasureError};
use crate::error::FieldError;
use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle in the x–y plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct XyWindow {
    /// x range, m (min, max).
    pub x: [f64; 2],
    /// y range, m (min, max).
    pub y: [f64; 2],
}

impl XyWindow {
    /// Area of the window (m²).
    pub fn area(&self) -> f64 {
        (self.x[1] - self.x[0]) * (self.y[1] - self.y[0])
    }

    /// Is the point (x, y) inside (closed at min, open at max)?
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x[0] && x < self.x[1] && y >= self.y[0] && y < self.y[1]
    }
}

/// Solid fraction per horizontal slab.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PackingProfile {
    /// Slab centre heights (m).
    pub z: Vec<f64>,
    /// Solid fraction of each slab.
    pub fraction: Vec<f64>,
    /// Slab thickness (m).
    pub dz: f64,
}

/// Packing fraction of the spheres with centres in `window`, in `n_bins` slabs between
/// heights `z0` and `z1`.
pub fn packing_profile_z(
    positions: &[[f64; 3]],
    radii: &[f64],
    window: &XyWindow,
    z0: f64,
    z1: f64,
    n_bins: usize,
) -> Result<PackingProfile, MeasureError> {
    check_len("radii", radii.len(), positions.len())?;
    if window.area().is_nan() || window.x[1] <= window.x[0] || window.y[1] <= window.y[0] {
        return Err(FieldError::new("window", "max must exceed min in x and y").into());
    }
    if z1.is_nan() || z0.is_nan() || z1 <= z0 || n_bins == 0 {
        return Err(FieldError::new("z1", format!("need z1 > z0 and n_bins ≥ 1, got {z0}..{z1}, {n_bins}")).into());
    }
    let dz = (z1 - z0) / n_bins as f64;
    let mut vol = vec![0.0; n_bins];
    for (p, &r) in positions.iter().zip(radii) {
        if !window.contains(p[0], p[1]) {
            continue;
        }
        let b0 = (((p[2] - r - z0) / dz).floor().max(0.0)) as usize;
        let b1 = (((p[2] + r - z0) / dz).floor().min((n_bins - 1) as f64)).max(-1.0);
        if b1 < 0.0 {
            continue;
        }
        for (b, v) in vol.iter_mut().enumerate().take(b1 as usize + 1).skip(b0) {
            let za = z0 + b as f64 * dz;
            *v += sphere_slab_volume(p[2], r, za, za + dz);
        }
    }
    let cell = window.area() * dz;
    Ok(PackingProfile {
        z: (0..n_bins).map(|b| z0 + (b as f64 + 0.5) * dz).collect(),
        fraction: vol.into_iter().map(|v| v / cell).collect(),
        dz,
    })
}
