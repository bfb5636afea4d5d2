//! Checks of the Box–Behnken response surface: Table 8 (is it a BBD?), Table 9 (reduced-model
//! ANOVA), Eqs. 25–26 (the model in actual and coded units, and their consistency through
//! Eq. 23) and Table 10 (the GA optimum in Eq. 26 and its coded → real conversion).
//!
//! Two features of the print are tested as hypotheses, each by refitting and comparing:
//! runs 5–8 of Table 8 print X1 = 0.155 where a BBD has the centre 0.105 (typo vs. real), and
//! Table 9's p-values imply 11 residual df (17 runs) where Table 8 prints 13 runs (one centre
//! point printed of five, the replicates of a deterministic DEM run being identical).

use crate::audit::compare::{compare, decided, rounding_bound, sig};
use crate::audit::inputs::{CoefRow, PaperInputs};
use crate::audit::params::AuditParams;
use crate::audit::printed::Printed;
use crate::audit::screening::compare_anova;
use crate::doe::box_behnken::box_behnken;
use crate::doe::coding::{FactorRange, Factors};
use crate::doe::response_surface::{coded_to_actual, eval, Polynomial};
use crate::pipeline::records::AuditRecord;
use crate::stats::anova::{anova, Anova};
use crate::stats::elimination::backward_eliminate;
use crate::stats::fdist::f_sf;
use crate::stats::terms::{full_quadratic, Term};

/// Names of the three BBD factors in actual units, and their coded letters (Eq. 26).
pub const ACTUAL: [&str; 3] = ["X0", "X1", "X5"];
/// Coded letters: A ↔ X0, B ↔ X1, C ↔ X5 (Section 4.2).
pub const CODED: [&str; 3] = ["A", "B", "C"];

/// A reading of Table 8.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hypothesis {
    /// Short label used in locations and CSVs.
    pub label: &'static str,
    /// Replace an off-level X1 (0.155 in runs 5–8) by the range centre (a typo for 0.105).
    pub x1_typo: bool,
    /// Total number of centre runs (1 = as printed; the replicates repeat run 13's response).
    pub centre_points: usize,
}

/// The BBD factors from Table 2.
pub fn bbd_factors(inp: &PaperInputs) -> anyhow::Result<Factors> {
    Ok(Factors(
        ACTUAL
            .iter()
            .map(|s| inp.factor(s).map(|f| FactorRange::new(*s, f.low, f.high)))
            .collect::<anyhow::Result<_>>()?,
    ))
}

/// Design points (actual units), responses and the responses' rounding half-widths.
pub type BbdData = (Vec<Vec<f64>>, Vec<f64>, Vec<f64>);

/// Points (actual units), responses and response rounding half-widths under hypothesis `h`.
pub fn bbd_data(inp: &PaperInputs, h: Hypothesis) -> anyhow::Result<BbdData> {
    let f = bbd_factors(inp)?;
    let x1 = &f.0[1];
    let mut pts = Vec::new();
    let mut y = Vec::new();
    let mut half = Vec::new();
    let on_level = |v: f64, r: &FactorRange| [r.low, r.centre(), r.high].iter().any(|l| (v - l).abs() < 1e-9);
    let mut centre: Option<(Vec<f64>, f64, f64)> = None;
    for r in &inp.bbd {
        let mut p = vec![r.X0, r.X1, r.X5];
        if h.x1_typo && !on_level(r.X1, x1) {
            p[1] = x1.centre();
        }
        let coded = f.to_coded(&p);
        if coded.iter().all(|c| c.abs() < 1e-9) {
            centre = Some((p.clone(), r.aor_deg.value, r.aor_deg.half_ulp()));
        }
        pts.push(p);
        y.push(r.aor_deg.value);
        half.push(r.aor_deg.half_ulp());
    }
    if h.centre_points > 1 {
        let (p, v, hu) = centre.ok_or_else(|| anyhow::anyhow!("Table 8 has no centre run to replicate"))?;
        for _ in 1..h.centre_points {
            pts.push(p.clone());
            y.push(v);
            half.push(hu);
        }
    }
    Ok((pts, y, half))
}

