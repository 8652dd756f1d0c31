//! The campaign: Monte Carlo around a scenario (rayon; run i's inputs depend only on the
//! sweep seed and i, so the result does not depend on the thread count).
//!
//! **Around, never instead.** Each run is the given scenario with some of its values
//! redrawn inside the ranges of its `[sweep]` table ([`SweepConfig`]; the CLI's `--hs`,
//! `--tp`, `--gamma` override them):
//!
//! - the sea: a `jonswap` platform gets H_s, T_p, γ drawn in `hs`, `tp`, `gamma` (absolute
//!   ranges; when not given: H_s × [0.5, 1.5], T_p × [0.8, 1.25], γ in [1, 7] around the
//!   scenario's); a `swell_and_wind_sea` platform gets them for its swell, and its wind sea
//!   scaled by the same H_s factor; a `sinusoids` platform gets every amplitude scaled by a
//!   factor in `amplitude_scale` ([0, 4]), every frequency by one in `freq_scale`
//!   ([1/3, 5/3]) and new phases; `still` stays still. Random-phase seas get new phases
//!   (the run's seed; a fixed `seed` in the platform table is dropped);
//! - sensor faults: accelerometer bias uniform in ±`accel_bias` (0.3 m/s²), range latency
//!   in `latency` ([0, 0.05] s), dropout probability in `dropout_prob` ([0, 0.05]), burst
//!   probability per sample in `burst_prob` ([0, 0.005]) with length in `burst_len`
//!   ([1, 50] samples);
//! - the vehicle: plant mass × `mass_scale` ([0.8, 1.2]; the controller keeps its nominal
//!   mass) and rotor radius × `rotor_radius_scale` ([0.7, 1.3]);
//! - the control rate in `control_rate_hz` ([50, 500] Hz; the accelerometer is sampled at
//!   the control rate, one reading per tick, as on a flight controller).
//!
//! A range `[x, x]` pins a value; `enabled = false` in a group turns it off.
//!
//! **Classes** ([`Outcome`]): soft (relative touchdown speed ≤ 0.15 m/s), firm (≤ 0.3),
//! hard (> 0.3 m/s at any contact, or any contact outside a landing), declined (no contact,
//! ends hovering, with the lander's reason), aborted (no contact, ends in a go-around),
//! unfinished (no contact, still descending at the end), non-finite (a NaN anywhere, or
//! the simulation refused an input).
//!
//! **Envelope** ([`Envelope`]): significant deck speed 2σ(ż_d) and acceleration 2σ(z̈_d)
//! of the sampled sea against ½ v_max and ½ a_max of the scenario's lander limits: both
//! within → inside; both within twice that → up to twice; else outside.

use crate::scenario::{Controller, Scenario};
use crate::simulate::{Summary, simulate_with};
use crate::{Platform, PlatformSpec, Result, SimError};
use indicatif::{ProgressBar, ProgressStyle};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};

/// Soft landing: relative touchdown speed at most this, m/s.
pub const SOFT: f64 = 0.15;
/// Firm landing: at most this; above it a contact is hard, m/s.
pub const FIRM: f64 = 0.3;

