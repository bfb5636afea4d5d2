//! `bbd` stage: Tables 8, 9, Eqs. 25–26 — a Box–Behnken design on the factors OUR
//! screening found significant (`pb_significant.json`: p < α ranked by F; fewer than 3 →
//! the top 3 by F), the other factors fixed as the paper fixes them (rolling friction
//! 0.01, surface energy 0.001 J/m²), centre points replicated with different packing
//! seeds (so pure error and lack of fit are real), the full quadratic fit (Eq. 24), the
//! backward elimination and the reduced model in coded and actual units.
//!
//! Every design point runs as many packing seeds as `[replicates]` asks
//! ([`crate::calibration::replicates`]); every run is a row of the fit.
//!
//! Outputs: `model.json` (copied from pb), `bbd_design.csv` (one row per run, with its
//! seed), `bbd_points.csv` (per design point: seeds, mean AOR ± standard error), `bbd_anova_full.csv`,
//! `bbd_anova.csv` (reduced), `bbd_model.json` (factors, coded terms and coefficients,
//! equations, fixed values), `bbd_surface.svg`, `verify.json`.
//!
//! In a calibration project ([`crate::project`]) the factors come from
//! `measurements/factors.csv` and nothing is compared with the paper.

use crate::artifacts::{BbdModel, PbSignificant};
use crate::calibration::replicates::{rows, Replicates};
use crate::calibration::{announce, aor_value, finite_records, fixed_value, run_design, Design, Factor, ModelFile};
use crate::doe::box_behnken::box_behnken;
use crate::doe::coding::{FactorRange, Factors};
use crate::doe::response_surface::{eval, ResponseSurface};
use crate::error::{check_closed, check_positive, FieldError, InputError, Validate};
use crate::pipeline::records::VerifyRecord;
use crate::pipeline::{CheckContext, StageContext, TypedStage};
use crate::plots::{Axis, Figure, Panel, Series, SeriesStyle, XyChart};
use crate::project::inputs::stage_factors;
use crate::scenes::aor::AorRun;
use crate::stats::anova::Anova;
use serde::Deserialize;
use std::fmt::Write as _;

/// Parameters (`stages/bbd.toml`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BbdParams {
    /// Replicated centre points (each with its own packing seed).
    pub centre_points: usize,
    /// The stage's base packing seed ([`Replicates::seed`]: without common random
    /// numbers run i's first seed is seed + i − 1).
    pub seed: u64,
    /// Seeds per design point (`[replicates]`; absent: one seed per point, each its own).
    #[serde(default)]
    pub replicates: Replicates,
    /// CF mass fraction (0.3).
    pub cf_mass_fraction: f64,
    /// Elimination significance level.
    pub alpha: f64,
    /// Keep a main effect while an interaction containing it stays (hierarchy).
    pub hierarchy: bool,
    /// Value of the rolling-friction factors not in the design (paper: 0.01).
    pub fixed_rolling_friction: f64,
    /// Value of the surface-energy factors not in the design, J/m² (paper: 0.001).
    pub fixed_surface_energy: f64,
    /// Relative tolerance of the Table 8 AORs.
    pub aor_tolerance: f64,
    /// Relative tolerance of Table 9 F-values and Eq. 26 coefficients.
    pub anova_tolerance: f64,
}

impl Validate for BbdParams {
    fn validate(&self) -> Result<(), FieldError> {
        if self.centre_points < 2 || self.centre_points > 20 {
            return Err(FieldError::new(
                "centre_points",
                format!("must be in [2, 20] (pure error needs replicates), got {}", self.centre_points),
            ));
        }
        check_closed("cf_mass_fraction", self.cf_mass_fraction, 0.0, 1.0)?;
        self.replicates.validate().map_err(|e| e.within("replicates"))?;
        check_closed("alpha", self.alpha, 1e-6, 0.5)?;
        check_closed("fixed_rolling_friction", self.fixed_rolling_friction, 0.0, 1.0)?;
        check_closed("fixed_surface_energy", self.fixed_surface_energy, 0.0, 1.0)?;
        check_positive("aor_tolerance", self.aor_tolerance)?;
        check_positive("anova_tolerance", self.anova_tolerance)
    }
}

#[derive(Deserialize)]
struct Table8Row {
    run: usize,
    #[serde(rename = "X0")]
    x0: f64,
    #[serde(rename = "X1")]
    x1: f64,
    #[serde(rename = "X5")]
    x5: f64,
    aor_deg: f64,
}

#[derive(Deserialize)]
struct PaperAnova {
    source: String,
    f_value: Option<f64>,
}

#[derive(Deserialize)]
struct Coef {
    term: String,
    coefficient: f64,
}

/// Write an ANOVA as CSV, with term names in symbols.
fn anova_csv(a: &Anova) -> String {
    let mut s = String::from("source,sum_sq,df,mean_sq,f_value,p_value\n");
    let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    for r in &a.rows {
        let _ =
            writeln!(s, "{},{},{},{},{},{}", r.source, r.sum_sq, r.df, opt(r.mean_sq), opt(r.f_value), opt(r.p_value));
    }
    let _ = writeln!(s, "R2,{},,,,\nAdjR2,{},,,,", a.r2, a.adj_r2);
    if let Some(p) = a.pred_r2 {
        let _ = writeln!(s, "PredR2,{p},,,,");
    }
    s
}

