//! Statistical consistency (NEES) of the UKF over 100 (and 400) seeded Monte-Carlo runs.
//!
//! The truth is generated from the filter's own model (eq. 18, exactly discretised) with
//! the same Q(dt) (from the same noise densities), the same R, and an initial state drawn
//! from N(x̂0, P0): the only setting in which "NEES ~ χ²(5)" is a meaningful claim.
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

fn normal5(rng: &mut StdRng) -> SVector<f64, 5> {
    SVector::<f64, 5>::from_fn(|_, _| StandardNormal.sample(rng))
}

/// Per-run, per-step NEES e_kᵀ P_k⁻¹ e_k after each update (Merwe α=1, β=2, κ=0, no gate).
#[allow(non_snake_case)]
fn nees_runs(runs: usize, seed_base: u64) -> Vec<Vec<f64>> {
    let dens = NoiseDensities {
        accel: 0.02,
        platform: 0.005,
        omega: 0.01,
    };
    let Q = dens.process_noise(DT);
    let LQ = Cholesky::new(Q).expect("Q pd").l();
    let x_hat0 = SVector::<f64, 5>::new(2.0, 0.0, 0.0, 0.1, 2.0 * core::f64::consts::PI * 0.3);
    let P0 = SMatrix::<f64, 5, 5>::from_diagonal(&SVector::<f64, 5>::new(
        0.05f64.powi(2),
        0.05f64.powi(2),
        0.02f64.powi(2),
        0.02f64.powi(2),
        0.05f64.powi(2),
    ));
    let LP = Cholesky::new(P0).expect("P0 pd").l();
    let mut all = Vec::with_capacity(runs);
    for run in 0..runs {
        let mut rng = StdRng::seed_from_u64(seed_base + run as u64);
        let mut x = x_hat0 + LP * normal5(&mut rng);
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
            x = Model::<f64, 5, 1>::propagate(&PlatformModel, &x, &a, DT) + LQ * normal5(&mut rng);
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

/// Checks the run-averaged NEES of `runs` runs against the 95 % band of χ²(5·runs)/runs.
/// Returns (band, fraction of steps inside, time-mean, final value).
fn check(runs: usize, seed_base: u64) -> ((f64, f64), f64, f64, f64) {
    let all = nees_runs(runs, seed_base);
    let r = runs as f64;
    let k = 5.0 * r;
    // 95 % two-sided band: χ²(5·runs) quantiles at 2.5 % and 97.5 % (z = ∓1.959964), / runs.
    let lo = chi2_quantile_wh(k, -1.959964) / r;
    let hi = chi2_quantile_wh(k, 1.959964) / r;
    let avg: Vec<f64> = (0..STEPS)
        .map(|i| all.iter().map(|v| v[i]).sum::<f64>() / r)
        .collect();
    let inside = avg.iter().filter(|v| (lo..=hi).contains(*v)).count() as f64 / STEPS as f64;
    let mean = avg.iter().sum::<f64>() / STEPS as f64;
    let last = avg[STEPS - 1];
    eprintln!(
        "{runs} runs: band [{lo:.3}, {hi:.3}], time-mean {mean:.3}, final {last:.3}, \
         steps inside {inside:.3}, min {:.3}, max {:.3}",
        avg.iter().cloned().fold(f64::INFINITY, f64::min),
        avg.iter().cloned().fold(0.0, f64::max)
    );
    ((lo, hi), inside, mean, last)
}

#[test]
fn wilson_hilferty_matches_tabulated_chi2() {
    // Tabulated: χ²_0.975(500) = 563.85, χ²_0.025(500) = 439.94, χ²_0.975(5) = 12.83.
    assert!((chi2_quantile_wh(500.0, 1.959964) - 563.85).abs() < 0.1);
    assert!((chi2_quantile_wh(500.0, -1.959964) - 439.94).abs() < 0.1);
    assert!((chi2_quantile_wh(5.0, 1.959964) - 12.83).abs() < 0.1);
}

/// 100 runs, 1000 steps each (20 s at 50 Hz). For a consistent filter each step's average
/// lies in the band with probability 0.95; the steps are strongly correlated in time (the
/// ω and phase errors persist), so the fraction of steps inside fluctuates between seed
/// sets (measured 0.885, 0.93, 0.93 for three sets): we require ≥ 0.85, and the time-mean
/// of the average NEES (expected 5) inside the band.
#[test]
fn average_nees_100_runs_inside_95_percent_band() {
    let ((lo, hi), inside, mean, _last) = check(100, 1000);
    assert!(inside >= 0.85, "only {inside} of steps inside [{lo}, {hi}]");
    assert!(
        (lo..=hi).contains(&mean),
        "time-mean NEES {mean} outside [{lo}, {hi}]"
    );
}

/// 400 runs: a tighter band; we additionally require the final step inside it.
#[test]
fn average_nees_400_runs_inside_95_percent_band() {
    let ((lo, hi), inside, mean, last) = check(400, 20_000);
    assert!(inside >= 0.85, "only {inside} of steps inside [{lo}, {hi}]");
    assert!(
        (lo..=hi).contains(&mean),
        "time-mean NEES {mean} outside [{lo}, {hi}]"
    );
    assert!(
        (lo..=hi).contains(&last),
        "final NEES {last} outside [{lo}, {hi}]"
    );
}
