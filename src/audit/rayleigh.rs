//! Eq. 21, the Rayleigh time: `T_R = 1.625 R_min sqrt(ρ/E)` as printed, with the paper's
//! 6.4175e-9 s. R_min is not printed, so the value cannot be recomputed; the audit reports the
//! R_min it implies for PEEK and CF under Eq. 21 and under the standard Rayleigh form
//! `T_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766)`, `G = E / (2(1 + ν))`, and compares Eq. 21's
//! prefactor with the standard one.

use crate::audit::compare::{cannot, compare};
use crate::audit::inputs::PaperInputs;
use crate::audit::params::AuditParams;
use crate::pipeline::records::AuditRecord;

/// Standard Rayleigh time of a sphere of radius `r` (m), density `rho`, modulus `e`, Poisson `nu`.
pub fn rayleigh_standard(r: f64, rho: f64, e: f64, nu: f64) -> f64 {
    let g = e / (2.0 * (1.0 + nu));
    std::f64::consts::PI * r * (rho / g).sqrt() / (0.1631 * nu + 0.8766)
}

/// Eq. 21 as printed with prefactor `k`.
pub fn rayleigh_eq21(k: f64, r: f64, rho: f64, e: f64) -> f64 {
    k * r * (rho / e).sqrt()
}

/// The Eq. 21 checks.
pub fn eq21(inp: &PaperInputs, p: &AuditParams) -> anyhow::Result<Vec<AuditRecord>> {
    let k = inp.text_value("eq21_prefactor")?;
    let t = inp.text_value("rayleigh_time_s")?;
    let mat =
        |n: &str| inp.materials.iter().find(|m| m.material == n).ok_or_else(|| anyhow::anyhow!("table01 has no {n}"));
    let peek = mat("PEEK")?;
    let cf = mat("CF")?;
    let d10 = inp.psd.iter().find(|q| q.quantile == "D10").ok_or_else(|| anyhow::anyhow!("table03 has no D10"))?;
    let mut parts = Vec::new();
    for (m, d10_um) in [(peek, d10.peek_um), (cf, d10.cf_um)] {
        let e = m.youngs_modulus_gpa * 1e9;
        let rho = m.density_kg_m3;
        let r21 = t.value / rayleigh_eq21(k.value, 1.0, rho, e);
        let rstd = t.value / rayleigh_standard(1.0, rho, e, m.poisson);
        let t_d10 = rayleigh_eq21(k.value, 0.5 * d10_um * 1e-6, rho, e);
        parts.push(format!(
            "{}: Eq. 21 implies R_min = {:.3} um, the standard form {:.3} um; with R = D10/2 = {:.2} um Eq. 21 gives {:.3e} s",
            m.material,
            r21 * 1e6,
            rstd * 1e6,
            0.5 * d10_um,
            t_d10
        ));
    }
    let mut out = vec![cannot(
        "Eq. 21 / Rayleigh time 6.4175e-9 s",
        t.value,
        None,
        format!(
            "R_min and the material used are not printed. {}. A CF fibre radius of ~3.5 um (7 um diameter, typical of carbon fibre) fits the standard form with CF's rho and E; no printed size gives 6.4175e-9 s through Eq. 21.",
            parts.join("; ")
        ),
    )];
    // Prefactor: the standard form written as c R sqrt(rho/E) has c = pi sqrt(2(1+nu)) / (0.1631 nu + 0.8766).
    let c_std = |nu: f64| std::f64::consts::PI * (2.0 * (1.0 + nu)).sqrt() / (0.1631 * nu + 0.8766);
    out.push(compare(
        "Eq. 21 / prefactor against the standard Rayleigh form (PEEK nu)",
        k,
        c_std(peek.poisson),
        0.0,
        p.ulp_slack,
        format!(
            "The standard T_R = pi R sqrt(rho/G)/(0.1631 nu + 0.8766) written as c R sqrt(rho/E) has c = {:.4} for nu = {} (PEEK) and {:.4} for nu = {} (CF): Eq. 21's 1.625 is {:.2}x smaller, i.e. Eq. 21 gives a time step ~3.4x shorter than the standard bound (conservative).",
            c_std(peek.poisson),
            peek.poisson,
            c_std(cf.poisson),
            cf.poisson,
            c_std(peek.poisson) / k.value
        ),
    ));
    Ok(out)
}
