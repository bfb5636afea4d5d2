//! The integrator and the deterministic parallel time loop.
//!
//! Velocity Verlet (LIGGGHTS `nve/sphere`): v += ½dt F/m, ω += ½dt T/I, x += v dt;
//! forces at the new positions (with the half-step velocities); v += ½dt F/m,
//! ω += ½dt T/I.
//!
//! Forces, deterministic at any thread count and with action = reaction exactly:
//! 1. pair pass (parallel over pairs): each pair's force and torques are computed
//!    once into the pair's own output slot;
//! 2. gather pass (parallel over particles): each particle sums its pair slots in a
//!    fixed order (the pairs where it is j, then those where it is i, each ascending;
//!    −F as j, +F as i; an open pair's slot is zero), adds its wall contacts (in wall
//!    order) and gravity, then takes the second half kick.
//!
//! No allocation in the time loop once the buffers have grown (rebuilds reuse them).

use super::clump::Bodies;
use super::contact::{ContactGeom, ContactHistory, ContactLaw};
pub use super::diagnostics::BlowUp;
use super::diagnostics::{self, Energy};
use super::hertz;
use super::jkr;
use super::material::InteractionTable;
use super::neighbour::{CellGrid, PairForce, PairList, PairOut};
use super::params::{RollingModel, SimParams};
use super::particles::{permute_in_place, Particles, FREE};
use super::timestep;
use super::walls::{MovingWall, Wall};
use super::V3;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Wall-clock time spent per phase (measurement only; never in outputs).
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    /// First half kick + drift.
    pub integrate: Duration,
    /// Neighbour-list rebuilds (binning, sorting, pair build, history carry).
    pub neighbour: Duration,
    /// Pair-force pass.
    pub pairs: Duration,
    /// Gather + walls + second half kick.
    pub gather: Duration,
    /// NaN / blow-up checks.
    pub check: Duration,
}

/// Output slot of one (particle, wall) contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WallOut {
    /// Overlap, m.
    pub delta: f64,
    /// Signed normal force, N.
    pub fn_signed: f64,
    /// Tangential force magnitude, N.
    pub ft: f64,
    /// Whether the contact is active this step.
    pub active: bool,
}

/// Who particle i touches in a [`ContactRow`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partner {
    /// Another particle (permanent id).
    Particle(u32),
    /// Wall number k (file order).
    Wall(usize),
}

/// One active contact, for output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRow {
    /// Permanent id of particle i.
    pub i: u32,
    /// The partner.
    pub j: Partner,
    /// Overlap, m (negative: adhesive neck not yet broken).
    pub overlap: f64,
    /// Signed normal force, positive repulsive, N.
    pub fn_signed: f64,
    /// Tangential force magnitude, N.
    pub ft: f64,
}

/// A DEM system and its time loop.
pub struct World {
    /// The particles (slot order changes at rebuilds; use `id`).
    pub particles: Particles,
    /// The walls, in file order.
    pub walls: Vec<Wall>,
    /// Material pair table.
    pub table: InteractionTable,
    /// Parameters.
    pub params: SimParams,
    /// Phase timings.
    pub timings: Timings,
    /// Rigid clumps (their member spheres are in `particles`).
    pub bodies: Bodies,
    /// Prescribed motion per wall (`None`: fixed), index-aligned with `walls`; use
    /// [`World::set_wall_motion`].
    wall_motion: Vec<Option<MovingWall>>,
    /// Current (velocity, angular velocity, pivot) of each wall.
    wall_kin: Vec<(V3, V3, V3)>,
    slot_of_id: Vec<u32>,
    pairs: PairList,
    grid: CellGrid,
    /// Scratch flags of the in-place permutations at rebuilds.
    perm_done: Vec<bool>,
    nw1: usize,
    wall_hist: Vec<ContactHistory>,
    wall_out: Vec<WallOut>,
    /// Per particle: bit k set when the slot of wall k holds a contact (so that the
    /// gather touches wall slots only when they matter).
    wall_mask: Vec<u64>,
    /// Per particle: bit k set when wall k may touch it before the next rebuild (within
    /// skin + JKR reach at the last rebuild, or moving). Only these walls are checked.
    wall_near: Vec<u64>,
    x_build: Vec<V3>,
    skin: f64,
    reach: f64,
    law: ContactLaw,
    v_ref: f64,
    step: u64,
    time: f64,
}

