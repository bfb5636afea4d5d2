//! Fits of the volume-distribution families against analytic quantiles.

use repro::psd::normal::phi_quantile;
use repro::psd::{Family, VolumeDistribution};

fn quantiles_of(d: &VolumeDistribution, ps: &[f64]) -> Vec<(f64, f64)> {
    ps.iter().map(|&p| (p, d.quantile(p))).collect()
}

#[test]
fn log_normal_fit_recovers_generating_parameters() {
    let truth = VolumeDistribution::LogNormal { median: 46.0, sigma: 0.5 };
    let q = quantiles_of(&truth, &[0.1, 0.5, 0.9]);
    let VolumeDistribution::LogNormal { median, sigma } = VolumeDistribution::fit(Family::LogNormal, &q).unwrap()
    else {
        panic!("wrong family")
    };
    assert!((median - 46.0).abs() < 1e-9 && (sigma - 0.5).abs() < 1e-12, "{median} {sigma}");
    // The analytic quantile: D10 = D50·exp(σ·Φ⁻¹(0.1)), Φ⁻¹(0.1) = −1.2815515655...
    assert!((phi_quantile(0.1) + 1.281_551_565_544_6).abs() < 1e-9);
}

#[test]
fn rosin_rammler_fit_recovers_generating_parameters() {
    let truth = VolumeDistribution::RosinRammler { scale: 60.0, shape: 2.5 };
    let q = quantiles_of(&truth, &[0.1, 0.5, 0.9]);
    let VolumeDistribution::RosinRammler { scale, shape } = VolumeDistribution::fit(Family::RosinRammler, &q).unwrap()
    else {
        panic!("wrong family")
    };
    assert!((scale - 60.0).abs() < 1e-9 && (shape - 2.5).abs() < 1e-12, "{scale} {shape}");
    // Analytic: F(De) = 1 − 1/e.
    assert!((truth.cdf(60.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
}

#[test]
fn split_log_normal_passes_exactly_through_three_skewed_quantiles() {
    // Strongly skewed set (D90/D50 = 5.7 against D50/D10 = 2.1).
    let q = [(0.1, 6.0), (0.5, 13.0), (0.9, 75.0)];
    let d = VolumeDistribution::fit(Family::SplitLogNormal, &q).unwrap();
    for &(p, s) in &q {
        assert!((d.quantile(p) / s - 1.0).abs() < 1e-12, "p={p}: {} vs {s}", d.quantile(p));
        // statrs erfc_inv is good to ~1e-11 absolute.
        assert!((d.cdf(s) - p).abs() < 1e-10, "cdf {} vs {p}", d.cdf(s));
    }
    // A two-parameter family cannot: the log-normal misses the median by > 10 %.
    let ln = VolumeDistribution::fit(Family::LogNormal, &q).unwrap();
    assert!((ln.quantile(0.5) / 13.0 - 1.0).abs() > 0.1);
}

#[test]
fn cdf_inverts_quantile_and_density_integrates_to_one() {
    let dists = [
        VolumeDistribution::LogNormal { median: 46.0, sigma: 0.5 },
        VolumeDistribution::RosinRammler { scale: 60.0, shape: 2.5 },
        VolumeDistribution::SplitLogNormal { median: 13.0, sigma_low: 0.6, sigma_high: 1.4 },
    ];
    for d in &dists {
        for p in [1e-6, 0.01, 0.1, 0.37, 0.5, 0.8, 0.99, 1.0 - 1e-6] {
            assert!((d.cdf(d.quantile(p)) - p).abs() < 1e-9 * p.max(1e-3), "{d:?} p={p}");
        }
        // ∫ dF/dlnD dlnD over [Q(1e-9), Q(1-1e-9)] by the trapezoid rule ≈ 1 − 2e-9,
        // integrated piecewise between the family's breakpoints (the split
        // log-normal's density jumps at its median).
        let (a, b) = (d.quantile(1e-9).ln(), d.quantile(1.0 - 1e-9).ln());
        let mut edges = vec![a];
        edges.extend(d.breakpoints_ln().into_iter().filter(|&x| x > a && x < b));
        edges.push(b);
        let mut total = 0.0;
        for w in edges.windows(2) {
            let n = 100_000;
            let h = (w[1] - w[0]) / n as f64;
            let mut s = 0.0;
            for i in 0..=n {
                let x = w[0] + h * i as f64;
                // one-sided limits at the ends of each piece
                let x = if i == 0 {
                    x + 1e-12
                } else if i == n {
                    x - 1e-12
                } else {
                    x
                };
                let wt = if i == 0 || i == n { 0.5 } else { 1.0 };
                s += wt * d.density_ln(x.exp());
            }
            total += s * h;
        }
        assert!((total - 1.0).abs() < 1e-6, "{d:?}: {total}");
        // ln density agrees with density where both are representable.
        let x = d.quantile(0.3);
        assert!((d.ln_density_ln(x).exp() / d.density_ln(x) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn fit_rejects_non_monotone_or_missing_median() {
    assert!(VolumeDistribution::fit(Family::LogNormal, &[(0.1, 20.0), (0.5, 10.0)]).is_err());
    assert!(VolumeDistribution::fit(Family::SplitLogNormal, &[(0.1, 5.0), (0.9, 10.0)]).is_err());
}
