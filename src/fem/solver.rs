//! Explicit central-difference (velocity-Verlet form) dynamics of the
//! axisymmetric ball–plate model: one-point 4-node quads with
//! Flanagan–Belytschko stiffness hourglass control, row-sum lumped mass,
//! node-to-surface penalty contact and energy bookkeeping.
//!
//! Kinematics are geometrically linear (strains from the reference
//! configuration): peak strains at 2 m/s stay at a few per cent, and linear
//! kinematics are exactly what Hertz theory assumes. Contact is evaluated on the
//! current (deformed) positions. All per-element and per-node quantities are per
//! radian; forces and energies are multiplied by 2π when reported.

use super::material::{Material, StressUpdate};
use super::mesh::{Body, Mesh};
use std::f64::consts::PI;

/// Every numeric knob of the solver, with defaults and units.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverParams {
    /// Simulated time (s); the run may stop earlier once the ball has left the plate.
    pub end_time: f64,
    /// Time step as a fraction of the critical (CFL + penalty) step (default 0.6).
    pub cfl_safety: f64,
    /// A user-forced time step (s); above the critical step it is an error.
    pub dt: Option<f64>,
    /// Flanagan–Belytschko hourglass stiffness coefficient κ (default 0.05).
    pub hourglass: f64,
    /// Penalty stiffness per unit contact area, in units of M_min / element_size
    /// (M the P-wave modulus of the softer body; default 2).
    pub penalty_scale: f64,
    /// Gravitational acceleration acting on the ball towards the plate (m/s², default 0).
    pub gravity: f64,
    /// Stop once the contact has ended and 10 % of its duration has passed (default true).
    pub stop_after_separation: bool,
    /// Approximate number of rows of the time history (default 2000).
    pub history_samples: usize,
    /// Skip the time-step check (only to demonstrate blow-up detection in tests).
    pub allow_unstable_dt: bool,
}

impl Default for SolverParams {
    fn default() -> Self {
        Self {
            end_time: 4e-5,
            cfl_safety: 0.6,
            dt: None,
            hourglass: 0.05,
            penalty_scale: 2.0,
            gravity: 0.0,
            stop_after_separation: true,
            history_samples: 2000,
            allow_unstable_dt: false,
        }
    }
}

/// The physical problem: mesh, materials, impact speed.
#[derive(Debug, Clone)]
pub struct ImpactProblem {
    /// The mesh (ball and optional plate).
    pub mesh: Mesh,
    /// Ball material.
    pub ball: Material,
    /// Plate material; `None` for a rigid flat at z = 0.
    pub plate: Option<Material>,
    /// Impact speed towards the plate (m/s).
    pub velocity: f64,
    /// Element edge at the contact (m), the length scale of the penalty.
    pub element_size: f64,
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FemError {
    /// The forced time step exceeds the stable one.
    #[error("time step {dt:.3e} s exceeds the critical step {dt_crit:.3e} s (element CFL and penalty limit); use dt <= {dt_crit:.3e} or remove dt to use cfl_safety x critical")]
    UnstableTimeStep {
        /// Requested step (s).
        dt: f64,
        /// Critical step (s).
        dt_crit: f64,
    },
    /// The total energy grew or became NaN: the integration is unstable.
    #[error(
        "integration blew up at step {step} (t = {time:.3e} s): total energy {energy:.3e} J vs initial {initial:.3e} J"
    )]
    BlowUp {
        /// Step index.
        step: usize,
        /// Simulated time (s).
        time: f64,
        /// Total energy at that step (J).
        energy: f64,
        /// Initial kinetic energy (J).
        initial: f64,
    },
}

/// One row of the time history.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct HistoryRow {
    /// Time (s).
    pub time: f64,
    /// Ball centre-of-mass velocity, positive towards the plate (m/s).
    pub ball_velocity: f64,
    /// Total contact force on the ball (N).
    pub contact_force: f64,
    /// Kinetic energy of everything (J).
    pub kinetic: f64,
    /// Elastic strain energy (J).
    pub elastic: f64,
    /// Plastic work dissipated so far (J).
    pub plastic: f64,
    /// Energy stored in the contact penalty springs (J).
    pub contact: f64,
    /// Energy stored in hourglass springs (J).
    pub hourglass: f64,
    /// Work done by gravity so far (J).
    pub gravity_work: f64,
    /// `kinetic + elastic + plastic + contact + hourglass − gravity_work` (J).
    pub total: f64,
}

