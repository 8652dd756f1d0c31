//! The supervisor's configuration: one plain struct with documented defaults, validated on
//! construction of the [`crate::supervisor::Lander`].

use crate::control::ArcConfig;
use crate::error::{ConfigError, check_non_negative, check_positive};
use crate::estimation::SigmaConfig;
use crate::estimation::{HOVER_OBSERVER_MAX_BIAS, NoiseDensities};
use crate::reference::GeneratorConfig;
use crate::scalar::{GRAVITY, Real, lit};
use crate::supervisor::NIS_MEAN_THRESHOLD_999;
use crate::supervisor::{LandingWindowConfig, TriggerConfig};

/// The range-latency error the landing tolerates, s: over 200 seas at 40 ms latency,
/// flying 30, 40 or 50 ms gave no hard contact and flying 20 ms gave 3 (see
/// [`crate::estimation::LatencyEstimator`]). The hover adopts its measurement L̂ when it
/// differs from the latency flown by more than 2σ(L̂), and no landing starts before
/// |L̂ − L_flown| + 2σ(L̂) ≤ this: the latency flown is then within this of the true one
/// at 2σ.
pub const LATENCY_TOLERANCE: f64 = 0.01;

/// The largest hover dither amplitude, m/s² (0.3 g: beyond it the dither is a manoeuvre).
pub const MAX_LATENCY_DITHER: f64 = 3.0;

/// Default accelerometer-bias random-walk density, m/s²/√s (see [`EstimatorConfig`]).
pub const ACCEL_BIAS_DENSITY: f64 = 1e-4;

/// The motion estimator's noise model and tuning (§V).
///
/// | field | default | unit | why |
/// |---|---|---|---|
/// | `noise.accel` | 0.01 | m/s²/√Hz | a MEMS accelerometer (≈ 100–400 µg/√Hz) with margin for vibration; larger values make ẑ follow the range noise
/// | `noise.platform` | 0.01 | m/√s | slowly varying amplitude/phase of a real heave |
/// | `noise.omega` | 0.005 | rad/s/√s | slowly drifting wave frequency |
/// | `noise.accel_bias` | 1·10⁻⁴ | m/s²/√s | bias random walk: a MEMS bias wanders ≈ 0.01 m/s² (1 mg) per 3 h… ×100 for temperature and vibration; small enough that b̂ is not pulled by the deck (see `platform_model`) |
/// | `range_sigma` | 0.01 | m | vision/laser relative distance at 1 cm σ |
/// | `sigma` | α = 1, β = 2, κ = 0 | – | the paper's "standard UKF"; α = 1 keeps all weights positive for n = 5 |
/// | `gate` | 16 | NIS | a 4σ innovation; the χ²(1) tail beyond it is 6·10⁻⁵ |
/// | `range_latency` | 0 | s | age of a relative distance when it is delivered (vision/lidar: 0.02–0.05); 0 = fused as current. Compensated up to 0.05 s. The value configured is where the estimators start: the hover measures the latency ([`crate::estimation::LatencyEstimator`]) and, when the measurement differs by more than 2σ (and 1 ms), re-estimates the deck with the measured one; no landing starts before the latency flown is within [`crate::supervisor::LATENCY_TOLERANCE`] of the measurement at 2σ (see `latency_dither`) |
/// | `latency_dither` | 2.0 | m/s² | amplitude a_d of the hover's vertical dither at 1.5 Hz (±23 mm, ±0.21 m/s), what the range latency is measured from; it runs in hover until the latency flown is within [`crate::supervisor::LATENCY_TOLERANCE`] of the measured one at 2σ: 24 s (four blocks of 6 s) for a range of 5 mm at 100 Hz, 24–36 s for 1 cm at 50 Hz. In [0, 3]; 0 dithers not at all and measures from the vehicle's own motion only, which a still hover may never provide: the request then waits |
/// | `deck_jerk` | 0.2 | m/s³/√Hz | the floor of the [`crate::estimation::RelativeObserver`]'s deck-jerk density q_j. A deck acceleration of σ_a correlated over 1/ω (Gauss–Markov) has q_j² = 2·σ_a²·ω; while the UKF runs q_j follows its deck, σ_a = Â·ω̂²/√2, so q_j = `deck_jerk_factor`·Â·ω̂^2.5, never below this floor (0.2: σ_a = 0.14 m/s² at ω = 1 rad/s; a deck jerkier than the floor and the UKF's deck say shows in the observer's whiteness test, which raises its σ(ẏ), so the floor need not be pessimistic: 0.5, the earlier value, made σ(ẏ) itself exceed the start rule's 0.045 m/s at range latencies above 0.03 s, over any sea) |
/// | `deck_jerk_factor` | 1 | – | k_J in q_j = k_J·Â·ω̂^2.5: 1 is the Gauss–Markov density of a single sinusoid's deck (the lab). A random sea carries most of its jerk in the spectral tail above the peak, and on a JONSWAP deck the density that minimises the flown filter's velocity error is 2.8–4.2 times the Gauss–Markov one (median 3.4 over the campaign's seas inside the envelope: `scripts/deck_velocity_bound.py --csv … --jerk-factor`); the sea scenarios set 3 |
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EstimatorConfig<T> {
    /// Process-noise densities from which Q(dt) is built every predict.
    pub noise: NoiseDensities<T>,
    /// Standard deviation of the relative-distance measurement, m (R = σ²).
    pub range_sigma: T,
    /// Merwe sigma-point parameters.
    pub sigma: SigmaConfig<T>,
    /// NIS gate for outlier rejection; `None` disables it.
    pub gate: Option<T>,
    /// Range latency compensated by the estimator, s (in [0, 0.05]; see `PlatformUkf`).
    pub range_latency: T,
    /// Amplitude of the hover's dither the range latency is measured from, m/s² (in
    /// [0, 3]; see [`crate::estimation::LatencyEstimator`]).
    pub latency_dither: T,
    /// Floor of the relative-state observer's deck-jerk density, m/s³/√Hz (> 0); while the
    /// UKF runs the density follows its deck, `deck_jerk_factor`·Â·ω̂^2.5.
    pub deck_jerk: T,
    /// k_J (> 0): the relative observer's deck-jerk density is k_J·Â·ω̂^2.5 while the UKF
    /// runs (1: the Gauss–Markov density of one sinusoid; a JONSWAP sea: 3).
    pub deck_jerk_factor: T,
}