impl World {
    /// Build a world, checking the time step against the stable limit and evaluating
    /// the initial forces.
    pub fn new(
        particles: Particles,
        walls: Vec<Wall>,
        table: InteractionTable,
        params: SimParams,
    ) -> Result<Self, BlowUp> {
        Self::with_bodies(particles, Bodies::default(), walls, table, params)
    }

    /// As [`World::new`], with rigid clumps whose members are already in `particles`.
    pub fn with_bodies(
        particles: Particles,
        bodies: Bodies,
        walls: Vec<Wall>,
        table: InteractionTable,
        params: SimParams,
    ) -> Result<Self, BlowUp> {
        let n = particles.len();
        let r_max = particles.radius.iter().cloned().fold(0.0, f64::max);
        let skin = params.skin.unwrap_or(0.4 * r_max).max(1e-300);
        // Largest JKR rupture distance over material pairs at the largest R*.
        let mut reach: f64 = 0.0;
        for a in 0..table.len() {
            for b in 0..table.len() {
                let p = table.get(a, b);
                if p.coeff.surface_energy > 0.0 {
                    let d = -jkr::critical_overlap(p.coeff.surface_energy, p.e_star, r_max.max(1e-300));
                    reach = reach.max(d);
                }
            }
        }
        let nw1 = walls.len().max(1);
        let nwalls = walls.len();
        assert!(nwalls <= 64, "at most 64 walls are supported, got {nwalls}");
        let law = ContactLaw {
            clip_attractive_normal: params.clip_attractive_normal,
            rolling: params.rolling,
            coulomb: params.coulomb,
            dt: params.dt,
        };
        let mut w = Self {
            particles,
            walls,
            table,
            timings: Timings::default(),
            bodies,
            wall_motion: vec![None; nwalls],
            wall_kin: vec![(V3::zeros(), V3::zeros(), V3::zeros()); nwalls],
            slot_of_id: Vec::with_capacity(n),
            pairs: PairList::default(),
            grid: CellGrid::default(),
            perm_done: Vec::with_capacity(n),
            nw1,
            wall_hist: vec![ContactHistory::default(); n * nw1],
            wall_out: vec![WallOut::default(); n * nw1],
            wall_mask: vec![0; n],
            wall_near: vec![0; n],
            x_build: Vec::with_capacity(n),
            skin,
            reach,
            law,
            v_ref: 0.0,
            step: 0,
            time: 0.0,
            params,
        };
        let (t_r, limit) = w.dt_limit();
        if !(w.params.dt > 0.0 && w.params.dt <= limit) {
            return Err(BlowUp::TimeStep {
                dt: w.params.dt,
                limit,
                fraction: w.params.max_rayleigh_fraction,
                t_rayleigh: t_r,
            });
        }
        w.rebuild();
        w.compute_forces(false);
        // Reference speed for the blow-up detector.
        let p = &w.particles;
        let v0 = p.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let (mut lo, mut hi) = (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY));
        for x in &p.pos {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        let h = if n > 0 { (hi - lo).norm() + 2.0 * r_max } else { 0.0 };
        let m_min = p.mass.iter().cloned().fold(f64::INFINITY, f64::min);
        let e_el = w.energy().elastic_normal;
        let v_el = if n > 0 { (2.0 * e_el / m_min).sqrt() } else { 0.0 };
        w.v_ref = v0 + (2.0 * w.params.gravity.norm() * h).sqrt() + v_el + 1e-3;
        Ok(w)
    }

    /// Give wall `k` a prescribed motion from its current (reference) pose.
    pub fn set_wall_motion(&mut self, k: usize, motion: super::walls::Motion) {
        let speed = motion.velocity.norm() + motion.angular_velocity.norm() * 1.0;
        self.wall_motion[k] = Some(MovingWall { reference: self.walls[k].shape.clone(), motion });
        for near in self.wall_near.iter_mut() {
            *near |= 1 << k;
        }
        // Moving walls inject energy: widen the blow-up reference speed by their speed scale.
        self.v_ref += speed;
    }

    /// Move the walls to their pose at the end of step `step`.
    fn update_walls(&mut self, step: u64) {
        for (k, m) in self.wall_motion.iter().enumerate() {
            if let Some(m) = m {
                let (shape, pivot) = m.pose(m.elapsed(step, self.params.dt));
                self.walls[k].shape = shape;
                self.wall_kin[k] = if m.moving(step) {
                    (m.motion.velocity, m.motion.angular_velocity, pivot)
                } else {
                    (V3::zeros(), V3::zeros(), pivot)
                };
            }
        }
    }

