//! FEM benchmarks (not tests): mesh convergence of e and contact duration with
//! cost, and e against V/V_y beside Thornton (1997).
//!
//! `cargo run --release --example fem_convergence [OUT_DIR]` (default
//! `results/bench/fem`). Writes `convergence.csv`, `convergence.svg`
//! (speed vs accuracy), `e_vs_vy.csv`, `e_vs_vy.svg`.

use plotters::prelude::{RGBColor, BLACK, BLUE, RED};
use repro::fem::{figures, simulate, theory, ImpactSpec, Material, PlateSpec, SolverParams};
use std::time::Instant;

fn peek() -> Material {
    Material {
        name: "peek".into(),
        density: 1300.0,
        youngs_modulus: 3.6e9,
        poisson: 0.38,
        yield_stress: Some(9.5e7),
        hardening_modulus: 0.0,
    }
}

fn glass() -> Material {
    Material {
        name: "glass".into(),
        density: 2230.0,
        youngs_modulus: 6.1e10,
        poisson: 0.2,
        yield_stress: None,
        hardening_modulus: 0.0,
    }
}

fn spec(v: f64, plate: bool, per_a: f64) -> (ImpactSpec, SolverParams) {
    let mut s = ImpactSpec {
        ball: peek(),
        ball_radius: 1e-3,
        plate: plate.then(|| PlateSpec { material: glass(), radius: 4e-3, thickness: 2e-3 }),
        velocity: v,
        element_size: 1.0,
        fine_extent: None,
        growth: 1.15,
        max_element_size: None,
    };
    let h = s.hertz();
    s.element_size = h.max_contact_radius / per_a;
    s.fine_extent = Some(2.0 * h.max_contact_radius);
    (s, SolverParams { end_time: 3.0 * h.duration, ..SolverParams::default() })
}

fn main() -> anyhow::Result<()> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "results/bench/fem".into()));
    std::fs::create_dir_all(&out)?;

    // 1. mesh convergence, PEEK ball on a glass plate at 1.98 m/s (the stage's PEEK-glass pair)
    let levels = [3.0, 4.0, 6.0, 8.0, 12.0, 16.0];
    let mut rows = Vec::new();
    for &n in &levels {
        let (s, sp) = spec(1.98, true, n);
        let p = s.problem();
        let t0 = Instant::now();
        let r = simulate(&p, &sp, &mut |_, _| {})?;
        let wall = t0.elapsed().as_secs_f64();
        eprintln!(
            "a/h = {n:>4}: h = {:.2e} m, {} elements, {} steps, e = {:.5}, t_c = {:.4e} s, F = {:.4} N, {:.2} s",
            s.element_size, r.n_elements, r.steps, r.e, r.contact_duration, r.max_contact_force, wall
        );
        rows.push((
            n,
            s.element_size,
            r.n_elements,
            r.steps,
            r.e,
            r.contact_duration,
            r.max_contact_force,
            r.max_energy_error,
            wall,
        ));
    }
    let fine = *rows.last().unwrap();
    let mut csv = String::from(
        "contact_elements,element_size,elements,steps,e,contact_duration,max_force,energy_error,wall_s,e_err_vs_finest,tc_err_vs_finest\n",
    );
    let mut err_e = Vec::new();
    let mut err_t = Vec::new();
    for r in &rows {
        let de = (r.4 - fine.4).abs() / fine.4;
        let dt = (r.5 - fine.5).abs() / fine.5;
        csv.push_str(&format!(
            "{},{:e},{},{},{:.6},{:.6e},{:.6e},{:.2e},{:.3},{:.3e},{:.3e}\n",
            r.0, r.1, r.2, r.3, r.4, r.5, r.6, r.7, r.8, de, dt
        ));
        if r.0 < fine.0 {
            err_e.push((r.8, de.max(1e-6) * 100.0));
            err_t.push((r.8, dt.max(1e-6) * 100.0));
        }
    }
    std::fs::write(out.join("convergence.csv"), csv)?;
    figures::line_chart(
        &out.join("convergence.svg"),
        "PEEK on glass, 1.98 m/s: error vs the finest mesh (a/h = 16) against wall time (one core)",
        "wall time per run (s)",
        "relative difference (%)",
        &[("e".into(), err_e, BLUE, true), ("contact duration".into(), err_t, RED, true)],
        true,
    )?;

    // 2. e vs V/V_y, elastic-perfectly-plastic PEEK on a rigid flat, beside Thornton
    let m = peek();
    let vy = theory::yield_velocity(9.5e7, m.poisson, m.plane_strain_modulus(), m.density);
    let xs = [0.5, 1.0, 1.5, 2.5, 4.0, 6.0, 10.0, 15.0, 20.0];
    let mut csv = String::from("v_over_vy,v,e_fem,e_thornton,plastic_fraction,wall_s\n");
    let mut fem_pts = Vec::new();
    for &x in &xs {
        let (s, sp) = spec(x * vy, false, 8.0);
        let t0 = Instant::now();
        let r = simulate(&s.problem(), &sp, &mut |_, _| {})?;
        let th = theory::thornton_restitution(x * vy, vy);
        let pf = r.history.last().unwrap().plastic / r.initial_energy;
        eprintln!("V/V_y = {x:>5}: e = {:.4} (Thornton {:.4}), plastic {:.3}", r.e, th, pf);
        csv.push_str(&format!("{x},{:.5},{:.6},{:.6},{:.6},{:.3}\n", x * vy, r.e, th, pf, t0.elapsed().as_secs_f64()));
        fem_pts.push((x, r.e));
    }
    std::fs::write(out.join("e_vs_vy.csv"), csv)?;
    let th_pts: Vec<(f64, f64)> = (0..=200)
        .map(|i| 0.5 * 50f64.powf(i as f64 / 200.0))
        .map(|x| (x, theory::thornton_restitution(x, 1.0)))
        .collect();
    let asym: Vec<(f64, f64)> =
        (0..=100).map(|i| 2.0 * 10f64.powf(i as f64 / 100.0)).map(|x| (x, 1.185 * x.powf(-0.25))).collect();
    figures::line_chart(
        &out.join("e_vs_vy.svg"),
        &format!("e vs V/V_y: elastic-perfectly-plastic PEEK (Y = 95 MPa) on a rigid flat, V_y = {vy:.3} m/s"),
        "V / V_y",
        "coefficient of restitution e",
        &[
            ("FEM (a/h = 8)".into(), fem_pts, BLUE, true),
            ("Thornton 1997".into(), th_pts, BLACK, false),
            ("1.185 (V_y/V)^1/4".into(), asym, RGBColor(150, 150, 150), false),
        ],
        true,
    )?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