/// The `[sweep]` table of a scenario: the ranges a campaign draws from (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepConfig {
    /// H_s range, m (default: the scenario's × [0.5, 1.5]).
    pub hs: Option<[f64; 2]>,
    /// T_p range, s (default: the scenario's × [0.8, 1.25]).
    pub tp: Option<[f64; 2]>,
    /// γ range (default [1, 7]).
    pub gamma: Option<[f64; 2]>,
    /// Sinusoid platforms: amplitude factor range (default [0, 4]).
    pub amplitude_scale: [f64; 2],
    /// Sinusoid platforms: frequency factor range (default [1/3, 5/3]).
    pub freq_scale: [f64; 2],
    /// Randomise the sensor faults (default true).
    pub sensor_faults: bool,
    /// Accelerometer bias, uniform in ±this, m/s² (default 0.3).
    pub accel_bias: f64,
    /// Range latency range, s (default [0, 0.05]).
    pub latency: [f64; 2],
    /// The Lander is told each run's range latency (`lander.estimator.range_latency`), as a
    /// user configures it from the sensor's data sheet (default true); `false` leaves the
    /// scenario's (0 by default), and the lander starts uncompensated until its hover
    /// measures the latency.
    pub latency_known: bool,
    /// Independent dropout probability range (default [0, 0.05]).
    pub dropout_prob: [f64; 2],
    /// Burst start probability range, per sample (default [0, 0.005]).
    pub burst_prob: [f64; 2],
    /// Burst length range, samples (default [1, 50]).
    pub burst_len: [u32; 2],
    /// Randomise the vehicle (default true).
    pub vehicle: bool,
    /// Plant mass factor range (default [0.8, 1.2]).
    pub mass_scale: [f64; 2],
    /// Rotor radius factor range (default [0.7, 1.3]).
    pub rotor_radius_scale: [f64; 2],
    /// Control rate range, Hz (default [50, 500]); `None` keeps the scenario's.
    pub control_rate_hz: Option<[f64; 2]>,
}

impl Default for SweepConfig {
    fn default() -> Self {
        Self {
            hs: None,
            tp: None,
            gamma: None,
            amplitude_scale: [0.0, 4.0],
            freq_scale: [1.0 / 3.0, 5.0 / 3.0],
            sensor_faults: true,
            accel_bias: 0.3,
            latency: [0.0, 0.05],
            latency_known: true,
            dropout_prob: [0.0, 0.05],
            burst_prob: [0.0, 0.005],
            burst_len: [1, 50],
            vehicle: true,
            mass_scale: [0.8, 1.2],
            rotor_radius_scale: [0.7, 1.3],
            control_rate_hz: Some([50.0, 500.0]),
        }
    }
}

fn check_range(key: &str, r: [f64; 2], lo: f64) -> std::result::Result<(), SimError> {
    if r.iter().all(|x| x.is_finite() && *x >= lo) && r[0] <= r[1] {
        Ok(())
    } else {
        // `lo` = f64::MIN_POSITIVE stands for "> 0".
        let bound = if lo == f64::MIN_POSITIVE {
            "> 0".to_string()
        } else {
            format!(">= {lo}")
        };
        Err(SimError::Scenario(format!(
            "sweep.{key} = [{}, {}]: must be finite, {bound}, and lo <= hi",
            r[0], r[1]
        )))
    }
}

impl SweepConfig {
    /// Checks every range (errors name the key).
    pub fn validate(&self) -> Result<()> {
        for (k, r, lo) in [
            ("hs", self.hs, f64::MIN_POSITIVE),
            ("tp", self.tp, f64::MIN_POSITIVE),
            ("gamma", self.gamma, 1.0),
            ("control_rate_hz", self.control_rate_hz, 10.0),
            // A vehicle of zero mass or rotor radius is not a vehicle.
            ("mass_scale", Some(self.mass_scale), f64::MIN_POSITIVE),
            (
                "rotor_radius_scale",
                Some(self.rotor_radius_scale),
                f64::MIN_POSITIVE,
            ),
        ] {
            if let Some(r) = r {
                check_range(k, r, lo)?;
            }
        }
        for (k, r) in [
            ("amplitude_scale", self.amplitude_scale),
            ("freq_scale", self.freq_scale),
            ("latency", self.latency),
        ] {
            check_range(k, r, 0.0)?;
        }
        for (k, r) in [
            ("dropout_prob", self.dropout_prob),
            ("burst_prob", self.burst_prob),
        ] {
            check_range(k, r, 0.0)?;
            if r[1] > 1.0 {
                return Err(SimError::Scenario(format!("sweep.{k}: must be <= 1")));
            }
        }
        if !(self.accel_bias.is_finite() && self.accel_bias >= 0.0) {
            return Err(SimError::Scenario(
                "sweep.accel_bias: must be finite and >= 0".into(),
            ));
        }
        if self.burst_len[0] == 0 || self.burst_len[0] > self.burst_len[1] {
            return Err(SimError::Scenario(
                "sweep.burst_len: must be >= 1 and lo <= hi".into(),
            ));
        }
        Ok(())
    }
}

