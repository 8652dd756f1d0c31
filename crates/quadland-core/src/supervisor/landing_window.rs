//! The trigger's look-ahead: "may a landing planned now start?"
//!
//! The one-step consistency tests of the trigger (NIS, σ of x3..x5, the ẑ band of §VI-D)
//! check the filter at the present instant, but the generator of §IV uses the platform
//! prediction **over the whole landing** (eqs. 16, 17 evaluate ẑ_d(t + τ) up to the
//! touchdown, 2–3 s ahead). A filter locked on a wrong frequency passes the one-step tests
//! and plans a landing on a deck that is not there. [`LandingWindow`] checks what the
//! landing needs:
//!
//! **(a) k-step-ahead prediction residuals.** Every `sample_period` Δ it stores the platform
//! state predicted from the current estimate (x3, x4, x5 of eq. 18, rotated by
//! [`PlatformState::advanced`], the prediction the generator uses) in a fixed ring. When a
//! stored prediction is `horizon` H old it is compared with the deck height observed then
//! (the estimate then available, or the measured relative distance corrected by the
//! vehicle's estimate, see [`DeckObservation`]). With the prediction advanced exactly to
//! the observation instant (age τ ≥ H),
//!
//! r = ẑ_d(t_i + τ | t_i) − z_d,obs,  σ_r² = σ_pred²(τ) + σ_obs² + σ_tol²,
//!
//! where σ_pred² = σ_A²·sin²ψ + A²·cos²ψ·(σ_φ² + τ²·σ_ω²), ψ = ωt_i + φ + ω·τ, is the
//! first-order variance of A·sin ψ from the amplitude, phase and frequency σ of the
//! estimate at t_i (treated as independent: the estimate carries no cross-covariances),
//! and σ_tol ([`LandingWindowConfig::tolerated_error`]) is the prediction error the
//! landing tolerates. The statistic is the mean normalised squared residual over the last
//! N = `window` matured predictions,
//!
//! ε̄ = (1/N)·Σ r_i²/σ_r,i²,
//!
//! which for consistent, Gaussian and independent residuals is χ²(N)/N. The check passes
//! only with a full window and ε̄ ≤ χ²_N(1 − α)/N, α = `false_refusal_probability` (the
//! quantile by Wilson–Hilferty, see [`chi_square_quantile`]). Predictions made Δ apart
//! overlap in time, so consecutive residuals are positively correlated and the effective
//! number of degrees of freedom is below N: the spread of ε̄ under a correct model is
//! larger than χ²(N)/N's and the false-refusal rate is above α (a refusal then waits for
//! the next window: it costs time, never safety). A model error shows as |r| growing with
//! the horizon: a 20 % frequency error gives a phase error of 0.2·ω·H, over a radian at
//! 0.3 Hz and H = 3 s.
//!
//! **(b) A minimum observation time** since the estimator (re)started:
//! max(`min_observation`, `min_periods`·2π/|ω̂|), so the residuals have sampled a whole
//! deck cycle.
//!
//! **(c) The predicted deck motion over the planned landing** (from now to the planned
//! touchdown) inside the vehicle's envelope: max |ż̂_d| ≤ `max_speed_fraction`·v_max and
//! max |z̈̂_d| ≤ `max_accel_fraction`·a_max (exact maxima of the sinusoid over the interval,
//! eq. 19), and the quiescent-window preference: the predicted deck speed at the planned
//! touchdown |ż̂_d(t + t_f)| ≤ `quiescent_speed`, so the landing waits for a calm moment.
//!
//! Each refusal is a typed [`WindowRefusal`]. Fixed-size, heap-free, no panics; bad input
//! returns an error and changes nothing.
//!
//! ## How the Lander calls it
//! - [`LandingWindow::reset`] when the estimator (re)starts (the old predictions belong to
//!   another filter);
//! - [`LandingWindow::update`] every control step while the estimator runs, with the step
//!   `dt`, the current [`DeckPrediction`] (from the estimate, `DeckPrediction::from`) and
//!   this step's [`DeckObservation`] if there is one (`None` during a range dropout);
//! - [`LandingWindow::assess`] when the other trigger conditions hold, with the current
//!   platform estimate, the generator's limits and the planned landing duration (the
//!   generator's plan from the candidate start, [`crate::reference::plan_landing`] or
//!   `TrajectoryGenerator::plan_from`); start the landing only if the verdict
//!   [`allows`](WindowVerdict::allows) it, else report [`WindowVerdict::refusal`].

