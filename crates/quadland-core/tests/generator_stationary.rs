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
