//! The hover-window initialisation: accuracy on the paper's platform and its typed errors.
mod ukf_common;
use nalgebra::{Cholesky, SVector};
use quadland_core::{FitJob, HoverInitConfig, HoverInitError, HoverInitializer};
use ukf_common::*;

fn truth_at_end(sc: &Scenario, steps: &[Step]) -> SVector<f64, 6> {
    let nh = (sc.hover_secs / sc.dt).round() as usize;
    let s = &steps[nh - 1];
    let w = 2.0 * core::f64::consts::PI * sc.freq;
    let ph = w * s.t + sc.phase0;
    SVector::<f64, 6>::new(
        s.z,
        s.z_dot,
        sc.amp * ph.sin(),
        sc.amp * ph.cos(),
        w,
        sc.accel_bias,
    )
}

/// The χ²(6) upper-tail quantile: P(χ²(6) > x) = e^(−x/2)·(1 + x/2 + x²/8) exactly (even
/// degrees of freedom), inverted by bisection.
fn chi2_6_upper(tail: f64) -> f64 {
    let q = |x: f64| (-x / 2.0).exp() * (1.0 + x / 2.0 + x * x / 8.0);
    let (mut lo, mut hi) = (0.0, 200.0);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if q(m) > tail { lo = m } else { hi = m }
    }
    lo
}

/// The bound on each seed's init NEES: the χ²(6) quantile at 1 − 0.001/20 (= 29.45), so
/// that the largest of 20 NEES of a consistent P0 exceeds it with probability 0.001.
/// P0 carries the inflation 3² on the fit's covariance, so a consistent fit has NEES well
/// below this; the bound is what P0 promises, not a measured value plus a margin.
fn nees_bound() -> f64 {
    chi2_6_upper(0.001 / 20.0)
}

/// Fits the hover window of 20 seeds with accelerometer density `q_accel` and bias `bias`;
/// asserts the joint NEES eᵀP0⁻¹e of x0 = [z, ż, s, c, ω, b] below [`nees_bound`] for
/// every seed (P0 covers the error), and every normalised component |e_i|/σ_i ≤ 4 (120
/// components: a Gaussian one exceeds 4σ with probability 6·10⁻⁵, so any of them with
/// 0.8 %); returns the worst |frequency error| (Hz) and |z_d error| (m).
fn check_fits(q_accel: f64, bias: f64) -> (f64, f64) {
    let (mut worst_f, mut worst_zd, mut worst_nees, mut worst_z) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for seed in 0..20 {
        let mut sc = Scenario::paper(seed);
        sc.q_accel = q_accel;
        sc.accel_bias = bias;
        let steps = generate(&sc);
        let fit = hover_fit::<f64>(&sc, &steps);
        let truth = truth_at_end(&sc, &steps);
        let e = fit.x0 - truth;
        let nees = e.dot(&Cholesky::new(fit.p0).unwrap().solve(&e));
        worst_nees = worst_nees.max(nees);
        worst_f = worst_f.max((fit.frequency_hz() - 0.3).abs());
        worst_zd = worst_zd.max(e.z.abs());
        let z: Vec<f64> = (0..6).map(|i| e[i] / fit.p0[(i, i)].sqrt()).collect();
        eprintln!("seed {seed}: normalised errors {z:.2?}, NEES {nees:.2}");
        worst_z = worst_z.max(z.iter().fold(0.0f64, |m, v| m.max(v.abs())));
        assert!(worst_z <= 4.0, "seed {seed}: normalised error {worst_z}");
        assert!(nees < nees_bound(), "seed {seed}: init NEES {nees}");
        // (fit() returns Ok only with F ≥ min_f_stat = 25; the former "F > 100" was a
        // measured value and is dropped: F now includes the accelerometer noise.)
    }
    eprintln!(
        "q_a {q_accel}: worst |f err| {worst_f:.4} Hz, worst |zd err| {worst_zd:.4} m, \
         worst init NEES {worst_nees:.2}, worst |e_i|/σ_i {worst_z:.2}"
    );
    (worst_f, worst_zd)
}

/// With the tests' pessimistic accelerometer (0.02 m/s²/√Hz ≈ 2 mg/√Hz) the integrated
/// accelerometer noise dominates the fit: frequency within 3 %, z_d within 3 cm.
#[test]
fn fit_recovers_the_paper_platform_with_a_noisy_accelerometer() {
    let (f, zd) = check_fits(0.02, 0.0);
    assert!(f < 0.009 && zd < 0.03, "f err {f}, zd err {zd}");
}