/// Full-quadratic terms whose actual-unit names appear among `sources` (Table 9's rows).
pub fn terms_named(sources: &[String]) -> Vec<Term> {
    let mut t = vec![Term::intercept(3)];
    t.extend(full_quadratic(3).into_iter().skip(1).filter(|t| sources.iter().any(|s| *s == t.name(&ACTUAL))));
    t
}

/// ANOVA of `terms` on coded points.
pub fn fit_coded(f: &Factors, pts: &[Vec<f64>], y: &[f64], terms: &[Term]) -> Option<Anova> {
    let coded: Vec<Vec<f64>> = pts.iter().map(|p| f.to_coded(p)).collect();
    anova(&coded, y, terms, &ACTUAL).ok()
}

fn term_of(name: &str, names: &[&str]) -> Option<Term> {
    if name == "1" {
        return Some(Term::intercept(3));
    }
    full_quadratic(3).into_iter().find(|t| t.name(names) == name)
}

/// A printed coefficient list as a polynomial (`names`: the factor names used in the terms).
pub fn printed_polynomial(rows: &[CoefRow], names: &[&str]) -> anyhow::Result<Polynomial> {
    rows.iter()
        .map(|r| {
            term_of(&r.term, names)
                .map(|t| (t, r.coefficient.value))
                .ok_or_else(|| anyhow::anyhow!("unknown term `{}`", r.term))
        })
        .collect()
}

/// The four readings of Table 8 that the audit compares.
pub fn hypotheses(p: &AuditParams) -> [Hypothesis; 4] {
    [
        Hypothesis { label: "X1=0.105 (typo), 17 runs", x1_typo: true, centre_points: p.bbd_centre_points },
        Hypothesis { label: "X1=0.105 (typo), 13 runs", x1_typo: true, centre_points: 1 },
        Hypothesis { label: "X1=0.155 (as printed), 17 runs", x1_typo: false, centre_points: p.bbd_centre_points },
        Hypothesis { label: "X1=0.155 (as printed), 13 runs", x1_typo: false, centre_points: 1 },
    ]
}

/// Outputs of the response-surface audit.
pub struct RsmAudit {
    /// Audit records.
    pub records: Vec<AuditRecord>,
    /// The primary hypothesis' reduced-model ANOVA (actual-unit names).
    pub primary: Anova,
    /// Per hypothesis: label and its reduced-model ANOVA.
    pub alternatives: Vec<(String, Anova)>,
    /// Rows `term, eq26 printed, eq26 recomputed, eq25 printed, eq25 from fit, eq25 from printed eq26`.
    pub equations: Vec<(String, f64, f64, f64, f64, f64)>,
}

