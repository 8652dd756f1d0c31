//! Test kit for the ARC tests: the simulator's plant (eq. 1 with the ground effect of eq. 2,
//! RK4, thrust limits, contact; `quadland_sim::plant`) over a fixed ground, and a
//! bang-coast-bang landing reference. Shared by the `arc_*` test files.
//!
//! `quadland-sim` is a dev-dependency of this crate: it depends on `quadland-core` itself,
//! which Cargo allows for dev-dependencies (only the tests link it; the `no_std` library
//! build never sees it).
#![allow(dead_code)]

use quadland_core::scalar::GRAVITY;
use quadland_core::{ArcConfig, Phase, Reference};
use quadland_sim::plant::{Plant as SimPlant, PlantConfig, PlantState};
use quadland_sim::platform::{Platform, Sinusoid};

/// How the plant's ground-effect gain k_G is produced.
#[derive(Debug, Clone, Copy)]
pub enum GroundEffect {
    /// Eq. (2) with rotor constant R (m), clamped to [1, k_g_max]; k_g_max when
    /// z − z_d ≤ R/4 (where (2) is singular).
    Model { r: f64, k_g_max: f64 },
    /// A constant k_G (the "constant unknown θ" of Theorem 1). Eq. (1) depends on m and k_G
    /// only through θ = m/k_G, so this is the simulator's plant with mass m/k_G and its
    /// ground effect off: the same dynamics exactly.
    Constant(f64),
}

/// Vertical quadrotor, eq. (1): ż = v, v̇ = k_G·u/m − g, over a still ground at height
/// `ground` (the contact stops it there; it lifts off when the thrust can lift it).
#[derive(Debug, Clone)]
pub struct Plant {
    sim: SimPlant,
    ground: Platform,
    mass: f64,
    effect: GroundEffect,
    t: f64,
}

impl Plant {
    /// A vehicle with `arc`'s mass and thrust limits, at rest at height `z0` (m), with the
    /// ground at height `ground` (m).
    pub fn new(arc: &ArcConfig<f64>, effect: GroundEffect, ground: f64, z0: f64) -> Self {
        let (mass, ground_effect, rotor_radius, k_g_max) = match effect {
            GroundEffect::Model { r, k_g_max } => (arc.mass, true, r, k_g_max),
            GroundEffect::Constant(k) => (arc.mass / k, false, 0.1, 2.0),
        };
        let params = PlantConfig {
            mass,
            gravity: GRAVITY,
            ground_effect,
            rotor_radius,
            k_g_max,
            u_min: arc.u_min,
            u_max: arc.u_max,
            // One RK4 substep per `SimPlant::step` call: `advance` splits the period.
            max_substep: 1.0,
            // Heights are relative to the ground's platform: z0 above it.
            z0,
            ..PlantConfig::default()
        };
        // A still ground at height `ground`: the sinusoid A·sin(0·t + π/2) = A.
        let ground = Platform::from_components(vec![Sinusoid {
            amplitude: ground,
            freq_hz: 0.0,
            phase: core::f64::consts::FRAC_PI_2,
        }])
        .expect("a constant platform");
        Self {
            sim: SimPlant::new(params).expect("valid plant"),
            ground,
            mass: arc.mass,
            effect,
            t: 0.0,
        }
    }

    /// Eq. (2) with rotor constant `r` (m) and the ARC's k_Gmax, over the ground at 0, from
    /// rest at height `z0` (m).
    pub fn over_ground(arc: &ArcConfig<f64>, r: f64, z0: f64) -> Self {
        let effect = GroundEffect::Model {
            r,
            k_g_max: arc.k_g_max,
        };
        Self::new(arc, effect, 0.0, z0)
    }

    /// Height z, m.
    pub fn z(&self) -> f64 {
        self.sim.state().z
    }

    /// Velocity ż, m/s.
    pub fn v(&self) -> f64 {
        self.sim.state().z_dot
    }

    /// Sets the velocity ż (m/s), keeping the rest of the state.
    pub fn set_v(&mut self, v: f64) {
        let s = self.sim.state();
        self.sim
            .set_state(PlantState { z_dot: v, ..s })
            .expect("finite velocity");
    }

    /// k_G at height `z` (the simulator's eq. 2 with its clamp, or the constant).
    pub fn k_g(&self, z: f64) -> f64 {
        match self.effect {
            GroundEffect::Constant(k) => k,
            GroundEffect::Model { .. } => self.sim.params().k_g(z - self.ground.zd(self.t)),
        }
    }

    /// θ = m/k_G at the current height.
    pub fn theta(&self) -> f64 {
        self.mass / self.k_g(self.z())
    }

    /// Holds thrust `u` (clamped to the plant's limits) for `dt`, RK4 in `substeps` steps.
    pub fn advance(&mut self, u: f64, dt: f64, substeps: usize) {
        let h = dt / substeps as f64;
        for _ in 0..substeps {
            self.sim
                .step(h, u, &self.ground, self.t)
                .expect("finite inputs to the plant");
            self.t += h;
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
