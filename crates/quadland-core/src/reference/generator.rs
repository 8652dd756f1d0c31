//! Time-optimal landing reference generation (paper §IV, eqs. 14–17).
//!
//! The generator solves the minimum-time problem of eq. (14) (with the initial conditions
//! z'_a(t) = z_a(t), ż'_a(t) = ż_a(t) of the corrected form, see `DESIGN.md`) by the
//! bang–coast–bang law of eq. (15). The *absolute* reference acceleration is piecewise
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
//! ## The test trajectory and t_s (eqs. 16, 17)
//! From a state (z_r, ż_r) and the platform estimate at time t, full deceleration gives
//! z'_a(τ) = z_r + ż_r τ + ½ a_max τ² − ẑ_d(t+τ) (eq. 16 with the misprint corrected). Its
//! second derivative a_max − z̈̂_d ≥ a_max − A·ω² is strictly positive when a_max > A·ω²,
//! so z'_a is strictly convex, ż'_a is strictly increasing and the root t_s of eq. (17) is
//! unique; S = z'_a(t_s) is the minimum gap the UAV can still keep. When ż_a(t) < 0 the root
//! lies in the explicit bracket τ ∈ [0, −ż_a(t)/(a_max − A·ω²)] (mean-value theorem); when
//! ż_a(t) ≥ 0 the UAV is not closing in and t_s = 0, S = z_a(t).
//! Along Ω1/Ω2, dS/dt = (z̈_r − a_max)·t_s ≤ 0, so S decreases monotonically to the switch.
//!
//! ## Estimate changes and the Ω3 hysteresis
//! Each step re-predicts the platform from the estimate valid at the start of the step
//! ([`PlatformState::advanced`]) and re-solves S, so the reference is always optimal for the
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

use crate::error::{ConfigError, InputError, check_dt, check_input};
use crate::estimation::PlatformState;
use crate::reference::{Phase, Reference};
use crate::scalar::{GRAVITY, Real, lit, to_f64};
use core::fmt;

/// Default [`GeneratorConfig::accel_margin`]: a_max must be at least 1.2·A·ω².
pub const DEFAULT_ACCEL_MARGIN: f64 = 1.2;

/// Default [`GeneratorConfig::touchdown_tolerance`]: 1 mm.
pub const DEFAULT_TOUCHDOWN_TOLERANCE: f64 = 1e-3;

/// Default [`GeneratorConfig::max_touchdown_speed`]: 0.1 m/s.
pub const DEFAULT_MAX_TOUCHDOWN_SPEED: f64 = 0.1;

/// Iteration cap of the t_s solver (eq. 17). Safeguarded Newton converges in a handful;
/// pure bisection would need ≤ 60 in `f64`.
const MAX_TS_ITER: usize = 64;
/// Iteration cap of the Ω1/Ω2→Ω3 switching-instant solver.
const MAX_SWITCH_ITER: usize = 96;
/// Evaluations of S when marching an Ω1/Ω2 segment (the floor step seg/256 needs ≤ 257).
const MAX_MARCH: usize = 260;
/// Phase segments per call (Ω1, Ω2, Ω3, touchdown need at most 4).
const MAX_SEGMENTS: usize = 8;

/// The motion limits of criterion 3 (§IV) and the generator's feasibility parameters.
///
/// Sign convention (`DESIGN.md`): `a_min` < 0 < `a_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GeneratorConfig<T> {
    /// ż_rmax: the largest reference speed |ż_r|, m/s, > 0.
    pub v_max: T,
    /// z̈_rmin: the full downward acceleration (Ω1), m/s², in (−g, 0): rotors cannot pull down.
    pub a_min: T,
    /// z̈_rmax: the full deceleration (Ω3), m/s², > 0.
    pub a_max: T,
    /// Feasibility margin ≥ 1: an estimate is refused unless a_max > `accel_margin`·A·ω²
    /// (t_s of eq. 17 is unique only if a_max > A·ω²; the margin leaves room for estimation
    /// error and for the tracking controller). Default [`DEFAULT_ACCEL_MARGIN`].
    pub accel_margin: T,
    /// Position tolerance, m, ≥ 0 (default [`DEFAULT_TOUCHDOWN_TOLERANCE`]): how far the UAV
    /// may be below the platform before [`InfeasibleReason::BelowPlatform`], and the Ω3
    /// hysteresis: how large a gap S = z_a(t_s) > 0 an estimate change may open in Ω3 before
    /// the generator leaves Ω3 (within it, the reference snaps down by S at touchdown). It
    /// is raised to a rounding floor of 64·ε·(|z_r| + |ẑ_d| + A + 1 m).
    pub touchdown_tolerance: T,
    /// Largest relative touchdown speed |ż_a|, m/s, ≥ 0 (default
    /// [`DEFAULT_MAX_TOUCHDOWN_SPEED`]) accepted when an estimate change leaves S < 0 (even
    /// full deceleration meets the predicted platform before ż_a = 0): the reference then
    /// decelerates fully and touches down at the first z_a = 0, never below the platform.
    /// Beyond it the estimate is [`InfeasibleReason::CannotStopAbovePlatform`]. With an exact
    /// estimate S never goes below the rounding floor and the touchdown speed is ~0.
    pub max_touchdown_speed: T,
    /// Deceleration reserve r ∈ [0, 0.5), default 0 (the paper's pure bang-bang): the
    /// landing is planned with the Ω3 deceleration (1 − r)·a_max, and while in Ω3 the
    /// deceleration is re-solved every step within [(1 − r)²·a_max, a_max] so that the
    /// current estimate's S = z_a(t_s) is exactly zero (see the module docs, "deceleration
    /// reserve"). Estimate changes in Ω3 of up to ≈ r times the remaining height are then
    /// absorbed with zero relative touchdown velocity, at the price of a landing planned
    /// for (1 − r)·a_max (time-optimal for that bound).
    pub decel_reserve: T,
}

