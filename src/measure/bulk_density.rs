//! Bulk density of the particles in a cylindrical cup after strike-off.
//!
//! The paper's Section 3.1(3): powder falls from a funnel into a 100 mL cylinder, the
//! surface is struck off level with the rim, and the cup is weighed. Here:
//!
//! - **Strike-off rule**: a particle stays in the cup when its centre is inside the cup
//!   (radially inside the wall, between the bottom and the rim); a particle whose centre
//!   is above the rim is scraped off.
//! - **Mass-based bulk density** (what the scale reads): Σ mᵢ of the kept particles /
//!   cup volume. A kept particle that sticks out above the rim counts whole.
//! - **Volume-based packing fraction**: Σ V(sphereᵢ ∩ cup) / cup volume over every particle
//!   not struck off (centre below the rim), with each sphere cut exactly by the bottom and
//!   rim planes and by the wall (slice quadrature, see [`super::sphere_volume`]). This is
//!   the exact solid fraction of the region: spheres straddling its side count with the
//!   part inside, whichever side their centre is on (in a real cup the wall keeps them
//!   out; in a region drawn inside a larger bed they straddle it). The volume-based bulk
//!   density is Σ ρᵢ V(sphereᵢ ∩ cup) / cup volume.

use super::sphere_volume::sphere_cylinder_volume;
use super::{check_len, MeasureError};
use crate::error::{check_positive, FieldError, Validate};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A vertical cylindrical region (the measuring cup).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderRegion {
    /// Axis position (x, y) (m).
    pub centre: [f64; 2],
    /// Inner radius (m).
    pub radius: f64,
    /// Bottom height (m).
    pub z_bottom: f64,
    /// Rim height (strike-off level) (m).
    pub z_top: f64,
}

impl CylinderRegion {
    /// Volume of the region (m³).
    pub fn volume(&self) -> f64 {
        PI * self.radius * self.radius * (self.z_top - self.z_bottom)
    }

    /// Is the point `p` inside the region (closed at the bottom, open at the rim)?
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let rho = (p[0] - self.centre[0]).hypot(p[1] - self.centre[1]);
        rho < self.radius && p[2] >= self.z_bottom && p[2] < self.z_top
    }
}

impl Validate for CylinderRegion {
    fn validate(&self) -> Result<(), FieldError> {
        check_positive("radius", self.radius)?;
        if self.z_top.partial_cmp(&self.z_bottom) != Some(std::cmp::Ordering::Greater) || !self.z_top.is_finite() {
            return Err(FieldError::new(
                "z_top",
                format!("must be finite and above z_bottom ({}), got {}", self.z_bottom, self.z_top),
            ));
        }
        if !(self.centre[0].is_finite() && self.centre[1].is_finite()) {
            return Err(FieldError::new("centre", "must be finite"));
        }
        Ok(())
    }
}

/// Knobs of the bulk-density reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BulkDensityParams {
    /// Gauss–Legendre panels (5 points each) per smooth piece of a sphere cut by the cup
    /// wall. Default 8 (relative volume error below 1e-6).
    pub wall_panels: usize,
}

impl Default for BulkDensityParams {
    fn default() -> Self {
        Self { wall_panels: 8 }
    }
}

impl Validate for BulkDensityParams {
    fn validate(&self) -> Result<(), FieldError> {
        if self.wall_panels == 0 || self.wall_panels > 1000 {
            return Err(FieldError::new("wall_panels", format!("must be in [1, 1000], got {}", self.wall_panels)));
        }
        Ok(())
    }
}

/// The bulk-density reading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BulkDensityReading {
    /// Cup volume (m³).
    pub region_volume: f64,
    /// Particles kept after strike-off.
    pub kept: usize,
    /// Total mass of the kept particles (kg).
    pub kept_mass: f64,
    /// Solid volume inside the cup of every particle not struck off, m³ (exact cuts).
    pub solid_volume: f64,
    /// solid_volume / region_volume.
    pub packing_fraction: f64,
    /// kept_mass / region_volume, kg/m³ (what weighing the cup gives).
    pub mass_bulk_density: f64,
    /// Σ ρᵢ V(sphereᵢ ∩ cup) / region_volume (kg/m³).
    pub volume_bulk_density: f64,
}

/// Bulk density of spheres (`positions`, `radii`, material `densities` (kg/m³), one per
/// particle) in the cup `region` after strike-off.
pub fn bulk_density(
    positions: &[[f64; 3]],
    radii: &[f64],
    densities: &[f64],
    region: &CylinderRegion,
    params: &BulkDensityParams,
) -> Result<BulkDensityReading, MeasureError> {
    region.validate()?;
    params.validate()?;
    check_len("radii", radii.len(), positions.len())?;
    check_len("densities", densities.len(), positions.len())?;
    let mut kept = 0usize;
    let (mut mass, mut solid, mut solid_mass) = (0.0, 0.0, 0.0);
    for ((p, &r), &rho) in positions.iter().zip(radii).zip(densities) {
        if p[2] >= region.z_top {
            continue; // struck off
        }
        if region.contains(*p) {
            kept += 1;
            mass += rho * 4.0 / 3.0 * PI * r * r * r;
        }
        let v = sphere_cylinder_volume(
            *p,
            r,
            region.centre[0],
            region.centre[1],
            region.radius,
            region.z_bottom,
            region.z_top,
            params.wall_panels,
        );
        solid += v;
        solid_mass += rho * v;
    }
    let vol = region.volume();
    Ok(BulkDensityReading {
        region_volume: vol,
        kept,
        kept_mass: mass,
        solid_volume: solid,
        packing_fraction: solid / vol,
        mass_bulk_density: mass / vol,
        volume_bulk_density: solid_mass / vol,
    })
}
