//! The relative-state observer: what the terminal descent flies on.
//!
//! The UKF of §V estimates the vehicle and the deck separately and gets the relative state
//! y = z − z_d as their difference, so its relative velocity is only as good as its deck
//! model. On a random sea that model (a rotating phasor, eq. 18) lags a wave group by tenths
//! of a metre per second: a landing flown on it met the deck at 0.35 m/s while its estimate
//! said 0.0. The last centimetres need the relative state itself.
//!
//! [`RelativeObserver`] is a three-state linear Kalman filter on the measured relative
//! distance alone, with no deck model:
//!
//! ```text
//! x = [y, ẏ, a_d]:   ÿ = a − a_d,   ȧ_d = w (white jerk, density q_j)
//! ```
//!
//! a = the vehicle's acceleration from the accelerometer (bias-corrected by the caller), a_d
//! the deck's acceleration as a random walk. Over one dt (exact for piecewise-constant a):
//!
//! ```text
//! F = [[1, dt, −dt²/2], [0, 1, −dt], [0, 0, 1]],   B = [dt²/2, dt, 0]
//! Q = q_j·[[dt⁵/20, dt⁴/8, −dt³/6], [dt⁴/8, dt³/3, −dt²/2], [−dt³/6, −dt²/2, dt]]
//!   + q_a·[[dt³/3, dt²/2, 0], [dt²/2, dt, 0], [0, 0, 0]]
//! ```
//!
//! (q_a the accelerometer's noise density squared). A sample delivered τ late measures
//! y(t − τ) ≈ y − τ·ẏ + τ²/2·(a − a_d): H = [1, −τ, −τ²/2], known part τ²/2·a.
//!
//! **Why this is enough near the deck.** Any constant error of a (a residual accelerometer
//! bias) is absorbed by a_d, so ẏ is unbiased without a bias state. The deck's jerk is the
//! only unknown: a deck inside the envelope (significant acceleration ≤ ½ a_max) has a jerk
//! of order ω·a ≈ 1–4 m/s³, and with 5–10 mm range noise at 50–100 Hz the relative velocity
//! is known to ≈ 3–5 cm/s (1σ) whatever the sea. It cannot diverge: it is linear, with no
//! model of the deck that could be wrong.
//!
//! **The deck's jerk is measured, not assumed.** The caller sets q_j from the deck it
//! estimates (a single dominant sinusoid); a broad sea (a JONSWAP spectrum with a low γ,
//! whose jerk lives in the spectral tail at 2–4 times the peak frequency) has several
//! times that jerk, and a filter with too small a q_j lags the deck: its velocity was off
//! by 0.15–0.2 m/s while its covariance claimed 0.045. A lag shows in the innovations as
//! **colour** (a run of same-signed innovations), whatever the noise level. The observer
//! therefore runs a **whitened twin**: the same filter with q_j²·k, where a whiteness test
//! on the twin's own innovations sets k until they are white again:
//!
//! ```text
//! m ← (1−α)·m + α·ν,   v ← (1−β)·v + β·ν²,   α = h/T_w, β = h/T_D  (h: time since the last accepted sample)
//! D ← (1−β)·D + β·m²·(2−α)/(α·v)
//! ```
//!
//! For white innovations of any variance, the running mean m has variance σ²·α/(2−α), so
//! E[D] = 1 (normalising by the measured v rather than the predicted S keeps a sensor
//! noisier than configured from passing for a lag). A persistent bias b in ν gives
//! D → b²·(2−α)/(α·(b² + σ²)): at 100 Hz (α = 0.05) D > 2 once b > 0.23σ. While
//! D > [`RELATIVE_OBSERVER_COLOUR_LIMIT`] the gain k on q_j² grows by a factor e per
//! [`RELATIVE_OBSERVER_ADAPT_TIME`]; while D < 1 it relaxes back towards 1 (never below:
//! the configured q_j is the floor), at most [`RELATIVE_OBSERVER_MAX_GAIN`].
//!
//! A **gap** (an interval between accepted samples longer than
//! [`RELATIVE_OBSERVER_GAP`] typical intervals, or than T_w) restarts the running mean and
//! holds the test for T_w: the filter's transient back from an extrapolation is a run of
//! same-signed innovations too, but it says nothing about the deck's jerk (before this
//! rule, range bursts of 0.17 s every few seconds raised k to 10–75 over a calm deck, and
//! the σ(ẏ) start rule then declined it).
//!
//! The twin is not what the vehicle flies on: its wider bandwidth (ω_b ∝ q_j^⅓) passes
//! more range noise into ẏ, and the flare flown on it bounced on that noise (the 10 000-run
//! campaign at `c1d13cf`, which flew the adapted filter, had 22 hard contacts inside the
//! envelope; 27 of those 28 runs were soft or declined when replayed with the twin). The
//! reported state is the configured filter's; its **uncertainty** is measured against the
//! twin, σ² = P_twin + Δ̄², with Δ̄² the running mean (over T_D) of the squared difference
//! between the two estimates (of y for σ_y, of ẏ for σ_ẏ): the twin's own error plus the
//! lag the flown filter has behind it. So σ(ẏ), which decides whether a landing may
//! start, tells the truth about a steep deck, and the estimate flown stays quiet.
//!
//! **The range noise is measured too.** A Kalman filter's gain depends only on the ratio of
//! its process and measurement noise, and its covariance scales with both: if the real q
//! and r are λ times the model's, the filter is the same and its real covariance is λ·P.
//! The whiteness test sets the twin's ratio; λ is what is left, the measured power of the
//! twin's innovations over their predicted variance h·P·hᵀ + r (running means over
//! [`RELATIVE_OBSERVER_SCALE_WINDOW`]), and the twin's covariance is reported as λ·P_twin.
//! A sensor quieter than `range_sigma` then no longer reads as an uncertain ẏ (5 mm against
//! a configured 1 cm made σ(ẏ) 1.3 times the error in the unit test), and, what matters for
//! safety, a noisier one no longer reads as a certain one (1 cm against a configured 5 mm:
//! σ 0.029 against an error of 0.049 m/s RMS). λ is not taken below 1 until T_λ of samples
//! are in.
//!
//! **Gate.** A sample whose normalised innovation exceeds `gate` is rejected; when no
//! sample has been accepted for longer than [`RELATIVE_OBSERVER_RESEED`] (rejections in a
//! row, or a dropout after which the extrapolated state disagrees), the height is re-seeded
//! on the measurement and ẏ, a_d keep their values and grown covariances (the state it
//! would otherwise keep is the one that does not match the sensor).
//!
//! Fixed size, no heap, no panics; bad input changes nothing.

