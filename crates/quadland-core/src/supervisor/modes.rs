//! The supervisor's vocabulary — modes, reasons, what a step returns — and its state
//! machine: [`State`] holds each mode's data in the mode's variant, so that (for example) a
//! flare height without a landing, or a thrust ramp outside touchdown, cannot be
//! represented.

use crate::control::ArcOutput;
use crate::error::{ConfigError, InputError};
use crate::estimation::{
    HoverInitError, LatencyEstimate, MotionEstimate, RelativeState, ScalarInnovation,
};
use crate::reference::{InfeasibleReason, Plan, Reference, TerminalDescent, TrajectoryGenerator};
use crate::scalar::Real;
use crate::supervisor::{NotConsistent, WindowRefusal};
use core::fmt;

/// The supervisor's mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Mode {
    /// Hover-and-estimate: hold height while the estimate converges.
    Hover,
    /// The time-optimal reference is active.
    Landing,
    /// Contact detected: thrust ramps down.
    Touchdown,
    /// Landed, thrust at idle.
    Off,
    /// Go-around: climbing to the safe height.
    Abort,
}

impl Mode {
    /// Lower-case name for logs and bindings.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Hover => "hover",
            Self::Landing => "landing",
            Self::Touchdown => "touchdown",
            Self::Off => "off",
            Self::Abort => "abort",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why the mode changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Reason {
    /// A pending landing request met a consistent estimate and a feasible plan.
    LandingStarted,
    /// Contact with the platform detected.
    Contact,
    /// The thrust ramp reached idle.
    MotorsOff,
    /// The mean NIS over the window exceeded its threshold.
    NisInconsistent,
    /// No relative distance for longer than `measurement_timeout`.
    MeasurementTimeout,
    /// The generator reported the landing infeasible.
    Infeasible(InfeasibleReason),
    /// The UKF failed numerically (e.g. a covariance lost positive definiteness).
    EstimatorFault,
    /// The go-around reached the safe height.
    ClimbComplete,
    /// Outside a landing the measured relative distance fell below `clearance_floor`.
    ClearanceLow,
    /// The touchdown's thrust ramp showed the vehicle airborne (its acceleration followed
    /// the thrust): the contact was declared above the deck, and the landing resumes.
    ContactNotConfirmed,
    /// During a landing with the terminal descent on, the relative-state observer's σ(ẏ)
    /// grew until `flare_speed` + 2·σ(ẏ) exceeds twice the soft bound
    /// (2·`window.quiescent_speed`): a contact at 2σ would be hard. A wave group, or a
    /// range burst over a steep deck, after the landing started.
    RelativeVelocityLost,
}

impl Reason {
    /// A short description for logs.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::LandingStarted => "landing requested and estimate consistent",
            Self::Contact => "contact with the platform",
            Self::MotorsOff => "thrust ramp complete",
            Self::NisInconsistent => "estimate inconsistent (mean NIS over threshold)",
            Self::MeasurementTimeout => "relative distance lost (timeout)",
            Self::Infeasible(r) => r.as_str(),
            Self::EstimatorFault => "estimator numerical fault",
            Self::ClimbComplete => "go-around complete, re-estimating",
            Self::ClearanceLow => "measured clearance below the floor outside a landing",
            Self::ContactNotConfirmed => "contact not confirmed: airborne in the thrust ramp",
            Self::RelativeVelocityLost => {
                "relative velocity became too uncertain to continue the landing"
            }
        }
    }
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A mode change, reported in the [`Command`] of the step that made it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ModeChange {
    /// Mode before the step.
    pub from: Mode,
    /// Mode after the step.
    pub to: Mode,
    /// Why.
    pub reason: Reason,
}

