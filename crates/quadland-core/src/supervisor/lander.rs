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
//! * **Hover** (hover-and-estimate): hold height on the low-bandwidth complementary filter
//!   ([`crate::estimation::HoverObserver`]: the measured relative distance, complemented by
//!   the accelerometer, bias estimated), never on the UKF, whose platform model may not
//!   match the deck — so the hold cannot drift towards the deck or run away with a
//!   diverging filter. The UKF's deck estimate only takes the observer's share of the slow
//!   heave out of the hold, capped at half its margin to `clearance_floor`. Meanwhile a window of hover data is collected for
//!   [`crate::estimation::HoverInitializer`]; then the UKF is started from its fit. A
//!   landing request waits until the estimate passes the consistency test
//!   ([`crate::supervisor::TriggerConfig`]) and the generator finds the landing feasible;
//!   [`Diagnostics::waiting`] says why it waits.
//!   If the hover fit finds no sinusoid (a still deck), the UKF starts with A = 0; an
//!   inconsistent filter (mean NIS over its threshold) is restarted from a new window.
//! * **Landing**: the generator's reference, tracked by the ARC. The generator lands on the
//!   *flare point*, `flare_height` above the estimated deck, with zero relative velocity;
//!   the flare then closes that gap at `flare_speed` (phase [`Phase::Flare`]). With
//!   estimated states a full-deceleration arrival meets the deck at ≈ √(2·a·δ) for an
//!   error δ; the flare makes the contact speed ≈ `flare_speed` instead. An estimate change
//!   the generator's deceleration reserve cannot absorb at the end of Ω3 starts the flare
//!   early instead of going around. With `terminal_decel` > 0 the end of the landing is the
//!   **terminal descent** instead ([`crate::reference::TerminalDescent`]): a relative
//!   reference flown on the [`crate::estimation::RelativeObserver`] (range and
//!   accelerometer, no deck model), braking along a profile to `flare_speed` at
//!   `flare_height`; it takes over at the flare point, or at any height when the measured
//!   relative state closes faster than the profile allows. It holds its relative height
//!   while the range is missing, stays within half the flare height of the observer in the
//!   flare, limits the thrust at the deck to θ̂·(g + â_d) (what follows the deck), and
//!   declares contact only on fresh range data (phase [`Phase::Terminal`], then
//!   [`Phase::Flare`]).
//! * **Touchdown**: once the flare has reached the estimated deck, contact is declared when
//!   the filtered relative distance is ≤ `contact_distance` and the relative descent is
//!   slower than `contact_speed` for `contact_time`; thrust ramps down to idle.
//! * **Abort** (go-around): climb to `safe_height` (a relative distance, flown on the hover
//!   observer as the hover is), then back to Hover, re-estimating; a
//!   pending request is retried up to `max_attempts` times.
//!
//! Multi-rate input: the acceleration arrives every period; the relative distance may
//! arrive slower, or not at all (`None`): the UKF then only predicts.
//!
//! Timing within one call at time t_k: estimate x̂(t_k) from the measurements of t_k, decide
//! the mode, compute u_k from the reference at t_k (applied over [t_k, t_k + dt]), then
//! advance the reference to t_k + dt with the platform estimate of t_k (§IV).
//!
//! Structure: the Lander is its configuration, the estimation stage (hover observer, hover
//! window, UKF with its NIS and trigger monitors), the controller (ARC), the mode
//! state machine (`State`: each mode's data lives in its variant — the generator and the
//! flare height only in Landing, the thrust ramp only in Touchdown, the climb reference
//! only in Abort) and the mission (the pending request, the attempts, the landing record).

use crate::control::{ArcController, ArcOutput};
use crate::error::{InputError, check_bounded, check_dt};
use crate::estimation::{MotionEstimate, PlatformUkf, RelativeState};
use crate::reference::{
    GeneratorConfig, GeneratorError, InfeasibleReason, Phase, Reference, TerminalDescent,
    TerminalProfile, TrajectoryGenerator, plan_landing,
};
use crate::scalar::{GRAVITY, Real, lit};
use crate::supervisor::LanderConfig;
use crate::supervisor::estimator::{EstimateOutcome, EstimatorStage};
use crate::supervisor::modes::{Approach, Landing, State};
use crate::supervisor::{Command, Diagnostics, LanderError, LandingRecord, Mode, ModeChange};
use crate::supervisor::{
    DeckObservation, DeckPrediction, LandingWindow, NotConsistent, Reason, Waiting,
};
use core::mem::MaybeUninit;

/// The largest acceleration [`Lander::step`] accepts, m/s² (≈ 100 g: flight IMUs saturate
/// at 16–32 g). A finite but absurd sample (a corrupted bus word) would otherwise enter the
/// hover observer's and the UKF's state and stay there.
pub const MAX_ACCEL: u32 = 1000;
/// The largest relative distance magnitude [`Lander::step`] accepts, m.
pub const MAX_REL_DISTANCE: u32 = 10_000;
/// The longest control period [`Lander::step`] accepts, s (a loop slower than this is not a
/// control loop; the filters' process noise over such a step would swamp their state).
pub const MAX_DT: u32 = 1;
/// The longest control period a landing starts at, s (50 Hz). The landing (the discrete
/// ARC behind the motor lag, the flare and the terminal descent on the measured relative
/// state) is validated by the campaign at 50–500 Hz; at 10 Hz the paper's scenario touches
/// down at 0.83 m/s. A request waits ([`Waiting::ControlRateTooSlow`]) while the mean
/// control period (exponential average over [`DT_MEAN_TIME`]) exceeds this by more than
/// [`DT_JITTER`].
pub const MAX_LANDING_DT: f64 = 0.02;
/// The relative allowance on [`MAX_LANDING_DT`] for the timing jitter of a nominal 50 Hz
/// loop (and for f32 rounding of its period).
pub const DT_JITTER: f64 = 0.05;
/// Time constant of the mean control period the landing's rate check uses, s.
pub const DT_MEAN_TIME: f64 = 1.0;
/// The land detector tests the touchdown once the thrust ramp has taken this much
/// acceleration off, Δu/θ̂, m/s² (see `Lander::confirm_contact`).
pub const CONTACT_CONFIRM_DROP: f64 = 1.0;
/// The land detector confirms the touchdown once the ramp has taken this much acceleration
/// off, Δu/θ̂, m/s², with no sign of the vehicle airborne on the way (see
/// `Lander::confirm_contact`).
pub const CONTACT_CONFIRM_SURE: f64 = 2.0;
/// The deck jerk the land detector allows for, m/s³: a deck inside the envelope moves at
/// ω·a ≈ 1–4 m/s³ (see `RelativeObserver`). The thrust test runs only on a ramp faster
/// than twice this (see `Lander::confirm_contact`).
pub const CONTACT_DECK_JERK: f64 = 4.0;

/// The landing request and its history (independent of the mode).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Mission<T> {
    /// A landing request waits to start.
    request: bool,
    /// Landings started so far.
    attempts: u8,
    /// When the thrust ramp first did not confirm a contact of the current landing, s.
    unconfirmed_since: Option<T>,
    /// The current (or last) landing.
    landing: Option<LandingRecord<T>>,
    /// The running UKF's deck had passed every check of the trigger, and the request
    /// waited only on the range latency's measurement, since the UKF (re)started: see
    /// [`Lander::watch_model_decay`].
    model_was_sound: bool,
}

/// The tracking controller and the thrust it last commanded.
#[derive(Debug, Clone, PartialEq)]
struct Controller<T> {
    arc: ArcController<T>,
    /// Thrust of the last step, N (the touchdown ramp starts from it).
    last_thrust: T,
}

/// The supervisor (see the module docs).
#[derive(Debug, Clone)]
pub struct Lander<T: Real> {
    config: LanderConfig<T>,
    /// Seconds of steps since creation.
    time: T,
    estimator: EstimatorStage<T>,
    controller: Controller<T>,
    state: State<T>,
    mission: Mission<T>,
    /// The trigger's look-ahead check, fed while the UKF runs.
    window: LandingWindow<T>,
    /// `window` holds the predictions of the UKF running now (false after a restart: the
    /// next running step resets it).
    window_live: bool,
    /// The control period averaged over about [`DT_MEAN_TIME`] (0 before the first step).
    dt_mean: T,
    diagnostics: Option<Diagnostics<T>>,
}

/// What one landing step reads besides its landing: the configuration and this step's
/// estimates (the relative state, the time since a range was accepted, whether a contact
/// awaits its confirmation).
#[derive(Clone, Copy)]
struct StepInputs<'a, T: Real> {
    cfg: &'a LanderConfig<T>,
    dt: T,
    est: &'a MotionEstimate<T>,
    rel: Option<RelativeState<T>>,
    since_measurement: T,
    touched: bool,
}

