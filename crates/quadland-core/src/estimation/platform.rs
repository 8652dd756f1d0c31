//! The platform part of the state (x3, x4, x5 of eq. 18) and its prediction.
//!
//! With a single sinusoid z_d(t) = A·sin(ωt + φ) (eq. 3, n = 1) the state is
//! s = A·sin(ωt + φ) = x3, c = A·cos(ωt + φ) = x4 and ω = x5. Eq. (19) gives the motion:
//! z_d = s, ż_d = c·ω, z̈_d = −s·ω². Predicting ahead by τ rotates (s, c) by the angle ω·τ,
//! which is how the paper (§IV) builds the future platform motion from the current estimate.

use crate::scalar::Real;

/// The platform's sinusoid as estimated: x3 = s, x4 = c, x5 = ω (eq. 18).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlatformState<T> {
    /// x3 = A·sin(ωt + φ): the platform height z_d, m.
    pub s: T,
    /// x4 = A·cos(ωt + φ), m.
    pub c: T,
    /// x5 = ω, the angular frequency, rad/s.
    pub omega: T,
}

/// Platform height, velocity and acceleration at one instant (eq. 19).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlatformMotion<T> {
    /// z_d, m.
    pub zd: T,
    /// ż_d, m/s.
    pub zd_dot: T,
    /// z̈_d, m/s².
    pub zd_ddot: T,
}

impl<T: Real> PlatformState<T> {
    /// A platform state from its components.
    pub fn new(s: T, c: T, omega: T) -> Self {
        Self { s, c, omega }
    }

    /// A platform at rest at its mean height (zero amplitude).
    pub fn stationary() -> Self {
        Self {
            s: T::zero(),
            c: T::zero(),
            omega: T::zero(),
        }
    }

    /// `true` when s, c and ω are all finite.
    pub fn is_finite(&self) -> bool {
        self.s.is_finite() && self.c.is_finite() && self.omega.is_finite()
    }

    /// z_d = x3 (eq. 19).
    pub fn zd(&self) -> T {
        self.s
    }

    /// ż_d = x4·x5 (eq. 19).
    pub fn zd_dot(&self) -> T {
        self.c * self.omega
    }

    /// z̈_d = −x3·x5² (eq. 19).
    pub fn zd_ddot(&self) -> T {
        -self.s * self.omega * self.omega
    }

    /// Height, velocity and acceleration now (eq. 19).
    pub fn motion(&self) -> PlatformMotion<T> {
        PlatformMotion {
            zd: self.zd(),
            zd_dot: self.zd_dot(),
            zd_ddot: self.zd_ddot(),
        }
    }

    /// `true` for a deck at rest: ω = 0 (at height s) or s = c = 0 (at its mean). Then
    /// [`Self::advanced`] leaves the state as it is (sin 0 = 0, cos 0 = 1; s = c = 0 rotates
    /// to 0), up to the sign of a zero.
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    pub fn is_still(&self) -> bool {
        self.omega == T::zero() || (self.s == T::zero() && self.c == T::zero())
    }

    /// Amplitude A = √(s² + c²), m.
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    pub fn amplitude(&self) -> T {
        (self.s * self.s + self.c * self.c).sqrt()
    }

    /// Phase ωt + φ = atan2(s, c), rad, in (−π, π].
    pub fn phase(&self) -> T {
        self.s.atan2(self.c)
    }

    /// Peak platform acceleration A·ω², m/s².
    pub fn peak_acceleration(&self) -> T {
        self.amplitude() * self.omega * self.omega
    }

    /// Peak platform speed A·|ω|, m/s.
    pub fn peak_speed(&self) -> T {
        self.amplitude() * self.omega.abs()
    }

    /// The state `tau` seconds ahead: (s, c) rotated by the angle ω·τ, ω unchanged.
    /// Exact for the sinusoid; `tau` may be negative.
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    pub fn advanced(&self, tau: T) -> Self {
        let (sn, cs) = (self.omega * tau).sincos();
        Self {
            s: cs * self.s + sn * self.c,
            c: -sn * self.s + cs * self.c,
            omega: self.omega,
        }
    }

    /// The predicted motion `tau` seconds ahead (the paper's future ẑ_d, ż̂_d, z̈̂_d, §IV).
    pub fn motion_at(&self, tau: T) -> PlatformMotion<T> {
        self.advanced(tau).motion()
    }
}