/// Run every response-surface check.
pub fn audit(inp: &PaperInputs, p: &AuditParams) -> anyhow::Result<RsmAudit> {
    let f = bbd_factors(inp)?;
    let sources: Vec<String> =
        inp.bbd_anova.iter().map(|r| r.source.clone()).filter(|s| s != "Model" && s != "R2" && s != "AdjR2").collect();
    let terms = terms_named(&sources);
    let hyps = hypotheses(p);
    let mut out = Vec::new();
    let mut fits = Vec::new();
    for h in hyps {
        let (pts, y, half) = bbd_data(inp, h)?;
        let a = fit_coded(&f, &pts, &y, &terms).ok_or_else(|| anyhow::anyhow!("BBD fit failed under {}", h.label))?;
        fits.push((h, pts, y, half, a));
    }
    let (h0, pts0, y0, half0, a0) = &fits[0];

    // Table 8: is it a Box-Behnken design, and what about X1 = 0.155?
    let coded_typo: Vec<Vec<f64>> = pts0.iter().take(inp.bbd.len()).map(|q| f.to_coded(q)).collect();
    let bbd = box_behnken(3, 1).map_err(anyhow::Error::msg)?;
    let same = bbd.len() == coded_typo.len()
        && bbd.iter().zip(&coded_typo).all(|(a, b)| a.iter().zip(b).all(|(u, v)| (u - v).abs() < 1e-9));
    out.push(decided(
        "Table 8 / design equals the 3-factor Box-Behnken design (runs 5-8 with X1 = 0.105)",
        inp.bbd.len() as f64,
        if same { inp.bbd.len() as f64 } else { 0.0 },
        same,
        "Coded with Table 2's ranges (Eq. 23), in the standard order of pairs (X0,X1), (X0,X5), (X1,X5) plus one centre run.",
    ));
    let x1_centre = f.0[1].centre();
    let (_, _, _, _, a_printed17) = &fits[2];
    let ss = |a: &Anova, s: &str| a.row(s).map(|r| r.sum_sq).unwrap_or(f64::NAN);
    let printed_ss = |s: &str| inp.bbd_anova.iter().find(|r| r.source == s).map(|r| r.sum_sq.value).unwrap_or(f64::NAN);
    for r in inp.bbd.iter().filter(|r| {
        (r.X1 - x1_centre).abs() > 1e-9 && (r.X1 - f.0[1].low).abs() > 1e-9 && (r.X1 - f.0[1].high).abs() > 1e-9
    }) {
        out.push(decided(
            format!("Table 8 / run {} / X1", r.run),
            r.X1,
            x1_centre,
            false,
            format!(
                "A BBD has X1 at its centre {} here (coded 0); the print says {} (coded {:.3}). Fitting Table 9's model with 0.105 gives SS(X0) = {:.2}, SS(X1) = {:.2} (Table 9: {}, {}); with 0.155 as printed SS(X0) = {:.2}, SS(X1) = {:.2}. So the ANOVA treated these runs as coded B = 0. Note 0.155 is the centre of [0.01, 0.30], the range by which Eq. 25 and Table 10 decode X0 and X1 (see `Eq. 25 / coding step`): either Table 8 mislabels these runs, or the fit software was given X0, X1 in [0.01, 0.30] while Tables 2 and 8 print 0.2 as the high level.",
                sig(x1_centre, 4),
                r.X1,
                f.0[1].to_coded(r.X1),
                ss(a0, "X0"),
                ss(a0, "X1"),
                printed_ss("X0"),
                printed_ss("X1"),
                ss(a_printed17, "X0"),
                ss(a_printed17, "X1"),
            ),
        ));
    }

    // Residual df implied by Model F and p.
    let model = inp
        .bbd_anova
        .iter()
        .find(|r| r.source == "Model")
        .ok_or_else(|| anyhow::anyhow!("Table 9 has no Model row"))?;
    if let (Some(fv), Some(pv), Some(dfm)) = (model.f_value, model.p_value, model.df) {
        let matches: Vec<usize> =
            (1..=60).filter(|&d| (f_sf(fv.value, dfm.value, d as f64) - pv.value).abs() <= pv.half_ulp()).collect();
        let expected = pts0.len() - terms.len();
        let ok = matches == vec![expected];
        out.push(decided(
            "Table 9 / Residual / df (implied by the Model F and p-values)",
            expected as f64,
            matches.first().copied().unwrap_or(0) as f64,
            ok,
            format!(
                "Residual df d for which P(F(5, d) > {}) rounds to the printed {}: {:?} (searched 1..60). {} runs - 6 parameters = {expected}; the 13 printed runs would give d = 7 and p = {}.",
                fv.value,
                pv.value,
                matches,
                pts0.len(),
                sig(f_sf(fv.value, dfm.value, 7.0), 4)
            ),
        ));
    }

    // Table 9 under the primary hypothesis: every printed cell.
    let refit = |yy: &[f64]| fit_coded(&f, pts0, yy, &terms);
    let note = format!(
        "Hypothesis `{}`: Table 8 with X1 = 0.105 in runs 5-8 and {} centre runs all at run 13's AOR; Table 9's terms; Type III SS; tolerance includes the 0.005 deg rounding of every AOR.",
        h0.label, h0.centre_points
    );
    out.extend(compare_anova("Table 9", &inp.bbd_anova, a0, &refit, y0, half0, p, &note));

    // Alternatives: key cells only.
    let mut alternatives = Vec::new();
    for (h, pts, y, half, a) in fits.iter().skip(1) {
        let refit = |yy: &[f64]| fit_coded(&f, pts, yy, &terms);
        let sel: Vec<_> = inp
            .bbd_anova
            .iter()
            .filter(|r| r.source == "Model" || r.source == "X0" || r.source == "X1" || r.source == "R2")
            .cloned()
            .collect();
        let recs =
            compare_anova("Table 9", &sel, a, &refit, y, half, p, &format!("Alternative hypothesis `{}`.", h.label));
        out.extend(
            recs.into_iter().filter(|r| !r.location.ends_with("/ df") && !r.location.ends_with("significance")).map(
                |mut r| {
                    r.location = format!("{} / hypothesis {}", r.location, h.label);
                    r
                },
            ),
        );
        alternatives.push((h.label.to_string(), a.clone()));
    }

    // Backward elimination from the full quadratic.
    let coded0: Vec<Vec<f64>> = pts0.iter().map(|q| f.to_coded(q)).collect();
    let elim = backward_eliminate(&coded0, y0, &full_quadratic(3), &ACTUAL, p.alpha, p.hierarchy)?;
    let elim_nh = backward_eliminate(&coded0, y0, &full_quadratic(3), &ACTUAL, p.alpha, !p.hierarchy)?;
    let kept: Vec<String> = elim.anova.term_names.iter().skip(1).cloned().collect();
    let kept_nh: Vec<String> = elim_nh.anova.term_names.iter().skip(1).cloned().collect();
    let mut want = sources.clone();
    want.sort();
    let mut got = kept.clone();
    got.sort();
    let fmt_removed = |e: &crate::stats::elimination::Elimination| {
        e.removed.iter().map(|s| format!("{} (p={})", s.term, sig(s.p_value, 3))).collect::<Vec<_>>().join(", ")
    };
    out.push(decided(
        "Table 9 / terms kept by backward elimination from the full quadratic",
        sources.len() as f64,
        kept.len() as f64,
        want == got,
        format!(
            "Under `{}`, alpha = {}, hierarchy = {}: removed {}; kept {:?} (Table 9 keeps {:?}). With hierarchy = {} the result would be {:?} (removed {}); Table 9 keeping the insignificant X5 (p = 0.2355) beside X1X5 is the hierarchy rule.",
            h0.label, p.alpha, p.hierarchy, fmt_removed(&elim), kept, sources, !p.hierarchy, kept_nh, fmt_removed(&elim_nh)
        ),
    ));

    // Eq. 26: coded coefficients.
    let eq26 = printed_polynomial(&inp.eq26, &CODED)?;
    let eq25 = printed_polynomial(&inp.eq25, &ACTUAL)?;
    let coef_of =
        |a: &Anova, t: &Term| a.terms.iter().position(|u| u == t).map(|i| a.fit.coefficients[i]).unwrap_or(0.0);
    let fitted_coded: Polynomial = a0.terms.iter().cloned().zip(a0.fit.coefficients.iter().cloned()).collect();
    let fitted_actual = coded_to_actual(&fitted_coded, &f);
    let eq26_to_actual = coded_to_actual(&eq26, &f);
    // Reversed coding: A = (x0 - X)/Δ, i.e. low ↦ +1.
    let reversed = Factors(f.0.iter().map(|r| FactorRange::new(r.name.clone(), r.high, r.low)).collect());
    let eq26_rev_actual = {
        // With low > high the step is negative: X = (x - x0)/(-Δ).
        let scale: Vec<f64> = reversed.0.iter().map(|r| 1.0 / r.step()).collect();
        let offset: Vec<f64> = reversed.0.iter().map(|r| -r.centre() / r.step()).collect();
        crate::doe::response_surface::substitute_affine(&eq26, &scale, &offset)
    };
    let alt_coded = &fits[3].4;
    let mut equations = Vec::new();
    for row in &inp.eq26 {
        let t = term_of(&row.term, &CODED).expect("parsed above");
        let v = coef_of(a0, &t);
        let bound = rounding_bound(
            &|yy: &[f64]| fit_coded(&f, pts0, yy, &terms).map(|b| coef_of(&b, &t)).unwrap_or(f64::NAN),
            y0,
            half0,
        );
        out.push(compare(
            format!("Eq. 26 / {} / coefficient", row.term),
            row.coefficient,
            v,
            bound,
            p.ulp_slack,
            format!(
                "Least squares in coded units under `{}`; under `{}` it would be {}.",
                h0.label,
                fits[3].0.label,
                sig(coef_of(alt_coded, &t), 5)
            ),
        ));
    }
    for row in &inp.eq25 {
        let t = term_of(&row.term, &ACTUAL).expect("parsed above");
        let from_fit = fitted_actual.get(&t).copied().unwrap_or(0.0);
        let from_26 = eq26_to_actual.get(&t).copied().unwrap_or(0.0);
        let from_26_rev = eq26_rev_actual.get(&t).copied().unwrap_or(0.0);
        let bound = rounding_bound(
            &|yy: &[f64]| {
                fit_coded(&f, pts0, yy, &terms)
                    .map(|b| {
                        let c: Polynomial = b.terms.iter().cloned().zip(b.fit.coefficients.iter().cloned()).collect();
                        coded_to_actual(&c, &f).get(&t).copied().unwrap_or(0.0)
                    })
                    .unwrap_or(f64::NAN)
            },
            y0,
            half0,
        );
        out.push(compare(
            format!("Eq. 25 / {} / coefficient from the Table 8 fit", row.term),
            row.coefficient,
            from_fit,
            bound,
            p.ulp_slack,
            format!("Table 9's model fitted to Table 8 (`{}`), converted to actual units by Eq. 23.", h0.label),
        ));
        // Eq. 26's printed coefficients carry their own rounding: propagate it.
        let keys: Vec<Term> = inp.eq26.iter().map(|r| term_of(&r.term, &CODED).unwrap()).collect();
        let vals: Vec<f64> = inp.eq26.iter().map(|r| r.coefficient.value).collect();
        let halfs: Vec<f64> = inp.eq26.iter().map(|r| r.coefficient.half_ulp()).collect();
        let b26 = rounding_bound(
            &|c: &[f64]| {
                let poly: Polynomial = keys.iter().cloned().zip(c.iter().cloned()).collect();
                coded_to_actual(&poly, &f).get(&t).copied().unwrap_or(0.0)
            },
            &vals,
            &halfs,
        );
        out.push(compare(
            format!("Eq. 25 / {} / coefficient from Eq. 26 via Eq. 23", row.term),
            row.coefficient,
            from_26,
            b26,
            p.ulp_slack,
            format!(
                "Printed Eq. 26 substituted with A = (X0 - 0.105)/0.095, B = (X1 - 0.105)/0.095, C = (X5 - 0.0105)/0.0095; with the reversed coding of the text (low -> +1) it would be {}.",
                sig(from_26_rev, 6)
            ),
        ));
        equations.push((row.term.clone(), 0.0, 0.0, row.coefficient.value, from_fit, from_26));
    }
    // Fill the Eq. 26 columns of the equations table (same term order as Eq. 25: map by term).
    let mut eq_rows = Vec::new();
    for (name25, _, _, p25, fit25, from26) in equations {
        let t = term_of(&name25, &ACTUAL).unwrap();
        let p26 = eq26.get(&t).copied().unwrap_or(f64::NAN);
        let c26 = coef_of(a0, &t);
        eq_rows.push((name25, p26, c26, p25, fit25, from26));
    }

    // Eq. 25 at the centre of the design.
    let centre_actual: Vec<f64> = f.0.iter().map(|r| r.centre()).collect();
    let run13 = inp.bbd.iter().find(|r| f.to_coded(&[r.X0, r.X1, r.X5]).iter().all(|c| c.abs() < 1e-9));
    if let Some(r) = run13 {
        let e25 = eval(&eq25, &centre_actual);
        let e26 = eval(&eq26, &[0.0, 0.0, 0.0]);
        out.push(decided(
            "Eq. 25 / prediction at the design centre (Table 8 run 13)",
            r.aor_deg.value,
            e25,
            (e25 - r.aor_deg.value).abs() <= 1.0,
            format!(
                "Eq. 25 at (0.105, 0.105, 0.0105) = {e25:.3}; Eq. 26 at (0, 0, 0) = {e26:.3}; Table 8 prints {}. Agreement here means within 1 deg (a fit need not pass through a point).",
                r.aor_deg.value
            ),
        ));
        // RMS residual of Eq. 25 and Eq. 26 on Table 8 (typo reading, 13 runs).
        let (pts13, y13, _) = bbd_data(inp, fits[1].0)?;
        let rms = |poly: &Polynomial, coded: bool| {
            (pts13
                .iter()
                .zip(&y13)
                .map(|(q, v)| {
                    let x = if coded { f.to_coded(q) } else { q.clone() };
                    (eval(poly, &x) - v).powi(2)
                })
                .sum::<f64>()
                / y13.len() as f64)
                .sqrt()
        };
        // Which coding would turn Eq. 26 into Eq. 25? The interaction terms give the step
        // products: dX1 dX5 = BC / (X1X5), dX0 dX1 = AB / (X0X1); take dX5 from Table 2.
        let g = |poly: &Polynomial, n: &str, names: &[&str]| {
            poly.get(&term_of(n, names).unwrap()).copied().unwrap_or(f64::NAN)
        };
        let d15 = g(&eq26, "BC", &CODED) / g(&eq25, "X1X5", &ACTUAL);
        let d01 = g(&eq26, "AB", &CODED) / g(&eq25, "X0X1", &ACTUAL);
        let d1 = d15 / f.0[2].step();
        let d0 = d01 / d1;
        for (name, d, fr) in [("X1", d1, &f.0[1]), ("X0", d0, &f.0[0])] {
            out.push(decided(
                format!("Eq. 25 / coding step of {name} implied by the interaction coefficients"),
                fr.step(),
                d,
                (d - fr.step()).abs() <= 0.01 * fr.step(),
                format!(
                    "From Eq. 25 / Eq. 26: dX1 = (BC / X1X5) / dX5 = {d1:.4} with dX5 = {} (Table 2), then dX0 = (AB / X0X1) / dX1 = {d0:.4}. Table 2's range [{}, {}] has step {}; the implied step ~0.145 is the range [0.01, 0.30], whose centre 0.155 is the off-level X1 printed in Table 8 runs 5-8. RMS residual on Table 8's 13 runs: Eq. 26 {:.3} deg, Eq. 25 {:.3} deg.",
                    sig(f.0[2].step(), 4),
                    fr.low,
                    fr.high,
                    sig(fr.step(), 4),
                    rms(&eq26, true),
                    rms(&eq25, false)
                ),
            ));
        }
    }

    // Hypothesis: X0 and X1 were coded over [low, 2 v - low] where v is Table 8's off-level X1
    // (0.155 -> [0.01, 0.30]); X5 as in Table 2.
    let alt = alt_factors(inp, &f);
    if let Some(alt) = &alt {
        let fit_alt = coded_to_actual(&fitted_coded, alt);
        for row in &inp.eq25 {
            let t = term_of(&row.term, &ACTUAL).expect("parsed above");
            let b = rounding_bound(
                &|yy: &[f64]| {
                    fit_coded(&f, pts0, yy, &terms)
                        .map(|a| {
                            let c: Polynomial =
                                a.terms.iter().cloned().zip(a.fit.coefficients.iter().cloned()).collect();
                            coded_to_actual(&c, alt).get(&t).copied().unwrap_or(0.0)
                        })
                        .unwrap_or(f64::NAN)
                },
                y0,
                half0,
            );
            out.push(compare(
                format!("Eq. 25 / {} / coefficient from the Table 8 fit via Eq. 23 with X0, X1 in [{}, {}]", row.term, alt.0[0].low, short(alt.0[0].high)),
                row.coefficient,
                fit_alt.get(&t).copied().unwrap_or(0.0),
                b,
                p.ulp_slack,
                format!("Table 9's model fitted in coded units (`{}`), decoded with X0, X1 over [{}, {}] and X5 over Table 2's range.", h0.label, alt.0[0].low, short(alt.0[0].high)),
            ));
        }
        let eq26_alt = coded_to_actual(&eq26, alt);
        let keys: Vec<Term> = inp.eq26.iter().map(|r| term_of(&r.term, &CODED).unwrap()).collect();
        let vals: Vec<f64> = inp.eq26.iter().map(|r| r.coefficient.value).collect();
        let halfs: Vec<f64> = inp.eq26.iter().map(|r| r.coefficient.half_ulp()).collect();
        for row in &inp.eq25 {
            let t = term_of(&row.term, &ACTUAL).expect("parsed above");
            let b = rounding_bound(
                &|c: &[f64]| {
                    let poly: Polynomial = keys.iter().cloned().zip(c.iter().cloned()).collect();
                    coded_to_actual(&poly, alt).get(&t).copied().unwrap_or(0.0)
                },
                &vals,
                &halfs,
            );
            out.push(compare(
                format!("Eq. 25 / {} / coefficient from Eq. 26 via Eq. 23 with X0, X1 in [{}, {}]", row.term, alt.0[0].low, short(alt.0[0].high)),
                row.coefficient,
                eq26_alt.get(&t).copied().unwrap_or(0.0),
                b,
                p.ulp_slack,
                format!(
                    "Printed Eq. 26 decoded with A = (X0 - {c})/{d}, B = (X1 - {c})/{d}, C = (X5 - {c5})/{d5}: the coding whose centre is Table 8's off-level 0.155. Tolerance: the rounding of Eq. 26's printed coefficients.",
                    c = sig(alt.0[0].centre(), 4),
                    d = sig(alt.0[0].step(), 4),
                    c5 = sig(alt.0[2].centre(), 4),
                    d5 = sig(alt.0[2].step(), 4)
                ),
            ));
        }
    }

    out.extend(table10(inp, p, &f, alt.as_ref(), &eq26, &eq25)?);
    Ok(RsmAudit { records: out, primary: a0.clone(), alternatives, equations: eq_rows })
}

