//! The simulated powder, as one value every powder scene takes ([`PowderModel`]): what it
//! is (Table 1 solids, the size samples and blend, the contact table of every pair) and
//! how it is reduced for the simulation (stiffness, surface energy, time step, rolling
//! model; coarse-graining and size cut-offs), plus the still air it falls through.
//!
//! The AOR pours ([`super::funnel`], [`super::factory`], [`super::aor`]) and the
//! bulk-density cup ([`super::powder_bulk_density`]) depend on this module and on
//! [`super::heap`] (their result), never on each other in a circle.

pub use super::air::Air;
use super::bond::{BondReference, RepresentativeSphere, SceneSpheres};
use super::contact_table::ContactTable;
use super::powder_mix::{draw_grains, peek_diameters, peek_median_diameter, Grain, MixScaling, Powder};
use crate::dem::material::{InteractionTable, Material};
use crate::dem::params::AirDrag;
use crate::dem::timestep::stable_step;
use crate::dem::{Particles, RollingModel, SimParams, Wall};
use crate::error::{check_closed, FieldError, Validate};
use serde::{Deserialize, Serialize};

/// Solid-phase properties of one material (Table 1), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solid {
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio.
    pub poisson: f64,
    /// Density, kg/m³.
    pub density: f64,
}

/// The three solids: PEEK, CF, glass (Table 1, `pipeline.toml [materials]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Solids {
    /// PEEK.
    pub peek: Solid,
    /// Carbon fibre (transverse modulus, taken isotropic).
    pub cf: Solid,
    /// Glass plate / walls.
    pub glass: Solid,
}

/// Each solid checked as an [`Elastic`](crate::materials::Elastic) of `pipeline.toml`
/// `[materials]` (errors keyed `<name>.<key>`: `peek.density`).
impl Validate for Solids {
    fn validate(&self) -> Result<(), FieldError> {
        for (name, x) in [("peek", &self.peek), ("cf", &self.cf), ("glass", &self.glass)] {
            let e =
                crate::materials::Elastic { youngs_modulus: x.youngs_modulus, poisson: x.poisson, density: x.density };
            e.validate().map_err(|err| err.within(name))?;
        }
        Ok(())
    }
}

/// The model reductions shared by every powder scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemReduction {
    /// Young's moduli are multiplied by this factor s (dimensionless, (0, 1]).
    pub stiffness_scale: f64,
    /// γ_sim = γ · s^q · k^p: this is p (1: Thakur et al. 2016; 2: Bond similarity).
    pub surface_energy_cg_exponent: f64,
    /// γ_sim = γ · s^q · k^p: this is q (0.4: Kobayashi et al. 2013, keeps the JKR
    /// separation energy at reduced E; 0: keeps the pull-off force 3πγR*). Default 0.4.
    #[serde(default = "default_stiffness_exponent")]
    pub surface_energy_stiffness_exponent: f64,
    /// dt = this × the smallest standard Rayleigh time of the particles (× the damped
    /// factor when `dt_damping_rule`).
    pub dt_rayleigh_fraction: f64,
    /// Multiply the step by √(1+ζ²) − ζ of the most damped pair present (the damped
    /// stable step, [`crate::dem::timestep`]). Default true; false only to measure what
    /// it changes.
    #[serde(default = "default_true")]
    pub dt_damping_rule: bool,
    /// Rolling resistance model: "cdt" (paper Eq. 17 as printed: each particle's own
    /// spin), "cdt_relative" (LIGGGHTS' relative-spin form) or "epsd".
    pub rolling_model: String,
}

fn default_stiffness_exponent() -> f64 {
    0.4
}

fn default_true() -> bool {
    true
}

impl Validate for DemReduction {
    fn validate(&self) -> Result<(), FieldError> {
        check_closed("stiffness_scale", self.stiffness_scale, 1e-8, 1.0)?;
        check_closed("surface_energy_cg_exponent", self.surface_energy_cg_exponent, 0.0, 3.0)?;
        check_closed("surface_energy_stiffness_exponent", self.surface_energy_stiffness_exponent, 0.0, 1.0)?;
        check_closed("dt_rayleigh_fraction", self.dt_rayleigh_fraction, 1e-3, 0.5)?;
        if !matches!(self.rolling_model.as_str(), "cdt" | "cdt_relative" | "epsd") {
            return Err(FieldError::new(
                "rolling_model",
                format!("must be \"cdt\", \"cdt_relative\" or \"epsd\", got {:?}", self.rolling_model),
            ));
        }
        Ok(())
    }
}

impl DemReduction {
    /// Factor applied to every surface energy: s^q k^p.
    pub fn gamma_scale(&self, coarse_graining: f64) -> f64 {
        self.stiffness_scale.powf(self.surface_energy_stiffness_exponent)
            * coarse_graining.powf(self.surface_energy_cg_exponent)
    }

    /// The engine's materials [PEEK, CF, glass] with the reduced moduli.
    pub fn materials(&self, s: &Solids) -> [Material; 3] {
        let m = |name: &str, x: &Solid| Material {
            name: name.into(),
            density: x.density,
            youngs_modulus: x.youngs_modulus * self.stiffness_scale,
            poisson: x.poisson,
        };
        [m("peek", &s.peek), m("cf", &s.cf), m("glass", &s.glass)]
    }

