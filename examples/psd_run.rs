//! Run the `psd` stage outside the pipeline: `cargo run --example psd_run -- OUT_DIR`.
//! Uses `paper_tables/` of the working directory and `stages/psd.toml` (or the
//! parameter file given as a second argument).
use repro::pipeline::{Params, Stage, StageContext};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).ok_or_else(|| anyhow::anyhow!("usage: psd_run OUT_DIR"))?);
    std::fs::create_dir_all(&out)?;
    let pfile = std::env::args().nth(2).unwrap_or_else(|| "stages/psd.toml".into());
    let table: toml::Table = std::fs::read_to_string(&pfile)?.parse()?;
    let ctx = StageContext::new(Params::new(table, pfile), out, BTreeMap::new(), "paper_tables".into(), true);
    repro::stages::psd::Psd.check(ctx.params())?;
    repro::stages::psd::Psd.run(&ctx)
}
