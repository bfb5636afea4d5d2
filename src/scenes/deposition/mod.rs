//! Powder deposition over a groove (paper Section 3.2, Fig. 7; Section 4.4,
//! Figs. 12–13, Table 13): a heap of powder placed on a glass plate in front of a
//! groove is scraped across the groove by an inclined glass blade; the surface of
//! the layer left in the groove is then read along cross-sections
//! ([`layer`]).
//!
//! Frame: x is the spreading direction, y across, z up; the plate top is z = 0, the
//! groove spans x ∈ [0, groove_length] and is `groove_depth` deep; the domain is
//! `width` wide in y between frictionless side walls (the engine's plane walls with
//! a `side` material of μ = μ_r = γ = 0). The heap is placed by random sequential
//! addition in a box of length `heap_length` ending `heap_gap` before the groove;
//! the blade starts just behind the box, waits `settle_time`, then moves at
//! `blade_speed` until its edge is `run_out` past the groove, and the layer relaxes
//! for `relax_time`.
//!
//! PEEK particles are spheres with the psd stage's sampled diameters; CF particles are
//! rigid multi-sphere fibres (paper Fig. 1c): `n` spheres of the fibre diameter along
//! a line at `fibre_sphere_spacing` diameters, n chosen so the fibre's length is the
//! sampled length (quantised to the spacing).
//!
//! Reductions, each a field of [`DepositionParams`] (docs/deposition.md says why each
//! is safe and shows the check): scene width and groove length, stiffness
//! (`youngs_scale`), the fibre diameter (coarse fibres), size cut-offs of both
//! distributions. The surface energy of each powder pair is set so that the pair has the
//! Bond number it was calibrated at ([`crate::scenes::bond`]; [`Contacts::bond`]), at this
//! scene's own grain sizes, whatever its stiffness scale.

pub mod layer;
pub mod walls;

use crate::dem::clump::Bodies;
use crate::dem::material::PairCoefficients;
use crate::dem::params::AirDrag;
use crate::dem::{InteractionTable, Material, Particles, RollingModel, SimParams, Wall, WallShape, World, V3};
use crate::error::{check_closed, check_positive, check_range_order, FieldError, Validate};
use crate::scenes::air::Air;
use crate::scenes::bond::{BondReference, PowderPair, RepresentativeSphere, SceneSpheres};
use nalgebra::UnitQuaternion;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use walls::{Blade, GroovePlate, SceneWalls};

/// Rolling-resistance model of the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rolling {
    /// Constant directional torque as the paper's Eq. 17 prints it (each particle's own spin).
    Cdt,
    /// The relative-spin constant torque (LIGGGHTS' `rolling_friction cdt`).
    CdtRelative,
    /// EPSD spring–dashpot (Ai et al. 2011), damping ratio 0.3.
    Epsd,
}

/// How the blade is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BladeMount {
    /// Kinematic: the edge height is fixed whatever the powder pushes (a jam under the
    /// edge is crushed, docs/deposition.md).
    #[default]
    Rigid,
    /// Pressed by hand with a constant force ([`walls::PressedBlade`]): a jam lifts it.
    Pressed,
}

fn default_press_factor() -> f64 {
    10.0
}

fn default_lift_speed() -> f64 {
    0.2
}

fn default_response_time() -> f64 {
    2.0e-4
}

