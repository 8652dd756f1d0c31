//! Shared by the benches: the simulator's closed loop (its plant, platform and sensors)
//! recording a Lander's inputs, and a replayer. The Lander is deterministic and not
//! `Clone`, so a bench reaches a warmed state (UKF running) by replaying a recorded input
//! trace into a fresh Lander, untimed, and then times only the steps of the segment it
//! measures.
#![allow(dead_code, missing_docs)]

use quadland::core::LanderConfig;
use quadland::core::Real;
use quadland::core::scalar::{lit, to_f64};
use quadland::core::{EstimatorConfig, Lander, Mode};
use quadland::core::{Phase, PlatformState, TrajectoryGenerator};
use quadland::core::{PlatformMatrix, PlatformUkf, PlatformVector};
use quadland_sim::plant::{Plant, PlantConfig};
use quadland_sim::platform::{Platform, Sinusoid};
use quadland_sim::sensors::{AccelConfig, DistanceSensorConfig, SensorConfig, Sensors};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use std::ops::Range;

/// Control period, s (100 Hz); the relative distance arrives every other step (50 Hz).
pub const DT: f64 = 0.01;
/// The paper's platform (eq. 20): A = 0.1 m, f = 0.3 Hz.
pub const AMPLITUDE: f64 = 0.1;
pub const FREQ_HZ: f64 = 0.3;
/// Sensor noise of the recorded runs: accelerometer σ 0.05 m/s² (sampled every step),
/// relative distance σ 1 cm at 50 Hz (the paper's rate).
pub const ACCEL_SIGMA: f64 = 0.05;
pub const RANGE_SIGMA: f64 = 0.01;
pub const RANGE_HZ: f64 = 50.0;

