//! The deceleration reserve (`GeneratorConfig::decel_reserve`). Without a reserve, an
//! estimate change that moves the platform up by δ during Ω3 leaves S < 0 and the
//! full-deceleration arc meets the platform at ≈ √(2·a_max·δ); with it, the Ω3 deceleration
//! is re-solved each step and, for changes the reserve can absorb, the reference still
//! touches down with zero relative velocity.
//!
//! Two tests: a smooth estimate convergence (as a UKF's amplitude converges), which the
//! reserve absorbs to a zero touchdown speed and the pure bang-bang does not; and white
//! per-step jitter, which no finite reserve absorbs near the deck: there the claim is that
//! the refusal comes only in the last centimetres, and that a landing which does touch down
//! (by the impact rule) never exceeds `max_touchdown_speed`.

use quadland_core::{GeneratorConfig, GeneratorError, InfeasibleReason, TrajectoryGenerator};
use quadland_core::{Phase, PlatformState};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

struct Outcome {
    landed: bool,
    infeasible: bool,
    touchdown_speed: f64,
    min_gap: f64,
    max_accel: f64,
    min_accel: f64,
    /// Reference height above the true platform when the landing ended (landed: 0).
    end_gap: f64,
}

/// Lands from 3 m on A = 0.1 m, f = 0.3 Hz with the estimate's (s, c) perturbed by white
/// noise of σ = `jitter` (m) every 10 ms step, and the truth used to measure the gap.
fn land(reserve: f64, jitter: f64, seed: u64) -> Outcome {
    let limits = GeneratorConfig {
        decel_reserve: reserve,
        ..GeneratorConfig::new(2.0, -4.0, 4.0)
    };
    let mut g = TrajectoryGenerator::new(limits).unwrap();
    let w = 2.0 * std::f64::consts::PI * 0.3;
    let truth = |t: f64| PlatformState::new(0.1 * (w * t).sin(), 0.1 * (w * t).cos(), w);
    let mut rng = StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, jitter).unwrap();
    let dt = 0.01;
    let mut t = 0.0;
    g.start(3.0, 0.0, &truth(0.0)).unwrap();
    let mut out = Outcome {
        landed: false,
        infeasible: false,
        touchdown_speed: 0.0,
        min_gap: f64::INFINITY,
        max_accel: f64::NEG_INFINITY,
        min_accel: f64::INFINITY,
        end_gap: f64::NAN,
    };
    for _ in 0..2000 {
        let p = truth(t);
        let est = PlatformState::new(
            p.s + noise.sample(&mut rng),
            p.c + noise.sample(&mut rng),
            w,
        );
        match g.step(dt, &est) {
            Ok(r) => {
                t += dt;
                if r.phase == Phase::Landed {
                    out.landed = true;
                    out.end_gap = 0.0;
                    out.touchdown_speed = g.touchdown().map_or(f64::NAN, |td| td.relative_velocity);
                    break;
                }
                out.min_gap = out.min_gap.min(r.z - truth(t).zd());
                out.max_accel = out.max_accel.max(r.z_ddot);
                out.min_accel = out.min_accel.min(r.z_ddot);
            }
            Err(GeneratorError::Infeasible {
                reason: InfeasibleReason::CannotStopAbovePlatform | InfeasibleReason::BelowPlatform,
            }) => {
                out.infeasible = true;
                out.end_gap = g.reference().z - truth(t).zd();
                break;
            }
            Err(e) => panic!("unexpected {e}"),
        }
    }
    out
}

