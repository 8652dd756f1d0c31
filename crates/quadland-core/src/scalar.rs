//! The scalar abstraction: every algorithm is generic over `f32` (firmware) and `f64`
//! (simulation, Python).

use nalgebra::RealField;

/// A real scalar usable by every quadland algorithm: `f32` or `f64`.
///
/// Blanket-implemented for every `nalgebra::RealField + Copy`; the maths comes from
/// `libm` in `no_std` builds.
pub trait Real: RealField + Copy {}

impl<T: RealField + Copy> Real for T {}

/// Standard gravity g in m/s², the `g` of eqs. (1) and (4).
pub const GRAVITY: f64 = 9.81;

/// Converts an `f64` constant into `T` (exact for `f64`, rounded for `f32`).
#[inline]
pub fn lit<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Converts `x` to `f64` (for messages and logs). Never fails for `f32`/`f64`.
#[inline]
pub fn to_f64<T: Real>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}
