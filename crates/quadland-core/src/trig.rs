//! sin and cos of an `f32` in `f32` arithmetic only.
//!
//! `libm`'s `sinf`/`cosf` (musl's) reduce the argument and evaluate their polynomials in
//! `f64`. On a Cortex-M4F, whose FPU is single precision, every one of those operations is
//! a software routine (`__aeabi_dadd`, `__aeabi_dmul`, …): a `sinf` costs thousands of
//! instructions and the soft-double routines several kilobytes of flash. The `f32` path of
//! [`Real::sincos`](crate::Real::sincos) uses this kernel instead; `f64` keeps `libm`.
//!
//! The method is Cephes' `sinf`/`cosf` (S. L. Moshier, *Methods and Programs for
//! Mathematical Functions*, 1989): the octant j = ⌊x·4/π⌋ (rounded up to even), the
//! remainder r = x − j·π/4 in three parts (DP1 has 8 significant bits, so j·DP1 is exact
//! for j < 2¹⁶, i.e. |x| < 51 471), and a degree-7 (sin) or degree-8 (cos) minimax
//! polynomial on |r| ≤ π/4. Beyond 2¹⁶ octants the argument is first reduced modulo
//! 2π (exactly: [`rem_tau`], the remainder that `%` computes, by a shift-and-subtract on
//! the significands in `u32`, where `%` calls a routine whose 64-bit divisions a
//! Cortex-M4 runs in software); there, an `f32` argument's own spacing (ulp(x) ≥ 0.004 rad) is coarser
//! than anything the reduction adds.
//!
//! Accuracy (measured against `f64` `sin`/`cos` of the same `f32` argument, in this
//! module's tests): an absolute error of at most 2·2⁻²⁴ for |x| ≤ 8192 and at most
//! ulp(x) + 2·2⁻²⁴ above (measured: 1.24·2⁻²⁴, and 0.47·ulp(x) beyond 2·2⁻²⁴); non-finite
//! input gives NaN.

// The constants as Cephes prints them; the compiler rounds each to the nearest f32.
#![allow(clippy::excessive_precision)]

/// π/4 in three parts, DP1 + DP2 + DP3 (Cephes' `sinf.c`).
const DP1: f32 = 0.785_156_25;
const DP2: f32 = 2.418_756_484_985_351_562_5e-4;
const DP3: f32 = 3.774_894_977_445_941_08e-8;
/// 4/π.
const FOUR_OVER_PI: f32 = 1.273_239_544_735_162_7;
/// Octants up to which j·DP1 is exact (j < 2¹⁶).
const DIRECT_LIMIT: f32 = 51_471.0;

/// The sine polynomial on |r| ≤ π/4: r + r³·P(r²).
#[inline]
fn sin_poly(r: f32, z: f32) -> f32 {
    ((-1.951_529_589_1e-4 * z + 8.332_160_873_6e-3) * z - 1.666_665_461_1e-1) * z * r + r
}

/// The cosine polynomial on |r| ≤ π/4: 1 − r²/2 + r⁴·Q(r²).
#[inline]
fn cos_poly(z: f32) -> f32 {
    ((2.443_315_711_809_948e-5 * z - 1.388_731_625_493_765e-3) * z + 4.166_664_568_298_827e-2)
        * z
        * z
        - 0.5 * z
        + 1.0
}

/// (sin x, cos x), `f32` arithmetic only (see the module docs). NaN for non-finite `x`.
pub(crate) fn sin_cos_f32(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let mut a = x.abs();
    if a >= DIRECT_LIMIT {
        // Exact: the remainder of two floats is representable. 2π as an f32 is 1.7e-7
        // off; the phase error this adds is below ulp(x) for every such x.
        a = rem_tau(a);
    }
    // The octant, rounded up to even (the polynomials are centred on multiples of π/2).
    let mut j = (a * FOUR_OVER_PI) as u32;
    let mut y = j as f32;
    if j & 1 == 1 {
        j = j.wrapping_add(1);
        y += 1.0;
    }
    let j = j & 7;
    let r = ((a - y * DP1) - y * DP2) - y * DP3;
    let z = r * r;
    let (s, c) = (sin_poly(r, z), cos_poly(z));
    // sin(j·π/4 + r), cos(j·π/4 + r) for j ∈ {0, 2, 4, 6}.
    let (sin_a, cos_a) = match j {
        0 => (s, c),
        2 => (c, -s),
        4 => (-s, -c),
        _ => (-c, s),
    };
    // sin is odd, cos even.
    (if x < 0.0 { -sin_a } else { sin_a }, cos_a)
}

