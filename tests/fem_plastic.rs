//! Elastic–perfectly-plastic ball on a rigid flat: yield onset against the
//! analytic V_y (Hertz + first yield on the axis) and e(V/V_y) against
//! Thornton (1997).
use repro::fem::{simulate, theory, ImpactResult, ImpactSpec, Material, SolverParams};

const Y: f64 = 9.5e7;

fn peek_epp() -> Material {
    Material {
        name: "peek".into(),
        density: 1300.0,
        youngs_modulus: 3.6e9,
        poisson: 0.38,
        yield_stress: Some(Y),
        hardening_modulus: 0.0,
    }
}

fn vy() -> f64 {
    let m = peek_epp();
    theory::yield_velocity(Y, m.poisson, m.plane_strain_modulus(), m.density)
}

fn run(v: f64, per_radius: f64) -> ImpactResult {
    let mut spec = ImpactSpec {
        ball: peek_epp(),
        ball_radius: 1e-3,
        plate: None,
        velocity: v,
        element_size: 1.0,
        fine_extent: None,
        growth: 1.15,
        max_element_size: None,
    };
    let h = spec.hertz();
    spec.element_size = h.max_contact_radius / per_radius;
    spec.fine_extent = Some(2.5 * h.max_contact_radius);
    let sp = SolverParams { end_time: 3.0 * h.duration, ..SolverParams::default() };
    simulate(&spec.problem(), &sp, &mut |_, _| {}).unwrap()
}

#[test]
fn scan() {
    let vy = vy();
    println!("ratio {} vy {vy}", theory::axis_max_shear_ratio(0.38));
    for x in [0.9, 1.1, 2.5, 5.0, 10.0] {
        let t0 = std::time::Instant::now();
        let r = run(x * vy, 8.0);
        println!(
            "V/Vy {x}: e {:.4} thornton {:.4} epsp {:.3e} Wp/E0 {:.3e} err {:.2e} steps {} {:.2?}",
            r.e,
            theory::thornton_restitution(x * vy, vy),
            r.max_plastic_strain,
            r.history.last().unwrap().plastic / r.initial_energy,
            r.max_energy_error,
            r.steps,
            t0.elapsed()
        );
    }
}
