//! The AOR case of the calibration chain: one DEM angle-of-repose run of the model at
//! some factor values and packing seed ([`AorCase`], a [`crate::pipeline::CaseKind`]),
//! batches of them ([`run_cases`], through the running stage's case runner: results in
//! input order, each case deterministic, so a batch is bit-identical at any thread count),
//! their cost estimate and the AOR read from a run.

use super::factors::{contact_table, Factor};
use super::model::ModelFile;
use super::replicates::{run_replicated, PointRuns, Replicates};
use crate::limits::CostLimits;
use crate::pipeline::records::VerifyRecord;
use crate::scenes::aor::{run_aor, AorRun};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};

/// One AOR case of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// CF mass fraction of the powder.
    pub cf_mass_fraction: f64,
    /// Factor values (real units, one per Table 2 factor).
    pub values: Vec<f64>,
    /// Packing seed.
    pub seed: u64,
}

/// Run `cases` in parallel; `bar` advances by one per finished case.
///
/// The cases go through the running stage's case runner
/// ([`crate::pipeline::StageContext::cases`], installed for this thread by the pipeline):
/// locally (rayon, one case per task) or on Slurm, each result cached in
/// `results/.cases/<hash>/`. Outside a pipeline run they run in-process, uncached.
pub fn run_cases(m: &ModelFile, factors: &[Factor], cases: &[Case], bar: &ProgressBar) -> anyhow::Result<Vec<AorRun>> {
    let inputs: Vec<AorCaseInput> = cases
        .iter()
        .map(|c| AorCaseInput {
            model: m.clone(),
            factors: factors.to_vec(),
            cf_mass_fraction: c.cf_mass_fraction,
            values: c.values.clone(),
            seed: c.seed,
        })
        .collect();
    crate::pipeline::cases::current().run::<AorCase>(&inputs, &|n| bar.inc(n))
}

/// The AOR runs of a DOE stage's design ([`run_design`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Design<'a> {
    /// Coded coordinates of each point (a point equal to an earlier one replicates it).
    pub coded: &'a [Vec<f64>],
    /// Factor values of each point (real units, one per Table 2 factor).
    pub values: Vec<Vec<f64>>,
    /// CF mass fraction of the powder.
    pub cf_mass_fraction: f64,
    /// The stage's base packing seed.
    pub seed: u64,
    /// Seeds per point.
    pub replicates: &'a Replicates,
}

impl Design<'_> {
    /// The most runs the design can take (every point at `max_seeds`).
    pub fn max_runs(&self) -> usize {
        self.coded.len() * self.replicates.max_seeds
    }
}

/// Run every point of `design` under its seeds rule ([`run_replicated`]); `bar` grows by
/// each round's runs and advances by one per finished run.
pub fn run_design(
    m: &ModelFile,
    factors: &[Factor],
    design: &Design,
    bar: &ProgressBar,
) -> anyhow::Result<Vec<PointRuns<AorRun>>> {
    run_replicated(
        design.replicates,
        design.seed,
        design.coded,
        &mut |batch| {
            let cases: Vec<Case> = batch
                .iter()
                .map(|&(i, seed)| Case {
                    cf_mass_fraction: design.cf_mass_fraction,
                    values: design.values[i].clone(),
                    seed,
                })
                .collect();
            run_cases(m, factors, &cases, bar)
        },
        &aor_value,
        &mut |n| bar.inc_length(n as u64),
    )
}

/// One AOR case as the case store holds it: the model, the factors and one [`Case`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AorCaseInput {
    /// The model and its measured inputs.
    pub model: ModelFile,
    /// Table 2's factors.
    pub factors: Vec<Factor>,
    /// [`Case::cf_mass_fraction`].
    pub cf_mass_fraction: f64,
    /// [`Case::values`].
    pub values: Vec<f64>,
    /// [`Case::seed`].
    pub seed: u64,
}

/// The case kind of [`run_cases`]: one DEM AOR run (`repro case run` finds it by name).
pub struct AorCase;

impl crate::pipeline::CaseKind for AorCase {
    const NAME: &'static str = "calibration.aor";
    type Input = AorCaseInput;
    type Output = AorRun;

