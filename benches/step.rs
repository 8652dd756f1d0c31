//! Criterion benches of the per-step costs, in f32 and f64:
//! UKF predict, UKF update, UKF predict+update, generator step, ARC step, and the full
//! `Lander::step` (UKF running) in Hover and in Landing mode.
//!
//! `cargo bench --bench step`; `cargo test --benches` runs each once in test mode.

mod common;

use common::{DT, Trace};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use quadland::core::ArcController;
use quadland::core::Lander;
use quadland::core::LanderConfig;
use quadland::core::scalar::lit;
use quadland::core::{Phase, Real, Reference};
use std::hint::black_box;
use std::ops::Range;
use std::time::{Duration, Instant};

/// Hover trace length, 60 s: the initialiser's 12.5 s window (after the hover settles), then
/// hover with the UKF running; the hover benches replay the first contiguous run of it.
const HOVER_STEPS: usize = 6_000;
/// Landing trace length: enough for the trigger, the landing and the touchdown ramp.
const LANDING_STEPS: usize = 3_000;

/// Times `iters` Lander steps replayed from `trace[seg]`, continuing a warmed Lander and
/// re-warming (untimed) a fresh one whenever the segment is used up.
fn replay_segment<T: Real>(trace: &Trace<T>, seg: Range<usize>) -> impl FnMut(u64) -> Duration {
    let mut state: Option<(Lander<T>, usize)> = None;
    move |iters| {
        let mut total = Duration::ZERO;
        let mut left = iters as usize;
        while left > 0 {
            let (lander, pos) = match &mut state {
                Some((l, p)) if *p < seg.end => (l, p),
                _ => {
                    let l = trace.lander_at(seg.start);
                    state = Some((l, seg.start));
                    let (l, p) = state.as_mut().expect("just set");
                    (l, p)
                }
            };
            let k = left.min(seg.end - *pos);
            let steps = &trace.steps[*pos..*pos + k];
            let t0 = Instant::now();
            for s in steps {
                let _ = black_box(lander.step(black_box(s.dt), black_box(s.accel), black_box(s.y)));
            }
            total += t0.elapsed();
            *pos += k;
            left -= k;
        }
        total
    }
}

fn bench_type<T: Real>(c: &mut Criterion, ty: &str) {
    let dt: T = lit(DT);

    // --- UKF (standalone, the Lander's configuration) ---
    let ys = common::synthetic_y::<T>();
    let mut warm = common::platform_ukf::<T>();
    for y in &ys[..2_000] {
        warm.predict(dt, T::zero()).expect("predict");
        warm.update(*y).expect("update");
    }
    let y_next = ys[2_000];
    c.bench_function(&format!("ukf_predict/{ty}"), |b| {
        b.iter_batched_ref(
            || warm.clone(),
            |u| u.predict(black_box(dt), black_box(T::zero())),
            BatchSize::SmallInput,
        )
    });
    let mut predicted = warm.clone();
    predicted.predict(dt, T::zero()).expect("predict");
    c.bench_function(&format!("ukf_update/{ty}"), |b| {
        b.iter_batched_ref(
            || predicted.clone(),
            |u| u.update(black_box(y_next)),
            BatchSize::SmallInput,
        )
    });
    // Steady state: one persistent filter fed the periodic synthetic hover data.
    c.bench_function(&format!("ukf_predict_update/{ty}"), |b| {
        let mut u = warm.clone();
        let mut k = 2_000;
        b.iter(|| {
            k = (k + 1) % ys.len();
            let _ = u.predict(black_box(dt), black_box(T::zero()));
            black_box(u.update(black_box(ys[k])))
        })
    });

    // --- Trajectory generator: mean step over a whole landing from 3 m ---
    // Each step gets the platform advanced to its start, as the estimator's prediction
    // would be: a platform held at one phase (the same estimate every step) keeps the deck
    // rising under the vehicle, and the landing never ends (this bench timed 3 000 Ω3
    // steps of that until 2026-12-23, 8.5 µs a step).
    let cfg = LanderConfig::<T>::default();
    let (started, decks) = common::generator_landing::<T>();
    c.bench_function(&format!("generator_step/{ty}"), |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let mut g = started;
                let t0 = Instant::now();
                for p in &decks {
                    if left == 0 || g.phase() == Phase::Landed {
                        break;
                    }
                    let _ = black_box(g.step(black_box(dt), black_box(p)));
                    left -= 1;
                }
                total += t0.elapsed();
            }
            total
        })
    });

    // --- One plan on a still deck (the problem Ruckig solves; benches/ruckig_compare.py) ---
    let (planner, still) = common::still_deck_planner::<T>();
    c.bench_function(&format!("generator_plan_still_deck/{ty}"), |b| {
        b.iter(|| black_box(planner.plan_from(black_box(lit(3.0)), T::zero(), &still)))
    });

    // --- ARC controller ---
    c.bench_function(&format!("arc_step/{ty}"), |b| {
        let mut arc = ArcController::new(cfg.arc).expect("params");
        let reference = Reference::hold(lit(3.0));
        let z: T = lit(3.01);
        b.iter(|| {
            black_box(arc.step(
                black_box(dt),
                black_box(&reference),
                black_box(z),
                black_box(T::zero()),
            ))
        })
    });

    // --- Full Lander::step with the UKF running ---
    let hover = common::hover_trace::<T>(HOVER_STEPS);
    let seg = hover.hover_ukf();
    c.bench_function(&format!("lander_step_hover_ukf/{ty}"), |b| {
        b.iter_custom(replay_segment(&hover, seg.clone()))
    });
    let seg = hover.hover_late();
    c.bench_function(&format!("lander_step_hover_late/{ty}"), |b| {
        b.iter_custom(replay_segment(&hover, seg.clone()))
    });
    let landing = common::landing_trace::<T>(LANDING_STEPS);
    let seg = landing.landing();
    c.bench_function(&format!("lander_step_landing/{ty}"), |b| {
        b.iter_custom(replay_segment(&landing, seg.clone()))
    });
}

fn benches(c: &mut Criterion) {
    bench_type::<f64>(c, "f64");
    bench_type::<f32>(c, "f32");
}

fn config() -> Criterion {
    // Short runs: the machine is shared (see BENCHMARKS.md). No plots: plotters needs
    // system fonts, which a bare machine does not have (the documented command panicked
    // there with `FontUnavailable`); the table and target/criterion's JSON remain.
    Criterion::default()
        .without_plots()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(50)
}

criterion_group! {
    name = step;
    config = config();
    targets = benches
}
criterion_main!(step);
