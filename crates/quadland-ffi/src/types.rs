//! What a step returns and what the loop reports, as C types: the mode, the reason of a
//! mode change, the command and the diagnostics.

use quadland_core::{Diagnostics, InfeasibleReason, Mode, Reason};

/// The supervisor's mode ([`quadland_core::Mode`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuadlandMode {
    /// Holding height while the estimator converges (and waiting for a request).
    Hover = 0,
    /// Flying the landing reference.
    Landing = 1,
    /// Contact: the thrust ramps down.
    Touchdown = 2,
    /// Landed, motors at idle.
    Off = 3,
    /// Go-around: climbing back to the safe height.
    Abort = 4,
}

impl From<Mode> for QuadlandMode {
    fn from(m: Mode) -> Self {
        match m {
            Mode::Hover => Self::Hover,
            Mode::Landing => Self::Landing,
            Mode::Touchdown => Self::Touchdown,
            Mode::Off => Self::Off,
            Mode::Abort => Self::Abort,
        }
    }
}

/// Why the mode changed ([`quadland_core::Reason`]); `quadland_reason_text` gives the
/// words.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuadlandReason {
    /// No mode change yet.
    None = 0,
    /// Landing requested and estimate consistent.
    LandingStarted = 1,
    /// Contact with the platform.
    Contact = 2,
    /// The thrust ramp is complete.
    MotorsOff = 3,
    /// Mean NIS over its threshold.
    NisInconsistent = 4,
    /// No relative distance for `measurement_timeout`.
    MeasurementTimeout = 5,
    /// Estimator numerical fault.
    EstimatorFault = 6,
    /// Go-around complete, re-estimating.
    ClimbComplete = 7,
    /// Measured clearance below the floor outside a landing.
    ClearanceLow = 8,
    /// Contact not confirmed: airborne in the thrust ramp.
    ContactNotConfirmed = 9,
    /// Relative velocity became too uncertain to continue the landing.
    RelativeVelocityLost = 10,
    /// Infeasible: a_max <= accel_margin·A·ω².
    InfeasibleDecelerationTooLow = 100,
    /// Infeasible: platform peak speed A·ω >= v_max.
    InfeasiblePlatformTooFast = 101,
    /// Infeasible: the vehicle is below the predicted platform.
    InfeasibleBelowPlatform = 102,
    /// Infeasible: full deceleration cannot stop above the platform.
    InfeasibleCannotStopAbovePlatform = 103,
    /// Infeasible: initial velocity outside |ż| <= v_max.
    InfeasibleVelocityOutOfBounds = 104,
    /// Infeasible: a non-finite intermediate result.
    InfeasibleNumericalFailure = 105,
    /// A reason this version of the C ABI does not enumerate (the text names it).
    Other = 255,
}

impl From<Reason> for QuadlandReason {
    fn from(r: Reason) -> Self {
        match r {
            Reason::LandingStarted => Self::LandingStarted,
            Reason::Contact => Self::Contact,
            Reason::MotorsOff => Self::MotorsOff,
            Reason::NisInconsistent => Self::NisInconsistent,
            Reason::MeasurementTimeout => Self::MeasurementTimeout,
            Reason::EstimatorFault => Self::EstimatorFault,
            Reason::ClimbComplete => Self::ClimbComplete,
            Reason::ClearanceLow => Self::ClearanceLow,
            Reason::ContactNotConfirmed => Self::ContactNotConfirmed,
            Reason::RelativeVelocityLost => Self::RelativeVelocityLost,
            Reason::Infeasible(i) => match i {
                InfeasibleReason::DecelerationTooLow => Self::InfeasibleDecelerationTooLow,
                InfeasibleReason::PlatformTooFast => Self::InfeasiblePlatformTooFast,
                InfeasibleReason::BelowPlatform => Self::InfeasibleBelowPlatform,
                InfeasibleReason::CannotStopAbovePlatform => {
                    Self::InfeasibleCannotStopAbovePlatform
                }
                InfeasibleReason::VelocityOutOfBounds => Self::InfeasibleVelocityOutOfBounds,
                InfeasibleReason::NumericalFailure => Self::InfeasibleNumericalFailure,
                _ => Self::Other,
            },
            _ => Self::Other,
        }
    }
}