impl<T: Real> Lander<T> {
    /// A Lander in Hover with the given configuration (validated).
    pub fn new(config: LanderConfig<T>) -> Result<Self, LanderError> {
        Self::check(&config)?;
        Ok(Self::new_unchecked(config))
    }

    /// [`Lander::new`] into caller-owned memory: the Lander is built in `slot` (a static,
    /// the C ABI's storage), so that neither it nor a copy of it passes through the stack
    /// of a small controller. An invalid `config` leaves `slot` as it was.
    pub fn new_in(
        slot: &mut MaybeUninit<Self>,
        config: LanderConfig<T>,
    ) -> Result<&mut Self, LanderError> {
        Self::check(&config)?;
        Ok(slot.write(Self::new_unchecked(config)))
    }

    /// Everything [`Lander::new`] checks, in its order.
    fn check(config: &LanderConfig<T>) -> Result<(), LanderError> {
        config.validate()?;
        EstimatorStage::check(config)?;
        // Fails only on limits that `validate` accepted: checked here once, so that every
        // landing can build its generator from them.
        TrajectoryGenerator::new(config.limits)?;
        // (The ARC's and the landing window's own checks, which `ArcController::new` and
        // `LandingWindow::new` make, are part of `config.validate()` above.)
        Ok(())
    }

    /// The Lander, `config` checked (infallible: built in place where it is stored).
    #[inline(always)]
    fn new_unchecked(config: LanderConfig<T>) -> Self {
        let g: T = lit(GRAVITY);
        Self {
            config,
            time: T::zero(),
            estimator: EstimatorStage::new_unchecked(&config),
            controller: Controller {
                arc: ArcController::new_unchecked(config.arc),
                last_thrust: config.arc.mass * g,
            },
            state: State::Hover { hold: None },
            mission: Mission {
                request: false,
                attempts: 0,
                unconfirmed_since: None,
                landing: None,
                model_was_sound: false,
            },
            window: LandingWindow::new_unchecked(config.window),
            window_live: false,
            dt_mean: T::zero(),
            diagnostics: None,
        }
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
        self.state.mode()
    }

    /// Seconds of steps since creation.
    pub fn time(&self) -> T {
        self.time
    }

    /// `true` once the UKF runs.
    pub fn estimator_ready(&self) -> bool {
        self.estimator.running().is_some()
    }

    /// The UKF, once it runs.
    pub fn ukf(&self) -> Option<&PlatformUkf<T>> {
        self.estimator.running().map(|r| &r.ukf)
    }

    /// The ARC controller (θ̂ and its bounds).
    pub fn arc(&self) -> &ArcController<T> {
        &self.controller.arc
    }

    /// The reference generator of the landing in progress (`None` outside Landing and
    /// during the flare).
    pub fn generator(&self) -> Option<&TrajectoryGenerator<T>> {
        match &self.state {
            State::Landing(Landing {
                approach: Approach::Generator(g),
                ..
            }) => Some(g),
            _ => None,
        }
    }

    /// The current (or last) landing: trigger time, plan, contact time.
    pub fn landing(&self) -> Option<&LandingRecord<T>> {
        self.mission.landing.as_ref()
    }

    /// Test support (feature `fault-injection`, never for flight builds): corrupts the
    /// running UKF's covariance so that the next [`Lander::step`] meets a real numerical
    /// fault (its predict fails, the estimator restarts and the step reports
    /// [`Reason::EstimatorFault`] where an abort can act). Returns `false`, changing
    /// nothing, while the hover window is still collecting.
    #[cfg(feature = "fault-injection")]
    pub fn inject_estimator_fault(&mut self) -> bool {
        self.estimator.inject_fault()
    }

    /// Landing attempts made so far.
    pub fn attempts(&self) -> u8 {
        self.mission.attempts
    }

    /// `true` while a landing request waits to start.
    pub fn landing_requested(&self) -> bool {
        self.mission.request
    }

    /// Asks to land: starts as soon as the estimate is consistent and the landing feasible.
    pub fn request_landing(&mut self) {
        if matches!(self.mode(), Mode::Hover | Mode::Abort) {
            self.mission.request = true;
        }
    }

    /// Withdraws a pending request (a landing in progress is not affected).
    pub fn cancel_landing(&mut self) {
        self.mission.request = false;
    }

    /// The motion estimate now.
    pub fn estimate(&self) -> MotionEstimate<T> {
        self.estimator.estimate()
    }

    /// One control period: `dt` (s) since the last call, the vertical acceleration `accel`
    /// (m/s², gravity removed) and, when one arrived, the relative distance `rel_distance`
    /// (m). Returns the thrust command; the rest of what the loop computed is in
    /// [`Lander::diagnostics`]. Bad input (NaN/Inf, dt ≤ 0 or > [`MAX_DT`], |accel| >
    /// [`MAX_ACCEL`], |rel_distance| > [`MAX_REL_DISTANCE`]) returns an error and changes
    /// nothing.
    ///
    /// estimate x̂(t_k) → decide the mode → control u_k from the reference at t_k →
    /// advance the reference to t_k + dt.
    pub fn step(
        &mut self,
        dt: T,
        accel: T,
        rel_distance: Option<T>,
    ) -> Result<Command<T>, LanderError> {
        check_dt(dt)?;
        if dt > lit(f64::from(MAX_DT)) {
            return Err(InputError::OutOfRange {
                name: "dt",
                limit: MAX_DT,
            }
            .into());
        }
        check_bounded("accel", accel, MAX_ACCEL)?;
        if let Some(y) = rel_distance {
            check_bounded("rel_distance", y, MAX_REL_DISTANCE)?;
        }
        // dt + time must stay finite too (a huge dt would overflow the clock).
        if !(self.time + dt).is_finite() {
            return Err(InputError::NonPositiveDt.into());
        }
        self.time += dt;
        self.dt_mean = if self.dt_mean > T::zero() {
            let k = (dt / lit(DT_MEAN_TIME)).min(T::one());
            self.dt_mean + (dt - self.dt_mean) * k
        } else {
            dt
        };

        // Read in place, not destructured: each move of the estimate is a copy.
        let outcome: EstimateOutcome<T> = self.estimator.step(dt, accel, rel_distance);
        let (estimate, innovation, fault) = (&outcome.estimate, outcome.innovation, outcome.fault);
        let measuring = self.measuring_latency();
        self.estimator
            .measure_latency(dt, accel, rel_distance, measuring);
        self.watch_window(dt, estimate, rel_distance);
        let mut change = None;
        let waiting = self.decide(dt, estimate, fault, &mut change);
        let (thrust, reference, control) = self.control(dt, estimate);
        self.advance(dt, estimate, fault, &mut change);

        self.diagnostics = Some(Diagnostics {
            waiting: if self.mode() == Mode::Hover && self.mission.request {
                waiting
            } else {
                None
            },
            reference,
            estimate: *estimate,
            estimator_ready: self.estimator_ready(),
            innovation,
            nis_mean: self.estimator.nis_mean(),
            control,
            relative: self.estimator.relative_state(),
            range_latency: self.estimator.range_latency(),
            latency: self.estimator.latency_estimate(),
        });
        Ok(Command {
            thrust,
            mode: self.mode(),
            change,
        })
    }
}

