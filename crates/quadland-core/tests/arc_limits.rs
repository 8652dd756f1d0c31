//! ARC limits: saturation and anti-windup, θ̂ bounds (projection), bad input, validation,
//! f32, and the small API (reset, set_adaptation).

mod arc_common;

use arc_common::{BangCoastBang, GroundEffect, Plant};
use proptest::prelude::*;
use quadland_core::{ArcConfig, ArcController};
use quadland_core::{InputError, Reference};

fn in_bounds(c: &ArcController<f64>) -> bool {
    let (lo, hi) = c.theta_bounds();
    c.theta_hat() >= lo && c.theta_hat() <= hi
}

/// An unreachable reference (50 m up, then 50 m down) drives the thrust into both limits
/// for seconds: u stays in [u_min, u_max], the adaptation is frozen while saturated and θ̂
/// never leaves its bounds.
#[test]
fn hard_saturation_freezes_adaptation_and_keeps_bounds() {
    let p = ArcConfig::<f64>::default();
    let mut ctl = ArcController::new(p).unwrap();
    let mut pl = Plant::over_ground(&p, 0.4, 0.5);
    let dt = 0.02;
    let (mut n_hi, mut n_lo) = (0, 0);
    for k in 0..1000 {
        let target = if k < 500 { 50.0 } else { -50.0 };
        let before = ctl.theta_hat();
        let out = ctl
            .step(dt, &Reference::hold(target), pl.z(), pl.v())
            .unwrap();
        assert!(out.u >= p.u_min && out.u <= p.u_max);
        assert!(in_bounds(&ctl));
        if out.saturated {
            assert_eq!(
                ctl.theta_hat(),
                before,
                "adaptation must be frozen while saturated"
            );
            if out.u == p.u_max {
                n_hi += 1;
            } else {
                assert_eq!(out.u, p.u_min);
                n_lo += 1;
            }
        }
        pl.advance(out.u, dt, 20);
    }
    assert!(
        n_hi > 100 && n_lo > 100,
        "both limits hit: {n_hi} high, {n_lo} low"
    );
}

/// A reference accelerating down faster than g (z̈_r = −20 m/s²) asks for negative thrust.
#[test]
fn downward_acceleration_beyond_g_saturates_low() {
    let mut ctl = ArcController::new(ArcConfig::<f64>::default()).unwrap();
    let r = Reference {
        z: 1.0,
        z_dot: 0.0,
        z_ddot: -20.0,
        phase: quadland_core::Phase::Coast,
    };
    let out = ctl.step(0.01, &r, 1.0, 0.0).unwrap();
    assert!(out.saturated && out.u == 0.0 && out.u_unsaturated < 0.0);
    assert_eq!(ctl.theta_hat(), 0.5);
}

/// A plant whose k_G (3) exceeds the controller's k_Gmax (2): the adaptation pushes θ̂
/// below θ_min and the projection (clamp) holds it exactly at θ_min.
#[test]
fn projection_holds_theta_at_its_bound() {
    let p = ArcConfig::<f64>::default();
    let mut ctl = ArcController::new(p).unwrap();
    let mut pl = Plant::new(&p, GroundEffect::Constant(3.0), -100.0, 1.0);
    let (lo, _) = ctl.theta_bounds();
    for _ in 0..2000 {
        let out = ctl
            .step(0.005, &Reference::hold(1.0), pl.z(), pl.v())
            .unwrap();
        assert!(in_bounds(&ctl));
        pl.advance(out.u, 0.005, 5);
    }
    assert_eq!(ctl.theta_hat(), lo);
}

