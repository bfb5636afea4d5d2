//! `fidelity` stage: speed against accuracy of the AOR scene of the calibration chain
//! (docs/fidelity.md). "Model no more than a scene needs, and prove it."
//!
//! A ladder of model reductions — particle count, stiffness reduction (with and without
//! the surface energy rescaled: `reduction.surface_energy_stiffness_exponent` q = 0.4 or 0),
//! coarse-graining, CF size cut-off, time-step fraction of
//! the Rayleigh time, CDT vs EPSD rolling resistance — each rung a set of JSON-path
//! overrides of the chain's own DEM model (`pb`'s `model.json`), run on the AOR case
//! (the case kind [`calibration::AorCase`](super::calibration::AorCase), run in this process) from several packing
//! seeds, against a reference (the most faithful model the profile affords, itself
//! overrides of the same model). A rung's model is `model.json + rung.overrides` (or, with
//! `profile = "quick"`, the declared quick model + overrides), the reference's
//! `model.json + reference`; a path must already exist in the model (so a changed scene
//! fails loudly instead of silently ignoring a rung). A run the engine stops (blow-up) is
//! recorded as the rung's result, not a stage failure.
//!
//! The contact parameters are those of the chain at `point` (`"ga"`: ga's chosen values;
//! `"centre"`: the centre of the Table 2 box).
//!
//! Outputs: `fidelity.csv` (one row per rung), `fidelity_runs.csv` (one row per run),
//! `fidelity_pareto.svg` (|AOR error| vs wall time per run, log time, Pareto front, the
//! profiles' own models marked), `report_notes.md` (the table and where each profile
//! sits). **Wall and CPU times are measured and therefore differ run to run**: the
//! outputs of this stage are not bit-reproducible, and only the report reads them (it
//! already shows wall times). Everything else (AOR, particle-steps) is deterministic.

use super::calibration::{read_factors, AorCase, AorCaseInput, DemModel, Factor, ModelFile};
use super::pb::{aor_value, validate_model};
use crate::error::{check_closed, FieldError, InputError, Validate};
use crate::pipeline::{Params, Stage, StageContext};
use crate::plots::{pareto_front, Axis, Figure, Panel, ParetoPoint, Series, SeriesStyle, XyChart};
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

/// JSON-path overrides: `"scene.particles" = 6000` sets `model.scene.particles`.
pub type Overrides = BTreeMap<String, Value>;

/// One rung of the ladder.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rung {
    /// Short name shown in the table and on the chart.
    pub name: String,
    /// Start from this profile's declared model (`[profiles.<p>]`) instead of `model.json`.
    #[serde(default)]
    pub profile: Option<String>,
    /// Overrides of `model.json` (after `profile`; empty: the running profile's model).
    #[serde(default)]
    pub overrides: Overrides,
}

/// Parameters (`stages/fidelity.toml`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FidelityParams {
    /// CF mass fraction of the AOR powder (0.3: the calibration powder).
    pub cf_mass_fraction: f64,
    /// Packing seeds; every rung and the reference run each of them.
    pub seeds: Vec<u64>,
    /// Contact parameters: `"ga"` (ga's chosen values) or `"centre"` (Table 2 box centre).
    pub point: String,
    /// Overrides of `model.json` giving the reference model.
    #[serde(default)]
    pub reference: Overrides,
    /// The ladder.
    pub rungs: Vec<Rung>,
    /// Each profile's own model as overrides of `model.json` (absolute values of every
    /// key the profiles differ in; `tests/fidelity_ladder.rs` checks them against
    /// pipeline.toml).
    #[serde(default)]
    pub profiles: BTreeMap<String, Overrides>,
}