    fn run(c: &AorCaseInput) -> anyhow::Result<AorRun> {
        let m = &c.model;
        let table = contact_table(&m.inputs, &c.factors, &c.values)?;
        run_aor(&m.model.scene, &m.powder_model(c.cf_mass_fraction, table), &m.model.reading, c.seed)
    }
}

/// Estimated wall time (s) of `n` AOR cases at CF fraction `w` on `threads` cores.
pub fn estimated_seconds(m: &ModelFile, n: usize, w: f64, threads: usize) -> f64 {
    let ps = crate::scenes::aor::estimated_particle_steps(
        &m.model.scene,
        &m.model.reduction,
        &m.model.mix,
        &m.inputs.solids,
        &m.powder(w),
        m.damped_step_factor(w),
    );
    ps * n as f64 / (m.model.throughput * threads.max(1) as f64)
}

/// The file and key that declare the chain's DEM model (carried downstream in `model.json`).
pub const MODEL_SOURCE: (&str, &str) = ("stages/pb.toml", "model.scene");

/// Check one AOR case of `m` at CF fraction `w` against `limits` (the largest of the
/// stage's cases: the one with the most CF) before any runs: steps `max_time / dt` (plus
/// the cylinder's settling) and memory, from [`crate::scenes::aor::estimated_cost`].
pub fn check_cost(m: &ModelFile, w: f64, limits: &CostLimits) -> Result<(), crate::error::InputError> {
    check_cost_as(m, w, limits, MODEL_SOURCE.0, MODEL_SOURCE.1)
}

/// [`check_cost`], a refusal naming `file` and `key` (a fidelity rung's overrides).
pub fn check_cost_as(
    m: &ModelFile,
    w: f64,
    limits: &CostLimits,
    file: &str,
    key: &str,
) -> Result<(), crate::error::InputError> {
    let c = crate::scenes::aor::estimated_cost(
        &m.model.scene,
        &m.model.reduction,
        &m.model.mix,
        &m.inputs.solids,
        &m.powder(w),
        m.damped_step_factor(w),
    );
    if c.spheres.is_nan() {
        // The powder cannot be drawn (cut-offs leave nothing): the run says why.
        return Ok(());
    }
    let est = crate::limits::CostEstimate {
        steps: c.steps,
        memory: c.spheres * crate::limits::DEM_BYTES_PER_SPHERE,
        detail: format!(
            "one AOR case at CF fraction {w}: {:.3e} spheres from particles, dt {:.3e} s from reduction.dt_rayleigh_fraction, reduction.stiffness_scale and the most damped pair's e, over max_time {} s",
            c.spheres, c.dt, m.model.scene.max_time
        ),
    };
    limits.check(&est, file, key)
}

/// Check the cost of a stage's cases against `limits` ([`check_cost`]; refused: an
/// [`crate::error::InputError`], before any case runs) and print the run-time estimate
/// (unless `quiet`).
pub fn announce(quiet: bool, limits: &CostLimits, stage: &str, m: &ModelFile, n: usize, w: f64) -> anyhow::Result<()> {
    check_cost(m, w, limits)?;
    if !quiet {
        let t = estimated_seconds(m, n, w, rayon::current_num_threads());
        eprintln!(
            "  {stage}: {n} DEM AOR cases, estimated {:.0} s (upper bound at {:.1e} particle-steps/s per core)",
            t, m.model.throughput
        );
    }
    Ok(())
}

/// The AOR of a run as the paper reports it: the mean of the four directions (Table 12
/// "Average"); the all-round fit when no direction could be fitted.
pub fn aor_value(r: &AorRun) -> f64 {
    r.angle_deg
}

/// Direction angles x+, x−, y+, y− (NaN where the wedge could not be fitted).
pub fn directions(r: &AorRun) -> [f64; 4] {
    let mut out = [f64::NAN; 4];
    let Some(reading) = &r.reading else {
        return out;
    };
    for (k, d) in reading.directions.iter().enumerate().take(4) {
        out[k] = d.fit.as_ref().map(|f| f.angle_deg).unwrap_or(f64::NAN);
    }
    out
}

/// The records whose reproduced value is finite, for `verify.json` (a reading that could
/// not be made, e.g. a direction without a fittable flank, has no record: JSON has no NaN).
pub fn finite_records(mut records: Vec<VerifyRecord>) -> Vec<VerifyRecord> {
    records.retain(|r| r.reproduced.is_finite());
    records
}
