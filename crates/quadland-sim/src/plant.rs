//! The vehicle: vertical dynamics (1) with the ground effect (2), thrust limits, an optional
//! first-order motor lag, fixed-step RK4, and contact with the platform.
//!
//! ```text
//! ż = v,   v̇ = k_G(z − z_d)·u/m − g                                   (1), (2)
//! k_G(h) = 1/(1 − (R/(4h))²) clamped to [1, k_Gmax];  k_G = k_Gmax for h ≤ R/4
//! τ_m·u̇ = clamp(u_cmd, u_min, u_max) − u      (u = clamp(u_cmd) when τ_m = 0)
//! ```
//!
//! **Contact.** When z reaches z_d from above inside a substep, the crossing instant is
//! located on the cubic Hermite interpolant of z over the substep (its error is O(h⁴), the
//! order of RK4 itself), and the impact relative velocity ż − ż_d at that instant is
//! recorded as a [`Contact`]. From then on the vehicle rests on the platform and moves with
//! it (z = z_d, ż = ż_d, v̇ = z̈_d).
//!
//! **Lift-off** (when [`PlantConfig::liftoff`] is on, the default): a rigid contact can only
//! push. The vehicle leaves the platform at the start of a substep in which its free-flight
//! acceleration k_G(0⁺)·u/m − g = k_Gmax·u/m − g exceeds the platform's z̈_d. Note what this
//! means with the ground-effect model: hover thrust u = m·g on the platform lifts off
//! whenever k_Gmax > 1, so a landing must cut (or reduce) the thrust at touchdown, as the
//! supervisor does. With `liftoff = false` the vehicle stays landed whatever the thrust.
//!
//! ```
//! use quadland_sim::plant::{Plant, PlantConfig};
//! use quadland_sim::platform::{Platform, PlatformSpec};
//! let platform = Platform::new(&PlatformSpec::Still, 0).unwrap();
//! let mut plant = Plant::new(PlantConfig { z0: 1.0, ..PlantConfig::default() }).unwrap();
//! let (dt, mut t) = (0.02, 0.0);
//! while plant.touchdown().is_none() {
//!     plant.step(dt, 0.0, &platform, t).unwrap(); // motors off: free fall
//!     t += dt;
//! }
//! let v = plant.touchdown().unwrap().rel_velocity;
//! assert!((v + (2.0 * 9.81 * 1.0_f64).sqrt()).abs() < 1e-6);
//! ```

use crate::error::{Result, SimError};
use crate::platform::Platform;
use quadland_core::ConfigError;
use quadland_core::error::{
    check_dt, check_finite, check_input, check_non_negative, check_positive,
};
use serde::{Deserialize, Serialize};

/// Vehicle parameters. Every field has a default (see [`PlantConfig::default`]), so a
/// scenario file needs to name only what it changes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// Mass m, kg (default 0.5).
    pub mass: f64,
    /// Gravity g, m/s² (default 9.81).
    pub gravity: f64,
    /// Model the ground effect of eq. (2) (default `true`); `false` gives k_G ≡ 1.
    pub ground_effect: bool,
    /// The constant R of eq. (2) (the rotor radius), m (default 0.1).
    pub rotor_radius: f64,
    /// Upper clamp k_Gmax ≥ 1 of the ground-effect factor (default 2.0, reached at
    /// h = R/(4·√(1 − 1/k_Gmax)) ≈ 0.354·R).
    pub k_g_max: f64,
    /// Lowest motor thrust u_min, N (default 0: rotors cannot pull down).
    pub u_min: f64,
    /// Highest motor thrust u_max, N (default 9.81 = 2·m·g with the default mass).
    pub u_max: f64,
    /// Motor time constant τ_m, s (default 0: the thrust follows the command at once).
    pub motor_tau: f64,
    /// Longest RK4 substep, s (default 0.001: the plant runs at ≥ 1 kHz, and never slower
    /// than the rate `step` is called at).
    pub max_substep: f64,
    /// Allow lift-off after contact (default `true`; see the module docs for the rule).
    pub liftoff: bool,
    /// Initial height z(0) (relative to the platform's mean height), m (default 3.0, §VI-B).
    pub z0: f64,
    /// Initial velocity ż(0), m/s (default 0).
    pub v0: f64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            mass: 0.5,
            gravity: 9.81,
            ground_effect: true,
            rotor_radius: 0.1,
            k_g_max: 2.0,
            u_min: 0.0,
            u_max: 9.81,
            motor_tau: 0.0,
            max_substep: 0.001,
            liftoff: true,
            z0: 3.0,
            v0: 0.0,
        }
    }
}

