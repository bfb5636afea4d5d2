//! `pb` stage: Tables 2, 6, 7 — the 12-run cyclic Plackett–Burman screening of the eight
//! Table 2 factors (+ 3 dummy columns), DEM AOR runs of PEEK/CF_30wt% at every row (as
//! many packing seeds as `[replicates]` asks, [`crate::calibration::replicates`]), the
//! main-effect ANOVA over every run (replicates as pure error), a Pareto chart of the
//! effects and the significant factors.
//!
//! Outputs: `model.json` (the DEM model of the chain, see [`crate::calibration`]),
//! `pb_design.csv` (one row per run: design row, X0…X7 real, A B C coded, our AOR and its
//! four directions, the paper's AOR, the continuum reading beside them: cone angle, its
//! standard error, the volume cross-check, D50v in d; the run's seed), `pb_points.csv`
//! (per design row: seeds, mean AOR ± standard error, the paper's), `pb_anova.csv`,
//! `pb_significant.json`, `pb_pareto.svg`, `verify.json` (`Table 6 / run N / AOR`: the
//! row's mean, `Table 7 / <source> / F-value` and `/ P-value`).
//!
//! In a calibration project ([`crate::project`]) the factors come from
//! `measurements/factors.csv` and the screened powder is the target blend; the outputs
//! have no paper columns (`pb_design.csv` names every dummy column) and no verify records.

