//! Analytic walls. Each wall has a material (for the interaction table), may be
//! removed after a given step (`until_step`: the wall acts in steps
//! 1..=until_step and is gone from step until_step + 1 on), and may move rigidly
//! with a prescribed constant translation and rotation ([`Motion`]).
//!
//! Shapes: infinite plane (one-sided), infinite cylinder (particles inside),
//! finite rectangle (a thin two-sided plate: contact with its closest point, so
//! edges and corners act too), and a truncated cone (a thin two-sided surface of
//! revolution, e.g. a funnel with an outlet: contact with the closest point of its
//! generating segment).

use super::V3;
use nalgebra::UnitQuaternion;

/// Geometry of a wall (in its reference pose).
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
    /// Finite rectangle `center + s u + t v`, |s| ≤ half_u, |t| ≤ half_v, v = normal × u.
    Rectangle {
        /// Centre, m.
        center: V3,
        /// Unit normal.
        normal: V3,
        /// Unit in-plane direction u (orthogonal to `normal`).
        u: V3,
        /// Half-length along u, m.
        half_u: f64,
        /// Half-length along v, m.
        half_v: f64,
    },
    /// Truncated cone: the surface of revolution about the axis through `point` of the
    /// segment from (axial s0, radius r0) to (s1, r1).
    Cone {
        /// A point on the axis (s = 0), m.
        point: V3,
        /// Unit axis direction (s grows along it).
        axis: V3,
        /// Axial coordinate of the first rim, m.
        s0: f64,
        /// Radius at s0, m.
        r0: f64,
        /// Axial coordinate of the second rim, m.
        s1: f64,
        /// Radius at s1, m.
        r1: f64,
    },
}

/// Prescribed rigid motion: constant translation velocity and rotation about a pivot,
/// active from step `start_step` to `end_step`.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Translation velocity, m/s.
    pub velocity: V3,
    /// Angular velocity, rad/s.
    pub angular_velocity: V3,
    /// Pivot of the rotation (reference pose), m.
    pub pivot: V3,
    /// First step of motion.
    pub start_step: u64,
    /// Last step of motion (`None`: forever).
    pub end_step: Option<u64>,
}

/// One wall.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Geometry (current pose for moving walls; see [`MovingWall::pose`]).
    pub shape: WallShape,
    /// Material index.
    pub material: u16,
    /// Last step in which the wall acts (`None`: always).
    pub until_step: Option<u64>,
}

/// A wall with its reference pose and motion, driven by the world.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingWall {
    /// Shape in the reference pose.
    pub reference: WallShape,
    /// The motion.
    pub motion: Motion,
}

fn rigid(x: &V3, q: &UnitQuaternion<f64>, pivot: &V3, shift: &V3) -> V3 {
    q * (x - pivot) + pivot + shift
}

impl WallShape {
    /// This shape moved by rotation `q` about `pivot`, then translated by `shift`.
    pub fn transformed(&self, q: &UnitQuaternion<f64>, pivot: &V3, shift: &V3) -> WallShape {
        match self {
            WallShape::Plane { point, normal } => {
                WallShape::Plane { point: rigid(point, q, pivot, shift), normal: q * normal }
            }
            WallShape::Cylinder { point, axis, radius } => {
                WallShape::Cylinder { point: rigid(point, q, pivot, shift), axis: q * axis, radius: *radius }
            }
            WallShape::Rectangle { center, normal, u, half_u, half_v } => WallShape::Rectangle {
                center: rigid(center, q, pivot, shift),
                normal: q * normal,
                u: q * u,
                half_u: *half_u,
                half_v: *half_v,
            },
            WallShape::Cone { point, axis, s0, r0, s1, r1 } => WallShape::Cone {
                point: rigid(point, q, pivot, shift),
                axis: q * axis,
                s0: *s0,
                r0: *r0,
                s1: *s1,
                r1: *r1,
            },
        }
    }
}

impl MovingWall {
    /// Pose after `elapsed` seconds of motion, and the current pivot.
    pub fn pose(&self, elapsed: f64) -> (WallShape, V3) {
        let q = UnitQuaternion::from_scaled_axis(self.motion.angular_velocity * elapsed);
        let shift = self.motion.velocity * elapsed;
        (self.reference.transformed(&q, &self.motion.pivot, &shift), self.motion.pivot + shift)
    }

    /// Seconds of motion up to the end of step `step` with time step `dt`.
    pub fn elapsed(&self, step: u64, dt: f64) -> f64 {
        let m = &self.motion;
        let end = m.end_step.map_or(step, |e| e.min(step));
        end.saturating_sub(m.start_step.saturating_sub(1)) as f64 * dt
    }

    /// Whether the wall moves during step `step`.
    pub fn moving(&self, step: u64) -> bool {
        step >= self.motion.start_step && self.motion.end_step.is_none_or(|e| step <= e)
    }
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
            WallShape::Rectangle { center, normal, u, half_u, half_v } => {
                let d = x - center;
                let h = d.dot(normal);
                if h.abs() > r + reach {
                    return None;
                }
                let v = normal.cross(u);
                let s = d.dot(u).clamp(-half_u, *half_u);
                let t = d.dot(&v).clamp(-half_v, *half_v);
                let c = center + u * s + v * t;
                closest(x, &c, r, reach, if h >= 0.0 { *normal } else { -normal })
            }
            WallShape::Cone { point, axis, s0, r0, s1, r1 } => {
                let d = x - point;
                let s = d.dot(axis);
                let rho_v = d - axis * s;
                let rho = rho_v.norm();
                let e_r = if rho > 0.0 { rho_v / rho } else { axis.orthonormal_hint() };
                // Closest point of the generating segment in the (s, ρ) half-plane.
                let (ds, dr) = (s1 - s0, r1 - r0);
                let len2 = ds * ds + dr * dr;
                let f = (((s - s0) * ds + (rho - r0) * dr) / len2).clamp(0.0, 1.0);
                let (cs, cr) = (s0 + f * ds, r0 + f * dr);
                let c = point + axis * cs + e_r * cr;
                // Fallback normal when the centre lies on the surface: the segment's normal.
                let n_fb = (e_r * ds - axis * dr).normalize();
                let side = if (rho - cr) * ds - (s - cs) * dr >= 0.0 { n_fb } else { -n_fb };
                closest(x, &c, r, reach, side)
            }
        }
    }
}

trait OrthoHint {
    fn orthonormal_hint(&self) -> V3;
}

impl OrthoHint for V3 {
    fn orthonormal_hint(&self) -> V3 {
        let t = if self.x.abs() < 0.9 { V3::x() } else { V3::y() };
        (t - self * t.dot(self)).normalize()
    }
}

#[inline]
fn closest(x: &V3, c: &V3, r: f64, reach: f64, fallback: V3) -> Option<(f64, V3)> {
    let dv = x - c;
    let dist = dv.norm();
    let delta = r - dist;
    if delta < -reach {
        return None;
    }
    let n = if dist > 1e-12 * r { dv / dist } else { fallback };
    Some((delta, n))
}