impl PlantConfig {
    /// Checks every field; the error names the field and the bound it broke.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        check_positive("plant.mass", self.mass)?;
        check_positive("plant.gravity", self.gravity)?;
        check_positive("plant.rotor_radius", self.rotor_radius)?;
        if !(self.k_g_max.is_finite() && self.k_g_max >= 1.0) {
            return Err(ConfigError::new(
                "plant.k_g_max",
                self.k_g_max,
                "finite and >= 1",
            ));
        }
        check_non_negative("plant.u_min", self.u_min)?;
        check_finite("plant.u_max", self.u_max)?;
        if self.u_max <= self.u_min {
            return Err(ConfigError::new("plant.u_max", self.u_max, "> u_min"));
        }
        check_non_negative("plant.motor_tau", self.motor_tau)?;
        check_positive("plant.max_substep", self.max_substep)?;
        check_finite("plant.z0", self.z0)?;
        check_finite("plant.v0", self.v0)
    }

    /// The ground-effect factor k_G at height `h` = z − z_d above the platform (eq. 2),
    /// clamped to [1, k_Gmax]; 1 when the ground effect is off.
    pub fn k_g(&self, h: f64) -> f64 {
        if self.ground_effect {
            ground_effect(h, self.rotor_radius, self.k_g_max)
        } else {
            1.0
        }
    }

    /// The hover thrust m·g/k_G(h), N, at height `h` above the platform.
    pub fn hover_thrust(&self, h: f64) -> f64 {
        self.mass * self.gravity / self.k_g(h)
    }
}

/// Eq. (2) with the clamp: k_G = 1/(1 − (R/(4h))²) limited to [1, k_max], and k_max for
/// h ≤ R/4 (where eq. 2 is singular, or negative inside).
pub fn ground_effect(h: f64, rotor_radius: f64, k_max: f64) -> f64 {
    let q = rotor_radius / 4.0;
    if h.is_nan() || h <= q {
        return k_max;
    }
    let r = q / h;
    (1.0 / (1.0 - r * r)).clamp(1.0, k_max)
}

/// The vehicle's state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantState {
    /// Sim time of this state, s.
    pub t: f64,
    /// Height z, m.
    pub z: f64,
    /// Vertical velocity ż = v, m/s.
    pub z_dot: f64,
    /// Motor thrust u (before the ground effect), N.
    pub thrust: f64,
    /// Resting on the platform.
    pub landed: bool,
}

/// A contact with the platform (the vehicle reached z_d from above).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Instant of contact (inside the substep), s.
    pub t: f64,
    /// Impact relative velocity ż − ż_d at that instant, m/s (≤ 0 for a real impact).
    pub rel_velocity: f64,
    /// Platform velocity ż_d at that instant, m/s.
    pub zd_dot: f64,
}

/// The simulated vehicle. See the module docs for the model.
#[derive(Debug, Clone)]
pub struct Plant {
    params: PlantConfig,
    state: PlantState,
    accel: f64,
    k_g: f64,
    saturated: bool,
    touchdown: Option<Contact>,
    last_contact: Option<Contact>,
    contacts: u32,
}

