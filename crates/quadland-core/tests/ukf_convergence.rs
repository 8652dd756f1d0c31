//! Convergence of the §V estimator from the hover-window initialisation, on the paper's
//! platform (eq. 20: A = 0.1 m, f = 0.3 Hz) with noisy sensors (σ_y = 1 cm at 50 Hz,
//! accelerometer 0.02 m/s²/√Hz), in f64 and f32, with outliers and with dropouts.
//!
//! Where the bounds come from (σ_y = 10 mm is the relative-distance noise):
//! * from `T_CONV` = 5 s after initialisation, |ẑ_d − z_d| ≤ 5σ̂_zd(t) at every step (a
//!   Gaussian error exceeds 5σ with probability 5.7·10⁻⁷: over the 20 × 1250 steps of the
//!   f64 test, a 1.4 % chance of one exceedance even if the steps were independent), and
//!   σ̂_zd ≤ σ_y there (physical: after 5 s, 250 relative-distance samples, the filter must
//!   know the deck better than one raw sample tells it). These replace a fixed 20 mm that
//!   was a measured 17.9 mm plus a margin;
//! * the instantaneous error stays within the filter's own 3σ̂_zd(t) at ≥ 99 % of steps
//!   from 5 s on (measured 100 %);
//! * the RMS error from 5 s on is ≤ 0.6σ_y = 6 mm (the filter must beat the raw sensor);
//!   measured 1.3–5.1 mm;
//! * the error settles below 15 mm (≈ 3 × the steady σ̂_zd ≈ 5 mm) by 15 s after
//!   initialisation; measured worst 12.5 s.
mod ukf_common;
use ukf_common::*;

/// The relative-distance noise σ_y, m (the scenario's).
const SIGMA_Y: f64 = 0.010;
/// Steady bound (≈ 3 × steady σ̂_zd) and the time by which it must hold for good.
const STEADY: f64 = 0.015;
const T_STEADY: f64 = 15.0;
/// Bound on the RMS of |ẑ_d − z_d| from `T_CONV` on: 0.6 σ_y (the filter must beat the
/// raw relative-distance noise σ_y = 10 mm with margin). Measured 1.3–5.1 mm.
const RMS_BOUND: f64 = 0.006;
/// Time after initialisation by which the bound must hold, s.
const T_CONV: f64 = 5.0;

fn frac_inside_3sigma(st: &RunStats, t0: f64) -> f64 {
    let v: Vec<_> = st.trace.iter().filter(|r| r.0 >= t0).collect();
    v.iter().filter(|r| r.1 <= 3.0 * r.2).count() as f64 / v.len() as f64
}

fn assert_converged(st: &RunStats, what: &str) {
    let max = st.max_zd_err_after(T_CONV);
    let rms = st.rms_zd_err_after(T_CONV);
    let in3 = frac_inside_3sigma(st, T_CONV);
    eprintln!(
        "{what}: init err {:.4} m, max |e_zd| after {T_CONV} s {max:.4} m, rms {rms:.4} m, \
         inside 3σ̂ {in3:.3}, settles below {STEADY} m at {:.2} s",
        st.trace[0].1,
        st.settle_time(STEADY)
    );
    assert!(
        st.settle_time(STEADY) <= T_STEADY,
        "{what}: settles at {}",
        st.settle_time(STEADY)
    );
    let worst_ratio = st
        .trace
        .iter()
        .filter(|r| r.0 >= T_CONV)
        .map(|r| r.1 / r.2)
        .fold(0.0, f64::max);
    assert!(
        worst_ratio <= 5.0,
        "{what}: error {worst_ratio} σ̂ after {T_CONV} s (max {max})"
    );
    let sig = st.max_sigma_after(T_CONV);
    assert!(sig <= SIGMA_Y, "{what}: σ̂_zd {sig} > σ_y after {T_CONV} s");
    assert!(rms <= RMS_BOUND, "{what}: rms error {rms} > {RMS_BOUND} m");
    assert!(in3 >= 0.99, "{what}: only {in3} of steps within 3σ̂");
}

#[test]
fn zd_converges_from_hover_init_f64_20_seeds() {
    for seed in 0..20 {
        let st = run::<f64>(&Scenario::paper(seed), Some(16.0));
        // A 4σ gate rejects a nominal sample with probability 6·10⁻⁵: allow ≤ 0.1 %.
        assert!(
            st.nominal_rejected * 1000 <= st.nominal,
            "seed {seed}: nominal gated"
        );
        assert_converged(&st, &format!("f64 seed {seed}"));
    }
}

#[test]
fn zd_converges_from_hover_init_f32() {
    for seed in 0..5 {
        let st = run::<f32>(&Scenario::paper(seed), Some(16.0));
        assert_converged(&st, &format!("f32 seed {seed}"));
    }
}

#[test]
fn outliers_are_gated_and_estimate_converges() {
    for seed in 0..5 {
        let mut sc = Scenario::paper(100 + seed);
        sc.outlier_prob = 0.02; // 2 % of samples ± 1 m off (e.g. a vision mismatch)
        sc.outlier_size = 1.0;
        // The hover window must be clean for the fit: outliers only after initialisation.
        let st = {
            let clean_hover = Scenario {
                outlier_prob: 0.0,
                ..sc
            };
            let steps = generate(&sc);
            let clean = generate(&clean_hover);
            run_steps::<f64>(&sc, &clean, &steps, Some(16.0))
        };
        eprintln!(
            "seed {seed}: outliers {} rejected {}; nominal {} rejected {}",
            st.outliers, st.outliers_rejected, st.nominal, st.nominal_rejected
        );
        assert!(st.outliers > 10);
        assert_eq!(
            st.outliers_rejected, st.outliers,
            "every outlier must be gated"
        );
        assert!(
            st.nominal_rejected * 1000 <= st.nominal,
            "≤ 0.1 % nominal rejected"
        );
        assert_converged(&st, &format!("outliers seed {seed}"));
    }
}

#[test]
fn twenty_percent_dropouts_still_converge() {
    for seed in 0..5 {
        let mut sc = Scenario::paper(200 + seed);
        sc.dropout = 0.2; // also in the hover window (the initializer skips missing y)
        let st = run::<f64>(&sc, Some(16.0));
        let total = st.nominal as f64 / st.trace.len() as f64;
        eprintln!("seed {seed}: fraction of steps with a measurement {total:.3}");
        assert!((0.75..0.85).contains(&total));
        assert_converged(&st, &format!("dropouts seed {seed}"));
    }
}
