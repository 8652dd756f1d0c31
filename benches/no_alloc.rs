//! Counts heap allocations made by `Lander::step` with a counting global allocator and
//! asserts there are none; prints `size_of::<Lander<T>>()`. A count, not a timing: it runs
//! the same under `cargo test --benches` and `cargo bench --bench no_alloc`.
//!
//! Three runs of 10⁴ steps per scalar type, each from `Lander::new`: a hover (initialiser
//! collecting, initialisation, then the UKF), a landing (request at t = 0, trigger,
//! landing, touchdown ramp, off) and an aborted landing (the relative distance is lost
//! during the landing: measurement timeout, go-around, climb, retry). The inputs are
//! recorded first, outside the counted region. Each run asserts the modes it passed
//! through, and together they must cover every mode.

mod common;

use quadland::core::LanderConfig;
use quadland::core::Real;
use quadland::core::{Lander, Mode};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};
use std::alloc::System;
use std::hint::black_box;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

const STEPS: usize = 10_000;

/// Every mode of the supervisor (update when `Mode` grows).
const ALL_MODES: [Mode; 5] = [
    Mode::Hover,
    Mode::Landing,
    Mode::Touchdown,
    Mode::Off,
    Mode::Abort,
];

/// Replays `trace` into a fresh Lander inside a counting region; asserts no allocation and
/// that the modes seen are exactly `expected`; returns them.
fn count<T: Real>(ty: &str, trace: &common::Trace<T>, what: &str, expected: &[Mode]) -> Vec<Mode> {
    let mut lander = Lander::new(LanderConfig::<T>::default()).expect("valid config");
    if trace.land {
        lander.request_landing();
    }
    // Fixed capacity, so that recording a mode cannot allocate inside the region.
    let mut seen: Vec<Mode> = Vec::with_capacity(ALL_MODES.len() + 8);
    let region = Region::new(GLOBAL);
    for s in &trace.steps {
        let cmd = lander.step(s.dt, s.accel, s.y).expect("valid inputs");
        if !seen.contains(&cmd.mode) && seen.len() < seen.capacity() {
            seen.push(cmd.mode);
        }
        black_box(cmd);
    }
    let stats = region.change();
    seen.sort_by_key(|m| ALL_MODES.iter().position(|a| a == m));
    println!(
        "no_alloc {what}/{ty}: {} steps, modes {seen:?}, UKF ran: {}, allocations {}, reallocations {}, bytes {}",
        trace.steps.len(),
        lander.estimator_ready(),
        stats.allocations,
        stats.reallocations,
        stats.bytes_allocated
    );
    assert!(lander.estimator_ready(), "the UKF never ran");
    assert_eq!(stats.allocations, 0, "Lander::step allocated");
    assert_eq!(stats.reallocations, 0, "Lander::step reallocated");
    assert_eq!(seen, expected, "{what}/{ty}: modes seen");
    seen
}

/// The recorded inputs of run `what` (see the module docs).
fn trace<T: Real>(what: &str) -> common::Trace<T> {
    match what {
        "hover" => common::hover_trace(STEPS),
        "landing" => common::landing_trace(STEPS),
        _ => common::abort_trace(STEPS),
    }
}

fn main() {
    println!(
        "size_of::<Lander<f32>>() = {} bytes, size_of::<Lander<f64>>() = {} bytes",
        size_of::<Lander<f32>>(),
        size_of::<Lander<f64>>()
    );
    use Mode::*;
    // (run, the modes it must pass through)
    let runs: [(&str, &[Mode]); 3] = [
        ("hover", &[Hover]),
        ("landing", &[Hover, Landing, Touchdown, Off]),
        ("abort", &[Hover, Landing, Touchdown, Off, Abort]),
    ];
    let mut covered: Vec<Mode> = Vec::new();
    for (what, expected) in runs {
        covered.extend(count::<f64>("f64", &trace::<f64>(what), what, expected));
        covered.extend(count::<f32>("f32", &trace::<f32>(what), what, expected));
    }
    assert!(
        ALL_MODES.iter().all(|m| covered.contains(m)),
        "modes never reached: {:?}",
        ALL_MODES
            .iter()
            .filter(|m| !covered.contains(m))
            .collect::<Vec<_>>()
    );
    println!(
        "no_alloc: Lander::step made 0 allocations in every run, over all modes {ALL_MODES:?}"
    );
}
