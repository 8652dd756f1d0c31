//! The trigger's look-ahead check (`LandingWindow`): a correct deck model passes, a model
//! with a 20 % wrong frequency fails the horizon-ahead residual test, a deck predicted to
//! move fast at the planned touchdown is refused, and bad input is a typed error that
//! changes nothing.
//!
//! The "estimator" here is synthetic and known exactly: the truth deck is
//! z_d = A·sin(ωt + φ0); the estimate is the truth's (s, c, ω) with white errors drawn at
//! the σ it states (a correct model), or a model locked on ω' = 1.2·ω that matches the
//! deck's current height and speed (what a filter on a wrong frequency outputs). The
//! observation is the range measurement y = z − z_d + noise, corrected by the vehicle
//! estimate (`DeckObservation::from_measurement`).

use quadland_core::{
    DeckObservation, DeckPrediction, GeneratorConfig, LandingWindow, LandingWindowConfig,
    LandingWindowError, PlatformState, WindowRefusal, chi_square_quantile,
};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::{PI, TAU};

const A: f64 = 0.1;
const F_HZ: f64 = 0.3;
const PHI0: f64 = 0.4;
/// The vehicle hovers here, m.
const Z: f64 = 3.0;
/// Range noise σ, m.
const SIGMA_Y: f64 = 0.005;
/// The σ the synthetic estimate states.
const SIGMA_A: f64 = 0.003;
const SIGMA_PHI: f64 = 0.02;
const SIGMA_W: f64 = 0.005;

fn omega() -> f64 {
    TAU * F_HZ
}

fn truth(t: f64) -> PlatformState<f64> {
    let th = omega() * t + PHI0;
    PlatformState::new(A * th.sin(), A * th.cos(), omega())
}

/// σ of the vehicle's height estimate, m.
const SIGMA_Z: f64 = 0.002;

/// The prediction input with the given platform and the stated σ (what
/// `DeckPrediction::from(&MotionEstimate)` gives; built directly so the test does not
/// depend on the estimator's state layout).
fn prediction(platform: PlatformState<f64>) -> DeckPrediction<f64> {
    DeckPrediction {
        platform,
        sigma_amplitude: SIGMA_A,
        sigma_phase: SIGMA_PHI,
        sigma_omega: SIGMA_W,
    }
}

/// The measured relative distance y corrected by the vehicle estimate ẑ = Z (what
/// `DeckObservation::from_measurement` gives): z_d = ẑ − y, σ² = σ_z² + σ_y².
fn measured(y: f64) -> DeckObservation<f64> {
    DeckObservation {
        zd: Z - y,
        sigma: (SIGMA_Z * SIGMA_Z + SIGMA_Y * SIGMA_Y).sqrt(),
    }
}

#[derive(Clone, Copy)]
enum Model {
    /// (A, φ, ω) with white errors at the stated σ.
    Correct,
    /// ω' = (1 + err)·ω, matching the deck's height and speed now.
    WrongFrequency(f64),
}

/// Runs the check for `seconds` at step `dt`; returns it.
fn observe(model: Model, seconds: f64, dt: f64, seed: u64) -> LandingWindow<f64> {
    let mut w = LandingWindow::new(LandingWindowConfig::default()).unwrap();
    let mut rng = StdRng::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let steps = (seconds / dt).round() as usize;
    for k in 1..=steps {
        let t = k as f64 * dt;
        let p = truth(t);
        let platform = match model {
            Model::Correct => {
                let a = A + SIGMA_A * unit.sample(&mut rng);
                let th = p.phase() + SIGMA_PHI * unit.sample(&mut rng);
                let om = omega() + SIGMA_W * unit.sample(&mut rng);
                PlatformState::new(a * th.sin(), a * th.cos(), om)
            }
            Model::WrongFrequency(err) => {
                let om = omega() * (1.0 + err);
                PlatformState::new(p.zd(), p.zd_dot() / om, om)
            }
        };
        let y = Z - p.zd() + SIGMA_Y * unit.sample(&mut rng);
        w.update(dt, &prediction(platform), Some(&measured(y)))
            .unwrap();
    }
    w
}

fn limits() -> GeneratorConfig<f64> {
    GeneratorConfig::new(2.0, -4.0, 4.0)
}

