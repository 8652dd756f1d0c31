//! The supervisor: the one object firmware calls every control period.
//!
//! [`Lander::step`] runs the whole loop of Fig. 1 — motion estimation (UKF, §V), trajectory
//! generation (§IV) and tracking control (ARC, §III) — and owns the modes:
//!
//! ```text
//!            request_landing() + consistent estimate (§VI-D)
//!   Hover ───────────────────────────────────────────────▶ Landing ──contact──▶ Touchdown ──ramp done──▶ Off
//!     ▲                                                       │
//!     └──────── climb complete (re-estimate) ◀── Abort ◀──────┘ NIS too high / measurements lost /
//!                                                               infeasible / estimator fault
//! ```
//!
//! * **Hover** (hover-and-estimate): hold height. Until the UKF runs, height comes from a
//!   low-bandwidth complementary filter ([`crate::estimation::HoverObserver`]) while a window of hover
//!   data is collected for [`crate::estimation::HoverInitializer`]; then the UKF is started from its fit. A
//!   landing request waits until the estimate passes the consistency test
//!   ([`crate::supervisor::TriggerConfig`]) and the generator finds the landing feasible; the
//!   [`Command::waiting`] field says why it waits.
//!   If the hover fit finds no sinusoid (a still deck), the UKF starts with A = 0; an
//!   inconsistent filter (mean NIS over its threshold) is restarted from a new window.
//! * **Landing**: the generator's reference, tracked by the ARC. The generator lands on the
//!   *flare point*, `flare_height` above the estimated deck, with zero relative velocity;
//!   the flare then closes that gap at `flare_speed` (phase [`Phase::Flare`]). With
//!   estimated states a full-deceleration arrival meets the deck at ≈ √(2·a·δ) for an
//!   error δ; the flare makes the contact speed ≈ `flare_speed` instead. An estimate change
//!   the generator's deceleration reserve cannot absorb at the end of Ω3 starts the flare
//!   early instead of going around.
//! * **Touchdown**: once the flare has reached the estimated deck, contact is declared when
//!   the filtered relative distance is ≤ `contact_distance` and the relative descent is
//!   slower than `contact_speed` for `contact_time`; thrust ramps down to idle.
//! * **Abort** (go-around): climb to `safe_height`, then back to Hover, re-estimating; a
//!   pending request is retried up to `max_attempts` times.
//!
//! Multi-rate input: the acceleration arrives every period; the relative distance may
//! arrive slower, or not at all (`None`): the UKF then only predicts.
//!
//! Timing within one call at time t_k: estimate x̂(t_k) from the measurements of t_k, decide
//! the mode, compute u_k from the reference at t_k (applied over [t_k, t_k + dt]), then
//! advance the reference to t_k + dt with the platform estimate of t_k (§IV).

use crate::control::{ArcController, ArcOutput};
use crate::error::{ConfigError, InputError, check_dt, check_input};
use crate::estimation::HoverObserver;
use crate::estimation::MotionEstimate;
use crate::estimation::ScalarInnovation;
use crate::estimation::{HOVER_INIT_CAPACITY, HoverInitConfig, HoverInitError, HoverInitializer};
use crate::estimation::{PlatformMatrix, PlatformUkf, PlatformVector};
use crate::reference::{GeneratorError, InfeasibleReason, Plan, TrajectoryGenerator};
use crate::reference::{Phase, Reference};
use crate::scalar::{GRAVITY, Real, lit};
use crate::supervisor::LanderConfig;
use crate::supervisor::NisMonitor;
use crate::supervisor::{ConsistencyMonitor, NotConsistent};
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
}

/// The initializer's failure, without its numbers (kept `Eq`-free and small).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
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
        }
    }
}

/// What one [`Lander::step`] returns: what firmware acts on.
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
/// tests ([`Lander::diagnostics`]).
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
}

