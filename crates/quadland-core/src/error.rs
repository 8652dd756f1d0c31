//! Errors shared by every module: configuration that breaks a bound, and bad run-time input.

use crate::scalar::{Real, to_f64};
use core::fmt;

/// A configuration value outside its admissible range.
///
/// `field` names the parameter (as spelled in the configuration struct), `bound` says what
/// it must satisfy, `value` is what was given (as `f64`, for the message).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfigError {
    /// The offending field, e.g. `"v_max"`.
    pub field: &'static str,
    /// The bound it broke, in words, e.g. `"finite and > 0"`.
    pub bound: &'static str,
    /// The value that was given.
    pub value: f64,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid `{}` = {}: must be {}",
            self.field, self.value, self.bound
        )
    }
}

impl core::error::Error for ConfigError {}

impl ConfigError {
    /// Builds the error for `field` with the given value and bound.
    pub fn new<T: Real>(field: &'static str, value: T, bound: &'static str) -> Self {
        Self {
            field,
            bound,
            value: to_f64(value),
        }
    }
}

/// `x` finite and > `lo` (a finite bound). Two comparisons, both false for NaN, not
/// `is_finite() && x > lo`: LLVM lowers that class test to integer arithmetic on the
/// bits, ≈ 60 B of a firmware's text for each check.
#[inline]
pub(crate) fn finite_above<T: Real>(x: T, lo: T) -> bool {
    x > lo && x <= T::MAX
}

/// `x` finite and ≥ `lo` (a finite bound), as [`finite_above`].
#[inline]
pub(crate) fn finite_at_least<T: Real>(x: T, lo: T) -> bool {
    x >= lo && x <= T::MAX
}

/// `Ok` if `value` is finite and strictly positive, else a [`ConfigError`] naming `field`.
pub fn check_positive<T: Real>(field: &'static str, value: T) -> Result<(), ConfigError> {
    if finite_above(value, T::zero()) {
        Ok(())
    } else {
        Err(ConfigError::new(field, value, "finite and > 0"))
    }
}

/// `Ok` if `value` is finite and ≥ 0, else a [`ConfigError`] naming `field`.
pub fn check_non_negative<T: Real>(field: &'static str, value: T) -> Result<(), ConfigError> {
    if finite_at_least(value, T::zero()) {
        Ok(())
    } else {
        Err(ConfigError::new(field, value, "finite and >= 0"))
    }
}

/// `Ok` if `value` is finite, else a [`ConfigError`] naming `field`.
pub fn check_finite<T: Real>(field: &'static str, value: T) -> Result<(), ConfigError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, value, "finite"))
    }
}

/// Bad run-time input to a `step`/`predict`/`update` call. The callee's state is unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputError {
    /// The time step was zero, negative, NaN or infinite.
    NonPositiveDt,
    /// A named input was NaN or infinite.
    NonFinite {
        /// Which input, e.g. `"accel"`.
        name: &'static str,
    },
    /// A named input was finite but beyond what its sensor can report (|value| > `limit`):
    /// one such sample would otherwise enter every filter's state.
    OutOfRange {
        /// Which input, e.g. `"accel"`.
        name: &'static str,
        /// The bound on its magnitude, in the input's unit.
        limit: u32,
    },
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonPositiveDt => write!(f, "`dt` must be finite and > 0"),
            Self::NonFinite { name } => write!(f, "`{name}` must be finite (got NaN or Inf)"),
            Self::OutOfRange { name, limit } => {
                write!(
                    f,
                    "`{name}` must be within ±{limit} (a sensor cannot report more)"
                )
            }
        }
    }
}

impl core::error::Error for InputError {}

/// `Ok` if `value` is finite and |value| ≤ `limit`.
pub fn check_bounded<T: Real>(name: &'static str, value: T, limit: u32) -> Result<(), InputError> {
    check_input(name, value)?;
    if value.abs() <= crate::scalar::lit(f64::from(limit)) {
        Ok(())
    } else {
        Err(InputError::OutOfRange { name, limit })
    }
}

/// `Ok` if `dt` is finite and > 0.
pub fn check_dt<T: Real>(dt: T) -> Result<(), InputError> {
    if finite_above(dt, T::zero()) {
        Ok(())
    } else {
        Err(InputError::NonPositiveDt)
    }
}

/// `Ok` if `value` is finite, else [`InputError::NonFinite`] naming `name`.
pub fn check_input<T: Real>(name: &'static str, value: T) -> Result<(), InputError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InputError::NonFinite { name })
    }
}