/// How a run ended (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Landed, relative touchdown speed ≤ 0.15 m/s.
    Soft,
    /// Landed, ≤ 0.3 m/s.
    Firm,
    /// A contact above 0.3 m/s, or any contact outside a landing.
    Hard,
    /// No contact; ended hovering, with the lander's reason.
    Declined,
    /// No contact; ended in a go-around.
    Aborted,
    /// No contact; still descending when the run ended.
    Unfinished,
    /// A NaN/∞ in the controller's output, or the simulation refused an input.
    NonFinite,
}

impl Outcome {
    /// All classes, in scoreboard order.
    pub const ALL: [Outcome; 7] = [
        Self::Soft,
        Self::Firm,
        Self::Hard,
        Self::Declined,
        Self::Aborted,
        Self::Unfinished,
        Self::NonFinite,
    ];
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Soft => "soft",
            Self::Firm => "firm",
            Self::Hard => "hard",
            Self::Declined => "declined",
            Self::Aborted => "aborted",
            Self::Unfinished => "unfinished",
            Self::NonFinite => "non_finite",
        }
    }

    /// The class of a finished run.
    pub fn classify(s: &Summary) -> Self {
        if s.non_finite {
            return Self::NonFinite;
        }
        if s.contacts > 0 {
            // A NaN speed fails the comparison and counts as hard.
            let firm_or_better = s.worst_contact_speed <= FIRM;
            if s.contacts_outside_landing > 0 || !firm_or_better {
                return Self::Hard;
            }
            return if s.worst_contact_speed <= SOFT {
                Self::Soft
            } else {
                Self::Firm
            };
        }
        match s.final_mode.as_str() {
            "hover" => Self::Declined,
            "abort" => Self::Aborted,
            _ => Self::Unfinished,
        }
    }
}

/// Where a run's sea lies against the vehicle's envelope (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Envelope {
    /// 2σ(ż_d) ≤ ½ v_max and 2σ(z̈_d) ≤ ½ a_max.
    Inside,
    /// Both within twice that.
    UpToTwice,
    /// Beyond.
    Outside,
}

impl Envelope {
    /// All classes.
    pub const ALL: [Envelope; 3] = [Self::Inside, Self::UpToTwice, Self::Outside];
    /// Name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Inside => "inside",
            Self::UpToTwice => "up_to_twice",
            Self::Outside => "outside",
        }
    }
    /// The class of significant speed `v` and acceleration `a` against `v_max`, `a_max`.
    pub fn classify(v: f64, a: f64, v_max: f64, a_max: f64) -> Self {
        let r = (v / (0.5 * v_max)).max(a / (0.5 * a_max));
        if r <= 1.0 {
            Self::Inside
        } else if r <= 2.0 {
            Self::UpToTwice
        } else {
            Self::Outside
        }
    }
}

/// The drawn inputs of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SweepInputs {
    /// H_s of the (first) sea, m (NaN for sinusoids/still).
    pub hs: f64,
    /// T_p, s (NaN for sinusoids/still).
    pub tp: f64,
    /// γ (NaN for sinusoids/still).
    pub gamma: f64,
    /// Sinusoids: the amplitude factor (NaN otherwise).
    pub amplitude_scale: f64,
    /// Sinusoids: the frequency factor (NaN otherwise).
    pub freq_scale: f64,
    /// Accelerometer bias, m/s².
    pub accel_bias: f64,
    /// Range latency, s.
    pub latency: f64,
    /// Dropout probability.
    pub dropout_prob: f64,
    /// Burst probability per sample.
    pub burst_prob: f64,
    /// Burst length, samples.
    pub burst_len: u32,
    /// Plant mass, kg.
    pub mass: f64,
    /// Rotor radius, m.
    pub rotor_radius: f64,
    /// Control rate, Hz.
    pub control_rate_hz: f64,
}

