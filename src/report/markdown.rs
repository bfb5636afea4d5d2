//! The Markdown twin of the HTML page (GitHub-flavoured tables; figures as
//! images pointing at the copies under `figures/`).

use super::format::{self, md_cell as c, short_key};
use super::{figure_copy_path, regenerate_command, AuditRow, ReportData, StageBundle};
use std::fmt::Write;

/// Render the report as Markdown.
pub fn render(d: &ReportData) -> String {
    let mut m = String::new();
    let (n, ok) = d.verify_counts();
    let audit: Vec<String> = d.audit_counts().iter().map(|(s, k)| format!("{k} {s}")).collect();
    let _ = write!(
        m,
        "# {}\n\n\
         Every number this pipeline reproduces, beside the paper's; every figure; the paper checked \
         against itself; where each number comes from and what it cost. Check any number with \
         `repro verify`; rebuild any stage with `repro run STAGE --force`.\n\n\
         | | |\n|---|---|\n\
         | stages reported | {} |\n\
         | paper numbers reproduced | {n}: {ok} within tolerance, {} outside |\n\
         | audit checks | {} |\n\
         | figures | {} |\n\
         | compute time of the reported builds | {} |\n\n",
        c(&d.title),
        d.stages.len(),
        n - ok,
        if audit.is_empty() { "none".to_string() } else { audit.join(", ") },
        d.figure_count(),
        format::seconds(d.total_wall_time())
    );

    m.push_str(
        "## 1. Paper vs reproduced\n\n\
        Difference: (ours − paper)/|paper| in %, or the absolute difference when the paper's value \
        is 0; pass: |difference| ≤ tolerance.\n\n",
    );
    let mut any = false;
    for s in d.stages.iter().filter(|s| !s.verify.is_empty()) {
        any = true;
        let _ = writeln!(m, "### {}\n", s.name);
        prov(&mut m, s);
        m.push_str("| location | paper | ours | difference | tolerance | pass |\n|---|---:|---:|---:|---:|---|\n");
        for r in &s.verify {
            let _ = writeln!(
                m,
                "| {} | {} | {} | {} | {} | {} |",
                c(&r.location),
                format::num(r.paper),
                format::num(r.reproduced),
                format::diff(r.rel_diff, r.paper),
                format::tolerance(r.tolerance, r.paper),
                if r.ok { "pass" } else { "**FAIL**" }
            );
        }
        m.push('\n');
    }
    if !any {
        m.push_str("No stage wrote a `verify.json`.\n\n");
    }

    m.push_str("## 2. Figures\n\n");
    for s in d.stages.iter().filter(|s| !s.figures.is_empty()) {
        let _ = writeln!(m, "### {}\n", s.name);
        prov(&mut m, s);
        for f in &s.figures {
            let p = figure_copy_path(&s.name, &f.path);
            let _ = writeln!(m, "![{} / {}]({p})\n\n*`{}` of stage `{}`*\n", s.name, f.path, f.path, s.name);
        }
    }
    if d.figure_count() == 0 {
        m.push_str("No stage wrote an SVG figure.\n\n");
    }

    for s in d.stages.iter().filter(|s| s.notes.is_some()) {
        let _ = writeln!(m, "## Stage notes: {}\n", s.name);
        prov(&mut m, s);
        m.push_str(s.notes.as_deref().unwrap_or("").trim_end());
        m.push_str("\n\n");
    }

    m.push_str("## 3. The paper checked against itself (audit)\n\n");
    let mut any = false;
    for s in d.stages.iter().filter(|s| !s.audit.is_empty()) {
        any = true;
        let _ = writeln!(m, "### {}\n", s.name);
        prov(&mut m, s);
        let (agree, other): (Vec<&AuditRow>, Vec<&AuditRow>) = s.audit.iter().partition(|r| r.status == "agrees");
        let _ = writeln!(
            m,
            "{} checks: {} agree, {} disagree or cannot be reproduced (listed first).\n",
            s.audit.len(),
            agree.len(),
            other.len()
        );
        audit_table(&mut m, &other);
        audit_table(&mut m, &agree);
        m.push('\n');
    }
    if !any {
        m.push_str("No stage wrote an `audit.json`.\n\n");
    }

    m.push_str(
        "## 4. Provenance and cost\n\n\
        | stage | cache key | wall time | outputs | built from | regenerate |\n|---|---|---:|---:|---|---|\n",
    );
    for s in &d.stages {
        match &s.manifest {
            Some(mf) => {
                let ups: Vec<String> =
                    mf.key_parts.inputs.iter().map(|(k, v)| format!("{k} `{}`", short_key(v))).collect();
                let _ = writeln!(
                    m,
                    "| {} | `{}` | {} | {} files, {} | {} | `{}` |",
                    c(&s.name),
                    mf.key,
                    format::seconds(mf.wall_time_s),
                    mf.outputs.len(),
                    format::bytes(mf.outputs.iter().map(|o| o.size).sum()),
                    if ups.is_empty() { "—".to_string() } else { ups.join(", ") },
                    regenerate_command(&s.name)
                );
            }
            None => {
                let _ =
                    writeln!(m, "| {} | no readable manifest | | | | `{}` |", c(&s.name), regenerate_command(&s.name));
            }
        }
    }
    let _ = writeln!(m, "| **total** | | **{}** | | | `repro all` |\n", format::seconds(d.total_wall_time()));

    let p = d.problems();
    if !p.is_empty() {
        m.push_str("## Problems reading the outputs\n\n");
        for (s, msg) in p {
            let _ = writeln!(m, "- `{s}`: {}", c(msg));
        }
        m.push('\n');
    }
    m
}

fn audit_table(m: &mut String, rows: &[&AuditRow]) {
    if rows.is_empty() {
        return;
    }
    m.push_str("| location | paper | recomputed | status | note |\n|---|---:|---:|---|---|\n");
    for r in rows {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} |",
            c(&r.location),
            format::num(r.paper),
            format::num(r.recomputed),
            c(&r.status),
            c(&r.note)
        );
    }
    m.push('\n');
}

fn prov(m: &mut String, s: &StageBundle) {
    let key = s.manifest.as_ref().map(|x| x.key.as_str()).unwrap_or("(no manifest)");
    let _ = writeln!(
        m,
        "stage `{}` · build `{}` · regenerate: `{}` · check: `repro verify`\n",
        s.name,
        short_key(key),
        regenerate_command(&s.name)
    );
}
