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

use quadland_core::ConfigError;
use serde::{Deserialize, Serialize};

/// Gains of the divergence baseline (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DivergenceParams {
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

impl Default for DivergenceParams {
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

impl DivergenceParams {
    /// Checks every gain.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (f, v) in [
            ("divergence", self.divergence),
            ("k_v", self.k_v),
            ("k_p", self.k_p),
            ("k_i", self.k_i),
            ("l2", self.l2),
            ("touchdown_ramp", self.touchdown_ramp),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(f, v, "finite and > 0"));
            }
        }
        if !(self.l1 > 0.0 && self.l1 <= 1.0) {
            return Err(ConfigError::new("l1", self.l1, "in (0, 1]"));
        }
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
    p: DivergenceParams,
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

impl DivergenceLander {
    /// A baseline with nominal `mass` and thrust limits (the ARC's).
    pub fn new(p: DivergenceParams, mass: f64, gravity: f64, u_min: f64, u_max: f64) -> Self {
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
        if self.requested && self.mode == DivergenceMode::Hold {
            self.mode = DivergenceMode::Descend;
            self.z_ref = y;
        }
        let mut y_ref_dot = 0.0;
        let a_cmd = match self.mode {
            DivergenceMode::Hold => {
                let h = *self.hold.get_or_insert(y);
                -self.p.k_p * (y - h) - self.p.k_v * self.v
            }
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