/// One run of a sweep: its inputs, its deck, its summary and its class.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRow {
    /// Run index.
    pub index: usize,
    /// Run seed (sensors, sea phases), derived from the sweep seed and the index.
    pub seed: u64,
    /// The drawn inputs.
    pub inputs: SweepInputs,
    /// 2σ(ż_d) of the sampled deck, m/s.
    pub sig_deck_speed: f64,
    /// 2σ(z̈_d), m/s².
    pub sig_deck_accel: f64,
    /// The envelope class.
    pub envelope: Envelope,
    /// The outcome.
    pub outcome: Outcome,
    /// The lander's reason for a run that did not land (or the error), "" otherwise.
    pub reason: String,
    /// The run's summary (empty when the simulation returned an error).
    pub summary: Summary,
}

impl SweepRow {
    /// Landed softly or firmly.
    pub fn success(&self) -> bool {
        matches!(self.outcome, Outcome::Soft | Outcome::Firm)
    }
    /// From the landing request to the first contact, s (NaN without contact).
    pub fn request_to_contact(&self) -> f64 {
        self.summary.first_contact_time - self.summary.request_time
    }
    /// CSV header matching [`SweepRow::csv_line`].
    pub fn csv_header() -> String {
        let mut h = vec![
            "index",
            "seed",
            "hs",
            "tp",
            "gamma",
            "amplitude_scale",
            "freq_scale",
            "accel_bias",
            "latency",
            "dropout_prob",
            "burst_prob",
            "burst_len",
            "mass",
            "rotor_radius",
            "control_rate_hz",
            "sig_deck_speed",
            "sig_deck_accel",
            "envelope",
            "outcome",
            "request_to_contact",
        ];
        h.extend(Summary::pair_names());
        h.push("final_mode");
        h.push("reason");
        h.join(",")
    }
    /// One CSV line (the reason quoted).
    pub fn csv_line(&self) -> String {
        let i = &self.inputs;
        let mut v: Vec<String> = vec![self.index.to_string(), self.seed.to_string()];
        v.extend(
            [
                i.hs,
                i.tp,
                i.gamma,
                i.amplitude_scale,
                i.freq_scale,
                i.accel_bias,
                i.latency,
                i.dropout_prob,
                i.burst_prob,
            ]
            .iter()
            .map(|x| format!("{x}")),
        );
        v.push(i.burst_len.to_string());
        v.extend(
            [
                i.mass,
                i.rotor_radius,
                i.control_rate_hz,
                self.sig_deck_speed,
                self.sig_deck_accel,
            ]
            .iter()
            .map(|x| format!("{x}")),
        );
        v.push(self.envelope.as_str().into());
        v.push(self.outcome.as_str().into());
        v.push(format!("{}", self.request_to_contact()));
        v.extend(self.summary.to_pairs().iter().map(|(_, x)| format!("{x}")));
        v.push(self.summary.final_mode.clone());
        v.push(format!("\"{}\"", self.reason.replace('"', "'")));
        v.join(",")
    }
}

fn uniform(rng: &mut ChaCha8Rng, r: [f64; 2]) -> f64 {
    if r[1] > r[0] {
        rng.random_range(r[0]..r[1])
    } else {
        r[0]
    }
}