/// Every knob of the deposition scene (lengths in the units their names say).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepositionParams {
    /// Groove depth, mm (the paper: 0.8–1 mm).
    pub groove_depth_mm: f64,
    /// Groove length along the spreading direction x, mm.
    pub groove_length_mm: f64,
    /// Width of the domain across the spreading direction (between frictionless side walls), mm.
    pub width_mm: f64,
    /// Length of the box the heap is placed in, mm.
    pub heap_length_mm: f64,
    /// Distance from the end of the heap box to the groove, mm.
    pub heap_gap_mm: f64,
    /// Solid volume of powder placed, as a multiple of the groove's solid volume at
    /// `reference_packing` (> 1: enough powder to fill the groove, as step (2) of Section 3.2).
    pub powder_excess: f64,
    /// Packing fraction used to size the powder charge (not imposed).
    pub reference_packing: f64,
    /// Packing fraction of the random placement in the heap box (sets the box height).
    pub insert_packing: f64,
    /// Blade angle to the plate, measured ahead of the edge (on the powder side), degrees
    /// (the paper: ≈ 45; < 90: the top leads, as a squeegee; > 90: leaning back).
    pub blade_angle_deg: f64,
    /// Height of the blade's edge above the plate, µm (0: the glass slides on the plate).
    pub blade_gap_um: f64,
    /// Blade speed, m/s.
    pub blade_speed_m_s: f64,
    /// Blade length from the edge up, mm.
    pub blade_length_mm: f64,
    /// Blade thickness, mm (a glass slide: ~1 mm); the blade is a slab, see [`walls::Blade`].
    pub blade_thickness_mm: f64,
    /// How the blade is held (absent: `rigid`).
    #[serde(default)]
    pub blade_mount: BladeMount,
    /// `pressed`: the hand's downward force as a multiple of the weight of the powder
    /// charge (the blade drags the heap without riding up, but a jam under the edge lifts
    /// it; the real hand's force is not printed, docs/deposition.md).
    #[serde(default = "default_press_factor")]
    pub blade_press_weight_factor: f64,
    /// `pressed`: the blade's terminal lift speed under a push of twice the press force, m/s.
    #[serde(default = "default_lift_speed")]
    pub blade_lift_speed_m_s: f64,
    /// `pressed`: response time of the mount (its mass over its dashpot), s.
    #[serde(default = "default_response_time")]
    pub blade_response_time_s: f64,
    /// After `relax_time_s`, the relaxation goes on until no sphere over the groove moves
    /// faster than this, m/s (the layer is read at rest, as under the microscope) ...
    pub rest_speed_m_s: f64,
    /// ... or until this much relaxation time has passed, s (≥ `relax_time_s`).
    pub relax_max_time_s: f64,
    /// Clearance between the blade's rear-most point (its top, for a blade leaning back)
    /// and the downstream groove edge when the sweep ends, mm.
    pub run_out_mm: f64,
    /// Time the blade waits before moving (heap settling), s.
    pub settle_time_s: f64,
    /// Gravity multiplier during the settling phase (the randomly placed heap falls
    /// into place `√factor` times sooner); 1 g from the blade's start on.
    pub settle_gravity_factor: f64,
    /// Time after the blade stops (layer relaxation), s.
    pub relax_time_s: f64,
    /// E_sim / E applied to every material (stiffness reduction).
    pub youngs_scale: f64,
    /// Rolling model.
    pub rolling: Rolling,
    /// Time step as a fraction of the smallest Rayleigh time (standard form).
    pub dt_rayleigh_fraction: f64,
    /// Shrink the step by the damped oscillator's stability factor √(1+ζ²) − ζ of the most
    /// damped pair present (ζ = √(5/6)|β(e)|, Eq. 6; [`damped_step_factor`]): the explicit
    /// limit 2/ω of an undamped contact is 2/ω·(√(1+ζ²) − ζ) with damping, so the same
    /// `dt_rayleigh_fraction` keeps the same margin for any e (absent: false).
    #[serde(default)]
    pub dt_damping_rule: bool,
    /// Smallest PEEK diameter kept, µm (smaller samples are dropped).
    pub peek_min_diameter_um: f64,
    /// Largest PEEK diameter kept, µm.
    pub peek_max_diameter_um: f64,
    /// Fibre diameter, µm (CF: 7 µm typical; larger = coarse-grained fibres).
    pub fibre_diameter_um: f64,
    /// Shortest fibre kept, µm (must be ≥ the fibre diameter).
    pub fibre_min_length_um: f64,
    /// Longest fibre kept, µm.
    pub fibre_max_length_um: f64,
    /// Spacing of a fibre's spheres, in fibre diameters (0.5: each sphere overlaps half of the next).
    pub fibre_sphere_spacing: f64,
    /// Random-placement attempts per particle.
    pub insert_attempts: usize,
    /// Still air the charge falls and is spread in (`[air]`, Schiller–Naumann drag on
    /// every moving sphere at its own size: the grains are real-sized here; absent: vacuum).
    #[serde(default)]
    pub air: Option<Air>,
}

