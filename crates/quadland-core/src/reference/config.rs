//! The generator's configuration: the motion limits of criterion 3 (§IV) and the
//! feasibility parameters of eqs. (14)–(17), with their validation and the feasibility
//! check of a platform estimate.

use crate::error::ConfigError;
use crate::estimation::PlatformState;
use crate::reference::InfeasibleReason;
use crate::scalar::{GRAVITY, Real, lit};

/// Default [`GeneratorConfig::accel_margin`]: a_max must be at least 1.2·A·ω².
pub const DEFAULT_ACCEL_MARGIN: f64 = 1.2;

/// Default [`GeneratorConfig::touchdown_tolerance`]: 1 mm.
pub const DEFAULT_TOUCHDOWN_TOLERANCE: f64 = 1e-3;

/// Default [`GeneratorConfig::max_touchdown_speed`]: 0.1 m/s.
pub const DEFAULT_MAX_TOUCHDOWN_SPEED: f64 = 0.1;

/// The motion limits of criterion 3 (§IV) and the generator's feasibility parameters.
///
/// Sign convention: heights up, so `a_min` < 0 < `a_max` (the paper writes z̈_rmin for the
/// downward and z̈_rmax for the upward bound).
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

    /// Checks every field: finite; `v_max` > 0; −g < `a_min` < 0; `a_max` > 0;
    /// `accel_margin` ≥ 1; `touchdown_tolerance` ≥ 0; `max_touchdown_speed` ≥ 0;
    /// `decel_reserve` ∈ [0, 0.5).
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::error::check_positive("v_max", self.v_max)?;
        let g: T = lit(GRAVITY);
        if !(self.a_min < T::zero() && self.a_min > -g) {
            return Err(ConfigError::new(
                "a_min",
                self.a_min,
                "finite, < 0 and > -g",
            ));
        }
        crate::error::check_fields!(
            Positive("a_max", self.a_max),
            AtLeastOne("accel_margin", self.accel_margin),
            NonNegative("touchdown_tolerance", self.touchdown_tolerance),
            NonNegative("max_touchdown_speed", self.max_touchdown_speed),
        )?;
        // Both bounds finite: NaN and ±∞ fail the comparisons (no class test needed).
        if !(self.decel_reserve >= T::zero() && self.decel_reserve < lit(0.5)) {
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