/// The Box–Behnken response-surface stage.
pub struct Bbd;

impl TypedStage for Bbd {
    type Params = BbdParams;
    const NAME: &'static str = "bbd";
    const CODE_DEPS: &'static [&'static str] = &[
        "stages/bbd.rs",
        "calibration",
        "materials.rs",
        "scenes",
        "dem",
        "measure",
        "doe",
        "stats",
        "plots",
        "paper",
        "pipeline/records.rs",
        "artifacts/mod.rs",
        "artifacts/bbd_model.rs",
        "artifacts/pb_significant.rs",
        "artifacts/psd_samples.rs",
        "project/measurements.rs",
        "project/csv_table.rs",
        "project/names.rs",
        "project/inputs.rs",
    ];

    fn check_inputs_parsed(&self, _p: &BbdParams, ctx: &CheckContext) -> Result<(), InputError> {
        stage_factors(ctx.params().measurements(), &|f| ctx.paper_table(f))?;
        Ok(())
    }

    fn execute(&self, ctx: &StageContext, p: BbdParams) -> anyhow::Result<()> {
        let model = ModelFile::read(&ctx.input("pb", "model.json")?)?;
        model.write(&ctx.out("model.json")?)?;
        let sig = PbSignificant::read(&ctx.input("pb", "pb_significant.json")?)?;
        let chosen: Vec<String> = sig.bbd_factors;
        let rule = sig.rule;
        let project = ctx.params().measurements();
        let factors = stage_factors(project, &|f| ctx.paper_table(f))?;
        let idx: Vec<usize> = chosen
            .iter()
            .map(|s| factors.iter().position(|f| &f.symbol == s).ok_or_else(|| anyhow::anyhow!("unknown factor {s}")))
            .collect::<anyhow::Result<_>>()?;
        let sel: Vec<&Factor> = idx.iter().map(|&i| &factors[i]).collect();
        let box_ = Factors(sel.iter().map(|f| FactorRange::new(f.symbol.clone(), f.low, f.high)).collect());
        let coded = box_behnken(sel.len(), p.centre_points).map_err(|e| anyhow::anyhow!(e))?;
        let base: Vec<f64> =
            factors.iter().map(|f| fixed_value(f, p.fixed_rolling_friction, p.fixed_surface_energy)).collect();
        let actual: Vec<Vec<f64>> = coded.iter().map(|c| box_.to_actual(c)).collect();
        let values_of = |a: &[f64]| -> Vec<f64> {
            let mut v = base.clone();
            for (k, &j) in idx.iter().enumerate() {
                v[j] = a[k];
            }
            v
        };
        let design = Design {
            coded: &coded,
            values: actual.iter().map(|a| values_of(a)).collect(),
            cf_mass_fraction: p.cf_mass_fraction,
            seed: p.seed,
            replicates: &p.replicates,
        };
        announce(ctx.quiet(), ctx.limits(), "bbd", &model, design.max_runs(), p.cf_mass_fraction)?;
        let bar = ctx.progress(0, "bbd: AOR runs");
        let points = run_design(&model, &factors, &design, &bar)?;
        bar.finish_and_clear();
        // One row per run (point-major): the fit's replicates are its pure error.
        let rows: Vec<(usize, u64, &AorRun)> = rows(&points);
        let y: Vec<f64> = rows.iter().map(|(_, _, r)| aor_value(r)).collect();
        anyhow::ensure!(y.iter().all(|v| v.is_finite()), "a BBD run gave no AOR: {y:?}");
        let actual_rows: Vec<Vec<f64>> = rows.iter().map(|(i, _, _)| actual[*i].clone()).collect();

        let coded_names = ["A", "B", "C", "D", "E"];
        let cn = &coded_names[..sel.len()];
        let mut csv = String::from("run");
        for f in &sel {
            write!(csv, ",{}", f.symbol)?;
        }
        for n in cn {
            write!(csv, ",{n}")?;
        }
        csv.push_str(",aor_deg,overall_deg,seed,continuum_deg,continuum_se_deg,volume_angle_deg\n");
        for (k, &(i, seed, r)) in rows.iter().enumerate() {
            write!(csv, "{}", i + 1)?;
            for v in actual[i].iter().chain(&coded[i]) {
                write!(csv, ",{v}")?;
            }
            writeln!(
                csv,
                ",{},{},{},{},{},{}",
                y[k],
                r.reading.as_ref().map(|x| x.overall.angle_deg).unwrap_or(f64::NAN),
                seed,
                r.continuum_angles()[0],
                r.continuum_angles()[1],
                r.continuum_angles()[2]
            )?;
        }
        std::fs::write(ctx.out("bbd_design.csv")?, csv)?;
        let mut point_csv = String::from("run,seeds,aor_mean_deg,aor_se_deg\n");
        for (i, pt) in points.iter().enumerate() {
            writeln!(point_csv, "{},{},{},{}", i + 1, pt.angles.len(), pt.mean(), pt.standard_error())?;
        }
        std::fs::write(ctx.out("bbd_points.csv")?, point_csv)?;

        let full = ResponseSurface::full_quadratic(&box_, cn, &actual_rows, &y)?;
        std::fs::write(ctx.out("bbd_anova_full.csv")?, anova_csv(&full.anova))?;
        let red = ResponseSurface::reduced(&box_, cn, &actual_rows, &y, p.alpha, p.hierarchy)?;
        std::fs::write(ctx.out("bbd_anova.csv")?, anova_csv(&red.anova))?;
        let poly = red.coded_polynomial();
        let bm = BbdModel {
            symbols: chosen.clone(),
            ranges: sel.iter().map(|f| (f.low, f.high)).collect(),
            terms: poly.iter().map(|(t, b)| (t.powers.clone(), *b)).collect(),
            equation_coded: red.equation_coded(4),
            equation_actual: red.equation_actual(6),
            fixed: base.clone(),
            rule,
        };
        bm.write(&ctx.out("bbd_model.json")?)?;

        // Verify: only comparable when our design factors are the paper's X0, X1, X5.
        let mut records = Vec::new();
        let same = project.is_none() && chosen == ["X0", "X1", "X5"];
        if same {
            let t8: Vec<Table8Row> = crate::paper::read_csv(&ctx.paper_table("table08_bbd_design.csv"))?;
            for row in &t8 {
                let want = [row.x0, row.x1, row.x5];
                if let Some(i) = actual.iter().position(|a| a.iter().zip(&want).all(|(x, w)| (x - w).abs() < 1e-9)) {
                    records.push(VerifyRecord::new(
                        format!("Table 8 / run {} / AOR", row.run),
                        row.aor_deg,
                        points[i].mean(),
                        p.aor_tolerance,
                    ));
                }
            }
            let sym: Vec<&str> = chosen.iter().map(|s| s.as_str()).collect();
            let t9: Vec<PaperAnova> = crate::paper::read_csv(&ctx.paper_table("table09_bbd_anova.csv"))?;
            for pr in &t9 {
                let Some(pf) = pr.f_value else { continue };
                let ours = if pr.source == "Model" {
                    red.anova.row("Model").and_then(|r| r.f_value)
                } else {
                    red.anova
                        .terms
                        .iter()
                        .position(|t| t.name(&sym) == pr.source)
                        .and_then(|k| red.anova.row(&red.anova.term_names[k]))
                        .and_then(|r| r.f_value)
                };
                records.push(VerifyRecord::new(
                    format!("Table 9 / {} / F-value", pr.source),
                    pf,
                    ours.unwrap_or(f64::NAN),
                    p.anova_tolerance,
                ));
            }
            let eq26: Vec<Coef> = crate::paper::read_csv(&ctx.paper_table("eq26_coded_coefficients.csv"))?;
            for c in &eq26 {
                let ours = poly.iter().find(|(t, _)| t.name(cn) == c.term).map(|(_, b)| *b).unwrap_or(0.0);
                records.push(VerifyRecord::new(
                    format!("Eq. 26 / {} / coefficient", c.term),
                    c.coefficient,
                    ours,
                    p.anova_tolerance,
                ));
            }
        }
        ctx.write_verify(&finite_records(records))?;

        // Response-surface figure: AOR along each design factor with another at −1, 0, +1.
        let mut panels = Vec::new();
        let n = sel.len();
        for i in 0..n {
            let j = (i + 1) % n;
            let mut ch = XyChart::new(
                format!("reduced RSM: AOR vs {} ({} at -1/0/+1)", sel[i].symbol, sel[j].symbol),
                Axis::linear(format!("{} (real)", sel[i].symbol)),
                Axis::linear("AOR (°)"),
            );
            for (s, lv) in [-1.0, 0.0, 1.0].iter().enumerate() {
                let pts: Vec<(f64, f64)> = (0..=40)
                    .map(|q| {
                        let mut c = vec![0.0; n];
                        c[i] = -1.0 + q as f64 / 20.0;
                        c[j] = *lv;
                        (box_.0[i].to_actual(c[i]), eval(&poly, &c))
                    })
                    .collect();
                ch = ch.with_series(
                    Series::new(format!("{} = {lv:+}", sel[j].symbol), pts, SeriesStyle::Line).with_colour(s),
                );
            }
            let dem: Vec<(f64, f64)> = rows
                .iter()
                .zip(&y)
                .filter(|((pt, _, _), _)| coded[*pt].iter().enumerate().all(|(k, v)| k == i || k == j || *v == 0.0))
                .map(|((pt, _, _), v)| (actual[*pt][i], *v))
                .collect();
            ch = ch.with_series(Series::new("DEM runs", dem, SeriesStyle::Scatter).with_colour(4));
            panels.push(Panel::Xy(ch));
        }
        Figure::new(panels, 3).write_svg(&ctx.out("bbd_surface.svg")?)?;
        Ok(())
    }
}