/// Errors of [`Lander`]: bad configuration on construction, bad input per step. A step that
/// returns an error changes nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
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
    /// The generator's plan at the trigger (to the flare point).
    pub plan: Plan<T>,
    /// Planned duration from the trigger to contact: the plan's touchdown plus the flare
    /// (`flare_height / flare_speed`), s.
    pub planned_duration: T,
    /// Time of the detected contact, if any.
    pub contact_at: Option<T>,
}

enum Estimator<T: Real> {
    Collecting,
    Running(PlatformUkf<T>),
}

/// The supervisor (see the module docs).
pub struct Lander<T: Real> {
    config: LanderConfig<T>,
    mode: Mode,
    time: T,
    observer: HoverObserver<T>,
    init: HoverInitializer<T, HOVER_INIT_CAPACITY>,
    init_collected: T,
    init_failure: Option<HoverInitFailure>,
    estimator: Estimator<T>,
    nis: NisMonitor<T>,
    consistency: ConsistencyMonitor<T>,
    generator: TrajectoryGenerator<T>,
    arc: ArcController<T>,
    reference: Reference<T>,
    hold_z: Option<T>,
    since_measurement: T,
    last_y: Option<T>,
    request: bool,
    attempts: u8,
    ramp_from: T,
    ramp_elapsed: T,
    last_thrust: T,
    landing: Option<LandingRecord<T>>,
    change: Option<ModeChange>,
    flare: Option<T>,
    contact_elapsed: T,
    diagnostics: Option<Diagnostics<T>>,
}

