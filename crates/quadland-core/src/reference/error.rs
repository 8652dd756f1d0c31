//! Why the reference cannot be produced: input errors, infeasible estimates (§IV).

use crate::error::{ConfigError, InputError};
use core::fmt;

/// Why a landing is infeasible for the current estimate (see [`GeneratorError::Infeasible`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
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

/// Errors of [`TrajectoryGenerator`](crate::reference::TrajectoryGenerator). On every error the generator's state is unchanged.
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
    /// Invalid limits passed to [`plan_landing`](crate::reference::plan_landing).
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
