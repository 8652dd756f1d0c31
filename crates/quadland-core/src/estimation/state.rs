//! The layout of the estimator's state, shared by the model (eq. 18) and the estimate
//! (eq. 19): x = [z, ż, s, c, ω, b] — vehicle height and velocity, the platform's
//! quadrature components s = A·sin φ, c = A·cos φ and frequency ω, and the accelerometer
//! bias b.

use nalgebra::{SMatrix, SVector};

/// Size of the state: [z, ż, s, c, ω, b].
pub const PLATFORM_STATES: usize = 6;
/// The state x = [z, ż, s, c, ω, b] of eq. (18) with the accelerometer bias b appended.
pub type PlatformVector<T> = SVector<T, PLATFORM_STATES>;
/// A 6 × 6 covariance of [`PlatformVector`].
pub type PlatformMatrix<T> = SMatrix<T, PLATFORM_STATES, PLATFORM_STATES>;
