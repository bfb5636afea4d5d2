//! SVG figures of FEM runs: deformed meshes coloured by equivalent plastic
//! strain (paper Fig. 6) and the energy balance over time.

use super::mesh::Mesh;
use super::solver::{HistoryRow, Snapshot};
use plotters::prelude::*;
use std::path::Path;

fn strain_colour(x: f64) -> RGBColor {
    // 0 → light blue-grey, 1 → red through yellow
    let x = x.clamp(0.0, 1.0);
    if x <= 0.0 {
        return RGBColor(200, 210, 225);
    }
    let (r, g, b) = if x < 0.5 {
        let t = x / 0.5;
        (40.0 + 215.0 * t, 120.0 + 135.0 * t, 220.0 - 200.0 * t)
    } else {
        let t = (x - 0.5) / 0.5;
        (255.0, 255.0 - 225.0 * t, 20.0)
    };
    RGBColor(r as u8, g as u8, b as u8)
}

/// Three panels (the snapshots, usually initial / maximum compression / rebound)
/// of the mesh near the contact, window `r ∈ [0, w]`, `z ∈ [−w/2, w]` (m),
/// elements coloured by equivalent plastic strain (scale: the largest value).
pub fn deformed_meshes(path: &Path, title: &str, mesh: &Mesh, snaps: &[Snapshot], w: f64) -> anyhow::Result<()> {
    let smax = snaps.iter().flat_map(|s| s.plastic_strain.iter().cloned()).fold(0.0, f64::max);
    let root = SVGBackend::new(path, (1500, 620)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(50);
    top.draw(&Text::new(
        format!("{title} — equivalent plastic strain, max {smax:.3e} (blue: 0, red: max)"),
        (20, 15),
        ("sans-serif", 20).into_font(),
    ))?;
    let panels = body.split_evenly((1, snaps.len().max(1)));
    let um = 1e6;
    for (panel, s) in panels.iter().zip(snaps) {
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{} (t = {:.2} µs)", s.label, s.time * 1e6), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..w * um, -0.5 * w * um..w * um)?;
        chart.configure_mesh().disable_mesh().x_desc("r (µm)").y_desc("z (µm)").draw()?;
        let inside = |p: &[f64; 2]| p[0] <= 1.05 * w && p[1] >= -0.55 * w && p[1] <= 1.05 * w;
        let mut polys = Vec::new();
        for (e, q) in mesh.elems.iter().enumerate() {
            let pts: Vec<(f64, f64)> = q.iter().map(|&i| (s.positions[i][0] * um, s.positions[i][1] * um)).collect();
            if !q.iter().any(|&i| inside(&s.positions[i])) {
                continue;
            }
            let frac = if smax > 0.0 { s.plastic_strain[e] / smax } else { 0.0 };
            polys.push((pts, strain_colour(frac)));
        }
        chart.draw_series(polys.iter().map(|(p, c)| Polygon::new(p.clone(), c.filled())))?;
        chart.draw_series(polys.iter().map(|(p, _)| {
            let mut p = p.clone();
            p.push(p[0]);
            PathElement::new(p, BLACK.mix(0.35).stroke_width(1))
        }))?;
    }
    root.present()?;
    Ok(())
}

/// Energy balance over time: kinetic, elastic, plastic, contact, hourglass and
/// their total (which must stay at the initial kinetic energy).
pub fn energy_balance(path: &Path, title: &str, h: &[HistoryRow]) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let t1 = h.last().map(|r| r.time).unwrap_or(1.0) * 1e6;
    let emax = h.iter().map(|r| r.total.max(r.kinetic)).fold(0.0, f64::max) * 1e6 * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t1, 0.0..emax)?;
    chart.configure_mesh().x_desc("time (µs)").y_desc("energy (µJ)").draw()?;
    type Get = fn(&HistoryRow) -> f64;
    let series: [(&str, Get, RGBColor); 6] = [
        ("kinetic", |r| r.kinetic, BLUE),
        ("elastic", |r| r.elastic, GREEN),
        ("plastic dissipation", |r| r.plastic, RED),
        ("contact (penalty)", |r| r.contact, MAGENTA),
        ("hourglass", |r| r.hourglass, CYAN),
        ("total (incl. gravity work)", |r| r.total, BLACK),
    ];
    for (name, get, col) in series {
        chart
            .draw_series(LineSeries::new(h.iter().map(|r| (r.time * 1e6, get(r) * 1e6)), col.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    root.present()?;
    Ok(())
}

/// One line of [`line_chart`]: name, points, colour, whether to mark the points.
pub type Series = (String, Vec<(f64, f64)>, RGBColor, bool);

/// A generic x–y line chart with optional point markers, used by the benchmarks
/// (e vs V/V_y against Thornton, mesh convergence). Each series: name, points, colour, markers.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    log_x: bool,
) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let xs = series.iter().flat_map(|s| s.1.iter().map(|p| p.0));
    let ys = series.iter().flat_map(|s| s.1.iter().map(|p| p.1));
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let (y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    let pad = 0.05 * (y1 - y0).max(1e-12);
    let mut b = ChartBuilder::on(&root);
    b.caption(title, ("sans-serif", 18)).margin(15).x_label_area_size(40).y_label_area_size(60);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart.configure_mesh().x_desc(x_desc).y_desc(y_desc).draw()?;
            for (name, pts, col, markers) in series {
                let col = *col;
                chart
                    .draw_series(LineSeries::new(pts.iter().cloned(), col.stroke_width(2)))?
                    .label(name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
                if *markers {
                    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, col.filled())))?;
                }
            }
            chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        }};
    }
    if log_x {
        draw!(b.build_cartesian_2d((x0 * 0.9..x1 * 1.1).log_scale(), y0 - pad..y1 + pad)?);
    } else {
        let xp = 0.05 * (x1 - x0).max(1e-12);
        draw!(b.build_cartesian_2d(x0 - xp..x1 + xp, y0 - pad..y1 + pad)?);
    }
    root.present()?;
    Ok(())
}