/// A deformed configuration for figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// What moment it is (`initial`, `max_compression`, `rebound`).
    pub label: String,
    /// Time (s).
    pub time: f64,
    /// Current node positions (m).
    pub positions: Vec<[f64; 2]>,
    /// Equivalent plastic strain per element.
    pub plastic_strain: Vec<f64>,
}

/// Everything a run measured.
#[derive(Debug, Clone)]
pub struct ImpactResult {
    /// Time history (about `history_samples` rows).
    pub history: Vec<HistoryRow>,
    /// Approach speed (m/s).
    pub v_app: f64,
    /// Rebound speed of the centre of mass away from the plate at the end (m/s).
    pub v_off: f64,
    /// Coefficient of restitution v_off / v_app (Eq. 22).
    pub e: f64,
    /// Duration of the contact episode containing the peak force (s).
    pub contact_duration: f64,
    /// Peak total contact force (N).
    pub max_contact_force: f64,
    /// Whether the ball had left the plate when the run stopped.
    pub separated: bool,
    /// Time step used (s).
    pub dt: f64,
    /// Critical time step (s).
    pub dt_critical: f64,
    /// Steps taken.
    pub steps: usize,
    /// Largest |total − initial| / initial over the run.
    pub max_energy_error: f64,
    /// Initial kinetic energy (J).
    pub initial_energy: f64,
    /// Ball translational kinetic energy ½ M v_cm² at the end (J).
    pub final_translational: f64,
    /// Ball vibration energy at the end: kinetic about the centre of mass + strain + hourglass (J).
    pub final_ball_vibration: f64,
    /// Plate kinetic + strain + hourglass energy at the end (waves left in the plate, J).
    pub final_plate_energy: f64,
    /// Largest equivalent plastic strain.
    pub max_plastic_strain: f64,
    /// Snapshots: initial, maximum compression, rebound (end).
    pub snapshots: Vec<Snapshot>,
    /// Element count.
    pub n_elements: usize,
    /// Node count.
    pub n_nodes: usize,
}

#[derive(Clone, Copy)]
struct Elem {
    n: [usize; 4],
    br: [f64; 4],
    bz: [f64; 4],
    gam: [f64; 4],
    inv4rc: f64,
    vol: f64,
    khg: f64,
    mat: usize,
}

struct Slave {
    node: usize,
    k: f64,
}

/// Critical time step and the element/penalty data, shared by `simulate` and `critical_dt`.
struct Setup {
    elems: Vec<Elem>,
    mass: Vec<f64>,
    slaves: Vec<Slave>,
    dt_crit: f64,
}

