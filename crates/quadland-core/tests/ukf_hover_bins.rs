//! The hover window binned by real time ([`HoverInitializer::push_timed`]): the fitted
//! frequency is right at any control rate, and in f32.
//!
//! The bug this guards against: bins that close at the first tick past 0.05 s last 0.06 s
//! at dt = 0.02, and a fit that takes them for 0.05 s finds ω 20 % high. Tolerance: the
//! fit's own 1σ of ω, σ_fit = √P0_ωω / `p0_inflation` (P0 is the inflated Gauss–Newton
//! covariance, see `hover_init`): a Gaussian estimate is within 4σ_fit with probability
//! 1 − 6·10⁻⁵ per case (18 cases here: 0.1 % that any exceeds it), and the 20 % error of
//! the old binning is tens of σ_fit.
mod ukf_common;
use quadland_core::scalar::{Real, lit, to_f64};
use quadland_core::{HoverFit, HoverInitConfig, HoverInitializer};
use ukf_common::*;

const BINS: usize = 256;
const BIN: f64 = 0.05;

fn cfg<T: Real>(q_accel: f64) -> HoverInitConfig<T> {
    let mut c = HoverInitConfig::new(lit::<T>(BIN), lit(q_accel));
    c.f_min = lit(0.1);
    c
}

/// Feeds 12 s of control-rate samples through `push_timed`.
fn fit_timed<T: Real>(sc: &Scenario, steps: &[Step]) -> HoverFit<T> {
    let mut h = HoverInitializer::<T, BINS>::new(cfg(sc.q_accel)).expect("config");
    let nh = (sc.hover_secs / sc.dt).round() as usize;
    for s in &steps[..nh] {
        h.push_timed(lit(sc.dt), lit(s.accel), s.y.map(lit))
            .expect("push");
    }
    h.fit().expect("fit")
}

/// The old lander binning: a bin closes at the first tick with ≥ 0.05 s in it and is
/// pushed as exactly 0.05 s (mean acceleration, newest y).
fn fit_fixed_bins(sc: &Scenario, steps: &[Step]) -> HoverFit<f64> {
    let mut h = HoverInitializer::<f64, BINS>::new(cfg(sc.q_accel)).expect("config");
    let nh = (sc.hover_secs / sc.dt).round() as usize;
    let (mut acc, mut el, mut y) = (0.0, 0.0, None);
    for s in &steps[..nh] {
        acc += s.accel * sc.dt;
        el += sc.dt;
        if s.y.is_some() {
            y = s.y;
        }
        if el >= BIN {
            h.push(acc / el, y).expect("push");
            (acc, el, y) = (0.0, 0.0, None);
        }
    }
    h.fit().expect("fit")
}

fn omega_true(sc: &Scenario) -> f64 {
    2.0 * core::f64::consts::PI * sc.freq
}

fn sigma_fit<T: Real>(f: &HoverFit<T>) -> f64 {
    to_f64(f.p0[(4, 4)]).sqrt() / 3.0 // default p0_inflation = 3
}

fn check_rate<T: Real>(dt: f64, seeds: core::ops::Range<u64>) {
    for seed in seeds {
        let mut sc = Scenario::paper(seed);
        sc.dt = dt;
        sc.run_secs = 0.0;
        // The tests' pessimistic 0.02 m/s²/√Hz accelerometer: its doubly integrated noise
        // dominates the fit, and σ_fit includes it (the sandwich term of `hover_init`).
        sc.q_accel = 0.02;
        let steps = generate(&sc);
        let f = fit_timed::<T>(&sc, &steps);
        let err = to_f64(f.x0.a) - omega_true(&sc);
        let s = sigma_fit(&f);
        eprintln!("dt {dt} seed {seed}: ω err {err:+.5} rad/s, σ_fit {s:.5}");
        assert!(
            err.abs() <= 4.0 * s,
            "dt {dt} seed {seed}: ω err {err} > 4σ {s}"
        );
    }
}