    /// The engine's rolling model (EPSD with the damping ratio 0.3 of Ai et al. 2011).
    pub fn rolling(&self) -> RollingModel {
        RollingModel::from_name(&self.rolling_model, 0.3).unwrap_or(RollingModel::Cdt)
    }

    /// Time step for `particles` in `table` among walls of `walls`: the fraction × the
    /// smallest Rayleigh time × the damped factor of the most damped pair present
    /// ([`crate::dem::timestep::stable_step`]).
    pub fn time_step(&self, particles: &Particles, table: &InteractionTable, walls: &[Wall]) -> f64 {
        let wall_materials: Vec<u16> = walls.iter().map(|w| w.material).collect();
        let dt = stable_step(self.dt_rayleigh_fraction, particles, table, &wall_materials);
        if self.dt_damping_rule {
            dt
        } else {
            let mut present = wall_materials;
            present.extend(particles.material.iter().copied());
            dt / table.damped_step_factor(&present)
        }
    }
}

/// The representative spheres of the scenes of `powder` reduced by `mix`
/// ([`super::bond`]): PEEK at the D50v of the scaled PEEK sizes within the cut-offs, CF
/// at a fibre member sphere (diameter k·m·d_f).
pub fn scene_spheres(mix: &MixScaling, powder: &Powder) -> SceneSpheres {
    let fibre_diameter = 1e-6 * mix.cf_fibre_diameter_um * mix.coarse_graining * mix.cf_extra_coarse_graining;
    SceneSpheres {
        peek: RepresentativeSphere::volume_median(&peek_diameters(powder, mix), powder.peek_density),
        cf: RepresentativeSphere { radius: 0.5 * fibre_diameter, density: powder.cf_density },
    }
}

/// The Bond numbers the scenes of `powder` under `reduction` and `mix` give the powder
/// pairs, per J/m² of the calibrated surface energy: the reference every other scene
/// keeps ([`super::bond`]).
pub fn bond_reference(reduction: &DemReduction, mix: &MixScaling, powder: &Powder) -> BondReference {
    let factor = reduction.gamma_scale(mix.coarse_graining);
    BondReference::of_scene(&scene_spheres(mix, powder), factor, SimParams::default().gravity.norm())
}

/// The simulated powder: solids, samples and blend, contacts, and its reductions.
#[derive(Debug, Clone, PartialEq)]
pub struct PowderModel {
    /// Table 1 solids.
    pub solids: Solids,
    /// Size samples, blend and densities.
    pub powder: Powder,
    /// The contact coefficients of every pair (real, unscaled γ).
    pub contacts: ContactTable,
    /// Stiffness, surface-energy, time-step and rolling-model reductions.
    pub reduction: DemReduction,
    /// Coarse-graining and size cut-offs.
    pub mix: MixScaling,
}

impl PowderModel {
    /// The median scaled PEEK diameter d, m (the length unit of the scenes).
    pub fn median_diameter(&self) -> f64 {
        peek_median_diameter(&self.powder, &self.mix)
    }

    /// Draw the grains of a solid volume (m³) from `seed` ([`draw_grains`]).
    pub fn draw(&self, solid_volume: f64, seed: u64) -> anyhow::Result<Vec<Grain>> {
        draw_grains(&self.powder, &self.mix, solid_volume, seed)
    }

    /// Solid densities (PEEK, CF), kg/m³.
    pub fn densities(&self) -> (f64, f64) {
        (self.powder.peek_density, self.powder.cf_density)
    }

    /// The engine's materials [PEEK, CF, glass] with the reduced moduli.
    pub fn materials(&self) -> [Material; 3] {
        self.reduction.materials(&self.solids)
    }

    /// The factor on every surface energy, s^q k^p.
    pub fn gamma_scale(&self) -> f64 {
        self.reduction.gamma_scale(self.mix.coarse_graining)
    }

    /// The Bond numbers this model's scenes give the powder pairs, per J/m² of the
    /// calibrated surface energy ([`bond_reference`]).
    pub fn bond_reference(&self) -> BondReference {
        bond_reference(&self.reduction, &self.mix, &self.powder)
    }

    /// The engine's table of [PEEK, CF, glass] with the scaled surface energies.
    pub fn interaction_table(&self) -> InteractionTable {
        self.contacts.interaction_table(self.materials(), self.gamma_scale())
    }

    /// The drag of `air` on this powder's spheres: PEEK grains stand for k³ real grains,
    /// fibre members for (k·m)³ ([`AirDrag::size_scale`]), walls' materials for one.
    pub fn drag(&self, air: &Air) -> AirDrag {
        let k = self.mix.coarse_graining;
        AirDrag {
            density: air.density,
            viscosity: air.viscosity,
            size_scale: vec![k, k * self.mix.cf_extra_coarse_graining, 1.0, 1.0],
        }
    }

    /// The engine's parameters for step `dt` (rolling model of the reduction, drag of
    /// `air` if any), the rest at their defaults.
    pub fn sim_params(&self, dt: f64, air: Option<&Air>) -> SimParams {
        SimParams { dt, rolling: self.reduction.rolling(), drag: air.map(|a| self.drag(a)), ..SimParams::default() }
    }
}