/// The Fig. 4 landing with θ̂ starting at θ_min (outside what the plant needs high up):
/// bounds hold throughout a full landing including ground contact.
#[test]
fn bounds_hold_through_landing_from_theta_min() {
    let p = ArcConfig::<f64> {
        theta_hat_init: Some(0.25),
        ..ArcConfig::default()
    };
    let mut ctl = ArcController::new(p).unwrap();
    let mut pl = Plant::over_ground(&p, 0.4, 2.0);
    let prof = BangCoastBang::new(2.0, 0.0, 1.5, 0.8, 1.0);
    for k in 0..200 {
        let out = ctl
            .step(0.02, &prof.at(k as f64 * 0.02), pl.z(), pl.v())
            .unwrap();
        assert!(in_bounds(&ctl));
        pl.advance(out.u, 0.02, 20);
    }
    assert!(pl.z() < 0.01, "landed: z = {}", pl.z());
}

proptest! {
    // A fixed seed: a failure found once is found again by the same command.
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x51_7cc1_b727_220a), ..ProptestConfig::default() })]

    /// Random valid parameters and random (finite) input sequences: θ̂ within bounds, u
    /// within limits, every output finite, u_a = −φ̂·θ̂ and u = clamp(u_a + u_s1 + u_s2).
    #[test]
    fn random_inputs_keep_theta_and_u_in_bounds(
        mass in 0.05f64..20.0,
        k_g_max in 1.01f64..5.0,
        k1 in 0.1f64..20.0,
        k2 in 0.01f64..20.0,
        gamma in 0.001f64..100.0,
        epsilon in 0.001f64..10.0,
        twr in 1.05f64..5.0,
        init in 0.0f64..=1.0,
        steps in proptest::collection::vec(
            (1e-4f64..0.2, -100.0f64..100.0, -50.0f64..50.0, -50.0f64..50.0,
             -100.0f64..100.0, -50.0f64..50.0),
            1..60,
        ),
    ) {
        let lo = mass / k_g_max;
        let p = ArcConfig {
            mass, k_g_max, k1, k2, gamma, epsilon,
            u_min: 0.0,
            u_max: twr * mass * quadland_core::scalar::GRAVITY,
            theta_hat_init: Some(lo + init * (mass - lo)),
            adapt: true,
            mass_uncertainty: 0.0,
        };
        let mut ctl = ArcController::new(p).unwrap();
        let (tlo, thi) = ctl.theta_bounds();
        for (dt, zr, zr_dot, zr_ddot, z, z_dot) in steps {
            let r = Reference { z: zr, z_dot: zr_dot, z_ddot: zr_ddot, phase: quadland_core::Phase::Hold };
            let out = ctl.step(dt, &r, z, z_dot).unwrap();
            prop_assert!(ctl.theta_hat() >= tlo && ctl.theta_hat() <= thi);
            prop_assert!(out.theta_hat >= tlo && out.theta_hat <= thi);
            prop_assert!(out.u >= p.u_min && out.u <= p.u_max);
            prop_assert!(out.u.is_finite() && out.u_unsaturated.is_finite());
            prop_assert_eq!(out.u_a, -out.phi_hat * out.theta_hat);
            prop_assert_eq!(out.u_unsaturated, out.u_a + out.u_s1 + out.u_s2);
            prop_assert_eq!(out.saturated, out.u != out.u_unsaturated);
            // Eq. (11), second line, holds exactly; the first for any θ in the bounds.
            prop_assert!(out.w2 * out.u_s2 <= 0.0);
            for theta in [tlo, thi] {
                let lhs = out.w2 * (out.u_s2 - out.phi_hat * (out.theta_hat - theta));
                prop_assert!(lhs <= p.epsilon * (1.0 + 1e-9), "eq. 11: {} > {}", lhs, p.epsilon);
            }
        }
    }
}

