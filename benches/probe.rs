//! Deterministic probes (no criterion):
//!
//! * `probe lander <f32|f64> <hover|landing> <N>` — records the closed-loop trace, replays
//!   it into a fresh Lander up to the segment (Hover with the UKF running, or Landing), then
//!   replays `N` more steps of that segment (capped at its length). Run under callgrind with
//!   N and with 0: the difference over N is instructions per `Lander::step`
//!   (benches/callgrind.sh does this).
//! * `probe generator [REPS]` — the generator's step over one landing, each step timed
//!   REPS times (default 50) from the same state and the best kept: mean and worst step.
//! * `probe plan <N>` — `N` plans from 3 m at rest to a still deck (the Ruckig problem of
//!   `generator_plan_still_deck`), in a function of its own (`plans`) to profile under
//!   callgrind with `--toggle-collect='*plans*'`.
//! * `probe fit <f32|f64>` — the one step of the hover trace that fits the hover window and
//!   starts the UKF (the hover's worst step), replayed alone in `run_steps`: profile it
//!   under callgrind with `--toggle-collect='*run_steps*'`.
//! * `probe ukf <N>` — wall-clock ns per UKF predict+update (f64 and f32), best of 5 runs of
//!   `N` steps, for benches/ukf_vs_filterpy.py.
//!
//! Without arguments (as under `cargo test --benches`) it runs a short smoke of both.

mod common;

use common::DT;
use quadland::core::Real;
use quadland::core::scalar::lit;
use std::hint::black_box;
use std::time::Instant;

const HOVER_STEPS: usize = 6_000;
const LANDING_STEPS: usize = 3_000;

fn lander<T: Real>(mode: &str, n: usize) {
    let trace = match mode {
        "hover" | "hover-late" => common::hover_trace::<T>(HOVER_STEPS),
        "landing" => common::landing_trace::<T>(LANDING_STEPS),
        _ => panic!("mode must be hover, hover-late or landing"),
    };
    let seg = match mode {
        "hover" => trace.hover_ukf(),
        "hover-late" => trace.hover_late(),
        _ => trace.landing(),
    };
    let mut l = trace.lander_at(seg.start);
    let latency = |l: &quadland::core::Lander<T>| {
        l.diagnostics()
            .and_then(|d| d.latency)
            .map_or("not measured".to_string(), |e| {
                format!("{} blocks", e.blocks)
            })
    };
    let before = latency(&l);
    let n = n.min(seg.len());
    run_steps(&mut l, &trace.steps[seg.start..seg.start + n]);
    println!(
        "lander {mode}: segment {}..{} ({} steps), replayed {n}, mode now {}, latency {before} at the start, {} at the end",
        seg.start,
        seg.end,
        seg.len(),
        l.mode(),
        latency(&l)
    );
}

#[inline(never)]
fn run_steps<T: Real>(l: &mut quadland::core::Lander<T>, steps: &[common::Step<T>]) {
    for s in steps {
        let _ = black_box(l.step(black_box(s.dt), black_box(s.accel), black_box(s.y)));
    }
}

fn fit_step<T: Real>() {
    let trace = common::hover_trace::<T>(HOVER_STEPS);
    let k = trace.hover_ukf().start - 1;
    let mut l = trace.lander_at(k);
    run_steps(&mut l, &trace.steps[k..k + 1]);
    assert!(
        l.estimator_ready(),
        "the replayed step did not start the UKF"
    );
    println!("fit: step {k} fitted the hover window and started the UKF");
}

fn ukf<T: Real>(ty: &str, n: usize) {
    let dt: T = lit(DT);
    let ys = common::synthetic_y::<T>();
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let mut u = common::platform_ukf::<T>();
        let t0 = Instant::now();
        for k in 0..n {
            let _ = u.predict(black_box(dt), black_box(T::zero()));
            let _ = black_box(u.update(black_box(ys[k % ys.len()])));
        }
        best = best.min(t0.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    println!("ukf_predict_update {ty} ns_per_step={best:.1} (best of 5 x {n} steps)");
}

/// Per-step time of the generator over the benched landing ([`common::generator_landing`],
/// the one `generator_step` in `benches/step.rs` times): each step is
/// timed `reps` times from the same state (a copy) and its best taken, which removes the
/// machine's interruptions but not the step's own cost; prints the mean and the worst
/// step of the landing.
fn generator<T: Real>(ty: &str, reps: usize) {
    use quadland::core::Phase;
    let dt: T = lit(DT);
    let (mut g, decks) = common::generator_landing::<T>();
    let mut times = Vec::new();
    for p in &decks {
        if g.phase() == Phase::Landed {
            break;
        }
        let mut best = f64::INFINITY;
        let mut next = g;
        for _ in 0..reps.max(1) {
            let mut h = g;
            let t0 = Instant::now();
            let r = black_box(h.step(black_box(dt), black_box(p)));
            best = best.min(t0.elapsed().as_secs_f64() * 1e9);
            assert!(r.is_ok(), "the landing steps without error");
            next = h;
        }
        times.push(best);
        g = next;
    }
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    let (worst_k, worst) = times
        .iter()
        .enumerate()
        .fold((0, 0.0f64), |a, (k, &t)| if t > a.1 { (k, t) } else { a });
    println!(
        "generator {ty}: {} steps to Landed, mean {mean:.0} ns, worst {worst:.0} ns (step {worst_k}), best of {reps} per step",
        times.len()
    );
}

/// `n` still-deck plans, f64, from 3 m at rest (`generator_plan_still_deck`).
#[inline(never)]
fn plans(n: usize) -> f64 {
    let (planner, still) = common::still_deck_planner::<f64>();
    let mut sum = 0.0;
    for _ in 0..n {
        let plan = planner.plan_from(black_box(3.0), 0.0, black_box(&still));
        sum += plan.map(|p| p.touchdown).unwrap_or(f64::NAN);
    }
    println!(
        "plan f64: {n} still-deck plans, touchdown {:.12} s",
        sum / n.max(1) as f64
    );
    sum
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let arg = |i: usize| args.get(i).map(String::as_str);
    match arg(0) {
        Some("lander") => {
            let n = arg(3).and_then(|s| s.parse().ok()).unwrap_or(1000);
            let mode = arg(2).unwrap_or("hover");
            match arg(1) {
                Some("f32") => lander::<f32>(mode, n),
                _ => lander::<f64>(mode, n),
            }
        }
        Some("generator") => {
            let reps = arg(1).and_then(|s| s.parse().ok()).unwrap_or(50);
            generator::<f64>("f64", reps);
            generator::<f32>("f32", reps);
        }
        Some("plan") => {
            let n = arg(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
            black_box(plans(n));
        }
        Some("fit") => match arg(1) {
            Some("f32") => fit_step::<f32>(),
            _ => fit_step::<f64>(),
        },
        Some("ukf") => {
            let n = arg(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
            ukf::<f64>("f64", n);
            ukf::<f32>("f32", n);
        }
        _ => {
            lander::<f64>("hover", 10);
            lander::<f32>("landing", 10);
            ukf::<f64>("f64", 1_000);
            generator::<f64>("f64", 1);
            plans(10);
        }
    }
}