#[test]
fn reserve_absorbs_estimate_jitter_until_the_last_centimetre() {
    // σ = 2 mm of white jitter per 10 ms step — harsher than a UKF's estimate, whose errors
    // are correlated and smooth. Near the deck no finite reserve absorbs a jump comparable
    // to the remaining height (it would need unbounded deceleration), so the claim is: with
    // the reserve the generator is not refused before the last 15 mm — the supervisor's
    // flare height, below which the Lander closes the gap at constant speed — and
    // without it, it is refused far higher.
    let (n, jitter, flare) = (200, 0.002, 0.015);
    let (mut with_ok, mut without_ok) = (0, 0);
    let (mut worst_with, mut median_without) = (0.0_f64, Vec::new());
    // The impact rule's bound (`GeneratorConfig::max_touchdown_speed`, default 0.1 m/s):
    // under white jitter a landing that touches down does so through that rule (S < 0 at
    // the last step), never faster; a faster impact is refused instead.
    let max_td = GeneratorConfig::<f64>::new(2.0, -4.0, 4.0).max_touchdown_speed;
    let mut landed = 0;
    for seed in 0..n {
        let o = land(0.2, jitter, seed);
        assert!(
            o.landed || o.infeasible,
            "seed {seed}: neither landed nor refused"
        );
        if o.landed {
            landed += 1;
            assert!(
                o.touchdown_speed.abs() <= max_td,
                "seed {seed}: touchdown at {} m/s > {max_td}",
                o.touchdown_speed
            );
        }
        // Bounds hold while the reserve is drawn on: z̈_r within [a_min, a_max].
        assert!(
            o.max_accel <= 4.0 + 1e-9 && o.min_accel >= -4.0 - 1e-9,
            "seed {seed}"
        );
        // Never below the true platform by more than the jitter allows (3σ + 1 mm tol).
        assert!(
            o.min_gap >= -(3.0 * jitter + 1e-3),
            "seed {seed}: gap {}",
            o.min_gap
        );
        if o.end_gap <= flare {
            with_ok += 1;
        }
        worst_with = worst_with.max(o.end_gap);
        let o0 = land(0.0, jitter, seed);
        if o0.end_gap <= flare {
            without_ok += 1;
        }
        median_without.push(o0.end_gap);
    }
    median_without.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let med0 = median_without[n as usize / 2];
    println!(
        "reserve 0.2: {with_ok}/{n} reach the last {flare} m (worst end gap {worst_with:.4} m); \
         reserve 0: {without_ok}/{n} (median end gap {med0:.4} m); {landed} touched down"
    );
    assert!(
        with_ok >= n * 95 / 100,
        "only {with_ok}/{n} with the reserve"
    );
    assert!(
        without_ok < with_ok / 2,
        "{without_ok} without vs {with_ok} with the reserve"
    );
}

/// Steps a landing from 3 m on A = 0.1 m, f = 0.3 Hz whose amplitude estimate converges
/// smoothly, Â(t) = (1 + e0·e^(−t/1 s))·A, and returns the generator's touchdown record
/// (`None`: refused).
fn land_converging(reserve: f64, e0: f64) -> Option<quadland_core::Touchdown<f64>> {
    let limits = GeneratorConfig {
        decel_reserve: reserve,
        ..GeneratorConfig::new(2.0, -4.0, 4.0)
    };
    let mut g = TrajectoryGenerator::new(limits).unwrap();
    let w = 2.0 * std::f64::consts::PI * 0.3;
    let est = |t: f64| {
        let k = 0.1 * (1.0 + e0 * (-t).exp());
        PlatformState::new(k * (w * t).sin(), k * (w * t).cos(), w)
    };
    let dt = 0.01;
    g.start(3.0, 0.0, &est(0.0)).unwrap();
    for k in 0..1000 {
        match g.step(dt, &est(k as f64 * dt)) {
            Ok(r) if r.phase == Phase::Landed => return g.touchdown(),
            Ok(_) => {}
            Err(_) => return None,
        }
    }
    panic!("not landed in 10 s");
}

#[test]
fn reserve_touches_down_at_zero_speed_under_a_converging_estimate() {
    // A 2 % amplitude error converging with τ = 1 s moves the predicted deck by ~0.3 mm
    // during Ω3 (platform closer, e0 > 0) — within the reserve's ≈ r·h. −5 % moves it away.
    // With the reserve, the touchdown is the root t_s of eq. (17) for the current estimate:
    // ż_a = 0 up to the root's rounding (~1e-15 m/s); 1e-9 m/s is far above that and far
    // below any physical speed. Without it, the same drift leaves S < 0 and the arc meets
    // the deck at ≈ √(2·a_max·δ), above the harness's zero-velocity bound REL_VEL_TOL.
    for e0 in [0.02, -0.05] {
        let td = land_converging(0.2, e0).expect("refused with the reserve");
        assert!(
            td.relative_velocity.abs() <= 1e-9,
            "e0 {e0}: touchdown at {} m/s with the reserve",
            td.relative_velocity
        );
        assert!(td.gap.abs() <= 1e-3, "e0 {e0}: snap {} m", td.gap);
    }
    let td0 = land_converging(0.0, 0.02).expect("refused without the reserve");
    assert!(
        td0.relative_velocity.abs() > 1e-3,
        "without the reserve the drift should cost an impact, got {}",
        td0.relative_velocity
    );
}
