//! The hover observer (third-order complementary filter, exactly discretised): zero
//! steady-state height error under an accelerometer bias, at any control rate.
use quadland_core::{HOVER_OBSERVER_HOLD, HoverObserver};

/// A still vehicle (true acceleration 0) over a still deck: y = 2 m, accel = b. The error
/// poles are −ω_c and −ω_c(1 ± i√3)/2 (Butterworth), so the slowest decays as e^(−0.15 t)
/// at ω_c = 0.3: after 200 s e^(−30) ≈ 10⁻¹³ of the initial transient (≈ b/ω_c² = 3 m) is
/// left. Then the height error must be 0 to rounding, b̂ = b, ẑ̇ = 0, at dt = 0.002, 0.01
/// and 0.02 (the old second-order observer held ẑ off by b/ω_c², by an amount that also
/// depended on dt).
#[test]
fn steady_state_height_error_with_a_bias_is_zero_at_every_rate() {
    for dt in [0.002, 0.01, 0.02] {
        for b in [0.05, -0.3, 0.3] {
            let mut o = HoverObserver::<f64>::new(0.3);
            let n = (200.0 / dt) as usize;
            for _ in 0..n {
                o.step(dt, b, Some(2.0)).unwrap();
            }
            eprintln!(
                "dt {dt} b {b}: ẑ − y {:+.2e} m, ẑ̇ {:+.2e}, b̂ − b {:+.2e}",
                o.z() - 2.0,
                o.z_dot(),
                o.accel_bias() - b
            );
            // 3 m·10⁻¹³ of transient plus rounding over n ≤ 10⁵ steps.
            assert!(
                (o.z() - 2.0).abs() < 1e-9,
                "dt {dt} b {b}: ẑ off by {}",
                o.z() - 2.0
            );
            assert!(o.z_dot().abs() < 1e-9);
            assert!((o.accel_bias() - b).abs() < 1e-9);
        }
    }
}