impl Plant {
    /// A plant at (z0, v0), t = 0, flying, motors at the hover thrust m·g (clamped to the
    /// limits).
    pub fn new(params: PlantConfig) -> Result<Self> {
        params.validate()?;
        let thrust = (params.mass * params.gravity).clamp(params.u_min, params.u_max);
        Ok(Self {
            params,
            state: PlantState {
                t: 0.0,
                z: params.z0,
                z_dot: params.v0,
                thrust,
                landed: false,
            },
            accel: thrust / params.mass - params.gravity,
            k_g: 1.0,
            saturated: false,
            touchdown: None,
            last_contact: None,
            contacts: 0,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &PlantConfig {
        &self.params
    }

    /// The state now.
    pub fn state(&self) -> PlantState {
        self.state
    }

    /// Replaces the state (tests, resets). Contacts recorded so far are kept.
    pub fn set_state(&mut self, state: PlantState) -> Result<()> {
        check_input("state.t", state.t)?;
        check_input("state.z", state.z)?;
        check_input("state.z_dot", state.z_dot)?;
        check_input("state.thrust", state.thrust)?;
        self.state = state;
        Ok(())
    }

    /// The true vertical acceleration v̇ (= specific force − g) averaged over the last step,
    /// Δv/dt, m/s²: what an ideal integrating (delta-velocity) accelerometer measures,
    /// gravity removed. An impact's velocity change is in it (a point sample of v̇ at the
    /// end of the step would miss the contact impulse entirely).
    pub fn acceleration(&self) -> f64 {
        self.accel
    }

    /// The ground-effect factor k_G at the end of the last step.
    pub fn k_g(&self) -> f64 {
        self.k_g
    }

    /// `true` when the last command was outside [u_min, u_max] and was clamped.
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The first contact (the touchdown), if any.
    pub fn touchdown(&self) -> Option<Contact> {
        self.touchdown
    }

    /// The latest contact, if any (differs from the touchdown after a bounce).
    pub fn last_contact(&self) -> Option<Contact> {
        self.last_contact
    }

    /// How many times the vehicle has reached the platform from above.
    pub fn contact_count(&self) -> u32 {
        self.contacts
    }

    /// Relative distance z − z_d(t) now, m.
    pub fn relative_distance(&self, platform: &Platform) -> f64 {
        self.state.z - platform.zd(self.state.t)
    }

    /// Advances by `dt` from sim time `t` (the time of the current state; the state's own
    /// `t` is overwritten with it) with thrust command `u_cmd`, N, held over the step, in
    /// ⌈dt/max_substep⌉ RK4 substeps. On an error the state is unchanged.
    pub fn step(&mut self, dt: f64, u_cmd: f64, platform: &Platform, t: f64) -> Result<()> {
        check_dt(dt)?;
        check_input("u_cmd", u_cmd)?;
        check_input("t", t)?;
        let p = self.params;
        let u_target = u_cmd.clamp(p.u_min, p.u_max);
        let n = (dt / p.max_substep).ceil().max(1.0);
        if n > 1e9 {
            return Err(SimError::TooManySubsteps {
                dt,
                max_substep: p.max_substep,
            });
        }
        let n = n as u64;
        let v_start = self.state.z_dot;
        let h = dt / n as f64;
        self.saturated = u_target != u_cmd;
        for i in 0..n {
            self.substep(t + i as f64 * h, h, u_target, platform);
        }
        self.state.t = t + dt;
        let m = platform.motion(self.state.t);
        self.k_g = if self.state.landed {
            p.k_g(0.0)
        } else {
            p.k_g(self.state.z - m.zd)
        };
        // The mean acceleration over the step, Δv/dt: what an IMU's delta-velocity measures,
        // so that an impact (the velocity jumping to the deck's) or a lift-off shows in it.
        self.accel = (self.state.z_dot - v_start) / dt;
        Ok(())
    }

    /// ẋ for x = (z, v, u).
    fn deriv(&self, t: f64, x: [f64; 3], u_target: f64, platform: &Platform) -> [f64; 3] {
        let p = &self.params;
        let k = p.k_g(x[0] - platform.zd(t));
        let u_dot = if p.motor_tau > 0.0 {
            (u_target - x[2]) / p.motor_tau
        } else {
            0.0
        };
        [x[1], k * x[2] / p.mass - p.gravity, u_dot]
    }

    fn motor_after(&self, u: f64, u_target: f64, h: f64) -> f64 {
        let tau = self.params.motor_tau;
        if tau > 0.0 {
            u_target + (u - u_target) * (-h / tau).exp()
        } else {
            u_target
        }
    }

    fn record_contact(&mut self, c: Contact) {
        self.contacts += 1;
        if self.touchdown.is_none() {
            self.touchdown = Some(c);
        }
        self.last_contact = Some(c);
    }

    fn substep(&mut self, t0: f64, h: f64, u_target: f64, platform: &Platform) {
        let p = self.params;
        if p.motor_tau == 0.0 {
            self.state.thrust = u_target;
        }
        let m0 = platform.motion(t0);
        if self.state.landed {
            let a_free = p.k_g(0.0) * self.state.thrust / p.mass - p.gravity;
            if p.liftoff && a_free > m0.zd_ddot {
                self.state.landed = false;
                self.state.z = m0.zd;
                self.state.z_dot = m0.zd_dot;
            } else {
                let m1 = platform.motion(t0 + h);
                self.state.z = m1.zd;
                self.state.z_dot = m1.zd_dot;
                self.state.thrust = self.motor_after(self.state.thrust, u_target, h);
                return;
            }
        }
        let x0 = [self.state.z, self.state.z_dot, self.state.thrust];
        let gap0 = x0[0] - m0.zd;
        if gap0 < 0.0 {
            // Started below the platform (initial condition): contact at once.
            self.record_contact(Contact {
                t: t0,
                rel_velocity: x0[1] - m0.zd_dot,
                zd_dot: m0.zd_dot,
            });
            self.land_until(t0 + h, u_target, h, platform);
            return;
        }
        let k1 = self.deriv(t0, x0, u_target, platform);
        let k2 = self.deriv(t0 + 0.5 * h, add(x0, k1, 0.5 * h), u_target, platform);
        let k3 = self.deriv(t0 + 0.5 * h, add(x0, k2, 0.5 * h), u_target, platform);
        let k4 = self.deriv(t0 + h, add(x0, k3, h), u_target, platform);
        let mut x1 = x0;
        for i in 0..3 {
            x1[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let gap1 = x1[0] - platform.zd(t0 + h);
        if gap1 >= 0.0 {
            self.state.z = x1[0];
            self.state.z_dot = x1[1];
            self.state.thrust = x1[2];
            return;
        }
        // Crossed inside the substep: locate the instant on the cubic Hermite interpolant.
        let herm = Hermite {
            h,
            z0: x0[0],
            v0: x0[1],
            z1: x1[0],
            v1: x1[1],
        };
        let gap = |s: f64| herm.z(s) - platform.zd(t0 + s);
        let (mut lo, mut hi) = (0.0, h);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if gap(mid) >= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-15 * h.max(1.0) {
                break;
            }
        }
        let s = 0.5 * (lo + hi);
        let zd_dot = platform.zd_dot(t0 + s);
        self.record_contact(Contact {
            t: t0 + s,
            rel_velocity: herm.v(s) - zd_dot,
            zd_dot,
        });
        self.land_until(t0 + h, u_target, h, platform);
    }

    fn land_until(&mut self, t1: f64, u_target: f64, h: f64, platform: &Platform) {
        let m1 = platform.motion(t1);
        self.state.landed = true;
        self.state.z = m1.zd;
        self.state.z_dot = m1.zd_dot;
        self.state.thrust = self.motor_after(self.state.thrust, u_target, h);
    }
}

fn add(x: [f64; 3], k: [f64; 3], h: f64) -> [f64; 3] {
    [x[0] + h * k[0], x[1] + h * k[1], x[2] + h * k[2]]
}

/// Cubic Hermite interpolant of z over [0, h] from the end values and slopes.
struct Hermite {
    h: f64,
    z0: f64,
    v0: f64,
    z1: f64,
    v1: f64,
}

impl Hermite {
    fn z(&self, s: f64) -> f64 {
        let u = s / self.h;
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * self.z0
            + (u3 - 2.0 * u2 + u) * self.h * self.v0
            + (-2.0 * u3 + 3.0 * u2) * self.z1
            + (u3 - u2) * self.h * self.v1
    }

    fn v(&self, s: f64) -> f64 {
        let u = s / self.h;
        let u2 = u * u;
        ((6.0 * u2 - 6.0 * u) * self.z0 + (-6.0 * u2 + 6.0 * u) * self.z1) / self.h
            + (3.0 * u2 - 4.0 * u + 1.0) * self.v0
            + (3.0 * u2 - 2.0 * u) * self.v1
    }
}