/// The randomized scenario of run `index` (and its inputs and seed). Every draw is made
/// whether or not it is used, so run i's inputs depend only on (seed, i), not on the
/// scenario's kind.
pub fn sweep_case(base: &Scenario, index: usize, seed: u64) -> (Scenario, u64, SweepInputs) {
    let cfg = &base.sweep;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    let u_hs: f64 = rng.random();
    let u_tp: f64 = rng.random();
    let u_gamma: f64 = rng.random();
    let amp = uniform(&mut rng, cfg.amplitude_scale);
    let fsc = uniform(&mut rng, cfg.freq_scale);
    let phases: [f64; 8] = std::array::from_fn(|_| rng.random_range(0.0..std::f64::consts::TAU));
    let bias = cfg.accel_bias * rng.random_range(-1.0..=1.0);
    let latency = uniform(&mut rng, cfg.latency);
    let dropout = uniform(&mut rng, cfg.dropout_prob);
    let burst_p = uniform(&mut rng, cfg.burst_prob);
    let burst_len = rng.random_range(cfg.burst_len[0]..=cfg.burst_len[1]);
    let mass_f = uniform(&mut rng, cfg.mass_scale);
    let radius_f = uniform(&mut rng, cfg.rotor_radius_scale);
    let rate = cfg
        .control_rate_hz
        .map(|r| uniform(&mut rng, r))
        .unwrap_or(1.0 / base.control_dt);
    let run_seed: u64 = rng.random();

    let lerp = |r: [f64; 2], u: f64| r[0] + (r[1] - r[0]) * u;
    let mut sc = base.clone();
    let mut inp = SweepInputs {
        hs: f64::NAN,
        tp: f64::NAN,
        gamma: f64::NAN,
        amplitude_scale: f64::NAN,
        freq_scale: f64::NAN,
        accel_bias: sc.sensors.accel.bias,
        latency: sc.sensors.distance.latency,
        dropout_prob: sc.sensors.distance.dropout_prob,
        burst_prob: sc.sensors.distance.burst_prob,
        burst_len: sc.sensors.distance.burst_len,
        mass: sc.plant.mass,
        rotor_radius: sc.plant.rotor_radius,
        control_rate_hz: 1.0 / sc.control_dt,
    };
    let draw_sea = |hs0: f64, tp0: f64, g0: f64| -> (f64, f64, f64) {
        let hs = lerp(cfg.hs.unwrap_or([0.5 * hs0, 1.5 * hs0]), u_hs);
        let tp = lerp(cfg.tp.unwrap_or([0.8 * tp0, 1.25 * tp0]), u_tp);
        let g = lerp(cfg.gamma.unwrap_or([1.0, 7.0f64.max(g0)]), u_gamma);
        (hs, tp, g)
    };
    match &mut sc.platform {
        PlatformSpec::Still => {}
        PlatformSpec::Sinusoids { components } => {
            for (k, c) in components.iter_mut().enumerate() {
                c.amplitude *= amp;
                c.freq_hz *= fsc;
                c.phase = phases[k % phases.len()];
            }
            inp.amplitude_scale = amp;
            inp.freq_scale = fsc;
        }
        PlatformSpec::Jonswap {
            hs,
            tp,
            gamma,
            f_min,
            f_max,
            seed,
            ..
        } => {
            (*hs, *tp, *gamma) = draw_sea(*hs, *tp, *gamma);
            (inp.hs, inp.tp, inp.gamma) = (*hs, *tp, *gamma);
            // The band follows the drawn T_p (default [0.5, 4]·f_p).
            (*f_min, *f_max, *seed) = (None, None, None);
        }
        PlatformSpec::SwellAndWindSea {
            swell,
            wind_sea,
            seed,
            ..
        } => {
            let hs0 = swell.hs;
            (swell.hs, swell.tp, swell.gamma) = draw_sea(swell.hs, swell.tp, swell.gamma);
            wind_sea.hs *= swell.hs / hs0;
            (inp.hs, inp.tp, inp.gamma) = (swell.hs, swell.tp, swell.gamma);
            *seed = None;
        }
    }
    if cfg.sensor_faults {
        let d = &mut sc.sensors.distance;
        d.latency = latency;
        d.dropout_prob = dropout;
        d.burst_prob = burst_p;
        d.burst_len = burst_len;
        d.max_buffer = d.max_buffer.max((latency * d.rate_hz).ceil() as usize + 2);
        sc.sensors.accel.bias = bias;
        if cfg.latency_known {
            sc.lander.estimator.range_latency = latency;
        }
        (inp.accel_bias, inp.latency, inp.dropout_prob) = (bias, latency, dropout);
        (inp.burst_prob, inp.burst_len) = (burst_p, burst_len);
    }
    if cfg.vehicle {
        sc.plant.mass *= mass_f;
        sc.plant.rotor_radius *= radius_f;
        (inp.mass, inp.rotor_radius) = (sc.plant.mass, sc.plant.rotor_radius);
    }
    if cfg.control_rate_hz.is_some() {
        sc.control_dt = 1.0 / rate;
        sc.sensors.accel.rate_hz = rate;
        inp.control_rate_hz = rate;
    }
    (sc, run_seed, inp)
}

