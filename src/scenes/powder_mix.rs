//! The PEEK + carbon-fibre powder of the scenes, built from the psd stage's samples.
//!
//! - PEEK particles are spheres (the paper's §2.3: "the spherical particles are
//!   modeled"); diameters are drawn from the PEEK samples (volume-weighted
//!   Mastersizer fit, number samples) and multiplied by the coarse-graining factor k.
//! - CF particles are rigid multi-sphere fibres (Fig. 1c): a row of equal spheres of
//!   diameter d_f (the fibre diameter, a declared parameter: 7 µm is typical for milled
//!   CF, and the audit found that Eq. 21's Rayleigh time 6.4175e-9 s implies
//!   R_min = 3.5 µm, i.e. a 7 µm fibre, see docs/audit.md) whose end-to-end length is a
//!   CF sample length. Both d_f and the length are multiplied by k·m (m: the extra CF
//!   coarse-graining, so the aspect ratio L/d_f of every fibre is kept).
//! - The powder is mixed at a given CF **mass** fraction with the Table 1 densities:
//!   grains are drawn until each phase holds its share of the solid volume.
//! - Cut-offs: PEEK diameters outside [min, max] and CF lengths below the minimum are
//!   dropped from the sample before drawing (they bound the time step and count).

use super::contact_table::Phase;
use crate::dem::clump::Bodies;
use crate::dem::insertion::{place, Region};
use crate::dem::{Particles, V3};
use crate::error::{check_closed, check_non_negative, check_positive, FieldError, Validate};
use nalgebra::UnitQuaternion;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Every reduction applied to the real powder (all declared per profile).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixScaling {
    /// Coarse-graining factor k: every particle length is multiplied by k (dimensionless).
    pub coarse_graining: f64,
    /// Extra coarse-graining m of the CF fibres (diameter and length × k·m), ≥ 1.
    pub cf_extra_coarse_graining: f64,
    /// Real fibre diameter d_f, µm (7 µm: milled CF, and Eq. 21's implied R_min = 3.5 µm).
    pub cf_fibre_diameter_um: f64,
    /// CF lengths below this (real, µm) are dropped (size cut-off).
    pub cf_min_length_um: f64,
    /// At most this many spheres per fibre (a longer fibre gets a wider spacing, at most
    /// one sphere diameter; beyond that it is shortened).
    pub cf_max_spheres: usize,
    /// PEEK diameters below this (real, µm) are dropped.
    pub peek_min_diameter_um: f64,
    /// PEEK diameters above this (real, µm) are dropped.
    pub peek_max_diameter_um: f64,
}

impl Validate for MixScaling {
    fn validate(&self) -> Result<(), FieldError> {
        check_closed("coarse_graining", self.coarse_graining, 1.0, 1e4)?;
        check_closed("cf_extra_coarse_graining", self.cf_extra_coarse_graining, 1.0, 100.0)?;
        check_closed("cf_fibre_diameter_um", self.cf_fibre_diameter_um, 0.1, 100.0)?;
        check_non_negative("cf_min_length_um", self.cf_min_length_um)?;
        if self.cf_max_spheres == 0 || self.cf_max_spheres > 64 {
            return Err(FieldError::new("cf_max_spheres", format!("must be in [1, 64], got {}", self.cf_max_spheres)));
        }
        check_non_negative("peek_min_diameter_um", self.peek_min_diameter_um)?;
        check_positive("peek_max_diameter_um", self.peek_max_diameter_um)?;
        if self.peek_max_diameter_um <= self.peek_min_diameter_um {
            return Err(FieldError::new("peek_max_diameter_um", "must exceed peek_min_diameter_um"));
        }
        Ok(())
    }
}

/// The real powder: samples and composition.
#[derive(Debug, Clone, PartialEq)]
pub struct Powder {
    /// PEEK diameters, µm (psd stage, `peek_samples.csv`).
    pub peek_diameters_um: Vec<f64>,
    /// CF lengths, µm (psd stage, `cf_samples.csv`).
    pub cf_lengths_um: Vec<f64>,
    /// CF mass fraction w (0, 0.3, 0.5).
    pub cf_mass_fraction: f64,
    /// PEEK solid density, kg/m³ (Table 1).
    pub peek_density: f64,
    /// CF solid density, kg/m³ (Table 1).
    pub cf_density: f64,
}

