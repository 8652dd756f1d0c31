//! Configuration, input and feasibility errors, state-unchanged guarantees, the life cycle
//! (start/step/landed/reset) and the Ω3 behaviour under a changing platform estimate.

use quadland_core::{
    GeneratorConfig, GeneratorError, InfeasibleReason, TrajectoryGenerator, plan_landing,
};
use quadland_core::{InputError, Phase, PlatformState};

fn limits() -> GeneratorConfig<f64> {
    GeneratorConfig::new(1.0, -2.0, 3.0)
}

fn infeasible(reason: InfeasibleReason) -> GeneratorError {
    GeneratorError::Infeasible { reason }
}

#[test]
fn validate_names_the_field() {
    let bad = [
        (
            GeneratorConfig {
                v_max: 0.0,
                ..limits()
            },
            "v_max",
        ),
        (
            GeneratorConfig {
                v_max: f64::NAN,
                ..limits()
            },
            "v_max",
        ),
        (
            GeneratorConfig {
                a_min: 0.0,
                ..limits()
            },
            "a_min",
        ),
        (
            GeneratorConfig {
                a_min: -9.81,
                ..limits()
            },
            "a_min",
        ),
        (
            GeneratorConfig {
                a_min: -20.0,
                ..limits()
            },
            "a_min",
        ),
        (
            GeneratorConfig {
                a_max: -1.0,
                ..limits()
            },
            "a_max",
        ),
        (
            GeneratorConfig {
                a_max: f64::INFINITY,
                ..limits()
            },
            "a_max",
        ),
        (
            GeneratorConfig {
                accel_margin: 0.9,
                ..limits()
            },
            "accel_margin",
        ),
        (
            GeneratorConfig {
                touchdown_tolerance: -1e-3,
                ..limits()
            },
            "touchdown_tolerance",
        ),
        (
            GeneratorConfig {
                max_touchdown_speed: f64::NAN,
                ..limits()
            },
            "max_touchdown_speed",
        ),
    ];
    for (l, field) in bad {
        let e = l.validate().expect_err(field);
        assert_eq!(e.field, field);
        assert!(TrajectoryGenerator::new(l).is_err());
    }
    assert!(limits().validate().is_ok());
    assert_eq!(limits().accel_margin, 1.2);
}

#[test]
fn inputs_and_lifecycle() {
    let mut g = TrajectoryGenerator::new(limits()).unwrap();
    let p = PlatformState::new(0.1, 0.0, 1.0);
    assert!(!g.is_active());
    assert_eq!(g.step(0.01, &p), Err(GeneratorError::NotActive));
    assert_eq!(g.plan(&p), Err(GeneratorError::NotActive));
    assert_eq!(
        g.start(f64::NAN, 0.0, &p),
        Err(GeneratorError::Input(InputError::NonFinite {
            name: "z_hat"
        }))
    );
    let r = g.start(3.0, 0.0, &p).unwrap();
    assert_eq!(
        (r.z, r.z_dot, r.z_ddot, r.phase),
        (3.0, 0.0, -2.0, Phase::Accelerate)
    );
    let before = g;
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert_eq!(
            g.step(dt, &p),
            Err(GeneratorError::Input(InputError::NonPositiveDt))
        );
    }
    let nan_p = PlatformState::new(f64::NAN, 0.0, 1.0);
    assert!(matches!(
        g.step(0.01, &nan_p),
        Err(GeneratorError::Input(_))
    ));
    assert_eq!(g, before, "state unchanged after bad input");
    let mut landed_at = None;
    for k in 1..2000 {
        let pk = p.advanced((k - 1) as f64 * 0.01);
        let r = g.step(0.01, &pk).unwrap();
        if g.landed() {
            assert_eq!(r.phase, Phase::Landed);
            landed_at = Some(k);
            break;
        }
    }
    let k = landed_at.expect("lands");
    let td = g.touchdown().unwrap();
    assert!(td.time > (k - 1) as f64 * 0.01 && td.time <= k as f64 * 0.01 + 1e-12);
    assert_eq!(g.plan(&p).unwrap().touchdown, 0.0);
    g.reset();
    assert!(!g.is_active() && !g.landed() && g.touchdown().is_none());
}