impl<T: Real> Lander<T> {
    /// Decides the mode at t_k from the estimate of t_k; returns why a pending request
    /// waits (Hover only).
    fn decide(
        &mut self,
        dt: T,
        est: &MotionEstimate<T>,
        fault: bool,
        change: &mut Option<ModeChange>,
    ) -> Option<Waiting> {
        // A numerical fault of the UKF: outside a landing the estimate is re-estimated from a
        // new hover window at once; in a landing the abort below decides (its go-around
        // restarts the estimator; a committed landing flies on the recovered filter).
        if fault && !matches!(self.state, State::Landing(_)) && self.estimator.running().is_some() {
            self.restart_estimator();
        }
        match &mut self.state {
            State::Hover { hold } => {
                if hold.is_none() && self.estimator.observer().is_initialized() {
                    *hold = Some(self.estimator.observer().z());
                }
                // The clearance watchdog: the measured relative distance, not the estimate.
                if self.clearance_low(est) {
                    self.go_around(Reason::ClearanceLow, change);
                    return None;
                }
                // An inconsistent filter while hovering (the platform changed its motion, or
                // the NIS gate locked the filter out by rejecting every sample) is
                // restarted from the hover window (the newest `init_window` of data, see
                // `EstimatorStage::restart`).
                if self.estimator.nis_exceeds(self.config.nis_abort_threshold) {
                    self.restart_estimator();
                }
                // A measured range latency the estimators do not use yet: rebuilt with it,
                // the deck re-estimated from a new window.
                if self.estimator.adopt_latency() {
                    self.window_live = false;
                }
                if self.mission.request {
                    match self.try_start(dt, est) {
                        Ok(landing) => {
                            self.mission.attempts = self.mission.attempts.saturating_add(1);
                            self.mission.unconfirmed_since = None;
                            self.mission.request = false;
                            self.switch(State::Landing(landing), Reason::LandingStarted, change);
                            None
                        }
                        Err(w) => {
                            self.watch_model_decay(w);
                            Some(w)
                        }
                    }
                } else {
                    let _ = self.estimator.consistency_check(
                        &self.config.trigger,
                        self.config.measurement_timeout,
                        dt,
                        est,
                    );
                    None
                }
            }
            State::Landing(landing) => {
                // Contact first: a deck the vehicle is on is never left for a go-around.
                // Near the deck with an inconsistent estimate (a touchdown's accelerometer
                // spike can throw the UKF off and its gate then rejects every range sample),
                // the measured distance decides with a wider band.
                let y = self.estimator.last_y();
                let distrust = self.estimator.nis_exceeds(self.config.nis_abort_threshold) || fault;
                let rel = self.estimator.relative_state();
                // The terminal descent declares contact only on fresh data: its observer
                // extrapolating through a dropout is not evidence of a deck (a contact
                // declared 4 cm up in a burst of dropouts dropped the vehicle at 0.57 m/s).
                let fresh = !Self::blind(&self.config, self.estimator.since_measurement());
                let continuous = self.estimator.range_continuous();
                if Self::contact(
                    &self.config,
                    landing,
                    dt,
                    est,
                    rel,
                    y,
                    distrust,
                    fresh,
                    continuous,
                ) {
                    let reference = landing.reference;
                    self.touch_down(reference, change);
                    return None;
                }
                let reason = if fault {
                    Some(Reason::EstimatorFault)
                } else if self.estimator.since_measurement() > self.config.measurement_timeout {
                    Some(Reason::MeasurementTimeout)
                } else if self.estimator.nis_exceeds(self.config.nis_abort_threshold) {
                    Some(Reason::NisInconsistent)
                } else if Self::terminal_profile(&self.config).is_some()
                    && rel.is_some_and(|r| !Self::velocity_kept(&self.config, r.sigma_y_dot))
                {
                    Some(Reason::RelativeVelocityLost)
                } else {
                    None
                };
                if let Some(r) = reason {
                    if !self.committed(est, !distrust) {
                        self.go_around(r, change);
                    }
                }
                None
            }
            State::Touchdown {
                ramp_elapsed,
                reference,
                ..
            } => {
                if *ramp_elapsed >= self.config.touchdown_ramp {
                    let reference = *reference;
                    self.switch(State::Off { reference }, Reason::MotorsOff, change);
                } else if !self.confirm_contact() {
                    self.resume_landing(change);
                }
                None
            }
            State::Off { .. } => None,
            State::Abort { climb, target } => {
                let (climb, target) = (*climb, *target);
                // A clearance below the floor while climbing: the climb is the remedy, and
                // it completes only once the measured distance is above the floor again.
                let clear = self
                    .estimator
                    .last_y()
                    .is_some_and(|y| y >= self.config.clearance_floor);
                if (climb.z - target).abs() < lit(0.01) && climb.z_dot.abs() < lit(0.05) && clear {
                    self.estimator.clear_monitors();
                    // The hover's reference continues where the climb's ends.
                    let (d, _) = self
                        .estimator
                        .deck_in_hold(Self::deck_cap(&self.config, target));
                    self.switch(
                        State::Hover {
                            hold: Some(target + d),
                        },
                        Reason::ClimbComplete,
                        change,
                    );
                }
                None
            }
        }
    }

    /// The thrust u_k from the reference at t_k (applied over [t_k, t_k + dt]); returns it
    /// with the reference it tracked and the ARC's internals.
    fn control(
        &mut self,
        dt: T,
        est: &MotionEstimate<T>,
    ) -> (T, Reference<T>, Option<ArcOutput<T>>) {
        let cfg = &self.config;
        let zero = T::zero();
        let (dither_a, dither_v, dither_z) = if self.measuring_latency() {
            self.estimator.latency_dither()
        } else {
            (zero, zero, zero)
        };
        let (thrust, reference, control) = match &mut self.state {
            State::Touchdown {
                ramp_from,
                ramp_elapsed,
                reference,
                ..
            } => {
                let frac = (*ramp_elapsed / cfg.touchdown_ramp).min(T::one());
                *ramp_elapsed += dt;
                let u = *ramp_from + (cfg.idle_thrust - *ramp_from) * frac;
                (u, *reference, None)
            }
            State::Off { reference } => (cfg.idle_thrust, *reference, None),
            // Hover and go-around fly on the hover observer (the measured relative distance,
            // complemented by the accelerometer): see `hold_state`.
            // The hover holds the absolute height: the deck's heave the observer passes is
            // subtracted (see `deck_in_hold`).
            State::Hover { hold } => {
                let (z, z_dot) = self.estimator.hold_state();
                let r = match hold {
                    Some(h) => {
                        let (d, d_dot) = self.estimator.deck_in_hold(Self::deck_cap(cfg, *h));
                        // Plus the dither the range latency is measured from.
                        Reference {
                            z: *h - d + dither_z,
                            z_dot: -d_dot + dither_v,
                            z_ddot: dither_a,
                            ..Reference::hold(*h)
                        }
                    }
                    None => Reference::hold(z),
                };
                let (u, c) = self.controller.track_state(dt, &r, z, z_dot);
                (u, r, c)
            }
            State::Abort { climb, .. } => {
                let (z, z_dot) = self.estimator.hold_state();
                let r = *climb;
                let (u, c) = self.controller.track_state(dt, &r, z, z_dot);
                (u, r, c)
            }
            // The terminal descent's reference is relative (h_r above the deck): flown on
            // the relative observer, with the deck's acceleration as feed-forward (z̈ = ḧ +
            // z̈_d). The reference reported is its absolute equivalent, ẑ − (ŷ − h_r).
            State::Landing(Landing {
                reference,
                approach: Approach::Terminal(terminal),
                ..
            }) if self.estimator.relative_state().is_some() => {
                let rel = self.estimator.relative_state();
                let RelativeState {
                    y,
                    y_dot,
                    deck_accel,
                    ..
                } = rel.unwrap_or(RelativeState {
                    y: reference.z,
                    y_dot: reference.z_dot,
                    deck_accel: T::zero(),
                    sigma_y: T::zero(),
                    sigma_y_dot: T::zero(),
                    jerk_gain: T::one(),
                    noise_scale: T::one(),
                });
                let r = Reference {
                    z_ddot: reference.z_ddot + deck_accel,
                    ..*reference
                };
                let (mut u, c) = self.controller.track_state(dt, &r, y, y_dot);
                // At the deck (the observer within half `contact_distance`, inside the range
                // noise) the thrust is at most what accelerates the vehicle with the deck,
                // θ̂·(g + â_d) (θ̂ the ARC's estimate of m/k_G): the stop at the contact,
                // which the observer reads for a while as a descent faster than the flare's,
                // must not raise the thrust there, where the ground effect (up to k_G = 2)
                // turns any excess into a lift-off from a deck accelerating away and a drop
                // from centimetres (bounces at 0.3-0.6 m/s in the campaign).
                let half: T = lit(0.5);
                let g: T = lit(GRAVITY);
                if terminal.height() <= cfg.flare_height && y <= cfg.contact_distance * half {
                    let follow = self.controller.arc.theta_hat() * (g + deck_accel);
                    u = u.min(follow.max(T::zero()));
                }
                let shown = Reference {
                    z: est.z - (y - r.z),
                    z_dot: est.z_dot - (y_dot - r.z_dot),
                    ..r
                };
                (u, shown, c)
            }
            State::Landing(Landing { reference, .. }) => {
                let r = *reference;
                let (u, c) = self.controller.track(dt, &r, est);
                (u, r, c)
            }
        };
        self.controller.last_thrust = thrust;
        (thrust, reference, control)
    }