    /// The smallest Rayleigh time over the particles and the dt limit
    /// `max_rayleigh_fraction × T_R` (s, s).
    pub fn dt_limit(&self) -> (f64, f64) {
        let p = &self.particles;
        let mut t_r = f64::INFINITY;
        for i in 0..p.len() {
            let m = &self.table.materials[p.material[i] as usize];
            t_r = t_r.min(timestep::rayleigh_time(p.radius[i], m.density, m.youngs_modulus, m.poisson));
        }
        (t_r, self.params.max_rayleigh_fraction * t_r)
    }

    /// Number of completed steps.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.pairs.rebuilds
    }

    /// Number of listed pairs (the Verlet list).
    pub fn listed_pairs(&self) -> usize {
        self.pairs.pi.len()
    }

    /// Rebuild the neighbour list: save history, sort particles into cell order,
    /// list pairs, restore history.
    fn rebuild(&mut self) {
        let t0 = Instant::now();
        self.pairs.save_history(&self.particles.id);
        let r_max = self.particles.radius.iter().cloned().fold(0.0, f64::max);
        let margin = self.skin + self.reach;
        self.grid.bin(&self.particles.pos, 2.0 * r_max + margin);
        let order = std::mem::take(&mut self.grid.order);
        // Permute the store and the per-(particle, wall) slots in place (no second copy).
        self.particles.reorder_in_place(&order, &mut self.perm_done);
        let nw1 = self.nw1;
        permute_in_place(&mut self.wall_hist, nw1, &order, &mut self.perm_done);
        permute_in_place(&mut self.wall_out, nw1, &order, &mut self.perm_done);
        permute_in_place(&mut self.wall_mask, 1, &order, &mut self.perm_done);
        self.grid.order = order;
        self.slot_of_id.clear();
        self.slot_of_id.resize(self.particles.len(), 0);
        for (s, &id) in self.particles.id.iter().enumerate() {
            self.slot_of_id[id as usize] = s as u32;
        }
        // Walls that can reach each particle before the next rebuild (it moves < skin/2;
        // moving walls are always candidates).
        let (walls, moving) = (&self.walls, &self.wall_motion);
        let wall_reach = self.skin + self.reach;
        let p = &self.particles;
        self.wall_near.par_iter_mut().enumerate().with_min_len(256).for_each(|(i, near)| {
            let mut m = 0u64;
            for (k, w) in walls.iter().enumerate() {
                if moving[k].is_some() || w.overlap(&p.pos[i], p.radius[i], wall_reach).is_some() {
                    m |= 1 << k;
                }
            }
            *near = m;
        });
        // Cells now hold contiguous slots; the grid's cell_start is valid for the sorted store.
        self.pairs.build(&self.grid, &p.pos, &p.radius, &p.id, &p.body, margin);
        self.x_build.clear();
        self.x_build.extend_from_slice(&self.particles.pos);
        self.timings.neighbour += t0.elapsed();
    }

    /// Pair pass and gather pass; with `kick`, the second half kick too.
    fn compute_forces(&mut self, kick: bool) {
        let t0 = Instant::now();
        let law = self.law;
        let epsd = matches!(law.rolling, RollingModel::Epsd { .. });
        let table = &self.table;
        let p = &self.particles;
        let PairList { pi, pj, hist, out, force: pforce, .. } = &mut self.pairs;
        let (pi, pj) = (&*pi, &*pj);
        (hist.par_iter_mut(), out.par_iter_mut(), pforce.par_iter_mut())
            .into_par_iter()
            .enumerate()
            .with_min_len(256)
            .for_each(|(k, (h, o, pf))| {
                let (i, j) = (pi[k] as usize, pj[k] as usize);
                let d = p.pos[i] - p.pos[j];
                let (ri, rj) = (p.radius[i], p.radius[j]);
                let dist2 = d.norm_squared();
                let sum_r = ri + rj;
                // Distance first: an open pair's history is then never read.
                if dist2 >= sum_r * sum_r && !h.bonded {
                    // Touch the slots only when they change (most listed pairs stay open).
                    if o.active {
                        o.active = false;
                        *pf = PairForce::default();
                    }
                    return;
                }
                let dist = dist2.sqrt();
                let delta = sum_r - dist;
                let nrm = d * (1.0 / dist);
                let (arm_i, arm_j) = (ri - 0.5 * delta, rj - 0.5 * delta);
                let (wi, wj) = (p.omega[i], p.omega[j]);
                let v_rel = p.vel[i] - p.vel[j] - (wi * arm_i + wj * arm_j).cross(&nrm);
                let w_rel = wi - wj;
                let (mi, mj) = (p.mass[i], p.mass[j]);
                let geom = ContactGeom {
                    n: nrm,
                    delta,
                    r_eff: ri * rj / sum_r,
                    m_eff: mi * mj / (mi + mj),
                    // Only EPSD reads I_r: skip its three divisions otherwise.
                    inertia_roll: if epsd {
                        1.0 / (1.0 / (p.inertia[i] + mi * ri * ri) + 1.0 / (p.inertia[j] + mj * rj * rj))
                    } else {
                        0.0
                    },
                };
                let props = table.get(p.material[i] as usize, p.material[j] as usize);
                match law.evaluate(props, &geom, &v_rel, &w_rel, h) {
                    Some(cf) => {
                        let nxft = nrm.cross(&cf.ft);
                        *pf = PairForce {
                            force: cf.force,
                            torque_i: -nxft * arm_i + cf.roll_torque,
                            torque_j: -nxft * arm_j - cf.roll_torque,
                        };
                        *o = PairOut { delta, fn_signed: cf.fn_signed, ft: cf.ft.norm(), active: true };
                    }
                    None => {
                        if o.active {
                            o.active = false;
                            *pf = PairForce::default();
                        }
                    }
                }
            });
        let t1 = Instant::now();
        self.timings.pairs += t1 - t0;

        // Gather pass.
        let step_next = self.step + 1;
        let walls = &self.walls;
        let wall_kin = &self.wall_kin;
        let nw1 = self.nw1;
        let reach = self.reach;
        let g = self.params.gravity;
        let half_dt = 0.5 * self.params.dt;
        let pforce = &self.pairs.force;
        let first = &self.pairs.first;
        let offsets = &self.pairs.offsets;
        let entries = &self.pairs.entries;
        let Particles { material, body, radius, mass, inertia, pos, vel, omega, force, torque, .. } =
            &mut self.particles;
        let (material, body, radius, mass, inertia, pos) = (&*material, &*body, &*radius, &*mass, &*inertia, &*pos);
        (
            force.par_iter_mut(),
            torque.par_iter_mut(),
            vel.par_iter_mut(),
            omega.par_iter_mut(),
            self.wall_hist.par_chunks_mut(nw1),
            self.wall_out.par_chunks_mut(nw1),
            self.wall_mask.par_iter_mut(),
            self.wall_near.par_iter(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(128)
            .for_each(|(i, (f, t, v, w, wh, wo, mask, near))| {
                let free = body[i] == FREE;
                let mut fi = if free { g * mass[i] } else { V3::zeros() };
                let mut ti = V3::zeros();
                // Fixed order: j-side pairs, then i-side pairs, each ascending (inactive
                // pairs' slots are zero).
                for &p in &entries[offsets[i] as usize..offsets[i + 1] as usize] {
                    let o = &pforce[p as usize];
                    fi -= o.force;
                    ti += o.torque_j;
                }
                for o in &pforce[first[i] as usize..first[i + 1] as usize] {
                    fi += o.force;
                    ti += o.torque_i;
                }
                let (x, r, m) = (&pos[i], radius[i], mass[i]);
                let mut todo = *near | *mask;
                while todo != 0 {
                    let k = todo.trailing_zeros() as usize;
                    todo &= todo - 1;
                    let wall = &walls[k];
                    // Touch the wall slots only when they hold something (memory traffic).
                    let bit = 1u64 << k;
                    let contact = if wall.active(step_next) { wall.overlap(x, r, reach) } else { None };
                    let Some((delta, nrm)) = contact else {
                        if *mask & bit != 0 {
                            wo[k].active = false;
                            wh[k].reset();
                            *mask &= !bit;
                        }
                        continue;
                    };
                    let (h, o) = (&mut wh[k], &mut wo[k]);
                    o.active = false;
                    *mask |= bit;
                    let arm = r - delta;
                    let (wv, ww, wp) = &wall_kin[k];
                    let v_wall = wv + ww.cross(&(x - nrm * arm - wp));
                    let v_rel = *v - (*w * arm).cross(&nrm) - v_wall;
                    let geom = ContactGeom { n: nrm, delta, r_eff: r, m_eff: m, inertia_roll: inertia[i] + m * r * r };
                    let props = table.get(material[i] as usize, wall.material as usize);
                    let w_rel = *w - ww;
                    if let Some(cf) = law.evaluate(props, &geom, &v_rel, &w_rel, h) {
                        let tw = -nrm.cross(&cf.ft) * arm + cf.roll_torque;
                        fi += cf.force;
                        ti += tw;
                        *o = WallOut { delta, fn_signed: cf.fn_signed, ft: cf.ft.norm(), active: true };
                    }
                }
                *f = fi;
                *t = ti;
                if kick && free {
                    *v += fi * (half_dt / m);
                    *w += ti * (half_dt / inertia[i]);
                }
            });
        if !self.bodies.is_empty() {
            self.bodies.gather(&self.particles, &self.slot_of_id, g);
            if kick {
                self.bodies.kick(half_dt);
                self.bodies.place_members(&mut self.particles, &self.slot_of_id, false);
            }
        }
        self.timings.gather += t1.elapsed();
    }

    /// Advance one step.
    pub fn step(&mut self) -> Result<(), BlowUp> {
        let t0 = Instant::now();
        let dt = self.params.dt;
        let half_dt = 0.5 * dt;
        let Particles { body, mass, inertia, pos, vel, omega, force, torque, .. } = &mut self.particles;
        let (body, mass, inertia, force, torque) = (&*body, &*mass, &*inertia, &*force, &*torque);
        let xb = &self.x_build;
        let max_d2 = (pos.par_iter_mut(), vel.par_iter_mut(), omega.par_iter_mut())
            .into_par_iter()
            .enumerate()
            .with_min_len(256)
            .map(|(i, (x, v, w))| {
                if body[i] != FREE {
                    return 0.0;
                }
                *v += force[i] * (half_dt / mass[i]);
                *w += torque[i] * (half_dt / inertia[i]);
                *x += *v * dt;
                (*x - xb[i]).norm_squared()
            })
            .reduce(|| 0.0, f64::max);
        let mut max_d2 = max_d2;
        if !self.bodies.is_empty() {
            self.bodies.kick(half_dt);
            self.bodies.drift(dt);
            self.bodies.place_members(&mut self.particles, &self.slot_of_id, true);
            for &id in &self.bodies.member_id {
                let s = self.slot_of_id[id as usize] as usize;
                max_d2 = max_d2.max((self.particles.pos[s] - self.x_build[s]).norm_squared());
            }
        }
        self.timings.integrate += t0.elapsed();
        // NaN positions make max_d2 NaN-free (max ignores NaN); the check below catches them.
        if max_d2 > 0.25 * self.skin * self.skin {
            self.rebuild();
        }
        self.update_walls(self.step + 1);
        self.compute_forces(true);
        self.step += 1;
        self.time = self.step as f64 * dt;
        if self.params.check_every > 0 && self.step.is_multiple_of(self.params.check_every) {
            self.check()?;
        }
        Ok(())
    }

    /// Run `steps` steps, calling `progress(done, total)` every 1000 steps.
    pub fn run(&mut self, steps: u64, progress: &mut dyn FnMut(u64, u64)) -> Result<(), BlowUp> {
        for s in 0..steps {
            self.step()?;
            if (s + 1).is_multiple_of(1000) {
                progress(s + 1, steps);
            }
        }
        self.check()
    }

    /// NaN and energy blow-up check; the reported particle is the lowest id at fault.
    pub fn check(&mut self) -> Result<(), BlowUp> {
        let t0 = Instant::now();
        let p = &self.particles;
        let limit = self.params.blowup_factor * (self.v_ref + self.params.gravity.norm() * self.time);
        let step = self.step;
        let bad = (0..p.len())
            .into_par_iter()
            .with_min_len(512)
            .filter_map(|i| {
                let id = p.id[i];
                for (q, v) in [("position", &p.pos[i]), ("velocity", &p.vel[i]), ("angular velocity", &p.omega[i])] {
                    if let Some(c) = v.iter().find(|c| !c.is_finite()) {
                        return Some(BlowUp::NonFinite { step, id, quantity: q, value: *c });
                    }
                }
                let s = p.vel[i].norm();
                (s > limit).then_some(BlowUp::Speed { step, id, speed: s, limit })
            })
            .min_by_key(|b| match b {
                BlowUp::NonFinite { id, .. } => (0, *id),
                BlowUp::Speed { id, .. } => (1, *id),
                BlowUp::TimeStep { .. } => (2, 0),
            });
        self.timings.check += t0.elapsed();
        match bad {
            Some(b) => Err(b),
            None => Ok(()),
        }
    }

    /// Energy budget (deterministic sums).
    pub fn energy(&self) -> Energy {
        let p = &self.particles;
        let kt = diagnostics::det_sum(p.len(), 0.0, |i| {
            if p.body[i] == FREE {
                0.5 * p.mass[i] * p.vel[i].norm_squared()
            } else {
                0.0
            }
        });
        let kr = diagnostics::det_sum(p.len(), 0.0, |i| {
            if p.body[i] == FREE {
                0.5 * p.inertia[i] * p.omega[i].norm_squared()
            } else {
                0.0
            }
        });
        let (mut kt, mut kr) = (kt, kr);
        for b in 0..self.bodies.len() {
            let (t, r) = self.bodies.kinetic_energy(b);
            kt += t;
            kr += r;
        }
        let pe_bodies: f64 =
            (0..self.bodies.len()).map(|b| -self.bodies.mass[b] * self.params.gravity.dot(&self.bodies.pos[b])).sum();
        let g = self.params.gravity;
        let pe =
            diagnostics::det_sum(p.len(), 0.0, |i| if p.body[i] == FREE { -p.mass[i] * g.dot(&p.pos[i]) } else { 0.0 })
                + pe_bodies;
        let mut en = 0.0;
        let mut et = 0.0;
        let mut add = |props: &super::InteractionProps, r_eff: f64, active: bool, delta: f64, h: &ContactHistory| {
            if active && props.coeff.surface_energy == 0.0 && delta > 0.0 {
                en += hertz::elastic_energy(props.e_star, r_eff, delta);
                let kt = 8.0 * props.g_star * (r_eff * delta).sqrt();
                et += 0.5 * kt * h.xi.norm_squared();
            }
        };
        for k in 0..self.pairs.pi.len() {
            let (i, j) = (self.pairs.pi[k] as usize, self.pairs.pj[k] as usize);
            let props = self.table.get(p.material[i] as usize, p.material[j] as usize);
            let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            let o = &self.pairs.out[k];
            add(props, r_eff, o.active, o.delta, &self.pairs.hist[k]);
        }
        for i in 0..p.len() {
            for (k, wall) in self.walls.iter().enumerate() {
                let props = self.table.get(p.material[i] as usize, wall.material as usize);
                let o = &self.wall_out[i * self.nw1 + k];
                add(props, p.radius[i], o.active, o.delta, &self.wall_hist[i * self.nw1 + k]);
            }
        }
        Energy {
            kinetic_translational: kt,
            kinetic_rotational: kr,
            gravitational: pe,
            elastic_normal: en,
            elastic_tangential: et,
        }
    }

    /// Call `f` for every active contact: pairs in list order, then wall contacts.
    pub fn for_each_contact(&self, mut f: impl FnMut(ContactRow)) {
        let p = &self.particles;
        for k in 0..self.pairs.pi.len() {
            let o = &self.pairs.out[k];
            if o.active {
                let (i, j) = (p.id[self.pairs.pi[k] as usize], p.id[self.pairs.pj[k] as usize]);
                f(ContactRow { i, j: Partner::Particle(j), overlap: o.delta, fn_signed: o.fn_signed, ft: o.ft });
            }
        }
        for i in 0..p.len() {
            for k in 0..self.walls.len() {
                let o = &self.wall_out[i * self.nw1 + k];
                if o.active {
                    f(ContactRow {
                        i: p.id[i],
                        j: Partner::Wall(k),
                        overlap: o.delta,
                        fn_signed: o.fn_signed,
                        ft: o.ft,
                    });
                }
            }
        }
    }

    /// Slot of each permanent id (`slots[id]`), written into `slots`.
    pub fn slots_by_id(&self, slots: &mut Vec<usize>) {
        slots.clear();
        slots.resize(self.particles.len(), usize::MAX);
        for (s, &id) in self.particles.id.iter().enumerate() {
            slots[id as usize] = s;
        }
    }
}
