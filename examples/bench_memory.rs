//! Memory budget of the engine's buffers for one scene: runs the scene (or its first
//! STEPS steps) and prints `World::memory_bytes` per particle, with the pair counts.
//!
//! ```text
//! RAYON_NUM_THREADS=1 cargo run --release --example bench_memory -- FILE.toml [STEPS]
//! ```

use anyhow::{Context, Result};
use std::path::Path;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args.first().context("usage: bench_memory FILE.toml [STEPS]")?;
    let mut scene = repro::scenes::load_scene(Path::new(file))?;
    let steps = match args.get(1) {
        Some(s) => s.parse::<u64>().context("STEPS")?,
        None => scene.steps,
    };
    let w = &mut scene.world;
    for _ in 0..steps {
        w.step()?;
    }
    let n = w.particles.len().max(1) as f64;
    let mut total = 0;
    println!("{file}: {} particles after {steps} steps, {} threads", w.particles.len(), rayon::current_num_threads());
    for (name, b) in w.memory_bytes() {
        println!("{name:<36} {b:>12} B {:>8.1} B/particle", b as f64 / n);
        total += b;
    }
    println!("{:<36} {total:>12} B {:>8.1} B/particle", "total", total as f64 / n);
    let mut contacts = 0usize;
    w.for_each_contact(|_| contacts += 1);
    println!(
        "listed pairs {:.2} / particle, contacts {:.2} / particle",
        w.listed_pairs() as f64 / n,
        contacts as f64 / n
    );
    Ok(())
}
