//! The granular Bond number of a powder pair, and the one rule that carries a calibrated
//! surface energy from the scene it was calibrated in to every other scene.
//!
//! The Bond number of a pair is the JKR pull-off force of two representative spheres,
//! (3/2)πγR* with R* = R_i R_j / (R_i + R_j), over the weight (4/3)πR³ρg of the lighter
//! of the two. It is cohesion over gravity, the number a calibrated surface energy really
//! fixes: a scene that coarse-grains the grains by k (weight ∝ k³, pull-off ∝ k) or
//! reduces their stiffness (the JKR pull-off force does not depend on E) changes the
//! meaning of a given γ, not the Bond number it was calibrated at.
//!
//! **The rule.** The calibration scene fixes each powder pair's Bond number
//! ([`BondReference`]: Bo per J/m² of the calibrated γ, from that scene's own γ scaling
//! and representative spheres). Every scene that uses the calibrated contacts sets its
//! simulated surface energy of the pair so that its Bond number, at its own
//! representative spheres, is the reference's: γ_scene = γ · Bo_ref/γ ÷ (Bo/γ_sim at the
//! scene's spheres). The calibration scene itself and the cup (the same grains) get the
//! calibration's own factor back; the deposition scene, at real grain sizes, gets
//! (R_deposition / R_calibration)² of it for PEEK–PEEK, whatever its stiffness scale.
//!
//! Representative spheres ([`SceneSpheres`]): PEEK at the volume-median diameter D50v of
//! the scene's PEEK sizes (after its cut-offs), CF at one of the scene's fibre member
//! spheres.

use crate::error::{check_positive, FieldError, Validate};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A sphere that stands for one phase of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RepresentativeSphere {
    /// Radius, m.
    pub radius: f64,
    /// Solid density, kg/m³.
    pub density: f64,
}

impl RepresentativeSphere {
    /// The sphere of diameter D50v (the volume median) of spheres of `diameters` (m) and
    /// `density` (kg/m³); NaN radius for no diameter.
    pub fn volume_median(diameters: &[f64], density: f64) -> Self {
        let volumes: Vec<f64> = diameters.iter().map(|d| PI / 6.0 * d * d * d).collect();
        RepresentativeSphere { radius: 0.5 * crate::measure::volume_median_diameter(&volumes), density }
    }

    fn weight(&self, gravity: f64) -> f64 {
        4.0 / 3.0 * PI * self.radius.powi(3) * self.density * gravity
    }
}

/// The granular Bond number of two spheres at surface energy `surface_energy` (J/m²,
/// as simulated) under `gravity` (m/s²): the JKR pull-off force (3/2)πγR* over the weight
/// of the lighter sphere.
pub fn bond_number(surface_energy: f64, a: RepresentativeSphere, b: RepresentativeSphere, gravity: f64) -> f64 {
    let reduced_radius = a.radius * b.radius / (a.radius + b.radius);
    let pull_off = 1.5 * PI * surface_energy * reduced_radius;
    pull_off / a.weight(gravity).min(b.weight(gravity))
}

/// The representative spheres of a scene's two phases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SceneSpheres {
    /// PEEK: the D50v of the scene's PEEK sizes.
    pub peek: RepresentativeSphere,
    /// CF: one fibre member sphere.
    pub cf: RepresentativeSphere,
}

/// The three powder pairs a surface energy is calibrated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PowderPair {
    /// PEEK–PEEK.
    PeekPeek,
    /// PEEK–CF.
    PeekCf,
    /// CF–CF.
    CfCf,
}

impl PowderPair {
    /// Every powder pair.
    pub const ALL: [PowderPair; 3] = [PowderPair::PeekPeek, PowderPair::PeekCf, PowderPair::CfCf];

    /// The pair's label (as in the paper's tables).
    pub fn label(self) -> &'static str {
        match self {
            PowderPair::PeekPeek => "PEEK-PEEK",
            PowderPair::PeekCf => "CF-PEEK",
            PowderPair::CfCf => "CF-CF",
        }
    }
}

impl SceneSpheres {
    /// The two spheres of `pair`.
    pub fn of(&self, pair: PowderPair) -> (RepresentativeSphere, RepresentativeSphere) {
        match pair {
            PowderPair::PeekPeek => (self.peek, self.peek),
            PowderPair::PeekCf => (self.peek, self.cf),
            PowderPair::CfCf => (self.cf, self.cf),
        }
    }