/// One simulated grain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Grain {
    /// A PEEK sphere of radius `r` (m, scaled).
    Sphere {
        /// Radius, m.
        r: f64,
    },
    /// A CF fibre: `n` spheres of radius `r` (m) with centre spacing `s` (m).
    Fibre {
        /// Sphere radius, m.
        r: f64,
        /// Number of spheres.
        n: usize,
        /// Centre-to-centre spacing, m.
        s: f64,
    },
}

impl Grain {
    /// Radius of the smallest sphere about the grain's centre that contains it, m.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Grain::Sphere { r } => r,
            Grain::Fibre { r, n, s } => 0.5 * (n - 1) as f64 * s + r,
        }
    }

    /// Approximate solid volume (capsule for fibres: exact for touching-free rows up to
    /// the lens overlaps), m³. Used for the mass split only; clump masses come from
    /// the engine's mass properties.
    pub fn volume(&self) -> f64 {
        match *self {
            Grain::Sphere { r } => 4.0 / 3.0 * PI * r * r * r,
            Grain::Fibre { r, n, s } => PI * r * r * (n - 1) as f64 * s + 4.0 / 3.0 * PI * r * r * r,
        }
    }

    /// Phase of the grain.
    pub fn phase(&self) -> Phase {
        match self {
            Grain::Sphere { .. } => Phase::Peek,
            Grain::Fibre { .. } => Phase::Cf,
        }
    }
}

/// The scaled PEEK diameters (m) kept after the cut-offs.
pub fn peek_diameters(powder: &Powder, s: &MixScaling) -> Vec<f64> {
    powder
        .peek_diameters_um
        .iter()
        .filter(|&&d| d >= s.peek_min_diameter_um && d <= s.peek_max_diameter_um)
        .map(|d| d * 1e-6 * s.coarse_graining)
        .collect()
}

/// The simulated fibre for a real length `len_um`.
pub fn fibre(len_um: f64, s: &MixScaling) -> Grain {
    let scale = 1e-6 * s.coarse_graining * s.cf_extra_coarse_graining;
    let r = 0.5 * s.cf_fibre_diameter_um * scale;
    let len = (len_um * scale).max(2.0 * r);
    // Spacing at most r (half-overlapping spheres: a smooth fibre surface).
    let mut n = (((len - 2.0 * r) / r).ceil() as usize + 1).max(1);
    if n == 1 {
        return Grain::Fibre { r, n: 1, s: 0.0 };
    }
    n = n.min(s.cf_max_spheres);
    let spacing = if n > 1 { ((len - 2.0 * r) / (n - 1) as f64).min(2.0 * r) } else { 0.0 };
    if n == 1 || spacing <= 0.0 {
        Grain::Fibre { r, n: 1, s: 0.0 }
    } else {
        Grain::Fibre { r, n, s: spacing }
    }
}

/// The median of the scaled PEEK diameters, m (the length unit of the scenes).
pub fn peek_median_diameter(powder: &Powder, s: &MixScaling) -> f64 {
    let mut d = peek_diameters(powder, s);
    if d.is_empty() {
        return f64::NAN;
    }
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// Draw grains until the phases hold their mass shares of `solid_volume` (m³).
/// The order is PEEK first, then CF, each drawn uniformly with replacement.
pub fn draw_grains(powder: &Powder, s: &MixScaling, solid_volume: f64, seed: u64) -> anyhow::Result<Vec<Grain>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let w = powder.cf_mass_fraction.clamp(0.0, 1.0);
    let denom = (1.0 - w) / powder.peek_density + w / powder.cf_density;
    let mass = solid_volume / denom;
    let v_peek = (1.0 - w) * mass / powder.peek_density;
    let v_cf = w * mass / powder.cf_density;
    let peek = peek_diameters(powder, s);
    let cf: Vec<f64> = powder.cf_lengths_um.iter().cloned().filter(|&l| l >= s.cf_min_length_um).collect();
    let mut out = Vec::new();
    if v_peek > 0.0 {
        anyhow::ensure!(!peek.is_empty(), "no PEEK sample within the diameter cut-offs");
        let mut v = 0.0;
        while v < v_peek {
            let g = Grain::Sphere { r: 0.5 * peek[rng.random_range(0..peek.len())] };
            v += g.volume();
            out.push(g);
        }
    }
    if v_cf > 0.0 {
        anyhow::ensure!(!cf.is_empty(), "no CF sample above the length cut-off");
        let mut v = 0.0;
        while v < v_cf {
            let g = fibre(cf[rng.random_range(0..cf.len())], s);
            v += g.volume();
            out.push(g);
        }
    }
    Ok(out)
}

