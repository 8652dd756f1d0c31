//! Statistical consistency (NEES) of the UKF over 100 (and 400) seeded Monte-Carlo runs.
//!
//! The truth is generated from the filter's own model (eq. 18, exactly discretised) with
//! the same Q(dt) (from the same noise densities), the same R, and an initial state drawn
//! from N(x̂0, P0): the only setting in which "NEES ~ χ²(6)" is a meaningful claim. The
//! state includes the accelerometer bias (x6), drawn from its prior and random-walking.
//!
//! What is asserted, and why it is a derived bound: at a step k fixed in advance, the
//! average of the NEES of R independent runs is χ²(6R)/R for a consistent filter (the runs
//! are independent; the steps of one run are not). We check 10 steps fixed in advance
//! (every 100th) against the two-sided band of probability 1 − 0.01/10 each, so a
//! consistent filter fails any of them with probability ≤ 1 % (Bonferroni). This replaces
//! a "fraction of steps inside the 95 % band ≥ 0.85" whose 0.85 was a measured value.
use nalgebra::{Cholesky, SMatrix, SVector};
use quadland_core::{Model, SigmaConfig};
use quadland_core::{NoiseDensities, PlatformModel, PlatformUkf};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

const STEPS: usize = 1000; // 20 s at 50 Hz
const DT: f64 = 0.02;
const SIGMA_Y: f64 = 0.01;

/// Quantile of χ²(k) by the Wilson–Hilferty approximation:
/// χ²_p(k) ≈ k·(1 − 2/(9k) + z_p·√(2/(9k)))³, accurate to ~0.1 % for k = 500.
fn chi2_quantile_wh(k: f64, z_p: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z_p * a.sqrt()).powi(3)
}

fn normal6(rng: &mut StdRng) -> SVector<f64, 6> {
    SVector::<f64, 6>::from_fn(|_, _| StandardNormal.sample(rng))
}

/// Per-run, per-step NEES e_kᵀ P_k⁻¹ e_k after each update (Merwe α=1, β=2, κ=0, no gate).
#[allow(non_snake_case)]
fn nees_runs(runs: usize, seed_base: u64) -> Vec<Vec<f64>> {
    let dens = NoiseDensities {
        accel: 0.02,
        platform: 0.005,
        platform_bandwidth: 0.0,
        omega: 0.01,
        accel_bias: 0.01,
    };
    let Q = dens.process_noise(DT);
    let LQ = Cholesky::new(Q).expect("Q pd").l();
    let x_hat0 = SVector::<f64, 6>::new(2.0, 0.0, 0.0, 0.1, 2.0 * core::f64::consts::PI * 0.3, 0.0);
    let P0 = SMatrix::<f64, 6, 6>::from_diagonal(&SVector::<f64, 6>::new(
        0.05f64.powi(2),
        0.05f64.powi(2),
        0.02f64.powi(2),
        0.02f64.powi(2),
        0.05f64.powi(2),
        0.05f64.powi(2),
    ));
    let LP = Cholesky::new(P0).expect("P0 pd").l();
    let mut all = Vec::with_capacity(runs);
    for run in 0..runs {
        let mut rng = StdRng::seed_from_u64(seed_base + run as u64);
        let mut x = x_hat0 + LP * normal6(&mut rng);
        let mut ukf = PlatformUkf::from_noise_densities(
            x_hat0,
            P0,
            dens,
            SIGMA_Y * SIGMA_Y,
            SigmaConfig::default(),
            None,
        )
        .expect("ukf");
        let mut nees = Vec::with_capacity(STEPS);
        for k in 0..STEPS {
            let a = 0.01 * (0.4 * k as f64 * DT).sin();
            x = Model::<f64, 6, 1>::propagate(&PlatformModel, &x, &a, DT) + LQ * normal6(&mut rng);
            let ny: f64 = StandardNormal.sample(&mut rng);
            let y = x.x - x.z + SIGMA_Y * ny;
            ukf.predict(DT, a).expect("predict");
            ukf.update(y).expect("update");
            let e = x - ukf.x();
            let pinv = Cholesky::new(*ukf.P()).expect("P pd");
            nees.push(e.dot(&pinv.solve(&e)));
        }
        all.push(nees);
    }
    all
}

/// The standard normal quantile z_p for an upper tail p ∈ (0, 0.5), by bisection on
/// erfc (the Abramowitz–Stegun 7.1.26 approximation of erfc, |error| < 1.5·10⁻⁷).
fn z_upper(p: f64) -> f64 {
    let erfc = |x: f64| {
        let t = 1.0 / (1.0 + 0.3275911 * x);
        let poly = t
            * (0.254829592
                + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
        poly * (-x * x).exp()
    };
    let tail = |z: f64| 0.5 * erfc(z / core::f64::consts::SQRT_2);
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if tail(m) > p { lo = m } else { hi = m }
    }
    lo
}

/// Checks the run-averaged NEES of `runs` runs at every 100th step against the band of
/// χ²(6·runs)/runs of probability 1 − 0.01/10 (see the module docs). Returns the number of
/// steps checked.
fn check(runs: usize, seed_base: u64) -> usize {
    let all = nees_runs(runs, seed_base);
    let r = runs as f64;
    let k = 6.0 * r;
    let checks: Vec<usize> = (1..=10).map(|i| i * STEPS / 10 - 1).collect();
    let z = z_upper(0.01 / checks.len() as f64 / 2.0);
    let lo = chi2_quantile_wh(k, -z) / r;
    let hi = chi2_quantile_wh(k, z) / r;
    for &i in &checks {
        let avg = all.iter().map(|v| v[i]).sum::<f64>() / r;
        eprintln!("{runs} runs, step {i}: average NEES {avg:.3} in [{lo:.3}, {hi:.3}]?");
        assert!(
            (lo..=hi).contains(&avg),
            "{runs} runs, step {i}: average NEES {avg} outside [{lo}, {hi}]"
        );
    }
    checks.len()
}

#[test]
fn wilson_hilferty_matches_tabulated_chi2() {
    // Tabulated: χ²_0.975(500) = 563.85, χ²_0.025(500) = 439.94, χ²_0.975(5) = 12.83.
    assert!((chi2_quantile_wh(500.0, 1.959964) - 563.85).abs() < 0.1);
    assert!((chi2_quantile_wh(500.0, -1.959964) - 439.94).abs() < 0.1);
    assert!((chi2_quantile_wh(5.0, 1.959964) - 12.83).abs() < 0.1);
    // z quantiles: 2.5 % → 1.959964, 0.05 % → 3.290527. The erfc approximation's 1.5·10⁻⁷
    // error moves z by ≤ 0.75·10⁻⁷/φ(z): 1.3·10⁻⁶ at 1.96, 4·10⁻⁵ at 3.29.
    assert!((z_upper(0.025) - 1.959964).abs() < 1e-5);
    assert!((z_upper(0.0005) - 3.290527).abs() < 1e-4);
}

/// 100 runs of 1000 steps (20 s at 50 Hz).
#[test]
fn average_nees_100_runs_inside_its_chi2_band() {
    assert_eq!(check(100, 1000), 10);
}

/// 400 runs: a band half as wide.
#[test]
fn average_nees_400_runs_inside_its_chi2_band() {
    assert_eq!(check(400, 20_000), 10);
}
