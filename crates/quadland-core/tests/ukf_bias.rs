//! The accelerometer bias as the UKF's sixth state: learned, and without biasing ẑ_d.
//!
//! Derived bounds (see the observability section of `platform_model`): the bias is the
//! drift of ż, whose own noise is the accelerometer's random walk of density q_a; the best
//! estimate of the drift of a random walk over a time T has σ = q_a/√T, whatever the
//! initial velocity (the range noise adds only 2√(180/n)·σ_y/T² ≈ 10⁻⁴ m/s² here). The UKF
//! is at least that good on the data after initialisation alone, so after t seconds
//! |b̂ − b| ≤ 4·q_a/√t (Gaussian: exceeded with probability 6·10⁻⁵ per check). Its own
//! σ̂_b must be ≤ q_a/√t (it has the hover prior as well) and ≥ q_a/√(t + T_hover)/1.5: no
//! filter can know more than all the data, hover window included, holds (the factor 1.5
//! leaves room for the P0 inflation's conservatism to go either way; measured: σ̂_b sits
//! between the two, 2.89 mm/s² against 3.16 and 2.77).
//!
//! Since the model is linear in b, +0.3 and −0.3 give the same errors to rounding.
mod ukf_common;
use ukf_common::*;

fn bias_case(bias: f64, seeds: core::ops::Range<u64>) -> Vec<f64> {
    let mut means = Vec::new();
    for seed in seeds {
        let mut sc = Scenario::paper(300 + seed);
        sc.accel_bias = bias;
        sc.run_secs = 40.0;
        let st = run::<f64>(&sc, Some(16.0));
        let (t_end, _, eb_end, sb_end) = *st.bias.last().unwrap();
        let crlb = sc.q_accel / t_end.sqrt();
        let crlb_all = sc.q_accel / (t_end + sc.hover_secs).sqrt();
        eprintln!(
            "bias {bias} seed {seed}: b̂ − b at {t_end:.0} s = {eb_end:+.5}, σ̂_b {sb_end:.5}, \
             q_a/√t {crlb:.5}, q_a/√(t + T_h) {crlb_all:.5}"
        );
        assert!(
            eb_end.abs() <= 4.0 * crlb,
            "seed {seed}: bias error {eb_end}"
        );
        assert!(sb_end <= crlb, "seed {seed}: σ̂_b {sb_end} above q_a/√t");
        assert!(
            sb_end >= crlb_all / 1.5,
            "seed {seed}: σ̂_b {sb_end} over-confident"
        );
        // Self-consistency at every step from 5 s on: within 5σ̂ (Gaussian 5.7·10⁻⁷ per step,
        // 1750 steps: ≤ 0.1 % chance of one exceedance even if independent).
        for &(t, _, eb, sb) in st.bias.iter().filter(|r| r.0 >= 5.0) {
            assert!(eb.abs() <= 5.0 * sb, "seed {seed} t {t}: {eb} vs σ̂ {sb}");
        }
        let v: Vec<f64> = st.bias.iter().filter(|r| r.0 >= 5.0).map(|r| r.1).collect();
        means.push(v.iter().sum::<f64>() / v.len() as f64);
    }
    means
}

/// ẑ_d is not biased by the accelerometer bias: the per-seed time-mean of ẑ_d − z_d
/// (independent across seeds) has a mean within 4 standard errors of 0 (Student-t with
/// 9 degrees of freedom: exceeded with probability 0.3 %).
fn assert_unbiased(means: &[f64], what: &str) {
    let n = means.len() as f64;
    let m = means.iter().sum::<f64>() / n;
    let sd = (means.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let se = sd / n.sqrt();
    eprintln!("{what}: mean ẑ_d − z_d {m:+.5} m, standard error {se:.5} m");
    assert!(m.abs() <= 4.0 * se, "{what}: ẑ_d biased by {m} (se {se})");
}

#[test]
fn positive_bias_is_learned_and_zd_is_unbiased() {
    let means = bias_case(0.3, 0..10);
    assert_unbiased(&means, "bias +0.3");
}

#[test]
fn negative_bias_is_learned_and_zd_is_unbiased() {
    let means = bias_case(-0.3, 0..10);
    assert_unbiased(&means, "bias -0.3");
}
