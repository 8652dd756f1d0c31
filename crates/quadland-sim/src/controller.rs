//! The controllers the simulator can fly, behind one trait: each step returns a
//! [`StepRecord`] (the thrust, the mode, and what the controller believes), and the
//! simulator's one recorder turns it into the trace, the MCAP log and the metrics.
//!
//! - [`Proposed`]: the paper's structure through the core's `Lander::step`;
//! - [`crate::baseline::DivergenceLander`]: the constant-divergence landing of ref. [1];
//! - [`crate::baseline::ConstantSpeedLander`]: a PX4/ArduPilot-style constant-speed descent.
//!
//! Modes are the core's [`Mode`] (names from [`Mode::as_str`]); a baseline maps its own
//! states onto them (hold → hover, descend → landing, land detected → touchdown, off).

use crate::scenario::{Controller, Scenario};
use crate::{Result, SimError};
use quadland_core::{Lander, Mode, Phase};

/// A mode change of this step.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeChangeRecord {
    /// The mode entered.
    pub to: Mode,
    /// Why, in words (the core's `Reason::as_str`, or the baseline's rule).
    pub reason: String,
}

/// What the controller believes about the vehicle and the platform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimateRecord {
    /// The platform estimate is valid (the UKF runs); false for the baselines.
    pub ready: bool,
    /// ẑ, m (for a relative-only controller: the relative distance estimate).
    pub z: f64,
    /// ż̂, m/s.
    pub z_dot: f64,
    /// ẑ_d, m (0 when not estimated).
    pub zd: f64,
    /// ż̂_d, m/s.
    pub zd_dot: f64,
    /// z̈̂_d, m/s².
    pub zd_ddot: f64,
    /// ω̂, rad/s.
    pub omega: f64,
    /// The filter state and the diagonal of its covariance (first five entries), if any.
    pub state: Option<([f64; 5], [f64; 5])>,
    /// The relative-state observer's ŷ and ẏ̂, m, m/s (NaN when the controller has none).
    pub rel: f64,
    /// See `rel`.
    pub rel_dot: f64,
    /// The relative observer's σ(ẏ), m/s (what the terminal descent's start rule tests), and
    /// its whiteness gain k on q_j² (NaN when the controller has none).
    pub rel_sigma_dot: f64,
    /// See `rel_sigma_dot`.
    pub rel_jerk_gain: f64,
    /// The relative observer's measured range-noise scale λ (NaN when the controller has
    /// none).
    pub rel_noise_scale: f64,
}

/// Which height the reference is expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// Absolute height z_r (the tracking error is z − z_r).
    Absolute,
    /// Height above the platform (the tracking error is z − z_d − z_r).
    Relative,
}

/// The reference tracked in this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceRecord {
    /// The frame of `z`.
    pub frame: Frame,
    /// z_r, m.
    pub z: f64,
    /// ż_r, m/s.
    pub z_dot: f64,
    /// z̈_r, m/s².
    pub z_ddot: f64,
    /// The generator's phase (baselines: `Hold`).
    pub phase: Phase,
}

/// The adaptive controller's internals, when it produced the thrust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlRecord {
    /// θ̂, kg.
    pub theta_hat: f64,
    /// ŵ1, m.
    pub w1: f64,
    /// ŵ2, m/s.
    pub w2: f64,
    /// The command saturated.
    pub saturated: bool,
}

/// Everything one controller step reports.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Thrust command, N.
    pub thrust: f64,
    /// Mode after the step.
    pub mode: Mode,
    /// Set when the mode changed in this step.
    pub change: Option<ModeChangeRecord>,
    /// Set on the step a landing starts: the planned duration, s (NaN without a plan).
    pub planned_duration: Option<f64>,
    /// Set on the step a landing starts: the time-optimal bound from the same state (the
    /// generator without deceleration reserve and flare, to zero relative velocity), s
    /// (NaN without a plan).
    pub time_optimal: Option<f64>,
    /// Why a pending landing request waits (hover only), in words.
    pub waiting: Option<&'static str>,
    /// The estimate.
    pub estimate: EstimateRecord,
    /// The reference.
    pub reference: ReferenceRecord,
    /// The adaptive controller's internals.
    pub control: Option<ControlRecord>,
    /// NIS of this step's innovation.
    pub nis: Option<f64>,
    /// The range latency flown and measured (the proposed controller only).
    pub latency: Option<LatencyRecord>,
}

/// The range latency the estimators use and the hover's measurement of it, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencyRecord {
    /// The latency the estimators date the range with (configured, or adopted from the
    /// measurement).
    pub flown: f64,
    /// The measured latency L̂ (NaN before enough blocks).
    pub measured: f64,
    /// σ(L̂) (NaN before enough blocks).
    pub sigma: f64,
}

