//! Pareto fronts (minimise both coordinates) and a chart helper, e.g. accuracy
//! error against cost for the model reductions of the `fidelity` stage.

use super::axis::Axis;
use super::xy::{Series, SeriesStyle, XyChart};

/// A labelled point: (x, y) both to be minimised.
#[derive(Debug, Clone, PartialEq)]
pub struct ParetoPoint {
    /// First objective (e.g. wall time, s).
    pub x: f64,
    /// Second objective (e.g. |AOR error|, °).
    pub y: f64,
    /// Label drawn beside the point.
    pub label: String,
}

/// Indices of the non-dominated points (no other point is ≤ in both and < in
/// one), sorted by increasing x. Non-finite points are ignored.
pub fn pareto_front(points: &[ParetoPoint]) -> Vec<usize> {
    let mut idx: Vec<usize> =
        (0..points.len()).filter(|&i| points[i].x.is_finite() && points[i].y.is_finite()).collect();
    idx.sort_by(|&a, &b| points[a].x.total_cmp(&points[b].x).then(points[a].y.total_cmp(&points[b].y)));
    let mut front = Vec::new();
    let mut best_y = f64::INFINITY;
    for i in idx {
        if points[i].y < best_y {
            best_y = points[i].y;
            front.push(i);
        }
    }
    front
}

/// A chart of all points (scatter, labelled) with the Pareto front joined by a
/// step-free line through the non-dominated points.
pub fn pareto_chart(title: &str, x: Axis, y: Axis, points: &[ParetoPoint]) -> XyChart {
    let front = pareto_front(points);
    let mut c = XyChart::new(title, x, y)
        .with_series(
            Series::new("variants", points.iter().map(|p| (p.x, p.y)).collect(), SeriesStyle::Scatter).with_colour(0),
        )
        .with_series(
            Series::new(
                "Pareto front",
                front.iter().map(|&i| (points[i].x, points[i].y)).collect(),
                SeriesStyle::Dashed,
            )
            .with_colour(1),
        );
    for p in points {
        c = c.with_annotation((p.x, p.y), p.label.clone());
    }
    c
}
