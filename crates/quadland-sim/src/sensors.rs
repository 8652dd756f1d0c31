//! The two measurements of §VI-D: the relative distance y = z − z_d and the vertical
//! acceleration of the vehicle, with noise, latency, dropouts and bias, all seeded.
//!
//! **Timing.** Each sensor samples on its own grid t₀ + k/rate (t₀ = the first `update`
//! call). `update(t, truth)` takes the samples that are due at the call instant `t` using
//! the truth given then, so the sample instants are the call instants: call at least as often
//! as the sensor rate (e.g. every plant step) for exact instants; called once per control
//! period, a faster sensor effectively runs at the control rate.
//!
//! **Reproducibility.** Each sensor draws from its own ChaCha8 stream of the run seed
//! (stream 1: distance, stream 2: accelerometer), so a run is reproducible from
//! (scenario, seed), and changing one sensor's settings does not change the other's noise.
//! Every distance sample draws its noise and both dropout uniforms whether or not it is
//! dropped, so switching dropouts on does not change the noise of the samples that remain.
//! (The sensors are not `Clone`: the ChaCha generators deliberately are not.)
//!
//! ```
//! use quadland_sim::sensors::{SensorConfig, Sensors};
//! let mut sensors = Sensors::new(&SensorConfig::default(), 42).unwrap();
//! let r = sensors.update(0.0, 1.5, -0.2).unwrap(); // y_true = 1.5 m, a_true = −0.2 m/s²
//! assert!((r.rel_distance.unwrap() - 1.5).abs() < 0.05);
//! ```

use crate::error::Result;
use quadland_core::ConfigError;
use quadland_core::error::{check_finite, check_input, check_non_negative, check_positive};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Slack when comparing a call instant with a due or delivery instant, s.
const TIME_EPS: f64 = 1e-9;

/// Relative-distance sensor parameters (the motion-capture link of §VI-A).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DistanceSensorConfig {
    /// Sample rate, Hz (default 100).
    pub rate_hz: f64,
    /// White-noise standard deviation σ, m (default 0.005).
    pub noise_std: f64,
    /// Fixed delay from sampling to delivery, s (default 0).
    pub latency: f64,
    /// Probability that a sample is lost, independently per sample (default 0).
    pub dropout_prob: f64,
    /// Probability per sample that a burst of losses starts (default 0).
    pub burst_prob: f64,
    /// Samples lost in a burst, counting the first (default 10; ≥ 1).
    pub burst_len: u32,
    /// Capacity of the latency buffer, samples (default 1024); must hold
    /// latency·rate + 2 samples. When full the oldest pending sample is discarded.
    pub max_buffer: usize,
}

impl Default for DistanceSensorConfig {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            noise_std: 0.005,
            latency: 0.0,
            dropout_prob: 0.0,
            burst_prob: 0.0,
            burst_len: 10,
            max_buffer: 1024,
        }
    }
}

fn check_probability(field: &'static str, p: f64) -> std::result::Result<(), ConfigError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(ConfigError::new(field, p, "in [0, 1]"))
    }
}

impl DistanceSensorConfig {
    /// Checks every field; the error names the field and the bound it broke.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        check_positive("sensors.distance.rate_hz", self.rate_hz)?;
        check_non_negative("sensors.distance.noise_std", self.noise_std)?;
        check_non_negative("sensors.distance.latency", self.latency)?;
        check_probability("sensors.distance.dropout_prob", self.dropout_prob)?;
        check_probability("sensors.distance.burst_prob", self.burst_prob)?;
        if self.burst_len == 0 {
            return Err(ConfigError::new("sensors.distance.burst_len", 0.0, ">= 1"));
        }
        let needed = self.latency * self.rate_hz + 2.0;
        if (self.max_buffer as f64) < needed {
            return Err(ConfigError::new(
                "sensors.distance.max_buffer",
                self.max_buffer as f64,
                ">= latency * rate_hz + 2",
            ));
        }
        Ok(())
    }
}

/// Vertical accelerometer parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AccelConfig {
    /// Sample rate, Hz (default 200); the output is held between samples.
    pub rate_hz: f64,
    /// White-noise standard deviation σ, m/s² (default 0.05).
    pub noise_std: f64,
    /// Constant bias, m/s² (default 0).
    pub bias: f64,
}

