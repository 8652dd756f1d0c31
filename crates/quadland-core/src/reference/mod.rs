//! **Stage 2 — the time-optimal landing reference (paper §IV).**
//!
//! From the estimated vehicle and platform states, the [`TrajectoryGenerator`] produces a
//! [`Reference`] {z_r, ż_r, z̈_r, [`Phase`]} that reaches the platform in minimum time
//! within the velocity and acceleration bounds of its [`GeneratorConfig`] (eqs. 14–17).

mod generator;
mod phase;

pub use generator::*;
pub use phase::*;