fn setup(p: &ImpactProblem, sp: &SolverParams) -> Setup {
    let mesh = &p.mesh;
    let mats: Vec<&Material> = std::iter::once(&p.ball).chain(p.plate.iter()).collect();
    let mut mass = vec![0.0; mesh.nodes.len()];
    let mut elems = Vec::with_capacity(mesh.elems.len());
    let mut dt_e = f64::INFINITY;
    let g = 1.0 / 3f64.sqrt();
    for (ei, q) in mesh.elems.iter().enumerate() {
        let x: Vec<[f64; 2]> = q.iter().map(|&i| mesh.nodes[i]).collect();
        let mat = if mesh.elem_body[ei] == Body::Ball { 0 } else { 1 };
        let m = mats[mat];
        let a2 = (x[2][0] - x[0][0]) * (x[3][1] - x[1][1]) + (x[1][0] - x[3][0]) * (x[2][1] - x[0][1]);
        let area = 0.5 * a2;
        let br =
            [(x[1][1] - x[3][1]) / a2, (x[2][1] - x[0][1]) / a2, (x[3][1] - x[1][1]) / a2, (x[0][1] - x[2][1]) / a2];
        let bz =
            [(x[3][0] - x[1][0]) / a2, (x[0][0] - x[2][0]) / a2, (x[1][0] - x[3][0]) / a2, (x[2][0] - x[0][0]) / a2];
        let rc = 0.25 * (x[0][0] + x[1][0] + x[2][0] + x[3][0]);
        let vol = area * rc;
        let gm = [1.0, -1.0, 1.0, -1.0];
        let gr: f64 = (0..4).map(|i| gm[i] * x[i][0]).sum();
        let gz: f64 = (0..4).map(|i| gm[i] * x[i][1]).sum();
        let mut gam = [0.0; 4];
        for i in 0..4 {
            gam[i] = gm[i] - gr * br[i] - gz * bz[i];
        }
        let bb: f64 = (0..4).map(|i| br[i] * br[i] + bz[i] * bz[i]).sum();
        let khg = sp.hourglass * m.p_wave_modulus() * vol * bb / 4.0;
        // characteristic length: area / longest side
        let mut lmax = 0.0_f64;
        for i in 0..4 {
            let j = (i + 1) % 4;
            lmax = lmax.max(((x[j][0] - x[i][0]).powi(2) + (x[j][1] - x[i][1]).powi(2)).sqrt());
        }
        dt_e = dt_e.min(area / lmax / m.wave_speed());
        // row-sum lumped mass with 2x2 Gauss: m_i = ρ ∫ N_i r dA
        let nat = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        for gp in [[-g, -g], [g, -g], [g, g], [-g, g]] {
            let nn: Vec<f64> = (0..4).map(|i| 0.25 * (1.0 + gp[0] * nat[i][0]) * (1.0 + gp[1] * nat[i][1])).collect();
            let (mut dr_dx, mut dr_de, mut dz_dx, mut dz_de) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..4 {
                let dnx = 0.25 * nat[i][0] * (1.0 + gp[1] * nat[i][1]);
                let dne = 0.25 * nat[i][1] * (1.0 + gp[0] * nat[i][0]);
                dr_dx += dnx * x[i][0];
                dr_de += dne * x[i][0];
                dz_dx += dnx * x[i][1];
                dz_de += dne * x[i][1];
            }
            let det = dr_dx * dz_de - dr_de * dz_dx;
            let r: f64 = (0..4).map(|i| nn[i] * x[i][0]).sum();
            for i in 0..4 {
                mass[q[i]] += m.density * nn[i] * r * det;
            }
        }
        elems.push(Elem { n: *q, br, bz, gam, inv4rc: 0.25 / rc, vol, khg, mat });
    }
    // penalty stiffness per slave node: α M_min A_trib / h, A_trib = ∫ N_i r ds
    let m_min = mats.iter().map(|m| m.p_wave_modulus()).fold(f64::INFINITY, f64::min);
    let s = &mesh.ball_surface;
    let mut trib = vec![0.0; s.len()];
    for k in 0..s.len().saturating_sub(1) {
        let (a, b) = (mesh.nodes[s[k]], mesh.nodes[s[k + 1]]);
        let l = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        trib[k] += l * (2.0 * a[0] + b[0]) / 6.0;
        trib[k + 1] += l * (a[0] + 2.0 * b[0]) / 6.0;
    }
    let mut slaves = Vec::with_capacity(s.len());
    let mut dt_crit = dt_e;
    let top = &mesh.plate_top;
    for (k, &node) in s.iter().enumerate() {
        let kp = sp.penalty_scale * m_min * trib[k] / p.element_size;
        // the stiffest nodes: element frequency plus the penalty spring, on the
        // slave and on the master nodes next to it (reference positions)
        let mut m = mass[node];
        if !top.is_empty() {
            let r = mesh.nodes[node][0];
            let j = top.partition_point(|&i| mesh.nodes[i][0] <= r).clamp(1, top.len() - 1);
            m = m.min(mass[top[j - 1]].max(mass[top[j]]));
        }
        let w2 = (2.0 / dt_e).powi(2) + kp / m;
        dt_crit = dt_crit.min(2.0 / w2.sqrt());
        slaves.push(Slave { node, k: kp });
    }
    Setup { elems, mass, slaves, dt_crit }
}

/// Critical time step (s) of `problem` under `params` (element CFL limit
/// `area/longest side / c`, reduced for the penalty springs).
pub fn critical_dt(problem: &ImpactProblem, params: &SolverParams) -> f64 {
    setup(problem, params).dt_crit
}