/// A landing controller driven by the simulator at the control rate, with the inputs
/// firmware has (dt, measured acceleration, the relative distance when a sample arrived).
pub trait LandingController: Send {
    /// Asks for a landing (from the next step on).
    fn request_landing(&mut self);
    /// One control period.
    fn step(&mut self, dt: f64, accel: f64, rel_distance: Option<f64>) -> Result<StepRecord>;
    /// Landing attempts started so far.
    fn attempts(&self) -> u32;
}

/// The controller a scenario asks for.
pub fn for_scenario(sc: &Scenario) -> Result<Box<dyn LandingController>> {
    let arc = sc.lander.arc;
    Ok(match sc.controller {
        Controller::Proposed => Box::new(Proposed::new(sc)?),
        Controller::Divergence => Box::new(crate::baseline::DivergenceLander::new(
            sc.baseline,
            arc.mass,
            sc.plant.gravity,
            arc.u_min,
            arc.u_max,
        )),
        Controller::Px4 => Box::new(crate::baseline::ConstantSpeedLander::new(
            sc.px4,
            arc.mass,
            sc.plant.gravity,
            arc.u_min,
            arc.u_max,
        )),
    })
}

/// The paper's structure: the core's [`Lander`] (UKF + generator + ARC).
pub struct Proposed {
    lander: Box<Lander<f64>>,
}

impl Proposed {
    /// The Lander with the scenario's configuration.
    pub fn new(sc: &Scenario) -> Result<Self> {
        Ok(Self {
            lander: Box::new(Lander::new(sc.lander).map_err(|e| SimError::Lander(e.to_string()))?),
        })
    }
}

impl LandingController for Proposed {
    fn request_landing(&mut self) {
        self.lander.request_landing();
    }

    fn step(&mut self, dt: f64, accel: f64, rel_distance: Option<f64>) -> Result<StepRecord> {
        let l = &mut self.lander;
        let cmd = l
            .step(dt, accel, rel_distance)
            .map_err(|e| SimError::Lander(e.to_string()))?;
        let change = cmd.change.map(|c| ModeChangeRecord {
            to: c.to,
            reason: c.reason.to_string(),
        });
        let planned_duration = match &change {
            Some(c) if c.to == Mode::Landing => {
                Some(l.landing().map_or(f64::NAN, |r| r.planned_duration))
            }
            _ => None,
        };
        let time_optimal =
            planned_duration.map(|_| l.landing().map_or(f64::NAN, |r| r.time_optimal));
        let state = l.ukf().map(|u| {
            let x = u.x();
            let p = u.P();
            (
                std::array::from_fn(|i| x[i]),
                std::array::from_fn(|i| p[(i, i)]),
            )
        });
        let d = l
            .diagnostics()
            .copied()
            .ok_or_else(|| SimError::Lander("no diagnostics after a step".into()))?;
        let e = d.estimate;
        let r = d.reference;
        Ok(StepRecord {
            thrust: cmd.thrust,
            mode: cmd.mode,
            change,
            planned_duration,
            time_optimal,
            waiting: d.waiting.as_ref().map(|w| w.as_str()),
            estimate: EstimateRecord {
                ready: d.estimator_ready,
                z: e.z,
                z_dot: e.z_dot,
                zd: e.zd,
                zd_dot: e.zd_dot,
                zd_ddot: e.zd_ddot,
                omega: e.omega,
                state,
                rel: d.relative.map_or(f64::NAN, |r| r.y),
                rel_dot: d.relative.map_or(f64::NAN, |r| r.y_dot),
                rel_sigma_dot: d.relative.map_or(f64::NAN, |r| r.sigma_y_dot),
                rel_jerk_gain: d.relative.map_or(f64::NAN, |r| r.jerk_gain),
                rel_noise_scale: d.relative.map_or(f64::NAN, |r| r.noise_scale),
            },
            reference: ReferenceRecord {
                frame: Frame::Absolute,
                z: r.z,
                z_dot: r.z_dot,
                z_ddot: r.z_ddot,
                phase: r.phase,
            },
            control: d.control.map(|c| ControlRecord {
                theta_hat: c.theta_hat,
                w1: c.w1,
                w2: c.w2,
                saturated: c.saturated,
            }),
            nis: d.innovation.map(|i| i.nis),
            latency: Some(LatencyRecord {
                flown: d.range_latency,
                measured: d.latency.map_or(f64::NAN, |l| l.latency),
                sigma: d.latency.map_or(f64::NAN, |l| l.sigma),
            }),
        })
    }

    fn attempts(&self) -> u32 {
        u32::from(self.lander.attempts())
    }
}