impl<T: Real> GeneratorConfig<T> {
    /// Limits with the default margin and tolerance.
    pub fn new(v_max: T, a_min: T, a_max: T) -> Self {
        Self {
            v_max,
            a_min,
            a_max,
            accel_margin: lit(DEFAULT_ACCEL_MARGIN),
            touchdown_tolerance: lit(DEFAULT_TOUCHDOWN_TOLERANCE),
            max_touchdown_speed: lit(DEFAULT_MAX_TOUCHDOWN_SPEED),
            decel_reserve: T::zero(),
        }
    }

    /// The limits the landing is planned with: a_max reduced to (1 − r)·a_max.
    fn planning(&self) -> Self {
        Self {
            a_max: self.a_max * (T::one() - self.decel_reserve),
            ..*self
        }
    }

    /// The limits for one step from (z, v) in `phase` over the platform `p`: the planning
    /// limits, except in Ω3 with a reserve, where a_max is the deceleration a3 ∈
    /// [(1 − r)·a_plan, a_max] that makes S = 0 for the current estimate. S is increasing in
    /// the deceleration a (envelope theorem: dS/da = ½·t_s² ≥ 0), so a3 is found by
    /// safeguarded Newton on that bracket, at most [`MAX_TS_ITER`] iterations. When even
    /// a_max leaves S < 0 the step uses a_max (the impact rule of `max_touchdown_speed`);
    /// when even the lower end leaves a gap S > 0 it uses the planning limits (the Ω3
    /// hysteresis then decides whether to leave Ω3).
    // The negated comparisons send NaN to the safe branch on purpose.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn for_step(
        &self,
        z: T,
        v: T,
        phase: Phase,
        p: &PlatformState<T>,
        hint: T,
        force: bool,
    ) -> Self {
        let plan = self.planning();
        if self.decel_reserve <= T::zero() || !p.is_finite() {
            return plan;
        }
        // Outside Ω3 the reserve is only drawn on when the caller forces it: an estimate
        // change has left S ≤ 0 at the start of the step (see `TrajectoryGenerator::step`).
        if phase != Phase::Decelerate && !force {
            return plan;
        }
        let with = |a: T| Self { a_max: a, ..plan };
        let floor_acc = self.accel_margin * p.peak_acceleration();
        let lo = fmax(
            plan.a_max * (T::one() - self.decel_reserve),
            floor_acc * lit(1.0001),
        );
        let hi = self.a_max;
        if !(lo < hi) {
            return plan;
        }
        // Safeguarded Newton on S(a) = 0 over [lo, hi], warm-started from `hint` (the last
        // step's deceleration: estimate changes between steps are small, so one or two
        // evaluations usually suffice). The bracket ends are evaluated only when Newton
        // reaches them: S(hi) < 0 means not even a_max stops above the platform (use a_max,
        // the impact rule decides); S(lo) > 0 means a gap even at the softest deceleration
        // (use the planning limits, the Ω3 hysteresis decides).
        let (mut a_lo, mut a_hi) = (lo, hi);
        let mut a = fmin(fmax(hint, lo), hi);
        let half: T = lit(0.5);
        let eps = lit::<T>(4.0) * T::default_epsilon() * hi;
        let converged = Self::floor(z, p);
        for _ in 0..MAX_TS_ITER {
            let (ts, sa) = with(a).switching(z, v, p);
            if !sa.is_finite() {
                return plan;
            }
            if a >= hi && sa < T::zero() {
                return with(hi);
            }
            if a <= lo && sa > T::zero() {
                return plan;
            }
            if sa.abs() <= converged {
                break;
            }
            if sa < T::zero() {
                a_lo = a;
            } else {
                a_hi = a;
            }
            let d = half * ts * ts;
            let mut next = if d > T::zero() {
                a - sa / d
            } else {
                half * (a_lo + a_hi)
            };
            if !(next > a_lo && next < a_hi) {
                // Outside the bracket: try the bracket's end (still unevaluated while it is
                // the original end), else bisect.
                next = if next >= a_hi && a_hi == hi {
                    hi
                } else if next <= a_lo && a_lo == lo {
                    lo
                } else {
                    half * (a_lo + a_hi)
                };
            }
            let done = (next - a).abs() <= eps || a_hi - a_lo <= eps;
            a = next;
            if done {
                break;
            }
        }
        // Converged to rounding: |S(a3)| is at the rounding floor, which `resolve` treats as
        // zero (a residual S < 0 beyond it would go through the impact rule).
        with(a)
    }

    /// Checks every field: finite; `v_max` > 0; −g < `a_min` < 0; `a_max` > 0;
    /// `accel_margin` ≥ 1; `touchdown_tolerance` ≥ 0; `max_touchdown_speed` ≥ 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::error::check_positive("v_max", self.v_max)?;
        let g: T = lit(GRAVITY);
        if !(self.a_min.is_finite() && self.a_min < T::zero() && self.a_min > -g) {
            return Err(ConfigError::new(
                "a_min",
                self.a_min,
                "finite, < 0 and > -g",
            ));
        }
        crate::error::check_positive("a_max", self.a_max)?;
        if !(self.accel_margin.is_finite() && self.accel_margin >= T::one()) {
            return Err(ConfigError::new(
                "accel_margin",
                self.accel_margin,
                "finite and >= 1",
            ));
        }
        crate::error::check_non_negative("touchdown_tolerance", self.touchdown_tolerance)?;
        crate::error::check_non_negative("max_touchdown_speed", self.max_touchdown_speed)?;
        if !(self.decel_reserve.is_finite()
            && self.decel_reserve >= T::zero()
            && self.decel_reserve < lit(0.5))
        {
            return Err(ConfigError::new(
                "decel_reserve",
                self.decel_reserve,
                "finite and within [0, 0.5)",
            ));
        }
        Ok(())
    }

    /// Whether a landing on this platform estimate is feasible under these limits:
    /// a_max > `accel_margin`·A·ω² (unique t_s, eq. 17) and A·|ω| < `v_max` (the reference
    /// can follow the platform and close in during Ω2).
    pub fn check_platform(&self, platform: &PlatformState<T>) -> Result<(), InfeasibleReason> {
        if !platform.is_finite() {
            return Err(InfeasibleReason::NumericalFailure);
        }
        let peak_acc = platform.peak_acceleration();
        let peak_speed = platform.peak_speed();
        if !(peak_acc.is_finite() && peak_speed.is_finite()) {
            return Err(InfeasibleReason::NumericalFailure);
        }
        if self.a_max <= self.accel_margin * peak_acc {
            return Err(InfeasibleReason::DecelerationTooLow);
        }
        if peak_speed >= self.v_max {
            return Err(InfeasibleReason::PlatformTooFast);
        }
        Ok(())
    }
}