/// With a 0.002 m/s²/√Hz (200 µg/√Hz) accelerometer: frequency within 1 %, z_d within 1 cm.
#[test]
fn fit_recovers_the_paper_platform_with_a_good_accelerometer() {
    let (f, zd) = check_fits(0.002, 0.0);
    assert!(f < 0.003 && zd < 0.01, "f err {f}, zd err {zd}");
}

/// A ±0.3 m/s² accelerometer bias (½·b·t² = 22 m of drift over the 12 s window) is fitted
/// as the window's parabola: x0's bias within P0 (the same NEES and 4σ checks), and the
/// platform as accurate as without a bias (the parabola is nearly orthogonal to the 0.3 Hz
/// sine over 3.6 periods).
#[test]
fn fit_recovers_an_accelerometer_bias() {
    for b in [0.3, -0.3] {
        let (f, zd) = check_fits(0.02, b);
        assert!(f < 0.009 && zd < 0.03, "bias {b}: f err {f}, zd err {zd}");
    }
}

#[test]
fn chi2_6_quantile_matches_the_table() {
    // Tabulated: χ²_0.95(6) = 12.592, χ²_0.999(6) = 22.458.
    assert!((chi2_6_upper(0.05) - 12.592).abs() < 1e-3);
    assert!((chi2_6_upper(0.001) - 22.458).abs() < 1e-3);
}

fn cfg() -> HoverInitConfig<f64> {
    let mut c = HoverInitConfig::new(0.02, 0.02);
    c.f_min = 0.1;
    c
}

#[test]
fn too_few_samples_and_too_short_window_are_typed_errors() {
    let mut h = HoverInitializer::<f64, W>::new(cfg()).unwrap();
    for _ in 0..50 {
        h.push(0.0, Some(1.0)).unwrap();
    }
    assert_eq!(
        h.fit(),
        Err(HoverInitError::TooFewSamples {
            have: 50,
            need: 100
        })
    );
    for _ in 0..100 {
        h.push(0.0, None).unwrap();
    }
    assert_eq!(
        h.fit(),
        Err(HoverInitError::TooFewSamples {
            have: 50,
            need: 100
        })
    );
    for _ in 0..200 {
        h.push(0.0, Some(1.0)).unwrap();
    }
    assert!(matches!(
        h.fit(),
        Err(HoverInitError::WindowTooShort { .. })
    ));
}

#[test]
fn no_platform_motion_is_no_clear_peak() {
    let mut sc = Scenario::paper(7);
    sc.amp = 0.0;
    let steps = generate(&sc);
    let mut h = HoverInitializer::<f64, W>::new(cfg()).unwrap();
    for s in &steps[..W] {
        h.push(s.accel, s.y).unwrap();
    }
    let r = h.fit();
    eprintln!("{r:?}");
    assert!(matches!(
        r,
        Err(HoverInitError::NoClearPeak { .. } | HoverInitError::PeakAtBandEdge { .. })
    ));
}

#[test]
fn frequency_outside_the_band_is_refused() {
    let mut sc = Scenario::paper(8);
    sc.freq = 3.0; // above f_max = 2 Hz
    let steps = generate(&sc);
    let mut h = HoverInitializer::<f64, W>::new(cfg()).unwrap();
    for s in &steps[..W] {
        h.push(s.accel, s.y).unwrap();
    }
    let r = h.fit();
    eprintln!("{r:?}");
    assert!(matches!(
        r,
        Err(HoverInitError::NoClearPeak { .. } | HoverInitError::PeakAtBandEdge { .. })
    ));
}

#[test]
fn ring_buffer_keeps_the_newest_window() {
    // 30 s of data into a 12 s window: the fit is at the last sample and still accurate.
    let mut sc = Scenario::paper(9);
    sc.hover_secs = 30.0;
    sc.run_secs = 0.0;
    let steps = generate(&sc);
    let fit = hover_fit::<f64>(&sc, &steps);
    let e = fit.x0 - truth_at_end(&sc, &steps);
    let nees = e.dot(&Cholesky::new(fit.p0).unwrap().solve(&e));
    assert!(
        nees < nees_bound() && e.z.abs() < 0.03 && (fit.frequency_hz() - 0.3).abs() < 0.009,
        "{e}"
    );
}