#[test]
fn infeasible_estimates_are_typed_and_leave_state_unchanged() {
    let l = limits();
    let mut g = TrajectoryGenerator::new(l).unwrap();
    // a_max = 3 <= 1.2 * A w^2: A = 1, w = 1.7 -> 2.89 * 1.2 = 3.47.
    let hard = PlatformState::new(0.0, 1.0, 1.7);
    assert_eq!(
        g.start(5.0, 0.0, &hard),
        Err(infeasible(InfeasibleReason::DecelerationTooLow))
    );
    // Peak speed A w = 0.5 * 2.5 = 1.25 >= v_max, A w^2 = 3.1 ... use larger a_max.
    let mut g2 = TrajectoryGenerator::new(GeneratorConfig { a_max: 9.0, ..l }).unwrap();
    let fast = PlatformState::new(0.0, 0.5, 2.5);
    assert_eq!(
        g2.start(5.0, 0.0, &fast),
        Err(infeasible(InfeasibleReason::PlatformTooFast))
    );
    let p = PlatformState::new(0.2, 0.0, 1.0);
    assert_eq!(
        g.start(0.1, 0.0, &p),
        Err(infeasible(InfeasibleReason::BelowPlatform))
    );
    assert_eq!(
        g.start(1.0, -1.5, &p),
        Err(infeasible(InfeasibleReason::VelocityOutOfBounds))
    );
    // 0.05 m above the platform, descending at 1 m/s, a_max = 3: needs 1/6 m.
    assert_eq!(
        g.start(0.25, -1.0, &p),
        Err(infeasible(InfeasibleReason::CannotStopAbovePlatform))
    );
    assert_eq!(
        plan_landing(&l, 0.25, -1.0, &p),
        Err(infeasible(InfeasibleReason::CannotStopAbovePlatform))
    );
    assert!(!g.is_active());
    // Mid-landing, an estimate that breaks feasibility: typed error, state unchanged.
    g.start(3.0, 0.0, &p).unwrap();
    for _ in 0..50 {
        g.step(0.01, &p).unwrap();
    }
    let before = g;
    assert_eq!(
        g.step(0.01, &hard),
        Err(infeasible(InfeasibleReason::DecelerationTooLow))
    );
    let jumped = PlatformState::new(g.reference().z + 0.5, 0.0, 0.1);
    assert_eq!(
        g.step(0.01, &jumped),
        Err(infeasible(InfeasibleReason::BelowPlatform))
    );
    assert_eq!(g, before);
    // Starting on the platform with matched velocity lands in the first step.
    let mut g3 = TrajectoryGenerator::new(l).unwrap();
    let r = g3.start(0.2, 0.0, &p).unwrap();
    assert_eq!(r.phase, Phase::Decelerate);
    g3.step(0.01, &p).unwrap();
    assert!(g3.landed());
}

/// The estimate wanders (slowly varying amplitude and phase error, as a converging UKF
/// would): the reference re-plans every step, never errs, and the Ω3 hysteresis keeps the
/// number of phase changes small (no per-sample chatter).
#[test]
fn changing_estimate_does_not_chatter() {
    let l = GeneratorConfig::new(1.5, -3.0, 6.0);
    let (a, w, dt) = (0.3, 2.0, 0.005);
    let mut worst_changes = 0;
    let mut worst_impact = 0.0f64;
    let mut landed = 0;
    for seed in 0..200u32 {
        let mut g = TrajectoryGenerator::new(l).unwrap();
        let phi = f64::from(seed) * 0.37;
        let est = |t: f64| {
            // 0.5 % amplitude error and 5 mrad phase error, varying at 0.7 and 1.3 rad/s.
            let aa = a * (1.0 + 0.005 * (0.7 * t + phi).sin());
            let th = w * t + phi + 0.005 * (1.3 * t).cos();
            PlatformState::new(aa * th.sin(), aa * th.cos(), w)
        };
        g.start(4.0 + f64::from(seed % 7), 0.0, &est(0.0)).unwrap();
        let mut changes = 0;
        let mut last = g.reference().phase;
        for k in 0..4000 {
            let t = f64::from(k) * dt;
            match g.step(dt, &est(t)) {
                Ok(r) => {
                    assert!(r.z_dot.abs() <= l.v_max * (1.0 + 1e-12));
                    if r.phase != Phase::Landed {
                        assert!(r.z - est(t + dt).zd() >= -l.touchdown_tolerance);
                    }
                    if r.phase != last {
                        changes += 1;
                        last = r.phase;
                    }
                }
                Err(e) => panic!("seed {seed} step {k}: {e}"),
            }
            if g.landed() {
                landed += 1;
                let td = g.touchdown().unwrap();
                worst_impact = worst_impact.max(td.relative_velocity.abs());
                break;
            }
        }
        worst_changes = worst_changes.max(changes);
    }
    eprintln!(
        "changing estimate: {landed}/200 landed, at most {worst_changes} phase changes, \
         worst touchdown |rel vel| {worst_impact:.4} m/s"
    );
    assert_eq!(landed, 200);
    assert!(worst_changes <= 8, "{worst_changes} phase changes");
    // No reserve here, so an estimate change in Ω3 that leaves S < 0 lands by the impact
    // rule, whose accepted speed is capped by `max_touchdown_speed` (a faster impact is
    // refused, and a refusal would have failed the step above). With a bias-free estimate
    // the touchdown speed is the rounding zero; the wander costs up to that cap.
    assert!(
        worst_impact <= l.max_touchdown_speed,
        "touchdown at {worst_impact} m/s > {}",
        l.max_touchdown_speed
    );
}
