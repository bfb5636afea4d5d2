//! Analytic walls. Each wall has a material (for the interaction table) and may
//! be removed after a given step (`until_step`: the wall acts in steps
//! 1..=until_step and is gone from step until_step + 1 on).

use super::V3;

/// Geometry of a wall.
#[derive(Debug, Clone, PartialEq)]
pub enum WallShape {
    /// Infinite plane through `point` with unit `normal` pointing to the particles' side.
    Plane {
        /// A point on the plane, m.
        point: V3,
        /// Unit normal towards the side where particles live.
        normal: V3,
    },
    /// Infinite circular cylinder, particles inside it.
    Cylinder {
        /// A point on the axis, m.
        point: V3,
        /// Unit axis direction.
        axis: V3,
        /// Radius, m.
        radius: f64,
    },
}

/// One wall.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Geometry.
    pub shape: WallShape,
    /// Material index.
    pub material: u16,
    /// Last step in which the wall acts (`None`: always).
    pub until_step: Option<u64>,
}

impl Wall {
    /// Whether the wall acts in step `step` (1-based count of the step being taken).
    #[inline]
    pub fn active(&self, step: u64) -> bool {
        self.until_step.is_none_or(|u| step <= u)
    }

    /// Signed overlap δ (positive when touching) of a sphere at `x` with radius `r`, and
    /// the unit normal pointing from the wall into the sphere. `None` when the sphere is
    /// farther than `reach` from touching (δ < −reach) or on the wrong side.
    #[inline]
    pub fn overlap(&self, x: &V3, r: f64, reach: f64) -> Option<(f64, V3)> {
        match &self.shape {
            WallShape::Plane { point, normal } => {
                let s = (x - point).dot(normal);
                let delta = r - s;
                if delta >= -reach && s > -r {
                    Some((delta, *normal))
                } else {
                    None
                }
            }
            WallShape::Cylinder { point, axis, radius } => {
                let d = x - point;
                let rho_v = d - axis * d.dot(axis);
                let rho = rho_v.norm();
                let delta = r - (radius - rho);
                if delta >= -reach && rho > 0.0 {
                    Some((delta, -rho_v / rho))
                } else {
                    None
                }
            }
        }
    }
}