/// 2σ of ż_d and z̈_d of a sampled deck: σ² = Σ A_i²ω_i^{2k}/2.
pub fn significant_deck_motion(p: &Platform) -> (f64, f64) {
    let (mut v2, mut a2) = (0.0, 0.0);
    for c in p.components() {
        let w = c.omega();
        v2 += 0.5 * (c.amplitude * w).powi(2);
        a2 += 0.5 * (c.amplitude * w * w).powi(2);
    }
    (2.0 * v2.sqrt(), 2.0 * a2.sqrt())
}

/// Run `index` of a campaign: draw, simulate, classify. A simulation error is recorded
/// as [`Outcome::NonFinite`] with the error as the reason (one bad run does not end the
/// campaign).
pub fn run_case(base: &Scenario, index: usize, seed: u64) -> Result<SweepRow> {
    run_case_with(base, index, seed, None)
}

/// [`run_case`] with a stop flag (see [`simulate_with`]); a stopped run is
/// [`SimError::Interrupted`], not a row.
fn run_case_with(
    base: &Scenario,
    index: usize,
    seed: u64,
    stop: Option<&AtomicBool>,
) -> Result<SweepRow> {
    let (sc, run_seed, inputs) = sweep_case(base, index, seed);
    sc.validate()?;
    let platform = Platform::new(&sc.platform, run_seed)?;
    let (sv, sa) = significant_deck_motion(&platform);
    let lim = sc.lander.limits;
    let envelope = Envelope::classify(sv, sa, lim.v_max, lim.a_max);
    let (summary, outcome, reason) = match simulate_with(&sc, run_seed, None, stop) {
        Ok(r) if r.summary.interrupted => return Err(SimError::Interrupted),
        Ok(r) => {
            let s = r.summary;
            let o = Outcome::classify(&s);
            let reason = match o {
                Outcome::Soft | Outcome::Firm => String::new(),
                Outcome::Hard if s.contacts_outside_landing > 0 => format!(
                    "contact outside a landing (first contact while in {})",
                    s.contact_mode
                ),
                Outcome::Hard => format!("contact above {FIRM} m/s while landing"),
                _ if !s.final_waiting.is_empty() => s.final_waiting.clone(),
                _ => s.last_reason.clone(),
            };
            (s, o, reason)
        }
        Err(e) => (Summary::empty(), Outcome::NonFinite, e.to_string()),
    };
    Ok(SweepRow {
        index,
        seed: run_seed,
        inputs,
        sig_deck_speed: sv,
        sig_deck_accel: sa,
        envelope,
        outcome,
        reason,
        summary,
    })
}

/// Runs `n` randomized copies of `scenario` (see the module docs) on `threads` threads
/// (default: rayon's), with an optional progress bar. Rows come back in index order.
pub fn sweep(
    scenario: &Scenario,
    n: usize,
    seed: u64,
    threads: Option<usize>,
    progress: bool,
) -> Result<Vec<SweepRow>> {
    let bar = if progress {
        let b = ProgressBar::new(n as u64);
        if let Ok(st) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs [{elapsed} < {eta}] {msg}")
        {
            b.set_style(st);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let rows = sweep_range(scenario, 0..n, seed, threads, &|| bar.inc(1), None);
    bar.finish_and_clear();
    rows
}

/// Runs `indices` of the campaign of `scenario` and `seed` (run i is [`run_case`]`(scenario,
/// i, seed)`, so any split of `0..n` into ranges gives, concatenated, exactly the rows of
/// [`sweep`]`(scenario, n, seed, ..)`: this is what a distributed campaign sends to each
/// worker). `done` is called once per finished run (from the worker threads). When `stop`
/// becomes true the runs in flight end at their next step and the call returns
/// [`SimError::Interrupted`]. A run that cannot be set up (its drawn scenario is invalid)
/// fails the call with [`SimError::Run`], which names its index.
pub fn sweep_range(
    scenario: &Scenario,
    indices: std::ops::Range<usize>,
    seed: u64,
    threads: Option<usize>,
    done: &(dyn Fn() + Sync),
    stop: Option<&AtomicBool>,
) -> Result<Vec<SweepRow>> {
    scenario.validate()?;
    scenario.sweep.validate()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| SimError::Scenario(format!("thread pool: {e}")))?;
    let stopped = || stop.is_some_and(|s| s.load(Ordering::Relaxed));
    pool.install(|| {
        indices
            .into_par_iter()
            .map(|i| {
                if stopped() {
                    return Err(SimError::Interrupted);
                }
                let row = run_case_with(scenario, i, seed, stop).map_err(|e| match e {
                    SimError::Interrupted => e,
                    e => SimError::Run {
                        index: i,
                        source: Box::new(e),
                    },
                })?;
                if stopped() {
                    return Err(SimError::Interrupted);
                }
                done();
                Ok(row)
            })
            .collect()
    })
}

/// Percentile (nearest rank) of the finite values; NaN when there are none.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = ((p / 100.0) * (v.len() - 1) as f64).round() as usize;
    v[k.min(v.len() - 1)]
}

