//! The particle store, structure-of-arrays: one `Vec` per quantity, indexed by
//! the particle's current (memory-order) slot. The store is re-sorted into cell
//! order at neighbour-list rebuilds; `id` keeps each particle's permanent id
//! (0-based in file order).

use super::V3;

/// `body` value of a free sphere (not a clump member).
pub const FREE: u32 = u32::MAX;

/// Spheres as structure-of-arrays.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    /// Permanent id.
    pub id: Vec<u32>,
    /// Material index into the [`super::InteractionTable`].
    pub material: Vec<u16>,
    /// Rigid body (clump) this sphere belongs to, or [`FREE`] for a free sphere.
    pub body: Vec<u32>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Moment of inertia of the solid sphere, (2/5) m R², kg m².
    pub inertia: Vec<f64>,
    /// Position of the centre, m.
    pub pos: Vec<V3>,
    /// Velocity, m/s.
    pub vel: Vec<V3>,
    /// Angular velocity, rad/s.
    pub omega: Vec<V3>,
    /// Total force of the last evaluation, N.
    pub force: Vec<V3>,
    /// Total torque of the last evaluation, N m.
    pub torque: Vec<V3>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Append a solid sphere of `radius` and `density`; its id is its append index.
    pub fn push(&mut self, material: u16, radius: f64, density: f64, pos: V3, vel: V3, omega: V3) {
        let m = density * 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius;
        self.id.push(self.id.len() as u32);
        self.material.push(material);
        self.body.push(FREE);
        self.radius.push(radius);
        self.mass.push(m);
        self.inertia.push(0.4 * m * radius * radius);
        self.pos.push(pos);
        self.vel.push(vel);
        self.omega.push(omega);
        self.force.push(V3::zeros());
        self.torque.push(V3::zeros());
    }

    /// Reorder so that new slot k holds old slot `order[k]`, using `scratch` as the
    /// buffer (its contents are overwritten; no allocation once sized).
    pub fn reorder(&mut self, order: &[u32], scratch: &mut Particles) {
        fn perm<T: Copy>(v: &mut Vec<T>, s: &mut Vec<T>, order: &[u32]) {
            s.clear();
            s.extend(order.iter().map(|&o| v[o as usize]));
            std::mem::swap(v, s);
        }
        perm(&mut self.id, &mut scratch.id, order);
        perm(&mut self.material, &mut scratch.material, order);
        perm(&mut self.body, &mut scratch.body, order);
        perm(&mut self.radius, &mut scratch.radius, order);
        perm(&mut self.mass, &mut scratch.mass, order);
        perm(&mut self.inertia, &mut scratch.inertia, order);
        perm(&mut self.pos, &mut scratch.pos, order);
        perm(&mut self.vel, &mut scratch.vel, order);
        perm(&mut self.omega, &mut scratch.omega, order);
        perm(&mut self.force, &mut scratch.force, order);
        perm(&mut self.torque, &mut scratch.torque, order);
    }
}