/// Where the grains went: ids of the PEEK spheres are the first `n_spheres`
/// particles, the fibres' members follow.
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// Free PEEK spheres placed.
    pub n_spheres: usize,
    /// CF clumps placed.
    pub n_fibres: usize,
    /// Total member spheres of the clumps.
    pub n_fibre_spheres: usize,
    /// Solid mass of PEEK, kg.
    pub peek_mass: f64,
    /// Solid mass of CF (clump masses), kg.
    pub cf_mass: f64,
}

/// Place `grains` at rest, without overlap of their bounding spheres, in `region`
/// (random sequential addition, seeded), with random fibre orientations, appending to
/// `particles` / `bodies`. `densities` = (PEEK, CF), kg/m³.
pub fn place_grains(
    grains: &[Grain],
    region: &Region,
    densities: (f64, f64),
    seed: u64,
    particles: &mut Particles,
    bodies: &mut Bodies,
) -> anyhow::Result<Placed> {
    place_grains_moving(grains, region, densities, seed, &[], V3::zeros(), particles, bodies)
}

/// As [`place_grains`], but the grains' bounding spheres also avoid the `existing` spheres
/// (centre, radius) and every grain moves with velocity `vel` (m/s, no spin): the
/// insertion of a particle factory into a running scene.
#[allow(clippy::too_many_arguments)]
pub fn place_grains_moving(
    grains: &[Grain],
    region: &Region,
    densities: (f64, f64),
    seed: u64,
    existing: &[(V3, f64)],
    vel: V3,
    particles: &mut Particles,
    bodies: &mut Bodies,
) -> anyhow::Result<Placed> {
    let radii: Vec<f64> = grains.iter().map(|g| g.bounding_radius()).collect();
    let pos = place(region, &radii, existing, seed, 2000)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut placed = Placed { n_spheres: 0, n_fibres: 0, n_fibre_spheres: 0, peek_mass: 0.0, cf_mass: 0.0 };
    // Spheres first so their ids are contiguous.
    for (g, x) in grains.iter().zip(&pos) {
        if let Grain::Sphere { r } = *g {
            particles.push(Phase::Peek.index(), r, densities.0, *x, vel, V3::zeros());
            placed.n_spheres += 1;
            placed.peek_mass += densities.0 * g.volume();
        }
    }
    for (g, x) in grains.iter().zip(&pos) {
        if let Grain::Fibre { r, n, s } = *g {
            let members: Vec<(V3, f64)> =
                (0..n).map(|k| (V3::new((k as f64 - 0.5 * (n - 1) as f64) * s, 0.0, 0.0), r)).collect();
            // Uniform random orientation: a random unit axis and a random roll.
            let z: f64 = rng.random_range(-1.0..1.0);
            let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let axis = V3::new((1.0 - z * z).sqrt() * phi.cos(), (1.0 - z * z).sqrt() * phi.sin(), z);
            let q = UnitQuaternion::rotation_between(&V3::x(), &axis).unwrap_or_else(UnitQuaternion::identity);
            let (_, mp) = bodies.add(particles, Phase::Cf.index(), densities.1, &members, *x, q, vel, V3::zeros(), 6);
            placed.n_fibres += 1;
            placed.n_fibre_spheres += n;
            placed.cf_mass += mp.mass;
        }
    }
    Ok(placed)
}

impl Validate for Powder {
    fn validate(&self) -> Result<(), FieldError> {
        check_closed("cf_mass_fraction", self.cf_mass_fraction, 0.0, 1.0)?;
        check_positive("peek_density", self.peek_density)?;
        check_positive("cf_density", self.cf_density)
    }
}