/// Why a landing request has not started yet.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Waiting {
    /// The hover window is still filling; the UKF is not running yet.
    CollectingHoverData,
    /// The hover window is full but no initial state could be fitted yet.
    HoverFitFailed(HoverInitFailure),
    /// The relative distance has been missing for longer than `measurement_timeout`.
    NoMeasurements,
    /// The §VI-D consistency test has not passed.
    NotConsistent(NotConsistent),
    /// The generator finds the landing infeasible on the current estimate.
    Infeasible(InfeasibleReason),
    /// The one-step tests and the plan pass, but the look-ahead check refuses: the deck
    /// prediction over the planned landing is not yet validated against later
    /// measurements, or the predicted deck motion over it is outside the envelope
    /// ([`crate::supervisor::LandingWindow::assess`]).
    Window(WindowRefusal),
    /// The terminal descent is on and its relative-state observer knows ẏ too poorly for a
    /// soft contact: `flare_speed` + 2·σ(ẏ) exceeds the soft bound
    /// (`window.quiescent_speed`) for the largest σ(ẏ) of the last 3 s. A short, steep sea
    /// (a fast-changing deck acceleration), or range bursts on it.
    RelativeVelocityUncertain,
    /// The control period, averaged over about a second, is longer than
    /// [`crate::supervisor::MAX_LANDING_DT`] (the slowest rate the landing is validated at,
    /// 50 Hz). The vehicle hovers on the measured distance, which a slow loop still holds.
    ControlRateTooSlow,
    /// The range latency flown is not yet shown to be within
    /// [`crate::supervisor::LATENCY_TOLERANCE`] of the one measured in hover at 2σ (the
    /// hover dithers to measure it, [`crate::estimation::LatencyEstimator`]).
    RangeLatencyUnknown,
    /// The measured range latency is beyond what the estimators compensate (above 0.05 s,
    /// or the range ahead of the accelerometer): no landing on this sensor.
    RangeLatencyOutOfRange,
}

/// The initializer's failure, without its numbers (kept `Eq`-free and small).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum HoverInitFailure {
    /// Too few valid samples (dropouts).
    TooFewSamples,
    /// The window is shorter than one period of the lowest frequency.
    WindowTooShort,
    /// No significant sinusoid.
    NoClearPeak,
    /// The peak is on the band edge.
    PeakAtBandEdge,
    /// Numerical failure.
    Singular,
}

impl From<HoverInitError> for HoverInitFailure {
    fn from(e: HoverInitError) -> Self {
        match e {
            HoverInitError::TooFewSamples { .. } => Self::TooFewSamples,
            HoverInitError::WindowTooShort { .. } => Self::WindowTooShort,
            HoverInitError::NoClearPeak { .. } => Self::NoClearPeak,
            HoverInitError::PeakAtBandEdge { .. } => Self::PeakAtBandEdge,
            HoverInitError::Singular => Self::Singular,
        }
    }
}

impl Waiting {
    /// A short description for logs.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::CollectingHoverData => "collecting hover data",
            Self::HoverFitFailed(_) => "hover fit failed, still collecting",
            Self::NoMeasurements => "no relative distance",
            Self::NotConsistent(n) => n.as_str(),
            Self::Infeasible(r) => r.as_str(),
            Self::Window(r) => r.as_str(),
            Self::RelativeVelocityUncertain => "relative velocity too uncertain for a soft contact",
            Self::ControlRateTooSlow => "control rate too slow to land (below 50 Hz)",
            Self::RangeLatencyUnknown => "range latency still being measured (hover dither)",
            Self::RangeLatencyOutOfRange => "range latency measured beyond the 0.05 s compensated",
        }
    }
}

/// What one [`crate::supervisor::Lander::step`] returns: what firmware acts on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<T: Real> {
    /// Thrust command u, N (within the ARC's [u_min, u_max]).
    pub thrust: T,
    /// Mode after this step.
    pub mode: Mode,
    /// Set when the mode changed in this step, with its reason.
    pub change: Option<ModeChange>,
}

/// What the loop computed in the last step, beside the command: for logs, telemetry and
/// tests ([`crate::supervisor::Lander::diagnostics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics<T: Real> {
    /// Why a pending landing request waits (Hover only).
    pub waiting: Option<Waiting>,
    /// The reference tracked in this step.
    pub reference: Reference<T>,
    /// The motion estimate (eq. 19). Before the UKF runs it comes from the hover observer
    /// and carries no platform knowledge (`estimator_ready` is false).
    pub estimate: MotionEstimate<T>,
    /// `true` once the UKF runs.
    pub estimator_ready: bool,
    /// The innovation of this step's relative distance, if one arrived and the UKF runs.
    pub innovation: Option<ScalarInnovation<T>>,
    /// Mean NIS over the monitor's window.
    pub nis_mean: T,
    /// The ARC's internals, when it produced the thrust (not in Touchdown/Off).
    pub control: Option<ArcOutput<T>>,
    /// The relative-state observer's estimate (y, ẏ, deck acceleration), what the terminal
    /// descent flies on; `None` before the first relative distance.
    pub relative: Option<RelativeState<T>>,
    /// The range latency the estimators date the range with, s (the configured one until
    /// a measurement replaces it).
    pub range_latency: T,
    /// The range latency measured in hover ([`crate::estimation::LatencyEstimator`]),
    /// once enough blocks of dither are in.
    pub latency: Option<LatencyEstimate<T>>,
}

