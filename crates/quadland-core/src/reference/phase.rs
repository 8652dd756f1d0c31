//! The landing reference handed from trajectory generation (§IV) to tracking control (§III).

use crate::scalar::Real;

/// The phase of the time-optimal landing reference (eq. 15).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Phase {
    /// Ω1: full downward acceleration, z̈_r = z̈_rmin.
    Accelerate,
    /// Ω2: coasting at the downward velocity limit, z̈_r = 0 (ż_r = −ż_rmax).
    Coast,
    /// Ω3: full deceleration, z̈_r = z̈_rmax.
    Decelerate,
    /// Touched down: the reference follows the predicted platform.
    Landed,
    /// Not landing: the supervisor holds a height (hover-and-estimate, go-around).
    Hold,
    /// The supervisor's final descent: after the generator's touchdown on the flare point
    /// (`flare_height` above the platform), the reference closes the last centimetres at a
    /// constant relative speed until contact (see `lander`).
    Flare,
    /// The terminal descent above the flare height: the reference in the measured relative
    /// coordinate, braking along the profile that reaches `flare_speed` at `flare_height`
    /// (see `terminal`).
    Terminal,
}

impl Phase {
    /// Lower-case name, as used in logs and by the Python bindings.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Accelerate => "accelerate",
            Self::Coast => "coast",
            Self::Decelerate => "decelerate",
            Self::Landed => "landed",
            Self::Hold => "hold",
            Self::Flare => "flare",
            Self::Terminal => "terminal",
        }
    }
}

impl core::fmt::Display for Phase {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Reference position, velocity and acceleration (z_r, ż_r, z̈_r) with its phase.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Reference<T> {
    /// z_r, m.
    pub z: T,
    /// ż_r, m/s.
    pub z_dot: T,
    /// z̈_r, m/s².
    pub z_ddot: T,
    /// Which region of eq. (15) produced it.
    pub phase: Phase,
}

impl<T: Real> Reference<T> {
    /// A hold reference: stay at `z` with zero velocity and acceleration.
    pub fn hold(z: T) -> Self {
        Self {
            z,
            z_dot: T::zero(),
            z_ddot: T::zero(),
            phase: Phase::Hold,
        }
    }
}