impl Validate for DepositionParams {
    fn validate(&self) -> Result<(), FieldError> {
        for (k, v) in [
            ("groove_depth_mm", self.groove_depth_mm),
            ("groove_length_mm", self.groove_length_mm),
            ("width_mm", self.width_mm),
            ("heap_length_mm", self.heap_length_mm),
            ("powder_excess", self.powder_excess),
            ("blade_speed_m_s", self.blade_speed_m_s),
            ("blade_length_mm", self.blade_length_mm),
            ("youngs_scale", self.youngs_scale),
            ("settle_gravity_factor", self.settle_gravity_factor),
            ("peek_min_diameter_um", self.peek_min_diameter_um),
            ("fibre_diameter_um", self.fibre_diameter_um),
            ("blade_press_weight_factor", self.blade_press_weight_factor),
            ("blade_lift_speed_m_s", self.blade_lift_speed_m_s),
            ("blade_response_time_s", self.blade_response_time_s),
        ] {
            check_positive(k, v)?;
        }
        for (k, v) in [
            ("heap_gap_mm", self.heap_gap_mm),
            ("blade_gap_um", self.blade_gap_um),
            ("run_out_mm", self.run_out_mm),
            ("settle_time_s", self.settle_time_s),
            ("relax_time_s", self.relax_time_s),
            ("blade_thickness_mm", self.blade_thickness_mm),
        ] {
            crate::error::check_non_negative(k, v)?;
        }
        check_closed("youngs_scale", self.youngs_scale, 1e-9, 1.0)?;
        check_closed("reference_packing", self.reference_packing, 0.05, 0.74)?;
        check_closed("insert_packing", self.insert_packing, 0.01, 0.4)?;
        check_closed("blade_angle_deg", self.blade_angle_deg, 5.0, 175.0)?;
        check_closed("dt_rayleigh_fraction", self.dt_rayleigh_fraction, 1e-3, 0.5)?;
        check_closed("fibre_sphere_spacing", self.fibre_sphere_spacing, 0.1, 1.0)?;
        check_range_order("peek_max_diameter_um", self.peek_min_diameter_um, self.peek_max_diameter_um)?;
        check_range_order("fibre_max_length_um", self.fibre_min_length_um, self.fibre_max_length_um)?;
        if self.fibre_min_length_um < self.fibre_diameter_um {
            return Err(FieldError::new(
                "fibre_min_length_um",
                format!("must be >= fibre_diameter_um ({}), got {}", self.fibre_diameter_um, self.fibre_min_length_um),
            ));
        }
        check_positive("rest_speed_m_s", self.rest_speed_m_s)?;
        if self.relax_max_time_s.is_nan() || self.relax_max_time_s < self.relax_time_s {
            return Err(FieldError::new(
                "relax_max_time_s",
                format!("must be >= relax_time_s ({}), got {}", self.relax_time_s, self.relax_max_time_s),
            ));
        }
        // the slab's back lower corner must not cut into the plate (blades leaning back)
        let back_corner = self.blade_gap_um * 1e-3 + self.blade_thickness_mm * self.blade_angle_deg.to_radians().cos();
        if back_corner < 0.0 {
            return Err(FieldError::new(
                "blade_thickness_mm",
                format!("the blade's back lower corner would lie {:.3} mm below the plate top", -back_corner),
            ));
        }
        if self.insert_attempts == 0 {
            return Err(FieldError::new("insert_attempts", "must be >= 1"));
        }
        if let Some(a) = &self.air {
            a.validate().map_err(|e| e.within("air"))?;
        }
        if self.peek_max_diameter_um * 1e-3 > self.width_mm {
            return Err(FieldError::new("width_mm", "must exceed peek_max_diameter_um"));
        }
        Ok(())
    }
}

/// Contact coefficients of one material pair (real, unscaled values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairContact {
    /// Sliding friction μ.
    pub mu: f64,
    /// Restitution e.
    pub e: f64,
    /// Rolling friction μ_r.
    pub mu_r: f64,
    /// Surface energy γ, J/m² (before any rescaling).
    pub gamma: f64,
}

/// The five pairs of the paper's Table 4 / Table 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contacts {
    /// PEEK–PEEK.
    pub peek_peek: PairContact,
    /// PEEK–CF.
    pub peek_cf: PairContact,
    /// CF–CF.
    pub cf_cf: PairContact,
    /// PEEK–glass (plate and blade).
    pub peek_glass: PairContact,
    /// CF–glass.
    pub cf_glass: PairContact,
    /// The Bond numbers the powder pairs' surface energies were calibrated at (the
    /// calibration scene's, [`crate::scenes::powder_model::PowderModel::bond_reference`]):
    /// the scene gives each pair the same ([`simulated_surface_energies`]).
    pub bond: BondReference,
}

/// Elastic constants (real, unscaled) of PEEK, CF and glass.
#[derive(Debug, Clone, PartialEq)]
pub struct Solids {
    /// PEEK.
    pub peek: Material,
    /// Carbon fibre.
    pub cf: Material,
    /// Glass (plate, blade, side walls).
    pub glass: Material,
}

/// One powder: its CF mass fraction (0: pure PEEK).
#[derive(Debug, Clone, PartialEq)]
pub struct Powder {
    /// Label, e.g. `PEEK/CF_30wt%`.
    pub name: String,
    /// CF mass fraction in [0, 1).
    pub cf_mass_fraction: f64,
}

/// Material indices in the interaction table.
pub const PEEK: u16 = 0;
/// CF material index.
pub const CF: u16 = 1;
/// Glass material index (plate, blade).
pub const GLASS: u16 = 2;
/// Frictionless side-wall material index.
pub const SIDE: u16 = 3;

/// A built scene, ready to run.
pub struct DepositionScene {
    /// The engine world (particles, clumps, side walls).
    pub world: World,
    /// The groove plate and blade.
    pub walls: SceneWalls,
    /// Blade edge x at t = 0, m.
    pub blade_x_start: f64,
    /// Steps of each phase: settle, sweep, relax.
    pub phase_steps: [u64; 3],
    /// Number of PEEK spheres and of fibres.
    pub counts: (usize, usize),
    /// Groove geometry, m.
    pub plate: GroovePlate,
    /// Width, m.
    pub width: f64,
    /// Gravity multiplier of the settling phase.
    pub settle_gravity_factor: f64,
    /// Blade speed during the sweep, m/s.
    pub blade_speed: f64,
    /// Most relaxation steps (the run stops earlier once at rest).
    pub relax_max_steps: u64,
    /// Rest criterion: largest speed over the groove, m/s.
    pub rest_speed: f64,
    /// The hand's mount of a `pressed` blade (None: rigid).
    pub mount: Option<walls::PressedBlade>,
}

