//! The motion-estimation output (eq. 19) with its uncertainty.
//!
//! From the UKF state x = [z, ż, s, c, ω, b] (eq. 18 with the accelerometer bias b) and
//! covariance P:
//! ẑ = x1, ż̂ = x2, ẑ_d = x3, ż̂_d = x4·x5, z̈̂_d = −x3·x5², amplitude A = √(x3² + x4²),
//! phase ψ = atan2(x3, x4) (so that z_d = A·sin ψ).
//!
//! b̂ = x6. Standard deviations: σ of z, ż, z_d, ω and b are the square roots of the
//! diagonal of P.
//! σ of ż_d, z̈_d, A and ψ are first-order (linearised) propagations σ_g² = ∇gᵀ P ∇g with
//! ∇(x4x5) = `[0, 0, 0, x5, x4, 0]`, ∇(−x3x5²) = `[0, 0, −x5², 0, −2x3x5, 0]`,
//! ∇A = `[0, 0, x3/A, x4/A, 0, 0]`, ∇ψ = `[0, 0, x4/A², −x3/A², 0, 0]`. At A = 0 the amplitude and phase gradients are undefined:
//! then σ_A = √max(P33, P44) and σ_ψ = π/√3 (the σ of a uniformly unknown phase).

use crate::estimation::PlatformState;
use crate::estimation::{PlatformMatrix, PlatformVector};
use crate::scalar::{Real, lit};

/// Eq. (19) outputs of the motion estimator with standard deviations.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MotionEstimate<T> {
    /// ẑ = x1, UAV height relative to the platform's mean height, m.
    pub z: T,
    /// ż̂ = x2, UAV vertical velocity, m/s.
    pub z_dot: T,
    /// ẑ_d = x3, platform height, m.
    pub zd: T,
    /// ż̂_d = x4·x5, platform velocity, m/s.
    pub zd_dot: T,
    /// z̈̂_d = −x3·x5², platform acceleration, m/s².
    pub zd_ddot: T,
    /// Platform amplitude A = √(x3² + x4²), m.
    pub amplitude: T,
    /// Platform phase ψ = atan2(x3, x4) ∈ (−π, π], rad (z_d = A sin ψ).
    pub phase: T,
    /// ω̂ = x5, rad/s.
    pub omega: T,
    /// σ of z, m (√P11).
    pub sigma_z: T,
    /// σ of ż, m/s (√P22).
    pub sigma_z_dot: T,
    /// σ of z_d, m (√P33).
    pub sigma_zd: T,
    /// σ of ż_d, m/s (first order).
    pub sigma_zd_dot: T,
    /// σ of z̈_d, m/s² (first order).
    pub sigma_zd_ddot: T,
    /// σ of the amplitude, m (first order).
    pub sigma_amplitude: T,
    /// σ of the phase, rad (first order).
    pub sigma_phase: T,
    /// σ of ω, rad/s (√P55).
    pub sigma_omega: T,
    /// b̂ = x6, the accelerometer bias, m/s² (measured = true + b).
    pub accel_bias: T,
    /// σ of the bias, m/s² (√P66).
    pub sigma_accel_bias: T,
    /// The platform part (x3, x4, x5) for prediction ahead (§IV).
    pub platform: PlatformState<T>,
}

/// √(gᵀPg) for a gradient g = (0, 0, g3, g4, g5, 0): only the (s, c, ω) block of P
/// enters (every gradient of eq. 19's platform outputs is zero elsewhere).
fn quad<T: Real>(g: [T; 3], p: &PlatformMatrix<T>) -> T {
    let e = |i: usize, j: usize| p.get((i, j)).copied().unwrap_or(T::zero());
    let [a, b, c] = g;
    let two: T = lit(2.0);
    let v = a * a * e(2, 2)
        + b * b * e(3, 3)
        + c * c * e(4, 4)
        + two * (a * b * e(3, 2) + a * c * e(4, 2) + b * c * e(4, 3));
    v.max(T::zero()).sqrt()
}

impl<T: Real> MotionEstimate<T> {
    /// The estimate of state `x` = [z, ż, s, c, ω, b] with covariance `p` (eq. 19).
    pub fn from_state(x: &PlatformVector<T>, p: &PlatformMatrix<T>) -> Self {
        let (x1, x2, x3, x4, x5) = (x.x, x.y, x.z, x.w, x.a);
        let platform = PlatformState::new(x3, x4, x5);
        let d = p.diagonal();
        let sd = |v: T| v.max(T::zero()).sqrt();
        let zero = T::zero();
        let amplitude = platform.amplitude();
        let (sigma_amplitude, sigma_phase) = if amplitude > zero {
            let a2 = amplitude * amplitude;
            let ga = [x3 / amplitude, x4 / amplitude, zero];
            let gp = [x4 / a2, -x3 / a2, zero];
            (quad(ga, p), quad(gp, p))
        } else {
            (sd(d.z.max(d.w)), T::pi() / lit::<T>(3.0).sqrt())
        };
        let gv = [zero, x5, x4];
        let gacc = [-x5 * x5, zero, -lit::<T>(2.0) * x3 * x5];
        Self {
            z: x1,
            z_dot: x2,
            zd: platform.zd(),
            zd_dot: platform.zd_dot(),
            zd_ddot: platform.zd_ddot(),
            amplitude,
            phase: platform.phase(),
            omega: x5,
            sigma_z: sd(d.x),
            sigma_z_dot: sd(d.y),
            sigma_zd: sd(d.z),
            sigma_zd_dot: quad(gv, p),
            sigma_zd_ddot: quad(gacc, p),
            sigma_amplitude,
            sigma_phase,
            sigma_omega: sd(d.a),
            accel_bias: x.b,
            sigma_accel_bias: sd(d.b),
            platform,
        }
    }

    /// The relative distance ẑ − ẑ_d, m (the predicted measurement y = x1 − x3).
    pub fn relative_distance(&self) -> T {
        self.z - self.zd
    }
}
