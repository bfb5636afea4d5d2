//! DEM scenes: the TOML scene format run by `repro scene` (documented in
//! `docs/scene.md`) and the built-in experiments.
//!
//! - [`mod@format`]: the serde structures of a scene file (version 1);
//! - [`assemble`]: validation and construction of the [`crate::dem::World`];
//! - [`output`]: CSV, VTK and ParaView series writers;
//! - [`tilting_plane`]: the built-in tilting-plane friction experiment;
//! - [`deposition`]: blade deposition of a powder layer over a groove (Section 3.2);
//! - [`powder_model`]: the simulated powder, one value every powder scene takes;
//! - [`air`]: still air, the drag a pour or the deposition can run in;
//! - [`bond`]: the granular Bond number and the rule that keeps it from scene to scene;
//! - [`aor`], [`funnel`], [`factory`]: the angle-of-repose scenes (ISO 4324 funnel, the
//!   factory pour, lifting cylinder), on a [`rough_base`] by default, read into a
//!   [`heap`];

pub mod air;
pub mod aor;
pub mod assemble;
pub mod bond;
pub mod contact_table;
pub mod deposition;
pub mod factory;
pub mod format;
pub mod funnel;
pub mod heap;
pub mod output;
pub mod powder_bulk_density;
pub mod powder_mix;
pub mod powder_model;
pub mod profile;
pub mod rough_base;
pub mod tilting_plane;

use crate::dem::world::Timings;
use crate::error::InputError;
use crate::limits::CostLimits;
use profile::{PhaseProfile, PhaseRow};
use std::path::Path;
use std::time::{Duration, Instant};

/// How [`run_scene_file_with`] runs a scene file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SceneRunOptions {
    /// No progress bar, no summary line.
    pub quiet: bool,
    /// Print the phase table ([`profile`]) to stderr and write `phases.csv` beside the
    /// outputs (printed even when quiet: it was asked for).
    pub profile_phases: bool,
}

/// Parse and validate a scene file without running it (default [`CostLimits`]).
pub fn load_scene(path: &Path) -> anyhow::Result<assemble::Scene> {
    load_scene_with(path, &CostLimits::default())
}

/// Parse and validate a scene file without running it; a scene whose estimated cost is
/// beyond `limits` is refused before any particle is placed.
pub fn load_scene_with(path: &Path, limits: &CostLimits) -> anyhow::Result<assemble::Scene> {
    let fname = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::new(&fname, "", format!("cannot read the scene file: {e}")))?;
    let scene: format::SceneFile = toml::from_str(&text).map_err(|e: toml::de::Error| {
        InputError::new(&fname, "", e.to_string().split_whitespace().collect::<Vec<_>>().join(" "))
    })?;
    Ok(assemble::assemble_with(&scene, path, limits)?)
}

/// Run the scene file `path` under the default [`CostLimits`]: see [`run_scene_file_with`].
pub fn run_scene_file(path: &Path, out: &Path, quiet: bool) -> anyhow::Result<()> {
    run_scene_file_with(path, out, SceneRunOptions { quiet, profile_phases: false }, &CostLimits::default())
}

