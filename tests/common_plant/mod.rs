//! A small plant for the whole-system tests: eq. (1) with the ground effect of eq. (2)
//! clamped to [1, k_Gmax], RK4 substeps, contact with a sinusoidal platform, seeded noisy
//! sensors. (The full simulator lives in quadland-sim; this keeps the core's tests
//! self-contained.)
#![allow(dead_code)]

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

pub const G: f64 = 9.81;

#[derive(Clone, Copy, Debug)]
pub struct Platform {
    pub amplitude: f64,
    pub freq_hz: f64,
    pub phase: f64,
}

impl Platform {
    pub fn zd(&self, t: f64) -> f64 {
        self.amplitude * (2.0 * std::f64::consts::PI * self.freq_hz * t + self.phase).sin()
    }
    pub fn zd_dot(&self, t: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * self.freq_hz;
        self.amplitude * w * (w * t + self.phase).cos()
    }
}

pub struct Plant {
    pub m: f64,
    pub rotor_radius: f64,
    pub k_g_max: f64,
    pub z: f64,
    pub v: f64,
    pub t: f64,
    pub contact: Option<(f64, f64)>, // (time, relative velocity at impact)
    pub platform: Platform,
    pub min_clearance: f64,
}

impl Plant {
    pub fn new(m: f64, z0: f64, platform: Platform) -> Self {
        Self {
            m,
            rotor_radius: 0.0,
            k_g_max: 2.0,
            z: z0,
            v: 0.0,
            t: 0.0,
            contact: None,
            platform,
            min_clearance: f64::INFINITY,
        }
    }

    pub fn k_g(&self, z: f64, t: f64) -> f64 {
        if self.rotor_radius <= 0.0 {
            return 1.0;
        }
        let h = z - self.platform.zd(t);
        if h <= self.rotor_radius / 4.0 {
            return self.k_g_max;
        }
        let r = self.rotor_radius / (4.0 * h);
        (1.0 / (1.0 - r * r)).clamp(1.0, self.k_g_max)
    }

    fn accel(&self, z: f64, t: f64, u: f64) -> f64 {
        self.k_g(z, t) * u / self.m - G
    }

    /// Advances by `dt` with thrust `u` held, in `n` RK4 substeps; returns the mean
    /// acceleration over the step (what an ideal accelerometer integrates to).
    pub fn step(&mut self, dt: f64, u: f64, n: usize) -> f64 {
        let v0 = self.v;
        let h = dt / n as f64;
        for _ in 0..n {
            if self.contact.is_some() {
                self.t += h;
                self.z = self.platform.zd(self.t);
                self.v = self.platform.zd_dot(self.t);
                continue;
            }
            let (z, v, t) = (self.z, self.v, self.t);
            let k1 = (v, self.accel(z, t, u));
            let k2 = (
                v + 0.5 * h * k1.1,
                self.accel(z + 0.5 * h * k1.0, t + 0.5 * h, u),
            );
            let k3 = (
                v + 0.5 * h * k2.1,
                self.accel(z + 0.5 * h * k2.0, t + 0.5 * h, u),
            );
            let k4 = (v + h * k3.1, self.accel(z + h * k3.0, t + h, u));
            self.z += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            self.v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            self.t += h;
            let gap = self.z - self.platform.zd(self.t);
            if gap <= 0.0 {
                self.contact = Some((self.t, self.v - self.platform.zd_dot(self.t)));
                self.z = self.platform.zd(self.t);
                self.v = self.platform.zd_dot(self.t);
            } else {
                self.min_clearance = self.min_clearance.min(gap);
            }
        }
        (self.v - v0) / dt
    }

    pub fn gap(&self) -> f64 {
        self.z - self.platform.zd(self.t)
    }
}

pub struct Sensors {
    rng: StdRng,
    accel_noise: Normal<f64>,
    range_noise: Normal<f64>,
}

impl Sensors {
    pub fn new(seed: u64, accel_sigma: f64, range_sigma: f64) -> Self {
        Self {
            rng: StdRng::seed_from_u64(seed),
            accel_noise: Normal::new(0.0, accel_sigma).unwrap(),
            range_noise: Normal::new(0.0, range_sigma).unwrap(),
        }
    }
    pub fn accel(&mut self, a: f64) -> f64 {
        a + self.accel_noise.sample(&mut self.rng)
    }
    pub fn range(&mut self, gap: f64) -> f64 {
        gap + self.range_noise.sample(&mut self.rng)
    }
}