use crate::error::{
    ConfigError, InputError, check_dt, check_input, check_non_negative, check_positive,
};
use crate::estimation::VelocityCheck;
use crate::scalar::{Real, lit};
use nalgebra::{SMatrix, SVector};

/// How long samples may be rejected in a row before the observer re-seeds on them, s.
pub const RELATIVE_OBSERVER_RESEED: f64 = 0.2;
/// T_w: time constant of the innovations' running mean in the whiteness test, s.
pub const RELATIVE_OBSERVER_MEAN_WINDOW: f64 = 0.2;
/// T_D: time constant over which the whiteness statistic D is averaged, s.
pub const RELATIVE_OBSERVER_COLOUR_WINDOW: f64 = 1.0;
/// T_k: the deck-jerk gain changes by a factor e per T_k while the test says so, s.
pub const RELATIVE_OBSERVER_ADAPT_TIME: f64 = 0.5;
/// D above which the innovations count as coloured (the gain grows), and below 1 it
/// relaxes: white innovations give E\[D\] = 1.
pub const RELATIVE_OBSERVER_COLOUR_LIMIT: f64 = 2.0;
/// Largest deck-jerk gain k (q_j² is multiplied by k, q_j by √k ≤ 100).
pub const RELATIVE_OBSERVER_MAX_GAIN: f64 = 1.0e4;
/// T_λ: time constant of the running means of the whitened filter's squared innovations
/// and of their predicted variance, whose ratio λ scales its covariance, s. 3 s: about 300
/// samples at 100 Hz (λ known to ≈ 8 %), the length of a landing.
pub const RELATIVE_OBSERVER_SCALE_WINDOW: f64 = 3.0;
/// Smallest noise scale λ reported (a range 10 times quieter than configured).
pub const RELATIVE_OBSERVER_MIN_SCALE: f64 = 0.01;
/// An interval between accepted samples longer than this many typical intervals (or than
/// T_w) is a gap: the whiteness test restarts and is held for T_w after it. 3: a single
/// dropped sample (twice the interval) is not a gap.
pub const RELATIVE_OBSERVER_GAP: f64 = 3.0;

/// The relative observer's noise model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RelativeObserverConfig<T> {
    /// q_j: density of the deck's jerk, m/s³/√Hz (> 0).
    pub deck_jerk: T,
    /// Density of the accelerometer noise, m/s²/√Hz (≥ 0).
    pub accel: T,
    /// σ of the relative distance, m (> 0).
    pub range_sigma: T,
    /// Age of a delivered relative distance, s (in [0, 0.05]).
    pub latency: T,
    /// NIS gate; `None` accepts every sample.
    pub gate: Option<T>,
}

impl<T: Real> RelativeObserverConfig<T> {
    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("deck_jerk", self.deck_jerk)?;
        check_non_negative("accel", self.accel)?;
        check_positive("range_sigma", self.range_sigma)?;
        crate::estimation::check_latency("latency", self.latency)?;
        if let Some(g) = self.gate {
            check_positive("gate", g)?;
        }
        Ok(())
    }
}

/// The relative state (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeState<T> {
    /// y = z − z_d, m.
    pub y: T,
    /// ẏ, m/s.
    pub y_dot: T,
    /// The deck's acceleration (plus any residual accelerometer error), m/s².
    pub deck_accel: T,
    /// σ of y, m.
    pub sigma_y: T,
    /// σ of ẏ, m/s.
    pub sigma_y_dot: T,
    /// k: the gain on q_j² the whiteness test has set (1 while the innovations are white).
    pub jerk_gain: T,
    /// λ: the measured range-noise scale of the whitened filter's covariance
    /// ([`RelativeObserver::noise_scale`]).
    pub noise_scale: T,
}