    /// Advances the reference to t_k + dt with the platform estimate of t_k (§IV).
    ///
    /// A refusal of the generator that persists (`infeasible_persist`) is a go-around, as
    /// every other abort of a landing, only while the vehicle is not committed to the deck
    /// ([`Self::committed`]): committed, a climb could not stop above `deck_guard_height`
    /// and would only turn the landing into a contact while climbing (a 9 cm, 1 Hz deck on
    /// the feasibility line, `infeasible_persist` = 0: a go-around 3.5 cm above the rising
    /// deck met it at 0.77 m/s). The landing then settles on the deck as after a plan that
    /// can no longer stop on its flare point ([`Self::settle_on_deck`]).
    fn advance(
        &mut self,
        dt: T,
        est: &MotionEstimate<T>,
        fault: bool,
        change: &mut Option<ModeChange>,
    ) {
        if let State::Abort { climb, target } = &mut self.state {
            Self::climb_step(&self.config, climb, *target, dt);
            return;
        }
        if self.state.mode() != Mode::Landing {
            return;
        }
        let inputs = StepInputs {
            cfg: &self.config,
            dt,
            est,
            rel: self.estimator.relative_state(),
            since_measurement: self.estimator.since_measurement(),
            touched: self.mission.unconfirmed_since.is_some(),
        };
        // Whether the vehicle is committed is asked only when a step cannot go on (a
        // refusal, an abort), not at every step: it reads only the configuration and the
        // estimator, which the landing step does not change.
        let estimator = &self.estimator;
        let committed = || {
            let trusted = !(fault || estimator.nis_exceeds(inputs.cfg.nis_abort_threshold));
            Self::committed_to(inputs.cfg, estimator, est, trusted)
        };
        let State::Landing(landing) = &mut self.state else {
            return;
        };
        let Err(reason) = Self::landing_step(&inputs, landing, &committed) else {
            return;
        };
        if committed() {
            // Settling never refuses (the flare and the terminal descent do not).
            let _ = Self::settle_on_deck(&inputs, landing);
        } else {
            self.go_around(reason, change);
        }
    }

    /// Sets the new state and records the change (the first `from` of the step is kept
    /// when a step changes the mode twice).
    fn switch(&mut self, to: State<T>, reason: Reason, change: &mut Option<ModeChange>) {
        let from = change.map_or(self.state.mode(), |c| c.from);
        *change = Some(ModeChange {
            from,
            to: to.mode(),
            reason,
        });
        self.state = to;
    }

    /// Contact: thrust ramps down from the last command.
    fn touch_down(&mut self, reference: Reference<T>, change: &mut Option<ModeChange>) {
        if let Some(l) = self.mission.landing.as_mut() {
            l.contact_at = Some(self.time);
        }
        let to = State::Touchdown {
            ramp_from: self.controller.last_thrust,
            ramp_elapsed: T::zero(),
            accel_at_contact: self.estimator.filtered_accel(),
            confirmed: false,
            reference,
        };
        self.switch(to, Reason::Contact, change);
    }

    /// The touchdown's land detector: `false` when the thrust ramp shows the vehicle
    /// airborne. Airborne, the vehicle's acceleration follows the thrust,
    /// z̈ = u/θ − g; resting on the deck it is the deck's, whatever the thrust. So once the
    /// ramp has taken Δu off the contact thrust with Δu/θ̂ ≥ [`CONTACT_CONFIRM_DROP`], and
    /// until it has taken [`CONTACT_CONFIRM_SURE`], the filtered acceleration must not have
    /// dropped by half of that: a vehicle still airborne drops by Δu/θ ≥ 0.8·Δu/θ̂ (θ
    /// within the ARC's ±20 % of θ̂) less the filter's lag, one on the deck by the deck's
    /// acceleration change over the ≈ 0.1 s the test takes (a jerk of 4 m/s³: 0.4 m/s²,
    /// against the 1 m/s² it would need at the end). Tested at a single instant
    /// (Δu/θ̂ = 1 m/s²) an airborne vehicle 7 mm above a heaving deck, whose θ̂ was 30 %
    /// low, showed a drop of 0.41 against the 0.52 the test asked: the ramp ran on and it
    /// met the deck at 0.36 m/s (campaign run 847). A contact declared 2 cm above a deck
    /// cost a 0.4 m/s drop when the ramp ran to idle; caught by Δu/θ̂ = 2 m/s² (≈ 0.1 s into
    /// the 0.5 s ramp) the vehicle has fallen about 3 mm. Only with the
    /// terminal descent (the landing resumes on it), for at most `flare_height` /
    /// `flare_speed` from the first unconfirmed contact (then the ramp runs on): each
    /// resumed flare closes the gap at `flare_speed`, so that budget catches a contact
    /// declared up to `flare_height` above the deck, whatever the flare speed (a fixed
    /// count of 3 tries closed only 2 cm at 4 cm/s, and a range reading 3 cm short then
    /// dropped the vehicle at 0.26 m/s).
    ///
    /// The range decides too, through the whole ramp: the relative observer and the last
    /// sample both more than `contact_distance` + 3σ_y above the deck, on continuous
    /// range, is a vehicle in the air. A contact declared 1 mm above a deck that then fell
    /// away opened a 5 cm gap during the ramp, which the thrust test (its reference point
    /// taken in a thrust that oscillated by ±3 N) did not see, and the vehicle met the deck
    /// at 0.79 m/s (a development variant that flew the whitened observer, campaign
    /// run 215). The range test keeps running once the thrust test's budget is spent: it
    /// cannot hold a vehicle that rests on the deck in the air (on the deck y reads ≈ 0),
    /// and the budget's argument (each resumed flare closes the gap at `flare_speed`) fails
    /// when the observer itself reads low: in the 10 000-run campaign at `0a9b86e` a
    /// resumed landing, its observer ≈ 1 cm low through range bursts, declared a second
    /// contact 8 mm above a deck that rose away, 1.7 s after the first (past the budget);
    /// the range read the 2.5 cm gap that opened in the ramp, unheeded, and the vehicle
    /// fell onto the deck at 0.453 m/s (run 1430, the campaign's one hard contact; 0.113
    /// m/s with the test kept).
    fn confirm_contact(&mut self) -> bool {
        let cfg = &self.config;
        let State::Touchdown {
            ramp_from,
            ramp_elapsed,
            accel_at_contact,
            confirmed,
            ..
        } = &mut self.state
        else {
            return true;
        };
        if Self::terminal_profile(cfg).is_none() {
            return true;
        }
        let Some(rel) = self.estimator.relative_state() else {
            return true;
        };
        // The measured gap, through the whole ramp: on the deck y reads ≈ 0. Both the
        // relative observer and the last sample more than `contact_distance` + 3σ_y above
        // it, on continuous range, is a vehicle in the air (the observer alone can read a
        // rise for a moment after an impact; the sample alone is noisier). This test has
        // no budget: it cannot hold a vehicle resting on the deck in the air.
        let gap = cfg.contact_distance + lit::<T>(3.0) * rel.sigma_y;
        if self.estimator.range_continuous()
            && rel.y > gap
            && self.estimator.last_y().is_some_and(|y| y > gap)
        {
            return false;
        }
        if self
            .mission
            .unconfirmed_since
            .is_some_and(|t0| (self.time - t0) * cfg.flare_speed >= cfg.flare_height)
        {
            return true;
        }
        if *confirmed {
            return true;
        }
        let theta = self.controller.arc.theta_hat();
        if theta <= T::zero() {
            *confirmed = true;
            return true;
        }
        // The test compares the drop of the acceleration with the drop of the thrust, both
        // linear in the time since the contact: airborne the acceleration falls at ≥ 0.8
        // of the ramp's rate r, resting it changes at the deck's jerk j. So it tells the
        // two apart only when ½·r > j, whatever its duration; a ramp slower than that
        // (the thrust already low at the contact, the ARC pressing on the deck) abstains.
        // It judged a vehicle resting on a deck whose acceleration fell by 1.5 m/s² during
        // a ramp of 1.2 m/s³ airborne, resumed the landing, lifted it off and met the deck
        // again at 0.36 m/s (sea campaign, seed 1, run 219, with the rolling hover window).
        let rate = (*ramp_from - cfg.idle_thrust) / (theta * cfg.touchdown_ramp);
        if rate < lit::<T>(2.0 * CONTACT_DECK_JERK) {
            *confirmed = true;
            return true;
        }
        let frac = (*ramp_elapsed / cfg.touchdown_ramp).min(T::one());
        let du = (*ramp_from - cfg.idle_thrust) * frac;
        let expected = du / theta;
        if expected < lit(CONTACT_CONFIRM_DROP) {
            return true;
        }
        let dropped = *accel_at_contact - self.estimator.filtered_accel();
        if dropped >= expected * lit(0.5) {
            return false;
        }
        if expected >= lit(CONTACT_CONFIRM_SURE) {
            *confirmed = true;
        }
        true
    }

