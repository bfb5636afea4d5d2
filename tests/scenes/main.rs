//! The built-in scenes and the scene-file runner: AOR (cylinder, funnel, factory), poured bulk density, deposition, scene files.
//!
//! One test crate per area (each links the library once); one module per subject.

#[path = "../common/mod.rs"]
mod common;

mod aor_factory;
mod aor_funnel;
mod aor_mapping;
mod aor_scene;
mod bond_numbers;
mod bulk_density_funnel;
mod deposition_contacts;
mod deposition_jam;
mod deposition_layer;
mod deposition_scene;
mod deposition_walls;
mod scene_examples;
mod scene_run;
