//! Eq. 27 on the paper's printed coded response surface (Eq. 26), from data.
//!
//! ```text
//! cargo run --release --example ga_eq26 -- COEFFS.csv --target 34.23 \
//!     [--seeds 30] [--reference=-0.169,0.008,-0.581] [--svg out.svg] [--tolerance 1e-6]
//! ```
//!
//! COEFFS.csv (`#` comments allowed) has a column `term` and a column
//! `coefficient` (or `coef` / `value`). A term is `intercept` (or `1`), a product
//! of factor letters (`A`, `AB`, `AA`) or a square (`A^2`, `A2`). Factors are
//! coded in [−1, 1]. The GA minimises (ŷ(x) − target)² from each seed and prints
//! every solution and the per-variable spread; `--reference` (e.g. Table 10's
//! printed optimum) is evaluated and overlaid on the figure.

use clap::Parser;
use repro::ga::{minimize_many, solution_figure, GaParams};
use std::collections::BTreeMap;

#[derive(Parser)]
struct Args {
    /// CSV of coded coefficients.
    coeffs: std::path::PathBuf,
    /// Target response (Eq. 27's right-hand value).
    #[arg(long)]
    target: f64,
    /// Number of seeds (0, 1, …).
    #[arg(long, default_value_t = 30)]
    seeds: u64,
    /// Reference point in coded units, comma-separated.
    #[arg(long)]
    reference: Option<String>,
    /// Write the solution figure here.
    #[arg(long)]
    svg: Option<std::path::PathBuf>,
    /// GA function tolerance (MATLAB default 1e-6).
    #[arg(long, default_value_t = 1e-6)]
    tolerance: f64,
}

/// A polynomial term: exponent of each factor letter, and its coefficient.
struct Term {
    powers: Vec<u32>,
    coef: f64,
}

fn parse_term(t: &str, letters: &mut Vec<char>) -> anyhow::Result<Vec<(usize, u32)>> {
    let t = t.trim();
    if t.eq_ignore_ascii_case("intercept") || t == "1" || t.eq_ignore_ascii_case("const") {
        return Ok(vec![]);
    }
    let chars: Vec<char> = t.chars().filter(|c| !c.is_whitespace() && *c != '*' && *c != '·').collect();
    let mut out: Vec<(usize, u32)> = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        anyhow::ensure!(c.is_ascii_uppercase(), "term `{t}`: unexpected `{c}`");
        let idx = letters.iter().position(|&l| l == c).unwrap_or_else(|| {
            letters.push(c);
            letters.len() - 1
        });
        i += 1;
        let mut p = 1;
        if i < chars.len() && (chars[i] == '^' || chars[i].is_ascii_digit()) {
            if chars[i] == '^' {
                i += 1;
            }
            let start = i;
            while i < chars.len() && chars[i].is_ascii_digit() {
                i += 1;
            }
            p = chars[start..i].iter().collect::<String>().parse()?;
        }
        out.push((idx, p));
    }
    Ok(out)
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let mut rdr = csv::ReaderBuilder::new().comment(Some(b'#')).trim(csv::Trim::All).from_path(&a.coeffs)?;
    let head = rdr.headers()?.clone();
    let col = |names: &[&str]| head.iter().position(|h| names.iter().any(|n| h.eq_ignore_ascii_case(n)));
    let ti = col(&["term"]).ok_or_else(|| anyhow::anyhow!("no `term` column"))?;
    let ci = col(&["coefficient", "coef", "value"]).ok_or_else(|| anyhow::anyhow!("no `coefficient` column"))?;
    let mut letters = Vec::new();
    let mut raw = Vec::new();
    for r in rdr.records() {
        let r = r?;
        raw.push((parse_term(&r[ti], &mut letters)?, r[ci].parse::<f64>()?));
    }
    let mut order: Vec<char> = letters.clone();
    order.sort();
    let remap: BTreeMap<usize, usize> =
        letters.iter().enumerate().map(|(i, l)| (i, order.iter().position(|o| o == l).expect("letter"))).collect();
    let n = order.len();
    let terms: Vec<Term> = raw
        .into_iter()
        .map(|(f, coef)| {
            let mut powers = vec![0; n];
            for (i, p) in f {
                powers[remap[&i]] += p;
            }
            Term { powers, coef }
        })
        .collect();
    let yhat = |x: &[f64]| -> f64 {
        terms.iter().map(|t| t.coef * t.powers.iter().zip(x).map(|(&p, xi)| xi.powi(p as i32)).product::<f64>()).sum()
    };
    let target = a.target;
    let obj = |x: &[f64]| (yhat(x) - target).powi(2);
    let (lo, hi) = (vec![-1.0; n], vec![1.0; n]);
    let params = GaParams { function_tolerance: a.tolerance, ..GaParams::default() };
    let seeds: Vec<u64> = (0..a.seeds).collect();
    let set = minimize_many(&obj, &lo, &hi, &params, &seeds);
    let names: Vec<String> = order.iter().map(|c| c.to_string()).collect();
    println!("factors: {names:?}; {} terms; target {target}", terms.len());
    println!("seed,{},yhat,objective,generations,stop", names.join(","));
    for r in &set.runs {
        let xs: Vec<String> = r.best_x.iter().map(|v| format!("{v:.4}")).collect();
        println!("{},{},{:.5},{:.3e},{},{:?}", r.seed, xs.join(","), yhat(&r.best_x), r.best_f, r.generations, r.stop);
    }
    for (i, nm) in names.iter().enumerate() {
        let s = &set.spread;
        println!("{nm}: min {:.3} max {:.3} mean {:.3} std {:.3}", s.min[i], s.max[i], s.mean[i], s.std[i]);
    }
    let reference: Option<Vec<f64>> =
        a.reference.as_deref().map(|s| s.split(',').map(|v| v.trim().parse()).collect()).transpose()?;
    if let Some(r) = &reference {
        anyhow::ensure!(r.len() == n, "--reference needs {n} values");
        println!("reference {r:?}: yhat {:.5}, objective {:.3e}", yhat(r), obj(r));
    }
    if let Some(p) = &a.svg {
        let nm: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        solution_figure(&set, &nm, &lo, &hi, reference.as_deref().map(|r| ("paper (Table 10)", r))).write_svg(p)?;
    }
    Ok(())
}