impl Validate for FidelityParams {
    fn validate(&self) -> Result<(), FieldError> {
        check_closed("cf_mass_fraction", self.cf_mass_fraction, 0.0, 1.0)?;
        if self.seeds.len() < 2 || self.seeds.len() > 64 {
            return Err(FieldError::new("seeds", "must hold 2..=64 packing seeds (the error needs a spread)"));
        }
        let mut s = self.seeds.clone();
        s.sort_unstable();
        s.dedup();
        if s.len() != self.seeds.len() {
            return Err(FieldError::new("seeds", "must be distinct"));
        }
        if !matches!(self.point.as_str(), "ga" | "centre") {
            return Err(FieldError::new("point", format!("must be \"ga\" or \"centre\", got {:?}", self.point)));
        }
        if self.rungs.is_empty() {
            return Err(FieldError::new("rungs", "must list at least one rung"));
        }
        let mut names = std::collections::BTreeSet::new();
        for (i, r) in self.rungs.iter().enumerate() {
            if r.name.trim().is_empty() || r.name.contains(['"', '\n', ',']) {
                return Err(FieldError::new(format!("rungs[{i}].name"), "must be non-empty, without quotes, commas"));
            }
            if !names.insert(r.name.as_str()) || r.name == "reference" {
                return Err(FieldError::new(format!("rungs[{i}].name"), format!("duplicate name {:?}", r.name)));
            }
            if let Some(p) = &r.profile {
                if !self.profiles.contains_key(p) {
                    return Err(FieldError::new(format!("rungs[{i}].profile"), format!("no [profiles.{p}] declared")));
                }
            }
            for k in r.overrides.keys() {
                check_path(k).map_err(|m| FieldError::new(format!("rungs[{i}].overrides.{k}"), m))?;
            }
        }
        for k in self.reference.keys() {
            check_path(k).map_err(|m| FieldError::new(format!("reference.{k}"), m))?;
        }
        for (p, o) in &self.profiles {
            for k in o.keys() {
                check_path(k).map_err(|m| FieldError::new(format!("profiles.{p}.{k}"), m))?;
            }
        }
        Ok(())
    }
}

fn check_path(p: &str) -> Result<(), String> {
    if p.split('.').any(|s| s.is_empty()) {
        return Err("a path is dot-separated keys, none empty".into());
    }
    Ok(())
}

/// Apply `overrides` to the JSON of a model. Every path must name an existing key
/// (a renamed or removed key is an error naming the path, never silently ignored).
pub fn apply_overrides(model: &Value, overrides: &Overrides) -> Result<Value, String> {
    let mut v = model.clone();
    for (path, val) in overrides {
        let mut cur = &mut v;
        let keys: Vec<&str> = path.split('.').collect();
        for (i, k) in keys.iter().enumerate() {
            let obj =
                cur.as_object_mut().ok_or_else(|| format!("`{path}`: `{}` is not a table", keys[..i].join(".")))?;
            let next =
                obj.get_mut(*k).ok_or_else(|| format!("`{path}`: the model has no key `{}`", keys[..=i].join(".")))?;
            cur = next;
        }
        *cur = val.clone();
    }
    Ok(v)
}

/// The model `base + overrides`, type-checked and validated.
pub fn overridden_model(base: &DemModel, overrides: &Overrides) -> Result<DemModel, String> {
    let j = serde_json::to_value(base).map_err(|e| e.to_string())?;
    let j = apply_overrides(&j, overrides)?;
    let m: DemModel = serde_json::from_value(j).map_err(|e| format!("overridden model: {e}"))?;
    validate_model(&m).map_err(|e| format!("overridden model: {e}"))?;
    Ok(m)
}

/// A rung's model and its effective overrides of `model.json`: `base + profiles[rung.profile]
/// + rung.overrides`.
pub fn rung_model(base: &DemModel, p: &FidelityParams, r: &Rung) -> Result<(DemModel, Overrides), String> {
    let mut o = match &r.profile {
        Some(q) => p.profiles.get(q).cloned().ok_or_else(|| format!("no [profiles.{q}] declared"))?,
        None => Overrides::new(),
    };
    o.extend(r.overrides.iter().map(|(k, v)| (k.clone(), v.clone())));
    Ok((overridden_model(base, &o)?, o))
}

/// Mean and sample standard deviation (NaN sd for fewer than 2 values).
pub fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return (m, f64::NAN);
    }
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (m, v.sqrt())
}

/// CPU time (user + system) of this process so far, s, from `/proc/self/stat`
/// (Linux; clock ticks of USER_HZ = 100). NaN where unavailable.
pub fn process_cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name: state is field 3; utime 14, stime 15.
    let Some(rest) = s.rfind(')').map(|i| &s[i + 1..]) else {
        return f64::NAN;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    match (f.get(11).and_then(|x| x.parse::<f64>().ok()), f.get(12).and_then(|x| x.parse::<f64>().ok())) {
        (Some(u), Some(st)) => (u + st) / 100.0,
        _ => f64::NAN,
    }
}

