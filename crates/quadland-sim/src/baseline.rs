//! The benchmark of §VI-B: the constant optical-flow-divergence landing of Herissé et al.
//! 2012 (the paper's ref. 1).
//!
//! The divergence of the optical flow is ż_rel/z_rel with z_rel = z − z_d the relative
//! distance. Holding it at −c (c > 0) gives the reference velocity
//!
//! ```text
//!   ż_rel,ref = −c·z_rel        (so z_rel(t) = z_rel(0)·e^{−c t}: asymptotic only)
//! ```
//!
//! The relative distance and its rate are estimated by a two-state filter driven by the
//! measured acceleration (the platform's acceleration is unknown and ignored) and corrected
//! by each relative-distance sample with constant gains (`l1`, `l2`, an α–β filter).
//! Thrust: feedforward of the reference's acceleration plus velocity feedback,
//!
//! ```text
//!   a_cmd = d/dt(ż_ref) + k_v·(ż_ref − ż̂_rel) = −c·ż̂_rel + k_v·(−c·ẑ_rel − ż̂_rel)
//!   u     = m·(g + a_cmd + k_i·∫(ż_ref − ż̂_rel) dt), saturated to [u_min, u_max]
//! ```
//!
//! The integral term (k_i, default 8 1/s², active while descending) is ours: without it the
//! ground effect's extra thrust balances the vanishing velocity command and the vehicle
//! hovers ~0.1 m above the platform for ever.
//!
//! Before the landing request it holds the start height: a_cmd = −k_p·(ẑ_rel − z_hold) −
//! k_v·ż̂_rel. Since the descent never ends, "landed" is defined by a contact threshold:
//! once ẑ_rel ≤ `contact_distance` the thrust ramps to zero over `touchdown_ramp`.
//! Default c = 0.5 1/s: the initial descent speed from 3 m is c·3 = 1.5 m/s, the proposed
//! method's ż_rmax, so both start with the same speed bound.

use crate::Result;
use crate::controller::{
    ControlRecord, EstimateRecord, Frame, LandingController, ModeChangeRecord, ReferenceRecord,
    StepRecord,
};
use quadland_core::error::check_positive;
use quadland_core::{ConfigError, Mode, Phase};
use serde::{Deserialize, Serialize};

/// Gains of the divergence baseline (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DivergenceConfig {
    /// The constant divergence c, 1/s (default 0.5).
    pub divergence: f64,
    /// Velocity gain k_v, 1/s (default 4).
    pub k_v: f64,
    /// Integral gain k_i on the velocity error while descending, 1/s² (default 8).
    pub k_i: f64,
    /// Position gain k_p of the hold before the request, 1/s² (default 4).
    pub k_p: f64,
    /// Filter gain on the position residual (per sample, in (0, 1]; default 0.3).
    pub l1: f64,
    /// Filter gain on the velocity, 1/s per sample residual (default 3).
    pub l2: f64,
    /// Contact threshold on the estimated relative distance, m (default 0.02).
    pub contact_distance: f64,
    /// Thrust ramp-down time after contact, s (default 0.5).
    pub touchdown_ramp: f64,
}

/// Every named value finite and > 0 (the first that is not names the error).
fn check_positive_all(fields: &[(&'static str, f64)]) -> std::result::Result<(), ConfigError> {
    fields.iter().try_for_each(|&(f, v)| check_positive(f, v))
}

/// The height filter's blend l1 in (0, 1].
fn check_l1(l1: f64) -> std::result::Result<(), ConfigError> {
    if l1 > 0.0 && l1 <= 1.0 {
        Ok(())
    } else {
        Err(ConfigError::new("l1", l1, "in (0, 1]"))
    }
}

impl Default for DivergenceConfig {
    fn default() -> Self {
        Self {
            divergence: 0.5,
            k_v: 4.0,
            k_p: 4.0,
            k_i: 8.0,
            l1: 0.3,
            l2: 3.0,
            contact_distance: 0.02,
            touchdown_ramp: 0.5,
        }
    }
}

impl DivergenceConfig {
    /// Checks every gain.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        check_positive_all(&[
            ("divergence", self.divergence),
            ("k_v", self.k_v),
            ("k_p", self.k_p),
            ("k_i", self.k_i),
            ("l2", self.l2),
            ("touchdown_ramp", self.touchdown_ramp),
        ])?;
        check_l1(self.l1)?;
        if !(self.contact_distance.is_finite() && self.contact_distance >= 0.0) {
            return Err(ConfigError::new(
                "contact_distance",
                self.contact_distance,
                "finite and >= 0",
            ));
        }
        Ok(())
    }
}