use crate::error::{ConfigError, InputError, check_dt, check_input};
use crate::estimation::{MotionEstimate, PlatformState};
use crate::reference::GeneratorConfig;
use crate::scalar::{Real, lit};
use core::fmt;

/// Most predictions in flight: `horizon / sample_period` must stay below this (with room
/// for one late maturity).
pub const LANDING_WINDOW_PREDICTIONS: usize = 32;
/// Longest residual window.
pub const LANDING_WINDOW_RESIDUALS: usize = 32;

/// Settings of the look-ahead check. Defaults in [`LandingWindowConfig::default`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LandingWindowConfig<T> {
    /// Δ, s, > 0: a prediction is stored every Δ. Default 0.1 s: 40 predictions per period
    /// of a 4 s deck, 30 in flight at the default horizon.
    pub sample_period: T,
    /// H, s, > 0 and ≤ (capacity − 2)·Δ: how far ahead each prediction reaches. Default
    /// 3 s: the landings from 3 m last 2.3–2.5 s and the generator uses the deck
    /// prediction over all of it.
    pub horizon: T,
    /// N, 1 ≤ N ≤ [`LANDING_WINDOW_RESIDUALS`]: matured predictions in the statistic. Default 20
    /// (2 s of maturities at Δ = 0.1 s).
    pub window: usize,
    /// α ∈ (0, 0.5): the χ² tail of the threshold, χ²_N(1 − α)/N. Default 0.01.
    pub false_refusal_probability: T,
    /// σ_tol, m, > 0: the deck prediction error at the horizon the landing tolerates,
    /// added in quadrature to the predicted and observation σ. Default 0.01 m: below the
    /// 15 mm flare height the Lander closes at constant speed.
    pub tolerated_error: T,
    /// Minimum time since the estimator (re)started, s, ≥ 0. Default 5 s (H plus 2 s of
    /// maturities: the first full window).
    pub min_observation: T,
    /// Minimum observation in deck periods 2π/|ω̂|, ≥ 0. Default 1: the residuals have seen
    /// every phase of the motion.
    pub min_periods: T,
    /// Largest predicted |ż_d| over the planned landing, as a fraction of v_max, in (0, 1].
    /// Default 0.5 (the envelope: deck speed ≤ ½ v_max leaves the reference half its speed
    /// range to close in).
    pub max_speed_fraction: T,
    /// Largest predicted |z̈_d| over the planned landing, as a fraction of a_max, in (0, 1].
    /// Default 0.5 (the envelope: deck acceleration ≤ ½ a_max; the generator itself needs
    /// a_max > `accel_margin`·A·ω²).
    pub max_accel_fraction: T,
    /// Largest predicted |ż_d| at the planned touchdown, m/s, > 0. Default 0.15 m/s: the
    /// soft-contact bound, so even a touchdown that lost the deck's speed would be soft.
    pub quiescent_speed: T,
}

impl<T: Real> Default for LandingWindowConfig<T> {
    fn default() -> Self {
        Self {
            sample_period: lit(0.1),
            horizon: lit(3.0),
            window: 20,
            false_refusal_probability: lit(0.01),
            tolerated_error: lit(0.01),
            min_observation: lit(5.0),
            min_periods: T::one(),
            max_speed_fraction: lit(0.5),
            max_accel_fraction: lit(0.5),
            quiescent_speed: lit(0.15),
        }
    }
}

