//! The closed loop: sensors → controller → plant, at the scenario's control rate, driving
//! the core exactly as firmware would (one `Lander::step` per period).

use crate::baseline::{DivergenceLander, DivergenceMode};
use crate::log::{
    ControlMsg, EstimateMsg, LogMeta, Logger, ModeMsg, ReferenceMsg, SensorsMsg, TruthMsg,
};
use crate::plant::Plant;
use crate::platform::Platform;
use crate::scenario::{Controller, Scenario};
use crate::sensors::Sensors;
use crate::{Result, SimError};
use quadland_core::Phase;
use quadland_core::{Lander, Mode};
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

/// `mode` column integer → name (index).
pub const MODE_NAMES: [&str; 5] = ["hover", "landing", "touchdown", "off", "abort"];
/// `phase` column integer → name (index).
pub const PHASE_NAMES: [&str; 6] = [
    "accelerate",
    "coast",
    "decelerate",
    "landed",
    "hold",
    "flare",
];

fn mode_index(m: Mode) -> usize {
    match m {
        Mode::Hover => 0,
        Mode::Landing => 1,
        Mode::Touchdown => 2,
        Mode::Off => 3,
        Mode::Abort => 4,
    }
}

fn phase_index(p: Phase) -> usize {
    match p {
        Phase::Accelerate => 0,
        Phase::Coast => 1,
        Phase::Decelerate => 2,
        Phase::Landed => 3,
        Phase::Hold => 4,
        Phase::Flare => 5,
    }
}

/// The numbers a run is judged by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The plant touched the platform and the controller reached Touchdown/Off.
    pub landed: bool,
    /// From the (last) landing trigger to the plant's first contact, s (NaN if none).
    pub landing_time: f64,
    /// The generator's planned duration at the (last) trigger, s (NaN for the baseline).
    pub planned_landing_time: f64,
    /// Time of the landing trigger, s (NaN if it never triggered).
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
}

