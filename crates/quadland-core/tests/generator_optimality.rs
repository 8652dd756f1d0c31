//! Optimality against an independent brute force: for moving platforms, no admissible
//! double-integrator trajectory within the same bounds reaches the platform's state earlier
//! than the generator.
//!
//! The brute force (written independently of the generator's code) scans candidate
//! touchdown times T on a 1 ms grid. For each T it solves, in closed form, for the
//! bang–coast–bang profiles "a_min for t1, 0 for t2, a_max for t3" (t1 + t2 + t3 = T, the
//! coast at any velocity) that meet (z_d(T), ż_d(T)) exactly — the velocity condition makes
//! t3 linear in t1 and the position condition is then a quadratic in t1 — and accepts T if
//! a root has t1, t2, t3 ≥ 0, respects |ż| ≤ v_max, and keeps z ≥ z_d on a 0.5 ms sample
//! grid (−1e-9 m tolerance). By Pontryagin (eq. 15) the optimum is in this family, so the
//! first accepted T is the brute-force optimum (up to the grid).

mod generator_common;

use generator_common::{Case, Outcome, run_case};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

const T_GRID: f64 = 1e-3;
const PATH_STEP: f64 = 5e-4;

/// Is there a bang–coast–bang profile reaching the platform state at T?
fn reachable_at(c: &Case, t_f: f64) -> bool {
    let (z0, v0) = (c.z0(), c.v0);
    let (zt, vt) = (c.zd(t_f), c.zd_dot(t_f));
    let (am, ap) = (c.a_min, c.a_max);
    let k = vt - v0;
    let qa = -0.5 * am + am * am / (2.0 * ap);
    let qb = am * t_f - k * am / ap;
    let qc = z0 + v0 * t_f + k * k / (2.0 * ap) - zt;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return false;
    }
    let sq = disc.sqrt();
    for t1 in [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)] {
        let t3 = (k - am * t1) / ap;
        let eps = 1e-12;
        if t1 < -eps || t3 < -eps || t1 + t3 > t_f + eps {
            continue;
        }
        let (t1, t3) = (t1.max(0.0), t3.max(0.0));
        let v1 = v0 + am * t1;
        if v1 < -c.v_max - 1e-12 {
            continue;
        }
        let t2 = (t_f - t1 - t3).max(0.0);
        let z1 = z0 + v0 * t1 + 0.5 * am * t1 * t1;
        let z2 = z1 + v1 * t2;
        let pos = |t: f64| -> f64 {
            if t <= t1 {
                z0 + v0 * t + 0.5 * am * t * t
            } else if t <= t1 + t2 {
                z1 + v1 * (t - t1)
            } else {
                let s = t - t1 - t2;
                z2 + v1 * s + 0.5 * ap * s * s
            }
        };
        // Path constraint, scanned from touchdown backwards (violations show up there).
        let n = (t_f / PATH_STEP).ceil() as usize;
        let ok = (0..=n).all(|i| {
            let t = (t_f - i as f64 * PATH_STEP).max(0.0);
            pos(t) - c.zd(t) >= -1e-9
        });
        if ok {
            return true;
        }
    }
    false
}

fn brute_force_landing_time(c: &Case, t_max: f64) -> Option<f64> {
    let n = (t_max / T_GRID).ceil() as usize;
    (1..=n)
        .map(|i| i as f64 * T_GRID)
        .find(|&t| reachable_at(c, t))
}