fn in_open_closed<T: Real>(
    field: &'static str,
    value: T,
    hi: T,
    bound: &'static str,
) -> Result<(), ConfigError> {
    if crate::error::finite_above(value, T::zero()) && value <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(field, value, bound))
    }
}

impl<T: Real> LandingWindowConfig<T> {
    /// Checks every field against the bound in its doc; the error names the field.
    /// (Inlined with the `small-code` feature: its caller in a firmware, `Lander::new_in`, checks a constant
    /// configuration, and these checks then fold away; out of line, as tables, they cost
    /// 600 B more.)
    #[cfg_attr(feature = "small-code", inline(always))]
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::error::check_positive("sample_period", self.sample_period)?;
        crate::error::check_positive("horizon", self.horizon)?;
        let most: T = T::from_count(LANDING_WINDOW_PREDICTIONS - 2);
        if self.horizon > most * self.sample_period {
            return Err(ConfigError::new(
                "horizon",
                self.horizon,
                "<= 30 * sample_period (prediction ring capacity)",
            ));
        }
        if self.window == 0 || self.window > LANDING_WINDOW_RESIDUALS {
            return Err(ConfigError::new(
                "window",
                T::from_count(self.window),
                "within 1..=32",
            ));
        }
        let a = self.false_refusal_probability;
        if !(a > T::zero() && a < lit(0.5)) {
            return Err(ConfigError::new(
                "false_refusal_probability",
                a,
                "finite and within (0, 0.5)",
            ));
        }
        crate::error::check_positive("tolerated_error", self.tolerated_error)?;
        crate::error::check_non_negative("min_observation", self.min_observation)?;
        crate::error::check_non_negative("min_periods", self.min_periods)?;
        in_open_closed(
            "max_speed_fraction",
            self.max_speed_fraction,
            T::one(),
            "finite and within (0, 1]",
        )?;
        in_open_closed(
            "max_accel_fraction",
            self.max_accel_fraction,
            T::one(),
            "finite and within (0, 1]",
        )?;
        crate::error::check_positive("quiescent_speed", self.quiescent_speed)
    }
}

/// The platform prediction of one instant with its first-order uncertainty (from a
/// [`MotionEstimate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DeckPrediction<T> {
    /// x3, x4, x5 (eq. 18).
    pub platform: PlatformState<T>,
    /// σ of the amplitude, m.
    pub sigma_amplitude: T,
    /// σ of the phase, rad.
    pub sigma_phase: T,
    /// σ of ω, rad/s.
    pub sigma_omega: T,
}

impl<T: Real> From<&MotionEstimate<T>> for DeckPrediction<T> {
    fn from(e: &MotionEstimate<T>) -> Self {
        Self {
            platform: e.platform,
            sigma_amplitude: e.sigma_amplitude,
            sigma_phase: e.sigma_phase,
            sigma_omega: e.sigma_omega,
        }
    }
}

/// The deck height observed at the current step, with its σ.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DeckObservation<T> {
    /// z_d, m.
    pub zd: T,
    /// σ of `zd`, m, ≥ 0.
    pub sigma: T,
}

impl<T: Real> DeckObservation<T> {
    /// The estimate's own deck height ẑ_d with σ(x3).
    pub fn from_estimate(e: &MotionEstimate<T>) -> Self {
        Self {
            zd: e.zd,
            sigma: e.sigma_zd,
        }
    }

    /// The measured relative distance y = z − z_d corrected by the vehicle's estimate:
    /// z_d = ẑ − y, σ² = σ_z² + σ_y² (`sigma_y`: the range sensor's σ, m).
    pub fn from_measurement(e: &MotionEstimate<T>, y: T, sigma_y: T) -> Self {
        Self {
            zd: e.z - y,
            sigma: (e.sigma_z * e.sigma_z + sigma_y * sigma_y).sqrt(),
        }
    }
}

