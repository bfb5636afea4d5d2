//! Figures of a GA solution set: the best points projected on every pair of
//! variables, and the convergence of the best value per generation.

use super::multi::SolutionSet;
use crate::plots::{Axis, Figure, Panel, Series, SeriesStyle, XyChart};

/// Solutions on each pair (i < j) of variables named `names`, with optional
/// reference points (e.g. the paper's printed optimum) as paper markers, and a
/// last panel with every run's best objective per generation (log scale; values
/// below `1e-300` are drawn at `1e-300`).
pub fn solution_figure(
    set: &SolutionSet,
    names: &[&str],
    lower: &[f64],
    upper: &[f64],
    reference: Option<(&str, &[f64])>,
) -> Figure {
    let n = names.len();
    let mut panels = Vec::new();
    for i in 0..n {
        for j in (i + 1)..n {
            let pts: Vec<(f64, f64)> = set.runs.iter().map(|r| (r.best_x[i], r.best_x[j])).collect();
            let mut c = XyChart::new(
                format!("GA solutions: {} vs {}", names[j], names[i]),
                Axis::linear(format!("{} (coded)", names[i])).with_range(lower[i], upper[i]),
                Axis::linear(format!("{} (coded)", names[j])).with_range(lower[j], upper[j]),
            )
            .with_series(Series::new(format!("{} seeds", set.runs.len()), pts, SeriesStyle::Scatter).with_colour(0));
            if let Some((label, x)) = reference {
                c = c.with_series(Series::new(label, vec![(x[i], x[j])], SeriesStyle::Paper));
            }
            panels.push(Panel::Xy(c));
        }
    }
    let mut conv = XyChart::new("GA convergence", Axis::linear("generation"), Axis::log("best objective"));
    for (k, r) in set.runs.iter().enumerate().take(7) {
        let pts = r.best_history.iter().enumerate().map(|(g, &b)| (g as f64, b.max(1e-300))).collect();
        conv = conv.with_series(Series::new(format!("seed {}", r.seed), pts, SeriesStyle::Line).with_colour(k));
    }
    panels.push(Panel::Xy(conv));
    Figure::new(panels, 2)
}