/// Bad input: error, and the controller (θ̂, adaptation) unchanged.
#[test]
fn bad_inputs_are_refused_and_leave_state_unchanged() {
    let mut ctl = ArcController::new(ArcConfig::<f64>::default()).unwrap();
    // Move θ̂ away from its initial value first, so "unchanged" is not "reset".
    for _ in 0..50 {
        ctl.step(0.01, &Reference::hold(1.0), 1.05, 0.0).unwrap();
    }
    let before = ctl.clone();
    assert_ne!(before.theta_hat(), 0.5);
    let good = Reference::hold(1.0);
    let nan = f64::NAN;
    let cases: [(f64, Reference<f64>, f64, f64, InputError); 10] = [
        (0.0, good, 1.0, 0.0, InputError::NonPositiveDt),
        (-0.01, good, 1.0, 0.0, InputError::NonPositiveDt),
        (nan, good, 1.0, 0.0, InputError::NonPositiveDt),
        (f64::INFINITY, good, 1.0, 0.0, InputError::NonPositiveDt),
        (
            0.01,
            Reference { z: nan, ..good },
            1.0,
            0.0,
            InputError::NonFinite {
                name: "reference.z",
            },
        ),
        (
            0.01,
            Reference { z_dot: nan, ..good },
            1.0,
            0.0,
            InputError::NonFinite {
                name: "reference.z_dot",
            },
        ),
        (
            0.01,
            Reference {
                z_ddot: f64::INFINITY,
                ..good
            },
            1.0,
            0.0,
            InputError::NonFinite {
                name: "reference.z_ddot",
            },
        ),
        (
            0.01,
            good,
            nan,
            0.0,
            InputError::NonFinite { name: "z_hat" },
        ),
        (
            0.01,
            good,
            f64::NEG_INFINITY,
            0.0,
            InputError::NonFinite { name: "z_hat" },
        ),
        (
            0.01,
            good,
            1.0,
            nan,
            InputError::NonFinite { name: "z_hat_dot" },
        ),
    ];
    for (dt, r, z, zd, expected) in cases {
        assert_eq!(ctl.step(dt, &r, z, zd), Err(expected));
        assert_eq!(ctl, before);
    }
    // Inputs so large that the command overflows: refused, state unchanged.
    let huge = Reference {
        z: -1e300,
        z_dot: 0.0,
        z_ddot: 1e300,
        phase: quadland_core::Phase::Hold,
    };
    assert!(matches!(
        ctl.step(0.01, &huge, 1e300, 1e300),
        Err(InputError::NonFinite { .. })
    ));
    assert_eq!(ctl, before);
    // Display is readable.
    assert_eq!(
        InputError::NonFinite { name: "z_hat" }.to_string(),
        "`z_hat` must be finite (got NaN or Inf)"
    );
}

/// validate() names the field and the bound; new() refuses what validate() refuses.
#[test]
fn validation_names_field_and_bound() {
    let d = ArcConfig::<f64>::default();
    assert_eq!(d.validate(), Ok(()));
    let cases: [(ArcConfig<f64>, &str); 13] = [
        (ArcConfig { mass: 0.0, ..d }, "mass"),
        (
            ArcConfig {
                mass: f64::NAN,
                ..d
            },
            "mass",
        ),
        (ArcConfig { k_g_max: 1.0, ..d }, "k_g_max"),
        (
            ArcConfig {
                k_g_max: f64::INFINITY,
                ..d
            },
            "k_g_max",
        ),
        (ArcConfig { k1: -1.0, ..d }, "k1"),
        (ArcConfig { k2: 0.0, ..d }, "k2"),
        (ArcConfig { gamma: 0.0, ..d }, "gamma"),
        (ArcConfig { epsilon: 0.0, ..d }, "epsilon"),
        (ArcConfig { u_min: -0.1, ..d }, "u_min"),
        (ArcConfig { u_max: 4.0, ..d }, "u_max"), // < m·g = 4.905 N
        (
            ArcConfig {
                u_min: 8.0,
                u_max: 7.0,
                ..d
            },
            "u_max",
        ),
        (
            ArcConfig {
                theta_hat_init: Some(0.6),
                ..d
            },
            "theta_hat_init",
        ),
        (
            ArcConfig {
                theta_hat_init: Some(0.2),
                ..d
            },
            "theta_hat_init",
        ),
    ];
    for (p, field) in cases {
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(!e.bound.is_empty());
        let e2 = ArcController::new(p).unwrap_err();
        assert_eq!((e2.field, e2.bound), (e.field, e.bound));
    }
    let e = ArcConfig { u_max: 4.0, ..d }.validate().unwrap_err();
    assert!(e.to_string().contains("mass * g"), "{e}");
}