#[test]
fn omega_is_right_at_50_hz() {
    check_rate::<f64>(0.02, 0..5);
}

#[test]
fn omega_is_right_at_200_hz() {
    check_rate::<f64>(0.005, 0..5);
}

#[test]
fn omega_is_right_at_500_hz() {
    check_rate::<f64>(0.002, 0..3);
}

#[test]
fn omega_is_right_in_f32_at_100_hz() {
    check_rate::<f32>(0.01, 0..5);
}

/// The test can fail: the old fixed-length binning at dt = 0.02 (bins really 0.06 s)
/// gives ω about 20 % high, far outside 4σ_fit.
#[test]
fn fixed_length_bins_were_wrong_at_50_hz() {
    let mut sc = Scenario::paper(0);
    sc.run_secs = 0.0;
    sc.hover_secs = 12.6; // 210 bins of 0.06 s: taken for 10.45 s, above 1/f_min
    let steps = generate(&sc);
    let f = fit_fixed_bins(&sc, &steps);
    let err = f.x0.a - omega_true(&sc);
    eprintln!(
        "fixed bins: ω err {err:+.4} ({:.1} %)",
        100.0 * err / omega_true(&sc)
    );
    assert!(err.abs() > 4.0 * sigma_fit(&f));
    assert!((err / omega_true(&sc) - 0.2).abs() < 0.02);
}

/// Long periods at fixed memory: a 30 s window (two 15 s periods) in the same 256 bins,
/// decimated to bins of 30/256 = 0.117 s by `hover_bin_length`, searched from
/// f_min = 1/30 Hz to 2 Hz. The same configuration fits a 15 s (0.067 Hz) swell and a
/// 0.5 Hz deck to within 4σ_fit of ω (tolerance as above).
fn check_long_window(freq: f64, amp: f64, seeds: core::ops::Range<u64>) {
    let window = 30.0;
    let bin = quadland_core::hover_bin_length(window);
    assert!((bin - window / BINS as f64).abs() < 1e-12);
    for seed in seeds {
        let mut sc = Scenario::paper(seed);
        sc.dt = 0.01;
        sc.freq = freq;
        sc.amp = amp;
        // A 200 µg/√Hz accelerometer. With 0.02 m/s²/√Hz the doubly integrated noise
        // (∝ 1/ω⁴) swamps a 15 s swell: the fit is then 14–22 % off (consistently with its
        // σ_fit, which grows to match) or finds no clear peak. That is physics, not the fit.
        sc.q_accel = 0.002;
        sc.hover_secs = window + 1.0;
        sc.run_secs = 0.0;
        let steps = generate(&sc);
        let mut c = HoverInitConfig::new(bin, sc.q_accel);
        c.f_min = 1.0 / window;
        let mut h = HoverInitializer::<f64, BINS>::new(c).expect("config");
        for s in &steps {
            h.push_timed(sc.dt, s.accel, s.y).expect("push");
        }
        assert!(h.span() >= window, "span {}", h.span());
        let f = h.fit().expect("fit");
        let err = f.x0.a - omega_true(&sc);
        let s = sigma_fit(&f);
        eprintln!(
            "f {freq} Hz seed {seed}: ω err {err:+.5} rad/s ({:+.2} %), σ_fit {s:.5}, A {:.3}",
            100.0 * err / omega_true(&sc),
            f.amplitude()
        );
        assert!(
            err.abs() <= 4.0 * s,
            "f {freq} seed {seed}: ω err {err} > 4σ {s}"
        );
    }
}

#[test]
fn fifteen_second_period_fits_in_a_decimated_window() {
    check_long_window(1.0 / 15.0, 0.3, 0..5);
}

#[test]
fn half_hertz_fits_in_the_same_decimated_window() {
    check_long_window(0.5, 0.1, 0..5);
}
