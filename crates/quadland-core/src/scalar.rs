//! The scalar abstraction: every algorithm is generic over `f32` (firmware) and `f64`
//! (simulation, Python).

use nalgebra::RealField;

/// A real scalar usable by every quadland algorithm: `f32` or `f64`.
///
/// Implemented for `f32` and `f64`. The maths comes from `libm` in `no_std` builds
/// (through nalgebra's `RealField`), except [`Real::sincos`] in `f32`.
pub trait Real: RealField + Copy {
    /// (sin x, cos x). `f64`: `libm`'s `sin` and `cos`. `f32`: an `f32`-only kernel
    /// (Cephes' `sinf`/`cosf`), because `libm`'s `sinf` computes in `f64`, which a
    /// single-precision FPU (the Cortex-M4F's) runs in software: within 2·2⁻²⁴ of the
    /// exact values for |x| ≤ 8192, within one more ulp(x) above, NaN for non-finite x.
    fn sincos(self) -> (Self, Self);

    /// cos x, as [`Real::sincos`] computes it.
    fn cosine(self) -> Self {
        self.sincos().1
    }

    /// A count (of samples, bins, grid points) as a scalar: `n as f32` or `n as f64`,
    /// exact below 2²⁴ (no detour through `f64`, which `f32` firmware would emulate).
    fn from_count(n: usize) -> Self;

    /// A non-negative value as a count: truncated, saturating, 0 for NaN (Rust's `as`).
    fn to_count(self) -> usize;

    /// 0, as a constant: blank buffers are then compile-time constants (all zero bytes),
    /// which the compiler writes with a `memset` straight into their place instead of
    /// building them on the stack first.
    const ZERO: Self;

    /// The largest finite value (`f32::MAX`, `f64::MAX`): `0 < x ≤ MAX` is "finite and
    /// positive" in two comparisons.
    const MAX: Self;
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    const MAX: f32 = f32::MAX;

    fn sincos(self) -> (f32, f32) {
        crate::trig::sin_cos_f32(self)
    }

    fn from_count(n: usize) -> f32 {
        n as f32
    }

    fn to_count(self) -> usize {
        self as usize
    }
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    const MAX: f64 = f64::MAX;

    fn sincos(self) -> (f64, f64) {
        nalgebra::ComplexField::sin_cos(self)
    }

    fn cosine(self) -> f64 {
        nalgebra::ComplexField::cos(self)
    }

    fn from_count(n: usize) -> f64 {
        n as f64
    }

    fn to_count(self) -> usize {
        self as usize
    }
}

/// Standard gravity g in m/s², the `g` of eqs. (1) and (4).
pub const GRAVITY: f64 = 9.81;

/// Converts an `f64` constant into `T` (exact for `f64`, rounded for `f32`).
#[inline]
pub fn lit<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Converts `x` to `f64` (for messages and logs). Never fails for `f32`/`f64`.
///
/// Out of line with the `small-code` feature (on an FPU without doubles, the Cortex-M4F's,
/// a software conversion, `__aeabi_f2d`, at every error it builds: inlined, each cost more
/// text than the call); inlined otherwise.
#[cfg_attr(feature = "small-code", inline(never))]
#[cfg_attr(not(feature = "small-code"), inline)]
pub fn to_f64<T: Real>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}