impl Default for AccelConfig {
    fn default() -> Self {
        Self {
            rate_hz: 200.0,
            noise_std: 0.05,
            bias: 0.0,
        }
    }
}

impl AccelConfig {
    /// Checks every field; the error names the field and the bound it broke.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        check_positive("sensors.accel.rate_hz", self.rate_hz)?;
        check_non_negative("sensors.accel.noise_std", self.noise_std)?;
        check_finite("sensors.accel.bias", self.bias)
    }
}

/// Both sensors' parameters (`[sensors.distance]` and `[sensors.accel]` in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// The relative-distance sensor.
    pub distance: DistanceSensorConfig,
    /// The accelerometer.
    pub accel: AccelConfig,
}

impl SensorConfig {
    /// Checks both sensors.
    pub fn validate(&self) -> std::result::Result<(), ConfigError> {
        self.distance.validate()?;
        self.accel.validate()
    }
}

/// A ChaCha8 generator on stream `stream` of `seed`.
fn stream_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Counts kept by the distance sensor.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DistanceStats {
    /// Samples taken (due instants met).
    pub sampled: u64,
    /// Samples lost to dropouts or bursts.
    pub dropped: u64,
    /// Samples returned by `update`.
    pub delivered: u64,
    /// Samples that arrived in the same call as a newer one and were superseded.
    pub superseded: u64,
    /// Samples discarded because the latency buffer was full.
    pub overflowed: u64,
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    t_sample: f64,
    t_deliver: f64,
    value: f64,
}

/// The relative-distance sensor y = z − z_d + noise, delayed, with dropouts.
#[derive(Debug)]
pub struct DistanceSensor {
    params: DistanceSensorConfig,
    rng: ChaCha8Rng,
    t_first: Option<f64>,
    next_index: u64,
    buffer: VecDeque<Pending>,
    burst_left: u32,
    last_sample_time: Option<f64>,
    stats: DistanceStats,
}

impl DistanceSensor {
    /// A sensor drawing from stream 1 of `seed`.
    pub fn new(params: DistanceSensorConfig, seed: u64) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            rng: stream_rng(seed, 1),
            t_first: None,
            next_index: 0,
            buffer: VecDeque::with_capacity(params.max_buffer.min(4096)),
            burst_left: 0,
            last_sample_time: None,
            stats: DistanceStats::default(),
        })
    }

    /// Takes the sample due at `t` (if one is) from the true relative distance `y_true`, and
    /// returns the newest sample delivered by `t` that was not returned before: `None` when
    /// none arrives this period (lower rate, latency still running, or dropped).
    pub fn update(&mut self, t: f64, y_true: f64) -> Result<Option<f64>> {
        check_input("t", t)?;
        check_input("y_true", y_true)?;
        let period = 1.0 / self.params.rate_hz;
        let t_first = *self.t_first.get_or_insert(t);
        let due = t_first + self.next_index as f64 * period;
        if t + TIME_EPS >= due {
            // Skip the due instants already passed (called slower than the rate).
            let passed = ((t + TIME_EPS - t_first) / period).floor();
            self.next_index = (passed.max(0.0) as u64).max(self.next_index) + 1;
            self.take_sample(t, y_true);
        }
        let mut newest = None;
        while let Some(front) = self.buffer.front() {
            if front.t_deliver > t + TIME_EPS {
                break;
            }
            if newest.is_some() {
                self.stats.superseded += 1;
            }
            newest = self.buffer.pop_front();
        }
        Ok(newest.map(|p| {
            self.stats.delivered += 1;
            self.last_sample_time = Some(p.t_sample);
            p.value
        }))
    }

    fn take_sample(&mut self, t: f64, y_true: f64) {
        let p = self.params;
        let n: f64 = self.rng.sample(StandardNormal);
        let u_burst: f64 = self.rng.random();
        let u_drop: f64 = self.rng.random();
        self.stats.sampled += 1;
        let dropped = if self.burst_left > 0 {
            self.burst_left -= 1;
            true
        } else if u_burst < p.burst_prob {
            self.burst_left = p.burst_len - 1;
            true
        } else {
            u_drop < p.dropout_prob
        };
        if dropped {
            self.stats.dropped += 1;
            return;
        }
        if self.buffer.len() >= p.max_buffer {
            self.buffer.pop_front();
            self.stats.overflowed += 1;
        }
        self.buffer.push_back(Pending {
            t_sample: t,
            t_deliver: t + p.latency,
            value: y_true + p.noise_std * n,
        });
    }

    /// The instant the last returned sample was taken (its age is `t − this`).
    pub fn last_sample_time(&self) -> Option<f64> {
        self.last_sample_time
    }

    /// Counts of samples taken, dropped, delivered, ...
    pub fn stats(&self) -> DistanceStats {
        self.stats
    }

    /// The parameters.
    pub fn params(&self) -> &DistanceSensorConfig {
        &self.params
    }
}