/// What one step returns ([`quadland_core::Command`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandCommand {
    /// Thrust command u, N (within the ARC's [u_min, u_max]).
    pub thrust: f32,
    /// Mode after this step.
    pub mode: QuadlandMode,
    /// `true` when the mode changed in this step (`from`, `reason` are then set).
    pub changed: bool,
    /// The mode before the change (the mode after the step when `changed` is false).
    pub from: QuadlandMode,
    /// Why the mode changed (`QUADLAND_REASON_NONE` when it did not).
    pub reason: QuadlandReason,
}

/// What the loop computed in the last step beside the command
/// ([`quadland_core::Diagnostics`]), for telemetry and logs. Heights are up, m; velocities
/// m/s. A quantity that is not available reads NaN (its flag says so where one exists).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadlandDiagnostics {
    /// Reference height z_r, m.
    pub reference_z: f32,
    /// Reference velocity ż_r, m/s.
    pub reference_z_dot: f32,
    /// Reference acceleration z̈_r, m/s².
    pub reference_z_ddot: f32,
    /// Estimated height ẑ, m.
    pub z: f32,
    /// Estimated vertical velocity, m/s.
    pub z_dot: f32,
    /// Estimated platform height ẑ_d, m.
    pub zd: f32,
    /// Estimated platform velocity, m/s.
    pub zd_dot: f32,
    /// Estimated platform amplitude Â, m.
    pub amplitude: f32,
    /// Estimated platform frequency ω̂, rad/s.
    pub omega: f32,
    /// Estimated accelerometer bias, m/s².
    pub accel_bias: f32,
    /// `true` once the UKF runs (after the hover window).
    pub estimator_ready: bool,
    /// Mean NIS over the monitor's window (NaN before it has data).
    pub nis_mean: f32,
    /// `true` when a landing request waits (`quadland_waiting_text` says why).
    pub waiting: bool,
    /// `true` when the relative observer runs (`relative_*` are then set).
    pub relative_valid: bool,
    /// Relative distance from the relative observer, m.
    pub relative_y: f32,
    /// Relative velocity from the relative observer, m/s.
    pub relative_y_dot: f32,
    /// σ of that relative velocity, m/s.
    pub relative_sigma_y_dot: f32,
    /// Range latency the estimators compensate, s.
    pub range_latency: f32,
    /// `true` once the hover has measured the range latency (`latency*` are then set).
    pub latency_valid: bool,
    /// Measured range latency, s.
    pub latency: f32,
    /// Its σ, s.
    pub latency_sigma: f32,
    /// ARC's θ̂ (m/k_G), kg (NaN when the ARC did not run this step).
    pub theta_hat: f32,
}

impl From<&Diagnostics<f32>> for QuadlandDiagnostics {
    fn from(d: &Diagnostics<f32>) -> Self {
        let e = &d.estimate;
        let r = d.relative;
        let l = d.latency;
        Self {
            reference_z: d.reference.z,
            reference_z_dot: d.reference.z_dot,
            reference_z_ddot: d.reference.z_ddot,
            z: e.z,
            z_dot: e.z_dot,
            zd: e.zd,
            zd_dot: e.zd_dot,
            amplitude: e.amplitude,
            omega: e.omega,
            accel_bias: e.accel_bias,
            estimator_ready: d.estimator_ready,
            nis_mean: d.nis_mean,
            waiting: d.waiting.is_some(),
            relative_valid: r.is_some(),
            relative_y: r.map_or(f32::NAN, |r| r.y),
            relative_y_dot: r.map_or(f32::NAN, |r| r.y_dot),
            relative_sigma_y_dot: r.map_or(f32::NAN, |r| r.sigma_y_dot),
            range_latency: d.range_latency,
            latency_valid: l.is_some(),
            latency: l.map_or(f32::NAN, |l| l.latency),
            latency_sigma: l.map_or(f32::NAN, |l| l.sigma),
            theta_hat: d.control.map_or(f32::NAN, |c| c.theta_hat),
        }
    }
}