/// The baseline's mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DivergenceMode {
    /// Holding the start height.
    Hold,
    /// Descending at constant divergence.
    Descend,
    /// Contact threshold reached: ramping thrust down.
    Touchdown,
    /// Thrust at zero.
    Off,
}

/// One control output of the baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DivergenceOutput {
    /// Thrust, N.
    pub thrust: f64,
    /// Relative distance estimate, m.
    pub y_hat: f64,
    /// Relative rate estimate, m/s.
    pub y_dot_hat: f64,
    /// The reference: ż_ref = −c·ẑ_rel (the "z_r" of Fig. 3 is its integral).
    pub y_ref_dot: f64,
    /// Mode after the step.
    pub mode: DivergenceMode,
}

/// The constant-divergence lander.
#[derive(Debug, Clone)]
pub struct DivergenceLander {
    p: DivergenceConfig,
    mass: f64,
    gravity: f64,
    u_min: f64,
    u_max: f64,
    y: Option<f64>,
    v: f64,
    hold: Option<f64>,
    integ: f64,
    mode: DivergenceMode,
    requested: bool,
    ramp_from: f64,
    ramp_t: f64,
    /// The integrated reference z_r(t) (relative), m.
    pub z_ref: f64,
}

impl DivergenceMode {
    /// The core mode this state corresponds to (hold → hover, descend → landing).
    pub fn as_mode(self) -> Mode {
        match self {
            Self::Hold => Mode::Hover,
            Self::Descend => Mode::Landing,
            Self::Touchdown => Mode::Touchdown,
            Self::Off => Mode::Off,
        }
    }
}

impl DivergenceLander {
    /// A baseline with nominal `mass` and thrust limits (the ARC's).
    pub fn new(p: DivergenceConfig, mass: f64, gravity: f64, u_min: f64, u_max: f64) -> Self {
        Self {
            p,
            mass,
            gravity,
            u_min,
            u_max,
            y: None,
            v: 0.0,
            hold: None,
            integ: 0.0,
            mode: DivergenceMode::Hold,
            requested: false,
            ramp_from: 0.0,
            ramp_t: 0.0,
            z_ref: f64::NAN,
        }
    }

    /// Start the descent at the next step.
    pub fn request_landing(&mut self) {
        self.requested = true;
    }

    /// Current mode.
    pub fn mode(&self) -> DivergenceMode {
        self.mode
    }

    /// One control period (same inputs as `Lander::step`).
    pub fn step(&mut self, dt: f64, accel: f64, rel_distance: Option<f64>) -> DivergenceOutput {
        // α–β filter with the acceleration as input.
        if let Some(y) = self.y.as_mut() {
            *y += self.v * dt + 0.5 * accel * dt * dt;
            self.v += accel * dt;
        }
        if let Some(m) = rel_distance {
            match self.y.as_mut() {
                None => self.y = Some(m),
                Some(y) => {
                    let r = m - *y;
                    *y += self.p.l1 * r;
                    self.v += self.p.l2 * r;
                }
            }
        }
        let y = self.y.unwrap_or(0.0);
        let c = self.p.divergence;
        if self.requested && self.mode == DivergenceMode::Hold && self.y.is_some() {
            self.mode = DivergenceMode::Descend;
            self.z_ref = y;
        }
        let mut y_ref_dot = 0.0;
        let a_cmd = match self.mode {
            // Hold the first measured height; before the first sample arrives (range
            // latency), only damp the velocity (holding "0 m" would descend to the deck).
            DivergenceMode::Hold => match self.y {
                Some(y) => {
                    let h = *self.hold.get_or_insert(y);
                    -self.p.k_p * (y - h) - self.p.k_v * self.v
                }
                None => -self.p.k_v * self.v,
            },
            DivergenceMode::Descend => {
                y_ref_dot = -c * y;
                self.z_ref += -c * self.z_ref * dt;
                self.integ += (y_ref_dot - self.v) * dt;
                -c * self.v + self.p.k_v * (y_ref_dot - self.v) + self.p.k_i * self.integ
            }
            _ => 0.0,
        };
        let mut thrust = (self.mass * (self.gravity + a_cmd)).clamp(self.u_min, self.u_max);
        if self.mode == DivergenceMode::Descend && y <= self.p.contact_distance {
            self.mode = DivergenceMode::Touchdown;
            self.ramp_from = thrust;
            self.ramp_t = 0.0;
        }
        if matches!(self.mode, DivergenceMode::Touchdown | DivergenceMode::Off) {
            self.ramp_t += dt;
            let f = (1.0 - self.ramp_t / self.p.touchdown_ramp).max(0.0);
            thrust = (self.ramp_from * f).clamp(self.u_min, self.u_max);
            if f == 0.0 {
                self.mode = DivergenceMode::Off;
            }
        }
        DivergenceOutput {
            thrust,
            y_hat: y,
            y_dot_hat: self.v,
            y_ref_dot,
            mode: self.mode,
        }
    }
}