/// One run of a rung.
#[derive(Debug, Clone, PartialEq)]
pub struct RunCost {
    /// Packing seed.
    pub seed: u64,
    /// AOR, degrees.
    pub aor_deg: f64,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// CPU time of the run (all threads), s.
    pub cpu_s: f64,
    /// Spheres × steps.
    pub particle_steps: f64,
    /// Spheres in the scene.
    pub spheres: usize,
    /// Time step, s.
    pub dt: f64,
    /// Whether the heap came to rest before the time limit.
    pub at_rest: bool,
    /// Whether the ISO h/R_base fallback was used.
    pub iso: bool,
    /// Why the engine stopped the run (blow-up, NaN), if it did.
    pub error: Option<String>,
}

/// A rung's summary.
#[derive(Debug, Clone, PartialEq)]
pub struct RungResult {
    /// Name (`reference` for the reference).
    pub name: String,
    /// Its effective overrides of `model.json`.
    pub overrides: Overrides,
    /// The model it ran.
    pub model: DemModel,
    /// Per seed.
    pub runs: Vec<RunCost>,
}

impl RungResult {
    /// (mean, sd) of the AOR over the seeds; NaN when any run failed (a rung that blows
    /// up for some packing is not an accurate model, whatever the others gave).
    pub fn aor(&self) -> (f64, f64) {
        mean_sd(&self.runs.iter().map(|r| r.aor_deg).collect::<Vec<_>>())
    }

    /// The runs the engine stopped, and the first message.
    pub fn failures(&self) -> (usize, Option<&str>) {
        let f: Vec<&RunCost> = self.runs.iter().filter(|r| r.error.is_some()).collect();
        (f.len(), f.first().and_then(|r| r.error.as_deref()))
    }

    /// Mean of `f` over the runs.
    fn mean_of(&self, f: impl Fn(&RunCost) -> f64) -> f64 {
        self.runs.iter().map(f).sum::<f64>() / self.runs.len() as f64
    }

    /// |mean − reference mean| and its standard error sqrt(sd²/n + sd_ref²/n_ref).
    pub fn error(&self, reference: &RungResult) -> (f64, f64) {
        let (m, s) = self.aor();
        let (mr, sr) = reference.aor();
        let n = self.runs.len() as f64;
        let nr = reference.runs.len() as f64;
        ((m - mr).abs(), (s * s / n + sr * sr / nr).sqrt())
    }
}

/// Factor values at the stage's `point`.
fn point_values(ctx: &StageContext, point: &str, factors: &[Factor]) -> anyhow::Result<Vec<f64>> {
    if point == "ga" {
        let choice: Value = serde_json::from_str(&std::fs::read_to_string(ctx.input("ga", "ga_choice.json")?)?)?;
        let v: Vec<f64> = serde_json::from_value(choice["values"].clone())?;
        anyhow::ensure!(v.len() == factors.len(), "ga_choice.json: {} values for {} factors", v.len(), factors.len());
        Ok(v)
    } else {
        Ok(factors.iter().map(|f| 0.5 * (f.low + f.high)).collect())
    }
}

fn overrides_text(o: &Overrides) -> String {
    if o.is_empty() {
        return "—".into();
    }
    o.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join("; ")
}

/// The fidelity stage.
pub struct Fidelity;