/// Run the scene file `path` and write `particles.csv` and `contacts.csv`
/// (and VTK snapshots, `thermo.csv`) into `out`. Bad input (the file, a cost beyond
/// `limits`, an output directory that cannot be made or written) is returned as an
/// [`crate::error::InputError`] inside the `anyhow::Error`, before anything is
/// written. The directory holds a file `INCOMPLETE` from the start of the run until its
/// end, so a killed run is marked; a blow-up stops the run, leaves what was written with
/// `INCOMPLETE` holding the reason, and returns the error. A scene without an energy
/// source (no moving wall, no adhesion) runs with the energy-growth check on
/// (`sim.energy_growth_limit`, docs/scene.md). `opts` asks for quiet and for the phase
/// table ([`SceneRunOptions`]).
pub fn run_scene_file_with(path: &Path, out: &Path, opts: SceneRunOptions, limits: &CostLimits) -> anyhow::Result<()> {
    let quiet = opts.quiet;
    let t_start = Instant::now();
    let mut scene = load_scene_with(path, limits)?;
    crate::error::check_output_dir(out, "--out")?;
    let t_assembly = t_start.elapsed();
    // The engine's clocks already ran while the world was built (first list, first forces):
    // that is part of the assembly row.
    let timings_at_start = scene.world.timings;
    let mut t_output = Duration::ZERO;
    let o = scene.output.clone();
    let mut w = output::SceneWriter::new(out, o.particles, o.contacts, o.thermo, o.vtk)?;
    let steps = scene.steps;
    let every = scene.output_every;
    let world = &mut scene.world;
    if let Some(f) = scene.energy_growth_limit {
        world.set_energy_growth_limit(Some(f));
    }
    if !o.final_only {
        let t = Instant::now();
        w.write(world)?;
        t_output += t.elapsed();
    }
    let pb = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(steps) };
    let mut s = 0;
    while s < steps {
        // Up to the next output, progress tick or the end, in one call (fused steps).
        let next = [steps, (s / 1000 + 1) * 1000, if o.final_only { steps } else { (s / every + 1) * every }];
        let n = next.into_iter().min().unwrap_or(steps) - s;
        if let Err(e) = world.steps(n) {
            let msg = format!("{}: {e}", path.display());
            w.mark_incomplete(&msg)?;
            pb.abandon();
            anyhow::bail!("{msg}; outputs in {} are INCOMPLETE", out.display());
        }
        s += n;
        if (!o.final_only && s.is_multiple_of(every)) || s == steps {
            if s == steps {
                if let Err(e) = world.check() {
                    let msg = format!("{}: {e}", path.display());
                    w.mark_incomplete(&msg)?;
                    anyhow::bail!("{msg}; outputs in {} are INCOMPLETE", out.display());
                }
            }
            let t = Instant::now();
            w.write(world)?;
            t_output += t.elapsed();
        }
        if s.is_multiple_of(1000) {
            pb.set_position(s);
        }
    }
    pb.finish_and_clear();
    let t = Instant::now();
    w.finish()?;
    t_output += t.elapsed();
    if opts.profile_phases {
        let p = PhaseProfile {
            title: path.display().to_string(),
            particles: world.particles.len(),
            steps,
            threads: rayon::current_num_threads(),
            wall: t_start.elapsed().as_secs_f64(),
            rows: phase_rows(&world.timings, &timings_at_start, world.rebuilds(), t_assembly, t_output),
        };
        eprint!("{}", p.to_text());
        p.write_csv(out)?;
    }
    if !quiet {
        let t = world.timings;
        eprintln!(
            "scene {}: {} particles, {} steps, {} rebuilds; time integrate {:.2?}, neighbour {:.2?}, pairs {:.2?}, gather {:.2?}",
            path.display(),
            world.particles.len(),
            steps,
            world.rebuilds(),
            t.integrate,
            t.neighbour,
            t.pairs,
            t.gather
        );
    }
    Ok(())
}

/// The rows of the phase table: the scene's input and output, and the engine's clocks
/// since `start` (the clocks when the world was built).
fn phase_rows(t: &Timings, start: &Timings, rebuilds: u64, assembly: Duration, output: Duration) -> Vec<PhaseRow> {
    let d = |a: Duration, b: Duration| a.saturating_sub(b);
    vec![
        PhaseRow::phase("scene input and assembly (insertion, clumps, first forces)", assembly, String::new()),
        PhaseRow::phase(
            "neighbour-list rebuilds",
            d(t.neighbour, start.neighbour),
            format!("{rebuilds} rebuilds in all"),
        ),
        PhaseRow::phase(
            "first half kick + drift pass (steps not fused)",
            d(t.integrate, start.integrate),
            String::new(),
        ),
        PhaseRow::phase("force sweep (pairs, walls, second half kick)", d(t.pairs, start.pairs), String::new()),
        PhaseRow::phase("clump reduction and kick", d(t.gather, start.gather), String::new()),
        PhaseRow::phase("NaN / blow-up checks", d(t.check, start.check), String::new()),
        PhaseRow::phase("output files", output, String::new()),
    ]
}