/// A planned duration (near `about`) that puts the deck at phase `psi` at touchdown.
fn duration_to_phase(deck: &PlatformState<f64>, psi: f64, about: f64) -> f64 {
    let w = deck.omega;
    let mut d = (psi - deck.phase()).rem_euclid(TAU) / w;
    while d < about {
        d += TAU / w;
    }
    d
}

#[test]
fn chi_square_quantile_matches_tables() {
    // Tabulated χ² quantiles; Wilson–Hilferty with the A&S normal quantile is within 1 %
    // for k ≥ 5 (its documented accuracy).
    for (k, alpha, table) in [
        (20, 0.01, 37.566),
        (10, 0.05, 18.307),
        (30, 0.001, 59.703),
        (5, 0.01, 15.086),
    ] {
        let q: f64 = chi_square_quantile(k, alpha);
        assert!(
            (q / table - 1.0).abs() < 0.01,
            "k {k} α {alpha}: {q} vs {table}"
        );
    }
}

#[test]
fn correct_model_passes() {
    let w = observe(Model::Correct, 12.0, 0.01, 1);
    // At the deck's calm moment (ż_d = 0 at touchdown, ψ = π/2) about 2.5 s ahead.
    let deck = truth(12.0);
    let d = duration_to_phase(&deck, PI / 2.0, 2.5);
    let v = w.assess(&deck, &limits(), d).unwrap();
    assert_eq!(v.refusal, None, "{v:?}");
    assert!(v.allows());
    assert_eq!(v.residuals, 20);
    // ε̄ is a mean of χ²(1) terms of the stated σ, and the stated σ include σ_tol = 1 cm
    // above the 5 mm range noise: well under the χ²_20(0.99)/20 ≈ 1.88 threshold.
    let s = v.statistic.unwrap();
    assert!(s <= v.threshold, "{s} > {}", v.threshold);
}

#[test]
fn wrong_frequency_fails_the_residual_test() {
    // ω' = 1.2·ω: after H = 3 s the predicted phase is off by 0.2·ω·H ≈ 1.1 rad, a
    // residual of order A = 0.1 m against σ_r ≈ 1.2 cm: ε̄ of order 50.
    for err in [0.2, -0.2] {
        let w = observe(Model::WrongFrequency(err), 12.0, 0.01, 2);
        let deck = truth(12.0);
        let d = duration_to_phase(&deck, PI / 2.0, 2.5);
        let v = w.assess(&deck, &limits(), d).unwrap();
        assert_eq!(
            v.refusal,
            Some(WindowRefusal::PredictionInconsistent),
            "err {err}: {v:?}"
        );
        assert!(v.statistic.unwrap() > 10.0 * v.threshold, "{v:?}");
    }
}

#[test]
fn deck_moving_fast_at_planned_touchdown_is_refused() {
    let w = observe(Model::Correct, 12.0, 0.01, 3);
    let deck = truth(12.0);
    // Touchdown at ψ = 0: ż_d = A·ω ≈ 0.19 m/s > quiescent_speed 0.15 m/s.
    let d = duration_to_phase(&deck, 0.0, 2.5);
    let v = w.assess(&deck, &limits(), d).unwrap();
    assert_eq!(v.refusal, Some(WindowRefusal::DeckNotQuiescent), "{v:?}");
    assert!((v.touchdown_deck_speed - A * omega()).abs() < 1e-9);
    // The envelope: with v_max = 0.3 m/s, A·ω ≈ 0.19 > ½·v_max over any landing longer
    // than half a period; with a_max = 0.6, A·ω² ≈ 0.36 > ½·a_max.
    let slow = GeneratorConfig::new(0.3, -4.0, 4.0);
    let v = w.assess(&deck, &slow, 2.0).unwrap();
    assert_eq!(v.refusal, Some(WindowRefusal::DeckTooFast), "{v:?}");
    assert!((v.max_deck_speed - A * omega()).abs() < 1e-12);
    let soft = GeneratorConfig::new(2.0, -4.0, 0.6);
    let v = w.assess(&deck, &soft, 2.0).unwrap();
    assert_eq!(
        v.refusal,
        Some(WindowRefusal::DeckAccelerationTooHigh),
        "{v:?}"
    );
    assert!((v.max_deck_accel - A * omega() * omega()).abs() < 1e-12);
    // Over a short landing that stays near the crest (ψ from π/2 − 0.1 to π/2 + 0.1) the
    // deck speed is at most A·ω·sin(0.1): the exact interval maximum, not the peak.
    let at = |psi: f64| PlatformState::new(A * psi.sin(), A * psi.cos(), omega());
    let v = w
        .assess(&at(PI / 2.0 - 0.1), &limits(), 0.2 / omega())
        .unwrap();
    assert!(
        (v.max_deck_speed - A * omega() * 0.1f64.sin()).abs() < 1e-12,
        "{v:?}"
    );
}