/// The final state of a deposition run.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositionResult {
    /// Sphere centres, m (clump members included).
    pub positions: Vec<[f64; 3]>,
    /// Sphere radii (m).
    pub radii: Vec<f64>,
    /// Material of each sphere.
    pub material: Vec<u16>,
    /// Number of PEEK spheres and fibres.
    pub counts: (usize, usize),
    /// Number of spheres (members included).
    pub spheres: usize,
    /// Time step, s.
    pub dt: f64,
    /// Steps run.
    pub steps: u64,
    /// Largest blade force magnitude seen during the sweep, N.
    pub max_blade_force: f64,
    /// Largest speed of a sphere over the groove when the run ended, m/s.
    pub final_max_speed: f64,
    /// Whether that speed was below the rest speed (false: stopped by `relax_max_time_s`).
    pub at_rest: bool,
    /// Largest lift of a pressed blade's edge above its rest height, m (0 for a rigid blade).
    pub max_blade_lift: f64,
    /// Steps a pressed blade spent lifted off its rest height.
    pub lifted_steps: u64,
    /// The press force of a pressed blade, N (0 for a rigid blade).
    pub press_force: f64,
}

/// Steps between two checks of the rest criterion during the relaxation.
const REST_CHECK_EVERY: u64 = 200;

/// Largest speed of a sphere whose centre lies over x ∈ [x0, x1].
fn max_speed_over(w: &World, x0: f64, x1: f64) -> f64 {
    let p = &w.particles;
    (0..p.len()).filter(|&i| p.pos[i].x >= x0 && p.pos[i].x <= x1).map(|i| p.vel[i].norm()).fold(0.0, f64::max)
}

/// Phase of a deposition run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Heap settling, blade at rest.
    Settle,
    /// Blade moving.
    Sweep,
    /// Blade stopped, layer relaxing.
    Relax,
}

/// What an observer of [`DepositionScene::run_observed`] sees after a step.
pub struct StepView<'a> {
    /// Steps done.
    pub step: u64,
    /// Phase the step belonged to.
    pub phase: Phase,
    /// The engine world.
    pub world: &'a World,
    /// The plate and blade (blade at its current position, per-particle wall forces of the step).
    pub walls: &'a SceneWalls,
}

/// One object to place: a sphere (PEEK) or a fibre of `n` spheres.
#[derive(Debug, Clone, Copy)]
struct Piece {
    material: u16,
    radius: f64,
    members: usize,
    spacing: f64,
}

impl Piece {
    fn half_length(&self) -> f64 {
        0.5 * self.spacing * (self.members as f64 - 1.0)
    }
    fn volume(&self) -> f64 {
        // spherocylinder (the union of overlapping spheres is slightly smaller)
        let r = self.radius;
        4.0 / 3.0 * std::f64::consts::PI * r * r * r + std::f64::consts::PI * r * r * 2.0 * self.half_length()
    }
}

/// Scale a material's Young's modulus.
fn scaled(m: &Material, s: f64) -> Material {
    Material { youngs_modulus: m.youngs_modulus * s, ..m.clone() }
}

pub use crate::dem::timestep::damped_step_factor;

/// The representative spheres of the scene `p` builds from PEEK diameters
/// `peek_diameters_um` ([`crate::scenes::bond`]): PEEK at the D50v of the diameters within
/// the cut-offs, CF at a fibre member sphere (`fibre_diameter_um`).
pub fn scene_spheres(p: &DepositionParams, solids: &Solids, peek_diameters_um: &[f64]) -> SceneSpheres {
    let kept: Vec<f64> = peek_diameters_um
        .iter()
        .filter(|d| **d >= p.peek_min_diameter_um && **d <= p.peek_max_diameter_um)
        .map(|d| d * 1e-6)
        .collect();
    SceneSpheres {
        peek: RepresentativeSphere::volume_median(&kept, solids.peek.density),
        cf: RepresentativeSphere { radius: 0.5e-6 * p.fibre_diameter_um, density: solids.cf.density },
    }
}

/// The Bond reference under which the scene `p` builds from `peek_diameters_um` simulates
/// the surface energies as given (γ_sim = γ): its own representative spheres' Bond
/// numbers per J/m² (for surface energies measured or calibrated on real-sized grains).
pub fn own_bond_reference(p: &DepositionParams, solids: &Solids, peek_diameters_um: &[f64]) -> BondReference {
    BondReference::of_scene(&scene_spheres(p, solids, peek_diameters_um), 1.0, SimParams::default().gravity.norm())
}

/// The simulated surface energy of each powder pair of `contacts` in the scene `p` builds
/// from `peek_diameters_um`: the calibrated γ times the factor that gives the pair its
/// reference Bond number ([`Contacts::bond`]) at this scene's representative spheres.
pub fn simulated_surface_energies(
    p: &DepositionParams,
    solids: &Solids,
    contacts: &Contacts,
    peek_diameters_um: &[f64],
) -> [(PowderPair, f64); 3] {
    let spheres = scene_spheres(p, solids, peek_diameters_um);
    let g = SimParams::default().gravity.norm();
    PowderPair::ALL.map(|pair| {
        let gamma = match pair {
            PowderPair::PeekPeek => contacts.peek_peek.gamma,
            PowderPair::PeekCf => contacts.peek_cf.gamma,
            PowderPair::CfCf => contacts.cf_cf.gamma,
        };
        (pair, gamma * contacts.bond.surface_energy_factor(pair, &spheres, g))
    })
}

