//! The closed loop: sensors → controller → plant, at the scenario's control rate, driving
//! the core exactly as firmware would (one `Lander::step` per period).

use crate::Result;
use crate::controller::{self, Frame, StepRecord};
use crate::log::{
    ControlMsg, EstimateMsg, LogMeta, LogOptions, Logger, ModeMsg, ReferenceMsg, SensorsMsg,
    TruthMsg,
};
use crate::plant::{Contact, Plant, PlantState};
use crate::platform::Platform;
use crate::scenario::Scenario;
use crate::sensors::{SensorReading, Sensors};
use quadland_core::{Mode, Phase, PlatformMotion};
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

macro_rules! trace {
    ($($(#[$m:meta])* $f:ident),* $(,)?) => {
        /// One `Vec<f64>` per signal, one sample per control period (all the same length).
        #[derive(Debug, Clone, Default, PartialEq, Serialize)]
        pub struct Trace { $($(#[$m])* pub $f: Vec<f64>,)* }
        impl Trace {
            /// (name, samples) of every column, in a fixed order.
            pub fn columns(&self) -> Vec<(&'static str, &[f64])> {
                vec![$((stringify!($f), self.$f.as_slice()),)*]
            }
            /// Number of samples.
            pub fn len(&self) -> usize { self.t.len() }
            /// No samples.
            pub fn is_empty(&self) -> bool { self.t.is_empty() }
        }
    };
}

trace!(
    /// Sim time, s.
    t,
    /// True height, m.
    z,
    /// True velocity, m/s.
    z_dot,
    /// True platform height, m.
    zd,
    /// True platform velocity, m/s.
    zd_dot,
    /// Estimated height, m.
    z_hat,
    /// Estimated velocity, m/s.
    z_dot_hat,
    /// Estimated platform height, m (NaN before the UKF runs).
    zd_hat,
    /// Estimated platform velocity, m/s (NaN before the UKF runs).
    zd_dot_hat,
    /// Estimated platform frequency, rad/s (NaN before the UKF runs).
    omega_hat,
    /// Estimated relative distance ŷ of the relative-state observer, m (NaN before the
    /// first sample; the baselines' own relative estimate).
    rel_hat,
    /// Estimated relative velocity of the relative-state observer, m/s.
    rel_dot_hat,
    /// Reference z_r, m.
    z_ref,
    /// Reference velocity, m/s.
    z_ref_dot,
    /// Reference acceleration, m/s².
    z_ref_ddot,
    /// Thrust command, N.
    u,
    /// θ̂, kg (NaN when the ARC did not run).
    theta_hat,
    /// ŵ1, m.
    w1,
    /// ŵ2, m/s.
    w2,
    /// NIS of this step's innovation (NaN without one).
    nis,
    /// Mode as an integer, see [`MODE_NAMES`].
    mode,
    /// Reference phase as an integer, see [`PHASE_NAMES`].
    phase,
    /// Relative distance measured (NaN when missing).
    rel_distance,
    /// Measured acceleration, m/s².
    accel_meas,
);

/// The `mode` column's codes: `MODES[k]` is the mode written as `k` (names: [`MODE_NAMES`]).
pub const MODES: [Mode; 5] = [
    Mode::Hover,
    Mode::Landing,
    Mode::Touchdown,
    Mode::Off,
    Mode::Abort,
];
/// `mode` column integer → name: `MODE_NAMES[k] == MODES[k].as_str()` (a test checks).
pub const MODE_NAMES: [&str; 5] = ["hover", "landing", "touchdown", "off", "abort"];
/// The `phase` column's codes: `PHASES[k]` is the phase written as `k`.
pub const PHASES: [Phase; 7] = [
    Phase::Accelerate,
    Phase::Coast,
    Phase::Decelerate,
    Phase::Landed,
    Phase::Hold,
    Phase::Flare,
    Phase::Terminal,
];
/// `phase` column integer → name: `PHASE_NAMES[k] == PHASES[k].as_str()` (a test checks).
pub const PHASE_NAMES: [&str; 7] = [
    "accelerate",
    "coast",
    "decelerate",
    "landed",
    "hold",
    "flare",
    "terminal",
];

/// The `mode` column's code of `m` (its index in [`MODES`]; NaN for a mode not listed).
pub fn mode_code(m: Mode) -> f64 {
    MODES
        .iter()
        .position(|x| *x == m)
        .map_or(f64::NAN, |k| k as f64)
}

/// The `phase` column's code of `p` (its index in [`PHASES`]; NaN for a phase not listed).
pub fn phase_code(p: Phase) -> f64 {
    PHASES
        .iter()
        .position(|x| *x == p)
        .map_or(f64::NAN, |k| k as f64)
}

/// The numbers a run is judged by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The plant touched the platform and the controller reached Touchdown/Off.
    pub landed: bool,
    /// From the trigger of the attempt that made the first contact to that contact, s (NaN
    /// if none).
    pub landing_time: f64,
    /// The generator's planned duration at that trigger (without a contact: at the last
    /// trigger), s (NaN for the baseline).
    pub planned_landing_time: f64,
    /// The time-optimal bound from the state at that trigger (the generator without
    /// deceleration reserve and flare, to zero relative velocity at full a_max), s (NaN for
    /// the baseline): `landing_time` over it is how far from time-optimal the landing was.
    pub time_optimal_landing_time: f64,
    /// Time of that trigger (without a contact: of the last), s (NaN if it never
    /// triggered).
    pub trigger_time: f64,
    /// Relative velocity ż − ż_d at first contact, m/s (NaN if none).
    pub touchdown_velocity: f64,
    /// Smallest z − z_d before the first contact, m.
    pub min_clearance: f64,
    /// Largest |z − z_r| while landing, m.
    pub max_tracking_error: f64,
    /// Largest |z − z_r| over the last 0.3 m above the platform while landing, m.
    pub final_tracking_error: f64,
    /// RMS of ẑ_d − z_d after the UKF starts, m (NaN if it never ran).
    pub zd_error_rms: f64,
    /// Max of |ẑ_d − z_d| after the UKF starts, m.
    pub zd_error_max: f64,
    /// Landing attempts.
    pub attempts: u32,
    /// Go-arounds.
    pub aborts: u32,
    /// Reasons of the go-arounds, in order.
    pub abort_reasons: Vec<String>,
    /// The controller's mode at the end.
    pub final_mode: String,
    /// Simulated time, s.
    pub sim_time: f64,
    /// The run was interrupted.
    pub interrupted: bool,
    /// Time `request_landing()` was called, s (NaN if never).
    pub request_time: f64,
    /// Time of the first contact, s (NaN without contact).
    pub first_contact_time: f64,
    /// Every contact with the platform (the touchdown, bounces, contacts while hovering).
    pub contacts: u32,
    /// Contacts while the controller was not landing (hover, go-around, climb): the
    /// safety invariant says there are none.
    pub contacts_outside_landing: u32,
    /// Largest |ż − ż_d| over all contacts, m/s (NaN without contact).
    pub worst_contact_speed: f64,
    /// The controller's mode at the first contact ("" without contact).
    pub contact_mode: String,
    /// The last mode change's reason ("" if none).
    pub last_reason: String,
    /// Why a pending request still waited at the end ("" if it did not wait).
    pub final_waiting: String,
    /// z − z_d at the end, m.
    pub final_clearance: f64,
    /// ż at the end, m/s.
    pub final_z_dot: f64,
    /// A non-finite number appeared in the controller's outputs (thrust, estimate,
    /// reference).
    pub non_finite: bool,
    /// The range latency the estimators used at the end, s (NaN for a baseline).
    pub range_latency_flown: f64,
    /// The range latency the hover measured, s (NaN before enough dither, or a baseline).
    pub latency_measured: f64,
    /// σ of that measurement, s.
    pub latency_sigma: f64,
}

impl Summary {
    /// The names of [`Summary::to_pairs`], in order.
    pub fn pair_names() -> Vec<&'static str> {
        Self::empty()
            .to_pairs()
            .into_iter()
            .map(|(n, _)| n)
            .collect()
    }

    /// A summary of a run that did nothing yet (NaN metrics, no contact).
    pub fn empty() -> Self {
        Self {
            landed: false,
            landing_time: f64::NAN,
            planned_landing_time: f64::NAN,
            time_optimal_landing_time: f64::NAN,
            trigger_time: f64::NAN,
            touchdown_velocity: f64::NAN,
            min_clearance: f64::NAN,
            max_tracking_error: f64::NAN,
            final_tracking_error: f64::NAN,
            zd_error_rms: f64::NAN,
            zd_error_max: f64::NAN,
            attempts: 0,
            aborts: 0,
            abort_reasons: Vec::new(),
            final_mode: String::new(),
            sim_time: 0.0,
            interrupted: false,
            request_time: f64::NAN,
            first_contact_time: f64::NAN,
            contacts: 0,
            contacts_outside_landing: 0,
            worst_contact_speed: f64::NAN,
            contact_mode: String::new(),
            last_reason: String::new(),
            final_waiting: String::new(),
            final_clearance: f64::NAN,
            final_z_dot: f64::NAN,
            non_finite: false,
            range_latency_flown: f64::NAN,
            latency_measured: f64::NAN,
            latency_sigma: f64::NAN,
        }
    }

    /// The numeric fields as (name, value); booleans as 0/1.
    pub fn to_pairs(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("landed", f64::from(u8::from(self.landed))),
            ("landing_time", self.landing_time),
            ("planned_landing_time", self.planned_landing_time),
            ("time_optimal_landing_time", self.time_optimal_landing_time),
            ("trigger_time", self.trigger_time),
            ("touchdown_velocity", self.touchdown_velocity),
            ("min_clearance", self.min_clearance),
            ("max_tracking_error", self.max_tracking_error),
            ("final_tracking_error", self.final_tracking_error),
            ("zd_error_rms", self.zd_error_rms),
            ("zd_error_max", self.zd_error_max),
            ("attempts", f64::from(self.attempts)),
            ("aborts", f64::from(self.aborts)),
            ("sim_time", self.sim_time),
            ("request_time", self.request_time),
            ("first_contact_time", self.first_contact_time),
            ("contacts", f64::from(self.contacts)),
            (
                "contacts_outside_landing",
                f64::from(self.contacts_outside_landing),
            ),
            ("worst_contact_speed", self.worst_contact_speed),
            ("final_clearance", self.final_clearance),
            ("final_z_dot", self.final_z_dot),
            ("non_finite", f64::from(u8::from(self.non_finite))),
            ("range_latency_flown", self.range_latency_flown),
            ("latency_measured", self.latency_measured),
            ("latency_sigma", self.latency_sigma),
        ]
    }
}

/// A run's trace and summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimResult {
    /// Every signal at the control rate.
    pub trace: Trace,
    /// The judged numbers.
    pub summary: Summary,
}

/// Runs `scenario` with `seed`; with `log`, writes an MCAP with all six topics.
pub fn simulate(scenario: &Scenario, seed: u64, log: Option<&Path>) -> Result<SimResult> {
    simulate_with(scenario, seed, log, None)
}

/// [`simulate`] with a stop flag (set by a Ctrl-C handler): when it becomes true the loop
/// ends, the log is finished and the partial result returned (`summary.interrupted`).
pub fn simulate_with(
    scenario: &Scenario,
    seed: u64,
    log: Option<&Path>,
    stop: Option<&AtomicBool>,
) -> Result<SimResult> {
    simulate_logged(scenario, seed, log, &LogOptions::default(), stop)
}

/// [`simulate_with`] with the log's [`LogOptions`] (its format: protobuf or JSON).
pub fn simulate_logged(
    scenario: &Scenario,
    seed: u64,
    log: Option<&Path>,
    log_options: &LogOptions,
    stop: Option<&AtomicBool>,
) -> Result<SimResult> {
    scenario.validate()?;
    let platform = Platform::new(&scenario.platform, seed)?;
    let mut plant = Plant::new(scenario.plant)?;
    let mut sensors = Sensors::new(&scenario.sensors, seed)?;
    let mut logger = match log {
        Some(p) => {
            if let Some(dir) = p.parent() {
                if !dir.as_os_str().is_empty() {
                    std::fs::create_dir_all(dir)?;
                }
            }
            let mut meta = LogMeta::new(scenario.name.clone(), seed);
            meta.scenario_toml = Some(scenario.to_toml_string()?);
            meta.extra
                .insert("version".into(), env!("CARGO_PKG_VERSION").into());
            meta.extra
                .insert("controller".into(), format!("{:?}", scenario.controller));
            Some(Logger::create_with_options(p, &meta, log_options)?)
        }
        None => None,
    };
    let res = run_loop(
        scenario,
        &platform,
        &mut plant,
        &mut sensors,
        logger.as_mut(),
        stop,
    );
    if let Some(l) = logger {
        l.finish()?;
    }
    res
}

/// The one recorder: turns each step's truth, sensors and [`StepRecord`] into the trace,
/// the MCAP log and the metrics of the [`Summary`].
struct Recorder<'a> {
    trace: Trace,
    log: Option<&'a mut Logger>,
    request_time: Option<f64>,
    trigger: Option<f64>,
    planned: f64,
    /// The time-optimal bound at the last trigger, s.
    time_optimal: f64,
    /// The trigger, plan and time-optimal bound of the attempt that made the first contact.
    contact_attempt: Option<(f64, f64, f64)>,
    aborts: u32,
    abort_reasons: Vec<String>,
    last_reason: String,
    waiting: Option<&'static str>,
    /// The controller's last latency record.
    latency: Option<crate::controller::LatencyRecord>,
    min_clear: f64,
    max_err: f64,
    final_err: f64,
    zd_err2: f64,
    zd_err_n: usize,
    zd_err_max: f64,
    mode: Option<Mode>,
    reached_touchdown: bool,
    contacts: u32,
    contacts_outside: u32,
    worst_contact: f64,
    contact_mode: String,
    non_finite: bool,
}