/// Why a landing is infeasible for the current estimate (see [`GeneratorError::Infeasible`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum InfeasibleReason {
    /// a_max ≤ `accel_margin`·A·ω²: the reference cannot out-decelerate the platform, t_s of
    /// eq. (17) is not unique.
    DecelerationTooLow,
    /// A·|ω| ≥ v_max: the platform moves faster than the reference may.
    PlatformTooFast,
    /// The UAV (or the reference) is below the predicted platform by more than the tolerance.
    BelowPlatform,
    /// Even full deceleration (the test trajectory of eq. 16) meets the predicted platform
    /// before ż_a = 0 (S = z_a(t_s) < 0) faster than `max_touchdown_speed`.
    CannotStopAbovePlatform,
    /// The initial velocity estimate is outside |ż| ≤ v_max, so initial-condition matching
    /// would violate criterion 3.
    VelocityOutOfBounds,
    /// An intermediate result was not finite (overflow) or a bounded solver did not finish.
    NumericalFailure,
}

impl InfeasibleReason {
    /// Short lower-case description.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::DecelerationTooLow => "a_max <= accel_margin * A * omega^2",
            Self::PlatformTooFast => "platform peak speed A * omega >= v_max",
            Self::BelowPlatform => "UAV below the predicted platform",
            Self::CannotStopAbovePlatform => "full deceleration cannot stop above the platform",
            Self::VelocityOutOfBounds => "initial velocity outside |z_dot| <= v_max",
            Self::NumericalFailure => "non-finite intermediate result",
        }
    }
}

impl fmt::Display for InfeasibleReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Errors of [`TrajectoryGenerator`]. On every error the generator's state is unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeneratorError {
    /// Bad input: `dt` not finite and > 0, or a NaN/Inf input.
    Input(InputError),
    /// The estimate makes the landing infeasible; the supervisor should abort or go around.
    Infeasible {
        /// Which condition failed.
        reason: InfeasibleReason,
    },
    /// `step`/`plan` called before `start` (or after `reset`).
    NotActive,
    /// Invalid limits passed to [`plan_landing`].
    Config(ConfigError),
}

impl fmt::Display for GeneratorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input(e) => write!(f, "generator input: {e}"),
            Self::Infeasible { reason } => write!(f, "landing infeasible: {reason}"),
            Self::NotActive => write!(f, "generator not started"),
            Self::Config(e) => write!(f, "generator limits: {e}"),
        }
    }
}

impl core::error::Error for GeneratorError {}

impl From<InputError> for GeneratorError {
    fn from(e: InputError) -> Self {
        Self::Input(e)
    }
}

impl From<InfeasibleReason> for GeneratorError {
    fn from(reason: InfeasibleReason) -> Self {
        Self::Infeasible { reason }
    }
}

/// The predicted landing from a state, in seconds from that state (not time-stepped: the
/// exact phase logic run forward in closed form).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Plan<T> {
    /// The phase of eq. (15) the state is in now.
    pub phase: Phase,
    /// Time until Ω1 ends (into Ω2 or directly into Ω3); 0 if not in Ω1.
    pub accel_end: T,
    /// Time until Ω3 starts; 0 if already in Ω3.
    pub decel_start: T,
    /// Remaining landing time t_f − t: until the touchdown instant.
    pub touchdown: T,
}