/// The expected number of spheres [`build`] makes (before drawing them: the same solid
/// volume, cut-offs and mean piece volume of each material, fibres counted by their
/// member spheres), for the memory check made before a scene is built.
pub fn expected_spheres(
    p: &DepositionParams,
    solids: &Solids,
    powder: &Powder,
    peek_diameters_um: &[f64],
    cf_lengths_um: &[f64],
) -> f64 {
    let (mm, um) = (1e-3, 1e-6);
    let solid =
        p.powder_excess * p.reference_packing * p.groove_depth_mm * mm * p.groove_length_mm * mm * p.width_mm * mm;
    let wc = powder.cf_mass_fraction;
    let (rho_p, rho_c) = (solids.peek.density, solids.cf.density);
    let vf_cf = if wc > 0.0 { (wc / rho_c) / (wc / rho_c + (1.0 - wc) / rho_p) } else { 0.0 };
    let mean = |pieces: Vec<Piece>| -> (f64, f64) {
        let n = pieces.len().max(1) as f64;
        (pieces.iter().map(Piece::volume).sum::<f64>() / n, pieces.iter().map(|q| q.members as f64).sum::<f64>() / n)
    };
    let peek: Vec<Piece> = peek_diameters_um
        .iter()
        .filter(|d| **d >= p.peek_min_diameter_um && **d <= p.peek_max_diameter_um)
        .map(|d| Piece { material: PEEK, radius: 0.5 * d * um, members: 1, spacing: 0.0 })
        .collect();
    let df = p.fibre_diameter_um * um;
    let sp = p.fibre_sphere_spacing * df;
    let cf: Vec<Piece> = cf_lengths_um
        .iter()
        .filter(|l| **l >= p.fibre_min_length_um && **l <= p.fibre_max_length_um)
        .map(|l| Piece {
            material: CF,
            radius: 0.5 * df,
            members: 1 + ((l * um - df) / sp).round().max(0.0) as usize,
            spacing: sp,
        })
        .collect();
    let (vp, mp) = mean(peek);
    let (vc, mc) = mean(cf);
    // An empty size list is refused by `build` itself.
    let part = |f: f64, v: f64, m: f64| if f > 0.0 && v > 0.0 { (f * solid / v).ceil() * m } else { 0.0 };
    part(1.0 - vf_cf, vp, mp) + part(vf_cf, vc, mc)
}