#[test]
fn no_admissible_trajectory_lands_earlier() {
    let mut rng = StdRng::seed_from_u64(0x0B71_3A11);
    let (mut n, mut skipped) = (0, 0);
    let mut compared = 0;
    let mut worst_ratio = 0.0f64;
    let mut worst_case = None;
    let mut min_ratio = f64::MAX;
    let mut shortest_bf = f64::MAX;
    // The brute force found no grid time up to 50 ms after the generator's: it happens when
    // the start lies within a few ms of the switching curve, where the set of reachable
    // touchdown times is narrower than the 1 ms grid (the quadratic in t1 has a double
    // root at the optimum). Such a case is not a comparison.
    let mut oracle_missed = 0;
    while n < 1000 {
        let v_max = rng.random_range(0.5..=3.0);
        let c = Case {
            amp: rng.random_range(0.05..=0.5),
            freq_hz: rng.random_range(0.05..=0.6),
            phase: rng.random_range(0.0..std::f64::consts::TAU),
            gap0: rng.random_range(0.2..=10.0),
            v0: rng.random_range(-v_max..=v_max),
            dt: rng.random_range(0.001..=0.02),
            v_max,
            a_min: -rng.random_range(0.5..=9.0),
            a_max: rng.random_range(1.0..=20.0),
        };
        let st = match run_case(&c).unwrap_or_else(|e| panic!("{c:?}: {e}")) {
            Outcome::Skipped(_) => {
                skipped += 1;
                continue;
            }
            Outcome::Landed(st) => st,
        };
        n += 1;
        let t_gen = st.touchdown.time;
        let Some(t_bf) = brute_force_landing_time(&c, t_gen + 0.05) else {
            oracle_missed += 1;
            continue;
        };
        compared += 1;
        // The generator may not be slower than the best profile found (up to the grid).
        assert!(
            t_gen <= t_bf + T_GRID + 1e-9,
            "{c:?}: generator {t_gen} s, brute force {t_bf} s"
        );
        // And the brute force must find the generator's own profile (it is in the family
        // and admissible, `run_case` checked it): the first grid time at or after t_gen is
        // within T_GRID, plus one grid step for the sampled path check near tangency. A
        // later t_bf would mean an oracle that misses profiles, which would make the bound
        // above vacuous.
        assert!(
            t_bf <= t_gen + 2.0 * T_GRID,
            "{c:?}: brute force first finds {t_bf} s, generator lands at {t_gen} s"
        );
        shortest_bf = shortest_bf.min(t_bf);
        let ratio = t_gen / t_bf;
        min_ratio = min_ratio.min(ratio);
        if ratio > worst_ratio {
            worst_ratio = ratio;
            worst_case = Some((c, t_gen, t_bf));
        }
    }
    eprintln!(
        "optimality: {n} moving-platform cases ({skipped} infeasible skipped), {compared} compared, \
         {oracle_missed} not found by the brute force; worst generator/brute-force time ratio \
         {worst_ratio:.6} ({worst_case:?}), smallest {min_ratio:.6} (shortest brute-force time {shortest_bf:.3} s)"
    );
    assert_eq!(compared + oracle_missed, n);
    // Oracle misses need a start within a few ms of the switching curve, a thin slice of
    // the sampled cases; more than 1 % would mean a broken oracle comparing too little.
    assert!(
        oracle_missed * 100 <= n,
        "the brute force found nothing in {oracle_missed} of {n} cases"
    );
    // Both ratios follow from the two per-case bounds, on the shortest brute-force time.
    assert!(
        worst_ratio <= 1.0 + (T_GRID + 1e-9) / shortest_bf,
        "{worst_ratio}"
    );
    assert!(min_ratio >= 1.0 - 2.0 * T_GRID / shortest_bf, "{min_ratio}");
}

/// The checker checks: on a platform at rest it finds the closed-form minimum to the grid
/// and never anything earlier.
#[test]
fn brute_force_matches_closed_form_at_rest() {
    // h = 2 m, v0 = 0, v_max = 1, a_min = -2, a_max = 3: accelerate 0.5 s (0.25 m),
    // brake 1/3 s (1/6 m), coast (2 - 0.25 - 1/6) m at 1 m/s.
    let c = Case {
        amp: 0.0,
        freq_hz: 0.0,
        phase: 0.0,
        gap0: 2.0,
        v0: 0.0,
        dt: 0.01,
        v_max: 1.0,
        a_min: -2.0,
        a_max: 3.0,
    };
    let t = 0.5 + 1.0 / 3.0 + (2.0 - 0.25 - 1.0 / 6.0);
    let t_bf = brute_force_landing_time(&c, t + 0.1).expect("reachable");
    assert!(
        t_bf >= t - 1e-9 && t_bf <= t + T_GRID + 1e-9,
        "{t_bf} vs {t}"
    );
}
