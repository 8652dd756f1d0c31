//! Counts heap allocations made by `Lander::step` with a counting global allocator and
//! asserts there are none; prints `size_of::<Lander<T>>()`. A count, not a timing: it runs
//! the same under `cargo test --benches` and `cargo bench --bench no_alloc`.
//!
//! Two runs of 10⁴ steps per scalar type, each from `Lander::new`: a hover (initialiser
//! collecting, initialisation, then the UKF) and a landing (request at t = 0, trigger,
//! landing, touchdown ramp, off). The inputs are recorded first, outside the counted region.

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

fn count<T: Real>(ty: &str, trace: &common::Trace<T>, what: &str) {
    let mut lander = Lander::new(LanderConfig::<T>::default()).expect("valid config");
    if trace.land {
        lander.request_landing();
    }
    let mut modes = [false; 5];
    let region = Region::new(GLOBAL);
    for s in &trace.steps {
        let cmd = lander.step(s.dt, s.accel, s.y).expect("valid inputs");
        modes[cmd.mode as usize] = true;
        black_box(cmd);
    }
    let stats = region.change();
    let seen: Vec<Mode> = [
        Mode::Hover,
        Mode::Landing,
        Mode::Touchdown,
        Mode::Off,
        Mode::Abort,
    ]
    .into_iter()
    .filter(|m| modes[*m as usize])
    .collect();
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
}

fn main() {
    println!(
        "size_of::<Lander<f32>>() = {} bytes, size_of::<Lander<f64>>() = {} bytes",
        size_of::<Lander<f32>>(),
        size_of::<Lander<f64>>()
    );
    for land in [false, true] {
        let what = if land { "landing" } else { "hover" };
        count::<f64>("f64", &common::record(STEPS, land, 7), what);
        count::<f32>("f32", &common::record(STEPS, land, 7), what);
    }
    println!("no_alloc: Lander::step made 0 allocations in every run");
}