/// A value rounded to 9 decimals, printed shortest (0.30000000000000004 -> 0.3).
fn short(v: f64) -> String {
    format!("{}", (v * 1e9).round() / 1e9)
}

/// The alternative coding: X0 and X1 over `[low, 2 v - low]` with `v` Table 8's off-level X1
/// value (0.155 gives [0.01, 0.30]), X5 as in Table 2. None if Table 8 has no off-level X1.
pub fn alt_factors(inp: &PaperInputs, f: &Factors) -> Option<Factors> {
    let x1 = &f.0[1];
    let v =
        inp.bbd.iter().map(|r| r.X1).find(|&v| [x1.low, x1.centre(), x1.high].iter().all(|l| (v - l).abs() > 1e-9))?;
    let hi = 2.0 * v - x1.low;
    Some(Factors(vec![FactorRange::new("X0", f.0[0].low, hi), FactorRange::new("X1", x1.low, hi), f.0[2].clone()]))
}

/// Table 10: the GA optimum.
fn table10(
    inp: &PaperInputs,
    p: &AuditParams,
    f: &Factors,
    alt: Option<&Factors>,
    eq26: &Polynomial,
    eq25: &Polynomial,
) -> anyhow::Result<Vec<AuditRecord>> {
    let target = inp.text_value("ga_target_aor_deg")?;
    let mut out = Vec::new();
    let idx = |r: &str| ACTUAL.iter().position(|s| *s == r);
    let mut coded = [f64::NAN; 3];
    let mut real = [f64::NAN; 3];
    let mut real_p: Vec<Option<Printed>> = vec![None; 3];
    for r in &inp.ga {
        let i = idx(&r.real).ok_or_else(|| anyhow::anyhow!("table10: unknown factor {}", r.real))?;
        coded[i] = r.coded_optimal;
        real[i] = r.real_value.value;
        real_p[i] = Some(r.real_value);
    }
    // Coded optimum printed to 3 decimals: propagate into the prediction.
    let pred = |c: &[f64]| eval(eq26, c);
    let b = rounding_bound(&pred, &coded, &[0.0005; 3]);
    out.push(compare(
        "Table 10 / optimum / Eq. 26 at the coded optimum",
        target,
        pred(&coded),
        b,
        p.ulp_slack,
        "The GA's coded optimum (A, B, C) substituted in the printed Eq. 26 against the target of Eq. 27 (34.23 deg).",
    ));
    for (i, name) in ACTUAL.iter().enumerate() {
        let Some(rp) = real_p[i] else { continue };
        let fr = &f.0[i];
        let direct = fr.to_actual(coded[i]);
        let rev = fr.centre() - coded[i] * fr.step();
        out.push(compare(
            format!("Table 10 / {name} / real value from the coded optimum via Eq. 23"),
            rp,
            direct,
            0.0005 * fr.step(),
            p.ulp_slack,
            format!(
                "x = x0 + X dx = {} + {} x {} (Table 2's range); with the text's reversed coding (upper <-> -1) x = {}; the printed real value codes to X = {:.4}.",
                sig(fr.centre(), 4),
                coded[i],
                fr.step(),
                sig(rev, 4),
                fr.to_coded(rp.value)
            ),
        ));
        out.push(compare(
            format!("Table 10 / {name} / real value from the coded optimum via the reversed coding"),
            rp,
            rev,
            0.0005 * fr.step(),
            p.ulp_slack,
            "The text: \"the upper (-1) and lower limits (1) of the value range of term A correlated with the upper (0.01) and lower limits (0.2) of factor X0\", i.e. x = x0 - X dx.",
        ));
        if let Some(alt) = alt {
            let fa = &alt.0[i];
            out.push(compare(
                format!(
                    "Table 10 / {name} / real value from the coded optimum via Eq. 23 with X0, X1 in [{}, {}]",
                    alt.0[0].low,
                    short(alt.0[0].high)
                ),
                rp,
                fa.to_actual(coded[i]),
                0.0005 * fa.step(),
                p.ulp_slack,
                format!(
                    "x = {} + X x {} (the coding that maps Eq. 26 onto Eq. 25).",
                    sig(fa.centre(), 4),
                    sig(fa.step(), 4)
                ),
            ));
        }
    }
    let b25 = rounding_bound(
        &|x: &[f64]| eval(eq25, x),
        &real,
        &real_p.iter().map(|q| q.map(|v| v.half_ulp()).unwrap_or(0.0)).collect::<Vec<_>>(),
    );
    out.push(compare(
        "Table 10 / optimum / Eq. 25 at the printed real values",
        target,
        eval(eq25, &real),
        b25,
        p.ulp_slack,
        "The printed real values substituted in the printed Eq. 25: they do lie on Eq. 25's 34.23 deg contour, so Table 10's real column solves Eq. 27 with Eq. 25, not the Eq. 23 image of its coded column.",
    ));
    let c_real = f.to_coded(&real);
    out.push(compare(
        "Table 10 / optimum / Eq. 26 at the printed real values (coded by Eq. 23)",
        target,
        eval(eq26, &c_real),
        0.0,
        p.ulp_slack,
        format!(
            "Real values coded to ({:.3}, {:.3}, {:.3}) and substituted in Eq. 26.",
            c_real[0], c_real[1], c_real[2]
        ),
    ));
    Ok(out)
}
