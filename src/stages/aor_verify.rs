//! `aor_verify` stage: Tables 11, 12 and Fig. 10 — the calibrated model (ga's chosen
//! parameters, the rest fixed as bbd fixed them) on PEEK, PEEK/CF_30wt% and
//! PEEK/CF_50wt%: the heap read in x+, x−, y+, y− and their average beside the
//! experiments of Table 11 and the paper's simulation of Table 12.
//!
//! Outputs: `aor_verify.csv`, `fig10.svg` (side views of the three heaps with the fitted
//! slope lines), `verify.json` (`Table 12 / <powder> / x+ … Average`, and
//! `Table 12 / <powder> / Error (%)`: our error against Table 11's experiment vs the
//! paper's printed error).

use super::calibration::{read_factors, run_cases, Case, ModelFile};
use super::pb::{aor_value, directions};
use crate::error::{check_positive, FieldError, InputError, Validate};
use crate::pipeline::records::VerifyRecord;
use crate::pipeline::{Params, Stage, StageContext};
use crate::plots::{Axis, Figure, Panel, Series, SeriesStyle, XyChart};
use crate::scenes::aor::AorRun;
use serde::Deserialize;
use std::fmt::Write as _;

/// Parameters (`stages/aor_verify.toml`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AorVerifyParams {
    /// Packing seed (the same for the three powders).
    pub seed: u64,
    /// Relative tolerance of the Table 12 angles.
    pub tolerance: f64,
    /// Relative tolerance of the error column (our |error| vs the paper's).
    pub error_tolerance: f64,
    /// Table 1 solids (declared input; the model's own copy from pb is used and checked).
    pub materials: crate::scenes::aor::Solids,
}

impl Validate for AorVerifyParams {
    fn validate(&self) -> Result<(), FieldError> {
        check_positive("tolerance", self.tolerance)?;
        check_positive("error_tolerance", self.error_tolerance)
    }
}

#[derive(Deserialize)]
struct Table11Row {
    powder: String,
    average_deg: f64,
}

#[derive(Deserialize)]
struct Table12Row {
    material: String,
    x_plus_deg: f64,
    x_minus_deg: f64,
    y_plus_deg: f64,
    y_minus_deg: f64,
    average_deg: f64,
    error_pct: f64,
}

/// CF mass fraction of a powder label (`PEEK` → 0, `PEEK/CF_30wt%` → 0.3).
pub fn cf_fraction(label: &str) -> Option<f64> {
    if label.trim() == "PEEK" {
        return Some(0.0);
    }
    let rest = label.split("CF_").nth(1)?;
    let num: String = rest.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
    num.parse::<f64>().ok().map(|v| v / 100.0)
}

/// Side view (x–z) of a heap: sphere centres in a slab |y − y_c| < d, and the x± fitted lines.
pub fn side_view(title: &str, r: &AorRun) -> XyChart {
    let Some(reading) = &r.reading else {
        return XyChart::new(
            format!("{title} (ISO reading: {})", r.method),
            Axis::linear("x (mm)"),
            Axis::linear("z (mm)"),
        );
    };
    let [cx, cy] = reading.centre;
    let d = r.d;
    let mm = 1e3;
    let slab: Vec<(f64, f64)> = r
        .spheres
        .iter()
        .filter(|(x, _, _)| (x[1] - cy).abs() < d)
        .map(|(x, _, _)| ((x[0] - cx) * mm, x[2] * mm))
        .collect();
    let mut ch = XyChart::new(title, Axis::linear("x (mm)"), Axis::linear("z (mm)"))
        .with_series(Series::new("particles (slab |y| < d)", slab, SeriesStyle::Scatter).with_colour(0));
    for (k, dr) in reading.directions.iter().enumerate() {
        let sign = match dr.direction {
            crate::measure::Direction::XPlus => 1.0,
            crate::measure::Direction::XMinus => -1.0,
            _ => continue,
        };
        if let Some(f) = &dr.fit {
            let pts = vec![
                (sign * f.r_from * mm, (f.intercept + f.slope * f.r_from) * mm),
                (sign * f.r_to * mm, (f.intercept + f.slope * f.r_to) * mm),
            ];
            ch = ch.with_series(
                Series::new(format!("{} fit {:.1}°", dr.direction.label(), f.angle_deg), pts, SeriesStyle::Line)
                    .with_colour(k + 1),
            );
        }
    }
    ch
}

/// The verification stage.
pub struct AorVerify;

