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

/// The bound a [`check_table`] entry enforces on its value (and the words its error
/// gives).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Bound {
    /// Finite and > 0, "finite and > 0": [`check_positive`].
    Positive,
    /// Finite and ≥ 0, "finite and >= 0": [`check_non_negative`].
    NonNegative,
    /// Finite and ≥ 1, "finite and >= 1".
    AtLeastOne,
}

impl Bound {
    /// Whether `x` satisfies the bound (the comparisons of [`check_positive`],
    /// [`check_non_negative`], or [`finite_at_least`] with 1).
    #[inline]
    fn holds<T: Real>(self, x: T) -> bool {
        match self {
            Self::Positive => finite_above(x, T::zero()),
            Self::NonNegative => finite_at_least(x, T::zero()),
            Self::AtLeastOne => finite_at_least(x, T::one()),
        }
    }

    /// The bound in words, as its error gives it.
    fn text(self) -> &'static str {
        match self {
            Self::Positive => "finite and > 0",
            Self::NonNegative => "finite and >= 0",
            Self::AtLeastOne => "finite and >= 1",
        }
    }
}

/// Checks `values[i]` against `rules[i] = (field, bound)` in order; the first that fails
/// gives `ConfigError::new(field, value, bound.text())`, the error [`check_positive`] &
/// co. give: a run of such checks and one `check_table` return the same first error.
///
/// Why a table: each inlined `check_*` call costs ≈ 64 B of a firmware's text (two
/// compares, and an error path storing field, bound and value and converting the value to
/// `f64`); here a check is an entry of a constant table (the field and its bound, 12 B on
/// a 32-bit target) and a copy of the value, and the error path exists once. It pays where
/// a configuration is checked at run time: `GeneratorConfig::validate` (every plan) and
/// `NoiseDensities::validate` (every start of the UKF). Where the checks run on a
/// configuration the compiler knows (a firmware's constant `LanderConfig`, checked by
/// `Lander::new_in`) they fold away when written out, and a table would not (measured on
/// the Cortex-M4F firmware, `scripts/firmware-qemu.sh`: the ARC's, the landing window's and
/// the sigma points' checks as tables cost 76, 332 and 76 B). Write it with
/// [`check_fields!`].
#[inline(never)]
pub(crate) fn check_table<T: Real>(
    rules: &[(&'static str, Bound)],
    values: &[T],
) -> Result<(), ConfigError> {
    for (&(field, bound), &value) in rules.iter().zip(values) {
        if !bound.holds(value) {
            return Err(ConfigError::new(field, value, bound.text()));
        }
    }
    Ok(())
}

/// `check_fields!(Positive("dt", self.dt), NonNegative("latency", self.latency), …)`:
/// [`check_table`] over these entries, in this order (the rules as one constant table,
/// the values as an array).
macro_rules! check_fields {
    ($($bound:ident($field:expr, $value:expr)),+ $(,)?) => {
        $crate::error::check_table(
            &[$(($field, $crate::error::Bound::$bound)),+],
            &[$($value),+],
        )
    };
}
pub(crate) use check_fields;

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

/// `Ok` if `value` is finite and |value| ≤ `limit`. (Out of line with the `small-code` feature, as
/// [`check_input`].)
#[cfg_attr(feature = "small-code", inline(never))]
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
///
/// Out of line with the `small-code` feature: the step functions call it at some twenty places,
/// and inlined, each test with its error cost more text than the call (512 B of the
/// Cortex-M4F firmware's, measured; the host's code generation is unchanged).
#[cfg_attr(feature = "small-code", inline(never))]
pub fn check_input<T: Real>(name: &'static str, value: T) -> Result<(), InputError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(InputError::NonFinite { name })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The run of `?`-checks a table replaces.
    fn one_by_one(v: [f64; 6]) -> Result<(), ConfigError> {
        check_positive("a", v[0])?;
        check_non_negative("b", v[1])?;
        if !finite_at_least(v[2], 1.0) {
            return Err(ConfigError::new("c", v[2], "finite and >= 1"));
        }
        check_non_negative("d", v[3])?;
        check_positive("e", v[4])?;
        if !finite_at_least(v[5], 1.0) {
            return Err(ConfigError::new("f", v[5], "finite and >= 1"));
        }
        Ok(())
    }

    fn table(v: [f64; 6]) -> Result<(), ConfigError> {
        check_fields!(
            Positive("a", v[0]),
            NonNegative("b", v[1]),
            AtLeastOne("c", v[2]),
            NonNegative("d", v[3]),
            Positive("e", v[4]),
            AtLeastOne("f", v[5]),
        )
    }

    /// Every entry against every kind of value: the same first error (field, bound and
    /// value bits), or both `Ok`.
    #[test]
    fn a_table_gives_the_first_error_of_the_checks_in_order() {
        let probes = [
            f64::NAN,
            f64::NEG_INFINITY,
            -1.0,
            -0.0,
            0.0,
            0.5,
            1.0,
            2.0,
            f64::MAX,
            f64::INFINITY,
        ];
        let good = [1.0, 0.0, 1.0, 2.0, 0.5, 3.0];
        for i in 0..good.len() {
            for &p in &probes {
                for &q in &probes {
                    let mut v = good;
                    v[i] = p;
                    v[(i + 1) % good.len()] = q;
                    let (a, b) = (one_by_one(v), table(v));
                    match (a, b) {
                        (Ok(()), Ok(())) => {}
                        (Err(x), Err(y)) => {
                            assert_eq!((x.field, x.bound), (y.field, y.bound), "{v:?}");
                            assert_eq!(x.value.to_bits(), y.value.to_bits(), "{v:?}");
                        }
                        (x, y) => panic!("{v:?}: {x:?} vs {y:?}"),
                    }
                }
            }
        }
        assert!(table(good).is_ok());
    }
}