    /// Back from an unconfirmed contact to the landing: the terminal descent restarts at
    /// rest at the relative observer's height (the flare then closes it at `flare_speed`).
    fn resume_landing(&mut self, change: &mut Option<ModeChange>) {
        let Some(rel) = self.estimator.relative_state() else {
            return;
        };
        if self.mission.unconfirmed_since.is_none() {
            self.mission.unconfirmed_since = Some(self.time);
        }
        if let Some(l) = self.mission.landing.as_mut() {
            l.contact_at = None;
        }
        let t = TerminalDescent::new(rel.y, T::zero());
        // The terminal approach's reference is relative (see `enter_terminal`).
        let landing = Landing {
            approach: Approach::Terminal(t),
            reference: Reference {
                z: rel.y,
                z_dot: T::zero(),
                z_ddot: T::zero(),
                phase: Phase::Flare,
            },
            contact_elapsed: T::zero(),
            measured_contact_elapsed: T::zero(),
            refused_for: T::zero(),
        };
        self.switch(State::Landing(landing), Reason::ContactNotConfirmed, change);
    }

    /// Go-around for `reason`: the climb starts from the hover observer's state
    /// (initial-condition matching); a landing's request (or a pending one) is retried
    /// while attempts remain; a suspect estimate (NIS, fault) is re-estimated from a new
    /// hover window. θ̂ returns to its initial value ([`ArcController::reset`]): an
    /// adaptation to the ground effect near the deck (k_G > 1 drives θ̂ towards m/k_G) must
    /// not carry into the climb, where k_G = 1 and that θ̂ would under-thrust.
    fn go_around(&mut self, reason: Reason, change: &mut Option<ModeChange>) {
        // The climb is a relative distance, flown on the hover observer: it starts from the
        // observer's state.
        let (z, z_dot) = self.estimator.hold_state();
        let climb = Reference {
            z,
            z_dot,
            z_ddot: T::zero(),
            phase: Phase::Hold,
        };
        let wanted = self.mission.request || self.state.mode() == Mode::Landing;
        self.mission.request = wanted && self.mission.attempts < self.config.max_attempts;
        // A suspect estimate is re-estimated from the hover window, the climb then runs
        // on the hover observer (corrected by the measured y at its own bandwidth). Lost
        // clearance makes the estimate suspect too: the hold on it let the measured
        // distance fall (e.g. an unmodelled range latency drove the bias state off). An
        // uncertain relative velocity is the deck's doing, not the UKF's: it keeps running.
        if !matches!(
            reason,
            Reason::Infeasible(_) | Reason::MeasurementTimeout | Reason::RelativeVelocityLost
        ) && self.estimator.running().is_some()
        {
            self.restart_estimator();
        }
        self.controller.arc.reset();
        // A clearance alarm in hover: the deck came within the floor of the hold, so the
        // next hover holds higher (a ratchet: each alarm raises it by the floor).
        let target = match (&self.state, reason) {
            (State::Hover { hold: Some(h) }, Reason::ClearanceLow) => {
                (*h + self.config.clearance_floor).max(self.config.safe_height)
            }
            _ => self.config.safe_height,
        };
        self.switch(State::Abort { climb, target }, reason, change);
    }

    /// The measured relative distance, projected over the watchdog's lead time (plus the
    /// age of the sample and the range latency) and the braking distance at the closing
    /// speed, is below `clearance_floor`: y − v·(t_lead + age + latency) − v²/(2·a_b) <
    /// floor, with v ≥ 0 the fastest of three closing-speed estimates — the measured
    /// distance's own rate (a deck rising under a hovering vehicle closes the gap as
    /// surely as a descent), the UKF's descent rate and the hover observer's — and a_b the
    /// climb's brake (see `climb_step`).
    fn clearance_low(&self, est: &MotionEstimate<T>) -> bool {
        let cfg = &self.config;
        let v = (-self.estimator.measured_rate())
            .max(-est.z_dot)
            .max(-self.estimator.hold_state().1)
            .max(T::zero());
        let age = self.estimator.since_measurement() + self.estimator.range_latency();
        let stop = v * age + Self::stopping_distance(cfg, v);
        self.estimator
            .last_y()
            .is_some_and(|y| y - stop < cfg.clearance_floor)
    }

    /// How far a go-around commanded now travels towards the deck at closing speed v ≥ 0:
    /// v·`watchdog_lead` (the ARC's response) + v²/(2·a_brake) (the climb's brake).
    fn stopping_distance(cfg: &LanderConfig<T>, v: T) -> T {
        v * cfg.watchdog_lead + v * v / (lit::<T>(2.0) * Self::brake(cfg))
    }

    /// How far the deck compensation may move a hover hold `h`: half its margin to
    /// `clearance_floor`, so that a wrong deck estimate alone cannot take the hold below
    /// the floor.
    fn deck_cap(cfg: &LanderConfig<T>, h: T) -> T {
        (h - cfg.clearance_floor) * lit(0.5)
    }

    /// The climb's deceleration of a descent: 80 % of the thrust margin u_max/m − g, at
    /// least the generator's `a_max` and `climb_accel`, m/s².
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    fn brake(cfg: &LanderConfig<T>) -> T {
        let g: T = lit(GRAVITY);
        (lit::<T>(0.8) * (cfg.arc.u_max / cfg.arc.mass - g))
            .max(cfg.limits.a_max)
            .max(cfg.climb_accel)
    }

    /// The hover measures the range latency (and dithers for it) until the latency flown
    /// is shown to be within [`crate::supervisor::LATENCY_TOLERANCE`] of it at 2σ, or the
    /// latency is shown to be beyond compensation; no other mode does.
    fn measuring_latency(&self) -> bool {
        matches!(self.state, State::Hover { hold: Some(_) })
            && !self.estimator.latency_measured()
            && !self.estimator.latency_out_of_range()
    }

    /// A deck model that decayed while the request waited on the range latency is
    /// refitted: when the UKF's deck had passed every check of the trigger (the request
    /// waited only on [`Waiting::RangeLatencyUnknown`]) and its own uncertainty of the deck
    /// (`NotConsistent::PlatformUncertain` / `FrequencyUncertain`) then refuses the
    /// request, the estimator restarts on the newest hover window.
    ///
    /// The UKF's phasor is only weakly observable where the deck moves little or slowly
    /// beside the vehicle's own motion errors: on a still deck its amplitude and frequency
    /// wander with their low-frequency part, and their σ grow with them. A request used to
    /// start before that mattered; the latency's measurement holds it for at least 24 s,
    /// and on Fig. 4's still ground (seed 4) Â grew from 3 mm to 2 cm and ω̂ fell from 1.9
    /// to 0.6 rad/s between 15 and 40 s, so the landing never started (at `39ce9fe`, before
    /// the measurement, it started at 20.6 s). A refit sees only the newest window, as at
    /// start-up, and the look-ahead validates it again before a landing starts. The rule is
    /// kept to this case: refitting whenever a sound deck turned uncertain (a wave group at
    /// sea) restarted the look-ahead's observation time as often as it helped (1 000-run
    /// sweep, seed 1: 801 soft inside against 804).
    fn watch_model_decay(&mut self, w: Waiting) {
        let uncertain = matches!(
            w,
            Waiting::NotConsistent(
                NotConsistent::PlatformUncertain | NotConsistent::FrequencyUncertain
            )
        );
        if matches!(w, Waiting::RangeLatencyUnknown) {
            self.mission.model_was_sound = true;
        } else if uncertain && self.mission.model_was_sound {
            self.restart_estimator();
        }
    }

    /// Back to the hover window (refitted on its newest data); the look-ahead's
    /// predictions belong to the old filter.
    fn restart_estimator(&mut self) {
        self.estimator.restart();
        self.window_live = false;
        self.mission.model_was_sound = false;
    }

    /// Feeds the look-ahead check ([`LandingWindow`]) while the UKF runs: reset when the
    /// UKF (re)starts, then every step the deck prediction of this step's estimate and,
    /// when a relative distance arrived, the deck height it implies, ẑ − y (σ² = σ_z² +
    /// σ_y²); nothing during a dropout.
    fn watch_window(&mut self, dt: T, est: &MotionEstimate<T>, y: Option<T>) {
        if self.estimator.running().is_none() {
            self.window_live = false;
            return;
        }
        if !self.window_live {
            self.window.reset();
            self.window_live = true;
        }
        let sigma_y = self.config.estimator.range_sigma;
        let obs = y.map(|y| DeckObservation::from_measurement(est, y, sigma_y));
        // Inputs are finite (validated, and the UKF's estimate is checked by it); an error
        // changes nothing, and the window then stays unfilled: the trigger waits.
        let _ = self
            .window
            .update(dt, &DeckPrediction::from(est), obs.as_ref());
    }