    /// The Bond number of `pair` per J/m² of simulated surface energy, m²/J.
    pub fn bond_per_surface_energy(&self, pair: PowderPair, gravity: f64) -> f64 {
        let (a, b) = self.of(pair);
        bond_number(1.0, a, b, gravity)
    }
}

/// The Bond numbers the powder pairs were calibrated at, per J/m² of the calibrated
/// (real) surface energy, m²/J: Bo = γ × this.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondReference {
    /// PEEK–PEEK, m²/J.
    pub peek_peek: f64,
    /// PEEK–CF, m²/J.
    pub peek_cf: f64,
    /// CF–CF, m²/J.
    pub cf_cf: f64,
}

impl Validate for BondReference {
    fn validate(&self) -> Result<(), FieldError> {
        check_positive("peek_peek", self.peek_peek)?;
        check_positive("peek_cf", self.peek_cf)?;
        check_positive("cf_cf", self.cf_cf)
    }
}

impl BondReference {
    /// The reference of a scene with representative spheres `spheres` whose simulated
    /// surface energy is `surface_energy_factor` × the calibrated one.
    pub fn of_scene(spheres: &SceneSpheres, surface_energy_factor: f64, gravity: f64) -> Self {
        let per = |pair| surface_energy_factor * spheres.bond_per_surface_energy(pair, gravity);
        BondReference {
            peek_peek: per(PowderPair::PeekPeek),
            peek_cf: per(PowderPair::PeekCf),
            cf_cf: per(PowderPair::CfCf),
        }
    }

    /// The reference Bond number of `pair` per J/m² of calibrated surface energy, m²/J.
    pub fn of(&self, pair: PowderPair) -> f64 {
        match pair {
            PowderPair::PeekPeek => self.peek_peek,
            PowderPair::PeekCf => self.peek_cf,
            PowderPair::CfCf => self.cf_cf,
        }
    }

    /// The factor γ_sim / γ that gives `pair` the reference Bond number in a scene with
    /// representative spheres `spheres`.
    pub fn surface_energy_factor(&self, pair: PowderPair, spheres: &SceneSpheres, gravity: f64) -> f64 {
        self.of(pair) / spheres.bond_per_surface_energy(pair, gravity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    fn sphere(radius: f64) -> RepresentativeSphere {
        RepresentativeSphere { radius, density: 1300.0 }
    }

    #[test]
    fn bond_number_of_equal_spheres_is_nine_sixteenths_gamma_over_rho_g_r_squared() {
        // (3/2)π γ R/2 over (4/3)π R³ ρ g = (9/16) γ / (ρ g R²).
        let (r, gamma) = (25e-6, 0.01);
        let expected = 9.0 / 16.0 * gamma / (1300.0 * G * r * r);
        let bo = bond_number(gamma, sphere(r), sphere(r), G);
        assert!((bo / expected - 1.0).abs() < 1e-12, "{bo} vs {expected}");
    }

    #[test]
    fn the_lighter_sphere_carries_the_weight() {
        let (a, b) = (sphere(10e-6), sphere(40e-6));
        let reduced = 10e-6 * 40e-6 / 50e-6;
        let expected = 1.5 * PI * 0.01 * reduced / (4.0 / 3.0 * PI * 1e-15 * 1300.0 * G);
        assert!((bond_number(0.01, a, b, G) / expected - 1.0).abs() < 1e-12);
        assert_eq!(bond_number(0.01, a, b, G), bond_number(0.01, b, a, G));
    }

    #[test]
    fn coarse_graining_by_k_needs_k_squared_gamma_for_the_same_bond_number() {
        let real = SceneSpheres { peek: sphere(25e-6), cf: sphere(3.5e-6) };
        let k = 40.0;
        let coarse = SceneSpheres { peek: sphere(k * 25e-6), cf: sphere(k * 3.5e-6) };
        let reference = BondReference::of_scene(&real, 1.0, G);
        for pair in PowderPair::ALL {
            let f = reference.surface_energy_factor(pair, &coarse, G);
            assert!((f / (k * k) - 1.0).abs() < 1e-12, "{pair:?}: {f}");
        }
    }

    #[test]
    fn the_volume_median_of_equal_spheres_is_their_diameter() {
        let s = RepresentativeSphere::volume_median(&[2e-3; 5], 1300.0);
        assert!((s.radius - 1e-3).abs() < 1e-15);
        // One big sphere holds most of the volume: it is the volume median.
        let s = RepresentativeSphere::volume_median(&[1e-3, 1e-3, 1e-3, 3e-3], 1300.0);
        assert!((s.radius - 1.5e-3).abs() < 1e-15, "{}", s.radius);
    }
}
