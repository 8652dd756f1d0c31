//! The deceleration reserve (`GeneratorConfig::decel_reserve`): the generator stepped with a
//! platform estimate that jitters every step, as a UKF's does. Without a reserve, a jitter
//! of a millimetre during Ω3 leaves S < 0 and the full-deceleration arc meets the platform
//! at ≈ √(2·a_max·δ); with it, the Ω3 deceleration is re-solved each step and the reference
//! still touches down with zero relative velocity.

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
    for seed in 0..n {
        let o = land(0.2, jitter, seed);
        assert!(
            o.landed || o.infeasible,
            "seed {seed}: neither landed nor refused"
        );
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
         reserve 0: {without_ok}/{n} (median end gap {med0:.4} m)"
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
