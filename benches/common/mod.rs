//! Shared by the benches: a minimal closed-loop plant that records a Lander's inputs, and a
//! replayer. The Lander is deterministic and not `Clone`, so a bench reaches a warmed state
//! (UKF running) by replaying a recorded input trace into a fresh Lander, untimed, and then
//! times only the steps of the segment it measures.
#![allow(dead_code, missing_docs)]

use quadland::core::LanderConfig;
use quadland::core::Real;
use quadland::core::SigmaConfig;
use quadland::core::scalar::{lit, to_f64};
use quadland::core::{Lander, Mode};
use quadland::core::{NoiseDensities, PlatformMatrix, PlatformUkf, PlatformVector};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use std::ops::Range;

/// Control period, s (100 Hz); the relative distance arrives every other step (50 Hz).
pub const DT: f64 = 0.01;
const G: f64 = 9.81;
/// The paper's platform: A = 0.1 m, f = 0.3 Hz.
pub const AMPLITUDE: f64 = 0.1;
pub const FREQ_HZ: f64 = 0.3;

fn zd(t: f64) -> f64 {
    AMPLITUDE * (2.0 * std::f64::consts::PI * FREQ_HZ * t).sin()
}

fn zd_dot(t: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * FREQ_HZ;
    AMPLITUDE * w * (w * t).cos()
}

/// A point mass z̈ = u/m − g, exact over a step with u held, that sticks to the platform.
struct Plant {
    m: f64,
    z: f64,
    v: f64,
    t: f64,
    contact: bool,
}

impl Plant {
    fn step(&mut self, dt: f64, u: f64) -> f64 {
        let v0 = self.v;
        self.t += dt;
        if self.contact {
            self.z = zd(self.t);
            self.v = zd_dot(self.t);
        } else {
            let a = u / self.m - G;
            self.z += self.v * dt + 0.5 * a * dt * dt;
            self.v += a * dt;
            if self.z <= zd(self.t) {
                self.contact = true;
                self.z = zd(self.t);
                self.v = zd_dot(self.t);
            }
        }
        (self.v - v0) / dt
    }
}

/// One recorded Lander step: its inputs and the mode before it.
#[derive(Clone, Copy, Debug)]
pub struct Step<T> {
    pub dt: T,
    pub accel: T,
    pub y: Option<T>,
    pub mode_before: Mode,
    pub ready_before: bool,
}

/// A recorded closed-loop run of `Lander::<T>::new(LanderConfig::default())`.
pub struct Trace<T> {
    pub steps: Vec<Step<T>>,
    /// A landing was requested at t = 0.
    pub land: bool,
}

/// Records `n` closed-loop steps from a hover at 3 m over the paper's platform, with
/// accelerometer noise σ 0.05 m/s² and range noise σ 0.01 m (range at 50 Hz).
/// `land`: request a landing at t = 0 (it starts once the estimate is consistent).
pub fn record<T: Real>(n: usize, land: bool, seed: u64) -> Trace<T> {
    let cfg = LanderConfig::<T>::default();
    let mut lander = Lander::new(cfg).expect("default config is valid");
    if land {
        lander.request_landing();
    }
    let mut plant = Plant {
        m: to_f64(cfg.arc.mass),
        z: 3.0,
        v: 0.0,
        t: 0.0,
        contact: false,
    };
    let mut rng = StdRng::seed_from_u64(seed);
    let accel_noise = Normal::new(0.0, 0.05).expect("valid σ");
    let range_noise = Normal::new(0.0, 0.01).expect("valid σ");
    let mut accel = 0.0;
    let mut steps = Vec::with_capacity(n);
    for k in 0..n {
        let y =
            (k % 2 == 0).then(|| lit::<T>(plant.z - zd(plant.t) + range_noise.sample(&mut rng)));
        let a = lit::<T>(accel + accel_noise.sample(&mut rng));
        let step = Step {
            dt: lit(DT),
            accel: a,
            y,
            mode_before: lander.mode(),
            ready_before: lander.estimator_ready(),
        };
        let cmd = lander
            .step(step.dt, step.accel, step.y)
            .expect("valid inputs");
        steps.push(step);
        accel = plant.step(DT, to_f64(cmd.thrust));
    }
    Trace { steps, land }
}

impl<T: Real> Trace<T> {
    /// The first contiguous run of steps whose pre-step state satisfies `pred`.
    pub fn segment(&self, pred: impl Fn(&Step<T>) -> bool) -> Range<usize> {
        let start = self.steps.iter().position(&pred).expect("segment present");
        let len = self.steps[start..].iter().take_while(|s| pred(s)).count();
        start..start + len
    }

    /// Steps in Hover with the UKF running (no landing requested in a hover trace).
    pub fn hover_ukf(&self) -> Range<usize> {
        self.segment(|s| s.mode_before == Mode::Hover && s.ready_before)
    }

    /// Steps in Landing mode (generator + ARC + UKF + monitors).
    pub fn landing(&self) -> Range<usize> {
        self.segment(|s| s.mode_before == Mode::Landing)
    }

    /// A fresh Lander replayed through `steps[..k]`; checks it reproduces the recording.
    pub fn lander_at(&self, k: usize) -> Lander<T> {
        let mut lander = Lander::new(LanderConfig::<T>::default()).expect("valid config");
        if self.land {
            lander.request_landing();
        }
        for s in &self.steps[..k] {
            lander.step(s.dt, s.accel, s.y).expect("valid inputs");
        }
        if let Some(s) = self.steps.get(k) {
            assert_eq!(lander.mode(), s.mode_before, "replay diverged");
            assert_eq!(lander.estimator_ready(), s.ready_before, "replay diverged");
        }
        lander
    }
}

/// Hover trace: 12.5 s of initialiser data, then hover with the UKF running.
pub fn hover_trace<T: Real>(n: usize) -> Trace<T> {
    record(n, false, 7)
}

/// Landing trace: request at t = 0, landing once consistent, touchdown, off.
pub fn landing_trace<T: Real>(n: usize) -> Trace<T> {
    record(n, true, 7)
}

/// A standalone 6-state filter configured like the Lander's (default densities, R = 0.01²,
/// α = 1, β = 2, κ = 0, gate 16), started near the truth of the synthetic hover below.
pub fn platform_ukf<T: Real>() -> PlatformUkf<T> {
    let w = 2.0 * std::f64::consts::PI * FREQ_HZ;
    let x0 = PlatformVector::<T>::new(
        lit(3.0),
        lit(0.0),
        lit(0.0),
        lit(AMPLITUDE),
        lit(w),
        lit(0.0),
    );
    let p0 = PlatformMatrix::<T>::from_diagonal_element(lit(1e-3));
    PlatformUkf::from_noise_densities(
        x0,
        p0,
        NoiseDensities {
            accel: lit(0.05),
            platform: lit(0.01),
            omega: lit(0.005),
            accel_bias: lit(0.0),
        },
        lit(1e-4),
        SigmaConfig::default(),
        PlatformUkf::<T>::default_gate(),
    )
    .expect("valid filter")
}

/// Synthetic hover data: y_k = 3 − 0.1·sin(2π·0.3·k·dt) + noise (σ 1 cm), accel = 0.
/// 10⁴ samples are exactly 30 platform periods, so cycling through them is seamless.
pub fn synthetic_y<T: Real>() -> Vec<T> {
    let mut rng = StdRng::seed_from_u64(11);
    let noise = Normal::new(0.0, 0.01).expect("valid σ");
    (0..10_000)
        .map(|k| lit(3.0 - zd(k as f64 * DT) + noise.sample(&mut rng)))
        .collect()
}