/// The defaults: θ bounds [m/k_Gmax, m], θ̂(0) = m, adaptation on.
#[test]
fn defaults_and_small_api() {
    let p = ArcConfig::<f64>::default();
    let mut ctl = ArcController::new(p).unwrap();
    assert_eq!(ctl.theta_bounds(), (0.25, 0.5));
    assert_eq!(ctl.theta_hat(), 0.5);
    assert_eq!(ctl.params(), &p);
    assert!(ctl.adaptation());
    for _ in 0..20 {
        ctl.step(0.01, &Reference::hold(1.0), 1.1, 0.0).unwrap();
    }
    let adapted = ctl.theta_hat();
    assert_ne!(adapted, 0.5);
    ctl.set_adaptation(false);
    for _ in 0..20 {
        ctl.step(0.01, &Reference::hold(1.0), 1.1, 0.0).unwrap();
    }
    assert_eq!(ctl.theta_hat(), adapted);
    ctl.reset();
    assert_eq!(ctl.theta_hat(), 0.5);
    assert!(ctl.adaptation());
    // Hover at the reference with θ̂ = m: u = m·g exactly, no feedback.
    let out = ctl.step(0.01, &Reference::hold(1.0), 1.0, 0.0).unwrap();
    assert!((out.u - 0.5 * 9.81).abs() < 1e-12 && out.u_s1 == 0.0 && out.u_s2 == 0.0);
}

/// f32 controller (firmware scalar) on the f64 plant: the Fig. 4 landing through ground
/// effect at 50 Hz lands and adapts θ̂ towards θ_min; its error matches the f64 run.
#[test]
fn f32_controller_lands_and_matches_f64() {
    let run = |use_f32: bool| -> (f64, f64) {
        let p64 = ArcConfig::<f64>::default();
        let mut c64 = ArcController::new(p64).unwrap();
        let mut c32 = ArcController::new(ArcConfig::<f32>::default()).unwrap();
        let mut pl = Plant::over_ground(&p64, 0.4, 2.0);
        let prof = BangCoastBang::new(2.0, 0.0, 1.5, 0.8, 1.0);
        let mut max_err: f64 = 0.0;
        for k in 0..200 {
            let r = prof.at(k as f64 * 0.02);
            let u = if use_f32 {
                let r32 = Reference {
                    z: r.z as f32,
                    z_dot: r.z_dot as f32,
                    z_ddot: r.z_ddot as f32,
                    phase: r.phase,
                };
                let (lo, hi) = c32.theta_bounds();
                let out = c32
                    .step(0.02f32, &r32, pl.z() as f32, pl.v() as f32)
                    .unwrap();
                assert!(c32.theta_hat() >= lo && c32.theta_hat() <= hi);
                out.u as f64
            } else {
                c64.step(0.02, &r, pl.z(), pl.v()).unwrap().u
            };
            max_err = max_err.max((pl.z() - r.z).abs());
            pl.advance(u, 0.02, 20);
        }
        let th = if use_f32 {
            c32.theta_hat() as f64
        } else {
            c64.theta_hat()
        };
        (max_err, th)
    };
    let (e64, th64) = run(false);
    let (e32, th32) = run(true);
    eprintln!("f64: max |w1| {e64:.5} theta {th64:.5}; f32: max |w1| {e32:.5} theta {th32:.5}");
    assert!((e32 - e64).abs() < 1e-4, "f32 {e32} vs f64 {e64}");
    assert!((th32 - th64).abs() < 1e-4);
    assert!(th32 < 0.3, "adapted towards θ_min = 0.25");
}
