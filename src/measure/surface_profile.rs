//! Surface profile of a deposited layer along a cross-section, and its roughness.
//!
//! The paper (Section 3.2, Fig. 7d, Fig. 12, Table 13) takes "the surface particle
//! contour curve at the center of the powder layer" and reports its standard deviation.
//! Here the contour is what a profilometer tracing the section line from above would
//! see: at each grid point of the line, the height of the highest sphere surface
//! directly above it, z + √(r² − ρ²) for every particle whose horizontal distance ρ to
//! the point is below its radius r; where no particle covers the point, the floor height.

use super::{check_len, MeasureError};
use crate::error::{check_positive, FieldError, Validate};
use serde::{Deserialize, Serialize};

/// A straight cross-section line in the x–y plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossSection {
    /// Start point (x, y) (m).
    pub start: [f64; 2],
    /// End point (x, y) (m).
    pub end: [f64; 2],
}

impl CrossSection {
    /// Length of the line (m).
    pub fn length(&self) -> f64 {
        (self.end[0] - self.start[0]).hypot(self.end[1] - self.start[1])
    }
}

/// Knobs of the surface-profile reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceProfileParams {
    /// Grid spacing along the line (m). Choose well below the smallest particle radius.
    pub spacing: f64,
    /// Height reported where no particle covers a grid point (the substrate / groove bottom) (m).
    pub floor_z: f64,
}

impl Validate for SurfaceProfileParams {
    fn validate(&self) -> Result<(), FieldError> {
        check_positive("spacing", self.spacing)?;
        if !self.floor_z.is_finite() {
            return Err(FieldError::new("floor_z", "must be finite"));
        }
        Ok(())
    }
}

/// Heights along the section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurfaceProfile {
    /// Distance of each grid point from the start (m).
    pub s: Vec<f64>,
    /// Surface height at each grid point (m).
    pub height: Vec<f64>,
    /// Whether a particle covers the grid point (false: floor height reported).
    pub covered: Vec<bool>,
}

/// Standard deviation statistics of a profile (Table 13 uses the standard deviation).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProfileRoughness {
    /// Number of points.
    pub n: usize,
    /// Mean height (m).
    pub mean: f64,
    /// Population standard deviation about the mean, m (the Table 13 statistic).
    pub std: f64,
    /// Population standard deviation about the least-squares line h = a + b s (m)
    /// (removes a tilt of the layer).
    pub std_detrended: f64,
}

/// Trace the surface of the spheres along `section` on a grid of spacing `params.spacing`
/// (points at s = 0, spacing, 2·spacing, … ≤ length).
pub fn surface_profile(
    positions: &[[f64; 3]],
    radii: &[f64],
    section: &CrossSection,
    params: &SurfaceProfileParams,
) -> Result<SurfaceProfile, MeasureError> {
    params.validate()?;
    check_len("radii", radii.len(), positions.len())?;
    let len = section.length();
    if len.is_nan() || len <= 0.0 {
        return Err(FieldError::new("section", "start and end must differ").into());
    }
    let ds = params.spacing;
    // points at i·ds ≤ length, with a relative slack of 1e-9 so that a length that is a
    // whole number of spacings keeps its end point despite rounding
    let npts = (len / ds * (1.0 + 1e-9)).floor() as usize + 1;
    let u = [(section.end[0] - section.start[0]) / len, (section.end[1] - section.start[1]) / len];
    let mut height = vec![f64::NEG_INFINITY; npts];
    for (p, &r) in positions.iter().zip(radii) {
        let dx = p[0] - section.start[0];
        let dy = p[1] - section.start[1];
        let t = dx * u[0] + dy * u[1]; // along the line
        let w = -dx * u[1] + dy * u[0]; // across the line
        if w.abs() >= r {
            continue;
        }
        let half = (r * r - w * w).sqrt();
        let i0 = ((t - half) / ds).ceil().max(0.0);
        let i1 = ((t + half) / ds).floor().min((npts - 1) as f64);
        if i1 < i0 {
            continue;
        }
        let i0 = i0 as usize;
        for (k, hgt) in height[i0..=(i1 as usize)].iter_mut().enumerate() {
            let a = (i0 + k) as f64 * ds - t;
            let q = r * r - w * w - a * a;
            if q >= 0.0 {
                let z = p[2] + q.sqrt();
                if z > *hgt {
                    *hgt = z;
                }
            }
        }
    }
    let covered: Vec<bool> = height.iter().map(|h| h.is_finite()).collect();
    let height =
        height.into_iter().map(|h| if h.is_finite() { h.max(params.floor_z) } else { params.floor_z }).collect();
    let s = (0..npts).map(|i| i as f64 * ds).collect();
    Ok(SurfaceProfile { s, height, covered })
}

/// Mean, standard deviation and detrended standard deviation of heights `h` at positions `s`.
pub fn profile_roughness(s: &[f64], h: &[f64]) -> Result<ProfileRoughness, MeasureError> {
    check_len("heights", h.len(), s.len())?;
    if h.is_empty() {
        return Err(MeasureError::Empty);
    }
    let n = h.len() as f64;
    let mean = h.iter().sum::<f64>() / n;
    let var = h.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    let sm = s.iter().sum::<f64>() / n;
    let sxx: f64 = s.iter().map(|x| (x - sm) * (x - sm)).sum();
    let sxy: f64 = s.iter().zip(h).map(|(x, y)| (x - sm) * (y - mean)).sum();
    let b = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let a = mean - b * sm;
    let var_d = s.iter().zip(h).map(|(x, y)| (y - a - b * x).powi(2)).sum::<f64>() / n;
    Ok(ProfileRoughness { n: h.len(), mean, std: var.sqrt(), std_detrended: var_d.sqrt() })
}