impl Stage for Fidelity {
    fn name(&self) -> &'static str {
        "fidelity"
    }

    fn code_deps(&self) -> &'static [&'static str] {
        &["stages/fidelity.rs", "stages/calibration.rs", "stages/pb.rs", "scenes", "dem", "measure", "plots"]
    }

    fn check(&self, params: &Params) -> Result<(), InputError> {
        params.parse::<FidelityParams>().map(|_| ())
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<()> {
        let p: FidelityParams = ctx.params().parse()?;
        let src = ctx.params().source().to_string();
        let file = ModelFile::read(&ctx.input("pb", "model.json")?)?;
        let factors = read_factors(&ctx.paper_table("table02_pb_factors.csv"))?;
        let values = point_values(ctx, &p.point, &factors)?;
        let bad = |key: &str, m: String| anyhow::Error::new(InputError::new(&src, key, m));
        let reference = overridden_model(&file.model, &p.reference).map_err(|m| bad("reference", m))?;
        let mut ladder: Vec<(String, Overrides, DemModel)> =
            vec![("reference".into(), p.reference.clone(), reference.clone())];
        for (i, r) in p.rungs.iter().enumerate() {
            let (m, o) = rung_model(&file.model, &p, r).map_err(|m| bad(&format!("rungs[{i}]"), m))?;
            ladder.push((r.name.clone(), o, m));
        }
        let mut profiles: Vec<(String, DemModel)> = Vec::new();
        for (name, o) in &p.profiles {
            profiles.push((
                name.clone(),
                overridden_model(&file.model, o).map_err(|m| bad(&format!("profiles.{name}"), m))?,
            ));
        }

        if !ctx.quiet() {
            let est: f64 = ladder
                .iter()
                .map(|(_, _, m)| {
                    let mf = ModelFile { model: m.clone(), inputs: file.inputs.clone() };
                    super::calibration::estimated_seconds(
                        &mf,
                        p.seeds.len(),
                        p.cf_mass_fraction,
                        rayon::current_num_threads(),
                    )
                })
                .sum();
            eprintln!(
                "  fidelity: {} rungs x {} seeds = {} DEM AOR runs, estimated {est:.0} s (upper bound)",
                ladder.len(),
                p.seeds.len(),
                ladder.len() * p.seeds.len()
            );
        }
        let total = (ladder.len() * p.seeds.len()) as u64;
        let bar = ctx.progress(total, "fidelity: AOR runs");
        let mut results = Vec::new();
        for (name, o, m) in &ladder {
            let mf = ModelFile { model: m.clone(), inputs: file.inputs.clone() };
            let mut runs = Vec::new();
            // One case at a time, in this process and past the case store, so that each
            // run's wall and CPU time are its own (a cached or remote case would time
            // nothing; the engine parallelises inside a run).
            for &seed in &p.seeds {
                let input = AorCaseInput {
                    model: mf.clone(),
                    factors: factors.clone(),
                    cf_mass_fraction: p.cf_mass_fraction,
                    values: values.clone(),
                    seed,
                };
                let (c0, t0) = (process_cpu_seconds(), Instant::now());
                let r = <AorCase as crate::pipeline::CaseKind>::run(&input).map(|r| vec![r]);
                let wall = t0.elapsed().as_secs_f64();
                let cpu = process_cpu_seconds() - c0;
                // A run the engine stops (blow-up, NaN) is a result of the rung, not a
                // failure of the stage: it is recorded with its message.
                runs.push(match r {
                    Ok(r) => {
                        let run = &r[0];
                        RunCost {
                            seed,
                            aor_deg: aor_value(run),
                            wall_s: wall,
                            cpu_s: cpu,
                            particle_steps: run.spheres.len() as f64 * run.steps as f64,
                            spheres: run.spheres.len(),
                            dt: run.dt,
                            at_rest: run.at_rest,
                            iso: run.reading.is_none(),
                            error: None,
                        }
                    }
                    Err(e) => RunCost {
                        seed,
                        aor_deg: f64::NAN,
                        wall_s: wall,
                        cpu_s: cpu,
                        particle_steps: f64::NAN,
                        spheres: 0,
                        dt: f64::NAN,
                        at_rest: false,
                        iso: false,
                        error: Some(format!("{e:#}").replace(['\n', '"', ','], " ")),
                    },
                });
                bar.inc(1);
            }
            results.push(RungResult { name: name.clone(), overrides: o.clone(), model: m.clone(), runs });
        }
        bar.finish_and_clear();
        write_outputs(ctx, &results, &profiles)
    }
}

/// Where a profile's model sits: the rung whose model equals it, if any.
pub fn profile_rungs(results: &[RungResult], profiles: &[(String, DemModel)]) -> Vec<(String, Option<usize>)> {
    profiles
        .iter()
        .map(|(name, m)| {
            let hit = results.iter().position(|r| &r.model == m);
            (name.clone(), hit)
        })
        .collect()
}