/// What happened at touchdown (the end of Ω3).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Touchdown<T> {
    /// Time from `start` to the touchdown instant, s.
    pub time: T,
    /// z_a just before the reference snapped to the platform (0 ≤ gap ≤ tol up to
    /// rounding), m.
    pub gap: T,
    /// ż_a at touchdown: zero up to rounding (the root of eq. 17), or the accepted impact
    /// speed after an estimate change (see [`GeneratorConfig::max_touchdown_speed`]), m/s.
    pub relative_velocity: T,
}

/// The time-optimal landing reference generator of §IV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryGenerator<T> {
    limits: GeneratorConfig<T>,
    active: bool,
    z: T,
    v: T,
    phase: Phase,
    reference: Reference<T>,
    elapsed: T,
    touchdown: Option<Touchdown<T>>,
    /// The Ω3 deceleration of the last step (warm start of the reserve's solve).
    decel: T,
}

/// Outcome of running the phase logic over a horizon.
struct Advance<T> {
    z: T,
    v: T,
    phase: Phase,
    accel_end: Option<T>,
    decel_start: Option<T>,
    /// (time from the start of the horizon, gap, relative velocity).
    touchdown: Option<(T, T, T)>,
}

#[inline]
fn kin<T: Real>(z: T, v: T, a: T, tau: T) -> (T, T) {
    let half: T = lit(0.5);
    (z + (v + half * a * tau) * tau, v + a * tau)
}

#[inline]
fn fmax<T: Real>(a: T, b: T) -> T {
    if a > b { a } else { b }
}

#[inline]
fn fmin<T: Real>(a: T, b: T) -> T {
    if a < b { a } else { b }
}

impl<T: Real> GeneratorConfig<T> {
    /// The effective position tolerance at (z, platform): `touchdown_tolerance` raised to a
    /// rounding floor.
    fn tol(&self, z: T, p: &PlatformState<T>) -> T {
        fmax(self.touchdown_tolerance, Self::floor(z, p))
    }

    /// The rounding floor 64·ε·(|z| + |ẑ_d| + A + 1 m): gaps below it are rounding.
    fn floor(z: T, p: &PlatformState<T>) -> T {
        lit::<T>(64.0) * T::default_epsilon() * (z.abs() + p.zd().abs() + p.amplitude() + T::one())
    }

    /// When S < 0 (an estimate change left the UAV unable to stop above the predicted
    /// platform): the first instant τ_c ∈ [0, t_s] at which the full-deceleration test
    /// trajectory reaches z_a = 0, and ż_a there (≤ 0, the impact speed). z'_a is convex
    /// and decreasing on [0, t_s], so the root is unique; safeguarded Newton, bounded.
    fn impact(&self, z: T, v: T, p: &PlatformState<T>, ts: T) -> (T, T) {
        let half: T = lit(0.5);
        let gap = |tau: T| z + (v + half * self.a_max * tau) * tau - p.advanced(tau).zd();
        let rel_v = |tau: T| v + self.a_max * tau - p.advanced(tau).zd_dot();
        if gap(T::zero()) <= T::zero() {
            return (T::zero(), rel_v(T::zero()));
        }
        let (mut lo, mut hi) = (T::zero(), ts);
        let mut tau = T::zero();
        let two_eps = lit::<T>(2.0) * T::default_epsilon();
        for _ in 0..MAX_TS_ITER {
            let h = gap(tau);
            if h == T::zero() {
                break;
            }
            if h > T::zero() {
                lo = tau;
            } else {
                hi = tau;
            }
            let d = rel_v(tau);
            let mut next = if d < T::zero() {
                tau - h / d
            } else {
                half * (lo + hi)
            };
            if !(next > lo && next < hi) {
                next = half * (lo + hi);
            }
            let done = (next - tau).abs() <= two_eps * ts || hi - lo <= two_eps * ts;
            tau = next;
            if done {
                break;
            }
        }
        (tau, rel_v(tau))
    }

    /// The touchdown instant of the full-deceleration arc from (z, v) (Ω3) and the
    /// relative velocity ż_a there: t_s (eq. 17) when S ≥ −floor, else the impact instant.
    fn touchdown_of(&self, z: T, v: T, p: &PlatformState<T>) -> (T, T) {
        let (ts, s) = self.switching(z, v, p);
        if s >= -Self::floor(z, p) {
            (ts, v + self.a_max * ts - p.advanced(ts).zd_dot())
        } else {
            self.impact(z, v, p, ts)
        }
    }

    /// The switching function of §IV: (t_s, S = z'_a(t_s)) of the full-deceleration test
    /// trajectory (eq. 16, corrected) from (z, v) with the platform `p` now. t_s solves
    /// eq. (17) by safeguarded Newton on the bracket [0, −ż_a/(a_max − A·ω²)].
    /// Requires a_max > A·ω² (checked by [`Self::check_platform`]).
    fn switching(&self, z: T, v: T, p: &PlatformState<T>) -> (T, T) {
        let za = z - p.zd();
        let va = v - p.zd_dot();
        if va >= T::zero() {
            return (T::zero(), za);
        }
        let d_min = self.a_max - p.peak_acceleration();
        let mut lo = T::zero();
        let mut hi = -va / d_min;
        // Newton from the local estimate, kept inside the bracket.
        let d0 = self.a_max - p.zd_ddot();
        let mut tau = fmin(-va / d0, hi);
        let two_eps = lit::<T>(2.0) * T::default_epsilon();
        for _ in 0..MAX_TS_ITER {
            let q = p.advanced(tau);
            let f = v + self.a_max * tau - q.zd_dot();
            if f == T::zero() {
                break;
            }
            if f < T::zero() {
                lo = tau;
            } else {
                hi = tau;
            }
            let d = self.a_max - q.zd_ddot();
            let mut next = tau - f / d;
            if !(next > lo && next < hi) {
                next = lit::<T>(0.5) * (lo + hi);
            }
            let done = (next - tau).abs() <= two_eps * hi || hi - lo <= two_eps * hi;
            tau = next;
            if done {
                break;
            }
        }
        let half: T = lit(0.5);
        let s = z + (v + half * self.a_max * tau) * tau - p.advanced(tau).zd();
        (tau, s)
    }