use crate::artifacts::{FactorEffect, PbSignificant};
use crate::calibration::replicates::{rows, Replicates};
use crate::calibration::{
    announce, aor_value, choose_bbd_factors, directions, finite_records, run_design, DemModel, Design, ModelFile,
    ModelInputs,
};
use crate::doe::plackett_burman::{main_effect_anova, plackett_burman};
use crate::error::{check_closed, check_positive, FieldError, InputError, Validate};
use crate::pipeline::records::VerifyRecord;
use crate::pipeline::{CheckContext, StageContext, TypedStage};
use crate::plots::{Axis, BarChart, BarSeries, Figure, Panel};
use crate::project::inputs::stage_factors;
use crate::scenes::aor::{AorRun, Solids};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Parameters (`stages/pb.toml`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PbParams {
    /// The DEM model of the whole calibration chain.
    pub model: DemModel,
    /// CF mass fraction of the screened powder (0.3: PEEK/CF_30wt%).
    pub cf_mass_fraction: f64,
    /// The stage's base packing seed ([`Replicates::seed`]: without common random
    /// numbers run i's first seed is seed + i − 1).
    pub seed: u64,
    /// Seeds per design point (`[replicates]`; absent: one seed per point, each its own).
    #[serde(default)]
    pub replicates: Replicates,
    /// Significance level of the screening.
    pub alpha: f64,
    /// Relative tolerance of `Table 6 / run N / AOR`.
    pub aor_tolerance: f64,
    /// Relative tolerance of the Table 7 F- and p-values.
    pub anova_tolerance: f64,
    /// Table 1 solids (pipeline.toml `[materials]`).
    pub materials: Solids,
}

impl Validate for PbParams {
    fn validate(&self) -> Result<(), FieldError> {
        self.materials.validate().map_err(|e| e.within("materials"))?;
        self.model.validate().map_err(|e| e.within("model"))?;
        check_closed("cf_mass_fraction", self.cf_mass_fraction, 0.0, 1.0)?;
        self.replicates.validate().map_err(|e| e.within("replicates"))?;
        check_closed("alpha", self.alpha, 1e-6, 0.5)?;
        check_positive("aor_tolerance", self.aor_tolerance)?;
        check_positive("anova_tolerance", self.anova_tolerance)
    }
}

#[derive(Deserialize)]
struct Table6Row {
    run: usize,
    aor_deg: f64,
}

#[derive(Deserialize)]
struct AnovaRowPaper {
    source: String,
    f_value: Option<f64>,
    p_value: Option<f64>,
}

/// The Plackett–Burman screening stage.
pub struct Pb;

impl TypedStage for Pb {
    type Params = PbParams;
    const NAME: &'static str = "pb";
    const CODE_DEPS: &'static [&'static str] = &[
        "stages/pb.rs",
        "calibration",
        "materials.rs",
        "scenes/aor.rs",
        "scenes/funnel.rs",
        "scenes/factory.rs",
        "scenes/heap.rs",
        "scenes/powder_model.rs",
        "scenes/air.rs",
        "scenes/bond.rs",
        "scenes/rough_base.rs",
        "scenes/powder_mix.rs",
        "scenes/contact_table.rs",
        "dem",
        "measure",
        "doe",
        "stats",
        "plots",
        "paper",
        "pipeline/records.rs",
        "artifacts/mod.rs",
        "artifacts/pb_significant.rs",
        "artifacts/psd_samples.rs",
        "project/measurements.rs",
        "project/csv_table.rs",
        "project/names.rs",
        "project/inputs.rs",
    ];

    fn check_inputs_parsed(&self, _p: &PbParams, ctx: &CheckContext) -> Result<(), InputError> {
        stage_factors(ctx.params().measurements(), &|f| ctx.paper_table(f))?;
        Ok(())
    }

    fn execute(&self, ctx: &StageContext, p: PbParams) -> anyhow::Result<()> {
        let project = ctx.params().measurements();
        let input = |stage: &str, file: &str| ctx.input(stage, file);
        let inputs = match project {
            Some(m) => crate::project::inputs::model_inputs(m, p.materials, &input)?,
            None => ModelInputs::load(p.materials, &input)?,
        };
        let model = ModelFile { model: p.model.clone(), inputs };
        model.write(&ctx.out("model.json")?)?;
        let factors = stage_factors(project, &|f| ctx.paper_table(f))?;
        let k = factors.len();
        let design = plackett_burman(12).map_err(|e| anyhow::anyhow!(e))?;
        let (coded, dummies) = design.split(k);
        let values_of = |row: &[f64]| -> Vec<f64> {
            factors.iter().zip(row).map(|(f, &c)| if c > 0.0 { f.high } else { f.low }).collect()
        };
        let design = Design {
            coded: &coded,
            values: coded.iter().map(|row| values_of(row)).collect(),
            cf_mass_fraction: p.cf_mass_fraction,
            seed: p.seed,
            replicates: &p.replicates,
        };
        announce(ctx.quiet(), ctx.limits(), "pb", &model, design.max_runs(), p.cf_mass_fraction)?;
        let bar = ctx.progress(0, "pb: AOR runs");
        let points = run_design(&model, &factors, &design, &bar)?;
        bar.finish_and_clear();
        // One row per run (point-major): the ANOVA's replicates are its pure error.
        let rows: Vec<(usize, u64, &AorRun)> = rows(&points);
        let y: Vec<f64> = rows.iter().map(|(_, _, r)| aor_value(r)).collect();
        anyhow::ensure!(y.iter().all(|v| v.is_finite()), "a PB run gave no AOR: {y:?}");
        let coded_rows: Vec<Vec<f64>> = rows.iter().map(|(i, _, _)| coded[*i].clone()).collect();

        let paper6: Vec<Table6Row> = match project {
            Some(_) => Vec::new(),
            None => crate::paper::read_csv(&ctx.paper_table("table06_pb_design.csv"))?,
        };
        let paper6: BTreeMap<usize, f64> = paper6.into_iter().map(|r| (r.run, r.aor_deg)).collect();
        let mut records = Vec::new();
        let mut csv = String::from("run");
        for f in &factors {
            write!(csv, ",{}", f.symbol)?;
        }
        if project.is_some() {
            for j in 0..dummies.first().map_or(0, Vec::len) {
                write!(csv, ",dummy{}", j + 1)?;
            }
            csv.push_str(",aor_deg,x_plus_deg,x_minus_deg,y_plus_deg,y_minus_deg,overall_deg,heap_height_d,iso_dish_deg,fallen_off,at_rest,continuum_deg,continuum_se_deg,volume_angle_deg,d50v_d,reading,seed\n");
        } else {
            csv.push_str(",A,B,C,aor_deg,x_plus_deg,x_minus_deg,y_plus_deg,y_minus_deg,overall_deg,heap_height_d,iso_dish_deg,fallen_off,at_rest,paper_aor_deg,continuum_deg,continuum_se_deg,volume_angle_deg,d50v_d,reading,seed\n");
        }
        for (k, &(i, seed, run)) in rows.iter().enumerate() {
            write!(csv, "{}", i + 1)?;
            for v in &values_of(&coded[i]) {
                write!(csv, ",{v}")?;
            }
            for d in &dummies[i] {
                write!(csv, ",{d}")?;
            }
            let dir = directions(run);
            let pa = paper6.get(&(i + 1)).copied().unwrap_or(f64::NAN);
            write!(
                csv,
                ",{},{},{},{},{},{},{},{},{},{}",
                y[k],
                dir[0],
                dir[1],
                dir[2],
                dir[3],
                run.reading.as_ref().map(|x| x.overall.angle_deg).unwrap_or(f64::NAN),
                run.reading.as_ref().map(|x| x.overall.h_max / run.d).unwrap_or(f64::NAN),
                run.iso_angle_deg,
                run.census.map(|c| c.fallen.to_string()).unwrap_or_default(),
                run.at_rest,
            )?;
            if project.is_none() {
                write!(csv, ",{pa}")?;
            }
            let c = run.continuum_angles();
            writeln!(csv, ",{},{},{},{},\"{}\",{seed}", c[0], c[1], c[2], run.d50v / run.d, run.method)?;
        }
        // One row per design point: the mean over its seeds, with its standard error.
        let mut point_csv = String::from("run,seeds,aor_mean_deg,aor_se_deg");
        point_csv.push_str(if project.is_none() { ",paper_aor_deg\n" } else { "\n" });
        for (i, pt) in points.iter().enumerate() {
            let pa = paper6.get(&(i + 1)).copied().unwrap_or(f64::NAN);
            write!(point_csv, "{},{},{},{}", i + 1, pt.angles.len(), pt.mean(), pt.standard_error())?;
            if project.is_none() {
                write!(point_csv, ",{pa}")?;
            }
            point_csv.push('\n');
            if pa.is_finite() {
                records.push(VerifyRecord::new(
                    format!("Table 6 / run {} / AOR", i + 1),
                    pa,
                    pt.mean(),
                    p.aor_tolerance,
                ));
            }
        }
        std::fs::write(ctx.out("pb_points.csv")?, point_csv)?;
        std::fs::write(ctx.out("pb_design.csv")?, csv)?;

        let names: Vec<&str> = factors.iter().map(|f| f.symbol.as_str()).collect();
        let anova = main_effect_anova(&coded_rows, &y, &names)?;
        let mut a = String::from("source,sum_sq,df,mean_sq,f_value,p_value\n");
        let opt = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        for r in &anova.rows {
            writeln!(a, "{},{},{},{},{},{}", r.source, r.sum_sq, r.df, opt(r.mean_sq), opt(r.f_value), opt(r.p_value))?;
        }
        writeln!(a, "R2,{},,,,", anova.r2)?;
        writeln!(a, "AdjR2,{},,,,", anova.adj_r2)?;
        std::fs::write(ctx.out("pb_anova.csv")?, a)?;

        let paper7: Vec<AnovaRowPaper> = match project {
            Some(_) => Vec::new(),
            None => crate::paper::read_csv(&ctx.paper_table("table07_pb_anova.csv"))?,
        };
        for pr in &paper7 {
            if let Some(our) = anova.row(&pr.source) {
                if let (Some(pf), Some(of)) = (pr.f_value, our.f_value) {
                    records.push(VerifyRecord::new(
                        format!("Table 7 / {} / F-value", pr.source),
                        pf,
                        of,
                        p.anova_tolerance,
                    ));
                }
                if let (Some(pp), Some(op)) = (pr.p_value, our.p_value) {
                    records.push(VerifyRecord::new(
                        format!("Table 7 / {} / P-value", pr.source),
                        pp,
                        op,
                        p.anova_tolerance,
                    ));
                }
            }
        }

        // Effects: 2 × coefficient (high − low mean difference); t = √F with sign.
        let mut ranked: Vec<(String, f64, f64)> = Vec::new();
        let mut effects = Vec::new();
        for (j, f) in factors.iter().enumerate() {
            let row = anova.row(&f.symbol);
            let fv = row.and_then(|r| r.f_value).unwrap_or(f64::NAN);
            let pv = row.and_then(|r| r.p_value).unwrap_or(f64::NAN);
            ranked.push((f.symbol.clone(), fv, pv));
            effects.push((f.symbol.clone(), 2.0 * anova.fit.coefficients[j + 1], fv, pv));
        }
        let (chosen, rule) = choose_bbd_factors(&ranked, p.alpha, 3, 3);
        let sig: Vec<&String> = ranked.iter().filter(|r| r.2 < p.alpha).map(|r| &r.0).collect();
        PbSignificant {
            alpha: p.alpha,
            significant: sig.into_iter().cloned().collect(),
            bbd_factors: chosen.clone(),
            rule: rule.clone(),
            factors: effects
                .iter()
                .map(|(s, e, f, pv)| FactorEffect { symbol: s.clone(), effect_deg: *e, f_value: *f, p_value: *pv })
                .collect(),
            r2: anova.r2,
            adj_r2: anova.adj_r2,
        }
        .write(&ctx.out("pb_significant.json")?)?;

        // Pareto chart: |effect| sorted, ours beside the paper's (from Table 6 by the same ANOVA).
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &b| effects[b].1.abs().total_cmp(&effects[a].1.abs()));
        let paper_y: Vec<f64> = (1..=12).map(|r| paper6.get(&r).copied().unwrap_or(f64::NAN)).collect();
        let paper_eff: Vec<f64> = match main_effect_anova(&coded, &paper_y, &names) {
            Ok(pa) => (0..k).map(|j| 2.0 * pa.fit.coefficients[j + 1]).collect(),
            Err(_) => vec![f64::NAN; k],
        };
        let mut series = vec![BarSeries {
            label: "this DEM".into(),
            values: order.iter().map(|&j| effects[j].1.abs()).collect(),
            errors: None,
            paper: false,
        }];
        if project.is_none() {
            series.push(BarSeries {
                label: "paper (Table 6)".into(),
                values: order.iter().map(|&j| paper_eff[j].abs()).collect(),
                errors: None,
                paper: true,
            });
        }
        let chart = BarChart {
            title: "PB main effects on the AOR (Pareto order)".into(),
            groups: order.iter().map(|&j| factors[j].symbol.clone()).collect(),
            x_label: "factor".into(),
            y: Axis::linear("|effect| (°)"),
            series,
        };
        Figure::new(vec![Panel::Bar(chart)], 1).write_svg(&ctx.out("pb_pareto.svg")?)?;
        ctx.write_verify(&finite_records(records))
    }
}