impl<T: Real> Default for EstimatorConfig<T> {
    fn default() -> Self {
        Self {
            noise: NoiseDensities {
                accel: lit(0.01),
                platform: lit(0.01),
                platform_bandwidth: T::zero(),
                omega: lit(0.005),
                accel_bias: lit(ACCEL_BIAS_DENSITY),
            },
            range_sigma: lit(0.01),
            sigma: SigmaConfig {
                alpha: T::one(),
                beta: lit(2.0),
                kappa: T::zero(),
            },
            gate: Some(lit(16.0)),
            range_latency: T::zero(),
            latency_dither: lit(2.0),
            deck_jerk: lit(0.2),
            deck_jerk_factor: T::one(),
        }
    }
}

/// Everything the [`crate::supervisor::Lander`] needs, in SI units.
///
/// | field | default | unit | why |
/// |---|---|---|---|
/// | `arc` | [`ArcConfig::default`], mass ±20 % | – | a 0.5 kg quadrotor (the paper's KMel Nano+ class) whose payload/battery may change its mass by ±20 % |
/// | `limits` | v 2, a ∈ [−4, 5.5], reserve 0.2 | m/s, m/s², – | a brisk descent: below half of g downwards; the planned deceleration 0.8·5.5 = 4.4 m/s² is ≫ A·ω² = 0.36 m/s² of the paper's platform and still 1.2× the 3.7 m/s² of a 0.4 m, 0.48 Hz heave, and needs 0.5·(9.81 + 5.5) = 7.7 N of the 9.81 N thrust; 20 % of a_max is held back in planning to absorb estimate changes during the final deceleration (see `generator`) |
/// | `estimator` | [`EstimatorConfig::default`] | – | |
/// | `trigger.window` | 1.0 | s | ẑ must stay in its band for one second (§VI-D); 0 turns the band test off (the sea scenarios, see `docs/deviations.md`) |
/// | `trigger.z_band` | 0.05 | m | ±5 cm: hover holds height to a few cm |
/// | `trigger.sigma_sc_max` | 0.02 | m | platform height known to 2 cm (1σ) |
/// | `trigger.sigma_omega_max` | 0.05 | rad/s | frequency known to 0.05 rad/s: ≈ 3 % of the paper's 1.88 rad/s… |
/// | `trigger.horizon` | 3.0 | s | …unless A·σ_ω·3 s ≤ `sigma_sc_max` (a nearly still platform) |
/// | `window` | [`LandingWindowConfig::default`] | – | the trigger's look-ahead: the deck prediction `window.horizon` ahead validated against later measurements, the predicted deck motion over the planned landing inside the envelope (see [`crate::supervisor::LandingWindow`]) |
/// | `init_window` | 12.5 | s | hover data for the initialiser; it searches platform frequencies from 1/`init_window` = 0.08 Hz up to 1.2 Hz (below the hover's 1.5 Hz latency dither) (at most 60 s; windows over 12.8 s use bins of window/256, e.g. 30 s for 15 s periods) |
/// | `hover_bandwidth` | 0.3 | rad/s | ω_c of the third-order complementary filter the hover and the go-around fly on (the measured relative distance below ω_c, the accelerometer above; it starts at 8·ω_c and steps down to ω_c over 11.7 s so that an unknown bias does not sink the hover, see `HoverObserver`); the heave in y reaches ẑ at ≈ 2ω_c/ω for ω ≫ ω_c, and the hover subtracts that part using the UKF's ẑ_d (capped at half the margin to `clearance_floor`) |
/// | `hover_max_bias` | 0.5 | m/s² | the hover observer's bias estimate is projected onto ±this after every step: a calibrated MEMS accelerometer's residual offset is a few 0.1 m/s², and a free bias state absorbs a steep deck's acceleration during the start-up boost (see `HoverObserver`); raise it for a sensor with a larger offset |
/// | `nis_abort_threshold` | 1.953 | mean NIS | 99.9 % quantile of χ²(32)/32 |
/// | `measurement_timeout` | 0.5 | s | 25 missed 50 Hz samples |
/// | `flare_height` | 0.015 | m | the generator lands on a point this far above the platform; 0 = the paper's generator straight to the deck |
/// | `flare_speed` | 0.03 | m/s | then the last `flare_height` is closed at this relative speed (0.5 s): the contact speed no longer depends on mm-level estimate errors |
/// | `contact_distance` | 0.01 | m | estimated relative distance at most this… |
/// | `contact_speed` | 0.02 | m/s | …and relative descent slower than this (the deck stopped the vehicle; the flare reference keeps descending at 0.03) |
/// | `contact_time` | 0.1 | s | …for this long in a row, after the flare reached the estimated deck |
/// | `terminal_decel` | 0 | m/s² | > 0 turns on the terminal descent ([`crate::reference::TerminalDescent`]): the end of the landing flown on the measured relative state ([`crate::estimation::RelativeObserver`]) along a profile decelerating at this rate to `flare_speed` at `flare_height`; it takes over from the generator when the generator reaches the flare point, or earlier whenever the measured relative state closes faster than the profile allows. 0 keeps the paper's generator and the flare on the UKF's estimate (the lab's default; the sea scenarios set the generator's planned deceleration, 0.8·a_max) |
/// | `deck_guard_height` | 0.1 | m | a landing is never aborted once a go-around could not stop this far above the deck: relative distance (measured or estimated, the lower) minus the stopping distance v·`watchdog_lead` + v²/(2·a_brake) at the closing speed v (a measured distance also projected over its age and the range latency) is at most this; 0 turns the guard off. From there a go-around cannot avoid the deck — it only turns the landing into a contact while climbing — and a touchdown's accelerometer spike or NIS jump must not command a climb from a deck the vehicle is on: contact wins |
/// | `infeasible_persist` | 0.2 | s | a landing is aborted for infeasibility only when the generator's refusal persists this long (ten 50 Hz range samples); meanwhile the reference coasts on its last acceleration and the generator is advanced over the whole interval when it accepts again: an estimate flickering across a feasibility rule's line is noise, not a change of the deck |
/// | `clearance_floor` | 0.5 | m | outside Landing/Touchdown/Off, a measured relative distance below this commands a climb (`Reason::ClearanceLow`); well below the hover heights (≥ `safe_height` = 2 m) and above the heave of the decks the envelope admits |
/// | `watchdog_lead` | 0.1 | s | the watchdog fires when y − v·(lead + sample age) − v²/(2·a_brake) < floor: the range latency (≤ 50 ms) plus the ARC's response, so that the braking ends above the floor |
/// | `touchdown_ramp` | 0.5 | s | thrust ramps to idle over half a second |
/// | `idle_thrust` | 0 | N | motors off after the ramp |
/// | `safe_height` | 2.0 | m | go-around height above the platform's mean |
/// | `climb_speed` | 1.0 | m/s | go-around climb rate |
/// | `climb_accel` | 2.0 | m/s² | go-around acceleration |
/// | `max_attempts` | 3 | – | landing attempts before the request is dropped |
/// | `fit_passes_per_step` | 0 | – | the hover-window fit that starts the UKF runs in the step the window fills (0), or over steps, this many passes over the window a step (≥ 1; see `FitJob`): on a small controller 1 bounds every step (the whole fit is ≈ 4.9 M Cortex-M4F instructions at the default window, one pass ≈ 50–100 k), at the price of starting the UKF about 70 steps later (0.7 s at 100 Hz), carried over that time without its range samples |
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct LanderConfig<T> {
    /// The tracking controller (§III).
    pub arc: ArcConfig<T>,
    /// The reference generator's limits (§IV).
    pub limits: GeneratorConfig<T>,
    /// The motion estimator (§V).
    pub estimator: EstimatorConfig<T>,
    /// The landing trigger (§VI-D).
    pub trigger: TriggerConfig<T>,
    /// The trigger's look-ahead check ([`crate::supervisor::LandingWindow`]): a landing
    /// starts only when the deck prediction it is planned on has been validated
    /// `horizon` ahead and the predicted deck motion over it is inside the envelope.
    pub window: LandingWindowConfig<T>,
    /// Hover data collected before the UKF is started, s.
    pub init_window: T,
    /// Bandwidth of the hover observer used before the UKF runs, rad/s.
    pub hover_bandwidth: T,
    /// Largest accelerometer bias the hover observer estimates, m/s² (> 0).
    pub hover_max_bias: T,
    /// Abort when the mean NIS over the last 32 innovations exceeds this.
    pub nis_abort_threshold: T,
    /// Abort a landing when no relative distance arrived for this long, s.
    pub measurement_timeout: T,
    /// Height above the platform of the generator's touchdown point (the flare point), m.
    /// With estimated states the full-deceleration arrival of §IV reaches the deck at
    /// ≈ √(2·a·δ) for an error δ (0.2 m/s for 5 mm at 4 m/s²); the flare closes the last
    /// `flare_height` at `flare_speed` instead. 0 disables it.
    pub flare_height: T,
    /// Relative descent speed during the flare, m/s.
    pub flare_speed: T,
    /// Deceleration of the terminal descent's profile, m/s² (0 = no terminal descent).
    pub terminal_decel: T,
    /// Contact when the relative distance is at most this, m.
    pub contact_distance: T,
    /// ... and the estimated relative descent speed at most this, m/s.
    pub contact_speed: T,
    /// ... for this long in a row, s.
    pub contact_time: T,
    /// Below this relative distance (the smaller of the last measured and the estimated
    /// one) a landing is never aborted (contact takes precedence), m.
    pub deck_guard_height: T,
    /// A landing is aborted for infeasibility only when the generator refuses for this
    /// long in a row, s (0 = at the first refusal).
    pub infeasible_persist: T,
    /// Outside a landing, a measured relative distance below this commands a climb, m.
    pub clearance_floor: T,
    /// The clearance watchdog's lead time, s: the measured distance is projected this far
    /// ahead (plus the sample's age) at the current descent rate.
    pub watchdog_lead: T,
    /// Time over which thrust ramps down to `idle_thrust` after contact, s.
    pub touchdown_ramp: T,
    /// Thrust after the ramp, N (0 = motors off).
    pub idle_thrust: T,
    /// Go-around height, m above the platform's mean height.
    pub safe_height: T,
    /// Go-around climb speed, m/s.
    pub climb_speed: T,
    /// Go-around acceleration, m/s².
    pub climb_accel: T,
    /// Landing attempts (first one included) before a pending request is dropped.
    pub max_attempts: u8,
    /// Passes over the hover window per step while it is fitted (0 = the whole fit in the
    /// step the window fills).
    pub fit_passes_per_step: u16,
}