impl<T: Real> Lander<T> {
    /// A Lander in Hover with the given configuration (validated).
    pub fn new(config: LanderConfig<T>) -> Result<Self, LanderError> {
        config.validate()?;
        let mut init_cfg = HoverInitConfig::new(
            crate::estimation::hover_bin_length(config.init_window),
            config.estimator.noise.accel,
        );
        // The lowest frequency searched is the one whose period fills the window.
        init_cfg.f_min = T::one() / config.init_window;
        init_cfg.min_samples = 100;
        init_cfg.latency = config.estimator.range_latency;
        let init = HoverInitializer::new(init_cfg)?;
        let generator = TrajectoryGenerator::new(config.limits)?;
        let arc = ArcController::new(config.arc)?;
        let g: T = lit(GRAVITY);
        Ok(Self {
            config,
            mode: Mode::Hover,
            time: T::zero(),
            observer: HoverObserver::new(config.hover_bandwidth),
            init,
            init_collected: T::zero(),
            init_failure: None,
            estimator: Estimator::Collecting,
            nis: NisMonitor::new(),
            consistency: ConsistencyMonitor::new(),
            generator,
            arc,
            reference: Reference::hold(T::zero()),
            hold_z: None,
            since_measurement: T::zero(),
            last_y: None,
            request: false,
            attempts: 0,
            ramp_from: T::zero(),
            ramp_elapsed: T::zero(),
            last_thrust: config.arc.mass * g,
            landing: None,
            change: None,
            flare: None,
            contact_elapsed: T::zero(),
            diagnostics: None,
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &LanderConfig<T> {
        &self.config
    }

    /// What the last [`Lander::step`] computed beside its [`Command`] (the estimate, the
    /// reference, the innovation, the ARC's internals); `None` before the first step.
    pub fn diagnostics(&self) -> Option<&Diagnostics<T>> {
        self.diagnostics.as_ref()
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Seconds of steps since creation.
    pub fn time(&self) -> T {
        self.time
    }

    /// `true` once the UKF runs.
    pub fn estimator_ready(&self) -> bool {
        matches!(self.estimator, Estimator::Running(_))
    }

    /// The UKF, once it runs.
    pub fn ukf(&self) -> Option<&PlatformUkf<T>> {
        match &self.estimator {
            Estimator::Running(u) => Some(u),
            Estimator::Collecting => None,
        }
    }

    /// The ARC controller (θ̂ and its bounds).
    pub fn arc(&self) -> &ArcController<T> {
        &self.arc
    }

    /// The reference generator.
    pub fn generator(&self) -> &TrajectoryGenerator<T> {
        &self.generator
    }

    /// The current (or last) landing: trigger time, plan, contact time.
    pub fn landing(&self) -> Option<&LandingRecord<T>> {
        self.landing.as_ref()
    }

    /// Landing attempts made so far.
    pub fn attempts(&self) -> u8 {
        self.attempts
    }

    /// `true` while a landing request waits to start.
    pub fn landing_requested(&self) -> bool {
        self.request
    }

    /// Asks to land: starts as soon as the estimate is consistent and the landing feasible.
    pub fn request_landing(&mut self) {
        if matches!(self.mode, Mode::Hover | Mode::Abort) {
            self.request = true;
        }
    }

    /// Withdraws a pending request (a landing in progress is not affected).
    pub fn cancel_landing(&mut self) {
        self.request = false;
    }

    /// The motion estimate now.
    pub fn estimate(&self) -> MotionEstimate<T> {
        match &self.estimator {
            Estimator::Running(u) => u.estimate(),
            Estimator::Collecting => self.observer_estimate(),
        }
    }

    fn observer_estimate(&self) -> MotionEstimate<T> {
        // No platform knowledge yet: zero platform state with unit variances, so the σ
        // fields say "unknown" rather than "known to be still".
        let x = PlatformVector::<T>::new(
            self.observer.z(),
            self.observer.z_dot(),
            T::zero(),
            T::zero(),
            T::zero(),
            self.observer.accel_bias(),
        );
        MotionEstimate::from_state(&x, &PlatformMatrix::<T>::identity())
    }

    /// One control period: `dt` (s) since the last call, the vertical acceleration `accel`
    /// (m/s², gravity removed) and, when one arrived, the relative distance `rel_distance`
    /// (m). Returns the thrust command and the loop's status. Bad input (NaN/Inf, dt ≤ 0)
    /// returns an error and changes nothing.
    pub fn step(
        &mut self,
        dt: T,
        accel: T,
        rel_distance: Option<T>,
    ) -> Result<Command<T>, LanderError> {
        check_dt(dt)?;
        check_input("accel", accel)?;
        if let Some(y) = rel_distance {
            check_input("rel_distance", y)?;
        }
        // dt + time must stay finite too (a huge dt would overflow the clock).
        if !(self.time + dt).is_finite() {
            return Err(InputError::NonPositiveDt.into());
        }
        self.time += dt;
        self.change = None;

        // 1. Motion estimation.
        let _ = self.observer.step(dt, accel, rel_distance); // inputs validated above
        if let Some(y) = rel_distance {
            self.since_measurement = T::zero();
            self.last_y = Some(y);
        } else {
            self.since_measurement += dt;
        }
        let (innovation, fault) = self.estimate_step(dt, accel, rel_distance);
        let estimate = self.estimate();

        // 2. Supervisor.
        let mut reason = None;
        let mut waiting = None;
        match self.mode {
            Mode::Hover => {
                if self.hold_z.is_none() && self.observer.is_initialized() {
                    self.hold_z = Some(estimate.z);
                }
                self.reference = Reference::hold(self.hold_z.unwrap_or(estimate.z));
                // An inconsistent filter while hovering (the platform changed its motion, or
                // the NIS gate locked the filter out by rejecting every sample) is
                // restarted from a fresh hover window.
                if self.estimator_ready() && self.nis.exceeds(self.config.nis_abort_threshold) {
                    self.restart_estimator();
                }
                if self.request {
                    match self.try_start(dt, &estimate) {
                        Ok(()) => reason = Some(Reason::LandingStarted),
                        Err(w) => waiting = Some(w),
                    }
                } else {
                    let _ = self.consistency_check(dt, &estimate);
                }
            }
            Mode::Landing => {
                if fault {
                    reason = Some(Reason::EstimatorFault);
                } else if self.since_measurement > self.config.measurement_timeout {
                    reason = Some(Reason::MeasurementTimeout);
                } else if self.nis.exceeds(self.config.nis_abort_threshold) {
                    reason = Some(Reason::NisInconsistent);
                } else if self.contact(dt, &estimate) {
                    reason = Some(Reason::Contact);
                }
            }
            Mode::Touchdown => {
                if self.ramp_elapsed >= self.config.touchdown_ramp {
                    reason = Some(Reason::MotorsOff);
                }
            }
            Mode::Off => {}
            Mode::Abort => {
                if self.climb_complete() {
                    reason = Some(Reason::ClimbComplete);
                }
            }
        }
        if let Some(r) = reason {
            self.enter(r, &estimate);
        }

        // 3. Tracking control with the reference at t_k.
        let (thrust, control) = match self.mode {
            Mode::Touchdown => {
                let frac = (self.ramp_elapsed / self.config.touchdown_ramp).min(T::one());
                self.ramp_elapsed += dt;
                let u = self.ramp_from + (self.config.idle_thrust - self.ramp_from) * frac;
                (u, None)
            }
            Mode::Off => (self.config.idle_thrust, None),
            _ => match self
                .arc
                .step(dt, &self.reference, estimate.z, estimate.z_dot)
            {
                Ok(out) => (out.u, Some(out)),
                // Unreachable after input validation unless the estimate overflowed; hold
                // the last thrust rather than command garbage.
                Err(_) => (self.last_thrust, None),
            },
        };
        self.last_thrust = thrust;
        let reference_now = self.reference;

        // 4. Advance the reference to t_k + dt with the platform estimate of t_k.
        match self.mode {
            Mode::Landing => self.landing_step(dt, &estimate),
            Mode::Abort => self.climb_step(dt),
            _ => {}
        }

        let change = self.change.take();
        self.diagnostics = Some(Diagnostics {
            waiting: if self.mode == Mode::Hover && self.request {
                waiting
            } else {
                None
            },
            reference: reference_now,
            estimate,
            estimator_ready: self.estimator_ready(),
            innovation,
            nis_mean: self.nis.mean(),
            control,
        });
        Ok(Command {
            thrust,
            mode: self.mode,
            change,
        })
    }
}

impl<T: Real> Lander<T> {
    /// Runs the estimator for one period; returns the innovation (if any) and whether the
    /// UKF failed numerically (it is then restarted from a new hover window).
    fn estimate_step(
        &mut self,
        dt: T,
        accel: T,
        y: Option<T>,
    ) -> (Option<ScalarInnovation<T>>, bool) {
        match &mut self.estimator {
            Estimator::Running(ukf) => {
                if ukf.predict(dt, accel).is_err() {
                    self.restart_estimator();
                    return (None, true);
                }
                match y.map(|y| ukf.update(y)) {
                    None => (None, false),
                    Some(Ok(inn)) => {
                        self.nis.push(inn.nis);
                        (Some(inn), false)
                    }
                    Some(Err(_)) => {
                        self.restart_estimator();
                        (None, true)
                    }
                }
            }
            Estimator::Collecting => {
                self.collect(dt, accel, y);
                (None, false)
            }
        }
    }

    /// Feeds the hover window: the initializer bins the control-rate samples by real time
    /// ([`HoverInitializer::push_timed`]).
    fn collect(&mut self, dt: T, accel: T, y: Option<T>) {
        let _ = self.init.push_timed(dt, accel, y); // finite by construction
        self.init_collected += dt;
        if self.init_collected < self.config.init_window {
            return;
        }
        let start = match self.init.fit() {
            Ok(fit) => Ok((fit.x0, fit.p0)),
            // No significant sinusoid in a full window (or only at a band edge): the
            // platform is (nearly) still.
            // Start with A = 0: height and velocity from the hover observer, (s, c) known to
            // the range noise, ω unknown (the geometric mean of the band, σ = half of it) —
            // with A ≈ 0 the frequency does not matter (see `consistency`). If the platform
            // does move, the innovations say so and the NIS monitor restarts the estimator.
            // (A still platform's best "peak" often sits on a band edge: same treatment.)
            Err(HoverInitError::NoClearPeak { .. } | HoverInitError::PeakAtBandEdge { .. }) => {
                let r = self.config.estimator.range_sigma;
                let f = self.init.config();
                let w0 = T::two_pi() * (f.f_min * f.f_max).sqrt();
                let x0 = PlatformVector::<T>::new(
                    self.observer.z(),
                    self.observer.z_dot(),
                    T::zero(),
                    T::zero(),
                    w0,
                    self.observer.accel_bias(),
                );
                let sz = lit::<T>(2.0) * r;
                let sv: T = lit(0.05);
                let sw = w0 * lit(0.5);
                // The observer's bias after a window of several 1/ω_c: σ 0.05 m/s².
                let sb: T = lit(0.05);
                let p0 = PlatformMatrix::<T>::from_diagonal(&PlatformVector::<T>::new(
                    sz * sz,
                    sv * sv,
                    r * r,
                    r * r,
                    sw * sw,
                    sb * sb,
                ));
                Ok((x0, p0))
            }
            Err(e) => Err(e),
        };
        match start {
            Ok((x0, p0)) => {
                let e = &self.config.estimator;
                match PlatformUkf::from_noise_densities(
                    x0,
                    p0,
                    e.noise,
                    e.range_sigma * e.range_sigma,
                    e.sigma,
                    e.gate,
                )
                .and_then(|u| u.with_latency(e.range_latency))
                {
                    Ok(ukf) => {
                        self.estimator = Estimator::Running(ukf);
                        self.init_failure = None;
                        self.nis.clear();
                        self.consistency.clear();
                    }
                    Err(_) => self.init_failure = Some(HoverInitFailure::Singular),
                }
            }
            // Keep collecting: the ring keeps the newest samples; retry every window/4.
            Err(e) => {
                self.init_failure = Some(e.into());
                self.init_collected = self.config.init_window * lit(0.75);
            }
        }
    }

    fn restart_estimator(&mut self) {
        self.estimator = Estimator::Collecting;
        self.init.reset();
        self.init_collected = T::zero();
        self.nis.clear();
        self.consistency.clear();
        // The hover observer has run all along and takes over the height hold.
    }

    fn consistency_check(&mut self, dt: T, est: &MotionEstimate<T>) -> Result<(), Waiting> {
        let ukf = match &self.estimator {
            Estimator::Running(u) => u,
            Estimator::Collecting => {
                return Err(match self.init_failure {
                    Some(f) => Waiting::HoverFitFailed(f),
                    None => Waiting::CollectingHoverData,
                });
            }
        };
        let d = ukf.P().diagonal();
        let sd = |v: T| v.max(T::zero()).sqrt();
        let ok = self.consistency.update(
            &self.config.trigger,
            dt,
            est.z,
            sd(d.z),
            sd(d.w),
            sd(d.a),
            est.amplitude,
        );
        if self.since_measurement > self.config.measurement_timeout {
            return Err(Waiting::NoMeasurements);
        }
        ok.map_err(Waiting::NotConsistent)
    }

    fn try_start(&mut self, dt: T, est: &MotionEstimate<T>) -> Result<(), Waiting> {
        self.consistency_check(dt, est)?;
        // The innovations must have been seen, and be consistent, over a full NIS window.
        if !self.nis.is_full() || self.nis.exceeds(self.config.nis_abort_threshold) {
            return Err(Waiting::NotConsistent(NotConsistent::PlatformUncertain));
        }
        // The generator lands on the flare point, `flare_height` above the platform: it runs
        // in a frame shifted down by that height.
        let h_f = self.config.flare_height;
        match self.generator.start(est.z - h_f, est.z_dot, &est.platform) {
            Ok(r) => {
                let plan = self.generator.plan(&est.platform);
                match plan {
                    Ok(plan) => {
                        self.reference = Reference { z: r.z + h_f, ..r };
                        self.flare = None;
                        self.contact_elapsed = T::zero();
                        self.landing = Some(LandingRecord {
                            started_at: self.time,
                            plan,
                            planned_duration: plan.touchdown + h_f / self.config.flare_speed,
                            contact_at: None,
                        });
                        Ok(())
                    }
                    Err(GeneratorError::Infeasible { reason }) => {
                        self.generator.reset();
                        Err(Waiting::Infeasible(reason))
                    }
                    Err(_) => {
                        self.generator.reset();
                        Err(Waiting::Infeasible(InfeasibleReason::NumericalFailure))
                    }
                }
            }
            Err(GeneratorError::Infeasible { reason }) => Err(Waiting::Infeasible(reason)),
            Err(_) => Err(Waiting::Infeasible(InfeasibleReason::NumericalFailure)),
        }
    }

    /// Advances the landing reference to t_k + dt: the generator's (shifted up by the flare
    /// height), then, once the generator has touched down on the flare point, the flare:
    /// z_r = ẑ_d + h with h falling at `flare_speed` (down to −2·`flare_height`, so that a
    /// platform estimated slightly low is still reached).
    fn landing_step(&mut self, dt: T, est: &MotionEstimate<T>) {
        let h_f = self.config.flare_height;
        if let Some(h) = self.flare {
            let v_f = self.config.flare_speed;
            let floor = -lit::<T>(2.0) * h_f;
            let (h_next, v_rel) = if h - v_f * dt > floor {
                (h - v_f * dt, -v_f)
            } else {
                (floor, T::zero())
            };
            let m = est.platform.motion_at(dt);
            self.flare = Some(h_next);
            self.reference = Reference {
                z: m.zd + h_next,
                z_dot: m.zd_dot + v_rel,
                z_ddot: m.zd_ddot,
                phase: Phase::Flare,
            };
            return;
        }
        let in_decel = self.generator.phase() == Phase::Decelerate;
        match self.generator.step(dt, &est.platform) {
            Ok(r) => {
                let landed = r.phase == Phase::Landed && h_f > T::zero();
                if landed {
                    self.flare = Some(h_f);
                }
                self.reference = Reference {
                    z: r.z + h_f,
                    phase: if landed { Phase::Flare } else { r.phase },
                    ..r
                };
            }
            // At the end of Ω3 an estimate change larger than the reserve can absorb leaves
            // the generator unable to stop on (or already below) the flare point; with a
            // flare that is harmless
            // (the flare point is `flare_height` above the deck): start the flare from the
            // current height instead of going around.
            Err(GeneratorError::Infeasible {
                reason: InfeasibleReason::CannotStopAbovePlatform | InfeasibleReason::BelowPlatform,
            }) if in_decel && h_f > T::zero() => {
                let h = (self.reference.z - est.platform.motion_at(dt).zd)
                    .max(T::zero())
                    .min(h_f);
                self.flare = Some(h + self.config.flare_speed * dt);
                self.landing_step(dt, est);
            }
            Err(GeneratorError::Infeasible { reason: r }) => self.enter(Reason::Infeasible(r), est),
            Err(_) => self.enter(Reason::Infeasible(InfeasibleReason::NumericalFailure), est),
        }
    }

    /// `true` once the reference has closed the planned gap: the flare reached the
    /// estimated deck (h ≤ 0), or, without a flare, the generator touched down.
    fn approach_done(&self) -> bool {
        match self.flare {
            Some(h) => h <= T::zero(),
            None => self.config.flare_height <= T::zero() && self.generator.landed(),
        }
    }

    /// Contact: once the approach is done ([`Self::approach_done`]), the estimated relative
    /// distance ẑ − ẑ_d is at most `contact_distance` and the vehicle descends relative to
    /// the deck slower than `contact_speed` (the deck has stopped it, while the flare
    /// reference keeps descending), for `contact_time` in a row. Uses the filtered
    /// distance and velocity, so that noisy samples cannot fake a contact.
    fn contact(&mut self, dt: T, est: &MotionEstimate<T>) -> bool {
        let rel_v = est.z_dot - est.zd_dot;
        let resting = self.approach_done()
            && est.relative_distance() <= self.config.contact_distance
            && rel_v >= -self.config.contact_speed;
        if resting {
            self.contact_elapsed += dt;
        } else {
            self.contact_elapsed = T::zero();
        }
        self.contact_elapsed >= self.config.contact_time
    }

    /// Switches mode for `reason` and sets up the new mode.
    fn enter(&mut self, reason: Reason, est: &MotionEstimate<T>) {
        let to = match reason {
            Reason::LandingStarted => Mode::Landing,
            Reason::Contact => Mode::Touchdown,
            Reason::MotorsOff => Mode::Off,
            Reason::ClimbComplete => Mode::Hover,
            Reason::NisInconsistent
            | Reason::MeasurementTimeout
            | Reason::Infeasible(_)
            | Reason::EstimatorFault => Mode::Abort,
        };
        let from = self.change.map_or(self.mode, |c| c.from);
        self.change = Some(ModeChange { from, to, reason });
        match to {
            Mode::Landing => {
                self.attempts = self.attempts.saturating_add(1);
                self.request = false;
            }
            Mode::Touchdown => {
                self.ramp_from = self.last_thrust;
                self.ramp_elapsed = T::zero();
                if let Some(l) = self.landing.as_mut() {
                    l.contact_at = Some(self.time);
                }
                self.generator.reset();
            }
            Mode::Abort => {
                self.generator.reset();
                self.flare = None;
                // Go-around from the current state (initial-condition matching).
                self.reference = Reference {
                    z: est.z,
                    z_dot: est.z_dot,
                    z_ddot: T::zero(),
                    phase: Phase::Hold,
                };
                // Retry while attempts remain.
                self.request = self.attempts < self.config.max_attempts;
                if !matches!(reason, Reason::Infeasible(_)) {
                    // The estimate is suspect: re-estimate from a new hover window.
                    if matches!(self.estimator, Estimator::Running(_))
                        && reason != Reason::MeasurementTimeout
                    {
                        self.restart_estimator();
                    }
                }
            }
            Mode::Hover => {
                self.hold_z = Some(self.config.safe_height);
                self.reference = Reference::hold(self.config.safe_height);
                self.consistency.clear();
                self.nis.clear();
            }
            Mode::Off => {}
        }
        self.mode = to;
    }

    /// Advances the go-around reference by `dt`: toward `safe_height` at most `climb_speed`,
    /// accelerating by at most `climb_accel`, so that it stops at the safe height. A descent
    /// in progress is braked harder, with 80 % of the thrust margin u_max/m − g (at least
    /// the generator's `a_max`): an abort close to the deck must stop short of it.
    fn climb_step(&mut self, dt: T) {
        let target = self.config.safe_height;
        let r = self.reference;
        let d = target - r.z;
        let a_up = self.config.climb_accel;
        let v_des = if d >= T::zero() {
            (lit::<T>(2.0) * a_up * d)
                .sqrt()
                .min(self.config.climb_speed)
        } else {
            -(lit::<T>(2.0) * a_up * -d)
                .sqrt()
                .min(self.config.climb_speed)
        };
        let g: T = lit(GRAVITY);
        let brake = (lit::<T>(0.8) * (self.config.arc.u_max / self.config.arc.mass - g))
            .max(self.config.limits.a_max)
            .max(a_up);
        let a_lim = if r.z_dot < T::zero() { brake } else { a_up };
        let dv = (v_des - r.z_dot).max(-a_up * dt).min(a_lim * dt);
        let v = r.z_dot + dv;
        self.reference = Reference {
            z: r.z + (r.z_dot + v) * lit::<T>(0.5) * dt,
            z_dot: v,
            z_ddot: dv / dt,
            phase: Phase::Hold,
        };
    }

    fn climb_complete(&self) -> bool {
        (self.reference.z - self.config.safe_height).abs() < lit(0.01)
            && self.reference.z_dot.abs() < lit(0.05)
    }
}