/// Three-state Kalman filter on (y, ẏ, a_d) (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeObserver<T: Real> {
    config: RelativeObserverConfig<T>,
    /// The flown filter (q_j as configured): its state is what [`Self::state`] reports.
    x: SVector<T, 3>,
    p: SMatrix<T, 3, 3>,
    /// The whitened filter (q_j²·k): the reference the flown filter's error is measured
    /// against.
    xw: SVector<T, 3>,
    pw: SMatrix<T, 3, 3>,
    /// Running means (time constant T_D) of the squared differences of y and ẏ between
    /// the two filters.
    lag_y2: T,
    lag_v2: T,
    initialized: bool,
    /// The last acceleration input, m/s² (the latency model's known part).
    last_accel: T,
    /// Time since the last accepted sample, s.
    since_sample: T,
    /// m, v, D of the whiteness test (see the module docs).
    nu_mean: T,
    nu_power: T,
    colour: T,
    /// k ≥ 1: the gain on q_j² the whiteness test has set.
    jerk_gain: T,
    /// The typical interval between accepted samples, s (0 before the second sample): what
    /// a gap is measured against.
    sample_interval: T,
    /// Time left in which the whiteness test is held after a gap, s.
    settling: T,
    /// Running means (T_λ) of the whitened filter's squared innovations and of their
    /// predicted variance h·P·hᵀ + r: their ratio is the noise scale λ.
    nu2_scale: T,
    s_scale: T,
    /// Time of accepted samples in the noise-scale statistics, s.
    scale_time: T,
    /// The flown ẏ measured against a local fit of the range ([`VelocityCheck`]).
    check: VelocityCheck<T>,
}

/// The part of [`RelativeObserver`] that [`RelativeObserver::step_unchecked`] changes: a
/// step that ends non-finite is undone from it.
macro_rules! filter_state {
    ($($field:ident: $ty:ty),* $(,)?) => {
        #[derive(Clone, Copy)]
        struct FilterState<T: Real> {
            $($field: $ty),*
        }

        impl<T: Real> RelativeObserver<T> {
            fn snapshot(&self) -> FilterState<T> {
                FilterState { $($field: self.$field),* }
            }

            fn restore(&mut self, s: FilterState<T>) {
                $(self.$field = s.$field;)*
            }
        }
    };
}

filter_state!(
    x: SVector<T, 3>,
    p: SMatrix<T, 3, 3>,
    xw: SVector<T, 3>,
    pw: SMatrix<T, 3, 3>,
    lag_y2: T,
    lag_v2: T,
    initialized: bool,
    last_accel: T,
    since_sample: T,
    nu_mean: T,
    nu_power: T,
    colour: T,
    jerk_gain: T,
    sample_interval: T,
    settling: T,
    nu2_scale: T,
    s_scale: T,
    scale_time: T,
);