fn num(x: f64, w: usize) -> String {
    if x.is_nan() {
        format!("{:>w$}", "—")
    } else {
        format!("{x:>w$.3}")
    }
}

/// The scoreboard: per envelope class, the count of each outcome, and p50/p95/max of the
/// relative touchdown speed and of the time from the request to the contact.
pub fn report(rows: &[SweepRow], controller: Controller) -> String {
    let mut s = format!("campaign: {} runs, controller {controller:?}\n", rows.len());
    let _ = write!(s, "  {:<12} {:>5}", "envelope", "runs");
    for o in Outcome::ALL {
        let _ = write!(s, " {:>8}", o.as_str());
    }
    let _ = writeln!(
        s,
        " | {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6}",
        "v p50", "v p95", "v max", "t p50", "t p95", "t max"
    );
    let groups: Vec<(&str, Vec<&SweepRow>)> = Envelope::ALL
        .iter()
        .map(|e| {
            (
                e.as_str(),
                rows.iter().filter(|r| r.envelope == *e).collect(),
            )
        })
        .chain(std::iter::once(("all", rows.iter().collect())))
        .collect();
    for (name, g) in &groups {
        let _ = write!(s, "  {:<12} {:>5}", name, g.len());
        for o in Outcome::ALL {
            let _ = write!(s, " {:>8}", g.iter().filter(|r| r.outcome == o).count());
        }
        let v: Vec<f64> = g
            .iter()
            .filter(|r| r.summary.contacts > 0)
            .map(|r| r.summary.touchdown_velocity.abs())
            .collect();
        let t: Vec<f64> = g
            .iter()
            .filter(|r| r.summary.contacts > 0)
            .map(|r| r.request_to_contact())
            .collect();
        let _ = writeln!(
            s,
            " | {} {} {} | {} {} {}",
            num(percentile(&v, 50.0), 6),
            num(percentile(&v, 95.0), 6),
            num(percentile(&v, 100.0), 6),
            num(percentile(&t, 50.0), 6),
            num(percentile(&t, 95.0), 6),
            num(percentile(&t, 100.0), 6),
        );
    }
    let _ = writeln!(
        s,
        "  (v: relative touchdown speed, m/s; t: landing request to first contact, s; over runs with contact)"
    );
    let outside = rows
        .iter()
        .filter(|r| r.summary.contacts_outside_landing > 0)
        .count();
    let _ = writeln!(s, "  contacts outside a landing: {outside} runs");
    let mut reasons = std::collections::BTreeMap::<(&str, &str), usize>::new();
    for r in rows.iter().filter(|r| !r.success()) {
        *reasons
            .entry((r.outcome.as_str(), r.reason.as_str()))
            .or_default() += 1;
    }
    if !reasons.is_empty() {
        let _ = writeln!(
            s,
            "  reasons of the runs that did not land softly or firmly:"
        );
        for ((o, why), k) in reasons {
            let _ = writeln!(s, "    {k:>5} {o:<10} {why}");
        }
    }
    s
}