/// Errors of [`crate::supervisor::Lander`]: bad configuration on construction, bad input per step. A step that
/// returns an error changes nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum LanderError {
    /// The configuration broke a bound.
    Config(ConfigError),
    /// A step input was NaN/Inf or dt ≤ 0.
    Input(InputError),
}

impl fmt::Display for LanderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Config(e) => write!(f, "invalid lander configuration: {e}"),
            Self::Input(e) => write!(f, "invalid lander input: {e}"),
        }
    }
}

impl core::error::Error for LanderError {}

impl From<ConfigError> for LanderError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<InputError> for LanderError {
    fn from(e: InputError) -> Self {
        Self::Input(e)
    }
}

/// Timing of the current (or last) landing.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LandingRecord<T> {
    /// Time of the trigger (entry into Landing), s since the Lander was created.
    pub started_at: T,
    /// The generator's plan at the trigger (to the flare point, `flare_height` above the
    /// deck).
    pub plan: Plan<T>,
    /// The time-optimal bound from the trigger state: the generator's touchdown time
    /// without deceleration reserve and without the flare (full a_max to zero relative
    /// velocity on the estimated deck), s. The trigger-to-contact time over this is the
    /// landing's optimality ratio.
    pub time_optimal: T,
    /// Planned duration from the trigger to contact: the plan's touchdown plus the flare
    /// (`flare_height / flare_speed`), s.
    pub planned_duration: T,
    /// Time of the detected contact, if any.
    pub contact_at: Option<T>,
}

/// How the landing reference is produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Approach<T> {
    /// The generator of §IV, in a frame shifted down by `flare_height` (it lands on the
    /// flare point).
    Generator(TrajectoryGenerator<T>),
    /// The flare: the reference is `h` above the estimated deck, h falling at
    /// `flare_speed` (down to −2·`flare_height`).
    Flare {
        /// Height of the reference above the estimated deck, m.
        h: T,
    },
    /// The terminal descent (`terminal_decel` > 0): the reference in the relative
    /// coordinate, flown on the relative-state observer.
    Terminal(TerminalDescent<T>),
}

/// Landing-mode data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Landing<T> {
    pub(super) approach: Approach<T>,
    /// The reference for the next control step.
    pub(super) reference: Reference<T>,
    /// How long the contact condition has held in a row, s.
    pub(super) contact_elapsed: T,
    /// How long the measured relative distance has been at most `contact_distance` +
    /// 3·`range_sigma`, s (the contact test on the measurement, used near the deck when the
    /// estimate is inconsistent).
    pub(super) measured_contact_elapsed: T,
    /// How long the generator has refused in a row, s (the reference coasts meanwhile).
    pub(super) refused_for: T,
}

/// The supervisor's state: the mode with its own data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum State<T> {
    /// Hold the hover observer's height `hold` (the first measured relative distance, or
    /// the climb's target after a go-around; `None` until the observer has seen a relative
    /// distance: hold where it is). The reference handed to the ARC is `hold` minus the
    /// observer's share of the UKF's deck heave (capped), flown on the observer's state, so
    /// that what is held is anchored to the measured clearance, whatever the UKF does.
    Hover {
        /// Observer height held, m.
        hold: Option<T>,
    },
    /// Tracking the landing reference.
    Landing(Landing<T>),
    /// Thrust ramps from `ramp_from` to idle.
    Touchdown {
        /// Thrust at contact, N.
        ramp_from: T,
        /// Time since contact, s.
        ramp_elapsed: T,
        /// The filtered acceleration at contact, m/s², and whether the contact is confirmed
        /// yet (see `Lander::confirm_contact`).
        accel_at_contact: T,
        confirmed: bool,
        /// The landing reference at contact (reported, not tracked).
        reference: Reference<T>,
    },
    /// Landed, idle thrust.
    Off {
        /// The landing reference at contact (reported, not tracked).
        reference: Reference<T>,
    },
    /// Go-around: the climb reference toward `target`, in the hover observer's frame (a
    /// relative distance below the observer's bandwidth, like the hover hold).
    Abort {
        /// The climb reference for the next control step, m.
        climb: Reference<T>,
        /// Where the climb stops and the next hover holds, m: `safe_height`, or after a
        /// clearance alarm in hover the hold it interrupted raised by `clearance_floor`
        /// (the deck came within the floor of that hold: hold higher).
        target: T,
    },
}

impl<T: Real> State<T> {
    pub(super) fn mode(&self) -> Mode {
        match self {
            Self::Hover { .. } => Mode::Hover,
            Self::Landing(_) => Mode::Landing,
            Self::Touchdown { .. } => Mode::Touchdown,
            Self::Off { .. } => Mode::Off,
            Self::Abort { .. } => Mode::Abort,
        }
    }
}