/// The fit spread over control steps (a [`FitJob`], one pass a push, the ring frozen under
/// it, as the Lander runs it) is the fit of the window it started on, bit for bit: the same
/// operations in the same order. It dates itself: `age` is the time pushed since its start
/// and `gap_dz`, `gap_dv` the measured acceleration's double and single integral over that
/// time from rest. The bound on those, 1e-12, is rounding: the initializer's clock, Δz and
/// Δv and the reference here are sums of the same ≤ 100 terms of magnitude ≤ 3 in another
/// association (≤ 100 · 3 · 2.2e-16 ≈ 7e-14 each). No bin closes while frozen; the open one
/// closes at the first push after.
#[test]
fn a_fit_spread_over_steps_is_the_fit_of_its_window_and_dates_itself() {
    for seed in 0..4 {
        let sc = Scenario::paper(seed);
        let steps = generate(&sc);
        let mut cfg = HoverInitConfig::new(sc.dt, sc.q_accel);
        cfg.f_min = 0.1;
        let mut init = HoverInitializer::<f64, W>::new(cfg).unwrap();
        let nh = (sc.hover_secs / sc.dt).round() as usize;
        for s in &steps[..nh] {
            init.push(s.accel, s.y).unwrap();
        }
        let at_once = init.fit().unwrap();
        assert_eq!(
            (at_once.age, at_once.gap_dz, at_once.gap_dv),
            (0.0, 0.0, 0.0)
        );
        let mut job = FitJob::new(&init).unwrap();
        init.freeze(true);
        let held = init.len();
        let (mut age, mut dz, mut dv) = (0.0, 0.0, 0.0);
        let mut pushes = 0;
        let spread = loop {
            let s = &steps[nh + pushes];
            pushes += 1;
            init.push(s.accel, s.y).unwrap();
            dz += dv * sc.dt + 0.5 * s.accel * sc.dt * sc.dt;
            dv += s.accel * sc.dt;
            age += sc.dt;
            assert_eq!(init.len(), held, "a bin closed while frozen");
            if let Some(done) = job.advance(&init, 1) {
                break done.unwrap();
            }
        };
        assert_eq!(spread.x0, at_once.x0, "seed {seed}");
        assert_eq!(spread.p0, at_once.p0, "seed {seed}");
        assert_eq!(
            (spread.f_stat, spread.rms_residual, spread.samples),
            (at_once.f_stat, at_once.rms_residual, at_once.samples)
        );
        // One pass a push: the trend, every grid frequency, the refinement's three fits,
        // at least one Gauss–Newton sum, the three covariance passes, then the finish.
        assert!(pushes > 60, "{pushes} pushes");
        assert!((spread.age - age).abs() <= 1e-12, "{} vs {age}", spread.age);
        assert!(
            (spread.gap_dz - dz).abs() <= 1e-12,
            "{} vs {dz}",
            spread.gap_dz
        );
        assert!(
            (spread.gap_dv - dv).abs() <= 1e-12,
            "{} vs {dv}",
            spread.gap_dv
        );
        init.freeze(false);
        let s = &steps[nh + pushes];
        init.push(s.accel, s.y).unwrap();
        assert_eq!(init.len(), (held + 1).min(W));
    }
}

#[test]
fn bad_samples_are_refused_and_config_is_validated() {
    let mut h = HoverInitializer::<f64, W>::new(cfg()).unwrap();
    assert!(h.push(f64::NAN, Some(1.0)).is_err());
    assert!(h.push(0.0, Some(f64::INFINITY)).is_err());
    assert!(h.is_empty());
    let mut c = cfg();
    c.f_max = 30.0; // above Nyquist at 50 Hz
    assert_eq!(c.validate().unwrap_err().field, "f_max");
    let mut c = cfg();
    c.f_min = 0.01; // window of 12 s cannot span 100 s
    assert_eq!(
        HoverInitializer::<f64, W>::new(c).unwrap_err().field,
        "f_min"
    );
    let mut c = cfg();
    c.dt = f64::NAN;
    assert_eq!(c.validate().unwrap_err().field, "dt");
    let mut c = cfg();
    c.p0_inflation = 0.5;
    assert_eq!(c.validate().unwrap_err().field, "p0_inflation");
}

#[test]
fn fit_works_in_f32() {
    let sc = Scenario::paper(3);
    let steps = generate(&sc);
    let fit = hover_fit::<f32>(&sc, &steps);
    let truth = truth_at_end(&sc, &steps);
    let f64fit = hover_fit::<f64>(&sc, &steps);
    eprintln!("f32 fit {:?}\nf64 fit {:?}", fit.x0, f64fit.x0);
    assert!((fit.frequency_hz() as f64 - 0.3).abs() < 0.009);
    assert!((fit.x0.z as f64 - truth.z).abs() < 0.03);
    // f32 and f64 agree to well inside the fit's own uncertainty.
    for i in 0..6 {
        let d = (fit.x0[i] as f64 - f64fit.x0[i]).abs();
        assert!(d < 0.1 * f64fit.p0[(i, i)].sqrt(), "component {i}: {d}");
    }
}
