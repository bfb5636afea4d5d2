//! Diagnostics: energies and momenta summed deterministically (fixed chunks of
//! particles summed in parallel, the chunk sums combined in a fixed order), and
//! the blow-up error type.

use super::particles::Particles;
use super::V3;
use rayon::prelude::*;

/// Chunk length of deterministic sums.
const CHUNK: usize = 1024;

/// Sum `f(i)` over `0..n` bit-identically at any thread count.
pub fn det_sum<T, F>(n: usize, zero: T, f: F) -> T
where
    T: Copy + Send + Sync + std::ops::Add<Output = T>,
    F: Fn(usize) -> T + Sync,
{
    let nchunks = n.div_ceil(CHUNK);
    let chunk_sum = |c: usize| {
        let mut s = zero;
        for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
            s = s + f(i);
        }
        s
    };
    if super::par::serial() {
        // The same chunk sums combined in the same order: the same bits.
        return (0..nchunks).map(chunk_sum).fold(zero, |a, b| a + b);
    }
    let partial: Vec<T> = (0..nchunks).into_par_iter().map(chunk_sum).collect();
    partial.into_iter().fold(zero, |a, b| a + b)
}

/// Energy budget of a system, J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// Translational kinetic energy Σ ½mv².
    pub kinetic_translational: f64,
    /// Rotational kinetic energy Σ ½Iω².
    pub kinetic_rotational: f64,
    /// Gravitational potential energy −Σ m g·x (zero at the origin).
    pub gravitational: f64,
    /// Elastic energy of Hertz normal springs, Σ (8/15)E*√R* δ^{5/2} (non-adhesive contacts).
    pub elastic_normal: f64,
    /// Elastic energy of the tangential springs, Σ ½ k_t |ξ|² (k_t at the current overlap).
    pub elastic_tangential: f64,
}

impl Energy {
    /// Sum of all terms.
    pub fn total(&self) -> f64 {
        self.kinetic_translational
            + self.kinetic_rotational
            + self.gravitational
            + self.elastic_normal
            + self.elastic_tangential
    }
}

/// Kinetic energies (translational, rotational), J.
pub fn kinetic_energy(p: &Particles) -> (f64, f64) {
    let t = det_sum(p.len(), 0.0, |i| 0.5 * p.mass[i] * p.vel[i].norm_squared());
    let r = det_sum(p.len(), 0.0, |i| 0.5 * p.inertia[i] * p.omega[i].norm_squared());
    (t, r)
}

/// Total linear momentum Σ m v, kg m/s.
pub fn momentum(p: &Particles) -> V3 {
    det_sum(p.len(), V3::zeros(), |i| p.vel[i] * p.mass[i])
}

/// Total angular momentum about the origin Σ (x × m v + I ω), kg m²/s.
pub fn angular_momentum(p: &Particles) -> V3 {
    det_sum(p.len(), V3::zeros(), |i| p.pos[i].cross(&(p.vel[i] * p.mass[i])) + p.omega[i] * p.inertia[i])
}

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlowUp {
    /// A position, velocity or angular velocity is NaN or infinite.
    #[error("blow-up at step {step}: particle {id} has non-finite {quantity} ({value})")]
    NonFinite {
        /// Step at which it was detected.
        step: u64,
        /// Permanent particle id.
        id: u32,
        /// Which quantity.
        quantity: &'static str,
        /// Its value (first component found non-finite).
        value: f64,
    },
    /// A particle moves faster than the energy budget allows (energy blow-up).
    #[error("energy blow-up at step {step}: particle {id} has speed {speed:.6e} m/s, above the limit {limit:.6e} m/s (time step too large?)")]
    Speed {
        /// Step at which it was detected.
        step: u64,
        /// Permanent particle id.
        id: u32,
        /// Its speed, m/s.
        speed: f64,
        /// The limit, m/s.
        limit: f64,
    },
    /// The total energy grew beyond its initial value plus the allowed margin (an energy
    /// blow-up too slow for the speed test; see [`super::World::set_energy_growth_limit`]).
    #[error("energy blow-up at step {step}: total energy {energy:.6e} J exceeds the initial {initial:.6e} J by more than {allowed:.6e} J; fastest particle {id} (time step too large?)")]
    EnergyGrowth {
        /// Step at which it was detected.
        step: u64,
        /// Permanent id of the fastest particle (lowest id among equals).
        id: u32,
        /// Total energy now, J.
        energy: f64,
        /// Total energy at the reference (start, or the last change of gravity), J.
        initial: f64,
        /// Allowed growth, J.
        allowed: f64,
    },
    /// The time step exceeds the stable limit.
    #[error("time step {dt:.6e} s exceeds the stable limit {limit:.6e} s ({fraction} × the smallest Rayleigh time {t_rayleigh:.6e} s)")]
    TimeStep {
        /// The requested dt, s.
        dt: f64,
        /// The limit, s.
        limit: f64,
        /// The fraction of T_R allowed.
        fraction: f64,
        /// The smallest Rayleigh time, s.
        t_rayleigh: f64,
    },
}