/// The vertical accelerometer: the mean of a_true since its previous sample (an IMU's
/// delta-velocity over its sample interval, so that an impulse such as a touchdown's is
/// measured, not missed between samples) + bias + noise, sampled at its rate and held.
#[derive(Debug)]
pub struct Accelerometer {
    params: AccelConfig,
    rng: ChaCha8Rng,
    t_first: Option<f64>,
    next_index: u64,
    held: f64,
    /// ∫a_true dt and the time since the last sample.
    integral: f64,
    integrated: f64,
    t_last: Option<f64>,
}

impl Accelerometer {
    /// An accelerometer drawing from stream 2 of `seed`.
    pub fn new(params: AccelConfig, seed: u64) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            rng: stream_rng(seed, 2),
            t_first: None,
            next_index: 0,
            held: 0.0,
            integral: 0.0,
            integrated: 0.0,
            t_last: None,
        })
    }

    /// Integrates `a_true` (the true v̇ over the period ending at `t`, m/s²) and, if a
    /// sample is due at `t`, samples its mean since the previous sample; returns the
    /// output, held since the last sample.
    pub fn update(&mut self, t: f64, a_true: f64) -> Result<f64> {
        check_input("t", t)?;
        check_input("a_true", a_true)?;
        let period = 1.0 / self.params.rate_hz;
        if let Some(tl) = self.t_last {
            let h = t - tl;
            if h > 0.0 {
                self.integral += a_true * h;
                self.integrated += h;
            }
        }
        self.t_last = Some(t);
        let t_first = *self.t_first.get_or_insert(t);
        if t + TIME_EPS >= t_first + self.next_index as f64 * period {
            let passed = ((t + TIME_EPS - t_first) / period).floor();
            self.next_index = (passed.max(0.0) as u64).max(self.next_index) + 1;
            let n: f64 = self.rng.sample(StandardNormal);
            let mean = if self.integrated > 0.0 {
                self.integral / self.integrated
            } else {
                a_true
            };
            self.integral = 0.0;
            self.integrated = 0.0;
            self.held = mean + self.params.bias + self.params.noise_std * n;
        }
        Ok(self.held)
    }

    /// The parameters.
    pub fn params(&self) -> &AccelConfig {
        &self.params
    }
}

/// What the estimator gets in one period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorReading {
    /// Call instant, s.
    pub t: f64,
    /// A relative-distance sample, or `None` when none arrived this period.
    pub rel_distance: Option<f64>,
    /// Vertical acceleration, m/s².
    pub accel: f64,
}

/// Both sensors, seeded from one run seed.
#[derive(Debug)]
pub struct Sensors {
    /// The relative-distance sensor.
    pub distance: DistanceSensor,
    /// The accelerometer.
    pub accel: Accelerometer,
}

impl Sensors {
    /// Both sensors from `params` and the run `seed`.
    pub fn new(params: &SensorConfig, seed: u64) -> Result<Self> {
        Ok(Self {
            distance: DistanceSensor::new(params.distance, seed)?,
            accel: Accelerometer::new(params.accel, seed)?,
        })
    }

    /// Updates both at `t` with the true relative distance and acceleration.
    pub fn update(&mut self, t: f64, y_true: f64, a_true: f64) -> Result<SensorReading> {
        check_input("y_true", y_true)?;
        check_input("a_true", a_true)?;
        let rel_distance = self.distance.update(t, y_true)?;
        let accel = self.accel.update(t, a_true)?;
        Ok(SensorReading {
            t,
            rel_distance,
            accel,
        })
    }
}