impl Summary {
    /// The numeric fields as (name, value); booleans as 0/1.
    pub fn to_pairs(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("landed", f64::from(u8::from(self.landed))),
            ("landing_time", self.landing_time),
            ("planned_landing_time", self.planned_landing_time),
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
            Some(Logger::create(p, &meta)?)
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

enum Ctl {
    Proposed(Box<Lander<f64>>),
    Divergence(DivergenceLander),
}

fn run_loop(
    sc: &Scenario,
    platform: &Platform,
    plant: &mut Plant,
    sensors: &mut Sensors,
    mut log: Option<&mut Logger>,
    stop: Option<&AtomicBool>,
) -> Result<SimResult> {
    let dt = sc.control_dt;
    let arc = sc.lander.arc;
    let mut ctl = match sc.controller {
        Controller::Proposed => Ctl::Proposed(Box::new(
            Lander::new(sc.lander).map_err(|e| SimError::Lander(e.to_string()))?,
        )),
        Controller::Divergence => Ctl::Divergence(DivergenceLander::new(
            sc.baseline,
            arc.mass,
            sc.plant.gravity,
            arc.u_min,
            arc.u_max,
        )),
    };
    let n = (sc.duration / dt).ceil() as usize;
    let mut tr = Trace::default();
    let mut requested = false;
    let mut trigger: Option<f64> = None;
    let mut planned = f64::NAN;
    let mut aborts = 0u32;
    let mut abort_reasons = Vec::new();
    let mut min_clear = f64::INFINITY;
    let mut max_err: f64 = 0.0;
    let mut final_err: f64 = 0.0;
    let (mut e2, mut ecount, mut emax) = (0.0, 0usize, 0.0f64);
    let mut final_mode = String::new();
    let mut off_since: Option<f64> = None;
    let mut interrupted = false;
    let mut t = 0.0;
    let mut reached_touchdown = false;
    for k in 0..n {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            interrupted = true;
            break;
        }
        t = k as f64 * dt;
        let s = plant.state();
        let m = platform.motion(t);
        let rd = sensors.update(t, s.z - m.zd, plant.acceleration())?;
        if plant.touchdown().is_none() {
            min_clear = min_clear.min(s.z - m.zd);
        }
        if !requested && t >= sc.land_request_at {
            requested = true;
            match &mut ctl {
                Ctl::Proposed(l) => l.request_landing(),
                Ctl::Divergence(d) => d.request_landing(),
            }
        }
        let (thrust, mode_i, landing);
        match &mut ctl {
            Ctl::Proposed(l) => {
                let cmd = l
                    .step(dt, rd.accel, rd.rel_distance)
                    .map_err(|e| SimError::Lander(e.to_string()))?;
                thrust = cmd.thrust;
                mode_i = mode_index(cmd.mode);
                landing = cmd.mode == Mode::Landing;
                reached_touchdown |= matches!(cmd.mode, Mode::Touchdown | Mode::Off);
                final_mode = cmd.mode.as_str().to_string();
                if let Some(c) = cmd.change {
                    if c.to == Mode::Landing {
                        trigger = Some(t);
                        if let Some(rec) = l.landing() {
                            planned = rec.planned_duration;
                        }
                    }
                    if c.to == Mode::Abort {
                        aborts += 1;
                        abort_reasons.push(format!("t={t:.2}: {}", c.reason));
                    }
                    if let Some(lg) = log.as_deref_mut() {
                        lg.write(&ModeMsg {
                            t,
                            mode: c.to.as_str().into(),
                            reason: c.reason.to_string(),
                        })?;
                    }
                }
                let diag = l
                    .diagnostics()
                    .copied()
                    .ok_or_else(|| SimError::Lander("no diagnostics after a step".into()))?;
                let e = diag.estimate;
                let r = diag.reference;
                let ready = diag.estimator_ready;
                let nan = f64::NAN;
                tr.z_hat.push(e.z);
                tr.z_dot_hat.push(e.z_dot);
                tr.zd_hat.push(if ready { e.zd } else { nan });
                tr.zd_dot_hat.push(if ready { e.zd_dot } else { nan });
                tr.omega_hat.push(if ready { e.omega } else { nan });
                tr.z_ref.push(r.z);
                tr.z_ref_dot.push(r.z_dot);
                tr.z_ref_ddot.push(r.z_ddot);
                tr.phase.push(phase_index(r.phase) as f64);
                let c = diag.control;
                tr.theta_hat.push(c.map_or(nan, |c| c.theta_hat));
                tr.w1.push(c.map_or(nan, |c| c.w1));
                tr.w2.push(c.map_or(nan, |c| c.w2));
                tr.nis.push(diag.innovation.map_or(nan, |i| i.nis));
                if ready && plant.touchdown().is_none() {
                    let err = e.zd - m.zd;
                    e2 += err * err;
                    ecount += 1;
                    emax = emax.max(err.abs());
                }
                if landing {
                    let te = (s.z - r.z).abs();
                    max_err = max_err.max(te);
                    if s.z - m.zd <= 0.3 {
                        final_err = final_err.max(te);
                    }
                }
                if let Some(lg) = log.as_deref_mut() {
                    let (x, p) = match l.ukf() {
                        Some(u) => {
                            let x = u.x();
                            let p = u.P();
                            (
                                [x[0], x[1], x[2], x[3], x[4]],
                                [p[(0, 0)], p[(1, 1)], p[(2, 2)], p[(3, 3)], p[(4, 4)]],
                            )
                        }
                        None => ([nan; 5], [nan; 5]),
                    };
                    let fin = |v: f64| if v.is_finite() { v } else { 0.0 };
                    lg.write(&EstimateMsg {
                        t,
                        x: x.map(fin),
                        p_diag: p.map(fin),
                        nis: diag.innovation.map(|i| i.nis),
                        z: e.z,
                        z_dot: e.z_dot,
                        zd: e.zd,
                        zd_dot: e.zd_dot,
                        zd_ddot: e.zd_ddot,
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
                        u: cmd.thrust,
                        theta_hat: c.map_or(0.0, |c| c.theta_hat),
                        w1: c.map_or(0.0, |c| c.w1),
                        w2: c.map_or(0.0, |c| c.w2),
                        saturated: c.is_some_and(|c| c.saturated),
                    })?;
                }
            }
            Ctl::Divergence(d) => {
                let before = d.mode();
                let o = d.step(dt, rd.accel, rd.rel_distance);
                thrust = o.thrust;
                mode_i = match o.mode {
                    DivergenceMode::Hold => 0,
                    DivergenceMode::Descend => 1,
                    DivergenceMode::Touchdown => 2,
                    DivergenceMode::Off => 3,
                };
                landing = o.mode == DivergenceMode::Descend;
                reached_touchdown |= mode_i >= 2;
                final_mode = MODE_NAMES[mode_i].to_string();
                if before != o.mode {
                    if o.mode == DivergenceMode::Descend {
                        trigger = Some(t);
                    }
                    if let Some(lg) = log.as_deref_mut() {
                        lg.write(&ModeMsg {
                            t,
                            mode: MODE_NAMES[mode_i].into(),
                            reason: "divergence baseline".into(),
                        })?;
                    }
                }
                let nan = f64::NAN;
                // Heights are relative to the platform's mean: ẑ = ŷ (+ unknown z_d).
                tr.z_hat.push(o.y_hat);
                tr.z_dot_hat.push(o.y_dot_hat);
                tr.zd_hat.push(nan);
                tr.zd_dot_hat.push(nan);
                tr.omega_hat.push(nan);
                let zr = if d.z_ref.is_finite() {
                    d.z_ref
                } else {
                    o.y_hat
                };
                tr.z_ref.push(zr);
                tr.z_ref_dot.push(o.y_ref_dot);
                tr.z_ref_ddot.push(-sc.baseline.divergence * o.y_ref_dot);
                tr.phase.push(4.0);
                tr.theta_hat.push(nan);
                tr.w1.push(nan);
                tr.w2.push(nan);
                tr.nis.push(nan);
                if landing {
                    max_err = max_err.max((s.z - m.zd - zr).abs());
                }
                if let Some(lg) = log.as_deref_mut() {
                    lg.write(&EstimateMsg {
                        t,
                        x: [o.y_hat, o.y_dot_hat, 0.0, 0.0, 0.0],
                        p_diag: [0.0; 5],
                        nis: None,
                        z: o.y_hat,
                        z_dot: o.y_dot_hat,
                        zd: 0.0,
                        zd_dot: 0.0,
                        zd_ddot: 0.0,
                    })?;
                    lg.write(&ReferenceMsg {
                        t,
                        z: zr,
                        z_dot: o.y_ref_dot,
                        z_ddot: 0.0,
                        phase: "hold".into(),
                    })?;
                    lg.write(&ControlMsg {
                        t,
                        u: o.thrust,
                        theta_hat: arc.mass,
                        w1: 0.0,
                        w2: 0.0,
                        saturated: false,
                    })?;
                }
            }
        }
        tr.t.push(t);
        tr.z.push(s.z);
        tr.z_dot.push(s.z_dot);
        tr.zd.push(m.zd);
        tr.zd_dot.push(m.zd_dot);
        tr.u.push(thrust);
        tr.mode.push(mode_i as f64);
        tr.rel_distance.push(rd.rel_distance.unwrap_or(f64::NAN));
        tr.accel_meas.push(rd.accel);
        if let Some(lg) = log.as_deref_mut() {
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
        plant.step(dt, thrust, platform, t)?;
        // Stop half a second after the motors are off.
        if mode_i == 3 {
            let since = *off_since.get_or_insert(t);
            if t - since >= 0.5 {
                break;
            }
        }
    }
    let contact = plant.touchdown();
    let attempts = match &ctl {
        Ctl::Proposed(l) => u32::from(l.attempts()),
        Ctl::Divergence(_) => u32::from(trigger.is_some()),
    };
    let lt = match (contact, trigger) {
        (Some(c), Some(tg)) => c.t - tg,
        _ => f64::NAN,
    };
    let summary = Summary {
        landed: contact.is_some() && reached_touchdown,
        landing_time: lt,
        planned_landing_time: planned,
        trigger_time: trigger.unwrap_or(f64::NAN),
        touchdown_velocity: contact.map_or(f64::NAN, |c| c.rel_velocity),
        min_clearance: min_clear,
        max_tracking_error: max_err,
        final_tracking_error: final_err,
        zd_error_rms: if ecount > 0 {
            (e2 / ecount as f64).sqrt()
        } else {
            f64::NAN
        },
        zd_error_max: if ecount > 0 { emax } else { f64::NAN },
        attempts,
        aborts,
        abort_reasons,
        final_mode,
        sim_time: t,
        interrupted,
    };
    Ok(SimResult { trace: tr, summary })
}