    /// Committed to the deck: a go-around could no longer stop `deck_guard_height` above
    /// it. Judged only on what is still believable:
    /// - the last measurement the UKF's gate accepted (an outlier is not believed), if at
    ///   most `measurement_timeout` old: its distance, projected over its age and the range
    ///   latency, minus the stopping distance v·`watchdog_lead` + v²/(2·a_brake) at the
    ///   closing speed v, is at most `deck_guard_height`;
    /// - a trusted estimate (NIS within its threshold, no fault): the same with the
    ///   estimated relative distance while measurements are accepted; without them (the
    ///   estimate is then a pure prediction) only the estimated distance itself within
    ///   `deck_guard_height`.
    ///
    /// v is the faster of the estimated relative velocity (even distrusted: erring towards
    /// committed) and, with a fresh sample, the measured distance's rate. When neither
    /// distance is believable — a UKF whose gate has locked every sample out, say — the
    /// vehicle is not committed: a go-around on what is known is the safe choice. From a
    /// committed state an abort only turns a landing into a contact during a climb, so
    /// contact wins. `deck_guard_height = 0` turns the guard off.
    fn committed(&self, est: &MotionEstimate<T>, trusted: bool) -> bool {
        Self::committed_to(&self.config, &self.estimator, est, trusted)
    }

    /// [`Self::committed`] from the parts it reads.
    fn committed_to(
        cfg: &LanderConfig<T>,
        estimator: &EstimatorStage<T>,
        est: &MotionEstimate<T>,
        trusted: bool,
    ) -> bool {
        let h = cfg.deck_guard_height;
        if h <= T::zero() {
            return false;
        }
        let accepted = estimator
            .accepted_y()
            .filter(|(_, age)| *age <= cfg.measurement_timeout);
        let mut v = (est.zd_dot - est.z_dot).max(T::zero());
        if estimator.since_measurement() <= cfg.measurement_timeout {
            v = v.max(-estimator.measured_rate());
        }
        let stop = Self::stopping_distance(cfg, v);
        let by_measurement =
            accepted.is_some_and(|(y, age)| y - v * (age + estimator.range_latency()) - stop <= h);
        let by_estimate = trusted
            && if accepted.is_some() {
                est.relative_distance() - stop <= h
            } else {
                est.relative_distance() <= h
            };
        by_measurement || by_estimate
    }

    /// Plans a landing from the current estimate: the §VI-D trigger, a full window of
    /// consistent innovations, a feasible plan, the look-ahead, then the range latency.
    fn try_start(&mut self, dt: T, est: &MotionEstimate<T>) -> Result<Landing<T>, Waiting> {
        let cfg = self.config;
        if self.dt_mean > lit::<T>(MAX_LANDING_DT * (1.0 + DT_JITTER)) {
            return Err(Waiting::ControlRateTooSlow);
        }
        self.estimator
            .consistency_check(&cfg.trigger, cfg.measurement_timeout, dt, est)?;
        self.estimator.nis_settled(cfg.nis_abort_threshold)?;
        // With the terminal descent the contact speed is `flare_speed` plus the relative
        // observer's velocity error: start only if 2σ of that error keeps the contact
        // within the soft bound (`window.quiescent_speed`). The observer's deck-jerk density
        // follows the deck, so a short, steep sea shows here as a large σ(ẏ).
        if Self::terminal_profile(&cfg).is_some()
            && !self
                .estimator
                .recent_sigma_y_dot()
                .is_some_and(|s| Self::velocity_known(&cfg, s))
        {
            return Err(Waiting::RelativeVelocityUncertain);
        }
        let infeasible = |e: GeneratorError| match e {
            GeneratorError::Infeasible { reason } => Waiting::Infeasible(reason),
            _ => Waiting::Infeasible(InfeasibleReason::NumericalFailure),
        };
        let mut generator = TrajectoryGenerator::new(cfg.limits)
            .map_err(|_| Waiting::Infeasible(InfeasibleReason::NumericalFailure))?;
        // The generator lands on the flare point, `flare_height` above the platform: it runs
        // in a frame shifted down by that height.
        let h_f = cfg.flare_height;
        let r = generator
            .start(est.z - h_f, est.z_dot, &est.platform)
            .map_err(infeasible)?;
        let plan = generator.plan(&est.platform).map_err(infeasible)?;
        let unreserved = GeneratorConfig {
            decel_reserve: T::zero(),
            ..cfg.limits
        };
        let time_optimal = plan_landing(&unreserved, est.z, est.z_dot, &est.platform)
            .map_or(plan.touchdown, |p| p.touchdown);
        let planned_duration = plan.touchdown + h_f / cfg.flare_speed;
        // The look-ahead: the deck prediction the plan rests on must have been validated
        // `window.horizon` ahead, and the predicted deck motion until the planned contact
        // must be inside the envelope.
        let verdict = self
            .window
            .assess(&est.platform, &cfg.limits, planned_duration)
            .map_err(|_| Waiting::Infeasible(InfeasibleReason::NumericalFailure))?;
        if let Some(refusal) = verdict.refusal {
            return Err(Waiting::Window(refusal));
        }
        // Last, so that a request waiting on the latency has passed everything else: the
        // range latency flown must be known to be within the tolerance.
        self.estimator.latency_ready()?;
        self.mission.landing = Some(LandingRecord {
            started_at: self.time,
            plan,
            time_optimal,
            planned_duration,
            contact_at: None,
        });
        Ok(Landing {
            approach: Approach::Generator(generator),
            reference: Reference { z: r.z + h_f, ..r },
            contact_elapsed: T::zero(),
            measured_contact_elapsed: T::zero(),
            refused_for: T::zero(),
        })
    }

    /// Advances the landing reference to t_k + dt: the generator's (shifted up by the flare
    /// height), then, once the generator has touched down on the flare point, the flare:
    /// z_r = ẑ_d + h with h falling at `flare_speed` (down to −2·`flare_height`, so that a
    /// platform estimated slightly low is still reached). `Err` is the go-around reason.
    ///
    /// `touched`: this landing has already declared a contact that the thrust ramp did not
    /// confirm (it resumed within `flare_height` of the deck). Its terminal descent then
    /// never climbs blind: the blind floor is capped at the reference height it has. A
    /// vehicle that has just touched the deck gains no margin by leaving it, and the climb
    /// is a leap: in the 10 000-run campaign at `cbdbe37` a vehicle resting on the deck in
    /// a resumed landing lost the range for 0.28 s, the floor climbed at full thrust to
    /// 16 cm, and it fell back onto the deck at 0.306 m/s (run 3804, the campaign's only hard
    /// contact).
    fn landing_step(
        inputs: &StepInputs<'_, T>,
        landing: &mut Landing<T>,
        committed: &dyn Fn() -> bool,
    ) -> Result<(), Reason> {
        let StepInputs {
            cfg,
            dt,
            est,
            rel,
            since_measurement,
            touched,
        } = *inputs;
        let h_f = cfg.flare_height;
        let terminal = Self::terminal_profile(cfg);
        if let Approach::Terminal(t) = &mut landing.approach {
            if let Some(p) = terminal {
                // Never descend blind: while the relative distance is not measured the
                // reference keeps the margin `blind_floor` (and is not anchored to an
                // observer that only extrapolates).
                let hold = Self::blind_floor(cfg, rel, since_measurement)
                    .map(|h| if touched { h.min(t.height()) } else { h });
                if let (Some(r), None) = (rel, hold) {
                    t.resume(r.y);
                    t.anchor(&p, r.y, p.flare_height * lit(0.5));
                }
                landing.reference = t.step_with(&p, dt, hold);
            }
            return Ok(());
        }
        // The measured relative state closes faster than the terminal profile allows (the
        // deck came up sooner than predicted, a dropout left the plan behind): the terminal
        // descent takes over now, on what is measured. So it does when the relative
        // distance stops being measured: the plan would go on descending onto a deck that
        // is only predicted (every hard contact of the 10 000-run campaign at 521d556 had a
        // 0.2–0.46 s range burst in its last second), while the terminal descent never
        // descends blind and keeps the margin of `blind_floor` until the samples return.
        if let (Some(p), Some(r), Approach::Generator(_)) = (terminal, rel, &landing.approach) {
            let hold = Self::blind_floor(cfg, rel, since_measurement);
            if hold.is_some() || p.exceeded(r.y, r.y_dot) {
                Self::enter_terminal(landing, &p, r, dt, hold);
                return Ok(());
            }
        }
        let generator = match &mut landing.approach {
            Approach::Terminal(_) => return Ok(()),
            Approach::Flare { h } => {
                let v_f = cfg.flare_speed;
                let floor = -lit::<T>(2.0) * h_f;
                let (h_next, v_rel) = if *h - v_f * dt > floor {
                    (*h - v_f * dt, -v_f)
                } else {
                    (floor, T::zero())
                };
                let m = est.platform.motion_at(dt);
                *h = h_next;
                landing.reference = Reference {
                    z: m.zd + h_next,
                    z_dot: m.zd_dot + v_rel,
                    z_ddot: m.zd_ddot,
                    phase: Phase::Flare,
                };
                return Ok(());
            }
            Approach::Generator(g) => g,
        };
        let in_decel = generator.phase() == Phase::Decelerate;
        // After refusals the generator has not advanced: advance it over the whole interval.
        let step_dt = dt + landing.refused_for;
        let refused = |landing: &mut Landing<T>, reason: InfeasibleReason| {
            landing.refused_for += dt;
            // Committed to the deck, a refusal is not coasted through: the coast keeps the
            // last acceleration, towards the deck after an Ω1 re-plan (a 9 cm, 1 Hz deck:
            // 0.2 s of coasting at −4 m/s² met the rising deck at 0.75 m/s).
            if landing.refused_for > cfg.infeasible_persist || committed() {
                return Err(Reason::Infeasible(reason));
            }
            // Coast: the reference continues on its acceleration until the generator
            // accepts again (or the refusal persists).
            let r = landing.reference;
            landing.reference = Reference {
                z: r.z + r.z_dot * dt + r.z_ddot * dt * dt * lit::<T>(0.5),
                z_dot: r.z_dot + r.z_ddot * dt,
                ..r
            };
            Ok(())
        };
        match generator.step(step_dt, &est.platform) {
            Ok(r) => {
                landing.refused_for = T::zero();
                let landed = r.phase == Phase::Landed && h_f > T::zero();
                if let (true, Some(p), Some(rel)) = (r.phase == Phase::Landed, terminal, rel) {
                    Self::enter_terminal(landing, &p, rel, dt, None);
                    return Ok(());
                }
                if landed {
                    landing.approach = Approach::Flare { h: h_f };
                }
                landing.reference = Reference {
                    z: r.z + h_f,
                    phase: if landed { Phase::Flare } else { r.phase },
                    ..r
                };
                Ok(())
            }
            // At the end of Ω3 an estimate change larger than the reserve can absorb leaves
            // the generator unable to stop on (or already below) the flare point; with a
            // flare that is harmless (the flare point is `flare_height` above the deck):
            // start the flare from the current height instead of going around.
            Err(GeneratorError::Infeasible {
                reason: InfeasibleReason::CannotStopAbovePlatform | InfeasibleReason::BelowPlatform,
            }) if in_decel && (h_f > T::zero() || terminal.is_some()) => {
                Self::settle_on_deck(inputs, landing)
            }
            Err(GeneratorError::Infeasible { reason: r }) => refused(landing, r),
            Err(_) => refused(landing, InfeasibleReason::NumericalFailure),
        }
    }