    /// The instant in [0, seg] where S reaches 0 along the segment with constant absolute
    /// acceleration `a` (Ω1 or Ω2) starting at (z, v) and platform `p0.advanced(t0)`.
    /// S(0) > 0 ≥ S(seg) on entry; S is monotone (dS/dt = (a − a_max)·t_s). Safeguarded
    /// Newton with that derivative, bounded iterations; returns the point of smallest |S|.
    #[allow(clippy::too_many_arguments)]
    fn switch_instant(
        &self,
        z: T,
        v: T,
        a: T,
        p0: &PlatformState<T>,
        t0: T,
        seg: T,
        s_lo: T,
        s_hi: T,
    ) -> T {
        let (mut lo, mut hi) = (T::zero(), seg);
        let (mut best, mut best_s) = if s_lo < -s_hi {
            (lo, s_lo)
        } else {
            (hi, -s_hi)
        };
        let half: T = lit(0.5);
        let two_eps = lit::<T>(2.0) * T::default_epsilon();
        // Start from the secant point.
        let denom = s_lo - s_hi;
        let mut x = if denom > T::zero() {
            seg * s_lo / denom
        } else {
            half * seg
        };
        if !(x > lo && x < hi) {
            x = half * seg;
        }
        for _ in 0..MAX_SWITCH_ITER {
            let (zx, vx) = kin(z, v, a, x);
            let (ts, s) = self.switching(zx, vx, &p0.advanced(t0 + x));
            if s.abs() < best_s {
                best = x;
                best_s = s.abs();
            }
            if s == T::zero() {
                break;
            }
            if s > T::zero() {
                lo = x;
            } else {
                hi = x;
            }
            let deriv = (a - self.a_max) * ts;
            let mut next = if deriv < T::zero() {
                x - s / deriv
            } else {
                half * (lo + hi)
            };
            if !(next > lo && next < hi) {
                next = half * (lo + hi);
            }
            let done = (next - x).abs() <= two_eps * seg || hi - lo <= two_eps * seg;
            x = next;
            if done {
                break;
            }
        }
        best
    }

    /// The first instant in [0, seg] where S reaches 0 along the Ω1/Ω2 segment with absolute
    /// acceleration `a` from (z, v) and the platform `p0.advanced(t0)`, if any.
    ///
    /// S is not monotone over long segments (while ż_a ≥ 0, S = z_a can grow, and an
    /// oscillating platform can pass through a coasting trajectory and fall away again), so
    /// the end point alone is not enough. While ż_a < 0, |dS/dt| = (a_max − a)·t_s ≤ L with
    /// L = (a_max − a)·(v_max + A|ω|)/(a_max − A·ω²), so S cannot reach 0 within S/L: the
    /// segment is marched in steps max(S/L, seg/256) (≤ 257 evaluations; the seg/256 floor
    /// could miss an S ≤ 0 excursion shorter than seg/256 that starts within L·seg/256 of
    /// zero), and the bracketed instant is refined by [`Self::switch_instant`].
    #[allow(clippy::too_many_arguments)]
    fn first_crossing(
        &self,
        z: T,
        v: T,
        a: T,
        p0: &PlatformState<T>,
        t0: T,
        seg: T,
        s_start: Option<T>,
    ) -> Result<Option<T>, InfeasibleReason> {
        let p = p0.advanced(t0);
        // `s_start`: S at (z, v) with this platform, when the caller already has it.
        let mut s_prev = match s_start {
            Some(s) => s,
            None => self.switching(z, v, &p).1,
        };
        if !s_prev.is_finite() {
            return Err(InfeasibleReason::NumericalFailure);
        }
        if s_prev <= T::zero() {
            return Ok(Some(T::zero()));
        }
        let lip =
            (self.a_max - a) * (self.v_max + p.peak_speed()) / (self.a_max - p.peak_acceleration());
        let floor = seg / lit::<T>(256.0);
        let mut x = T::zero();
        for _ in 0..MAX_MARCH {
            if x >= seg {
                return Ok(None);
            }
            let xn = fmin(x + fmax(s_prev / lip, floor), seg);
            let (zn, vn) = kin(z, v, a, xn);
            let (_, s) = self.switching(zn, vn, &p0.advanced(t0 + xn));
            if !s.is_finite() {
                return Err(InfeasibleReason::NumericalFailure);
            }
            if s <= T::zero() {
                let (zx, vx) = kin(z, v, a, x);
                let off = self.switch_instant(zx, vx, a, p0, t0 + x, xn - x, s_prev, s);
                return Ok(Some(x + off));
            }
            x = xn;
            s_prev = s;
        }
        if x >= seg {
            Ok(None)
        } else {
            Err(InfeasibleReason::NumericalFailure)
        }
    }

