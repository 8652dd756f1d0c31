//! Direct tests of the supervisor's parts (issue 16): every `LanderConfig::validate` rule
//! rejected with its field named and the defaults accepted; the §VI-D trigger
//! (`ConsistencyMonitor`) and the NIS monitor against hand-computed cases.

use quadland::core::scalar::lit;
use quadland::core::{
    ConsistencyMonitor, Lander, LanderConfig, LanderError, NIS_MEAN_THRESHOLD_999, NIS_WINDOW,
    NisMonitor, NotConsistent, Real, TriggerConfig,
};

fn rejects<T: Real>(field: &str, edit: impl Fn(&mut LanderConfig<T>)) {
    let mut c = LanderConfig::<T>::default();
    edit(&mut c);
    match c.validate() {
        Err(e) => assert_eq!(e.field, field, "{e}"),
        Ok(()) => panic!("{field}: accepted"),
    }
    // The Lander refuses it the same way.
    match Lander::new(c) {
        Err(LanderError::Config(e)) => assert_eq!(e.field, field),
        Err(e) => panic!("{field}: {e}"),
        Ok(_) => panic!("{field}: Lander accepted"),
    }
}

fn every_rule<T: Real>() {
    LanderConfig::<T>::default().validate().unwrap();
    assert!(Lander::new(LanderConfig::<T>::default()).is_ok());
    let nan: T = lit(f64::NAN);
    rejects::<T>("estimator.range_sigma", |c| {
        c.estimator.range_sigma = T::zero()
    });
    rejects::<T>("estimator.gate", |c| c.estimator.gate = Some(-T::one()));
    rejects::<T>("estimator.deck_jerk_factor", |c| {
        c.estimator.deck_jerk_factor = T::zero()
    });
    rejects::<T>("estimator.deck_jerk_factor", |c| {
        c.estimator.deck_jerk_factor = lit(f64::NAN)
    });
    rejects::<T>("trigger.window", |c| c.trigger.window = -T::one());
    rejects::<T>("trigger.z_band", |c| c.trigger.z_band = nan);
    rejects::<T>("trigger.sigma_sc_max", |c| {
        c.trigger.sigma_sc_max = -T::one()
    });
    rejects::<T>("trigger.sigma_omega_max", |c| {
        c.trigger.sigma_omega_max = T::zero()
    });
    rejects::<T>("trigger.horizon", |c| {
        c.trigger.horizon = lit(f64::INFINITY)
    });
    rejects::<T>("init_window", |c| c.init_window = lit(0.5));
    rejects::<T>("init_window", |c| c.init_window = lit(61.0)); // > HOVER_INIT_MAX_WINDOW = 60 s
    rejects::<T>("hover_bandwidth", |c| c.hover_bandwidth = T::zero());
    rejects::<T>("hover_max_bias", |c| c.hover_max_bias = T::zero());
    rejects::<T>("nis_abort_threshold", |c| c.nis_abort_threshold = T::one());
    rejects::<T>("measurement_timeout", |c| c.measurement_timeout = T::zero());
    rejects::<T>("flare_height", |c| c.flare_height = -T::one());
    rejects::<T>("flare_speed", |c| c.flare_speed = T::zero());
    rejects::<T>("flare_speed", |c| c.flare_speed = lit(3.0)); // > v_max
    rejects::<T>("contact_distance", |c| c.contact_distance = -T::one());
    rejects::<T>("contact_speed", |c| c.contact_speed = T::zero());
    rejects::<T>("contact_time", |c| c.contact_time = nan);
    rejects::<T>("deck_guard_height", |c| c.deck_guard_height = -T::one());
    rejects::<T>("infeasible_persist", |c| c.infeasible_persist = nan);
    rejects::<T>("clearance_floor", |c| c.clearance_floor = T::zero());
    rejects::<T>("clearance_floor", |c| c.clearance_floor = c.safe_height);
    rejects::<T>("watchdog_lead", |c| c.watchdog_lead = -T::one());
    rejects::<T>("touchdown_ramp", |c| c.touchdown_ramp = T::zero());
    rejects::<T>("idle_thrust", |c| c.idle_thrust = -T::one());
    rejects::<T>("idle_thrust", |c| c.idle_thrust = c.arc.u_max + T::one());
    rejects::<T>("safe_height", |c| c.safe_height = T::zero());
    rejects::<T>("climb_speed", |c| c.climb_speed = T::zero());
    rejects::<T>("climb_accel", |c| c.climb_accel = T::zero());
    rejects::<T>("climb_accel", |c| c.climb_accel = lit(10.0)); // >= g
    rejects::<T>("max_attempts", |c| c.max_attempts = 0);
    // Nested configurations are named by their own validate.
    rejects::<T>("v_max", |c| c.limits.v_max = T::zero());
    rejects::<T>("mass", |c| c.arc.mass = T::zero());
    rejects::<T>("tolerated_error", |c| c.window.tolerated_error = T::zero());
    rejects::<T>("horizon", |c| c.window.horizon = lit(100.0)); // > ring capacity
}

#[test]
fn every_validate_rule_names_its_field_f64() {
    every_rule::<f64>();
}

#[test]
fn every_validate_rule_names_its_field_f32() {
    every_rule::<f32>();
}

fn trigger() -> TriggerConfig<f64> {
    LanderConfig::<f64>::default().trigger
}

