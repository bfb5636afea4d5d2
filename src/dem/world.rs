//! The integrator and the deterministic parallel time loop.
//!
//! Velocity Verlet (LIGGGHTS `nve/sphere`): v += ½dt F/m, ω += ½dt T/I, x += v dt;
//! forces at the new positions (with the half-step velocities); v += ½dt F/m,
//! ω += ½dt T/I.
//!
//! Forces, deterministic at any thread count and with action = reaction exactly:
//! 1. pair pass (parallel over pairs): each pair's force and torques are computed
//!    once into the pair's own output slot;
//! 2. gather pass (parallel over particles): each particle sums its pair slots in the
//!    fixed CSR order (+F as i, −F as j), adds its wall contacts (in wall order) and
//!    gravity, then takes the second half kick.
//!
//! No allocation in the time loop once the buffers have grown (rebuilds reuse them).

use super::clump::Bodies;
use super::contact::{ContactGeom, ContactHistory, ContactLaw};
pub use super::diagnostics::BlowUp;
use super::diagnostics::{self, Energy};
use super::hertz;
use super::jkr;
use super::material::InteractionTable;
use super::neighbour::{CellGrid, PairList, PairOut};
use super::params::SimParams;
use super::particles::{Particles, FREE};
use super::timestep;
use super::walls::Wall;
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
    slot_of_id: Vec<u32>,
    pairs: PairList,
    grid: CellGrid,
    scratch: Particles,
    nw1: usize,
    wall_hist: Vec<ContactHistory>,
    wall_out: Vec<PairOut>,
    wall_scratch_h: Vec<ContactHistory>,
    wall_scratch_o: Vec<PairOut>,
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
            slot_of_id: Vec::with_capacity(n),
            pairs: PairList::default(),
            grid: CellGrid::default(),
            scratch: Particles::default(),
            nw1,
            wall_hist: vec![ContactHistory::default(); n * nw1],
            wall_out: vec![PairOut::default(); n * nw1],
            wall_scratch_h: Vec::with_capacity(n * nw1),
            wall_scratch_o: Vec::with_capacity(n * nw1),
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
        self.particles.reorder(&order, &mut self.scratch);
        // Permute per-(particle, wall) history.
        let nw1 = self.nw1;
        self.wall_scratch_h.clear();
        self.wall_scratch_o.clear();
        for &o in &order {
            let o = o as usize;
            self.wall_scratch_h.extend_from_slice(&self.wall_hist[o * nw1..(o + 1) * nw1]);
            self.wall_scratch_o.extend_from_slice(&self.wall_out[o * nw1..(o + 1) * nw1]);
        }
        std::mem::swap(&mut self.wall_hist, &mut self.wall_scratch_h);
        std::mem::swap(&mut self.wall_out, &mut self.wall_scratch_o);
        self.grid.order = order;
        self.slot_of_id.clear();
        self.slot_of_id.resize(self.particles.len(), 0);
        for (s, &id) in self.particles.id.iter().enumerate() {
            self.slot_of_id[id as usize] = s as u32;
        }
        // Cells now hold contiguous slots; the grid's cell_start is valid for the sorted store.
        let p = &self.particles;
        self.pairs.build(&self.grid, &p.pos, &p.radius, &p.id, &p.body, margin);
        self.x_build.clear();
        self.x_build.extend_from_slice(&self.particles.pos);
        self.timings.neighbour += t0.elapsed();
    }

    /// Pair pass and gather pass; with `kick`, the second half kick too.
    fn compute_forces(&mut self, kick: bool) {
        let t0 = Instant::now();
        let law = self.law;
        let table = &self.table;
        let p = &self.particles;
        let PairList { pi, pj, hist, out, .. } = &mut self.pairs;
        let (pi, pj) = (&*pi, &*pj);
        hist.par_iter_mut().zip(out.par_iter_mut()).enumerate().with_min_len(256).for_each(|(k, (h, o))| {
            let (i, j) = (pi[k] as usize, pj[k] as usize);
            let d = p.pos[i] - p.pos[j];
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let dist2 = d.norm_squared();
            let sum_r = ri + rj;
            if !h.bonded && dist2 >= sum_r * sum_r {
                o.active = false;
                return;
            }
            let dist = dist2.sqrt();
            let delta = sum_r - dist;
            let nrm = d / dist;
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
                inertia_roll: 1.0 / (1.0 / (p.inertia[i] + mi * ri * ri) + 1.0 / (p.inertia[j] + mj * rj * rj)),
            };
            let props = table.get(p.material[i] as usize, p.material[j] as usize);
            match law.evaluate(props, &geom, &v_rel, &w_rel, h) {
                Some(cf) => {
                    let nxft = nrm.cross(&cf.ft);
                    *o = PairOut {
                        force: cf.force,
                        torque_i: -nxft * arm_i + cf.roll_torque,
                        torque_j: -nxft * arm_j - cf.roll_torque,
                        delta,
                        fn_signed: cf.fn_signed,
                        ft: cf.ft.norm(),
                        active: true,
                    };
                }
                None => o.active = false,
            }
        });
        let t1 = Instant::now();
        self.timings.pairs += t1 - t0;

        // Gather pass.
        let step_next = self.step + 1;
        let walls = &self.walls;
        let nw1 = self.nw1;
        let reach = self.reach;
        let g = self.params.gravity;
        let half_dt = 0.5 * self.params.dt;
        let out = &self.pairs.out;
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
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(128)
            .for_each(|(i, (f, t, v, w, wh, wo))| {
                let free = body[i] == FREE;
                let mut fi = if free { g * mass[i] } else { V3::zeros() };
                let mut ti = V3::zeros();
                for &e in &entries[offsets[i] as usize..offsets[i + 1] as usize] {
                    let o = &out[(e >> 1) as usize];
                    if !o.active {
                        continue;
                    }
                    if e & 1 == 0 {
                        fi += o.force;
                        ti += o.torque_i;
                    } else {
                        fi -= o.force;
                        ti += o.torque_j;
                    }
                }
                let (x, r, m) = (&pos[i], radius[i], mass[i]);
                for (k, wall) in walls.iter().enumerate() {
                    let (h, o) = (&mut wh[k], &mut wo[k]);
                    // Touch the history slots only when they hold something (memory traffic).
                    let contact = if wall.active(step_next) { wall.overlap(x, r, reach) } else { None };
                    let Some((delta, nrm)) = contact else {
                        if o.active {
                            o.active = false;
                        }
                        if h.bonded {
                            h.reset();
                        }
                        continue;
                    };
                    o.active = false;
                    let arm = r - delta;
                    let v_rel = *v - (*w * arm).cross(&nrm);
                    let geom = ContactGeom { n: nrm, delta, r_eff: r, m_eff: m, inertia_roll: inertia[i] + m * r * r };
                    let props = table.get(material[i] as usize, wall.material as usize);
                    if let Some(cf) = law.evaluate(props, &geom, &v_rel, w, h) {
                        let tw = -nrm.cross(&cf.ft) * arm + cf.roll_torque;
                        fi += cf.force;
                        ti += tw;
                        *o = PairOut {
                            force: cf.force,
                            torque_i: tw,
                            torque_j: V3::zeros(),
                            delta,
                            fn_signed: cf.fn_signed,
                            ft: cf.ft.norm(),
                            active: true,
                        };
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
        let mut add = |props: &super::InteractionProps, r_eff: f64, o: &PairOut, h: &ContactHistory| {
            if o.active && props.coeff.surface_energy == 0.0 && o.delta > 0.0 {
                en += hertz::elastic_energy(props.e_star, r_eff, o.delta);
                let kt = 8.0 * props.g_star * (r_eff * o.delta).sqrt();
                et += 0.5 * kt * h.xi.norm_squared();
            }
        };
        for k in 0..self.pairs.pi.len() {
            let (i, j) = (self.pairs.pi[k] as usize, self.pairs.pj[k] as usize);
            let props = self.table.get(p.material[i] as usize, p.material[j] as usize);
            let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
            add(props, r_eff, &self.pairs.out[k], &self.pairs.hist[k]);
        }
        for i in 0..p.len() {
            for (k, wall) in self.walls.iter().enumerate() {
                let props = self.table.get(p.material[i] as usize, wall.material as usize);
                add(props, p.radius[i], &self.wall_out[i * self.nw1 + k], &self.wall_hist[i * self.nw1 + k]);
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
