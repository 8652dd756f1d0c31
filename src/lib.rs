//! `quadland`: the workspace facade. It re-exports [`quadland_core`] and hosts the
//! whole-system tests (`tests/`) and the criterion benchmarks (`benches/`).
pub use quadland_core as core;
