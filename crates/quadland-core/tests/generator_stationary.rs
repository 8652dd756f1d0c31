//! Stationary platform: the landing time equals the closed-form minimum (bang–coast–bang,
//! or the triangle when v_max is not reached, asymmetric a_min/a_max) — exactly for the plan,
//! and to within one control period for the stepped reference.

mod generator_common;

use generator_common::{Case, Outcome, run_case};
use quadland_core::Phase;

/// Closed-form minimum landing time on a platform at rest, written independently of the
/// generator (downward-positive speeds). `None` when even immediate braking overshoots.
fn closed_form(h: f64, v0: f64, v_max: f64, a_min: f64, a_max: f64) -> Option<f64> {
    let (u0, al, be) = (-v0, -a_min, a_max);
    if u0 > 0.0 && u0 * u0 / (2.0 * be) > h {
        return None;
    }
    let up = ((h + u0 * u0 / (2.0 * al)) / (0.5 / al + 0.5 / be)).sqrt();
    if up <= v_max {
        Some((up - u0) / al + up / be)
    } else {
        let d_acc = (v_max * v_max - u0 * u0) / (2.0 * al);
        let d_brk = v_max * v_max / (2.0 * be);
        Some((v_max - u0) / al + v_max / be + (h - d_acc - d_brk) / v_max)
    }
}

#[test]
fn stationary_landing_time_is_the_closed_form_minimum() {
    let mut n = 0;
    let mut skipped = 0;
    let (mut coast, mut triangle) = (0, 0);
    let mut worst_plan = 0.0f64;
    for &h in &[0.2, 0.5, 1.0, 2.0, 3.7, 6.0, 10.0] {
        for &v0f in &[-1.0, -0.6, -0.2, 0.0, 0.3, 1.0] {
            for &(v_max, a_min, a_max) in &[
                (1.0, -2.0, 3.0),
                (2.0, -5.0, 1.5),
                (0.5, -0.8, 9.0),
                (3.0, -9.5, 4.0),
                (1.5, -1.0, 1.0),
            ] {
                for &dt in &[0.001, 0.005, 0.013, 0.02] {
                    let c = Case {
                        amp: 0.0,
                        freq_hz: 0.0,
                        phase: 0.0,
                        gap0: h,
                        v0: v0f * v_max,
                        dt,
                        v_max,
                        a_min,
                        a_max,
                    };
                    let expect = closed_form(h, c.v0, v_max, a_min, a_max);
                    match (run_case(&c), expect) {
                        (Ok(Outcome::Skipped(_)), None) => skipped += 1,
                        (Ok(Outcome::Landed(st)), Some(t)) => {
                            n += 1;
                            let err = (st.plan.touchdown - t).abs();
                            worst_plan = worst_plan.max(err);
                            assert!(
                                err < 1e-9 * (1.0 + t),
                                "{c:?}: plan {} vs {t}",
                                st.plan.touchdown
                            );
                            // Landed in the step containing the closed-form instant.
                            let k = st.steps as f64;
                            assert!(
                                (k - 1.0) * dt < t + 1e-9 && t <= k * dt + 1e-9,
                                "{c:?}: landed at step {k}, closed form {t}"
                            );
                            if st.plan.phase == Phase::Accelerate
                                && st.plan.accel_end < st.plan.decel_start
                            {
                                coast += 1;
                            } else {
                                triangle += 1;
                            }
                        }
                        (r, e) => panic!("{c:?}: generator {r:?}, closed form {e:?}"),
                    }
                }
            }
        }
    }
    eprintln!(
        "stationary: {n} landed ({coast} with coast, {triangle} triangle/Ω3 start), {skipped} infeasible by construction, worst |plan - closed form| {worst_plan:e} s"
    );
    assert!(coast > 0 && triangle > 0 && n > 500);
}

/// Over a still deck the Ω1/Ω2→Ω3 switch is found in closed form, not by the search a moving
/// deck needs (`Solver::still_crossing`). Both must give the same plan: the closed form at
/// rest against the search over a deck that barely moves: ω = 0 at a height s = 0.7 m
/// against ω = 1e-12 rad/s (ż_d ≤ 7e-13 m/s), and s = c = 0 against an amplitude of
/// 1e-10 m at 0.2 Hz. Bound: the moving deck shifts the deck's height over the landing
/// (≤ 10 s here) by ≤ 1e-10 m, and every event time depends on it through a slope of
/// 1/|ż| at the switch (|ż| ≥ 0.4 m/s over this grid: ≤ 3e-10 s), plus the search's 2ε
/// relative tolerance: 1e-9 s holds with margin.
#[test]
fn the_still_deck_closed_form_agrees_with_the_search_over_a_nearly_still_deck() {
    use quadland_core::{GeneratorConfig, PlatformState, plan_landing};
    let mut n = 0;
    let mut worst = 0.0f64;
    for &h in &[0.2, 0.5, 1.0, 3.7, 10.0] {
        for &v0f in &[-0.6, -0.2, 0.0, 0.3, 1.0] {
            for &(v_max, a_min, a_max) in &[(1.0, -2.0, 3.0), (2.0, -4.0, 5.5), (3.0, -9.5, 4.0)] {
                let lim = GeneratorConfig::new(v_max, a_min, a_max);
                let v0 = v0f * v_max;
                let omega = core::f64::consts::TAU * 0.2;
                let pairs = [
                    (
                        PlatformState::new(0.7, 0.0, 0.0),
                        PlatformState::new(0.7, 0.0, 1e-12),
                    ),
                    (
                        PlatformState::new(0.0, 0.0, omega),
                        PlatformState::new(0.0, 1e-10, omega),
                    ),
                ];
                for (k, (p, moving)) in pairs.iter().enumerate() {
                    assert!(p.is_still() && !moving.is_still());
                    let z0 = p.zd() + h;
                    let plan = plan_landing(&lim, z0, v0, p);
                    let reference = plan_landing(&lim, z0, v0, moving);
                    match (plan, reference) {
                        (Ok(a), Ok(b)) => {
                            assert_eq!(a.phase, b.phase, "h {h} v0 {v0} deck {k}");
                            for (x, y) in [
                                (a.accel_end, b.accel_end),
                                (a.decel_start, b.decel_start),
                                (a.touchdown, b.touchdown),
                            ] {
                                worst = worst.max((x - y).abs());
                                assert!(
                                    (x - y).abs() <= 1e-9,
                                    "h {h} v0 {v0} deck {k}: {a:?} vs {b:?}"
                                );
                            }
                            n += 1;
                        }
                        (Err(a), Err(b)) => assert_eq!(a, b, "h {h} v0 {v0} deck {k}"),
                        (a, b) => panic!("h {h} v0 {v0} deck {k}: still {a:?}, moving {b:?}"),
                    }
                }
            }
        }
    }
    eprintln!("still vs nearly still: {n} plans, worst |difference| {worst:e} s");
    assert!(n > 100);
}
