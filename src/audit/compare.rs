//! Building audit records: comparison at printed precision and propagated input rounding.

use crate::audit::printed::Printed;
use crate::pipeline::records::{AuditRecord, AuditStatus};

/// Compare a recomputed value with a printed one. Agrees when
/// `|recomputed − printed| ≤ slack · half_ulp(printed) + input_bound`, where `input_bound` is the
/// propagated rounding of the printed inputs (0 when the inputs are exact). The note gets the
/// difference and the tolerance appended.
pub fn compare(
    location: impl Into<String>,
    printed: Printed,
    recomputed: f64,
    input_bound: f64,
    slack: f64,
    note: impl Into<String>,
) -> AuditRecord {
    // A tiny relative allowance so that exact decimal ties (35.905 printed as 35.90) agree.
    let tol = (slack * printed.half_ulp() + input_bound) * (1.0 + 1e-9) + 1e-12 * printed.value.abs();
    let diff = recomputed - printed.value;
    let status = if diff.is_finite() && diff.abs() <= tol { AuditStatus::Agrees } else { AuditStatus::Disagrees };
    let mut note = note.into();
    if !note.is_empty() {
        note.push(' ');
    }
    note.push_str(&format!(
        "[recomputed {} vs printed {}: diff {:.3e}; tolerance {:.3e} = {} x half-ulp {:.1e}{}]",
        sig(recomputed, 6),
        printed.value,
        diff,
        tol,
        slack,
        printed.half_ulp(),
        if input_bound > 0.0 { format!(" + input rounding {input_bound:.2e}") } else { String::new() }
    ));
    AuditRecord { location: location.into(), paper: printed.value, recomputed: finite(recomputed), status, note }
}

/// A record that cannot be recomputed from what the paper prints.
pub fn cannot(
    location: impl Into<String>,
    paper: f64,
    best_guess: Option<f64>,
    note: impl Into<String>,
) -> AuditRecord {
    AuditRecord {
        location: location.into(),
        paper,
        recomputed: best_guess.and_then(finite),
        status: AuditStatus::CannotReproduce,
        note: note.into(),
    }
}

/// A record with an explicitly decided status (structural checks: counts, identities).
pub fn decided(
    location: impl Into<String>,
    paper: f64,
    recomputed: f64,
    agrees: bool,
    note: impl Into<String>,
) -> AuditRecord {
    AuditRecord {
        location: location.into(),
        paper,
        recomputed: finite(recomputed),
        status: if agrees { AuditStatus::Agrees } else { AuditStatus::Disagrees },
        note: note.into(),
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Format with `n` significant digits.
pub fn sig(v: f64, n: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10().floor() as i32;
    if (-4..6).contains(&e) {
        let d = (n as i32 - 1 - e).max(0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{:.*e}", n - 1, v)
    }
}

/// First-order worst-case change of `f` when each input `x[i]` moves by up to `half[i]`
/// (the rounding of a printed input): `Σ |∂f/∂x_i| · half[i]`, by central differences.
pub fn rounding_bound(f: &dyn Fn(&[f64]) -> f64, x: &[f64], half: &[f64]) -> f64 {
    let mut total = 0.0;
    let mut xp = x.to_vec();
    for i in 0..x.len() {
        if half[i] == 0.0 {
            continue;
        }
        xp[i] = x[i] + half[i];
        let up = f(&xp);
        xp[i] = x[i] - half[i];
        let dn = f(&xp);
        xp[i] = x[i];
        let d = 0.5 * (up - dn).abs();
        if d.is_finite() {
            total += d;
        }
    }
    total
}
