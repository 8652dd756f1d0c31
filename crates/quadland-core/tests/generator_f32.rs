//! The generator in `f32` (firmware scalar): seeded moving-platform landings keep the bounds,
//! stay above the platform up to f32 rounding and touch down gently.

use quadland_core::{GeneratorConfig, GeneratorError, TrajectoryGenerator};
use quadland_core::{Phase, PlatformState};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

#[test]
fn f32_landings() {
    let mut rng = StdRng::seed_from_u64(0xF32);
    let (mut landed, mut skipped) = (0, 0);
    let (mut worst_dip, mut worst_vel) = (0.0f64, 0.0f64);
    for _ in 0..500 {
        let v_max: f64 = rng.random_range(0.5..=3.0);
        let (a_min, a_max): (f64, f64) =
            (-rng.random_range(0.5..=9.0), rng.random_range(1.0..=20.0));
        let (amp, w, ph): (f64, f64, f64) = (
            rng.random_range(0.0..=0.5),
            std::f64::consts::TAU * rng.random_range(0.05..=0.6),
            rng.random_range(0.0..std::f64::consts::TAU),
        );
        let gap0: f64 = rng.random_range(0.2..=10.0);
        let v0: f64 = rng.random_range(-v_max..=v_max);
        let dt: f64 = rng.random_range(0.001..=0.02);
        let zd = |t: f64| amp * (w * t + ph).sin();
        let plat = |t: f64| {
            let th = w * t + ph;
            PlatformState::new((amp * th.sin()) as f32, (amp * th.cos()) as f32, w as f32)
        };
        let l = GeneratorConfig::new(v_max as f32, a_min as f32, a_max as f32);
        let mut g = TrajectoryGenerator::new(l).unwrap();
        match g.start((zd(0.0) + gap0) as f32, v0 as f32, &plat(0.0)) {
            Ok(_) => {}
            Err(GeneratorError::Infeasible { .. }) => {
                skipped += 1;
                continue;
            }
            Err(e) => panic!("{e}"),
        }
        let plan = g.plan(&plat(0.0)).unwrap();
        let max_steps = (f64::from(plan.touchdown) / dt).ceil() as usize + 3;
        let mut ok = false;
        for k in 1..=max_steps {
            let t0 = (k - 1) as f64 * dt;
            let r = g
                .step(dt as f32, &plat(t0))
                .unwrap_or_else(|e| panic!("step {k}: {e}"));
            assert!(r.z.is_finite() && r.z_dot.is_finite() && r.z_ddot.is_finite());
            if r.phase == Phase::Landed {
                let td = g.touchdown().unwrap();
                worst_vel = worst_vel.max(f64::from(td.relative_velocity.abs()));
                ok = true;
                break;
            }
            assert!(f64::from(r.z_dot.abs()) <= v_max * (1.0 + 1e-6));
            assert!(r.z_ddot >= a_min as f32 && r.z_ddot <= a_max as f32);
            let gap = f64::from(r.z) - zd(t0 + dt);
            worst_dip = worst_dip.min(gap);
        }
        assert!(ok, "not landed in {max_steps} steps");
        landed += 1;
    }
    eprintln!(
        "f32: {landed} landed, {skipped} skipped; worst sample gap {worst_dip:e} m, worst touchdown |rel vel| {worst_vel:e} m/s"
    );
    // f32 rounding of heights up to ~10.5 m is ~1e-6 m; allow 1e-4 m.
    assert!(worst_dip > -1e-4, "dip {worst_dip}");
    assert!(worst_vel < 1e-2, "touchdown speed {worst_vel}");
    assert!(landed > 300);
}