/// Run the drop test. `progress(done, total)` is called about a hundred times.
pub fn simulate(
    p: &ImpactProblem,
    sp: &SolverParams,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<ImpactResult, FemError> {
    let mesh = &p.mesh;
    let Setup { elems, mass, slaves, dt_crit } = setup(p, sp);
    let dt = match sp.dt {
        Some(dt) => {
            if dt > dt_crit && !sp.allow_unstable_dt {
                return Err(FemError::UnstableTimeStep { dt, dt_crit });
            }
            dt
        }
        None => sp.cfl_safety * dt_crit,
    };
    let nn = mesh.nodes.len();
    let nsteps = (sp.end_time / dt).ceil() as usize;
    let every = (nsteps / sp.history_samples.max(1)).max(1);
    let upd: Vec<StressUpdate> = std::iter::once(&p.ball).chain(p.plate.iter()).map(|m| m.update_constants()).collect();
    let mats: Vec<&Material> = std::iter::once(&p.ball).chain(p.plate.iter()).collect();

    let mut fix_r = vec![false; nn];
    let mut fix_z = vec![false; nn];
    for &i in &mesh.axis {
        fix_r[i] = true;
    }
    for &i in &mesh.plate_bottom {
        fix_z[i] = true;
    }
    let is_ball: Vec<bool> = mesh.node_body.iter().map(|b| *b == Body::Ball).collect();
    let ball_mass: f64 = (0..nn).filter(|&i| is_ball[i]).map(|i| mass[i]).sum();

    let mut u = vec![[0.0f64; 2]; nn];
    let mut v = vec![[0.0f64; 2]; nn];
    let mut a = vec![[0.0f64; 2]; nn];
    let mut f = vec![[0.0f64; 2]; nn];
    let mut du = vec![[0.0f64; 2]; nn];
    for i in 0..nn {
        if is_ball[i] {
            v[i][1] = -p.velocity;
        }
    }
    let ne = elems.len();
    let mut stress = vec![[0.0f64; 4]; ne];
    let mut epsp = vec![0.0f64; ne];
    let two_pi = 2.0 * PI;
    let initial = 0.5 * ball_mass * p.velocity * p.velocity * two_pi;

    let mut history = Vec::with_capacity(nsteps / every + 2);
    let mut snapshots = vec![Snapshot {
        label: "initial".into(),
        time: 0.0,
        positions: mesh.nodes.clone(),
        plastic_strain: epsp.clone(),
    }];
    let mut plastic = 0.0;
    let mut gravity_work = 0.0;
    let mut max_err = 0.0_f64;
    let mut fmax = 0.0_f64;
    let mut t_fmax = 0.0;
    // contact intervals (t_on, t_off)
    let mut intervals: Vec<(f64, f64)> = Vec::new();
    let mut in_contact = false;
    let mut compressed = false;
    let mut separated = false;
    let mut steps = 0;
    let first = HistoryRow {
        time: 0.0,
        ball_velocity: p.velocity,
        contact_force: 0.0,
        kinetic: initial,
        elastic: 0.0,
        plastic: 0.0,
        contact: 0.0,
        hourglass: 0.0,
        gravity_work: 0.0,
        total: initial,
    };
    history.push(first);
    let report_every = (nsteps / 100).max(1);
    let master = &mesh.plate_top;

    for step in 1..=nsteps {
        let t = step as f64 * dt;
        for i in 0..nn {
            v[i][0] += 0.5 * dt * a[i][0];
            v[i][1] += 0.5 * dt * a[i][1];
            du[i] = [dt * v[i][0], dt * v[i][1]];
            u[i][0] += du[i][0];
            u[i][1] += du[i][1];
            f[i] = [0.0, 0.0];
        }
        let mut e_el = [0.0f64; 2];
        let mut e_hg = [0.0f64; 2];
        for (ei, el) in elems.iter().enumerate() {
            let mut de = [0.0; 4];
            let (mut qr, mut qz) = (0.0, 0.0);
            let mut ur_sum = 0.0;
            for k in 0..4 {
                let d = du[el.n[k]];
                de[0] += el.br[k] * d[0];
                de[1] += el.bz[k] * d[1];
                ur_sum += d[0];
                de[3] += el.bz[k] * d[0] + el.br[k] * d[1];
                let uk = u[el.n[k]];
                qr += el.gam[k] * uk[0];
                qz += el.gam[k] * uk[1];
            }
            de[2] = ur_sum * el.inv4rc;
            let s = &mut stress[ei];
            plastic += upd[el.mat].update(s, &mut epsp[ei], &de) * el.vol;
            e_el[el.mat] += mats[el.mat].elastic_energy_density(s) * el.vol;
            e_hg[el.mat] += 0.5 * el.khg * (qr * qr + qz * qz);
            let hoop = s[2] * el.inv4rc;
            for k in 0..4 {
                let fr = el.vol * (s[0] * el.br[k] + hoop + s[3] * el.bz[k]) + el.khg * el.gam[k] * qr;
                let fz = el.vol * (s[1] * el.bz[k] + s[3] * el.br[k]) + el.khg * el.gam[k] * qz;
                let n = el.n[k];
                f[n][0] -= fr;
                f[n][1] -= fz;
            }
        }
        // contact
        let mut fc = 0.0;
        let mut e_c = 0.0;
        for sl in &slaves {
            let n = sl.node;
            let x = [mesh.nodes[n][0] + u[n][0], mesh.nodes[n][1] + u[n][1]];
            if master.is_empty() {
                if x[1] < 0.0 {
                    let fz = -sl.k * x[1];
                    f[n][1] += fz;
                    fc += fz;
                    e_c += 0.5 * sl.k * x[1] * x[1];
                }
                continue;
            }
            let pos = |i: usize| [mesh.nodes[i][0] + u[i][0], mesh.nodes[i][1] + u[i][1]];
            let j = master.partition_point(|&m| pos(m)[0] <= x[0]);
            let j = j.clamp(1, master.len() - 1);
            let (ia, ib) = (master[j - 1], master[j]);
            let (pa, pb) = (pos(ia), pos(ib));
            let t = [pb[0] - pa[0], pb[1] - pa[1]];
            let len = (t[0] * t[0] + t[1] * t[1]).sqrt();
            let tau = [t[0] / len, t[1] / len];
            let nrm = [-tau[1], tau[0]];
            let d = [x[0] - pa[0], x[1] - pa[1]];
            let gap = d[0] * nrm[0] + d[1] * nrm[1];
            if gap < 0.0 {
                let xi = ((d[0] * tau[0] + d[1] * tau[1]) / len).clamp(0.0, 1.0);
                let fm = -sl.k * gap;
                let fv = [fm * nrm[0], fm * nrm[1]];
                f[n][0] += fv[0];
                f[n][1] += fv[1];
                f[ia][0] -= (1.0 - xi) * fv[0];
                f[ia][1] -= (1.0 - xi) * fv[1];
                f[ib][0] -= xi * fv[0];
                f[ib][1] -= xi * fv[1];
                fc += fv[1];
                e_c += 0.5 * sl.k * gap * gap;
            }
        }
        if sp.gravity != 0.0 {
            for i in 0..nn {
                if is_ball[i] {
                    f[i][1] -= mass[i] * sp.gravity;
                    gravity_work += -mass[i] * sp.gravity * du[i][1];
                }
            }
        }
        let mut p_ball = 0.0;
        for i in 0..nn {
            a[i] = [f[i][0] / mass[i], f[i][1] / mass[i]];
            if fix_r[i] {
                a[i][0] = 0.0;
                v[i][0] = 0.0;
            }
            if fix_z[i] {
                a[i][1] = 0.0;
                v[i][1] = 0.0;
            }
            v[i][0] += 0.5 * dt * a[i][0];
            v[i][1] += 0.5 * dt * a[i][1];
            if is_ball[i] {
                p_ball += mass[i] * v[i][1];
            }
        }
        steps = step;
        let vcm = -p_ball / ball_mass;
        let force = fc * two_pi;
        if force > 0.0 && !in_contact {
            intervals.push((t - dt, t));
            in_contact = true;
        }
        if force > 0.0 {
            intervals.last_mut().unwrap().1 = t;
        } else {
            in_contact = false;
        }
        if force > fmax {
            fmax = force;
            t_fmax = t;
        }
        if !compressed && vcm <= 0.0 {
            compressed = true;
            snapshots.push(snapshot("max_compression", t, mesh, &u, &epsp));
        }
        let record = step % every == 0 || step == nsteps;
        let t_last_on = intervals.last().map(|x| x.1).unwrap_or(0.0);
        let t_first_on = intervals.first().map(|x| x.0).unwrap_or(0.0);
        let done =
            compressed && !in_contact && vcm < 0.0 && t - t_last_on > 0.1 * (t_last_on - t_first_on).max(20.0 * dt);
        if record || (done && sp.stop_after_separation) {
            let mut kin = [0.0f64; 2];
            for i in 0..nn {
                let b = if is_ball[i] { 0 } else { 1 };
                kin[b] += 0.5 * mass[i] * (v[i][0] * v[i][0] + v[i][1] * v[i][1]);
            }
            let kinetic = (kin[0] + kin[1]) * two_pi;
            let elastic = (e_el[0] + e_el[1]) * two_pi;
            let hourglass = (e_hg[0] + e_hg[1]) * two_pi;
            let row = HistoryRow {
                time: t,
                ball_velocity: vcm,
                contact_force: force,
                kinetic,
                elastic,
                plastic: plastic * two_pi,
                contact: e_c * two_pi,
                hourglass,
                gravity_work: gravity_work * two_pi,
                total: kinetic + elastic + plastic * two_pi + e_c * two_pi + hourglass - gravity_work * two_pi,
            };
            let err = (row.total - initial).abs() / initial;
            if !row.total.is_finite() || err > 0.5 {
                return Err(FemError::BlowUp { step, time: t, energy: row.total, initial });
            }
            max_err = max_err.max(err);
            history.push(row);
        }
        if step % report_every == 0 {
            progress(step, nsteps);
        }
        if done {
            separated = true;
            if sp.stop_after_separation {
                break;
            }
        }
    }
    progress(nsteps, nsteps);
    // final energy split
    let two_pi = 2.0 * PI;
    let mut kin_ball = 0.0;
    let mut kin_plate = 0.0;
    let mut pz = 0.0;
    for i in 0..nn {
        let k = 0.5 * mass[i] * (v[i][0] * v[i][0] + v[i][1] * v[i][1]);
        if is_ball[i] {
            kin_ball += k;
            pz += mass[i] * v[i][1];
        } else {
            kin_plate += k;
        }
    }
    let vcm = pz / ball_mass;
    let mut strain = [0.0f64; 2];
    for (ei, el) in elems.iter().enumerate() {
        strain[el.mat] += mats[el.mat].elastic_energy_density(&stress[ei]) * el.vol;
        let (mut qr, mut qz) = (0.0, 0.0);
        for k in 0..4 {
            qr += el.gam[k] * u[el.n[k]][0];
            qz += el.gam[k] * u[el.n[k]][1];
        }
        strain[el.mat] += 0.5 * el.khg * (qr * qr + qz * qz);
    }
    let translational = 0.5 * ball_mass * vcm * vcm * two_pi;
    let t_end = steps as f64 * dt;
    snapshots.push(snapshot("rebound", t_end, mesh, &u, &epsp));
    let v_off = vcm; // positive = away from the plate (+z)
    let contact_duration = contact_episode(&intervals, t_fmax);
    Ok(ImpactResult {
        history,
        v_app: p.velocity,
        v_off,
        e: v_off / p.velocity,
        contact_duration,
        max_contact_force: fmax,
        separated,
        dt,
        dt_critical: dt_crit,
        steps,
        max_energy_error: max_err,
        initial_energy: initial,
        final_translational: translational,
        final_ball_vibration: (kin_ball + strain[0]) * two_pi - translational,
        final_plate_energy: (kin_plate + strain[1]) * two_pi,
        max_plastic_strain: epsp.iter().cloned().fold(0.0, f64::max),
        snapshots,
        n_elements: ne,
        n_nodes: nn,
    })
}

fn snapshot(label: &str, t: f64, mesh: &Mesh, u: &[[f64; 2]], epsp: &[f64]) -> Snapshot {
    Snapshot {
        label: label.into(),
        time: t,
        positions: mesh.nodes.iter().zip(u).map(|(x, d)| [x[0] + d[0], x[1] + d[1]]).collect(),
        plastic_strain: epsp.to_vec(),
    }
}

/// Duration of the contact episode containing `t_peak`: intervals of positive
/// force separated by gaps shorter than 5 % of the episode are merged.
fn contact_episode(intervals: &[(f64, f64)], t_peak: f64) -> f64 {
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for &(a, b) in intervals {
        if let Some(m) = merged.last_mut() {
            if a - m.1 < 0.05 * (m.1 - m.0) {
                m.1 = b;
                continue;
            }
        }
        merged.push((a, b));
    }
    merged.iter().find(|(a, b)| *a <= t_peak && t_peak <= *b).map(|(a, b)| b - a).unwrap_or(0.0)
}