/// Build the scene for `powder` from PEEK diameters and CF lengths (µm, the psd
/// stage's samples), reproducibly from `seed`.
pub fn build(
    p: &DepositionParams,
    solids: &Solids,
    contacts: &Contacts,
    powder: &Powder,
    peek_diameters_um: &[f64],
    cf_lengths_um: &[f64],
    seed: u64,
) -> anyhow::Result<DepositionScene> {
    p.validate().map_err(|e| anyhow::anyhow!("deposition parameters: {e}"))?;
    anyhow::ensure!(
        (0.0..1.0).contains(&powder.cf_mass_fraction),
        "powder {}: cf_mass_fraction must be in [0, 1)",
        powder.name
    );
    let mm = 1e-3;
    let um = 1e-6;
    let (depth, lg, width) = (p.groove_depth_mm * mm, p.groove_length_mm * mm, p.width_mm * mm);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Sizes.
    let peek_d: Vec<f64> = peek_diameters_um
        .iter()
        .copied()
        .filter(|d| *d >= p.peek_min_diameter_um && *d <= p.peek_max_diameter_um)
        .collect();
    let cf_l: Vec<f64> =
        cf_lengths_um.iter().copied().filter(|l| *l >= p.fibre_min_length_um && *l <= p.fibre_max_length_um).collect();
    anyhow::ensure!(!peek_d.is_empty(), "no PEEK sample within the diameter cut-offs");
    let wc = powder.cf_mass_fraction;
    anyhow::ensure!(wc == 0.0 || !cf_l.is_empty(), "no CF sample within the length cut-offs");
    let solid = p.powder_excess * p.reference_packing * depth * lg * width;
    let (rho_p, rho_c) = (solids.peek.density, solids.cf.density);
    let vf_cf = if wc > 0.0 { (wc / rho_c) / (wc / rho_c + (1.0 - wc) / rho_p) } else { 0.0 };
    let mut pieces = Vec::new();
    let mut v = 0.0;
    while v < (1.0 - vf_cf) * solid {
        let d = peek_d[rng.random_range(0..peek_d.len())] * um;
        let pc = Piece { material: PEEK, radius: 0.5 * d, members: 1, spacing: 0.0 };
        v += pc.volume();
        pieces.push(pc);
    }
    let n_peek = pieces.len();
    let df = p.fibre_diameter_um * um;
    let sp = p.fibre_sphere_spacing * df;
    v = 0.0;
    while v < vf_cf * solid {
        let l = cf_l[rng.random_range(0..cf_l.len())] * um;
        let members = 1 + ((l - df) / sp).round().max(0.0) as usize;
        let pc = Piece { material: CF, radius: 0.5 * df, members, spacing: sp };
        v += pc.volume();
        pieces.push(pc);
    }
    let n_fibre = pieces.len() - n_peek;
    // Placement box in front of the groove.
    let heap_l = p.heap_length_mm * mm;
    let box_x1 = -p.heap_gap_mm * mm;
    let box_x0 = box_x1 - heap_l;
    let box_h = v_total(&pieces) / (p.insert_packing * heap_l * width);
    let placed = place_pieces(&pieces, [box_x0, 0.0, 0.0], [box_x1, width, box_h], p.insert_attempts, &mut rng)?;
    // Materials (scaled stiffness) and pairs.
    let s = p.youngs_scale;
    let [(_, gamma_peek_peek), (_, gamma_peek_cf), (_, gamma_cf_cf)] =
        simulated_surface_energies(p, solids, contacts, peek_diameters_um);
    let side = Material { name: "side".into(), ..scaled(&solids.glass, s) };
    let mats = vec![scaled(&solids.peek, s), scaled(&solids.cf, s), scaled(&solids.glass, s), side];
    let c = *contacts;
    let table = InteractionTable::new(mats.clone(), move |i, j| {
        let (pc, gamma) = match (i as u16, j as u16) {
            (PEEK, PEEK) => (c.peek_peek, gamma_peek_peek),
            (PEEK, CF) => (c.peek_cf, gamma_peek_cf),
            (CF, CF) => (c.cf_cf, gamma_cf_cf),
            (PEEK, GLASS) => (c.peek_glass, c.peek_glass.gamma),
            (CF, GLASS) => (c.cf_glass, c.cf_glass.gamma),
            (_, SIDE) => (PairContact { mu: 0.0, e: c.peek_glass.e, mu_r: 0.0, gamma: 0.0 }, 0.0),
            _ => (PairContact { mu: 0.0, e: 0.5, mu_r: 0.0, gamma: 0.0 }, 0.0),
        };
        PairCoefficients {
            restitution: pc.e,
            sliding_friction: pc.mu,
            rolling_friction: pc.mu_r,
            surface_energy: gamma,
        }
    });
    let mut particles = Particles::default();
    let mut bodies = Bodies::default();
    for (pc, (x, q)) in pieces.iter().zip(&placed) {
        let m = &mats[pc.material as usize];
        if pc.members == 1 {
            particles.push(pc.material, pc.radius, m.density, *x, V3::zeros(), V3::zeros());
        } else {
            let hl = pc.half_length();
            let spheres: Vec<(V3, f64)> =
                (0..pc.members).map(|k| (V3::new(-hl + k as f64 * pc.spacing, 0.0, 0.0), pc.radius)).collect();
            bodies.add(&mut particles, pc.material, m.density, &spheres, *x, *q, V3::zeros(), V3::zeros(), 6);
        }
    }
    let n = particles.len();
    let charge_mass: f64 = pieces.iter().map(|pc| pc.volume() * mats[pc.material as usize].density).sum();
    let g_abs = SimParams::default().gravity.norm();
    // Time step.
    let mut t_r = f64::INFINITY;
    for i in 0..n {
        let m = &mats[particles.material[i] as usize];
        t_r = t_r.min(crate::dem::timestep::rayleigh_time(particles.radius[i], m.density, m.youngs_modulus, m.poisson));
    }
    let mut dt = p.dt_rayleigh_fraction * t_r;
    if p.dt_damping_rule {
        let mut es = vec![c.peek_peek.e, c.peek_glass.e];
        if n_fibre > 0 {
            es.extend([c.peek_cf.e, c.cf_cf.e, c.cf_glass.e]);
        }
        dt *= es.iter().map(|&e| damped_step_factor(e)).fold(1.0, f64::min);
    }
    let rolling = match p.rolling {
        Rolling::Cdt => RollingModel::Cdt,
        Rolling::CdtRelative => RollingModel::CdtRelative,
        Rolling::Epsd => RollingModel::Epsd { damping_ratio: 0.3 },
    };
    let drag = p.air.map(|a| AirDrag { density: a.density, viscosity: a.viscosity, size_scale: Vec::new() });
    let params = SimParams { dt, rolling, drag, ..SimParams::default() };
    let side_walls = vec![
        Wall { shape: WallShape::Plane { point: V3::zeros(), normal: V3::y() }, material: SIDE, until_step: None },
        Wall {
            shape: WallShape::Plane { point: V3::new(0.0, width, 0.0), normal: -V3::y() },
            material: SIDE,
            until_step: None,
        },
    ];
    let world = World::with_bodies(particles, bodies, side_walls, table, params)
        .map_err(|e| anyhow::anyhow!("deposition scene: {e}"))?;
    let plate = GroovePlate { x0: 0.0, x1: lg, depth };
    let r_max = pieces.iter().map(|p| p.radius).fold(0.0, f64::max);
    // Start behind the box so that a forward-leaning blade does not cut into it.
    let cot = p.blade_angle_deg.to_radians().cos() / p.blade_angle_deg.to_radians().sin();
    let blade_x_start = box_x0 - r_max - (box_h * cot).max(0.0);
    let blade = Blade {
        x_edge: blade_x_start,
        gap: p.blade_gap_um * um,
        angle: p.blade_angle_deg.to_radians(),
        length: p.blade_length_mm * mm,
        thickness: p.blade_thickness_mm * mm,
        velocity: V3::zeros(),
    };
    let walls = SceneWalls::new(plate, blade, GLASS, n);
    // The sweep ends when the blade's rear-most point is `run_out` past the groove, so the
    // blade and the powder riding on it are clear of the layer.
    // (the rear-most point of the front face, which the powder rides on; the slab's back
    // lower corner of a forward-leaning blade is T·sin α above the plate, clear of the layer)
    let rear = (blade.angle.cos() * blade.length).min(0.0);
    let travel = lg + p.run_out_mm * mm - rear - blade_x_start;
    let phase_steps = [
        (p.settle_time_s / dt).ceil() as u64,
        (travel / p.blade_speed_m_s / dt).ceil() as u64,
        (p.relax_time_s / dt).ceil() as u64,
    ];
    Ok(DepositionScene {
        world,
        walls,
        blade_x_start,
        phase_steps,
        counts: (n_peek, n_fibre),
        plate,
        width,
        settle_gravity_factor: p.settle_gravity_factor,
        blade_speed: p.blade_speed_m_s,
        relax_max_steps: (p.relax_max_time_s / dt).ceil() as u64,
        rest_speed: p.rest_speed_m_s,
        mount: match p.blade_mount {
            BladeMount::Rigid => None,
            BladeMount::Pressed => Some(walls::PressedBlade::new(
                p.blade_press_weight_factor * charge_mass * g_abs,
                p.blade_lift_speed_m_s,
                p.blade_response_time_s,
                p.blade_gap_um * um,
            )),
        },
    })
}

