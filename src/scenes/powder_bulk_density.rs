//! Poured bulk density (paper §3.1 (3), Fig. 5), scaled down: the powder is inserted
//! loose and at rest in a column above a cylindrical cup (a vertical glass cylinder of
//! radius R_cup standing on a glass floor), falls into it, settles, and is "struck off"
//! at the cup's rim height H_cup: the bulk density is the solid mass inside
//! r < R_cup, 0 ≤ z < H_cup (spheres cut exactly by the rim plane, see
//! `crate::measure::bulk_density`) divided by the cup volume. The funnel above the
//! cylinder of Fig. 5 is emulated by the free fall from the insertion column (no cone
//! walls in the engine yet). Lengths are in units of d, the median scaled PEEK diameter.

use super::aor::{max_speed, DemReduction, PlacedSummary, Solids};
use super::contact_table::{ContactTable, Phase};
use super::powder_mix::{draw_grains, peek_median_diameter, place_grains, MixScaling, Powder};
use crate::dem::clump::Bodies;
use crate::dem::insertion::Region;
use crate::dem::{Particles, SimParams, Wall, WallShape, World, V3};
use crate::error::{check_closed, check_positive, FieldError, Validate};
use crate::measure::{bulk_density, BulkDensityParams, BulkDensityReading, CylinderRegion};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Geometry and schedule of the poured-bulk-density scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BulkScene {
    /// Cup radius, in d.
    pub cup_radius: f64,
    /// Cup height (strike-off level), in d.
    pub cup_height: f64,
    /// Powder poured, as a multiple of what fills the cup at a solid fraction of 0.6.
    pub overfill: f64,
    /// Solid fraction of the loose insertion column.
    pub insert_fraction: f64,
    /// Drop height of the column's bottom above the cup rim, in d.
    pub drop_height: f64,
    /// Longest simulated time, s.
    pub max_time: f64,
    /// Shortest simulated time, s.
    pub min_time: f64,
    /// At rest when every particle is slower than this, m/s.
    pub rest_speed: f64,
}

impl Validate for BulkScene {
    fn validate(&self) -> Result<(), FieldError> {
        check_closed("cup_radius", self.cup_radius, 2.0, 1000.0)?;
        check_closed("cup_height", self.cup_height, 2.0, 1000.0)?;
        check_closed("overfill", self.overfill, 1.0, 5.0)?;
        check_closed("insert_fraction", self.insert_fraction, 0.01, 0.4)?;
        check_closed("drop_height", self.drop_height, 0.0, 1000.0)?;
        check_positive("max_time", self.max_time)?;
        check_closed("min_time", self.min_time, 0.0, self.max_time)?;
        check_positive("rest_speed", self.rest_speed)
    }
}

/// Result of one poured-bulk-density run.
#[derive(Debug, Clone, Serialize)]
pub struct BulkRun {
    /// The measurement (bulk density in kg/m³, packing fraction).
    pub reading: BulkDensityReading,
    /// Median scaled PEEK diameter d, m.
    pub d: f64,
    /// Steps taken.
    pub steps: u64,
    /// Whether the rest criterion was met.
    pub at_rest: bool,
    /// Grains placed.
    pub placed: PlacedSummary,
}

/// Run one poured-bulk-density case.
#[allow(clippy::too_many_arguments)]
pub fn run_bulk_density(
    scene: &BulkScene,
    red: &DemReduction,
    mix: &MixScaling,
    solids: &Solids,
    powder: &Powder,
    contacts: &ContactTable,
    seed: u64,
) -> anyhow::Result<BulkRun> {
    scene.validate().map_err(|e| anyhow::anyhow!("bulk-density scene: {e}"))?;
    let d = peek_median_diameter(powder, mix);
    anyhow::ensure!(d.is_finite() && d > 0.0, "no PEEK diameter within the cut-offs");
    let (rc, hc) = (scene.cup_radius * d, scene.cup_height * d);
    let solid_volume = scene.overfill * 0.6 * PI * rc * rc * hc;
    let grains = draw_grains(powder, mix, solid_volume, seed)?;
    let rmax = grains.iter().map(|g| g.bounding_radius()).fold(0.0, f64::max);
    let z0 = hc + scene.drop_height * d;
    let region_h = super::aor::bounding_volume(&grains) / (scene.insert_fraction * PI * rc * rc);
    let region = Region::Cylinder { center: V3::zeros(), radius: rc, z_min: z0, z_max: z0 + region_h + 2.0 * rmax };
    let mut particles = Particles::default();
    let mut bodies = Bodies::default();
    let placed =
        place_grains(&grains, &region, (powder.peek_density, powder.cf_density), seed, &mut particles, &mut bodies)?;
    let materials = red.materials(solids);
    let dt = red.time_step(&particles, &materials);
    let g = Phase::Glass.index();
    let walls = vec![
        Wall { shape: WallShape::Plane { point: V3::zeros(), normal: V3::z() }, material: g, until_step: None },
        Wall {
            shape: WallShape::Cylinder { point: V3::zeros(), axis: V3::z(), radius: rc },
            material: g,
            until_step: None,
        },
    ];
    let table = contacts.interaction_table(materials.clone(), red.gamma_scale(mix.coarse_graining));
    let params = SimParams { dt, rolling: red.rolling(), ..SimParams::default() };
    let mut w = World::with_bodies(particles, bodies, walls, table, params)?;
    let (max_steps, min_steps) = ((scene.max_time / dt).ceil() as u64, (scene.min_time / dt).ceil() as u64);
    let mut at_rest = false;
    let mut k = 0u64;
    while k < max_steps {
        w.step()?;
        k += 1;
        if k >= min_steps && k.is_multiple_of(200) && max_speed(&w) < scene.rest_speed {
            at_rest = true;
            break;
        }
    }
    w.check()?;
    let p = &w.particles;
    let pos: Vec<[f64; 3]> = p.pos.iter().map(|x| [x.x, x.y, x.z]).collect();
    let dens: Vec<f64> = p.material.iter().map(|&m| materials[m as usize].density).collect();
    let region = CylinderRegion { centre: [0.0, 0.0], radius: rc, z_bottom: 0.0, z_top: hc };
    let reading = bulk_density(&pos, &p.radius, &dens, &region, &BulkDensityParams::default())?;
    Ok(BulkRun { reading, d, steps: w.step_count(), at_rest, placed: PlacedSummary::from(&placed) })
}