#[test]
fn observation_time_and_window_are_required() {
    // Before H + N·Δ = 5 s no window is full; before one deck period (3.3 s) and
    // min_observation (5 s) the observation is too short.
    let w = observe(Model::Correct, 4.0, 0.01, 4);
    let deck = truth(4.0);
    let v = w.assess(&deck, &limits(), 2.5).unwrap();
    assert_eq!(v.refusal, Some(WindowRefusal::ObservingTooShort));
    assert!((v.required_observation - 5.0).abs() < 1e-12);
    // A slow deck (12 s period) needs a whole period.
    let slow = PlatformState::new(0.0, 0.1, TAU / 12.0);
    let v = w.assess(&slow, &limits(), 2.5).unwrap();
    assert!((v.required_observation - 12.0).abs() < 1e-9, "{v:?}");
    // With min_observation 0 and no period requirement, the window is what is missing.
    let cfg = LandingWindowConfig {
        min_observation: 0.0,
        min_periods: 0.0,
        ..LandingWindowConfig::default()
    };
    let mut w = LandingWindow::new(cfg).unwrap();
    let obs = measured(Z - truth(0.0).zd());
    let still = prediction(PlatformState::new(truth(0.0).zd(), 0.0, 0.0));
    for _ in 0..350 {
        w.update(0.01, &still, Some(&obs)).unwrap();
    }
    // 3.5 s: predictions from 0.01..0.5 s have matured (one per 0.1 s: 5 of them).
    let v = w.assess(&truth(0.0), &limits(), 2.5).unwrap();
    assert_eq!(v.refusal, Some(WindowRefusal::PredictionWindowNotFull));
    assert_eq!(v.residuals, 5);
}

#[test]
fn prediction_rate_does_not_depend_on_the_control_rate() {
    // One prediction per Δ = 0.1 s at any dt ≤ Δ (stored at the first step at or after
    // 0, 0.1, …, 2.0 s): 21 in flight after 2.05 s, whatever the rate.
    for dt in [0.02, 0.01, 0.005, 0.002] {
        let w = observe(Model::Correct, 2.05, dt, 5);
        assert_eq!(w.pending(), 21, "dt {dt}");
        assert_eq!(w.residual_count(), 0);
    }
}

#[test]
fn bad_input_is_a_typed_error_and_changes_nothing() {
    let mut w = observe(Model::Correct, 6.0, 0.01, 6);
    let before = w;
    let deck = prediction(truth(6.0));
    let obs = measured(Z - truth(6.0).zd());
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            w.update(dt, &deck, Some(&obs)),
            Err(LandingWindowError::Input(_))
        ));
    }
    let nan_deck = DeckPrediction {
        platform: PlatformState::new(f64::NAN, 0.0, 1.0),
        ..deck
    };
    assert!(matches!(
        w.update(0.01, &nan_deck, Some(&obs)),
        Err(LandingWindowError::Input(_))
    ));
    let neg = DeckPrediction {
        sigma_omega: -1.0,
        ..deck
    };
    assert_eq!(
        w.update(0.01, &neg, Some(&obs)),
        Err(LandingWindowError::Negative {
            name: "deck.sigma_omega"
        })
    );
    let bad_obs = DeckObservation {
        zd: f64::INFINITY,
        sigma: 0.01,
    };
    assert!(matches!(
        w.update(0.01, &deck, Some(&bad_obs)),
        Err(LandingWindowError::Input(_))
    ));
    assert_eq!(w, before);
    let p = truth(6.0);
    assert!(matches!(
        w.assess(&p, &limits(), f64::NAN),
        Err(LandingWindowError::Input(_))
    ));
    assert_eq!(
        w.assess(&p, &limits(), -1.0),
        Err(LandingWindowError::Negative {
            name: "planned_duration"
        })
    );
    let bad_limits = GeneratorConfig::new(-1.0, -4.0, 4.0);
    assert!(matches!(
        w.assess(&p, &bad_limits, 2.0),
        Err(LandingWindowError::Limits(e)) if e.field == "v_max"
    ));
    assert_eq!(w, before);
    // And a valid step still works after the errors.
    w.update(0.01, &deck, Some(&obs)).unwrap();
}