/// A record for a controller that estimates only the relative state (ŷ, ẏ̂) and tracks a
/// relative reference.
#[allow(clippy::too_many_arguments)]
fn relative_record(
    before: Mode,
    mode: Mode,
    reason: &str,
    thrust: f64,
    y_hat: f64,
    y_dot_hat: f64,
    reference: (f64, f64, f64),
) -> StepRecord {
    let change = (before != mode).then(|| ModeChangeRecord {
        to: mode,
        reason: reason.to_string(),
    });
    let planned_duration = change
        .as_ref()
        .and_then(|c| (c.to == Mode::Landing).then_some(f64::NAN));
    StepRecord {
        thrust,
        mode,
        change,
        planned_duration,
        time_optimal: planned_duration,
        waiting: None,
        estimate: EstimateRecord {
            ready: false,
            z: y_hat,
            z_dot: y_dot_hat,
            zd: 0.0,
            zd_dot: 0.0,
            zd_ddot: 0.0,
            omega: f64::NAN,
            state: Some(([y_hat, y_dot_hat, 0.0, 0.0, 0.0], [0.0; 5])),
            rel: y_hat,
            rel_dot: y_dot_hat,
            rel_sigma_dot: f64::NAN,
            rel_jerk_gain: f64::NAN,
            rel_noise_scale: f64::NAN,
        },
        reference: ReferenceRecord {
            frame: Frame::Relative,
            z: reference.0,
            z_dot: reference.1,
            z_ddot: reference.2,
            phase: Phase::Hold,
        },
        control: None::<ControlRecord>,
        nis: None,
        latency: None,
    }
}

impl LandingController for DivergenceLander {
    fn request_landing(&mut self) {
        DivergenceLander::request_landing(self);
    }

    fn step(&mut self, dt: f64, accel: f64, rel_distance: Option<f64>) -> Result<StepRecord> {
        let before = self.mode.as_mode();
        let o = DivergenceLander::step(self, dt, accel, rel_distance);
        let zr = if self.z_ref.is_finite() {
            self.z_ref
        } else {
            o.y_hat
        };
        Ok(relative_record(
            before,
            o.mode.as_mode(),
            "divergence baseline",
            o.thrust,
            o.y_hat,
            o.y_dot_hat,
            (zr, o.y_ref_dot, -self.p.divergence * o.y_ref_dot),
        ))
    }

    fn attempts(&self) -> u32 {
        u32::from(self.mode != DivergenceMode::Hold)
    }
}

/// Settings of the PX4/ArduPilot-style constant-speed descent ([`ConstantSpeedLander`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConstantSpeedConfig {
    /// Descent speed, m/s (default 0.5: PX4's `MPC_LAND_SPEED`, ArduPilot's `LAND_SPEED`).
    pub descent_speed: f64,
    /// Land detector: |ẏ̂| below this, m/s (default 0.25)...
    pub detect_speed: f64,
    /// ... for this long, s (default 1).
    pub detect_time: f64,
    /// Velocity gain k_v, 1/s (default 4).
    pub k_v: f64,
    /// Integral gain on the velocity error while descending, 1/s² (default 8).
    pub k_i: f64,
    /// Position gain of the hold before the request, 1/s² (default 4).
    pub k_p: f64,
    /// Filter gain on the position residual (per sample, in (0, 1]; default 0.3).
    pub l1: f64,
    /// Filter gain on the velocity, 1/s per sample residual (default 3).
    pub l2: f64,
    /// Thrust ramp-down time once landed is detected, s (default 0.5).
    pub touchdown_ramp: f64,
}

impl Default for ConstantSpeedConfig {
    fn default() -> Self {
        Self {
            descent_speed: 0.5,
            detect_speed: 0.25,
            detect_time: 1.0,
            k_v: 4.0,
            k_i: 8.0,
            k_p: 4.0,
            l1: 0.3,
            l2: 3.0,
            touchdown_ramp: 0.5,
        }
    }
}

impl ConstantSpeedConfig {
    /// Checks every setting.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        check_positive_all(&[
            ("descent_speed", self.descent_speed),
            ("detect_speed", self.detect_speed),
            ("detect_time", self.detect_time),
            ("k_v", self.k_v),
            ("k_i", self.k_i),
            ("k_p", self.k_p),
            ("l2", self.l2),
            ("touchdown_ramp", self.touchdown_ramp),
        ])?;
        check_l1(self.l1)?;
        Ok(())
    }
}