fn write_outputs(ctx: &StageContext, results: &[RungResult], profiles: &[(String, DemModel)]) -> anyhow::Result<()> {
    let refr = &results[0];
    let marks = profile_rungs(results, profiles);
    let profile_of = |i: usize| -> String {
        marks.iter().filter(|(_, h)| *h == Some(i)).map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" ")
    };
    let points: Vec<ParetoPoint> = results
        .iter()
        .map(|r| ParetoPoint { x: r.mean_of(|c| c.wall_s), y: r.error(refr).0, label: r.name.clone() })
        .collect();
    let front = pareto_front(&points);
    // The same against CPU time: on a loaded machine wall time is noisy (a larger run can
    // take less wall time than a smaller one), CPU time much less so.
    let cpu_points: Vec<ParetoPoint> = results
        .iter()
        .map(|r| ParetoPoint { x: r.mean_of(|c| c.cpu_s), y: r.error(refr).0, label: r.name.clone() })
        .collect();
    let cpu_front = pareto_front(&cpu_points);

    let mut csv = String::from(
        "rung,overrides,seeds,aor_mean_deg,aor_sd_deg,abs_error_deg,error_se_deg,wall_s_per_run,cpu_s_per_run,particle_steps_per_run,spheres,dt_s,at_rest_runs,iso_readings,failed_runs,on_front_wall,on_front_cpu,profile,failure\n",
    );
    let mut runs_csv =
        String::from("rung,seed,aor_deg,wall_s,cpu_s,particle_steps,spheres,dt_s,at_rest,iso_reading,error\n");
    for (i, r) in results.iter().enumerate() {
        let (m, s) = r.aor();
        let (e, se) = r.error(refr);
        let seeds: Vec<String> = r.runs.iter().map(|c| c.seed.to_string()).collect();
        writeln!(
            csv,
            "{},\"{}\",{},{m},{s},{e},{se},{},{},{},{},{},{},{},{},{},{},{},\"{}\"",
            r.name,
            overrides_text(&r.overrides).replace('"', "'"),
            seeds.join(" "),
            r.mean_of(|c| c.wall_s),
            r.mean_of(|c| c.cpu_s),
            r.mean_of(|c| c.particle_steps),
            r.runs[0].spheres,
            r.runs[0].dt,
            r.runs.iter().filter(|c| c.at_rest).count(),
            r.runs.iter().filter(|c| c.iso).count(),
            r.failures().0,
            front.contains(&i),
            cpu_front.contains(&i),
            profile_of(i),
            r.failures().1.unwrap_or("")
        )?;
        for c in &r.runs {
            writeln!(
                runs_csv,
                "{},{},{},{},{},{},{},{},{},{},\"{}\"",
                r.name,
                c.seed,
                c.aor_deg,
                c.wall_s,
                c.cpu_s,
                c.particle_steps,
                c.spheres,
                c.dt,
                c.at_rest,
                c.iso,
                c.error.as_deref().unwrap_or("")
            )?;
        }
    }
    std::fs::write(ctx.out("fidelity.csv")?, csv)?;
    std::fs::write(ctx.out("fidelity_runs.csv")?, runs_csv)?;
    let wall_panel = pareto_panel(results, &points, &front, &marks, "wall time per run (s)")?;
    let cpu_panel = pareto_panel(results, &cpu_points, &cpu_front, &marks, "CPU time per run (s, all threads)")?;
    Figure::new(vec![Panel::Xy(wall_panel), Panel::Xy(cpu_panel)], 2).write_svg(&ctx.out("fidelity_pareto.svg")?)?;
    let mut text = notes(results, &points, &front, &marks, "wall time");
    text.push_str(&profile_lines(results, &cpu_points, &cpu_front, &marks, "CPU time"));
    std::fs::write(ctx.out("report_notes.md")?, text)?;
    Ok(())
}

fn pareto_panel(
    results: &[RungResult],
    points: &[ParetoPoint],
    front: &[usize],
    marks: &[(String, Option<usize>)],
    x_label: &str,
) -> anyhow::Result<XyChart> {
    let refr = &results[0];
    let (_, sr) = refr.aor();
    let n = refr.runs.len() as f64;
    // Error bars: ± the standard error of the difference, drawn as vertical segments.
    // Only rungs with an error (no stopped run) are drawn; they set the axis range.
    let xs: Vec<f64> =
        points.iter().filter(|q| q.y.is_finite()).map(|q| q.x).filter(|x| x.is_finite() && *x > 0.0).collect();
    let (xlo, xhi) = match xs.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x))) {
        (a, b) if a.is_finite() && b > 0.0 => (a, b),
        _ => (0.1, 10.0),
    };
    let mut c = XyChart::new(
        format!("AOR scene: |AOR error| vs the reference against {}", x_label.split(" (").next().unwrap_or(x_label)),
        Axis::log(x_label).with_range(xlo / 1.5, xhi * 1.5),
        Axis::linear("|mean AOR - reference mean| (°)"),
    )
    .with_series(
        Series::new("rungs (mean over seeds)", points.iter().map(|q| (q.x, q.y)).collect(), SeriesStyle::Scatter)
            .with_colour(0),
    )
    .with_series(
        Series::new("Pareto front", front.iter().map(|&i| (points[i].x, points[i].y)).collect(), SeriesStyle::Dashed)
            .with_colour(1),
    );
    for (i, q) in points.iter().enumerate() {
        if !q.y.is_finite() {
            continue;
        }
        let (_, se) = results[i].error(refr);
        if se.is_finite() && se > 0.0 {
            c = c.with_series(
                Series::new("", vec![(q.x, (q.y - se).max(0.0)), (q.x, q.y + se)], SeriesStyle::Line).with_colour(0),
            );
        }
        let tags: Vec<String> = marks.iter().filter(|(_, h)| *h == Some(i)).map(|(n, _)| format!("[{n}]")).collect();
        c = c.with_annotation((q.x, q.y), format!("{} {}", q.label, tags.join(" ")).trim_end().to_string());
    }
    let noise = 2.0 * sr * (2.0 / n).sqrt();
    if noise.is_finite() {
        c = c.with_series(
            Series::new(
                "2 x packing noise of a difference (reference sd)",
                vec![(xlo / 1.5, noise), (xhi * 1.5, noise)],
                SeriesStyle::Dashed,
            )
            .with_colour(3),
        );
    }
    for (k, (name, hit)) in marks.iter().enumerate() {
        if let Some(i) = hit {
            c = c.with_series(
                Series::new(format!("{name} profile's model"), vec![(points[*i].x, points[*i].y)], SeriesStyle::Paper)
                    .with_colour(4 + k),
            );
        }
    }
    Ok(c)
}

