//! Seeded randomized landings over moving platforms: 10⁴ cases by default, 10⁶ with
//! `QUADLAND_LONG_TESTS=1` (run it in release: `cargo test --release -p quadland-core
//! --test generator_random`). Every case keeps the bounds, never goes below the platform,
//! touches down with |ż_a| < 1 mm/s, has no NaN and lands within the planned step count.
//! Cases infeasible by construction are skipped and counted per reason, never dropped.

mod generator_common;

use generator_common::{Case, GAP_TOL, Outcome, REL_VEL_TOL, run_case};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use std::collections::BTreeMap;

fn random_case(rng: &mut StdRng) -> Case {
    Case {
        amp: rng.random_range(0.0..=0.5),
        freq_hz: rng.random_range(0.05..=0.6),
        phase: rng.random_range(0.0..std::f64::consts::TAU),
        gap0: rng.random_range(0.2..=10.0),
        v0: 0.0,
        dt: rng.random_range(0.001..=0.020),
        v_max: rng.random_range(0.5..=3.0),
        a_min: -rng.random_range(0.5..=9.0),
        a_max: rng.random_range(1.0..=20.0),
    }
}

#[test]
fn randomized_moving_platform_landings() {
    let long = std::env::var("QUADLAND_LONG_TESTS").is_ok_and(|v| v == "1");
    let n: usize = if long { 1_000_000 } else { 10_000 };
    let threads = if long { 2 } else { 1 };
    let per = n / threads;
    let results: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|th| {
                s.spawn(move || {
                    let mut rng = StdRng::seed_from_u64(0x5EED_0000 + th as u64);
                    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
                    let (mut landed, mut steps, mut max_steps) = (0usize, 0usize, 0usize);
                    let (mut worst_vel, mut worst_gap, mut min_gap) = (0.0f64, 0.0f64, f64::MAX);
                    let mut worst_arc = 0.0f64;
                    for i in 0..per {
                        let mut c = random_case(&mut rng);
                        c.v0 = rng.random_range(-c.v_max..=c.v_max);
                        match run_case(&c) {
                            Ok(Outcome::Skipped(r)) => {
                                *skipped.entry(format!("{r:?}")).or_default() += 1;
                            }
                            Ok(Outcome::Landed(st)) => {
                                landed += 1;
                                steps += st.steps;
                                max_steps = max_steps.max(st.steps);
                                worst_vel = worst_vel.max(st.touchdown.relative_velocity.abs());
                                worst_gap = worst_gap.max(st.touchdown.gap.abs());
                                worst_arc = worst_arc.max(st.arc_rel_vel);
                                min_gap = min_gap.min(st.min_gap);
                            }
                            Err(e) => panic!("thread {th} case {i} {c:?}: {e}"),
                        }
                    }
                    (
                        skipped, landed, steps, max_steps, worst_vel, worst_gap, worst_arc, min_gap,
                    )
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("worker"))
            .collect()
    });
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
    let (mut landed, mut steps, mut max_steps) = (0, 0, 0);
    let (mut worst_vel, mut worst_gap, mut worst_arc, mut min_gap) =
        (0.0f64, 0.0f64, 0.0f64, f64::MAX);
    for (s, l, st, ms, wv, wg, wa, mg) in results {
        for (k, v) in s {
            *skipped.entry(k).or_default() += v;
        }
        landed += l;
        steps += st;
        max_steps = max_steps.max(ms);
        worst_vel = worst_vel.max(wv);
        worst_gap = worst_gap.max(wg);
        worst_arc = worst_arc.max(wa);
        min_gap = min_gap.min(mg);
    }
    let n_skipped: usize = skipped.values().sum();
    eprintln!(
        "cases {} landed {landed} skipped {n_skipped} {skipped:?}; steps total {steps} max {max_steps}; \
         worst |rel vel| at touchdown {worst_vel:e} m/s (own Ω3-arc check {worst_arc:e}), \
         worst |gap| at snap {worst_gap:e} m, min sample gap {min_gap:e} m",
        per * threads
    );
    assert_eq!(landed + n_skipped, per * threads);
    // `run_case` bounds each case; the aggregates restate those bounds over the run.
    assert!(worst_vel <= REL_VEL_TOL, "{worst_vel}");
    assert!(worst_arc <= REL_VEL_TOL, "{worst_arc}");
    assert!(worst_gap <= 1e-6, "{worst_gap}");
    assert!(min_gap >= -GAP_TOL, "{min_gap}");
    assert!(
        landed * 2 > per * threads,
        "too many skipped cases: {skipped:?}"
    );
}