    /// The phase at the start of a step (or of a plan) from the state and the current
    /// estimate, with the Ω3 hysteresis of the module docs, and the feasibility checks.
    /// `phase` = [`Phase::Hold`] means "not started yet" (start, plan_from). Also returns
    /// S = z_a(t_s) at this state, which [`Self::advance`] reuses.
    fn resolve(
        &self,
        z: T,
        v: T,
        phase: Phase,
        p: &PlatformState<T>,
    ) -> Result<(Phase, T), InfeasibleReason> {
        self.check_platform(p)?;
        let tol = self.tol(z, p);
        if z - p.zd() < -tol {
            return Err(InfeasibleReason::BelowPlatform);
        }
        let (_, s) = self.switching(z, v, p);
        if !s.is_finite() {
            return Err(InfeasibleReason::NumericalFailure);
        }
        if s < -Self::floor(z, p) {
            // Before the landing starts, S < 0 is refused outright: an impact is only
            // accepted as the consequence of an estimate change mid-landing.
            if phase == Phase::Hold {
                return Err(InfeasibleReason::CannotStopAbovePlatform);
            }
            let (_, rel_v) = self.touchdown_of(z, v, p);
            if rel_v.abs() > self.max_touchdown_speed || !rel_v.is_finite() {
                return Err(InfeasibleReason::CannotStopAbovePlatform);
            }
        }
        let free = if v > -self.v_max {
            Phase::Accelerate
        } else {
            Phase::Coast
        };
        let next = match phase {
            Phase::Decelerate => {
                if s > tol {
                    free
                } else {
                    Phase::Decelerate
                }
            }
            _ => {
                if s <= T::zero() {
                    Phase::Decelerate
                } else {
                    free
                }
            }
        };
        Ok((next, s))
    }

    /// Runs the exact phase logic from (z, v, phase) with the platform `p0` now, for
    /// `horizon` seconds (`None`: until touchdown). `s0` is S at (z, v, `p0`) as
    /// [`Self::resolve`] computed it (saves evaluating it again for the first segment).
    fn advance(
        &self,
        mut z: T,
        mut v: T,
        mut phase: Phase,
        p0: &PlatformState<T>,
        horizon: Option<T>,
        s0: T,
    ) -> Result<Advance<T>, InfeasibleReason> {
        let mut out = Advance {
            z,
            v,
            phase,
            accel_end: None,
            decel_start: None,
            touchdown: None,
        };
        let mut t = T::zero();
        let mut finished = false;
        // S at the start of the horizon, valid for the first segment only (t = 0, where
        // p0.advanced(0) = p0 exactly: sin 0 = 0, cos 0 = 1).
        let mut s_start = Some(s0);
        for _ in 0..MAX_SEGMENTS {
            let rem = horizon.map(|h| h - t);
            if let Some(r) = rem {
                if r <= T::zero() {
                    finished = true;
                    break;
                }
            }
            match phase {
                Phase::Accelerate | Phase::Coast => {
                    let accelerating = phase == Phase::Accelerate;
                    let a = if accelerating { self.a_min } else { T::zero() };
                    // Length of the segment before the next closed-form event.
                    let (limit, to_vlimit) = if accelerating {
                        (fmax(T::zero(), (-self.v_max - v) / self.a_min), true)
                    } else {
                        // Coasting closes the gap at ≥ v_max − A·|ω| > 0, and S ≤ z_a:
                        // S < 0 surely before 2·z_a/(v_max − A|ω|) + 1 s.
                        let p = p0.advanced(t);
                        let close = self.v_max - p.peak_speed();
                        let za = fmax(z - p.zd(), T::zero());
                        (lit::<T>(2.0) * za / close + T::one(), false)
                    };
                    let (seg, ends_at_limit, ends_at_horizon) = match rem {
                        Some(r) if r <= limit => (r, false, true),
                        _ => (limit, to_vlimit, false),
                    };
                    let (ze, ve) = kin(z, v, a, seg);
                    let crossing = self.first_crossing(z, v, a, p0, t, seg, s_start.take())?;
                    if let Some(x) = crossing {
                        let (zx, vx) = kin(z, v, a, x);
                        z = zx;
                        v = fmax(vx, -self.v_max);
                        t += x;
                        if accelerating {
                            out.accel_end = Some(t);
                        }
                        out.decel_start = Some(t);
                        phase = Phase::Decelerate;
                        continue;
                    }
                    z = ze;
                    v = ve;
                    t += seg;
                    if ends_at_horizon {
                        finished = true;
                        break;
                    }
                    if ends_at_limit {
                        v = -self.v_max;
                        out.accel_end = Some(t);
                        phase = Phase::Coast;
                    } else {
                        // Unreachable in exact arithmetic (S < 0 before the coast bound).
                        return Err(InfeasibleReason::NumericalFailure);
                    }
                }
                Phase::Decelerate => {
                    let p = p0.advanced(t);
                    let (ts, _) = self.touchdown_of(z, v, &p);
                    match rem {
                        Some(r) if ts > r => {
                            let (ze, ve) = kin(z, v, self.a_max, r);
                            z = ze;
                            v = ve;
                            finished = true;
                            break;
                        }
                        _ => {
                            let (ze, ve) = kin(z, v, self.a_max, ts);
                            let pe = p0.advanced(t + ts);
                            t += ts;
                            out.touchdown = Some((t, ze - pe.zd(), ve - pe.zd_dot()));
                            z = pe.zd();
                            v = pe.zd_dot();
                            phase = Phase::Landed;
                            finished = true;
                            break;
                        }
                    }
                }
                Phase::Landed | Phase::Hold | Phase::Flare => {
                    finished = true;
                    break;
                }
            }
        }
        if !finished {
            return Err(InfeasibleReason::NumericalFailure);
        }
        if !(z.is_finite() && v.is_finite()) {
            return Err(InfeasibleReason::NumericalFailure);
        }
        out.z = z;
        out.v = v;
        out.phase = phase;
        Ok(out)
    }