/// `a % TAU` for a finite `a` ≥ 2π (f32's 2π), exactly, in `u32` arithmetic (musl's
/// `fmodf` loop for this one divisor): with the significands m_a, m_τ (24 bits, the
/// implicit one included), m_a·2^(e_a − e_τ) mod m_τ by one conditional subtraction and a
/// shift per unit of exponent difference (at most 125), then normalised. The result is a
/// multiple of ulp(2π) = 2⁻²¹ below 2π, so it is 0 or a normal number.
fn rem_tau(a: f32) -> f32 {
    const TAU_BITS: u32 = core::f32::consts::TAU.to_bits();
    const TAU_EXP: u32 = TAU_BITS >> 23;
    const TAU_SIG: u32 = (TAU_BITS & 0x007f_ffff) | 0x0080_0000;
    let bits = a.to_bits();
    let mut exp = bits >> 23;
    let mut sig = (bits & 0x007f_ffff) | 0x0080_0000;
    // sig < 2·TAU_SIG < 2²⁵ throughout: each pass leaves sig < TAU_SIG, then doubles it.
    while exp > TAU_EXP {
        if sig >= TAU_SIG {
            sig -= TAU_SIG;
        }
        sig <<= 1;
        exp -= 1;
    }
    if sig >= TAU_SIG {
        sig -= TAU_SIG;
    }
    if sig == 0 {
        return 0.0;
    }
    while sig < 0x0080_0000 {
        sig <<= 1;
        exp -= 1;
    }
    f32::from_bits((exp << 23) | (sig & 0x007f_ffff))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spacing of f32 values at x.
    fn ulp(x: f32) -> f64 {
        let a = x.abs();
        (f32::from_bits(a.to_bits() + 1) - a) as f64
    }

    fn check(x: f32) -> (f64, f64) {
        let (s, c) = sin_cos_f32(x);
        let xd = x as f64;
        ((s as f64 - xd.sin()).abs(), (c as f64 - xd.cos()).abs())
    }

    /// The bound of the module docs: two f32 roundings of a result of magnitude ≤ 1 (the
    /// polynomials are accurate to below half of that), plus, past 8192, one ulp of the
    /// argument for the reduction.
    fn bound(x: f32) -> f64 {
        let eps = 2.0 * 2f64.powi(-24);
        if x.abs() <= 8192.0 { eps } else { eps + ulp(x) }
    }

    #[test]
    fn agrees_with_f64_on_a_dense_grid() {
        let mut worst = 0.0f64;
        // Every 1/1024 rad over ±64 rad, then sparser out to ±10⁶.
        let mut x = -64.0f32;
        while x <= 64.0 {
            let (es, ec) = check(x);
            worst = worst.max(es).max(ec);
            assert!(es <= bound(x) && ec <= bound(x), "x = {x}: {es:e} {ec:e}");
            x += 1.0 / 1024.0;
        }
        let mut worst_far = 0.0f64;
        let mut x = 64.0f32;
        while x < 1.0e6 {
            for v in [x, -x] {
                let (es, ec) = check(v);
                assert!(es <= bound(v) && ec <= bound(v), "x = {v}: {es:e} {ec:e}");
                if v.abs() <= 8192.0 {
                    worst = worst.max(es).max(ec);
                } else {
                    worst_far = worst_far.max((es.max(ec) - 2.0 * 2f64.powi(-24)) / ulp(v));
                }
            }
            x *= 1.000_37;
        }
        extern crate std;
        std::println!(
            "worst |error| for |x| <= 8192: {worst:.3e} ({:.2} x 2^-24); past 8192 at most {worst_far:.3} ulp(x) beyond 2 x 2^-24",
            worst / 2f64.powi(-24)
        );
        assert!(worst > 0.0, "the comparison measured nothing");
    }

    #[test]
    fn exact_points_and_symmetry() {
        assert_eq!(sin_cos_f32(0.0), (0.0, 1.0));
        let (s, c) = sin_cos_f32(core::f32::consts::FRAC_PI_2);
        assert!((s - 1.0).abs() <= f32::EPSILON && c.abs() <= 1e-7);
        for x in [0.3f32, 1.7, 4.0, 100.5, 60_000.0] {
            let (s, c) = sin_cos_f32(x);
            let (sn, cn) = sin_cos_f32(-x);
            assert_eq!((sn, cn), (-s, c));
        }
    }

    #[test]
    fn non_finite_gives_nan() {
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let (s, c) = sin_cos_f32(x);
            assert!(s.is_nan() && c.is_nan());
        }
    }

    /// [`rem_tau`] is the exact remainder: the same bits as `%` for every exponent from
    /// 2π to f32::MAX (a pseudo-random significand at each, and the ends of each binade).
    #[test]
    fn rem_tau_is_the_remainder_bit_for_bit() {
        let tau = core::f32::consts::TAU;
        let mut state = 0x9e37_79b9u32;
        let mut n = 0;
        for exp in (tau.to_bits() >> 23)..255 {
            for _ in 0..64 {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                for sig in [state & 0x007f_ffff, 0, 0x007f_ffff] {
                    let a = f32::from_bits((exp << 23) | sig);
                    if a >= tau {
                        assert_eq!(rem_tau(a).to_bits(), (a % tau).to_bits(), "a = {a:e}");
                        n += 1;
                    }
                }
            }
        }
        assert_eq!(rem_tau(tau), 0.0);
        assert!(n > 20_000, "{n} cases");
    }

    #[test]
    fn bounded_for_huge_arguments() {
        for x in [1.0e7f32, 3.4e38, -2.0e20, 16_777_217.0] {
            let (s, c) = sin_cos_f32(x);
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x}: {s} {c}");
        }
    }
}
