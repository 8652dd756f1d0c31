//! Whole-simulation throughput and MCAP logging overhead (quadland-sim).
//!
//! * `simulate_default`: one run of the default scenario (fig6-oscillating: 40 s simulated
//!   at 100 Hz control, 1 ms plant substeps), no log. Simulated seconds per wall second =
//!   40 s / the time per iteration.
//! * `simulate_default_logged`: the same run writing the MCAP log (the default: protobuf,
//!   the 3-D scene, LZ4 chunks, the writer thread) to a temporary file: the ratio to the
//!   previous is the logging overhead.
//! * `simulate_default_logged_json`: the same with `LogFormat::Json`.
//! * `simulate_1khz`: the same scenario at 1 kHz control (`control_dt = 0.001`).
//!
//! `cargo bench --bench sim`; `cargo test --benches` runs each once in test mode.

use criterion::{Criterion, criterion_group, criterion_main};
use quadland_sim::{LogFormat, LogOptions, Scenario, simulate, simulate_logged};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let base = Scenario::builtin("fig6-oscillating").expect("built-in scenario");
    let mut g = c.benchmark_group("sim");
    g.sample_size(10);
    g.bench_function("simulate_default", |b| {
        b.iter(|| black_box(simulate(&base, 1, None).expect("run")))
    });
    let dir = std::env::temp_dir().join(format!("quadland-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let log = dir.join("run.mcap");
    g.bench_function("simulate_default_logged", |b| {
        b.iter(|| black_box(simulate(&base, 1, Some(&log)).expect("run")))
    });
    let json = LogOptions {
        format: LogFormat::Json,
        ..LogOptions::default()
    };
    g.bench_function("simulate_default_logged_json", |b| {
        b.iter(|| black_box(simulate_logged(&base, 1, Some(&log), &json, None).expect("run")))
    });
    let mut fast = base.clone();
    fast.set("control_dt", "0.001").expect("override");
    g.bench_function("simulate_1khz", |b| {
        b.iter(|| black_box(simulate(&fast, 1, None).expect("run")))
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group! {
    name = benches;
    // No plots: plotters needs system fonts, which a bare machine does not have.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