impl Stage for AorVerify {
    fn name(&self) -> &'static str {
        "aor_verify"
    }

    fn code_deps(&self) -> &'static [&'static str] {
        &["stages/aor_verify.rs", "stages/pb.rs", "stages/calibration.rs", "scenes", "dem", "measure", "plots", "paper"]
    }

    fn check(&self, params: &Params) -> Result<(), InputError> {
        params.parse::<AorVerifyParams>().map(|_| ())
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<()> {
        let p: AorVerifyParams = ctx.params().parse()?;
        let model = ModelFile::read(&ctx.input("ga", "model.json")?)?;
        anyhow::ensure!(
            model.inputs.solids == p.materials,
            "pipeline.toml [materials] changed since the calibration (pb) ran"
        );
        let choice: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(ctx.input("ga", "ga_choice.json")?)?)?;
        let values: Vec<f64> = serde_json::from_value(choice["values"].clone())?;
        let factors = read_factors(&ctx.paper_table("table02_pb_factors.csv"))?;
        let t11: Vec<Table11Row> = crate::paper::read_csv(&ctx.paper_table("table11_aor_experiment.csv"))?;
        let t12: Vec<Table12Row> = crate::paper::read_csv(&ctx.paper_table("table12_aor_simulation.csv"))?;
        let powders: Vec<(String, f64)> = t11
            .iter()
            .map(|r| {
                Ok((
                    r.powder.clone(),
                    cf_fraction(&r.powder).ok_or_else(|| anyhow::anyhow!("powder label {}", r.powder))?,
                ))
            })
            .collect::<anyhow::Result<_>>()?;
        let cases: Vec<Case> =
            powders.iter().map(|(_, w)| Case { cf_mass_fraction: *w, values: values.clone(), seed: p.seed }).collect();
        super::calibration::announce(ctx, "aor_verify", &model, cases.len(), 0.5);
        let bar = ctx.progress(cases.len() as u64, "aor_verify: AOR runs");
        let runs = run_cases(&model, &factors, &cases, &bar)?;
        bar.finish_and_clear();
        let mut csv = String::from("powder,x_plus_deg,x_minus_deg,y_plus_deg,y_minus_deg,average_deg,experimental_deg,error_pct,paper_average_deg,paper_error_pct,heap_height_mm,at_rest\n");
        let mut records = Vec::new();
        let mut panels = Vec::new();
        for ((name, _), (run, exp)) in powders.iter().zip(runs.iter().zip(&t11)) {
            let dir = directions(run);
            let avg = aor_value(run);
            let err = (avg - exp.average_deg).abs() / exp.average_deg * 100.0;
            let paper = t12.iter().find(|r| &r.material == name);
            writeln!(
                csv,
                "{name},{},{},{},{},{avg},{},{err},{},{},{},{}",
                dir[0],
                dir[1],
                dir[2],
                dir[3],
                exp.average_deg,
                paper.map(|r| r.average_deg).unwrap_or(f64::NAN),
                paper.map(|r| r.error_pct).unwrap_or(f64::NAN),
                run.reading.as_ref().map(|x| x.overall.h_max * 1e3).unwrap_or(f64::NAN),
                run.at_rest
            )?;
            if let Some(pr) = paper {
                for (lab, pv, ov) in [
                    ("x+", pr.x_plus_deg, dir[0]),
                    ("x-", pr.x_minus_deg, dir[1]),
                    ("y+", pr.y_plus_deg, dir[2]),
                    ("y-", pr.y_minus_deg, dir[3]),
                    ("Average", pr.average_deg, avg),
                ] {
                    records.push(VerifyRecord::new(format!("Table 12 / {name} / {lab}"), pv, ov, p.tolerance));
                }
                records.push(VerifyRecord::new(
                    format!("Table 12 / {name} / Error (%)"),
                    pr.error_pct,
                    err,
                    p.error_tolerance,
                ));
            }
            records.push(VerifyRecord::new(
                format!("Table 11 / {name} / Average (DEM vs experiment)"),
                exp.average_deg,
                avg,
                p.tolerance,
            ));
            panels
                .push(Panel::Xy(side_view(&format!("Fig. 10 {name}: {avg:.1}° (exp. {:.1}°)", exp.average_deg), run)));
        }
        std::fs::write(ctx.out("aor_verify.csv")?, csv)?;
        Figure::new(panels, 3).write_svg(&ctx.out("fig10.svg")?)?;
        super::calibration::write_finite_verify(ctx, records)
    }
}