/// NaN/∞ → 0 for the log's fixed-size arrays.
fn fin(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

impl<'a> Recorder<'a> {
    fn new(log: Option<&'a mut Logger>) -> Self {
        Self {
            trace: Trace::default(),
            log,
            request_time: None,
            trigger: None,
            contact_attempt: None,
            planned: f64::NAN,
            time_optimal: f64::NAN,
            aborts: 0,
            abort_reasons: Vec::new(),
            last_reason: String::new(),
            waiting: None,
            latency: None,
            min_clear: f64::INFINITY,
            max_err: 0.0,
            final_err: 0.0,
            zd_err2: 0.0,
            zd_err_n: 0,
            zd_err_max: 0.0,
            mode: None,
            reached_touchdown: false,
            contacts: 0,
            contacts_outside: 0,
            worst_contact: f64::NAN,
            contact_mode: String::new(),
            non_finite: false,
        }
    }

    /// One control period: the truth before the plant step, the sensor reading the
    /// controller got, and what it returned. `touched` says whether the plant has
    /// touched the platform before this step.
    fn record(
        &mut self,
        t: f64,
        s: &PlantState,
        m: &PlatformMotion<f64>,
        rd: &SensorReading,
        touched: bool,
        rec: &StepRecord,
    ) -> Result<()> {
        let clearance = s.z - m.zd;
        if !touched {
            self.min_clear = self.min_clear.min(clearance);
        }
        let previous_mode = self.mode.replace(rec.mode);
        self.waiting = rec.waiting;
        self.latency = rec.latency.or(self.latency);
        self.reached_touchdown |= matches!(rec.mode, Mode::Touchdown | Mode::Off);
        let e = &rec.estimate;
        let r = &rec.reference;
        self.non_finite |= ![rec.thrust, e.z, e.z_dot, r.z, r.z_dot, r.z_ddot]
            .iter()
            .all(|v| v.is_finite());
        if let Some(c) = &rec.change {
            // A trigger is a landing started from the hover; a landing resumed after an
            // unconfirmed contact (from the touchdown) is the same attempt, and its time
            // is not a trigger (counting it gave "landing time: -2.1 s from the trigger").
            if c.to == Mode::Landing && previous_mode != Some(Mode::Touchdown) {
                self.trigger = Some(t);
                self.planned = rec.planned_duration.unwrap_or(f64::NAN);
                self.time_optimal = rec.time_optimal.unwrap_or(f64::NAN);
            }
            if c.to == Mode::Abort {
                self.aborts += 1;
                self.abort_reasons.push(format!("t={t:.2}: {}", c.reason));
            }
            self.last_reason.clone_from(&c.reason);
            if let Some(lg) = self.log.as_deref_mut() {
                lg.write(&ModeMsg {
                    t,
                    mode: c.to.as_str().into(),
                    reason: c.reason.clone(),
                })?;
            }
        }
        // Metrics.
        if e.ready && !touched {
            let err = e.zd - m.zd;
            self.zd_err2 += err * err;
            self.zd_err_n += 1;
            self.zd_err_max = self.zd_err_max.max(err.abs());
        }
        if rec.mode == Mode::Landing {
            let te = match r.frame {
                Frame::Absolute => (s.z - r.z).abs(),
                Frame::Relative => (clearance - r.z).abs(),
            };
            self.max_err = self.max_err.max(te);
            if clearance <= 0.3 {
                self.final_err = self.final_err.max(te);
            }
        }
        // Trace.
        let nan = f64::NAN;
        let ready = |v: f64| if e.ready { v } else { nan };
        let c = rec.control;
        let tr = &mut self.trace;
        tr.t.push(t);
        tr.z.push(s.z);
        tr.z_dot.push(s.z_dot);
        tr.zd.push(m.zd);
        tr.zd_dot.push(m.zd_dot);
        tr.z_hat.push(e.z);
        tr.z_dot_hat.push(e.z_dot);
        tr.zd_hat.push(ready(e.zd));
        tr.zd_dot_hat.push(ready(e.zd_dot));
        tr.omega_hat.push(ready(e.omega));
        tr.rel_hat.push(e.rel);
        tr.rel_dot_hat.push(e.rel_dot);
        tr.z_ref.push(r.z);
        tr.z_ref_dot.push(r.z_dot);
        tr.z_ref_ddot.push(r.z_ddot);
        tr.u.push(rec.thrust);
        tr.theta_hat.push(c.map_or(nan, |c| c.theta_hat));
        tr.w1.push(c.map_or(nan, |c| c.w1));
        tr.w2.push(c.map_or(nan, |c| c.w2));
        tr.nis.push(rec.nis.unwrap_or(nan));
        tr.mode.push(mode_code(rec.mode));
        tr.phase.push(phase_code(r.phase));
        tr.rel_distance.push(rd.rel_distance.unwrap_or(nan));
        tr.accel_meas.push(rd.accel);
        // Log.
        if let Some(lg) = self.log.as_deref_mut() {
            let (x, p) = e.state.unwrap_or(([nan; 5], [nan; 5]));
            lg.write(&EstimateMsg {
                t,
                x: x.map(fin),
                p_diag: p.map(fin),
                nis: rec.nis,
                z: e.z,
                z_dot: e.z_dot,
                zd: e.zd,
                zd_dot: e.zd_dot,
                zd_ddot: e.zd_ddot,
                rel: e.rel.is_finite().then_some(e.rel),
                rel_dot: e.rel_dot.is_finite().then_some(e.rel_dot),
                rel_sigma_dot: e.rel_sigma_dot.is_finite().then_some(e.rel_sigma_dot),
                rel_jerk_gain: e.rel_jerk_gain.is_finite().then_some(e.rel_jerk_gain),
                rel_noise_scale: e.rel_noise_scale.is_finite().then_some(e.rel_noise_scale),
            })?;
            lg.write(&ReferenceMsg {
                t,
                z: r.z,
                z_dot: r.z_dot,
                z_ddot: r.z_ddot,
                phase: r.phase.as_str().into(),
            })?;
            lg.write(&ControlMsg {
                t,
                u: rec.thrust,
                theta_hat: c.map_or(0.0, |c| c.theta_hat),
                w1: c.map_or(0.0, |c| c.w1),
                w2: c.map_or(0.0, |c| c.w2),
                saturated: c.is_some_and(|c| c.saturated),
            })?;
            lg.write(&TruthMsg {
                t,
                z: s.z,
                z_dot: s.z_dot,
                zd: m.zd,
                zd_dot: m.zd_dot,
                contact: s.landed,
            })?;
            lg.write(&SensorsMsg {
                t,
                rel_distance: rd.rel_distance,
                accel: rd.accel,
            })?;
        }
        Ok(())
    }

    /// A new contact (the plant reached the platform during the step after `mode`).
    fn contact(&mut self, c: &Contact, mode: Mode) {
        self.contacts += 1;
        if self.contacts == 1 {
            self.contact_mode = mode.as_str().to_string();
            // A go-around and a retry later, the last trigger is not this attempt's
            // (counting it gave "landing time: -24.35 s from the trigger").
            self.contact_attempt = self.trigger.map(|tg| (tg, self.planned, self.time_optimal));
        }
        if !matches!(mode, Mode::Landing | Mode::Touchdown | Mode::Off) {
            self.contacts_outside += 1;
        }
        let v = c.rel_velocity.abs();
        self.worst_contact = if self.worst_contact.is_nan() {
            v
        } else {
            self.worst_contact.max(v)
        };
    }

    /// The trigger time and planned duration a run is judged by: those of the attempt
    /// that made the first contact, or, without a contact, of the last attempt.
    fn attempt(&self, contact: bool) -> (Option<f64>, f64, f64) {
        match self.contact_attempt {
            Some((tg, p, o)) if contact => (Some(tg), p, o),
            _ => (self.trigger, self.planned, self.time_optimal),
        }
    }

    fn summary(
        self,
        plant: &Plant,
        platform: &Platform,
        t: f64,
        attempts: u32,
        interrupted: bool,
    ) -> (Trace, Summary) {
        let contact = plant.touchdown();
        let (trigger, planned, time_optimal) = self.attempt(contact.is_some());
        let lt = match (contact, trigger) {
            (Some(c), Some(tg)) => c.t - tg,
            _ => f64::NAN,
        };
        let st = plant.state();
        let n = self.zd_err_n;
        let summary = Summary {
            landed: contact.is_some() && self.reached_touchdown,
            landing_time: lt,
            planned_landing_time: planned,
            time_optimal_landing_time: time_optimal,
            trigger_time: trigger.unwrap_or(f64::NAN),
            touchdown_velocity: contact.map_or(f64::NAN, |c| c.rel_velocity),
            min_clearance: self.min_clear,
            max_tracking_error: self.max_err,
            final_tracking_error: self.final_err,
            zd_error_rms: if n > 0 {
                (self.zd_err2 / n as f64).sqrt()
            } else {
                f64::NAN
            },
            zd_error_max: if n > 0 { self.zd_err_max } else { f64::NAN },
            attempts,
            aborts: self.aborts,
            abort_reasons: self.abort_reasons,
            final_mode: self.mode.map_or("", |m| m.as_str()).to_string(),
            sim_time: t,
            interrupted,
            request_time: self.request_time.unwrap_or(f64::NAN),
            first_contact_time: contact.map_or(f64::NAN, |c| c.t),
            contacts: self.contacts,
            contacts_outside_landing: self.contacts_outside,
            worst_contact_speed: self.worst_contact,
            contact_mode: self.contact_mode,
            last_reason: self.last_reason,
            final_waiting: self.waiting.unwrap_or("").to_string(),
            final_clearance: st.z - platform.zd(st.t),
            final_z_dot: st.z_dot,
            non_finite: self.non_finite,
            range_latency_flown: self.latency.map_or(f64::NAN, |l| l.flown),
            latency_measured: self.latency.map_or(f64::NAN, |l| l.measured),
            latency_sigma: self.latency.map_or(f64::NAN, |l| l.sigma),
        };
        (self.trace, summary)
    }
}

fn run_loop(
    sc: &Scenario,
    platform: &Platform,
    plant: &mut Plant,
    sensors: &mut Sensors,
    log: Option<&mut Logger>,
    stop: Option<&AtomicBool>,
) -> Result<SimResult> {
    let dt = sc.control_dt;
    let mut ctl = controller::for_scenario(sc)?;
    let mut rec = Recorder::new(log);
    let n = (sc.duration / dt).ceil() as usize;
    let (mut t, mut off_since, mut interrupted) = (0.0, None::<f64>, false);
    for k in 0..n {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            interrupted = true;
            break;
        }
        t = k as f64 * dt;
        let s = plant.state();
        let m = platform.motion(t);
        let rd = sensors.update(t, s.z - m.zd, plant.acceleration())?;
        if rec.request_time.is_none() && t >= sc.land_request_at {
            rec.request_time = Some(t);
            ctl.request_landing();
        }
        let out = ctl.step(dt, rd.accel, rd.rel_distance)?;
        rec.record(t, &s, &m, &rd, plant.touchdown().is_some(), &out)?;
        let contacts = plant.contact_count();
        plant.step(dt, out.thrust, platform, t)?;
        if plant.contact_count() > contacts {
            if let Some(c) = plant.last_contact() {
                rec.contact(&c, out.mode);
            }
        }
        // Stop half a second after the motors are off.
        if out.mode == Mode::Off {
            let since = *off_since.get_or_insert(t);
            if t - since >= 0.5 {
                break;
            }
        }
    }
    let (trace, summary) = rec.summary(plant, platform, t, ctl.attempts(), interrupted);
    Ok(SimResult { trace, summary })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A contact, a go-around and a retry: the landing time is the contacting attempt's
    /// (the summary took the last trigger: "landing time: -24.35 s from the trigger" on
    /// campaign run 5172 at `dfaff91`, whose first contact was at 29.40 s in the attempt
    /// triggered at 25.77 s, and the last trigger at 53.75 s).
    #[test]
    fn the_landing_time_is_the_contacting_attempts() {
        let mut r = Recorder::new(None);
        assert_eq!(r.attempt(false).0, None);
        r.trigger = Some(25.77);
        r.planned = 2.8;
        r.time_optimal = 2.1;
        let c = Contact {
            t: 29.40,
            rel_velocity: -0.3,
            zd_dot: 0.0,
        };
        r.contact(&c, Mode::Landing);
        // The go-around and the retry.
        r.trigger = Some(53.75);
        r.planned = 2.6;
        r.time_optimal = 2.0;
        // A second contact (the retry's touchdown) leaves the first contact's attempt.
        r.contact(&Contact { t: 56.9, ..c }, Mode::Landing);
        assert_eq!(r.attempt(true), (Some(25.77), 2.8, 2.1));
        // Without a contact the last attempt is the one reported.
        assert_eq!(r.attempt(false), (Some(53.75), 2.6, 2.0));
    }
}