/// The paper's platform as the simulator's [`Platform`].
pub fn platform() -> Platform {
    Platform::from_components(vec![Sinusoid {
        amplitude: AMPLITUDE,
        freq_hz: FREQ_HZ,
        phase: 0.0,
    }])
    .expect("valid platform")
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

/// Records `n` closed-loop steps of the simulator's plant ([`PlantConfig::default`]: 0.5 kg,
/// the ground effect of eq. 2, thrust in [0, 2·m·g], 1 ms RK4 substeps) from a hover at
/// 3 m over the paper's platform, with the simulator's sensors at the noise above.
/// `land`: request a landing at t = 0 (it starts once the estimate is consistent).
pub fn record<T: Real>(n: usize, land: bool, seed: u64) -> Trace<T> {
    record_with(n, land, seed, None)
}

/// A loss of the relative distance: from `after` s after the landing starts, for `lasting` s.
#[derive(Clone, Copy, Debug)]
pub struct RangeLoss {
    pub after: f64,
    pub lasting: f64,
}

/// [`record`], with the relative distance lost during the landing as `loss` says.
pub fn record_with<T: Real>(n: usize, land: bool, seed: u64, loss: Option<RangeLoss>) -> Trace<T> {
    let cfg = LanderConfig::<T>::default();
    let mut lander = Lander::new(cfg).expect("default config is valid");
    if land {
        lander.request_landing();
    }
    let platform = platform();
    let mut plant = Plant::new(PlantConfig {
        mass: to_f64(cfg.arc.mass),
        z0: 3.0,
        ..PlantConfig::default()
    })
    .expect("valid plant");
    let sensor_params = SensorConfig {
        distance: DistanceSensorConfig {
            rate_hz: RANGE_HZ,
            noise_std: RANGE_SIGMA,
            ..DistanceSensorConfig::default()
        },
        accel: AccelConfig {
            rate_hz: 1.0 / DT,
            noise_std: ACCEL_SIGMA,
            bias: 0.0,
        },
    };
    let mut sensors = Sensors::new(&sensor_params, seed).expect("valid sensors");
    let mut steps = Vec::with_capacity(n);
    let mut landing_at = None;
    for k in 0..n {
        let t = k as f64 * DT;
        if landing_at.is_none() && lander.mode() == Mode::Landing {
            landing_at = Some(t);
        }
        let lost = match (loss, landing_at) {
            (Some(l), Some(t0)) => t >= t0 + l.after && t < t0 + l.after + l.lasting,
            _ => false,
        };
        let gap = plant.relative_distance(&platform);
        let reading = sensors
            .update(t, gap, plant.acceleration())
            .expect("finite truth");
        let step = Step {
            dt: lit(DT),
            accel: lit(reading.accel),
            y: reading.rel_distance.filter(|_| !lost).map(lit),
            mode_before: lander.mode(),
            ready_before: lander.estimator_ready(),
        };
        let cmd = lander
            .step(step.dt, step.accel, step.y)
            .expect("valid inputs");
        steps.push(step);
        plant
            .step(DT, to_f64(cmd.thrust), &platform, t)
            .expect("finite thrust");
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

    /// The hover with the UKF running from 30 s in: past the range latency's measurement
    /// (24–36 s of dither at this trace's 1 cm range at 50 Hz), so without the dither and
    /// the latency fit.
    pub fn hover_late(&self) -> Range<usize> {
        let s = self.hover_ukf();
        (s.start + 3_000).min(s.end)..s.end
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

/// Abort trace: request at t = 0; 0.3 s into the landing the relative distance is lost for
/// 2 s, so the measurement timeout aborts it (go-around, climb); the distance returns and
/// the request is retried.
pub fn abort_trace<T: Real>(n: usize) -> Trace<T> {
    let loss = RangeLoss {
        after: 0.3,
        lasting: 2.0,
    };
    record_with(n, true, 7, Some(loss))
}

/// A standalone filter configured like the Lander's ([`EstimatorConfig::default`]: its
/// noise densities, R = range_sigma², its sigma-point parameters and gate), started near
/// the truth of the synthetic hover below (the other states, if any, at zero).
pub fn platform_ukf<T: Real>() -> PlatformUkf<T> {
    let est = EstimatorConfig::<T>::default();
    let w = 2.0 * std::f64::consts::PI * FREQ_HZ;
    let mut x0 = PlatformVector::<T>::zeros();
    for (i, v) in [3.0, 0.0, 0.0, AMPLITUDE, w].into_iter().enumerate() {
        x0[i] = lit(v);
    }
    let p0 = PlatformMatrix::<T>::from_diagonal_element(lit(1e-3));
    PlatformUkf::from_noise_densities(
        x0,
        p0,
        est.noise,
        est.range_sigma * est.range_sigma,
        est.sigma,
        est.gate,
    )
    .expect("valid filter")
}

/// Synthetic hover data: y_k = 3 − 0.1·sin(2π·0.3·k·dt) + noise (σ 1 cm), accel = 0.
/// 10⁴ samples are exactly 30 platform periods, so cycling through them is seamless.
pub fn synthetic_y<T: Real>() -> Vec<T> {
    let platform = platform();
    let mut rng = StdRng::seed_from_u64(11);
    let noise = Normal::new(0.0, RANGE_SIGMA).expect("valid σ");
    (0..10_000)
        .map(|k| lit(3.0 - platform.zd(k as f64 * DT) + noise.sample(&mut rng)))
        .collect()
}

/// The generator's benched landing: a generator started from 3 m at rest over the bench
/// platform (A = [`AMPLITUDE`], f = [`FREQ_HZ`]), with the `LanderConfig::default()`
/// limits, and the platform estimate at the start of each of the next 1 000 steps (the
/// state advanced by [`DT`] each step, as the estimator's prediction would be; a deck held
/// at one phase would rise under the vehicle for ever and the landing would never end).
/// Checks that the landing ends within those steps.
pub fn generator_landing<T: Real>() -> (TrajectoryGenerator<T>, Vec<PlatformState<T>>) {
    let dt: T = lit(DT);
    let w: T = lit(2.0 * std::f64::consts::PI * FREQ_HZ);
    let platform = PlatformState::new(T::zero(), lit(AMPLITUDE), w);
    let mut started =
        TrajectoryGenerator::new(LanderConfig::<T>::default().limits).expect("limits");
    started
        .start(lit(3.0), T::zero(), &platform)
        .expect("feasible start");
    let decks: Vec<PlatformState<T>> =
        core::iter::successors(Some(platform), |p| Some(p.advanced(dt)))
            .take(1_000)
            .collect();
    let mut check = started;
    let landed = decks.iter().any(|p| {
        let _ = check.step(dt, p);
        check.phase() == Phase::Landed
    });
    assert!(
        landed,
        "the benched landing must end within {} steps",
        decks.len()
    );
    (started, decks)
}

/// The still-deck planner of the Ruckig comparison (`generator_plan_still_deck`, `probe
/// plan`, `benches/ruckig_compare.py`): the `LanderConfig::default()` limits without the
/// deceleration reserve (the paper's generator, Ruckig's problem), and a deck at rest at 0.
pub fn still_deck_planner<T: Real>() -> (TrajectoryGenerator<T>, PlatformState<T>) {
    let mut limits = LanderConfig::<T>::default().limits;
    limits.decel_reserve = T::zero();
    let planner = TrajectoryGenerator::new(limits).expect("limits");
    (planner, PlatformState::stationary())
}