    /// Ends the landing without the generator: the terminal descent on the measured
    /// relative state when it is configured and the state is known, else the flare from
    /// the reference's height above the estimated deck (at most `flare_height`; with no
    /// flare, the reference on the deck itself). Neither refuses.
    fn settle_on_deck(inputs: &StepInputs<'_, T>, landing: &mut Landing<T>) -> Result<(), Reason> {
        let StepInputs {
            cfg, dt, est, rel, ..
        } = *inputs;
        if let (Some(p), Some(rel)) = (Self::terminal_profile(cfg), rel) {
            Self::enter_terminal(landing, &p, rel, dt, None);
            return Ok(());
        }
        let h = (landing.reference.z - est.platform.motion_at(dt).zd)
            .max(T::zero())
            .min(cfg.flare_height);
        landing.approach = Approach::Flare {
            h: h + cfg.flare_speed * dt,
        };
        Self::landing_step(inputs, landing, &|| false)
    }

    /// `true` when the relative observer knows ẏ well enough for a soft contact on the
    /// terminal descent: the contact speed is `flare_speed` plus the velocity error, and
    /// 2σ(ẏ) of that error must keep it within the soft bound (`window.quiescent_speed`;
    /// σ(ẏ) ≤ 0.055 m/s with the sea settings).
    /// The landing starts only when the largest σ(ẏ) of the last 3 s passes (a landing
    /// lasts about that long, and a range that drops out in bursts leaves ẏ poorly known
    /// after each: in the 10 000-run campaign at `e3a4b19` four of the six hard contacts
    /// had bursts of 0.28–0.47 s every few seconds on a steep sea).
    ///
    /// A rule on the hard class instead (`flare_speed` + 4σ(ẏ) ≤ 2·`quiescent_speed`,
    /// σ(ẏ) ≤ 0.065) was tried at `6abae31`: a declined request is never soft, and it
    /// landed more softly (10 000 runs inside the envelope: 8 240 soft, 128 firm, 1 hard
    /// against 7 833, 156, 0 at `4be27ec`), but run 5980 (H_s 1.9 m, 45 ms latency, 4 %
    /// dropouts) touched at 0.11 m/s, was judged airborne by the thrust ramp, lifted off the
    /// deck in the ground effect and met it again at 0.31 m/s. Until that re-contact is
    /// safe, the rule stays on the soft class.
    fn velocity_known(cfg: &LanderConfig<T>, sigma_y_dot: T) -> bool {
        Self::contact_speed_at_2_sigma(cfg, sigma_y_dot) <= cfg.window.quiescent_speed
    }

    /// The terminal descent's contact speed with a 2σ error of the relative observer's ẏ:
    /// `flare_speed` + 2·σ(ẏ), what the start rule and the landing's re-check bound.
    fn contact_speed_at_2_sigma(cfg: &LanderConfig<T>, sigma_y_dot: T) -> T {
        cfg.flare_speed + lit::<T>(2.0) * sigma_y_dot
    }

    /// `true` while a started landing may go on with the relative observer's ẏ: a contact
    /// at 2σ of its error stays within twice the soft bound, `flare_speed` + 2·σ(ẏ) ≤
    /// 2·`window.quiescent_speed` (a NaN σ fails). The start rule ([`Self::velocity_known`])
    /// asks for the soft bound itself, so the two are a hysteresis of a factor of about 2.4
    /// in σ(ẏ) (0.055 and 0.13 m/s with the sea settings). The test acts whenever an abort
    /// can (not once [`Self::committed`]), blind or not: a wave group that arrives after
    /// the start raises the deck's jerk, and a range burst over it leaves ẏ unknown; in
    /// the 10 000-run campaign at `743dc20` both hard contacts flew on σ(ẏ) of 0.1–0.3 m/s
    /// into the deck (0.303 and 0.480 m/s), from a state a climb could still stop above
    /// it.
    fn velocity_kept(cfg: &LanderConfig<T>, sigma_y_dot: T) -> bool {
        Self::contact_speed_at_2_sigma(cfg, sigma_y_dot)
            <= lit::<T>(2.0) * cfg.window.quiescent_speed
    }

    /// `true` while the relative distance is not being measured: more than a fifth of
    /// `measurement_timeout` without a sample (several missed samples of any working
    /// sensor). The terminal descent never descends blind.
    fn blind(cfg: &LanderConfig<T>, since_measurement: T) -> bool {
        since_measurement > cfg.measurement_timeout * lit(0.2)
    }

    /// While [`Self::blind`], the relative height the terminal reference keeps at least
    /// (`None` when the distance is measured):
    ///
    /// h_min = h_f + 3·σ_y + a_dev·t_b²,
    ///
    /// t_b the time since the last sample, σ_y the relative observer's (growing as it
    /// extrapolates), and a_dev = `window.max_accel_fraction`·a_max the largest deck
    /// acceleration a landing is started on: the observer extrapolates the deck's
    /// acceleration as constant, and a deck that swings from +a_dev to −a_dev meanwhile
    /// deviates from that by at most ½·2a_dev·t_b². Holding the height a burst began at
    /// is not enough near the deck (a 0.34 s burst 0.12 m up met a deck that stopped
    /// falling at 0.58 m/s); climbing to this margin is.
    fn blind_floor(
        cfg: &LanderConfig<T>,
        rel: Option<RelativeState<T>>,
        since_measurement: T,
    ) -> Option<T> {
        if !Self::blind(cfg, since_measurement) {
            return None;
        }
        let a_dev = cfg.window.max_accel_fraction * cfg.limits.a_max;
        let sigma = rel.map_or(T::zero(), |r| r.sigma_y);
        Some(
            cfg.flare_height
                + lit::<T>(3.0) * sigma
                + a_dev * since_measurement * since_measurement,
        )
    }

    /// The terminal descent's profile (`None` when `terminal_decel` is 0): decelerating at
    /// `terminal_decel` to `flare_speed` at `flare_height`, accelerating down towards it at
    /// most |a_min|, braking a faster state at most with the climb's brake (80 % of the
    /// thrust margin), relative speed at most v_max.
    fn terminal_profile(cfg: &LanderConfig<T>) -> Option<TerminalProfile<T>> {
        if cfg.terminal_decel <= T::zero() {
            return None;
        }
        Some(TerminalProfile {
            decel: cfg.terminal_decel,
            accel: cfg.limits.a_min.abs(),
            brake: Self::brake(cfg).max(cfg.terminal_decel),
            flare_height: cfg.flare_height,
            flare_speed: cfg.flare_speed,
            v_max: cfg.limits.v_max,
        })
    }