/// Why a landing planned now may not start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum WindowRefusal {
    /// (b) Not observed for the minimum time (or the minimum number of deck periods) yet.
    ObservingTooShort,
    /// (a) Fewer than `window` predictions have matured and been compared.
    PredictionWindowNotFull,
    /// (a) The horizon-ahead residuals are larger than the stated uncertainty allows
    /// (ε̄ above the χ² threshold): the deck model does not predict the deck.
    PredictionInconsistent,
    /// (c) The predicted deck speed over the planned landing exceeds its share of v_max.
    DeckTooFast,
    /// (c) The predicted deck acceleration over the planned landing exceeds its share of
    /// a_max.
    DeckAccelerationTooHigh,
    /// (c) The deck is predicted to move faster than `quiescent_speed` at the planned
    /// touchdown: wait for a calmer moment.
    DeckNotQuiescent,
}

impl WindowRefusal {
    /// A short description for logs and the Lander's report.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::ObservingTooShort => "deck observed for too short a time",
            Self::PredictionWindowNotFull => "too few horizon-ahead predictions checked yet",
            Self::PredictionInconsistent => "horizon-ahead deck predictions inconsistent",
            Self::DeckTooFast => "predicted deck speed over the landing too high",
            Self::DeckAccelerationTooHigh => {
                "predicted deck acceleration over the landing too high"
            }
            Self::DeckNotQuiescent => "deck predicted to move fast at touchdown",
        }
    }
}

impl fmt::Display for WindowRefusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Bad input to [`LandingWindow::update`] or [`LandingWindow::assess`]. Nothing changes.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum LandingWindowError {
    /// `dt` not finite and > 0, or a NaN/Inf input.
    Input(InputError),
    /// A σ or the planned landing duration is negative.
    Negative {
        /// Which input, e.g. `"planned_duration"`.
        name: &'static str,
    },
    /// The generator limits are invalid.
    Limits(ConfigError),
}

impl fmt::Display for LandingWindowError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input(e) => write!(f, "landing window input: {e}"),
            Self::Negative { name } => write!(f, "`{name}` must be >= 0"),
            Self::Limits(e) => write!(f, "generator limits: {e}"),
        }
    }
}

impl core::error::Error for LandingWindowError {}

impl From<InputError> for LandingWindowError {
    fn from(e: InputError) -> Self {
        Self::Input(e)
    }
}

/// The answer of [`LandingWindow::assess`], with the numbers behind it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WindowVerdict<T> {
    /// The first failed check (in the order b, a, c), or `None`: the landing may start.
    pub refusal: Option<WindowRefusal>,
    /// Time observed since the last reset, s.
    pub observed: T,
    /// The observation time required now, s (check b).
    pub required_observation: T,
    /// Residuals in the window (≤ `window`).
    pub residuals: usize,
    /// ε̄ over the window, when it holds at least one residual.
    pub statistic: Option<T>,
    /// χ²_N(1 − α)/N.
    pub threshold: T,
    /// Largest predicted |ż_d| over the planned landing, m/s.
    pub max_deck_speed: T,
    /// Largest predicted |z̈_d| over the planned landing, m/s².
    pub max_deck_accel: T,
    /// Predicted |ż_d| at the planned touchdown, m/s.
    pub touchdown_deck_speed: T,
}

impl<T> WindowVerdict<T> {
    /// `true` when every check passed.
    pub fn allows(&self) -> bool {
        self.refusal.is_none()
    }
}

/// One stored prediction: the estimate's platform state at `t` with its σ.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot<T> {
    t: T,
    deck: DeckPrediction<T>,
}

impl<T: Real> Slot<T> {
    fn empty() -> Self {
        Self {
            t: T::zero(),
            deck: DeckPrediction {
                platform: PlatformState::stationary(),
                sigma_amplitude: T::zero(),
                sigma_phase: T::zero(),
                sigma_omega: T::zero(),
            },
        }
    }
}