impl<T: Real> Default for LanderConfig<T> {
    fn default() -> Self {
        Self {
            arc: ArcConfig {
                mass_uncertainty: lit(0.2),
                ..ArcConfig::default()
            },
            limits: GeneratorConfig {
                decel_reserve: lit(0.2),
                ..GeneratorConfig::new(lit(2.0), lit(-4.0), lit(5.5))
            },
            estimator: EstimatorConfig::default(),
            trigger: TriggerConfig {
                window: T::one(),
                z_band: lit(0.05),
                sigma_sc_max: lit(0.02),
                sigma_omega_max: lit(0.05),
                horizon: lit(3.0),
            },
            window: LandingWindowConfig::default(),
            init_window: lit(12.5),
            hover_bandwidth: lit(0.3),
            hover_max_bias: lit(HOVER_OBSERVER_MAX_BIAS),
            nis_abort_threshold: lit(NIS_MEAN_THRESHOLD_999),
            measurement_timeout: lit(0.5),
            flare_height: lit(0.015),
            flare_speed: lit(0.03),
            terminal_decel: T::zero(),
            contact_distance: lit(0.01),
            contact_speed: lit(0.02),
            contact_time: lit(0.1),
            deck_guard_height: lit(0.1),
            infeasible_persist: lit(0.2),
            clearance_floor: lit(0.5),
            watchdog_lead: lit(0.1),
            touchdown_ramp: lit(0.5),
            idle_thrust: T::zero(),
            safe_height: lit(2.0),
            climb_speed: T::one(),
            climb_accel: lit(2.0),
            max_attempts: 3,
            fit_passes_per_step: 0,
        }
    }
}

