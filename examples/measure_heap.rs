//! Read the angle of repose of a heap with `repro::measure` (the benchmark's cross-check
//! of `bench/liggghts/aor_from_dump.py`).
//!
//! ```text
//! cargo run --release --example measure_heap -- FILE [--radius R | --radii CSV] [--json OUT]
//! ```
//! FILE is a LIGGGHTS `dump custom` file (its last snapshot; columns x y z and radius) or a
//! repro `particles.csv` (its last step; radii from `--radii`, a CSV with a `radius`
//! column in particle-id order, or a constant `--radius`). Prints a one-line summary and
//! optionally writes the whole reading as JSON.

use anyhow::{bail, Context, Result};
use repro::measure::{angle_of_repose, AorParams};
use std::collections::HashMap;

fn read_dump(text: &str) -> Result<(Vec<[f64; 3]>, Vec<f64>)> {
    let lines: Vec<&str> = text.lines().collect();
    let s = lines.iter().rposition(|l| l.starts_with("ITEM: TIMESTEP")).context("no ITEM: TIMESTEP")?;
    let n: usize = lines[s + 3].trim().parse()?;
    let h = (s..lines.len()).find(|&i| lines[i].starts_with("ITEM: ATOMS")).context("no ITEM: ATOMS")?;
    let cols: Vec<&str> = lines[h].split_whitespace().skip(2).collect();
    let col = |c: &str| cols.iter().position(|&x| x == c).with_context(|| format!("no column {c}"));
    let (ix, iy, iz, ir) = (col("x")?, col("y")?, col("z")?, col("radius")?);
    let mut pos = Vec::with_capacity(n);
    let mut rad = Vec::with_capacity(n);
    for l in &lines[h + 1..h + 1 + n] {
        let v: Vec<f64> = l.split_whitespace().map(|t| t.parse()).collect::<Result<_, _>>()?;
        pos.push([v[ix], v[iy], v[iz]]);
        rad.push(v[ir]);
    }
    Ok((pos, rad))
}

fn read_repro_csv(path: &str, radius: Option<f64>, radii: Option<&str>) -> Result<(Vec<[f64; 3]>, Vec<f64>)> {
    let mut rdr = csv::Reader::from_path(path)?;
    let hdr = rdr.headers()?.clone();
    let c = |name: &str| hdr.iter().position(|h| h == name).with_context(|| format!("{path}: no column {name}"));
    let (cs, ci, cx, cy, cz) = (c("step")?, c("id")?, c("x")?, c("y")?, c("z")?);
    let mut last: Option<u64> = None;
    let mut rows: Vec<(usize, [f64; 3])> = Vec::new();
    for r in rdr.records() {
        let r = r?;
        let step: u64 = r[cs].parse()?;
        if last != Some(step) {
            last = Some(step);
            rows.clear();
        }
        rows.push((r[ci].parse()?, [r[cx].parse()?, r[cy].parse()?, r[cz].parse()?]));
    }
    rows.sort_by_key(|r| r.0);
    let rad: Vec<f64> = match (radius, radii) {
        (Some(r), _) => vec![r; rows.len()],
        (None, Some(f)) => {
            let mut rr = csv::Reader::from_path(f)?;
            let h = rr.headers()?.clone();
            let k = h.iter().position(|x| x == "radius").context("radii file: no radius column")?;
            let all: Vec<f64> = rr.records().map(|r| Ok(r?[k].parse()?)).collect::<Result<_>>()?;
            rows.iter().map(|(i, _)| all[*i]).collect()
        }
        _ => bail!("a particles.csv needs --radius or --radii"),
    };
    Ok((rows.into_iter().map(|r| r.1).collect(), rad))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args.first().context("usage: measure_heap FILE [--radius R | --radii CSV] [--json OUT]")?;
    let mut opt: HashMap<&str, &str> = HashMap::new();
    for w in args[1..].chunks(2) {
        if w.len() == 2 {
            opt.insert(w[0].as_str(), w[1].as_str());
        }
    }
    let text = std::fs::read_to_string(file).with_context(|| file.clone())?;
    let (pos, rad) = if text.starts_with("ITEM:") {
        read_dump(&text)?
    } else {
        let radius = opt.get("--radius").map(|s| s.parse()).transpose()?;
        read_repro_csv(file, radius, opt.get("--radii").copied())?
    };
    let a = angle_of_repose(&pos, &rad, &AorParams::default())?;
    let dirs: Vec<String> = a
        .directions
        .iter()
        .map(|d| {
            format!("{} {}", d.direction.label(), d.fit.as_ref().map_or("-".into(), |f| format!("{:.2}", f.angle_deg)))
        })
        .collect();
    println!(
        "AOR {:.2} deg (R2 {:.4}, window r {:.1}..{:.1} mm, H {:.3} mm); directions {}; mean {:.2} +- {:.2}",
        a.overall.angle_deg,
        a.overall.r2,
        a.overall.r_from * 1e3,
        a.overall.r_to * 1e3,
        a.overall.h_max * 1e3,
        dirs.join(", "),
        a.direction_mean_deg,
        a.direction_std_deg
    );
    if let Some(out) = opt.get("--json") {
        std::fs::write(out, serde_json::to_string_pretty(&a)?)?;
    }
    Ok(())
}