/// The look-ahead check (see the module docs). Fixed size: [`LANDING_WINDOW_PREDICTIONS`]
/// predictions and [`LANDING_WINDOW_RESIDUALS`] residuals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandingWindow<T> {
    config: LandingWindowConfig<T>,
    threshold: T,
    /// Time since reset, s.
    now: T,
    /// When the next prediction is due to be stored.
    next_sample: T,
    /// A FIFO ring: `len` slots from `head` are valid.
    pending: [Slot<T>; LANDING_WINDOW_PREDICTIONS],
    /// Index of the oldest pending prediction.
    head: usize,
    /// Number of pending predictions.
    len: usize,
    residuals: [T; LANDING_WINDOW_RESIDUALS],
    /// Next residual slot (mod `window`).
    res_pos: usize,
    /// Residuals stored so far (saturates at `window`).
    res_count: usize,
}

/// The (1 − α) quantile of χ²(k) by Wilson–Hilferty,
/// k·(1 − 2/(9k) + z·√(2/(9k)))³ with z the standard normal (1 − α) quantile
/// (Abramowitz & Stegun 26.2.23, |error| < 4.5·10⁻⁴). Relative error below 1 % for k ≥ 5
/// at α ≥ 0.001. `alpha` in (0, 0.5).
pub fn chi_square_quantile<T: Real>(k: usize, alpha: T) -> T {
    let t = (lit::<T>(-2.0) * alpha.ln()).sqrt();
    let num = lit::<T>(2.515517) + t * (lit::<T>(0.802853) + t * lit::<T>(0.010328));
    let den = T::one() + t * (lit::<T>(1.432788) + t * (lit::<T>(0.189269) + t * lit(0.001308)));
    let z = t - num / den;
    let kf = T::from_count(k);
    let h = lit::<T>(2.0) / (lit::<T>(9.0) * kf);
    let base = T::one() - h + z * h.sqrt();
    kf * base * base * base
}

/// max |cos ψ| over ψ ∈ [ψ0, ψ0 + span] (span ≥ 0).
fn max_abs_cos<T: Real>(psi0: T, span: T) -> T {
    let pi = T::pi();
    if span >= pi {
        return T::one();
    }
    // A multiple of π inside the interval is a peak of |cos|.
    let k = (psi0 / pi).ceil();
    if k * pi <= psi0 + span {
        return T::one();
    }
    let (a, b) = (psi0.cosine().abs(), (psi0 + span).cosine().abs());
    if a > b { a } else { b }
}