#[test]
fn config_validation_names_the_field() {
    let d = LandingWindowConfig::<f64>::default();
    assert_eq!(d.validate(), Ok(()));
    let cases: [(&str, LandingWindowConfig<f64>); 12] = [
        (
            "sample_period",
            LandingWindowConfig {
                sample_period: 0.0,
                ..d
            },
        ),
        (
            "horizon",
            LandingWindowConfig {
                horizon: f64::NAN,
                ..d
            },
        ),
        ("horizon", LandingWindowConfig { horizon: 3.1, ..d }),
        ("window", LandingWindowConfig { window: 0, ..d }),
        ("window", LandingWindowConfig { window: 33, ..d }),
        (
            "false_refusal_probability",
            LandingWindowConfig {
                false_refusal_probability: 0.5,
                ..d
            },
        ),
        (
            "tolerated_error",
            LandingWindowConfig {
                tolerated_error: 0.0,
                ..d
            },
        ),
        (
            "min_observation",
            LandingWindowConfig {
                min_observation: -1.0,
                ..d
            },
        ),
        (
            "min_periods",
            LandingWindowConfig {
                min_periods: f64::INFINITY,
                ..d
            },
        ),
        (
            "max_speed_fraction",
            LandingWindowConfig {
                max_speed_fraction: 1.5,
                ..d
            },
        ),
        (
            "max_accel_fraction",
            LandingWindowConfig {
                max_accel_fraction: 0.0,
                ..d
            },
        ),
        (
            "quiescent_speed",
            LandingWindowConfig {
                quiescent_speed: -0.1,
                ..d
            },
        ),
    ];
    for (field, c) in cases {
        let e = c.validate().expect_err(field);
        assert_eq!(e.field, field);
        assert!(LandingWindow::new(c).is_err());
    }
}

#[test]
fn works_in_f32() {
    let mut w = LandingWindow::<f32>::new(LandingWindowConfig::default()).unwrap();
    let dt = 0.01f32;
    for k in 1..=1200 {
        let t = k as f32 * dt;
        let th = omega() as f32 * t + PHI0 as f32;
        let p = PlatformState::new(0.1 * th.sin(), 0.1 * th.cos(), omega() as f32);
        let deck = DeckPrediction {
            platform: p,
            sigma_amplitude: 0.003,
            sigma_phase: 0.02,
            sigma_omega: 0.005,
        };
        let obs = DeckObservation {
            zd: p.zd(),
            sigma: 0.005,
        };
        w.update(dt, &deck, Some(&obs)).unwrap();
    }
    let th = omega() as f32 * 12.0 + PHI0 as f32;
    let deck = PlatformState::new(0.1 * th.sin(), 0.1 * th.cos(), omega() as f32);
    let lim = GeneratorConfig::new(2.0f32, -4.0, 4.0);
    let psi = std::f32::consts::FRAC_PI_2;
    let d = (psi - deck.phase()).rem_euclid(std::f32::consts::TAU) / deck.omega + 2.0 * 3.3333;
    let v = w.assess(&deck, &lim, d).unwrap();
    assert_eq!(v.refusal, None, "{v:?}");
}

#[test]
fn reset_forgets_everything() {
    let mut w = observe(Model::WrongFrequency(0.2), 12.0, 0.01, 7);
    assert!(w.residual_count() > 0 && w.pending() > 0);
    w.reset();
    assert_eq!(
        w,
        LandingWindow::new(LandingWindowConfig::default()).unwrap()
    );
    assert_eq!(w.statistic(), None);
}
