//! Checks of the Plackett–Burman screening: Table 6 (is it the cyclic PB design, coded from
//! Table 2's levels?) and Table 7 (every SS, df, MS, F, p, R², adjusted R² recomputed from
//! Table 6 by a main-effect fit with the three dummy columns as error).

use crate::audit::compare::{compare, decided, rounding_bound};
use crate::audit::inputs::{AnovaRowPrinted, PaperInputs};
use crate::audit::params::AuditParams;
use crate::doe::coding::FactorRange;
use crate::doe::plackett_burman::{main_effect_anova, plackett_burman};
use crate::pipeline::records::AuditRecord;
use crate::stats::anova::Anova;

/// Table 6 coded: X0..X7 coded with Table 2's ranges, then the dummies A, B, C as printed.
pub fn coded_table6(inp: &PaperInputs) -> anyhow::Result<Vec<Vec<f64>>> {
    let ranges: Vec<FactorRange> = (0..8)
        .map(|i| inp.factor(&format!("X{i}")).map(|f| FactorRange::new(f.symbol.clone(), f.low, f.high)))
        .collect::<anyhow::Result<_>>()?;
    Ok(inp
        .pb
        .iter()
        .map(|r| {
            let mut row: Vec<f64> = r.factors().iter().zip(&ranges).map(|(&x, f)| f.to_coded(x)).collect();
            row.extend([r.A, r.B, r.C]);
            row
        })
        .collect())
}

/// The main-effect ANOVA of Table 6 (factors X0..X7, dummies as error) for responses `y`.
pub fn table7_anova(coded: &[Vec<f64>], y: &[f64]) -> anyhow::Result<Anova> {
    let names = ["X0", "X1", "X2", "X3", "X4", "X5", "X6", "X7"];
    let f: Vec<Vec<f64>> = coded.iter().map(|r| r[..8].to_vec()).collect();
    Ok(main_effect_anova(&f, y, &names)?)
}

/// Table 6 structure checks.
pub fn table6(inp: &PaperInputs) -> anyhow::Result<Vec<AuditRecord>> {
    let coded = coded_table6(inp)?;
    let mut out = Vec::new();
    let n_cells = coded.len() * 11;
    let on_level = coded.iter().flatten().filter(|v| (v.abs() - 1.0).abs() < 1e-9).count();
    out.push(decided(
        "Table 6 / levels",
        n_cells as f64,
        on_level as f64,
        on_level == n_cells,
        "Cells of Table 6 (X0..X7 coded with Table 2's low/high, plus dummies A, B, C) lying exactly at -1 or +1.",
    ));
    let pb = plackett_burman(12).map_err(anyhow::Error::msg)?;
    let signs: Vec<Vec<i8>> = coded.iter().map(|r| r.iter().map(|&v| if v > 0.0 { 1 } else { -1 }).collect()).collect();
    let matching = signs.iter().zip(&pb.rows).filter(|(a, b)| a == b).count();
    out.push(decided(
        "Table 6 / rows equal to the cyclic Plackett-Burman N=12 design",
        coded.len() as f64,
        matching as f64,
        matching == coded.len() && coded.len() == 12,
        "Row 1 is the PB (1946) generator + + - + + + - - - + -, rows 2-11 its cyclic right shifts, row 12 all -; columns in the order X0..X7, A, B, C.",
    ));
    let mut max_dot = 0i32;
    for a in 0..11 {
        for b in a + 1..11 {
            let d: i32 = signs.iter().map(|r| r[a] as i32 * r[b] as i32).sum();
            max_dot = max_dot.max(d.abs());
        }
    }
    out.push(decided(
        "Table 6 / column orthogonality",
        0.0,
        max_dot as f64,
        max_dot == 0,
        "Largest |sum of products| over the 55 column pairs of the coded Table 6.",
    ));
    Ok(out)
}

fn pick(a: &Anova, source: &str, col: &str) -> f64 {
    let nan = f64::NAN;
    match (source, col) {
        ("R2", _) => a.r2,
        ("AdjR2", _) => a.adj_r2,
        _ => a
            .row(source)
            .map(|r| match col {
                "Sum of squares" => r.sum_sq,
                "df" => r.df as f64,
                "Mean square" => r.mean_sq.unwrap_or(nan),
                "F-value" => r.f_value.unwrap_or(nan),
                "p-value" => r.p_value.unwrap_or(nan),
                _ => nan,
            })
            .unwrap_or(nan),
    }
}

