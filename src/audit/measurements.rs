//! Checks of the directly measured tables: Table 4 (μ = tan of the mean tilt, e = v_off/v_app,
//! Eq. 22), Table 5 (bulk density from masses), Tables 11–12 (AOR averages and errors, the
//! text's "maximal variance of 4.89 %") and Table 13 (surface-smoothness improvements).

use crate::audit::compare::{compare, decided};
use crate::audit::inputs::PaperInputs;
use crate::audit::params::AuditParams;
use crate::pipeline::records::AuditRecord;

/// μ = tan(mean of the three tilt angles).
pub fn mu_from_tilts(a: &[f64]) -> f64 {
    (a.iter().sum::<f64>() / a.len() as f64).to_radians().tan()
}

/// Table 4: μ and e for every pair.
pub fn table4(inp: &PaperInputs, p: &AuditParams) -> Vec<AuditRecord> {
    let mut out = Vec::new();
    for r in &inp.friction {
        let tilts = [r.alpha1_deg, r.alpha2_deg, r.alpha3_deg];
        let mu = mu_from_tilts(&tilts);
        // Tilt angles are printed to 0.01 deg: propagate.
        let bound = crate::audit::compare::rounding_bound(&|x: &[f64]| mu_from_tilts(x), &tilts, &[0.005; 3]);
        let mean_tan = tilts.iter().map(|a| a.to_radians().tan()).sum::<f64>() / 3.0;
        out.push(compare(
            format!("Table 4 / {} / mu", r.pair),
            r.mu,
            mu,
            bound,
            p.ulp_slack,
            format!("mu = tan(mean tilt) (Section 3.1 (4)); the mean of tan(tilt) would be {mean_tan:.5}."),
        ));
        let e = r.v_off_m_s / r.v_app_m_s;
        out.push(compare(format!("Table 4 / {} / e", r.pair), r.e, e, 0.0, p.ulp_slack, "e = v_off / v_app (Eq. 22)."));
    }
    out
}

/// Table 5: bulk density = (full − empty) / volume.
pub fn table5(inp: &PaperInputs, p: &AuditParams) -> Vec<AuditRecord> {
    inp.bulk
        .iter()
        .map(|r| {
            let rho = (r.full_g - r.empty_g) / r.volume_ml;
            compare(
                format!("Table 5 / {} / Bulk density", r.powder),
                r.bulk_density_g_cm3,
                rho,
                0.0,
                p.ulp_slack,
                "rho_bulk = (m_full - m_empty) / V.",
            )
        })
        .collect()
}

/// Tables 11 and 12: averages, errors, and the text's maximal error.
pub fn tables11_12(inp: &PaperInputs, p: &AuditParams) -> anyhow::Result<Vec<AuditRecord>> {
    let mut out = Vec::new();
    for r in &inp.aor_exp {
        let m = (r.group1_deg + r.group2_deg + r.group3_deg) / 3.0;
        out.push(compare(
            format!("Table 11 / {} / Average", r.powder),
            r.average_deg,
            m,
            0.0,
            p.ulp_slack,
            "Mean of the three groups.",
        ));
    }
    let mut max_err: f64 = 0.0;
    for r in &inp.aor_sim {
        let m = (r.x_plus_deg + r.x_minus_deg + r.y_plus_deg + r.y_minus_deg) / 4.0;
        out.push(compare(
            format!("Table 12 / {} / Average", r.material),
            r.average_deg,
            m,
            0.0,
            p.ulp_slack,
            "Mean of the four directions x+, x-, y+, y-.",
        ));
        let err_unrounded = 100.0 * (m - r.experimental_deg).abs() / r.experimental_deg;
        let err_printed = 100.0 * (r.average_deg.value - r.experimental_deg).abs() / r.experimental_deg;
        out.push(compare(
            format!("Table 12 / {} / Error", r.material),
            r.error_pct,
            err_unrounded,
            0.0,
            p.ulp_slack,
            format!("Error = |average - experiment| / experiment x 100 from the unrounded average; from the printed average it is {err_printed:.3} %."),
        ));
        max_err = max_err.max(err_unrounded);
        // The experimental column must equal Table 11's average.
        if let Some(e) = inp.aor_exp.iter().find(|e| e.powder == r.material) {
            out.push(decided(
                format!("Table 12 / {} / Experimental AOR", r.material),
                r.experimental_deg,
                e.average_deg.value,
                (r.experimental_deg - e.average_deg.value).abs() < 1e-9,
                "Experimental column of Table 12 against the average of Table 11.",
            ));
        }
    }
    let printed = inp.text_value("max_aor_error_pct")?;
    out.push(compare(
        "Table 12 / maximal error (Section 4.3 text)",
        printed,
        max_err,
        0.0,
        p.ulp_slack,
        "The text's \"maximal variance of 4.89 %\" is the largest relative error of Table 12 (not a variance).",
    ));
    Ok(out)
}

/// Table 13: improvement = (std_PEEK − std) / std_PEEK × 100.
pub fn table13(inp: &PaperInputs, p: &AuditParams) -> anyhow::Result<Vec<AuditRecord>> {
    let peek =
        inp.surface.iter().find(|r| r.powder == "PEEK").ok_or_else(|| anyhow::anyhow!("table13 has no PEEK row"))?;
    let mut out = Vec::new();
    for r in inp.surface.iter().filter(|r| r.powder != "PEEK") {
        if let Some(pr) = r.experiment_improvement_pct {
            let v = 100.0 * (peek.experiment_std - r.experiment_std) / peek.experiment_std;
            out.push(compare(
                format!("Table 13 / {} / experiment improvement", r.powder),
                pr,
                v,
                0.0,
                p.ulp_slack,
                "(std_PEEK - std) / std_PEEK x 100.",
            ));
        }
        if let Some(pr) = r.simulation_improvement_pct {
            let v = 100.0 * (peek.simulation_std - r.simulation_std) / peek.simulation_std;
            out.push(compare(
                format!("Table 13 / {} / simulation improvement", r.powder),
                pr,
                v,
                0.0,
                p.ulp_slack,
                "(std_PEEK - std) / std_PEEK x 100.",
            ));
        }
    }
    Ok(out)
}