    /// The plan (eq. 15 run forward in closed form) from (z, v) in `phase` with the
    /// platform `p` now; `phase` = [`Phase::Hold`] means "not started yet".
    fn plan_state(
        &self,
        z: T,
        v: T,
        phase: Phase,
        p: &PlatformState<T>,
    ) -> Result<Plan<T>, InfeasibleReason> {
        let (now, s) = self.resolve(z, v, phase, p)?;
        let adv = self.advance(z, v, now, p, None, s)?;
        let touchdown = adv
            .touchdown
            .map(|x| x.0)
            .ok_or(InfeasibleReason::NumericalFailure)?;
        let zero = T::zero();
        Ok(Plan {
            phase: now,
            accel_end: if now == Phase::Accelerate {
                adv.accel_end.unwrap_or(zero)
            } else {
                zero
            },
            decel_start: adv.decel_start.unwrap_or(zero),
            touchdown,
        })
    }

    fn accel_of(&self, phase: Phase) -> T {
        match phase {
            Phase::Accelerate => self.a_min,
            Phase::Decelerate => self.a_max,
            _ => T::zero(),
        }
    }

    fn check_start(&self, z: T, v: T, p: &PlatformState<T>) -> Result<(), GeneratorError> {
        check_input("z_hat", z)?;
        check_input("z_hat_dot", v)?;
        check_platform_input(p)?;
        if v.abs() > self.v_max {
            return Err(InfeasibleReason::VelocityOutOfBounds.into());
        }
        Ok(())
    }
}

fn check_platform_input<T: Real>(p: &PlatformState<T>) -> Result<(), InputError> {
    check_input("platform.s", p.s)?;
    check_input("platform.c", p.c)?;
    check_input("platform.omega", p.omega)
}

/// Plans a landing from (z, ż) over the platform estimate `platform` before starting:
/// "how long will landing take if I start now?". Same result as [`TrajectoryGenerator::start`]
/// followed by [`TrajectoryGenerator::plan`].
pub fn plan_landing<T: Real>(
    limits: &GeneratorConfig<T>,
    z: T,
    z_dot: T,
    platform: &PlatformState<T>,
) -> Result<Plan<T>, GeneratorError> {
    limits.validate().map_err(GeneratorError::Config)?;
    let lim = limits.planning();
    lim.check_start(z, z_dot, platform)?;
    Ok(lim.plan_state(z, z_dot, Phase::Hold, platform)?)
}

impl<T: Real> TrajectoryGenerator<T> {
    /// A generator with validated `limits`, inactive until [`Self::start`].
    pub fn new(limits: GeneratorConfig<T>) -> Result<Self, ConfigError> {
        limits.validate()?;
        Ok(Self {
            limits,
            active: false,
            z: T::zero(),
            v: T::zero(),
            phase: Phase::Hold,
            reference: Reference::hold(T::zero()),
            elapsed: T::zero(),
            touchdown: None,
            decel: limits.planning().a_max,
        })
    }

    /// The limits in use.
    pub fn limits(&self) -> &GeneratorConfig<T> {
        &self.limits
    }

    /// Starts the landing at t0 with initial-condition matching (criterion 1):
    /// z_r(t0) = ẑ, ż_r(t0) = ẑ̇. Returns the reference at t0 with its phase.
    pub fn start(
        &mut self,
        z_hat: T,
        z_hat_dot: T,
        platform: &PlatformState<T>,
    ) -> Result<Reference<T>, GeneratorError> {
        let lim = self.limits.planning();
        lim.check_start(z_hat, z_hat_dot, platform)?;
        let (phase, _) = lim.resolve(z_hat, z_hat_dot, Phase::Hold, platform)?;
        self.active = true;
        self.z = z_hat;
        self.v = z_hat_dot;
        self.phase = phase;
        self.elapsed = T::zero();
        self.touchdown = None;
        self.decel = lim.a_max;
        self.reference = Reference {
            z: z_hat,
            z_dot: z_hat_dot,
            z_ddot: lim.accel_of(phase),
            phase,
        };
        Ok(self.reference)
    }