/// ẑ inside the band for the whole window, σ's below their thresholds: consistent exactly
/// once `window` seconds have passed since the anchor (the first sample anchors, elapsed 0).
#[test]
fn trigger_passes_after_the_window() {
    let th = trigger();
    let mut m = ConsistencyMonitor::new();
    let dt = 0.01;
    let n = (th.window / dt).round() as usize;
    for k in 0..n {
        let r = m.update(
            &th,
            dt,
            3.0 + 0.04 * (k as f64 * 0.1).sin(),
            0.01,
            0.01,
            0.01,
            0.1,
        );
        assert_eq!(r, Err(NotConsistent::HeightVarying), "step {k}");
    }
    assert_eq!(m.update(&th, dt, 3.0, 0.01, 0.01, 0.01, 0.1), Ok(()));
}

/// Leaving the band restarts the window from the new anchor.
#[test]
fn trigger_restarts_when_z_leaves_the_band() {
    let th = trigger();
    let mut m = ConsistencyMonitor::new();
    for _ in 0..200 {
        let _ = m.update(&th, 0.01, 3.0, 0.01, 0.01, 0.01, 0.1);
    }
    assert_eq!(m.update(&th, 0.01, 3.0, 0.01, 0.01, 0.01, 0.1), Ok(()));
    let r = m.update(&th, 0.01, 3.0 + th.z_band * 1.01, 0.01, 0.01, 0.01, 0.1);
    assert_eq!(r, Err(NotConsistent::HeightVarying));
    assert_eq!(m.elapsed(), 0.0);
}

/// σ thresholds, with the frequency exemption for a nearly still platform:
/// σ_ω may exceed its bound when A·σ_ω·horizon ≤ sigma_sc_max.
#[test]
fn trigger_sigma_rules() {
    let th = trigger();
    let settled = |m: &mut ConsistencyMonitor<f64>| {
        for _ in 0..200 {
            let _ = m.update(&th, 0.01, 3.0, 0.0, 0.0, 0.0, 0.0);
        }
    };
    let mut m = ConsistencyMonitor::new();
    settled(&mut m);
    let big = th.sigma_sc_max * 1.5;
    assert_eq!(
        m.update(&th, 0.01, 3.0, big, 0.0, 0.0, 0.1),
        Err(NotConsistent::PlatformUncertain)
    );
    assert_eq!(
        m.update(&th, 0.01, 3.0, 0.0, big, 0.0, 0.1),
        Err(NotConsistent::PlatformUncertain)
    );
    let sw = th.sigma_omega_max * 2.0;
    // A = 0.1 m: A·σ_ω·horizon = 0.1·0.1·3 = 0.03 > 0.02: uncertain.
    assert_eq!(
        m.update(&th, 0.01, 3.0, 0.0, 0.0, sw, 0.1),
        Err(NotConsistent::FrequencyUncertain)
    );
    // A = 0.05 m: 0.05·0.1·3 = 0.015 ≤ 0.02: exempt.
    assert_eq!(m.update(&th, 0.01, 3.0, 0.0, 0.0, sw, 0.05), Ok(()));
    // A NaN σ is never consistent.
    assert!(m.update(&th, 0.01, 3.0, f64::NAN, 0.0, 0.0, 0.1).is_err());
    assert!(m.update(&th, 0.01, 3.0, 0.0, 0.0, f64::NAN, 0.1).is_err());
}

/// The NIS monitor: the mean over exactly the last NIS_WINDOW values, non-finite and
/// negative values ignored, `exceeds` only when full.
#[test]
fn nis_monitor_window_mean() {
    let mut m = NisMonitor::<f64>::new();
    assert_eq!(m.mean(), 0.0);
    for k in 0..NIS_WINDOW - 1 {
        m.push(100.0);
        assert!(!m.is_full(), "{k}");
        assert!(!m.exceeds(1.0));
    }
    m.push(f64::NAN);
    m.push(f64::INFINITY);
    m.push(-1.0);
    assert!(!m.is_full());
    m.push(100.0);
    assert!(m.is_full());
    assert_eq!(m.mean(), 100.0);
    assert!(m.exceeds(NIS_MEAN_THRESHOLD_999));
    // Slide: NIS_WINDOW ones replace every 100.
    for _ in 0..NIS_WINDOW - 1 {
        m.push(1.0);
    }
    assert!((m.mean() - (100.0 + (NIS_WINDOW - 1) as f64) / NIS_WINDOW as f64).abs() < 1e-12);
    m.push(1.0);
    assert_eq!(m.mean(), 1.0);
    assert!(!m.exceeds(NIS_MEAN_THRESHOLD_999));
    m.clear();
    assert!(!m.is_full());
    assert_eq!(m.mean(), 0.0);
}

/// The default threshold is the 99.9 % quantile of χ²(32)/32 (62.49/32): check it against
/// a Wilson–Hilferty approximation of the quantile (accurate to < 0.5 % at 32 dof).
#[test]
fn nis_threshold_is_the_chi2_quantile() {
    let k = NIS_WINDOW as f64;
    let z999 = 3.090_232;
    let q = k * (1.0 - 2.0 / (9.0 * k) + z999 * (2.0 / (9.0 * k)).sqrt()).powi(3);
    assert!(
        (q / k - NIS_MEAN_THRESHOLD_999).abs() / NIS_MEAN_THRESHOLD_999 < 0.005,
        "{}",
        q / k
    );
}
