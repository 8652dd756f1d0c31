//! **Stage 2 — the time-optimal landing reference (paper §IV, eqs. 14–17).**
//!
//! From the estimated vehicle and platform states, the [`TrajectoryGenerator`] produces a
//! [`Reference`] {z_r, ż_r, z̈_r, [`Phase`]} that reaches the platform in minimum time
//! within the velocity and acceleration bounds of its [`GeneratorConfig`].
//!
//! The stage is split by concept (private modules, types re-exported here):
//! - `generator`: the state machine [`TrajectoryGenerator`] (start, step, plan, reset), its
//!   [`Plan`] and [`Touchdown`] records, and [`plan_landing`];
//! - `config`: [`GeneratorConfig`] (the limits of criterion 3 and the feasibility
//!   parameters), its validation and the platform feasibility check;
//! - `solver`: the switching function S and t_s (eqs. 16, 17), the impact instant, the
//!   Ω1/Ω2→Ω3 switching instant and the exact phase logic of eq. (15) over a step;
//! - `root`: the one bounded safeguarded Newton root finder all four searches use;
//! - `error`: [`InfeasibleReason`] and [`GeneratorError`]; `phase`: [`Phase`], [`Reference`].
//!
//! ## The law
//! The generator solves the minimum-time problem of eq. (14) by the bang–coast–bang law of
//! eq. (15). Eq. (14) is read with the initial conditions z'_a(t) = z_a(t),
//! ż'_a(t) = ż_a(t), the final conditions z'_a(t_f) = ż'_a(t_f) = 0 and the constraint
//! z'_a ≥ 0. The sign convention is z̈_rmin < 0 < z̈_rmax (heights up). The *absolute*
//! reference acceleration is piecewise constant: The *absolute* reference acceleration is piecewise
//! constant:
//!
//! | region | eq. (15)            | z̈_r      |
//! |--------|---------------------|----------|
//! | Ω1     | full downward accel | `a_min`  |
//! | Ω2     | coast at −`v_max`   | 0        |
//! | Ω3     | full deceleration   | `a_max`  |
//!
//! so z_r is piecewise quadratic in time, and the generator integrates it **exactly**
//! between samples: inside every step it locates
//! - the Ω1→Ω2 instant (ż_r reaching −v_max, closed form),
//! - the Ω1/Ω2→Ω3 instant, where the minimum gap of the test trajectory (eq. 16, corrected),
//!   S = z_a(t_s), reaches zero (safeguarded Newton on a bracket, bounded iterations),
//! - the touchdown instant t_s of Ω3 (eq. 17), where z_a = ż_a = 0.
//!
//! A per-sample decision would chatter on the switching curve, land early and dip below the
//! platform; the exact integration does neither.
//!
//! Over a still deck ([`PlatformState::is_still`](crate::estimation::PlatformState::is_still):
//! ω = 0, or s = c = 0) the test trajectory's ż'_a is linear, t_s = −ż_a/a_max, and the
//! Ω1/Ω2→Ω3 instant is where the Ω1 parabola or the Ω2 line meets the deceleration parabola
//! z_a = ż²/(2·a_max): both in closed form, the same phase logic around them (the problem
//! Ruckig solves with an unbounded jerk; a plan is then two t_s evaluations, not a march and
//! a Newton refinement of S).
//!
//! ## The test trajectory and t_s (eqs. 16, 17)
//! From a state (z_r, ż_r) and the platform estimate at time t, full deceleration gives
//! z'_a(τ) = z_r + ż_r τ + ½ a_max τ² − ẑ_d(t+τ) (eq. 16; the printed form has ż_d where
//! z_d belongs). Its
//! second derivative a_max − z̈̂_d ≥ a_max − A·ω² is strictly positive when a_max > A·ω²,
//! so z'_a is strictly convex, ż'_a is strictly increasing and the root t_s of eq. (17) is
//! unique; S = z'_a(t_s) is the minimum gap the UAV can still keep. When ż_a(t) < 0 the root
//! lies in the explicit bracket τ ∈ [0, −ż_a(t)/(a_max − A·ω²)] (mean-value theorem); when
//! ż_a(t) ≥ 0 the UAV is not closing in and t_s = 0, S = z_a(t).
//! Along Ω1/Ω2, dS/dt = (z̈_r − a_max)·t_s ≤ 0, so S decreases monotonically to the switch.
//!
//! ## Estimate changes and the Ω3 hysteresis
//! Each step re-predicts the platform from the estimate valid at the start of the step
//! ([`PlatformState::advanced`](crate::estimation::PlatformState::advanced)) and re-solves S, so the reference is always optimal for the
//! current estimate. With `tol` = [`GeneratorConfig::touchdown_tolerance`] (raised to a
//! rounding floor, see [`GeneratorConfig`]):
//! - in Ω1/Ω2, S ≤ 0 at the start of a step switches to Ω3 immediately;
//! - in Ω3 the generator **stays** in Ω3 while S ≤ tol; a gap S > tol (the new estimate shows
//!   the platform further away) re-enters Ω1 (if ż_r > −v_max) or Ω2, and the exact switch
//!   logic brings it back to Ω3 at S = 0. Leaving again needs another gap of more than tol,
//!   so the phase cannot chatter from sample to sample;
//! - S < 0 beyond rounding (even full deceleration meets the predicted platform before
//!   ż_a = 0; only an estimate change can cause it) switches to, or stays in, Ω3 and the
//!   touchdown instant becomes the first z_a = 0 of the full-deceleration arc, so the
//!   reference never goes below the predicted platform; its relative speed there is
//!   accepted up to [`GeneratorConfig::max_touchdown_speed`], beyond which the estimate is
//!   [`InfeasibleReason::CannotStopAbovePlatform`] (state unchanged, the supervisor aborts);
//! - otherwise the touchdown instant is t_s (inside the step) and the reference snaps to the
//!   platform; the snap is the residual gap 0 ≤ S ≤ tol (rounding-level with an exact
//!   estimate), reported in [`Touchdown`] with ż_a, which is zero by construction of t_s.
//!
//! ## Deceleration reserve
//! Bang-bang arrival at full deceleration is unforgiving of estimate changes: an estimate
//! that moves the platform up by δ during Ω3 leaves S = −δ < 0, and the full-deceleration
//! arc then meets the platform at ≈ √(2·a_max·δ) — 0.1 m/s for δ = 1.25 mm at 4 m/s².
//! With [`GeneratorConfig::decel_reserve`] r > 0 the landing is planned with
//! a_plan = (1 − r)·a_max, and in Ω3 the deceleration is re-solved every step within
//! [(1 − r)·a_plan, a_max] so that S = 0 for the current estimate: the reference then still
//! touches down with zero relative velocity. At remaining height h, changes up to about
//! r·h (platform closer) or r·h (farther) are absorbed; larger ones fall back to the rules
//! above. The landing is time-optimal for a_plan; r = 0 is the paper's generator.
//!
//! After touchdown the reference follows the predicted platform (z_r = ẑ_d, ż_r = ż̂_d,
//! z̈_r = z̈̂_d of the current estimate); |z̈̂_d| ≤ A·ω² may then exceed |a_min|, the bounds of
//! criterion 3 apply on [t0, t_f] only.

mod config;
mod error;
mod generator;
mod phase;
mod root;
mod solver;
mod terminal;

pub use config::*;
pub use error::*;
pub use generator::*;
pub use phase::*;
pub use terminal::*;
