//! Text renderings of the audit: CSV tables and a readable Markdown summary.

use crate::audit::compare::sig;
use crate::audit::AuditOutput;
use crate::pipeline::records::{AuditRecord, AuditStatus};
use crate::stats::anova::Anova;

fn opt(v: Option<f64>) -> String {
    v.map(|x| sig(x, 6)).unwrap_or_default()
}

/// An ANOVA as CSV: `source,sum_sq,df,mean_sq,f_value,p_value`, then summary rows.
pub fn anova_csv(a: &Anova) -> String {
    let mut s = String::from("source,sum_sq,df,mean_sq,f_value,p_value\n");
    for r in &a.rows {
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            r.source,
            sig(r.sum_sq, 6),
            r.df,
            opt(r.mean_sq),
            opt(r.f_value),
            opt(r.p_value)
        ));
    }
    s.push_str(&format!("R2,{},,,,\n", sig(a.r2, 6)));
    s.push_str(&format!("AdjR2,{},,,,\n", sig(a.adj_r2, 6)));
    s.push_str(&format!("PredR2,{},,,,\n", opt(a.pred_r2)));
    s.push_str(&format!("AdeqPrecision,{},,,,\n", opt(a.adeq_precision)));
    s.push_str(&format!("StdDev,{},,,,\n", sig(a.std_dev, 6)));
    s.push_str(&format!("Mean,{},,,,\n", sig(a.mean, 6)));
    s
}

/// Coefficients of an ANOVA's model as CSV.
pub fn coefficients_csv(a: &Anova) -> String {
    let mut s = String::from("term,coefficient\n");
    for (n, c) in a.term_names.iter().zip(&a.fit.coefficients) {
        s.push_str(&format!("{n},{}\n", sig(*c, 8)));
    }
    s
}

/// The Eq. 25/26 comparison as CSV.
pub fn equations_csv(out: &AuditOutput) -> String {
    let mut s =
        String::from("term_actual,eq26_printed,eq26_recomputed,eq25_printed,eq25_from_fit,eq25_from_printed_eq26\n");
    for (t, a, b, c, d, e) in &out.equations {
        s.push_str(&format!("{t},{},{},{},{},{}\n", sig(*a, 6), sig(*b, 6), sig(*c, 8), sig(*d, 8), sig(*e, 8)));
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn status(s: AuditStatus) -> &'static str {
    match s {
        AuditStatus::Agrees => "agrees",
        AuditStatus::Disagrees => "disagrees",
        AuditStatus::CannotReproduce => "cannot_reproduce",
    }
}

/// All records as CSV.
pub fn records_csv(recs: &[AuditRecord]) -> String {
    let mut s = String::from("location,paper,recomputed,status,note\n");
    for r in recs {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            csv_field(&r.location),
            r.paper,
            r.recomputed.map(|v| v.to_string()).unwrap_or_default(),
            status(r.status),
            csv_field(&r.note)
        ));
    }
    s
}

/// A readable summary: counts, then every record grouped by its table/equation.
pub fn markdown(out: &AuditOutput) -> String {
    let recs = &out.records;
    let main: Vec<&AuditRecord> = recs.iter().filter(|r| !r.location.contains("/ hypothesis ")).collect();
    let count = |st: AuditStatus| main.iter().filter(|r| r.status == st).count();
    let mut s = String::from("# Audit: the paper checked against itself\n\n");
    s.push_str(&format!(
        "{} checks of the paper's numbers: {} agree, {} disagree, {} cannot be reproduced from what is printed. \
         A further {} records test rejected alternative readings of Table 8 (location `... / hypothesis ...`); \
         they disagree by design and show why the primary reading was chosen.\n\n",
        main.len(),
        count(AuditStatus::Agrees),
        count(AuditStatus::Disagrees),
        count(AuditStatus::CannotReproduce),
        recs.len() - main.len()
    ));
    s.push_str(
        "## Disagreements and open items\n\n| location | paper | recomputed | status | note |\n|---|---|---|---|---|\n",
    );
    for r in main.iter().filter(|r| r.status != AuditStatus::Agrees) {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            r.location,
            r.paper,
            r.recomputed.map(|v| sig(v, 6)).unwrap_or_default(),
            status(r.status),
            r.note.replace('|', "/")
        ));
    }
    s.push_str("\n## Every check\n\n| location | paper | recomputed | status |\n|---|---|---|---|\n");
    for r in recs {
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.location,
            r.paper,
            r.recomputed.map(|v| sig(v, 6)).unwrap_or_default(),
            status(r.status)
        ));
    }
    s.push_str("\n## Recomputed Table 7 (from Table 6)\n\n```\n");
    s.push_str(&anova_csv(&out.table7));
    s.push_str("```\n\n## Recomputed Table 9 (primary hypothesis)\n\n```\n");
    s.push_str(&anova_csv(&out.table9));
    s.push_str("```\n\n## Eqs. 25 and 26\n\n```\n");
    s.push_str(&equations_csv(out));
    s.push_str("```\n");
    s
}