/// The landing a PX4 or ArduPilot user gets: descend at a constant speed and let the land
/// detector decide (PX4: vertical speed below `LNDMC_Z_VEL_MAX` for about a second, then
/// disarm). Neither models deck heave: with the range finder as the height source the deck
/// is flat ground, so the height and the speed it controls are relative (ŷ, ẏ̂ from the same
/// α–β filter as the divergence baseline). Hold before the request as that baseline does.
#[derive(Debug, Clone)]
pub struct ConstantSpeedLander {
    p: ConstantSpeedConfig,
    mass: f64,
    gravity: f64,
    u_min: f64,
    u_max: f64,
    y: Option<f64>,
    v: f64,
    hold: Option<f64>,
    integ: f64,
    mode: DivergenceMode,
    requested: bool,
    still_for: f64,
    ramp_from: f64,
    ramp_t: f64,
    z_ref: f64,
}

impl ConstantSpeedLander {
    /// A constant-speed lander with nominal `mass` and thrust limits (the ARC's).
    pub fn new(p: ConstantSpeedConfig, mass: f64, gravity: f64, u_min: f64, u_max: f64) -> Self {
        Self {
            p,
            mass,
            gravity,
            u_min,
            u_max,
            y: None,
            v: 0.0,
            hold: None,
            integ: 0.0,
            mode: DivergenceMode::Hold,
            requested: false,
            still_for: 0.0,
            ramp_from: 0.0,
            ramp_t: 0.0,
            z_ref: f64::NAN,
        }
    }
}

impl LandingController for ConstantSpeedLander {
    fn request_landing(&mut self) {
        self.requested = true;
    }

    fn step(&mut self, dt: f64, accel: f64, rel_distance: Option<f64>) -> Result<StepRecord> {
        let before = self.mode.as_mode();
        if let Some(y) = self.y.as_mut() {
            *y += self.v * dt + 0.5 * accel * dt * dt;
            self.v += accel * dt;
        }
        if let Some(m) = rel_distance {
            match self.y.as_mut() {
                None => self.y = Some(m),
                Some(y) => {
                    let r = m - *y;
                    *y += self.p.l1 * r;
                    self.v += self.p.l2 * r;
                }
            }
        }
        let y = self.y.unwrap_or(0.0);
        if self.requested && self.mode == DivergenceMode::Hold && self.y.is_some() {
            self.mode = DivergenceMode::Descend;
            self.z_ref = y;
        }
        let mut v_ref = 0.0;
        let mut reason = "constant-speed descent";
        let a_cmd = match self.mode {
            // Hold the first measured height; before the first sample arrives (range
            // latency), only damp the velocity (holding "0 m" would descend to the deck).
            DivergenceMode::Hold => match self.y {
                Some(y) => {
                    let h = *self.hold.get_or_insert(y);
                    -self.p.k_p * (y - h) - self.p.k_v * self.v
                }
                None => -self.p.k_v * self.v,
            },
            DivergenceMode::Descend => {
                v_ref = -self.p.descent_speed;
                self.z_ref += v_ref * dt;
                self.integ += (v_ref - self.v) * dt;
                self.p.k_v * (v_ref - self.v) + self.p.k_i * self.integ
            }
            _ => 0.0,
        };
        let mut thrust = (self.mass * (self.gravity + a_cmd)).clamp(self.u_min, self.u_max);
        if self.mode == DivergenceMode::Descend {
            if self.v.abs() < self.p.detect_speed {
                self.still_for += dt;
            } else {
                self.still_for = 0.0;
            }
            if self.still_for >= self.p.detect_time {
                self.mode = DivergenceMode::Touchdown;
                reason = "land detector: |v| below the threshold";
                self.ramp_from = thrust;
                self.ramp_t = 0.0;
            }
        }
        if matches!(self.mode, DivergenceMode::Touchdown | DivergenceMode::Off) {
            self.ramp_t += dt;
            let f = (1.0 - self.ramp_t / self.p.touchdown_ramp).max(0.0);
            thrust = (self.ramp_from * f).clamp(self.u_min, self.u_max);
            if f == 0.0 {
                self.mode = DivergenceMode::Off;
                reason = "thrust ramp complete";
            }
        }
        Ok(relative_record(
            before,
            self.mode.as_mode(),
            reason,
            thrust,
            y,
            self.v,
            (
                if self.z_ref.is_finite() {
                    self.z_ref
                } else {
                    y
                },
                v_ref,
                0.0,
            ),
        ))
    }

    fn attempts(&self) -> u32 {
        u32::from(self.mode != DivergenceMode::Hold)
    }
}