/// Where a point sits relative to the front: on it, or the first rung that dominates it.
fn front_status(points: &[ParetoPoint], front: &[usize], i: usize) -> String {
    if front.contains(&i) {
        return "on the Pareto front".into();
    }
    let q = &points[i];
    let dom: Vec<&str> = points
        .iter()
        .enumerate()
        .filter(|(j, o)| *j != i && o.x <= q.x && o.y <= q.y && (o.x < q.x || o.y < q.y))
        .map(|(_, o)| o.label.as_str())
        .collect();
    format!("OFF the front: dominated by {}", dom.join(", "))
}

fn notes(
    results: &[RungResult],
    points: &[ParetoPoint],
    front: &[usize],
    marks: &[(String, Option<usize>)],
    measure: &str,
) -> String {
    let refr = &results[0];
    let (mr, sr) = refr.aor();
    let mut s = String::from("Speed against accuracy of the AOR scene (stage `fidelity`, docs/fidelity.md).\n\n");
    let _ = writeln!(
        s,
        "Reference: {} ({} seeds): AOR {mr:.2} ± {sr:.2}° (mean ± sd over packing seeds). Each rung is the chain's model (`pb/model.json`, this profile's) with its overrides; error = |mean − reference mean|, ± its standard error. Wall time and CPU time per run are measured (they vary with the machine's load; the outputs of this stage are not bit-reproducible).\n",
        overrides_text(&refr.overrides),
        refr.runs.len()
    );
    let _ = writeln!(
        s,
        "| rung | overrides | AOR (°) | abs(error) (°) | wall (s/run) | CPU (s/run) | particle-steps | front ({measure}) |\n|---|---|---:|---:|---:|---:|---:|---|"
    );
    for (i, r) in results.iter().enumerate() {
        let (m, sd) = r.aor();
        let (e, se) = r.error(refr);
        let _ = writeln!(
            s,
            "| {} | `{}` | {m:.2} ± {sd:.2} | {e:.2} ± {se:.2} | {:.2} | {:.2} | {:.3e} | {} |",
            r.name,
            overrides_text(&r.overrides),
            r.mean_of(|c| c.wall_s),
            r.mean_of(|c| c.cpu_s),
            r.mean_of(|c| c.particle_steps),
            match r.failures() {
                (0, _) if front.contains(&i) => "yes".to_string(),
                (0, _) => "no".to_string(),
                (n, m) => format!("— ({n} run(s) stopped: {})", m.unwrap_or("")),
            }
        );
    }
    s.push_str(&profile_lines(results, points, front, marks, measure));
    s
}

fn profile_lines(
    results: &[RungResult],
    points: &[ParetoPoint],
    front: &[usize],
    marks: &[(String, Option<usize>)],
    measure: &str,
) -> String {
    let refr = &results[0];
    let mut s = format!("\nThe profiles' own models, error against {measure} per run:\n\n");
    for (name, hit) in marks {
        match hit {
            Some(i) => {
                let (e, se) = results[*i].error(refr);
                let _ = writeln!(
                    s,
                    "- **{name}**: rung `{}`, error {e:.2} ± {se:.2}°, {:.2} s {measure} per run: {}.",
                    results[*i].name,
                    points[*i].x,
                    front_status(points, front, *i)
                );
            }
            None => {
                let _ = writeln!(s, "- **{name}**: its model is not on this ladder (no rung equals it).");
            }
        }
    }
    s
}
