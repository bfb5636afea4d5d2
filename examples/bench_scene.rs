//! Run one scene file, like `repro scene FILE.toml --out DIR`, for the benchmark driver
//! (`bench/compare.sh` uses it while the `repro` binary has no `scene` verb, or when
//! `SCENE_RUNNER=example`).
//!
//! ```text
//! cargo run --release --example bench_scene -- FILE.toml --out DIR
//! ```
//! Threads: `RAYON_NUM_THREADS`.

use anyhow::{bail, Context, Result};
use std::path::Path;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (file, out) = match args.as_slice() {
        [f, o, d] if o == "--out" => (f, d),
        _ => bail!("usage: bench_scene FILE.toml --out DIR"),
    };
    repro::scenes::run_scene_file(Path::new(file), Path::new(out), false).with_context(|| format!("scene {file}"))
}