    /// Advances the reference by `dt`, predicting the platform from `platform`, the estimate
    /// valid at the start of the step (§IV), and returns the reference at the end of the
    /// step. The switch and touchdown instants inside the step are located exactly. Once
    /// landed the reference follows the predicted platform.
    pub fn step(
        &mut self,
        dt: T,
        platform: &PlatformState<T>,
    ) -> Result<Reference<T>, GeneratorError> {
        check_dt(dt)?;
        check_platform_input(platform)?;
        if !self.active {
            return Err(GeneratorError::NotActive);
        }
        if self.phase == Phase::Landed {
            let m = platform.motion_at(dt);
            if !(m.zd.is_finite() && m.zd_dot.is_finite() && m.zd_ddot.is_finite()) {
                return Err(InfeasibleReason::NumericalFailure.into());
            }
            self.z = m.zd;
            self.v = m.zd_dot;
            self.elapsed += dt;
            self.reference = Reference {
                z: m.zd,
                z_dot: m.zd_dot,
                z_ddot: m.zd_ddot,
                phase: Phase::Landed,
            };
            return Ok(self.reference);
        }
        let mut lim = self
            .limits
            .for_step(self.z, self.v, self.phase, platform, self.decel, false);
        let mut now = lim.resolve(self.z, self.v, self.phase, platform);
        // Entering Ω3 at the start of a step (an estimate change moved the switch before
        // it), or refused for S < 0 outside Ω3: draw on the reserve, as in Ω3.
        if self.limits.decel_reserve > T::zero()
            && self.phase != Phase::Decelerate
            && matches!(
                now,
                Ok((Phase::Decelerate, _)) | Err(InfeasibleReason::CannotStopAbovePlatform)
            )
        {
            lim = self
                .limits
                .for_step(self.z, self.v, self.phase, platform, self.decel, true);
            now = lim.resolve(self.z, self.v, Phase::Decelerate, platform);
        }
        let (now, s) = now?;
        let adv = lim.advance(self.z, self.v, now, platform, Some(dt), s)?;
        let reference = if adv.phase == Phase::Landed {
            let m = platform.motion_at(dt);
            Reference {
                z: m.zd,
                z_dot: m.zd_dot,
                z_ddot: m.zd_ddot,
                phase: Phase::Landed,
            }
        } else {
            Reference {
                z: adv.z,
                z_dot: adv.v,
                z_ddot: lim.accel_of(adv.phase),
                phase: adv.phase,
            }
        };
        if !(reference.z.is_finite() && reference.z_dot.is_finite() && reference.z_ddot.is_finite())
        {
            return Err(InfeasibleReason::NumericalFailure.into());
        }
        if let Some((t, gap, rel_v)) = adv.touchdown {
            self.touchdown = Some(Touchdown {
                time: self.elapsed + t,
                gap,
                relative_velocity: rel_v,
            });
        }
        self.z = reference.z;
        self.v = reference.z_dot;
        self.phase = adv.phase;
        self.elapsed += dt;
        self.reference = reference;
        if adv.phase == Phase::Decelerate {
            self.decel = lim.a_max;
        }
        Ok(reference)
    }

    /// The plan from the current state with the estimate `platform` (valid now), without
    /// stepping: remaining landing time and switching times.
    pub fn plan(&self, platform: &PlatformState<T>) -> Result<Plan<T>, GeneratorError> {
        check_platform_input(platform)?;
        if !self.active {
            return Err(GeneratorError::NotActive);
        }
        if self.phase == Phase::Landed {
            let zero = T::zero();
            return Ok(Plan {
                phase: Phase::Landed,
                accel_end: zero,
                decel_start: zero,
                touchdown: zero,
            });
        }
        Ok(self
            .limits
            .for_step(self.z, self.v, self.phase, platform, self.decel, false)
            .plan_state(self.z, self.v, self.phase, platform)?)
    }

    /// Plans from (z, ż) with this generator's limits, without touching its state
    /// (see [`plan_landing`]).
    pub fn plan_from(
        &self,
        z: T,
        z_dot: T,
        platform: &PlatformState<T>,
    ) -> Result<Plan<T>, GeneratorError> {
        let lim = self.limits.planning();
        lim.check_start(z, z_dot, platform)?;
        Ok(lim.plan_state(z, z_dot, Phase::Hold, platform)?)
    }

    /// The latest reference (the one returned by the last `start`/`step`).
    pub fn reference(&self) -> Reference<T> {
        self.reference
    }

    /// The current phase ([`Phase::Hold`] when inactive).
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// `true` between `start` and `reset` (also after touchdown).
    pub fn is_active(&self) -> bool {
        self.active
    }

    /// `true` from the step whose interval contains the touchdown instant on.
    pub fn landed(&self) -> bool {
        self.active && self.phase == Phase::Landed
    }

    /// The touchdown record, once landed.
    pub fn touchdown(&self) -> Option<Touchdown<T>> {
        self.touchdown
    }

    /// Time since `start`, s.
    pub fn elapsed(&self) -> T {
        self.elapsed
    }

    /// Back to inactive (limits kept).
    pub fn reset(&mut self) {
        let limits = self.limits;
        *self = Self {
            limits,
            active: false,
            z: T::zero(),
            v: T::zero(),
            phase: Phase::Hold,
            reference: Reference::hold(T::zero()),
            elapsed: T::zero(),
            touchdown: None,
            decel: limits.planning().a_max,
        };
    }
}

/// `f64` view of a plan, for logs.
impl<T: Real> fmt::Display for Plan<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: accel_end {:.4} s, decel_start {:.4} s, touchdown {:.4} s",
            self.phase,
            to_f64(self.accel_end),
            to_f64(self.decel_start),
            to_f64(self.touchdown)
        )
    }
}