/// Compare every printed cell of an ANOVA table with a recomputation; `refit` recomputes the
/// ANOVA for perturbed responses (for the input-rounding bound), `half` holds each response's
/// rounding half-width.
#[allow(clippy::too_many_arguments)]
pub fn compare_anova(
    table: &str,
    printed: &[AnovaRowPrinted],
    a: &Anova,
    refit: &dyn Fn(&[f64]) -> Option<Anova>,
    y: &[f64],
    half: &[f64],
    p: &AuditParams,
    note: &str,
) -> Vec<AuditRecord> {
    let mut out = Vec::new();
    for row in printed {
        let mut cells = vec![];
        if row.source == "R2" || row.source == "AdjR2" {
            cells.push((if row.source == "R2" { "R2" } else { "Adjusted R2" }, Some(row.sum_sq)));
        } else {
            cells.push(("Sum of squares", Some(row.sum_sq)));
            cells.push(("df", row.df));
            cells.push(("Mean square", row.mean_sq));
            cells.push(("F-value", row.f_value));
            cells.push(("p-value", row.p_value));
        }
        for (col, val) in cells {
            let Some(v) = val else { continue };
            let r = pick(a, &row.source, col);
            let bound = if col == "df" {
                0.0
            } else {
                rounding_bound(&|yy: &[f64]| refit(yy).map(|b| pick(&b, &row.source, col)).unwrap_or(f64::NAN), y, half)
            };
            let loc = if row.source == "R2" || row.source == "AdjR2" {
                format!("{table} / {col}")
            } else {
                format!("{table} / {} / {col}", row.source)
            };
            out.push(compare(loc, v, r, bound, p.ulp_slack, note));
        }
        // The printed p against the printed F (independent of the data).
        if let (Some(fv), Some(pv), Some(dfv)) = (row.f_value, row.p_value, row.df) {
            let df_res = a.df_residual as f64;
            let pf = |x: &[f64]| crate::stats::fdist::f_sf(x[0], dfv.value, df_res);
            let b = rounding_bound(&pf, &[fv.value], &[fv.half_ulp()]);
            out.push(compare(
                format!("{table} / {} / p-value from the printed F-value", row.source),
                pv,
                pf(&[fv.value]),
                b,
                p.ulp_slack,
                format!(
                    "P(F({}, {}) > printed F); tolerance includes the rounding of the printed F.",
                    dfv.value, df_res
                ),
            ));
        }
        if let (Some(remark), Some(_)) = (&row.remark, row.p_value) {
            if row.source != "R2" && row.source != "AdjR2" {
                let paper_sig = remark.trim() == "significant";
                let pv = pick(a, &row.source, "p-value");
                let ours = pv < p.alpha;
                out.push(decided(
                    format!("{table} / {} / significance", row.source),
                    if paper_sig { 1.0 } else { 0.0 },
                    if ours { 1.0 } else { 0.0 },
                    paper_sig == ours,
                    format!("1 = significant (p < {}); recomputed p = {}.", p.alpha, crate::audit::compare::sig(pv, 4)),
                ));
            }
        }
    }
    out
}

/// Table 7 recomputed from Table 6. Returns the records and the recomputed ANOVA.
pub fn table7(inp: &PaperInputs, p: &AuditParams) -> anyhow::Result<(Vec<AuditRecord>, Anova)> {
    let coded = coded_table6(inp)?;
    let y: Vec<f64> = inp.pb.iter().map(|r| r.aor_deg.value).collect();
    let half: Vec<f64> = inp.pb.iter().map(|r| r.aor_deg.half_ulp()).collect();
    let a = table7_anova(&coded, &y)?;
    let refit = |yy: &[f64]| table7_anova(&coded, yy).ok();
    let note = "Main-effect model of X0..X7 on Table 6 coded with Table 2's levels; the dummies A, B, C are left out so their 3 df form the residual; Type III SS; p from F(df, 3).";
    let recs = compare_anova("Table 7", &inp.pb_anova, &a, &refit, &y, &half, p, note);
    Ok((recs, a))
}