impl<T: Real> LanderConfig<T> {
    /// Checks every field against its bound; the error names the field (nested fields are
    /// named by their own struct's `validate`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.arc.validate()?;
        self.limits.validate()?;
        self.estimator.noise.validate()?;
        check_positive("estimator.range_sigma", self.estimator.range_sigma)?;
        self.estimator
            .sigma
            .validate(crate::estimation::PLATFORM_STATES)?;
        crate::estimation::check_latency("estimator.range_latency", self.estimator.range_latency)?;
        let a_d = self.estimator.latency_dither;
        if !(a_d >= T::zero() && a_d <= lit(MAX_LATENCY_DITHER)) {
            return Err(ConfigError::new(
                "estimator.latency_dither",
                a_d,
                "within [0, 3] m/s²",
            ));
        }
        if let Some(g) = self.estimator.gate {
            check_positive("estimator.gate", g)?;
        }
        check_non_negative("trigger.window", self.trigger.window)?;
        check_positive("trigger.z_band", self.trigger.z_band)?;
        check_positive("trigger.sigma_sc_max", self.trigger.sigma_sc_max)?;
        check_positive("trigger.sigma_omega_max", self.trigger.sigma_omega_max)?;
        check_positive("trigger.horizon", self.trigger.horizon)?;
        self.window.validate()?;
        let cap: T = lit(crate::estimation::HOVER_INIT_MAX_WINDOW);
        // Both bounds finite: NaN and ±∞ fail the comparisons (no class test needed).
        if !(self.init_window >= lit(1.0) && self.init_window <= cap) {
            return Err(ConfigError::new(
                "init_window",
                self.init_window,
                "within [1, 60] s (HOVER_INIT_MAX_WINDOW)",
            ));
        }
        check_positive("hover_bandwidth", self.hover_bandwidth)?;
        check_positive("hover_max_bias", self.hover_max_bias)?;
        if !(crate::error::finite_above(self.nis_abort_threshold, T::one())) {
            return Err(ConfigError::new(
                "nis_abort_threshold",
                self.nis_abort_threshold,
                "finite and > 1 (the mean NIS of a consistent filter)",
            ));
        }
        check_positive("measurement_timeout", self.measurement_timeout)?;
        check_non_negative("flare_height", self.flare_height)?;
        check_positive("flare_speed", self.flare_speed)?;
        if self.flare_speed > self.limits.v_max {
            return Err(ConfigError::new(
                "flare_speed",
                self.flare_speed,
                "<= limits.v_max",
            ));
        }
        check_non_negative("terminal_decel", self.terminal_decel)?;
        check_positive("estimator.deck_jerk", self.estimator.deck_jerk)?;
        check_positive(
            "estimator.deck_jerk_factor",
            self.estimator.deck_jerk_factor,
        )?;
        check_non_negative("contact_distance", self.contact_distance)?;
        check_positive("contact_speed", self.contact_speed)?;
        check_non_negative("contact_time", self.contact_time)?;
        check_non_negative("deck_guard_height", self.deck_guard_height)?;
        check_non_negative("infeasible_persist", self.infeasible_persist)?;
        check_positive("clearance_floor", self.clearance_floor)?;
        check_non_negative("watchdog_lead", self.watchdog_lead)?;
        check_positive("touchdown_ramp", self.touchdown_ramp)?;
        check_non_negative("idle_thrust", self.idle_thrust)?;
        if self.idle_thrust > self.arc.u_max {
            return Err(ConfigError::new(
                "idle_thrust",
                self.idle_thrust,
                "<= arc.u_max",
            ));
        }
        check_positive("safe_height", self.safe_height)?;
        if self.clearance_floor >= self.safe_height {
            return Err(ConfigError::new(
                "clearance_floor",
                self.clearance_floor,
                "< safe_height (the climb must end above the floor)",
            ));
        }
        check_positive("climb_speed", self.climb_speed)?;
        check_positive("climb_accel", self.climb_accel)?;
        let g: T = lit(GRAVITY);
        if self.climb_accel >= g {
            return Err(ConfigError::new("climb_accel", self.climb_accel, "< g"));
        }
        if self.max_attempts == 0 {
            return Err(ConfigError::new::<T>("max_attempts", T::zero(), ">= 1"));
        }
        Ok(())
    }
}
