//! Test plant for the ARC tests: eq. (1) with ground effect eq. (2), RK4, thrust limits,
//! and a bang-coast-bang landing reference. Shared by the `arc_*` test files.
#![allow(dead_code)]

use quadland_core::scalar::GRAVITY;
use quadland_core::{Phase, Reference};

/// How the plant's ground-effect gain k_G is produced.
#[derive(Debug, Clone, Copy)]
pub enum GroundEffect {
    /// Eq. (2) with rotor constant R (m), clamped to [1, k_g_max]; k_g_max when
    /// z − z_d ≤ R/4 (where (2) is singular).
    Model { r: f64, k_g_max: f64 },
    /// A constant k_G (the "constant unknown θ" of Theorem 1).
    Constant(f64),
}

impl GroundEffect {
    /// k_G at height `h = z − z_d` above the ground.
    pub fn k_g(&self, h: f64) -> f64 {
        match *self {
            GroundEffect::Constant(k) => k,
            GroundEffect::Model { r, k_g_max } => {
                if h <= r / 4.0 {
                    k_g_max
                } else {
                    let q = r / (4.0 * h);
                    (1.0 / (1.0 - q * q)).clamp(1.0, k_g_max)
                }
            }
        }
    }
}

/// Vertical quadrotor, eq. (1): ż = v, v̇ = k_G·u/m − g, landing on fixed ground z_d.
#[derive(Debug, Clone, Copy)]
pub struct Plant {
    pub z: f64,
    pub v: f64,
    pub mass: f64,
    pub ground: f64,
    pub effect: GroundEffect,
    pub u_min: f64,
    pub u_max: f64,
}

impl Plant {
    pub fn k_g(&self, z: f64) -> f64 {
        self.effect.k_g(z - self.ground)
    }

    /// θ = m/k_G at the current height.
    pub fn theta(&self) -> f64 {
        self.mass / self.k_g(self.z)
    }

    fn accel(&self, z: f64, u: f64) -> f64 {
        self.k_g(z) * u / self.mass - GRAVITY
    }

    /// Holds thrust `u` (clamped to the plant's limits) for `dt`, RK4 in `substeps` steps.
    /// The ground is rigid: the vehicle cannot go below it (contact stops it).
    pub fn advance(&mut self, u: f64, dt: f64, substeps: usize) {
        let u = u.clamp(self.u_min, self.u_max);
        let h = dt / substeps as f64;
        for _ in 0..substeps {
            let (z, v) = (self.z, self.v);
            let k1z = v;
            let k1v = self.accel(z, u);
            let k2z = v + 0.5 * h * k1v;
            let k2v = self.accel(z + 0.5 * h * k1z, u);
            let k3z = v + 0.5 * h * k2v;
            let k3v = self.accel(z + 0.5 * h * k2z, u);
            let k4z = v + h * k3v;
            let k4v = self.accel(z + h * k3z, u);
            self.z = z + h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
            self.v = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            if self.z < self.ground {
                self.z = self.ground;
                self.v = self.v.max(0.0);
            }
        }
    }
}

/// A bang-coast-bang descent from `z0` to `z_end` (< z0): accelerate down at `a_acc`,
/// coast at `v_max`, decelerate at `a_dec` to rest exactly at `z_end` (all magnitudes > 0).
#[derive(Debug, Clone, Copy)]
pub struct BangCoastBang {
    pub z0: f64,
    pub z_end: f64,
    pub a_acc: f64,
    pub v_max: f64,
    pub a_dec: f64,
    t1: f64,
    t2: f64,
    tf: f64,
    v_peak: f64,
}

impl BangCoastBang {
    pub fn new(z0: f64, z_end: f64, a_acc: f64, v_max: f64, a_dec: f64) -> Self {
        let d = z0 - z_end;
        assert!(d > 0.0 && a_acc > 0.0 && v_max > 0.0 && a_dec > 0.0);
        // Distance to reach v_max and to stop from it.
        let d_acc = v_max * v_max / (2.0 * a_acc);
        let d_dec = v_max * v_max / (2.0 * a_dec);
        let (v_peak, coast) = if d_acc + d_dec <= d {
            (v_max, (d - d_acc - d_dec) / v_max)
        } else {
            // Triangle profile: v²/(2a_acc) + v²/(2a_dec) = d.
            ((2.0 * d * a_acc * a_dec / (a_acc + a_dec)).sqrt(), 0.0)
        };
        let t1 = v_peak / a_acc;
        let t2 = t1 + coast;
        let tf = t2 + v_peak / a_dec;
        Self {
            z0,
            z_end,
            a_acc,
            v_max,
            a_dec,
            t1,
            t2,
            tf,
            v_peak,
        }
    }

    /// Duration of the descent, s.
    pub fn duration(&self) -> f64 {
        self.tf
    }

    /// (z_r, ż_r, z̈_r) and phase at time `t` (s, from the start; before 0 holds z0).
    pub fn at(&self, t: f64) -> Reference<f64> {
        let (a, v) = (self.a_acc, self.v_peak);
        if t <= 0.0 {
            Reference::hold(self.z0)
        } else if t < self.t1 {
            Reference {
                z: self.z0 - 0.5 * a * t * t,
                z_dot: -a * t,
                z_ddot: -a,
                phase: Phase::Accelerate,
            }
        } else if t < self.t2 {
            let z1 = self.z0 - 0.5 * a * self.t1 * self.t1;
            Reference {
                z: z1 - v * (t - self.t1),
                z_dot: -v,
                z_ddot: 0.0,
                phase: Phase::Coast,
            }
        } else if t < self.tf {
            let s = self.tf - t;
            Reference {
                z: self.z_end + 0.5 * self.a_dec * s * s,
                z_dot: -self.a_dec * s,
                z_ddot: self.a_dec,
                phase: Phase::Decelerate,
            }
        } else {
            Reference {
                z: self.z_end,
                z_dot: 0.0,
                z_ddot: 0.0,
                phase: Phase::Landed,
            }
        }
    }
}

/// Root mean square of a slice (0 for an empty one).
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|e| e * e).sum::<f64>() / x.len() as f64).sqrt()
}