fn v_total(pieces: &[Piece]) -> f64 {
    pieces.iter().map(|p| p.volume()).sum()
}

/// Random sequential addition of spheres and fibres (largest first) in the box
/// [lo, hi]; returns centre and orientation per piece (input order). Fibres get a
/// uniformly random orientation.
fn place_pieces(
    pieces: &[Piece],
    lo: [f64; 3],
    hi: [f64; 3],
    attempts: usize,
    rng: &mut ChaCha8Rng,
) -> anyhow::Result<Vec<(V3, UnitQuaternion<f64>)>> {
    let r_max = pieces.iter().map(|p| p.radius).fold(0.0, f64::max);
    let h = 2.0 * r_max;
    let dims = [0, 1, 2].map(|k| (((hi[k] - lo[k]) / h).ceil() as usize).max(1));
    let mut cells: Vec<Vec<(V3, f64)>> = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
    let cell =
        |x: &V3| -> [usize; 3] { [0, 1, 2].map(|k| (((x[k] - lo[k]) / h).floor().max(0.0) as usize).min(dims[k] - 1)) };
    let lin = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    let mut order: Vec<usize> = (0..pieces.len()).collect();
    order.sort_by(|&a, &b| {
        let (pa, pb) = (&pieces[a], &pieces[b]);
        (pb.half_length() + pb.radius).total_cmp(&(pa.half_length() + pa.radius)).then(a.cmp(&b))
    });
    let mut out = vec![(V3::zeros(), UnitQuaternion::identity()); pieces.len()];
    let mut members: Vec<V3> = Vec::new();
    for &k in &order {
        let pc = pieces[k];
        let r = pc.radius;
        let hl = pc.half_length();
        let mut ok = false;
        for _ in 0..attempts {
            let q = if pc.members > 1 {
                let u: f64 = rng.random_range(-1.0..1.0);
                let phi: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let s = (1.0 - u * u).sqrt();
                let dir = V3::new(s * phi.cos(), s * phi.sin(), u);
                UnitQuaternion::rotation_between(&V3::x(), &dir).unwrap_or_else(UnitQuaternion::identity)
            } else {
                UnitQuaternion::identity()
            };
            let axis = q * V3::x();
            let ext = axis.abs() * hl + V3::repeat(r);
            let mut c = V3::zeros();
            let mut fits = true;
            for d in 0..3 {
                let (a, b) = (lo[d] + ext[d], hi[d] - ext[d]);
                if b < a {
                    fits = false;
                    break;
                }
                c[d] = if b > a { rng.random_range(a..b) } else { a };
            }
            if !fits {
                continue;
            }
            members.clear();
            for m in 0..pc.members {
                members.push(c + axis * (-hl + m as f64 * pc.spacing));
            }
            let free = members.iter().all(|x| {
                let cc = cell(x);
                for cz in cc[2].saturating_sub(1)..=(cc[2] + 1).min(dims[2] - 1) {
                    for cy in cc[1].saturating_sub(1)..=(cc[1] + 1).min(dims[1] - 1) {
                        for cx in cc[0].saturating_sub(1)..=(cc[0] + 1).min(dims[0] - 1) {
                            for (y, ro) in &cells[lin([cx, cy, cz])] {
                                if (x - y).norm_squared() < (r + ro) * (r + ro) {
                                    return false;
                                }
                            }
                        }
                    }
                }
                true
            });
            if free {
                for x in &members {
                    cells[lin(cell(x))].push((*x, r));
                }
                out[k] = (c, q);
                ok = true;
                break;
            }
        }
        anyhow::ensure!(
            ok,
            "heap placement failed after {attempts} attempts (lower insert_packing or raise insert_attempts)"
        );
    }
    Ok(out)
}