impl<T: Real> LandingWindow<T> {
    /// A check with validated `config`, empty until the first [`Self::update`].
    pub fn new(config: LandingWindowConfig<T>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self::new_unchecked(config))
    }

    /// [`Self::new`] with `config` already validated.
    #[inline(always)]
    pub(crate) fn new_unchecked(config: LandingWindowConfig<T>) -> Self {
        let n = config.window;
        let threshold = chi_square_quantile(n, config.false_refusal_probability) / T::from_count(n);
        Self::empty(config, threshold)
    }

    #[inline(always)]
    fn empty(config: LandingWindowConfig<T>, threshold: T) -> Self {
        Self {
            config,
            threshold,
            now: T::zero(),
            next_sample: T::zero(),
            pending: [Slot::empty(); LANDING_WINDOW_PREDICTIONS],
            head: 0,
            len: 0,
            residuals: [T::zero(); LANDING_WINDOW_RESIDUALS],
            res_pos: 0,
            res_count: 0,
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &LandingWindowConfig<T> {
        &self.config
    }

    /// Forgets every prediction and residual and restarts the observation clock (call it
    /// when the estimator (re)starts).
    pub fn reset(&mut self) {
        *self = Self::empty(self.config, self.threshold);
    }

    /// Time observed since the last reset, s.
    pub fn observed(&self) -> T {
        self.now
    }

    /// χ²_N(1 − α)/N, the threshold of ε̄.
    pub fn threshold(&self) -> T {
        self.threshold
    }

    /// Residuals in the window (≤ `window`).
    pub fn residual_count(&self) -> usize {
        self.res_count
    }

    /// Predictions stored and not yet compared.
    pub fn pending(&self) -> usize {
        self.len
    }

    /// ε̄ over the residuals in the window, `None` before the first.
    pub fn statistic(&self) -> Option<T> {
        if self.res_count == 0 {
            return None;
        }
        let sum = self
            .residuals
            .iter()
            .take(self.res_count)
            .fold(T::zero(), |acc, &v| acc + v);
        Some(sum / T::from_count(self.res_count))
    }

    /// Advances the clock by `dt`; compares every prediction at least `horizon` old with
    /// `observed` (when there is an observation this step; otherwise they wait), then stores
    /// the prediction from `deck` if one is due. On an error (dt not finite and > 0, a NaN/Inf
    /// input, a negative σ) nothing changes.
    pub fn update(
        &mut self,
        dt: T,
        deck: &DeckPrediction<T>,
        observed: Option<&DeckObservation<T>>,
    ) -> Result<(), LandingWindowError> {
        check_dt(dt)?;
        check_input("deck.platform.s", deck.platform.s)?;
        check_input("deck.platform.c", deck.platform.c)?;
        check_input("deck.platform.omega", deck.platform.omega)?;
        check_sigma("deck.sigma_amplitude", deck.sigma_amplitude)?;
        check_sigma("deck.sigma_phase", deck.sigma_phase)?;
        check_sigma("deck.sigma_omega", deck.sigma_omega)?;
        if let Some(o) = observed {
            check_input("observed.zd", o.zd)?;
            check_sigma("observed.sigma", o.sigma)?;
        }
        let now = self.now + dt;
        if !now.is_finite() {
            return Err(InputError::NonFinite {
                name: "elapsed time",
            }
            .into());
        }
        self.now = now;
        if let Some(o) = observed {
            self.mature(o);
        }
        if self.now >= self.next_sample {
            self.push(Slot {
                t: self.now,
                deck: *deck,
            });
            self.next_sample += self.config.sample_period;
            if self.next_sample <= self.now {
                // A step longer than Δ: one prediction per step, the next a Δ later.
                self.next_sample = self.now + self.config.sample_period;
            }
        }
        Ok(())
    }

    /// Compares every pending prediction at least `horizon` old with `o`.
    fn mature(&mut self, o: &DeckObservation<T>) {
        let tol2 = self.config.tolerated_error * self.config.tolerated_error;
        for _ in 0..LANDING_WINDOW_PREDICTIONS {
            if self.len == 0 {
                return;
            }
            let Some(&slot) = self.pending.get(self.head) else {
                return;
            };
            let tau = self.now - slot.t;
            if tau < self.config.horizon {
                return;
            }
            let p = slot.deck.platform;
            let predicted = p.advanced(tau);
            let a = p.amplitude();
            let psi = predicted.phase();
            let (sn, cs) = psi.sincos();
            let d = &slot.deck;
            let var_pred = d.sigma_amplitude * d.sigma_amplitude * sn * sn
                + a * a
                    * cs
                    * cs
                    * (d.sigma_phase * d.sigma_phase + tau * tau * d.sigma_omega * d.sigma_omega);
            let r = predicted.zd() - o.zd;
            let nu = r * r / (var_pred + o.sigma * o.sigma + tol2);
            self.push_residual(if nu.is_finite() {
                nu
            } else {
                // Overflow of a huge residual: as inconsistent as it gets, kept finite.
                T::max_value().unwrap_or(lit(1e30))
            });
            self.head = (self.head + 1) % LANDING_WINDOW_PREDICTIONS;
            self.len -= 1;
        }
    }

    fn push(&mut self, slot: Slot<T>) {
        if self.len >= LANDING_WINDOW_PREDICTIONS {
            // Full (predictions waiting through a long dropout): drop the oldest.
            self.head = (self.head + 1) % LANDING_WINDOW_PREDICTIONS;
            self.len -= 1;
        }
        let tail = (self.head + self.len) % LANDING_WINDOW_PREDICTIONS;
        if let Some(s) = self.pending.get_mut(tail) {
            *s = slot;
            self.len += 1;
        }
    }

    fn push_residual(&mut self, nu: T) {
        let n = self.config.window;
        if let Some(r) = self.residuals.get_mut(self.res_pos) {
            *r = nu;
        }
        // A wrap without `%`: no division whose divisor the compiler must prove non-zero
        // (the firmware's link-time no-panic proof).
        self.res_pos = if self.res_pos + 1 >= n {
            0
        } else {
            self.res_pos + 1
        };
        if self.res_count < n {
            self.res_count += 1;
        }
    }

    /// May a landing planned now start? `deck` is the current platform estimate, `limits`
    /// the generator's (v_max, a_max of criterion 3), `planned_duration` the planned time
    /// from now to touchdown, s ([`crate::reference::Plan::touchdown`]). Checks (b), (a),
    /// (c) of the module docs in that order; the verdict names the first that fails.
    pub fn assess(
        &self,
        deck: &PlatformState<T>,
        limits: &GeneratorConfig<T>,
        planned_duration: T,
    ) -> Result<WindowVerdict<T>, LandingWindowError> {
        check_input("deck.s", deck.s)?;
        check_input("deck.c", deck.c)?;
        check_input("deck.omega", deck.omega)?;
        check_input("planned_duration", planned_duration)?;
        if planned_duration < T::zero() {
            return Err(LandingWindowError::Negative {
                name: "planned_duration",
            });
        }
        limits.validate().map_err(LandingWindowError::Limits)?;
        let c = &self.config;
        let w = deck.omega.abs();
        let period_time = if w > T::zero() {
            c.min_periods * T::two_pi() / w
        } else {
            T::zero()
        };
        let required = if period_time > c.min_observation {
            period_time
        } else {
            c.min_observation
        };
        // (c): ż_d = A·ω·cos ψ, z̈_d = −A·ω²·sin ψ over ψ ∈ [ψ0, ψ0 + ω·t_f] (eq. 19).
        let a = deck.amplitude();
        let psi0 = deck.phase();
        let (psi_start, span) = if deck.omega >= T::zero() {
            (psi0, deck.omega * planned_duration)
        } else {
            (
                psi0 + deck.omega * planned_duration,
                -deck.omega * planned_duration,
            )
        };
        let max_deck_speed = a * w * max_abs_cos(psi_start, span);
        let max_deck_accel = a * w * w * max_abs_cos(psi_start - lit::<T>(0.5) * T::pi(), span);
        let touchdown_deck_speed = deck.motion_at(planned_duration).zd_dot.abs();
        let statistic = self.statistic();
        let refusal = if self.now < required {
            Some(WindowRefusal::ObservingTooShort)
        } else if self.res_count < c.window {
            Some(WindowRefusal::PredictionWindowNotFull)
        } else if !statistic.is_some_and(|s| s <= self.threshold) {
            Some(WindowRefusal::PredictionInconsistent)
        } else if max_deck_speed > c.max_speed_fraction * limits.v_max {
            Some(WindowRefusal::DeckTooFast)
        } else if max_deck_accel > c.max_accel_fraction * limits.a_max {
            Some(WindowRefusal::DeckAccelerationTooHigh)
        } else if touchdown_deck_speed > c.quiescent_speed {
            Some(WindowRefusal::DeckNotQuiescent)
        } else {
            None
        };
        Ok(WindowVerdict {
            refusal,
            observed: self.now,
            required_observation: required,
            residuals: self.res_count,
            statistic,
            threshold: self.threshold,
            max_deck_speed,
            max_deck_accel,
            touchdown_deck_speed,
        })
    }
}

/// A σ must be finite and ≥ 0.
fn check_sigma<T: Real>(name: &'static str, sigma: T) -> Result<(), LandingWindowError> {
    check_input(name, sigma)?;
    if sigma >= T::zero() {
        Ok(())
    } else {
        Err(LandingWindowError::Negative { name })
    }
}
