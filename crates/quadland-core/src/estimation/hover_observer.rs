//! A low-bandwidth height observer for hover-and-estimate, used before the UKF is started.
//!
//! The UKF (§V) converges only from a close initial state, so the supervisor first hovers
//! while it collects a window of data for [`crate::estimation::HoverInitializer`]. To hold height during that
//! window it needs ẑ, ẑ̇ without knowing the platform: this second-order complementary
//! filter integrates the accelerometer and corrects with the relative distance y at a
//! bandwidth ω_c well below the platform's frequency, so the platform's motion (which is
//! in y) barely reaches ẑ:
//!
//! ```text
//! e = y − ẑ;   ẑ̇ ← ẑ̇ + (a + ω_c²·e)·dt;   ẑ ← ẑ + (ẑ̇ + 2ζω_c·e)·dt
//! ```
//!
//! For y = z − A·sin(ωt) the platform term reaches ẑ attenuated by ≈ (ω_c/ω)² when ω ≫ ω_c
//! (a 0.1 m, 0.3 Hz heave through ω_c = 2π·0.05 rad/s leaves ≈ 3 mm); a constant
//! accelerometer bias b offsets ẑ by b/ω_c² (hover only needs a rough height).

use crate::error::{InputError, check_dt, check_input};
use crate::scalar::{Real, lit};

/// Second-order complementary filter on (y, a): the hover height observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverObserver<T> {
    z: T,
    z_dot: T,
    omega_c: T,
    initialized: bool,
}

impl<T: Real> HoverObserver<T> {
    /// A new observer with bandwidth `omega_c` (rad/s); it initialises on the first y.
    pub fn new(omega_c: T) -> Self {
        Self {
            z: T::zero(),
            z_dot: T::zero(),
            omega_c,
            initialized: false,
        }
    }

    /// Height estimate ẑ, m.
    pub fn z(&self) -> T {
        self.z
    }

    /// Velocity estimate ẑ̇, m/s.
    pub fn z_dot(&self) -> T {
        self.z_dot
    }

    /// `true` once a relative distance has been seen.
    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// Restarts from (z, ż).
    pub fn reset_to(&mut self, z: T, z_dot: T) {
        self.z = z;
        self.z_dot = z_dot;
        self.initialized = true;
    }

    /// One period: accelerometer `accel` (gravity removed), optional relative distance `y`.
    /// Bad input returns an error and changes nothing.
    pub fn step(&mut self, dt: T, accel: T, y: Option<T>) -> Result<(), InputError> {
        check_dt(dt)?;
        check_input("accel", accel)?;
        if let Some(y) = y {
            check_input("rel_distance", y)?;
        }
        if !self.initialized {
            match y {
                Some(y) => self.reset_to(y, T::zero()),
                None => return Ok(()),
            }
        }
        let e = y.map_or(T::zero(), |y| y - self.z);
        let wc = self.omega_c;
        let two_zeta: T = lit(2.0 * core::f64::consts::FRAC_1_SQRT_2);
        self.z_dot += (accel + wc * wc * e) * dt;
        self.z += (self.z_dot + two_zeta * wc * e) * dt;
        Ok(())
    }
}