    /// Hands the landing to the terminal descent, starting from the relative observer's
    /// state (bumpless), and advances it by `dt`.
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    fn enter_terminal(
        landing: &mut Landing<T>,
        p: &TerminalProfile<T>,
        rel: RelativeState<T>,
        dt: T,
        hold: Option<T>,
    ) {
        let mut t = TerminalDescent::new(rel.y, rel.y_dot);
        landing.reference = t.step_with(p, dt, hold);
        landing.approach = Approach::Terminal(t);
        landing.refused_for = T::zero();
    }

    /// Contact: once the approach is done (the flare reached the estimated deck, h ≤ 0, or,
    /// without a flare, the generator touched down), the estimated relative distance
    /// ẑ − ẑ_d is at most `contact_distance` and the vehicle descends relative to the deck
    /// slower than `contact_speed` (the deck has stopped it, while the flare reference
    /// keeps descending), for `contact_time` in a row. Uses the filtered distance and
    /// velocity, so that noisy samples cannot fake a contact.
    ///
    /// The measurement decides too. When the estimate is distrusted (`distrust`: NIS over
    /// its threshold or a fault), the last measured distance `y` at most
    /// `contact_distance` plus 3·`range_sigma` (the range noise) for `contact_time` in a
    /// row is a contact; when it is trusted, `y` at most `contact_distance` itself for
    /// `contact_time` (a vehicle still 2σ above the deck passes that for a whole
    /// `contact_time` with negligible probability, so the thrust ramp never starts early
    /// and drops the vehicle), whatever the estimate says. On a deck the UKF's relative
    /// velocity can be off (a touchdown's accelerometer spike, or a deck it predicts badly) while the
    /// range reads 0: waiting for the estimate then leaves the flare reference sinking into
    /// the deck, the ARC winding up against it, and, with the ground effect, the vehicle
    /// lifting off and falling back (a 3 m/s contact on a sea campaign run).
    ///
    /// The terminal descent judges both tests on what it flies on: its approach is done
    /// once it is in the flare (h_r ≤ `flare_height`) with `fresh` range data, the resting
    /// test uses the relative observer's ŷ, ẏ̂, and the measured band is never widened (a
    /// distrusted UKF says nothing about the relative observer).
    ///
    /// The measured test counts only while the range arrives at its usual rate
    /// (`continuous`: no gap of more than three typical intervals; a sample held over a
    /// dropout is not a measurement), and so does the terminal descent's resting test: the
    /// relative observer extrapolated through a dropout is not evidence of a deck (a
    /// contact declared 50 ms into a 0.2 s burst, on an observer 1 cm low, started the ramp
    /// 7 mm above a deck falling away: campaign run 847). The generator's approach keeps
    /// the paper's rule: its UKF predicts the deck through a dropout with a model.
    #[allow(clippy::too_many_arguments)]
    fn contact(
        cfg: &LanderConfig<T>,
        landing: &mut Landing<T>,
        dt: T,
        est: &MotionEstimate<T>,
        rel: Option<RelativeState<T>>,
        y: Option<T>,
        distrust: bool,
        fresh: bool,
        continuous: bool,
    ) -> bool {
        let approach_done = match &landing.approach {
            Approach::Flare { h } => *h <= T::zero(),
            Approach::Terminal(t) => fresh && t.height() <= cfg.flare_height,
            Approach::Generator(g) => cfg.flare_height <= T::zero() && g.landed(),
        };
        // The terminal descent judges on the relative observer it flies on.
        let (distance, rel_v) = match (&landing.approach, rel) {
            (Approach::Terminal(_), Some(r)) => (r.y, r.y_dot),
            _ => (est.relative_distance(), est.z_dot - est.zd_dot),
        };
        let terminal = matches!(landing.approach, Approach::Terminal(_));
        let resting = approach_done
            && (continuous || !terminal)
            && distance <= cfg.contact_distance
            && rel_v >= -cfg.contact_speed;
        if resting {
            landing.contact_elapsed += dt;
        } else {
            landing.contact_elapsed = T::zero();
        }
        // The wider band is for a distrusted UKF; the terminal descent does not fly on it
        // (a 4 cm band declared a contact 3 cm up over a deck the UKF had lost).
        let y_max = if distrust && !terminal {
            cfg.contact_distance + lit::<T>(3.0) * cfg.estimator.range_sigma
        } else {
            cfg.contact_distance
        };
        if approach_done && continuous && y.is_some_and(|y| y <= y_max) {
            landing.measured_contact_elapsed += dt;
        } else {
            landing.measured_contact_elapsed = T::zero();
        }
        landing.contact_elapsed >= cfg.contact_time
            || landing.measured_contact_elapsed >= cfg.contact_time
    }

    /// Advances the go-around reference by `dt`: toward `target` at most `climb_speed`,
    /// accelerating by at most `climb_accel`, so that it stops at the target. A descent
    /// in progress is braked harder, with 80 % of the thrust margin u_max/m − g (at least
    /// the generator's `a_max`): an abort close to the deck must stop short of it.
    fn climb_step(cfg: &LanderConfig<T>, climb: &mut Reference<T>, target: T, dt: T) {
        let r = *climb;
        let d = target - r.z;
        let a_up = cfg.climb_accel;
        let v_des = if d >= T::zero() {
            (lit::<T>(2.0) * a_up * d).sqrt().min(cfg.climb_speed)
        } else {
            -(lit::<T>(2.0) * a_up * -d).sqrt().min(cfg.climb_speed)
        };
        let brake = Self::brake(cfg);
        let a_lim = if r.z_dot < T::zero() { brake } else { a_up };
        let dv = (v_des - r.z_dot).max(-a_up * dt).min(a_lim * dt);
        let v = r.z_dot + dv;
        *climb = Reference {
            z: r.z + (r.z_dot + v) * lit::<T>(0.5) * dt,
            z_dot: v,
            z_ddot: dv / dt,
            phase: Phase::Hold,
        };
    }
}

impl<T: Real> Controller<T> {
    /// The ARC's thrust for `reference` from the estimated state; on an error (unreachable
    /// after input validation unless the estimate overflowed) the last thrust is held rather
    /// than garbage commanded.
    fn track(
        &mut self,
        dt: T,
        reference: &Reference<T>,
        est: &MotionEstimate<T>,
    ) -> (T, Option<ArcOutput<T>>) {
        self.track_state(dt, reference, est.z, est.z_dot)
    }

    /// [`Controller::track`] from a height and velocity estimate (z, ż).
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    fn track_state(
        &mut self,
        dt: T,
        reference: &Reference<T>,
        z: T,
        z_dot: T,
    ) -> (T, Option<ArcOutput<T>>) {
        match self.arc.step(dt, reference, z, z_dot) {
            Ok(out) => (out.u, Some(out)),
            Err(_) => (self.last_thrust, None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sea scenarios' terminal descent: the flare at 4 cm/s, the soft bound 0.15 m/s.
    fn sea() -> LanderConfig<f64> {
        LanderConfig {
            terminal_decel: 4.4,
            flare_height: 0.05,
            flare_speed: 0.04,
            ..LanderConfig::default()
        }
    }

    /// The start rule admits σ(ẏ) up to (0.15 − 0.04)/2 = 0.055 m/s, and the re-check
    /// keeps a landing up to (2·0.15 − 0.04)/2 = 0.13 m/s: whatever starts is kept, and NaN
    /// passes neither.
    #[test]
    fn start_rule_keeps_a_2_sigma_contact_soft_and_the_recheck_keeps_what_started() {
        let cfg = sea();
        let soft = cfg.window.quiescent_speed;
        let start = (soft - cfg.flare_speed) / 2.0;
        let kept = (2.0 * soft - cfg.flare_speed) / 2.0;
        assert!((start - 0.055).abs() < 1e-12 && (kept - 0.13).abs() < 1e-12);
        assert!(Lander::velocity_known(&cfg, start * (1.0 - 1e-9)));
        assert!(!Lander::velocity_known(&cfg, start * (1.0 + 1e-9)));
        assert!(Lander::velocity_kept(&cfg, kept * (1.0 - 1e-9)));
        assert!(!Lander::velocity_kept(&cfg, kept * (1.0 + 1e-9)));
        for i in 0..=1000 {
            let s = f64::from(i) * 2e-4;
            assert!(!Lander::velocity_known(&cfg, s) || Lander::velocity_kept(&cfg, s));
        }
        assert!(!Lander::velocity_known(&cfg, f64::NAN));
        assert!(!Lander::velocity_kept(&cfg, f64::NAN));
    }
}