impl DepositionScene {
    /// The groove, domain and blade-gap geometry the layer is read in.
    pub fn layer_geometry(&self) -> layer::LayerGeometry {
        layer::LayerGeometry {
            x0: self.plate.x0,
            x1: self.plate.x1,
            depth: self.plate.depth,
            width: self.width,
            blade_gap: self.walls.blade.gap,
        }
    }

    /// Steps of the run up to the shortest relaxation (`relax_time_s`).
    pub fn total_steps(&self) -> u64 {
        self.phase_steps.iter().sum()
    }

    /// Most steps the run can take (relaxation up to `relax_max_time_s`).
    pub fn max_steps(&self) -> u64 {
        self.phase_steps[0] + self.phase_steps[1] + self.relax_max_steps
    }

    /// Run settle → sweep → relax, calling `progress(done, total)` every 1000 steps.
    pub fn run(self, progress: &mut dyn FnMut(u64, u64)) -> anyhow::Result<DepositionResult> {
        self.run_observed(progress, 0, &mut |_| {})
    }

    /// [`Self::run`], also calling `observe` after every `every`-th step (0: never) with the
    /// world, the walls and the blade's edge position (trajectory studies, tests).
    pub fn run_observed(
        mut self,
        progress: &mut dyn FnMut(u64, u64),
        every: u64,
        observe: &mut dyn FnMut(&StepView),
    ) -> anyhow::Result<DepositionResult> {
        let speed = self.blade_speed;
        let total = self.total_steps();
        let cap = self.max_steps();
        let dt = self.world.params.dt;
        let [settle, sweep, _] = self.phase_steps;
        let mut max_f: f64 = 0.0;
        let (mut max_lift, mut lifted) = (0.0f64, 0u64);
        let mut x_edge = self.blade_x_start;
        let g = self.world.params.gravity;
        let (gx0, gx1) = (self.plate.x0, self.plate.x1);
        let mut steps_run = 0;
        let mut final_speed = f64::NAN;
        for s in 0..cap {
            if s >= total && (s - total).is_multiple_of(REST_CHECK_EVERY) {
                final_speed = max_speed_over(&self.world, gx0, gx1);
                if final_speed < self.rest_speed {
                    break;
                }
            }
            steps_run = s + 1;
            let moving = s >= settle && s < settle + sweep;
            self.world.params.gravity = if s < settle { g * self.settle_gravity_factor } else { g };
            self.walls.blade.velocity.x = if moving { speed } else { 0.0 };
            self.world.step().map_err(|e| anyhow::anyhow!("deposition run: {e}"))?;
            if moving {
                x_edge += speed * dt;
            }
            self.walls.blade.x_edge = x_edge;
            self.walls.apply(&mut self.world);
            max_f = max_f.max(self.walls.blade_force.norm());
            if let Some(m) = self.mount.as_mut() {
                m.update(&mut self.walls.blade, &self.walls.blade_force, dt);
                max_lift = max_lift.max(m.lift);
                if m.lift > 0.0 {
                    lifted += 1;
                }
            }
            if every > 0 && (s + 1) % every == 0 {
                let phase = if s < settle {
                    Phase::Settle
                } else if s < settle + sweep {
                    Phase::Sweep
                } else {
                    Phase::Relax
                };
                observe(&StepView { step: s + 1, phase, world: &self.world, walls: &self.walls });
            }
            if (s + 1) % 1000 == 0 {
                progress(s + 1, cap);
            }
        }
        if steps_run == cap {
            final_speed = max_speed_over(&self.world, gx0, gx1);
        }
        self.world.check().map_err(|e| anyhow::anyhow!("deposition run: {e}"))?;
        let p = &self.world.particles;
        let mut slots = Vec::new();
        self.world.slots_by_id(&mut slots);
        let positions = slots.iter().map(|&s| [p.pos[s].x, p.pos[s].y, p.pos[s].z]).collect();
        let radii = slots.iter().map(|&s| p.radius[s]).collect();
        let material = slots.iter().map(|&s| p.material[s]).collect();
        Ok(DepositionResult {
            positions,
            radii,
            material,
            counts: self.counts,
            spheres: p.len(),
            dt,
            steps: steps_run,
            max_blade_force: max_f,
            final_max_speed: final_speed,
            at_rest: final_speed < self.rest_speed,
            max_blade_lift: max_lift,
            lifted_steps: lifted,
            press_force: self.mount.map_or(0.0, |m| m.press_force),
        })
    }
}