/// Rate invariance: with piecewise-constant inputs (constant over 0.02 s) the exact
/// discretisation gives the same state at the common instants whatever dt divides 0.02.
#[test]
fn trajectories_agree_across_rates() {
    let input = |k: usize| {
        let t = k as f64 * 0.02;
        (
            0.1 + 0.2 * (0.7 * t).sin(),
            Some(2.0 + 0.1 * (1.9 * t).sin()),
        )
    };
    let run = |sub: usize| {
        let dt = 0.02 / sub as f64;
        let mut o = HoverObserver::<f64>::new(0.3);
        let mut out = Vec::new();
        for k in 0..1500 {
            let (a, y) = input(k);
            for _ in 0..sub {
                o.step(dt, a, y).unwrap();
            }
            out.push((o.z(), o.z_dot(), o.accel_bias()));
        }
        out
    };
    let (r1, r2, r10) = (run(1), run(2), run(10));
    for k in 0..r1.len() {
        // Holding y over the sub-steps equals holding it over the whole 0.02 s (ZOH); the
        // one difference is the first sample, which initialises ẑ = y. Agreement to 1e-9
        // is rounding over 15 000 steps.
        for (a, b) in [(r1[k], r2[k]), (r1[k], r10[k])] {
            assert!(
                (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9,
                "step {k}"
            );
            assert!((a.2 - b.2).abs() < 1e-9, "step {k}");
        }
    }
}

/// A missing y propagates the kinematics with the bias removed; bad input is refused and
/// changes nothing.
#[test]
fn dropouts_and_bad_input() {
    let mut o = HoverObserver::<f64>::new(0.3);
    for _ in 0..20_000 {
        o.step(0.01, 0.2, Some(1.0)).unwrap();
    }
    // Between samples the last y is held: a period without one is the period with it.
    let mut with = o;
    with.step(0.01, 1.2, Some(1.0)).unwrap();
    o.step(0.01, 1.2, None).unwrap();
    assert_eq!(
        (o.z(), o.z_dot(), o.accel_bias()),
        (with.z(), with.z_dot(), with.accel_bias())
    );
    // Past the hold, the kinematics run uncorrected.
    let hold = (HOVER_OBSERVER_HOLD / 0.01).ceil() as usize;
    for _ in 0..hold {
        o.step(0.01, 0.2, None).unwrap();
    }
    let (z, v, b) = (o.z(), o.z_dot(), o.accel_bias());
    o.step(0.01, 1.2, None).unwrap();
    let a = 1.2 - b;
    assert!((o.z_dot() - (v + a * 0.01)).abs() < 1e-12);
    assert!((o.z() - (z + v * 0.01 + 0.5 * a * 1e-4)).abs() < 1e-12);
    assert_eq!(o.accel_bias(), b);
    let before = o;
    assert!(o.step(0.0, 0.0, Some(1.0)).is_err());
    assert!(o.step(0.01, f64::NAN, Some(1.0)).is_err());
    assert!(o.step(0.01, 0.0, Some(f64::INFINITY)).is_err());
    assert_eq!(o, before);
}

/// A range sensor slower than the loop (50 Hz range, 500 Hz control; 20 Hz at 100 Hz):
/// the held y keeps the continuous design, so the observer converges as at full rate. Fed
/// only in the periods with a sample, its gains would shrink by the sample ratio, and the
/// third-order loop s³ + 2ω_c s²/r + 2ω_c² s/r + ω_c³/r is unstable for r > 3 (Routh:
/// 4ω_c³/r² < ω_c³/r): this test then diverges.
#[test]
fn slower_range_sensor_converges_with_a_bias() {
    for (dt, every) in [(0.002, 10usize), (0.01, 5)] {
        for b in [-0.3, 0.3] {
            let mut o = HoverObserver::<f64>::new(0.3);
            let n = (300.0 / dt) as usize;
            for k in 0..n {
                o.step(dt, b, (k % every == 0).then_some(2.0)).unwrap();
            }
            // Settled: 300 s is 90/ω_c; the residual is rounding.
            assert!(
                (o.z() - 2.0).abs() < 1e-6 && (o.accel_bias() - b).abs() < 1e-6,
                "dt {dt}, range every {every}: ẑ − y {:+.2e}, b̂ − b {:+.2e}",
                o.z() - 2.0,
                o.accel_bias() - b
            );
        }
    }
}

/// f32: the same steady state to f32 rounding.
#[test]
fn steady_state_in_f32() {
    let mut o = HoverObserver::<f32>::new(0.3);
    for _ in 0..20_000 {
        o.step(0.01, 0.3, Some(2.0)).unwrap();
    }
    assert!((o.z() - 2.0).abs() < 1e-4, "{}", o.z());
    assert!((o.accel_bias() - 0.3).abs() < 1e-4);
}

/// Start-up under a bias: the observer starts at 2^HOVER_OBSERVER_BOOST_STAGES·ω_c, so the
/// height error a bias step makes is that of the boosted filter. For this error system
/// (bias in as a step of acceleration, error polynomial s³ + 2ωs² + 2ω²s + ω³) the peak
/// height error is P·b/ω², with P a constant of the normalised polynomial, computed here by
/// integrating the normalised system (ω = 1) finely. Each later stage starts with e^−4 of
/// the bias error left (the slowest pole, −ω, over the stage's 4/ω), which at half the
/// bandwidth adds at most 4·e^−4 ≈ 7 % of the first stage's peak: the bound is 1.1× the
/// first stage's. Without the boost the peak was P·b/ω_c², 64 times more (1.7 m at
/// b = 0.3 m/s² in closed loop).
#[test]
fn a_bias_at_start_up_moves_the_height_estimate_little() {
    use quadland_core::HOVER_OBSERVER_BOOST_STAGES;
    // P: the observer's equations at omega = 1, unboosted, integrated directly (explicit
    // Euler at h = 1e-4 s, far finer than the 1 s time constant) for a unit bias step.
    let p = {
        let (mut z, mut v, mut bh) = (0.0f64, 0.0f64, 0.0f64);
        let (b, y, h) = (1.0, 0.0, 1e-4);
        let mut peak = 0.0f64;
        for _ in 0..(40.0 / h) as usize {
            let e = y - z;
            let dz = v + 2.0 * e;
            let dv = b - bh + 2.0 * e;
            let db = -e;
            z += dz * h;
            v += dv * h;
            bh += db * h;
            peak = peak.max((z - y).abs());
        }
        peak
    };
    let omega_c = 0.3;
    let w0 = omega_c * f64::from(1u32 << HOVER_OBSERVER_BOOST_STAGES);
    for dt in [0.002, 0.01, 0.02] {
        for b in [0.3, -0.3] {
            let mut o = HoverObserver::<f64>::new(omega_c);
            let mut peak = 0.0f64;
            for _ in 0..(60.0 / dt) as usize {
                o.step(dt, b, Some(2.0)).unwrap();
                peak = peak.max((o.z() - 2.0).abs());
            }
            let bound = 1.1 * p * b.abs() / (w0 * w0);
            eprintln!("dt {dt} b {b}: peak {peak:.4} m, bound {bound:.4} m (P = {p:.4})");
            assert!(peak <= bound, "dt {dt} b {b}: peak {peak} > {bound}");
            assert!((o.accel_bias() - b).abs() < 1e-3, "the bias is learnt");
        }
    }
}

/// A steep deck under a still vehicle during the start-up boost: y = 4 − A·sin ωt with
/// A = 1 m, ω = 1.3 rad/s (a 4.8 s sea's peak, deck acceleration 1.7 m/s²), a = b = 0.25
/// m/s² (the vehicle still, the accelerometer biased). At the boosted bandwidths (2.4 and
/// 1.2 rad/s, at and above ω) an unbounded bias state follows the deck's acceleration:
/// replaying the range and accelerometer of sea campaign run 294 (sweep seed 5, H_s 1–2 m,
/// T_p 4–7 s) through these equations gave b̂ between −1.6 and +1.2 m/s² against a true
/// −0.26, and that hold swung the vehicle into the deck. The projection keeps |b̂| ≤
/// `HOVER_OBSERVER_MAX_BIAS` at every step and every rate; once the deck is still the
/// bias is learnt as before (the projection does not bias the steady state).
#[test]
fn a_steep_deck_during_the_boost_does_not_become_a_bias() {
    use quadland_core::HOVER_OBSERVER_MAX_BIAS;
    let (amp, w, b) = (1.0f64, 1.3f64, 0.25f64);
    for dt in [0.002, 0.01, 0.02] {
        let mut o = HoverObserver::<f64>::new(0.3).with_max_bias(HOVER_OBSERVER_MAX_BIAS);
        let mut worst = 0.0f64;
        let n = (12.0 / dt) as usize;
        for k in 0..n {
            let t = k as f64 * dt;
            o.step(dt, b, Some(4.0 - amp * (w * t).sin())).unwrap();
            worst = worst.max(o.accel_bias().abs());
        }
        assert!(
            worst <= HOVER_OBSERVER_MAX_BIAS,
            "dt {dt}: |b̂| reached {worst} > {HOVER_OBSERVER_MAX_BIAS}"
        );
        // The deck stops: the bias is learnt.
        for _ in 0..(120.0 / dt) as usize {
            o.step(dt, b, Some(4.0)).unwrap();
        }
        assert!(
            (o.accel_bias() - b).abs() < 1e-3,
            "dt {dt}: b̂ {}",
            o.accel_bias()
        );
        eprintln!("dt {dt}: largest |b̂| under the deck {worst:.3} m/s²");
    }
}