impl<T: Real> RelativeObserver<T> {
    /// An observer with no state yet; the first relative distance seeds it.
    pub fn new(config: RelativeObserverConfig<T>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self::new_unchecked(config))
    }

    /// [`Self::new`] with `config` already validated.
    #[inline(always)]
    pub(crate) fn new_unchecked(config: RelativeObserverConfig<T>) -> Self {
        Self {
            config,
            x: SVector::zeros(),
            p: SMatrix::identity(),
            xw: SVector::zeros(),
            pw: SMatrix::identity(),
            lag_y2: T::zero(),
            lag_v2: T::zero(),
            initialized: false,
            last_accel: T::zero(),
            since_sample: T::zero(),
            nu_mean: T::zero(),
            nu_power: T::zero(),
            colour: T::one(),
            jerk_gain: T::one(),
            sample_interval: T::zero(),
            settling: T::zero(),
            nu2_scale: T::zero(),
            s_scale: T::zero(),
            scale_time: T::zero(),
            check: VelocityCheck::new(config.latency),
        }
    }

    /// λ: the measured power of the whitened filter's innovations over their predicted
    /// variance (running means over T_λ), the factor its covariance is scaled by (see the
    /// module docs). Never below 1 until T_λ of samples are in (an unproven sensor is not
    /// taken to be quieter than configured), never below [`RELATIVE_OBSERVER_MIN_SCALE`].
    /// (Out of line with the `small-code` feature: see the crate's feature flags.)
    #[cfg_attr(feature = "small-code", inline(never))]
    pub fn noise_scale(&self) -> T {
        let one = T::one();
        if self.s_scale <= T::zero() {
            return one;
        }
        let l = (self.nu2_scale / self.s_scale).max(lit(RELATIVE_OBSERVER_MIN_SCALE));
        if self.scale_time < lit(RELATIVE_OBSERVER_SCALE_WINDOW) {
            l.max(one)
        } else {
            l
        }
    }

    /// k: the gain on q_j² set by the whiteness test (1 while the innovations are white).
    pub fn jerk_gain(&self) -> T {
        self.jerk_gain
    }

    /// The typical interval between accepted samples (a running mean of the intervals that
    /// were not gaps), s; 0 before the second sample.
    pub fn sample_interval(&self) -> T {
        self.sample_interval
    }

    /// D: the whiteness statistic (about 1 for white innovations).
    pub fn colour(&self) -> T {
        self.colour
    }

    /// One accepted innovation ν, `h` seconds after the previous one: the whiteness test
    /// and the gain (see the module docs).
    fn adapt(&mut self, nu: T, h: T) {
        let one = T::one();
        let window: T = lit(RELATIVE_OBSERVER_MEAN_WINDOW);
        let typical = self.sample_interval;
        let gap =
            h > window || (typical > T::zero() && h > lit::<T>(RELATIVE_OBSERVER_GAP) * typical);
        if gap {
            // After a gap the innovations carry the extrapolation's error and the filter's
            // transient back from it: a run of same-signed innovations that is no evidence
            // about the deck's jerk (a burst of 0.17 s every few seconds raised k to 10–75
            // over a calm deck). The running mean restarts and the test is held for T_w.
            self.nu_mean = T::zero();
            self.settling = window;
            return;
        }
        // The typical interval follows the sensor's rate (single dropouts included).
        self.sample_interval = if typical > T::zero() {
            typical + (h - typical) * lit(0.05)
        } else {
            h
        };
        if self.settling > T::zero() {
            self.settling -= h;
            return;
        }
        let alpha = (h / lit(RELATIVE_OBSERVER_MEAN_WINDOW)).min(one);
        let beta = (h / lit(RELATIVE_OBSERVER_COLOUR_WINDOW)).min(one);
        self.nu_mean = (one - alpha) * self.nu_mean + alpha * nu;
        self.nu_power = (one - beta) * self.nu_power + beta * nu * nu;
        if self.nu_power > T::zero() && alpha > T::zero() {
            let z2 =
                self.nu_mean * self.nu_mean * (lit::<T>(2.0) - alpha) / (alpha * self.nu_power);
            self.colour = (one - beta) * self.colour + beta * z2;
        }
        let rate = h / lit(RELATIVE_OBSERVER_ADAPT_TIME);
        if self.colour > lit(RELATIVE_OBSERVER_COLOUR_LIMIT) {
            self.jerk_gain = (self.jerk_gain * rate.exp()).min(lit(RELATIVE_OBSERVER_MAX_GAIN));
        } else if self.colour < one {
            self.jerk_gain = (self.jerk_gain * (-rate).exp()).max(one);
        }
    }

    /// `true` once a relative distance has seeded the state.
    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// Fuses the samples to come as taken `latency` s before they arrive (in [0, 0.05]);
    /// the velocity check, whose samples were dated with the old latency, starts afresh.
    /// The state is kept: a change of a few milliseconds moves it by ẏ·δ, which the next
    /// samples correct. An error changes nothing.
    pub fn set_latency(&mut self, latency: T) -> Result<(), ConfigError> {
        crate::estimation::check_latency("latency", latency)?;
        self.config.latency = latency;
        self.check = VelocityCheck::new(latency);
        Ok(())
    }

    /// Forgets the state (the next sample seeds it).
    pub fn reset(&mut self) {
        self.initialized = false;
        self.since_sample = T::zero();
        self.nu_mean = T::zero();
        self.nu_power = T::zero();
        self.colour = T::one();
        self.jerk_gain = T::one();
        self.lag_y2 = T::zero();
        self.lag_v2 = T::zero();
        self.sample_interval = T::zero();
        self.settling = T::zero();
        self.nu2_scale = T::zero();
        self.s_scale = T::zero();
        self.scale_time = T::zero();
        self.check.reset();
    }

    /// σ of ẏ from the model alone: the twin's covariance scaled by λ plus the flown
    /// filter's lag behind the twin (see the module docs).
    fn model_sigma_y_dot(&self) -> T {
        (self.noise_scale() * self.pw.m22 + self.lag_v2)
            .max(T::zero())
            .sqrt()
    }

    /// σ of ẏ measured by the [`VelocityCheck`] (`None` until it has a full window).
    pub fn checked_sigma_y_dot(&self) -> Option<T> {
        self.check.sigma()
    }

    /// The relative state now (`None` before the first sample).
    pub fn state(&self) -> Option<RelativeState<T>> {
        if !self.initialized {
            return None;
        }
        let sd = |v: T| v.max(T::zero()).sqrt();
        let l = self.noise_scale();
        Some(RelativeState {
            y: self.x.x,
            y_dot: self.x.y,
            deck_accel: self.x.z,
            sigma_y: sd(l * self.pw.m11 + self.lag_y2),
            // The model's σ, or the measured error of the flown ẏ when that is larger.
            sigma_y_dot: self
                .model_sigma_y_dot()
                .max(self.check.sigma().unwrap_or(T::zero())),
            jerk_gain: self.jerk_gain,
            noise_scale: l,
        })
    }

    /// One period of length `dt` with the vehicle's acceleration `accel` (m/s², gravity
    /// and the estimated bias removed) and, when one arrived, the relative distance `y`.
    /// Returns whether `y` was accepted (`false` without a sample). Non-finite input or
    /// dt ≤ 0 is an error and changes nothing.
    pub fn step(&mut self, dt: T, accel: T, y: Option<T>) -> Result<bool, InputError> {
        check_dt(dt)?;
        check_input("accel", accel)?;
        if let Some(y) = y {
            check_input("rel_distance", y)?;
        }
        // The filters' state only (≈ 40 scalars): the velocity check is stepped after the
        // test, so a refused step never touches it (a copy of the whole observer, ring
        // included, would put 1.2 KB on a controller's stack).
        let before = self.snapshot();
        let accepted = self.step_unchecked(dt, accel, y);
        let finite = |x: &SVector<T, 3>, p: &SMatrix<T, 3, 3>| {
            super::ukf::all_finite(x) & super::ukf::all_finite(p)
        };
        if !(finite(&self.x, &self.p)
            && finite(&self.xw, &self.pw)
            && self.lag_y2.is_finite()
            && self.lag_v2.is_finite()
            && self.nu2_scale.is_finite()
            && self.s_scale.is_finite())
        {
            // Only an overflow of absurd (validated-finite) inputs gets here: keep the
            // state it would have corrupted.
            self.restore(before);
            return Err(InputError::NonFinite {
                name: "relative observer state",
            });
        }
        let sample = match y {
            Some(y) if accepted && self.initialized => Some((y, self.x.y)),
            _ => None,
        };
        self.check.step(dt, accel, sample);
        Ok(accepted)
    }

    fn step_unchecked(&mut self, dt: T, accel: T, y: Option<T>) -> bool {
        self.last_accel = accel;
        if !self.initialized {
            if let Some(y) = y {
                self.seed(y);
                return true;
            }
            return false;
        }
        let qj = self.config.deck_jerk * self.config.deck_jerk;
        let qa = self.config.accel * self.config.accel;
        predict(&mut self.x, &mut self.p, dt, accel, qj, qa);
        predict(
            &mut self.xw,
            &mut self.pw,
            dt,
            accel,
            qj * self.jerk_gain,
            qa,
        );
        self.since_sample += dt;
        let Some(y) = y else {
            return false;
        };
        let c = &self.config;
        let tau = c.latency;
        let half: T = lit(0.5);
        let h = SVector::<T, 3>::new(T::one(), -tau, -half * tau * tau);
        let known = half * tau * tau * accel;
        let r = c.range_sigma * c.range_sigma;
        let ph = self.p * h;
        let s = h.dot(&ph) + r;
        // S > 0 always (R > 0, P ⪰ 0); a NaN or infinite S fails the comparisons and is
        // refused too.
        if !crate::error::finite_above(s, T::zero()) {
            return false;
        }
        let innovation = y - (h.dot(&self.x) + known);
        let nis = innovation * innovation / s;
        if c.gate.is_some_and(|g| nis > g) {
            if self.since_sample > lit(RELATIVE_OBSERVER_RESEED) {
                // No sample accepted for longer than the reseed time (the sensor disagreed
                // that long, or a dropout left the state to extrapolation, which is what
                // disagrees): believe the sample. The height is re-seeded on it; ẏ and a_d
                // keep their values with the covariance they have grown (large after a
                // long gap, so that the next samples correct them at once).
                let r0 = c.range_sigma;
                reseed_height(&mut self.x, &mut self.p, y, r0);
                reseed_height(&mut self.xw, &mut self.pw, y, r0);
                self.since_sample = T::zero();
                self.nu_mean = T::zero();
                self.settling = lit(RELATIVE_OBSERVER_MEAN_WINDOW);
                return true;
            }
            return false;
        }
        let h_sample = self.since_sample;
        self.since_sample = T::zero();
        update(&mut self.x, &mut self.p, &h, innovation, r);
        let innovation_w = y - (h.dot(&self.xw) + known);
        let s_w = h.dot(&(self.pw * h)) + r;
        let g = (h_sample / lit(RELATIVE_OBSERVER_SCALE_WINDOW)).min(T::one());
        self.nu2_scale = (T::one() - g) * self.nu2_scale + g * innovation_w * innovation_w;
        self.s_scale = (T::one() - g) * self.s_scale + g * s_w;
        self.scale_time += h_sample;
        update(&mut self.xw, &mut self.pw, &h, innovation_w, r);
        self.adapt(innovation_w, h_sample);
        // The flown filter's error, measured against the whitened one.
        let beta = (h_sample / lit(RELATIVE_OBSERVER_COLOUR_WINDOW)).min(T::one());
        let (dy, dv) = (self.x.x - self.xw.x, self.x.y - self.xw.y);
        self.lag_y2 = (T::one() - beta) * self.lag_y2 + beta * dy * dy;
        self.lag_v2 = (T::one() - beta) * self.lag_v2 + beta * dv * dv;
        true
    }

    /// State and covariance from one sample: y measured, ẏ and a_d unknown (σ 1 m/s and
    /// 5 m/s², a deck at the edge of any envelope).
    fn seed(&mut self, y: T) {
        let r = self.config.range_sigma;
        self.x = SVector::<T, 3>::new(y, T::zero(), T::zero());
        self.p =
            SMatrix::<T, 3, 3>::from_diagonal(&SVector::<T, 3>::new(r * r, T::one(), lit(25.0)));
        self.xw = self.x;
        self.pw = self.p;
        self.lag_y2 = T::zero();
        self.lag_v2 = T::zero();
        self.initialized = true;
    }

    /// Sets the deck-jerk density q_j (> 0 and finite; otherwise nothing changes and
    /// `false` is returned): the caller may follow the deck it estimates.
    pub fn set_deck_jerk(&mut self, q_j: T) -> bool {
        if crate::error::finite_above(q_j, T::zero()) {
            self.config.deck_jerk = q_j;
            true
        } else {
            false
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &RelativeObserverConfig<T> {
        &self.config
    }

    /// The last acceleration input, m/s².
    pub fn last_accel(&self) -> T {
        self.last_accel
    }
}

/// One prediction of a filter over `dt` (exact for piecewise-constant `accel`, see the
/// module docs), jerk density² `qj`, accelerometer density² `qa`.
fn predict<T: Real>(
    x: &mut SVector<T, 3>,
    p: &mut SMatrix<T, 3, 3>,
    dt: T,
    accel: T,
    qj: T,
    qa: T,
) {
    let half: T = lit(0.5);
    let dt2 = dt * dt;
    let dt3 = dt2 * dt;
    let hdt2 = half * dt2;
    let q = SMatrix::<T, 3, 3>::new(
        qj * dt3 * dt2 / lit(20.0) + qa * dt3 / lit(3.0),
        qj * dt2 * dt2 / lit(8.0) + qa * dt2 * half,
        -qj * dt3 / lit(6.0),
        qj * dt2 * dt2 / lit(8.0) + qa * dt2 * half,
        qj * dt3 / lit(3.0) + qa * dt,
        -qj * dt2 * half,
        -qj * dt3 / lit(6.0),
        -qj * dt2 * half,
        qj * dt,
    );
    // x ← F·x + B·a with F = [[1, dt, −dt²/2], [0, 1, −dt], [0, 0, 1]], B = (dt²/2, dt, 0).
    let (y, v, ad) = (x.x, x.y, x.z);
    *x = SVector::<T, 3>::new(
        y + dt * v - hdt2 * ad + hdt2 * accel,
        v - dt * ad + dt * accel,
        ad,
    );
    // P ← F·P·Fᵀ + Q: F's two non-trivial rows, then its two non-trivial columns
    // (`g[c][r]` = entry (r, c)), written exactly symmetric from the lower triangle.
    let mut g: [[T; 3]; 3] = (*p).into();
    for col in g.iter_mut() {
        let [p0, p1, p2] = *col;
        *col = [p0 + dt * p1 - hdt2 * p2, p1 - dt * p2, p2];
    }
    let [mut g0, mut g1, g2] = g;
    for ((a0, a1), &a2) in g0.iter_mut().zip(g1.iter_mut()).zip(g2.iter()) {
        let (v0, v1) = (*a0, *a1);
        *a0 = v0 + dt * v1 - hdt2 * a2;
        *a1 = v1 - dt * a2;
    }
    let g = [g0, g1, g2];
    let at = |i: usize, j: usize| {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        g.get(c)
            .and_then(|col| col.get(r))
            .copied()
            .unwrap_or(T::zero())
            + q.get((r, c)).copied().unwrap_or(T::zero())
    };
    *p = SMatrix::<T, 3, 3>::from_fn(at);
}

/// The Kalman update of a filter with the innovation `nu` of a sample through `h`
/// (measurement variance `r`), in Joseph form: P stays symmetric positive semi-definite
/// in f32 too. A non-positive innovation variance changes nothing.
fn update<T: Real>(
    x: &mut SVector<T, 3>,
    p: &mut SMatrix<T, 3, 3>,
    h: &SVector<T, 3>,
    nu: T,
    r: T,
) {
    let ph = *p * h;
    let s = h.dot(&ph) + r;
    if !crate::error::finite_above(s, T::zero()) {
        return;
    }
    let k = ph / s;
    *x += k * nu;
    let i_kh = SMatrix::<T, 3, 3>::identity() - k * h.transpose();
    *p = i_kh * *p * i_kh.transpose() + k * k.transpose() * r;
}

/// Re-seeds the height on the sample `y` (σ `r`); ẏ and a_d keep their values and their
/// own covariance block, their cross-covariance with y is cleared.
fn reseed_height<T: Real>(x: &mut SVector<T, 3>, p: &mut SMatrix<T, 3, 3>, y: T, r: T) {
    x.x = y;
    p.m11 = r * r;
    p.m12 = T::zero();
    p.m13 = T::zero();
    p.m21 = T::zero();
    p.m31 = T::zero();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `FilterState` holds every field a step changes besides the velocity check (which
    /// is stepped after the finiteness test): two observers with different histories are
    /// equal once one takes the other's filter state and check. A field added to the
    /// observer and changed by a step, but missing from `FilterState`, fails this.
    #[test]
    fn the_filter_state_is_everything_a_step_changes() {
        let mut a = RelativeObserver::new(cfg()).unwrap();
        let mut b = a;
        for k in 0..600 {
            let t = k as f64 * 0.01;
            a.step(
                0.01,
                0.3 * (1.3 * t).sin(),
                (k % 2 == 0).then(|| 2.0 - 0.1 * (0.9 * t).sin()),
            )
            .unwrap();
        }
        for k in 0..250 {
            b.step(0.01, -0.2, (k % 3 == 0).then_some(1.5 + 0.001 * k as f64))
                .unwrap();
        }
        assert_ne!(a, b);
        b.restore(a.snapshot());
        b.check = a.check;
        assert_eq!(a, b);
    }

    fn cfg() -> RelativeObserverConfig<f64> {
        RelativeObserverConfig {
            deck_jerk: 1.0,
            accel: 0.01,
            range_sigma: 0.005,
            latency: 0.0,
            gate: Some(25.0),
        }
    }

    /// Deterministic standard normal samples (xorshift64* and Box–Muller): the range
    /// noise of the tests, reproducible without a dependency.
    struct Noise(u64);

    impl Noise {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }

        fn normal(&mut self) -> f64 {
            let (u, v) = (self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (2.0 * core::f64::consts::PI * v).cos()
        }
    }

    #[test]
    fn tracks_a_sinusoidal_deck_with_a_biased_accelerometer() {
        // A hovering vehicle (a = 0 + bias 0.2) over a 0.5 m, 0.2 Hz deck, range noise of
        // the configured 5 mm: ẏ converges to −ż_d; the bias goes into a_d. The deck's
        // jerk, A·ω³ = 0.98 m/s³, is inside the configured q_j = 1: the innovations stay
        // white and the gain near 1. After 20 s the velocity error is the noise through
        // the filter's gains plus its lag: a few cm/s (σ_ẏ below 0.05 m/s, and the error
        // within 4σ_ẏ of the filter's own covariance at every sample, a 6·10⁻⁵ tail).
        let mut o = RelativeObserver::new(cfg()).unwrap();
        let mut noise = Noise(7);
        let (a, w) = (0.5, 2.0 * core::f64::consts::PI * 0.2);
        let dt = 0.01;
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            let t = k as f64 * dt;
            let y = 2.0 - a * (w * t).sin() + 0.005 * noise.normal();
            o.step(dt, 0.2, Some(y)).unwrap();
            if t > 20.0 {
                let s = o.state().unwrap();
                let e = (s.y_dot + a * w * (w * t).cos()).abs();
                worst = worst.max(e);
                assert!(s.sigma_y_dot < 0.05);
                assert!(
                    e <= 4.0 * s.sigma_y_dot,
                    "t {t}: error {e} σ {}",
                    s.sigma_y_dot
                );
            }
        }
        // 5 mm at 100 Hz through a bandwidth of (q_j²/(σ²·dt))^⅙ ≈ 12.6 rad/s gives
        // σ_ẏ ≈ √(2σ²·dt·ω_b³) ≈ 0.03 m/s: the worst of 1000 samples is about 3σ.
        assert!(worst < 0.15, "worst velocity error {worst}");
        assert!(o.jerk_gain() < 4.0, "gain {}", o.jerk_gain());
    }

    /// A deck far jerkier than the configuration assumes (a broad sea: a 0.3 m swell at
    /// 0.2 Hz plus 5 cm at 0.7 Hz and 2 cm at 1.1 Hz, a jerk of up to
    /// 0.3·1.26³ + 0.05·4.4³ + 0.02·6.9³ ≈ 11 m/s³, against q_j = 0.5): the innovations
    /// turn coloured, the gain rises, and the covariance then covers the error it has.
    /// Without the whiteness test the filter (q_j fixed) is off by more than 3σ of its
    /// model's own for most of the run; the σ it reports then comes from the
    /// [`VelocityCheck`], which measures that error and covers it (≥ 95 % inside 3σ).
    #[test]
    fn a_deck_jerkier_than_configured_raises_the_gain_until_the_covariance_is_honest() {
        let comps = [(0.3, 0.2, 0.0), (0.05, 0.7, 1.0), (0.02, 1.1, 2.0)];
        let deck = |t: f64| -> (f64, f64) {
            comps.iter().fold((0.0, 0.0), |(z, v), &(a, f, p)| {
                let w = 2.0 * core::f64::consts::PI * f;
                (z + a * (w * t + p).sin(), v + a * w * (w * t + p).cos())
            })
        };
        // (share inside 3σ of the model's σ, of the reported σ, the gain)
        let run = |adapt: bool| -> (f64, f64, f64) {
            let mut o = RelativeObserver::new(RelativeObserverConfig {
                deck_jerk: 0.5,
                ..cfg()
            })
            .unwrap();
            let mut noise = Noise(11);
            let dt = 0.01;
            let (mut inside, mut reported, mut n) = (0usize, 0usize, 0usize);
            for k in 0..4000 {
                let t = k as f64 * dt;
                let (zd, zd_dot) = deck(t);
                o.step(dt, 0.0, Some(2.0 - zd + 0.005 * noise.normal()))
                    .unwrap();
                if !adapt {
                    o.jerk_gain = 1.0;
                }
                if t > 20.0 {
                    let s = o.state().unwrap();
                    n += 1;
                    let e = (s.y_dot + zd_dot).abs();
                    if e <= 3.0 * o.model_sigma_y_dot() {
                        inside += 1;
                    }
                    if e <= 3.0 * s.sigma_y_dot {
                        reported += 1;
                    }
                }
            }
            let n = n as f64;
            (inside as f64 / n, reported as f64 / n, o.jerk_gain())
        };
        let (fixed, fixed_reported, _) = run(false);
        let (adapted, _, gain) = run(true);
        // The velocity check measures the fixed filter's error against the range: its
        // reported σ covers the error even without the whiteness test.
        assert!(
            fixed_reported >= 0.95,
            "fixed q_j with the check: {fixed_reported} inside 3σ"
        );
        // 3σ holds 99.7 % of a Gaussian error; allow the lag's non-Gaussian share to
        // bring it to 95 % for the adapted filter. The fixed one is far below: the noise
        // scale λ sees its lag as extra innovation power and widens σ, but a lag is not
        // noise (it is there at every sample), so that alone covers ≈ 65 %.
        assert!(
            adapted >= 0.95,
            "adapted: {adapted} inside 3σ (gain {gain})"
        );
        assert!(fixed < 0.8, "fixed q_j: {fixed} inside 3σ");
        assert!(
            gain > 4.0 && gain < RELATIVE_OBSERVER_MAX_GAIN,
            "gain {gain}"
        );
    }

    /// A range sensor quieter or noisier than configured (5 mm against 1 cm, and the
    /// reverse): the covariance is scaled by the measured innovation power (λ), so σ(ẏ)
    /// is the error the filter has, not the one the configuration implies. Without λ
    /// (measured on this test) σ was 1.30 times the error's RMS for the quieter sensor and
    /// 0.59 times for the noisier one: a covariance that claimed to know ẏ to 2.9 cm/s
    /// while it was off by 4.9 cm/s RMS. With λ: 0.91 and 1.03.
    #[test]
    fn the_covariance_follows_the_measured_range_noise() {
        let (a, w) = (0.3, 2.0 * core::f64::consts::PI * 0.3);
        for (configured, actual) in [(0.01, 0.005), (0.005, 0.01)] {
            let mut o = RelativeObserver::new(RelativeObserverConfig {
                range_sigma: configured,
                deck_jerk: 0.3,
                ..cfg()
            })
            .unwrap();
            let mut noise = Noise(5);
            let dt = 0.01;
            let (mut e2, mut s_sum, mut n) = (0.0, 0.0, 0.0);
            for k in 0..8000 {
                let t = k as f64 * dt;
                let y = 2.0 - a * (w * t).sin() + actual * noise.normal();
                o.step(dt, 0.0, Some(y)).unwrap();
                if t > 20.0 {
                    let s = o.state().unwrap();
                    let e = s.y_dot + a * w * (w * t).cos();
                    e2 += e * e;
                    s_sum += s.sigma_y_dot;
                    n += 1.0;
                }
            }
            let rms = (e2 / n).sqrt();
            let sigma = s_sum / n;
            // λ from ≈ 300 samples is known to ≈ 8 % (σ to 4 %), and the RMS of 6 000
            // samples correlated over ≈ 1/ω_b ≈ 0.1 s (≈ 600 independent ones) to 3 %:
            // the ratio is within ±25 % with a wide margin, against ×2 or ×½ without λ.
            assert!(
                (0.8..=1.25).contains(&(sigma / rms)),
                "configured {configured}, actual {actual}: σ {sigma} against the error's RMS {rms} (λ {})",
                o.noise_scale()
            );
        }
    }

    #[test]
    fn a_dropout_is_not_evidence_of_colour_and_reseeds_the_height() {
        // 1 s without samples and a wrong acceleration input, then a sample that disagrees
        // with the extrapolation by 0.75 m: it sets the height at once (re-seeded, since no
        // sample has been accepted for longer than the reseed time, or accepted by a
        // covariance that grew over the gap: within 1 mm either way), and the gain is
        // unchanged.
        let mut o = RelativeObserver::new(cfg()).unwrap();
        let dt = 0.01;
        for _ in 0..500 {
            o.step(dt, 0.0, Some(2.0)).unwrap();
        }
        let gain = o.jerk_gain();
        for _ in 0..100 {
            o.step(dt, 0.5, None).unwrap();
        }
        assert!(o.step(dt, 0.0, Some(1.0)).unwrap());
        let s = o.state().unwrap();
        assert!((s.y - 1.0).abs() < 1e-3, "{}", s.y);
        assert_eq!(o.jerk_gain(), gain);
    }

    /// Range bursts over a calm deck (0.05 m at 0.1 Hz, a jerk of 0.012 m/s³, far inside
    /// q_j = 0.5), with a sensor quieter than configured (5 mm against 10 mm) and 45 ms old:
    /// a burst of 0.17 s every 4 s. Each return is a transient of same-signed innovations,
    /// but the deck's jerk is as modelled: the gain must stay near 1 (below 2: white
    /// innovations relax it to 1 within T_k; without the gap rule it reaches 11 here and
    /// 10–75 in the closed loop) and, away from the bursts, σ(ẏ) at its k = 1 value: below
    /// 0.06 (the steady-state Riccati solution of this filter gives 0.05 m/s).
    #[test]
    fn bursts_over_a_calm_deck_are_not_colour() {
        let mut o = RelativeObserver::new(RelativeObserverConfig {
            deck_jerk: 0.5,
            range_sigma: 0.01,
            latency: 0.045,
            ..cfg()
        })
        .unwrap();
        let mut noise = Noise(3);
        let (a, w) = (0.05, 2.0 * core::f64::consts::PI * 0.1);
        let dt = 0.01;
        let mut worst_gain: f64 = 0.0;
        let mut worst_sigma: f64 = 0.0;
        for k in 0..6000 {
            let t = k as f64 * dt;
            let in_burst = (t % 4.0) > 2.0 && (t % 4.0) < 2.17;
            let y = (!in_burst).then(|| 2.0 - a * (w * (t - 0.045)).sin() + 0.005 * noise.normal());
            o.step(dt, 0.0, y).unwrap();
            if t > 10.0 {
                worst_gain = worst_gain.max(o.jerk_gain());
                // Right after a burst ẏ really is less known (P grew over it); 1.3 s later
                // (T_D past T_w) the filter is back at its steady state.
                if !(2.0..3.5).contains(&(t % 4.0)) {
                    worst_sigma = worst_sigma.max(o.state().unwrap().sigma_y_dot);
                }
            }
        }
        assert!(worst_gain < 2.0, "gain {worst_gain}");
        assert!(worst_sigma < 0.06, "σ(ẏ) {worst_sigma}");
    }

    #[test]
    fn bad_input_changes_nothing() {
        let mut o = RelativeObserver::new(cfg()).unwrap();
        o.step(0.01, 0.0, Some(1.0)).unwrap();
        let before = o;
        assert!(o.step(0.0, 0.0, Some(1.0)).is_err());
        assert!(o.step(0.01, f64::NAN, Some(1.0)).is_err());
        assert!(o.step(0.01, 0.0, Some(f64::INFINITY)).is_err());
        assert_eq!(o, before);
    }

    #[test]
    fn reseeds_after_a_persistent_jump() {
        let mut o = RelativeObserver::new(cfg()).unwrap();
        for _ in 0..100 {
            o.step(0.01, 0.0, Some(1.0)).unwrap();
        }
        // A step of 0.5 m (a new surface under the sensor): rejected, then believed.
        let mut accepted = false;
        for _ in 0..40 {
            accepted = o.step(0.01, 0.0, Some(1.5)).unwrap();
        }
        assert!(accepted);
        assert!((o.state().unwrap().y - 1.5).abs() < 0.01);
    }

    #[test]
    fn rejects_a_bad_config() {
        let mut c = cfg();
        c.deck_jerk = 0.0;
        assert_eq!(RelativeObserver::new(c).unwrap_err().field, "deck_jerk");
        let mut c = cfg();
        c.latency = 0.2;
        assert!(RelativeObserver::new(c).is_err());
    }
}
