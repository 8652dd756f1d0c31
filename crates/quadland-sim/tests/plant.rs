//! The plant: RK4 accuracy, hover, ground effect, contact, lift-off, limits, validation.

use quadland_sim::SimError;
use quadland_sim::plant::{Plant, PlantConfig, PlantState, ground_effect};
use quadland_sim::platform::{Platform, PlatformSpec};

fn still() -> Platform {
    Platform::new(&PlatformSpec::Still, 0).unwrap()
}

fn run(plant: &mut Plant, platform: &Platform, dt: f64, steps: usize, u: f64) {
    for k in 0..steps {
        plant.step(dt, u, platform, k as f64 * dt).unwrap();
    }
}

#[test]
fn free_fall_matches_closed_form() {
    let p = PlantConfig {
        z0: 50.0,
        v0: 1.5,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(p).unwrap();
    run(&mut plant, &still(), 0.02, 100, 0.0);
    let t = 2.0;
    let s = plant.state();
    assert!((s.t - t).abs() < 1e-12);
    assert!(
        (s.z - (50.0 + 1.5 * t - 0.5 * 9.81 * t * t)).abs() < 1e-10,
        "z = {}",
        s.z
    );
    assert!((s.z_dot - (1.5 - 9.81 * t)).abs() < 1e-10);
    // The acceleration is Δv/dt over the last step: exact up to the rounding of v (|v| ≈ 18
    // m/s, so a few ulps of v divided by dt = 0.02 s, ≈ 1e-12; 1e-10 leaves margin).
    assert!((plant.acceleration() + 9.81).abs() < 1e-10);
}

/// Motor lag makes the acceleration vary: compare with the closed form and check that the
/// error falls like h⁴ (RK4).
#[test]
fn rk4_is_fourth_order_with_motor_lag() {
    let (m, g, tau, u0, ut) = (0.5, 9.81, 0.05, 4.905, 9.0);
    let exact = |t: f64| {
        let e = (-t / tau).exp();
        let a = ut / m - g;
        let v = a * t + (u0 - ut) / m * tau * (1.0 - e);
        let z = 100.0 + 0.5 * a * t * t + (u0 - ut) / m * tau * (t - tau * (1.0 - e));
        (z, v)
    };
    let err = |h: f64| {
        let p = PlantConfig {
            mass: m,
            ground_effect: false,
            motor_tau: tau,
            max_substep: h,
            z0: 100.0,
            ..PlantConfig::default()
        };
        let mut plant = Plant::new(p).unwrap();
        assert!((plant.state().thrust - u0).abs() < 1e-12); // starts at m·g
        run(&mut plant, &still(), 0.02, 25, ut);
        let (z, v) = exact(0.5);
        let s = plant.state();
        (s.z - z).abs().max((s.z_dot - v).abs())
    };
    let (e1, e2) = (err(0.004), err(0.002));
    assert!(e1 < 1e-6, "e1 = {e1}");
    let ratio = e1 / e2;
    assert!(
        (12.0..20.0).contains(&ratio),
        "error ratio {ratio} (expect ≈ 16)"
    );
    assert!(err(0.001) < 1e-8);
}

#[test]
fn hover_is_an_equilibrium() {
    // Without ground effect: u = m·g holds z exactly.
    let p = PlantConfig {
        ground_effect: false,
        z0: 2.0,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(p).unwrap();
    run(&mut plant, &still(), 0.02, 500, p.mass * p.gravity);
    assert!((plant.state().z - 2.0).abs() < 1e-12 && plant.state().z_dot.abs() < 1e-12);
    assert!(plant.acceleration().abs() < 1e-12);
    // With ground effect, far from the platform k_G ≈ 1 and u = m·g/k_G(h) holds h.
    let p = PlantConfig {
        z0: 2.0,
        ..PlantConfig::default()
    };
    assert!((p.k_g(2.0) - 1.0).abs() < 2e-4);
    let mut plant = Plant::new(p).unwrap();
    run(&mut plant, &still(), 0.02, 500, p.hover_thrust(2.0));
    assert!(
        (plant.state().z - 2.0).abs() < 1e-9,
        "z = {}",
        plant.state().z
    );
}

#[test]
fn ground_effect_is_eq2_clamped() {
    let (r, kmax): (f64, f64) = (0.1, 2.0);
    // Eq. (2) where it is below the clamp.
    for h in [0.05, 0.1, 0.3, 1.0, 10.0] {
        let want: f64 = 1.0 / (1.0 - (r / (4.0 * h)).powi(2));
        assert!(
            (ground_effect(h, r, kmax) - want.min(kmax)).abs() < 1e-15,
            "h = {h}"
        );
    }
    // At and below the singularity h = R/4, and on or under the platform: k_Gmax.
    for h in [r / 4.0, 0.02, 0.0, -0.1, f64::NAN] {
        assert_eq!(ground_effect(h, r, kmax), kmax, "h = {h}");
    }
    // Just above R/4 eq. (2) blows up: clamped.
    assert_eq!(ground_effect(r / 4.0 * 1.0001, r, kmax), kmax);
    // Monotone non-increasing, within [1, k_Gmax].
    let mut last = f64::INFINITY;
    for i in 0..10_000 {
        let k = ground_effect(i as f64 * 1e-4, r, kmax);
        assert!((1.0..=kmax).contains(&k) && k <= last);
        last = k;
    }
    let off = PlantConfig {
        ground_effect: false,
        ..PlantConfig::default()
    };
    assert_eq!(off.k_g(0.0), 1.0);
}

#[test]
fn drop_on_still_ground_impacts_at_sqrt_2gh() {
    let p = PlantConfig {
        z0: 1.0,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(p).unwrap();
    run(&mut plant, &still(), 0.02, 50, 0.0);
    let c = plant.touchdown().expect("contact");
    let v = -(2.0 * 9.81 * 1.0_f64).sqrt();
    assert!(
        (c.rel_velocity - v).abs() < 1e-9,
        "{} vs {v}",
        c.rel_velocity
    );
    assert!((c.t - (2.0 / 9.81_f64).sqrt()).abs() < 1e-9);
    let s = plant.state();
    assert!(s.landed && s.z == 0.0 && s.z_dot == 0.0);
    assert_eq!(plant.contact_count(), 1);
    assert_eq!(plant.acceleration(), 0.0);
}

#[test]
fn drop_on_heaving_platform_matches_exact_crossing() {
    let platform = Platform::new(&PlatformSpec::paper_eq20(), 0).unwrap();
    let (a, w, g, z0) = (0.1, 2.0 * std::f64::consts::PI * 0.3, 9.81, 0.8);
    // Exact crossing of z0 − g t²/2 with a·sin(ωt), by bisection.
    let gap = |t: f64| z0 - 0.5 * g * t * t - a * (w * t).sin();
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if gap(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    let ts = 0.5 * (lo + hi);
    let v_rel = -g * ts - a * w * (w * ts).cos();
    let p = PlantConfig {
        z0,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(p).unwrap();
    run(&mut plant, &platform, 0.02, 50, 0.0);
    let c = plant.touchdown().unwrap();
    assert!((c.t - ts).abs() < 1e-9, "t {} vs {ts}", c.t);
    assert!(
        (c.rel_velocity - v_rel).abs() < 1e-8,
        "v {} vs {v_rel}",
        c.rel_velocity
    );
    // Afterwards it rides on the platform.
    let s = plant.state();
    let m = platform.motion(s.t);
    assert!(s.landed && s.z == m.zd && s.z_dot == m.zd_dot);
    // The accelerometer's input is the mean acceleration over the last step, the deck's
    // Δż_d/dt (an IMU's delta-velocity), to the rounding of the velocities (≈ 1e-14).
    let m0 = platform.motion(s.t - 0.02);
    let mean = (m.zd_dot - m0.zd_dot) / 0.02;
    assert!(
        (plant.acceleration() - mean).abs() < 1e-9,
        "{}",
        plant.acceleration()
    );
}

#[test]
fn liftoff_rule() {
    let landed = PlantState {
        t: 0.0,
        z: 0.0,
        z_dot: 0.0,
        thrust: 0.0,
        landed: true,
    };
    // Stays with the motors off.
    let mut plant = Plant::new(PlantConfig::default()).unwrap();
    plant.set_state(landed).unwrap();
    run(&mut plant, &still(), 0.02, 10, 0.0);
    assert!(plant.state().landed && plant.state().z == 0.0);
    // Full thrust lifts off and climbs.
    run(&mut plant, &still(), 0.02, 10, 9.81);
    assert!(!plant.state().landed && plant.state().z > 0.01);
    // With lift-off disabled it stays whatever the thrust.
    let mut plant = Plant::new(PlantConfig {
        liftoff: false,
        ..PlantConfig::default()
    })
    .unwrap();
    plant.set_state(landed).unwrap();
    run(&mut plant, &still(), 0.02, 10, 9.81);
    assert!(plant.state().landed && plant.state().z == 0.0);
}

#[test]
fn thrust_is_clamped_and_flagged() {
    let mut plant = Plant::new(PlantConfig {
        ground_effect: false,
        ..PlantConfig::default()
    })
    .unwrap();
    plant.step(0.02, 100.0, &still(), 0.0).unwrap();
    assert!(plant.saturated());
    assert_eq!(plant.state().thrust, 9.81);
    assert!((plant.acceleration() - 9.81).abs() < 1e-12);
    plant.step(0.02, -3.0, &still(), 0.02).unwrap();
    assert!(plant.saturated() && plant.state().thrust == 0.0);
    plant.step(0.02, 4.0, &still(), 0.04).unwrap();
    assert!(!plant.saturated());
}

#[test]
fn bad_input_leaves_state_unchanged() {
    let mut plant = Plant::new(PlantConfig::default()).unwrap();
    let before = plant.state();
    assert!(matches!(
        plant.step(0.0, 1.0, &still(), 0.0),
        Err(SimError::Input(_))
    ));
    assert!(matches!(
        plant.step(-0.1, 1.0, &still(), 0.0),
        Err(SimError::Input(_))
    ));
    assert!(matches!(
        plant.step(0.02, f64::NAN, &still(), 0.0),
        Err(SimError::Input(_))
    ));
    assert!(plant.step(1e12, 1.0, &still(), 0.0).is_err());
    assert_eq!(plant.state(), before);
}

#[test]
fn validate_names_field_and_bound() {
    let bad = |p: PlantConfig| match Plant::new(p) {
        Err(SimError::Config(e)) => (e.field, e.bound),
        other => panic!("expected a config error, got {other:?}"),
    };
    let d = PlantConfig::default();
    assert_eq!(bad(PlantConfig { mass: -1.0, ..d }).0, "plant.mass");
    assert_eq!(
        bad(PlantConfig { k_g_max: 0.5, ..d }),
        ("plant.k_g_max", "finite and >= 1")
    );
    assert_eq!(
        bad(PlantConfig { u_max: 0.0, ..d }),
        ("plant.u_max", "> u_min")
    );
    assert_eq!(
        bad(PlantConfig {
            motor_tau: f64::NAN,
            ..d
        })
        .0,
        "plant.motor_tau"
    );
    assert_eq!(
        bad(PlantConfig {
            max_substep: 0.0,
            ..d
        })
        .0,
        "plant.max_substep"
    );
    let e = Plant::new(PlantConfig { mass: -1.0, ..d })
        .unwrap_err()
        .to_string();
    assert!(e.contains("plant.mass") && e.contains("> 0"), "{e}");
}

#[test]
fn params_from_toml_with_defaults() {
    let p: PlantConfig = toml::from_str("mass = 0.3\nground_effect = false\n").unwrap();
    assert_eq!(
        p,
        PlantConfig {
            mass: 0.3,
            ground_effect: false,
            ..PlantConfig::default()
        }
    );
    assert!(
        toml::from_str::<PlantConfig>("mas = 0.3").is_err(),
        "unknown fields are refused"
    );
}
