//! A small on-target plant: the vertical dynamics of eq. (1) with the ground effect of
//! eq. (2) clamped to [1, k_Gmax], RK4 substeps, and contact with the heaving platform
//! z_d(t) = A·sin(2π·f·t). All `f32`, all panic-free.
//!
//! Why this is not the simulator's plant (`quadland_sim::plant`), which every host-side test
//! and bench uses: this one runs on the Cortex-M4 beside the Lander, so it must be `no_std`,
//! heap-free and `f32`; the simulator's is `std`, `f64`, and brings serde, rand and a `Vec`
//! of platform components. It is the same model, simplified: eq. (1), eq. (2) with the same
//! clamp, RK4, the same lift-off rule (k_Gmax·u/m − g above the deck's acceleration); the
//! contact is taken at the end of the substep, where the simulator locates it inside the
//! substep on the Hermite interpolant (so contact times differ by up to one substep, 2.5 ms).

use quadland_core::Real;

/// Standard gravity, m/s² (as in the core).
pub const GRAVITY: f32 = 9.81;

/// The heaving platform z_d(t) = A·sin(2π·f·t).
#[derive(Debug, Clone, Copy)]
pub struct Platform {
    /// Amplitude A, m.
    pub amplitude: f32,
    /// Frequency f, Hz.
    pub freq_hz: f32,
}

impl Platform {
    fn omega(&self) -> f32 {
        2.0 * core::f32::consts::PI * self.freq_hz
    }

    /// z_d(t), m.
    pub fn zd(&self, t: f32) -> f32 {
        self.amplitude * (self.omega() * t).sincos().0
    }

    /// ż_d(t), m/s.
    pub fn zd_dot(&self, t: f32) -> f32 {
        let w = self.omega();
        self.amplitude * w * (w * t).cosine()
    }

    /// z̈_d(t), m/s².
    pub fn zd_ddot(&self, t: f32) -> f32 {
        let w = self.omega();
        -self.amplitude * w * w * (w * t).sincos().0
    }
}

/// Vehicle parameters (the core's default ARC is tuned for this vehicle).
#[derive(Debug, Clone, Copy)]
pub struct PlantConfig {
    /// Mass m, kg.
    pub mass: f32,
    /// R of eq. (2), m.
    pub rotor_radius: f32,
    /// Upper clamp of k_G.
    pub k_g_max: f32,
    /// Thrust limits, N.
    pub u_min: f32,
    /// Thrust limits, N.
    pub u_max: f32,
    /// RK4 substeps per control period.
    pub substeps: u32,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            mass: 0.5,
            rotor_radius: 0.1,
            k_g_max: 2.0,
            u_min: 0.0,
            u_max: 2.0 * 0.5 * GRAVITY,
            substeps: 4,
        }
    }
}

/// Eq. (2) with the clamp: k_G = 1/(1 − (R/(4h))²) limited to [1, k_max]; k_max for
/// h ≤ R/4 (where eq. 2 is singular) and for NaN.
pub fn ground_effect(h: f32, rotor_radius: f32, k_max: f32) -> f32 {
    let q = rotor_radius / 4.0;
    if h.is_nan() || h <= q {
        return k_max;
    }
    let r = q / h;
    (1.0 / (1.0 - r * r)).max(1.0).min(k_max)
}

/// The first contact of the vehicle with the platform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Time, s.
    pub t: f32,
    /// Relative speed |ż − ż_d| at contact, m/s.
    pub rel_speed: f32,
}

/// The vehicle: height z, velocity v, in contact or not.
#[derive(Debug, Clone, Copy)]
pub struct Plant {
    /// Parameters.
    pub params: PlantConfig,
    /// Height z, m.
    pub z: f32,
    /// Velocity ż, m/s.
    pub v: f32,
    /// Resting on the platform.
    pub landed: bool,
    /// Mean vertical acceleration over the last step, (v(t + dt) − v(t))/dt, m/s² (what an
    /// accelerometer averaged over the period reads, gravity removed).
    pub accel: f32,
    /// The first contact.
    pub first_contact: Option<Contact>,
    /// Number of separate contacts (1 = no bounce).
    pub contacts: u32,
}

impl Plant {
    /// At rest in the air at height `z`.
    pub fn new(params: PlantConfig, z: f32) -> Self {
        Self {
            params,
            z,
            v: 0.0,
            landed: false,
            accel: 0.0,
            first_contact: None,
            contacts: 0,
        }
    }

    fn vdot(&self, t: f32, z: f32, u: f32, platform: &Platform) -> f32 {
        let p = &self.params;
        let k = ground_effect(z - platform.zd(t), p.rotor_radius, p.k_g_max);
        k * u / p.mass - GRAVITY
    }

    /// Advances from time `t` by `dt` with the thrust command `u_cmd` held (clamped to the
    /// thrust limits; NaN gives u_min).
    pub fn step(&mut self, t: f32, dt: f32, u_cmd: f32, platform: &Platform) {
        let p = self.params;
        let v_start = self.v;
        let u = u_cmd.max(p.u_min).min(p.u_max);
        let n = p.substeps.max(1);
        let h = dt / n as f32;
        let mut i = 0u32;
        while i < n {
            let t0 = t + i as f32 * h;
            let t1 = t + (i + 1) as f32 * h;
            if self.landed {
                let a_free = p.k_g_max * u / p.mass - GRAVITY;
                if a_free > platform.zd_ddot(t0) {
                    self.landed = false;
                    self.z = platform.zd(t0);
                    self.v = platform.zd_dot(t0);
                } else {
                    self.z = platform.zd(t1);
                    self.v = platform.zd_dot(t1);
                    i += 1;
                    continue;
                }
            }
            // RK4 on (z, v).
            let (z, v) = (self.z, self.v);
            let th = t0 + 0.5 * h;
            let k1z = v;
            let k1v = self.vdot(t0, z, u, platform);
            let k2z = v + 0.5 * h * k1v;
            let k2v = self.vdot(th, z + 0.5 * h * k1z, u, platform);
            let k3z = v + 0.5 * h * k2v;
            let k3v = self.vdot(th, z + 0.5 * h * k2z, u, platform);
            let k4z = v + h * k3v;
            let k4v = self.vdot(t1, z + h * k3z, u, platform);
            self.z = z + h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
            self.v = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            let zd = platform.zd(t1);
            if self.z <= zd {
                let zd_dot = platform.zd_dot(t1);
                let c = Contact {
                    t: t1,
                    rel_speed: (self.v - zd_dot).abs(),
                };
                if self.first_contact.is_none() {
                    self.first_contact = Some(c);
                }
                self.contacts = self.contacts.saturating_add(1);
                self.landed = true;
                self.z = zd;
                self.v = zd_dot;
            }
            i += 1;
        }
        self.accel = (self.v - v_start) / dt;
    }
}
