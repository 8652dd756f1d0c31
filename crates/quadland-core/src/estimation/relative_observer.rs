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
//! **Gate.** A sample whose normalised innovation exceeds `gate` is rejected; when samples
//! have been rejected for longer than [`RELATIVE_OBSERVER_RESEED`] in a row, the filter is
//! re-seeded on the measurement (the state it would otherwise keep is the one that does not
//! match the sensor). Fixed size, no heap, no panics; bad input changes nothing.

use crate::error::{
    ConfigError, InputError, check_dt, check_input, check_non_negative, check_positive,
};
use crate::scalar::{Real, lit};
use nalgebra::{SMatrix, SVector};

/// How long samples may be rejected in a row before the observer re-seeds on them, s.
pub const RELATIVE_OBSERVER_RESEED: f64 = 0.2;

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
}

/// Three-state Kalman filter on (y, ẏ, a_d) (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeObserver<T: Real> {
    config: RelativeObserverConfig<T>,
    x: SVector<T, 3>,
    p: SMatrix<T, 3, 3>,
    initialized: bool,
    /// Time samples have been rejected in a row, s.
    rejected_for: T,
    /// The last acceleration input, m/s² (the latency model's known part).
    last_accel: T,
}

impl<T: Real> RelativeObserver<T> {
    /// An observer with no state yet; the first relative distance seeds it.
    pub fn new(config: RelativeObserverConfig<T>) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            x: SVector::zeros(),
            p: SMatrix::identity(),
            initialized: false,
            rejected_for: T::zero(),
            last_accel: T::zero(),
        })
    }

    /// `true` once a relative distance has seeded the state.
    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// Forgets the state (the next sample seeds it).
    pub fn reset(&mut self) {
        self.initialized = false;
        self.rejected_for = T::zero();
    }

    /// The relative state now (`None` before the first sample).
    pub fn state(&self) -> Option<RelativeState<T>> {
        if !self.initialized {
            return None;
        }
        let sd = |v: T| v.max(T::zero()).sqrt();
        Some(RelativeState {
            y: self.x.x,
            y_dot: self.x.y,
            deck_accel: self.x.z,
            sigma_y: sd(self.p.m11),
            sigma_y_dot: sd(self.p.m22),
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
        let before = *self;
        let accepted = self.step_unchecked(dt, accel, y);
        if !(self.x.iter().all(|v| v.is_finite()) && self.p.iter().all(|v| v.is_finite())) {
            // Only an overflow of absurd (validated-finite) inputs gets here: keep the
            // state it would have corrupted.
            *self = before;
            return Err(InputError::NonFinite {
                name: "relative observer state",
            });
        }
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
        self.predict(dt, accel);
        let Some(y) = y else {
            return false;
        };
        let c = &self.config;
        let tau = c.latency;
        let half: T = lit(0.5);
        let h = SVector::<T, 3>::new(T::one(), -tau, -half * tau * tau);
        let y_pred = h.dot(&self.x) + half * tau * tau * accel;
        let r = c.range_sigma * c.range_sigma;
        let ph = self.p * h;
        let s = h.dot(&ph) + r;
        // S > 0 always (R > 0, P ⪰ 0); a NaN S fails `is_finite` and is refused too.
        if !s.is_finite() || s <= T::zero() {
            return false;
        }
        let innovation = y - y_pred;
        let nis = innovation * innovation / s;
        if c.gate.is_some_and(|g| nis > g) {
            self.rejected_for += dt;
            if self.rejected_for > lit(RELATIVE_OBSERVER_RESEED) {
                // The sensor has disagreed for too long: believe it.
                let v = self.x.y;
                self.seed(y);
                self.x.y = v;
            }
            return false;
        }
        self.rejected_for = T::zero();
        let k = ph / s;
        self.x += k * innovation;
        // Joseph form: P stays symmetric positive semi-definite in f32 too.
        let i_kh = SMatrix::<T, 3, 3>::identity() - k * h.transpose();
        self.p = i_kh * self.p * i_kh.transpose() + k * k.transpose() * r;
        true
    }

    /// State and covariance from one sample: y measured, ẏ and a_d unknown (σ 1 m/s and
    /// 5 m/s², a deck at the edge of any envelope).
    fn seed(&mut self, y: T) {
        let r = self.config.range_sigma;
        self.x = SVector::<T, 3>::new(y, T::zero(), T::zero());
        self.p =
            SMatrix::<T, 3, 3>::from_diagonal(&SVector::<T, 3>::new(r * r, T::one(), lit(25.0)));
        self.initialized = true;
        self.rejected_for = T::zero();
    }

    fn predict(&mut self, dt: T, accel: T) {
        let half: T = lit(0.5);
        let dt2 = dt * dt;
        let dt3 = dt2 * dt;
        let f = SMatrix::<T, 3, 3>::new(
            T::one(),
            dt,
            -half * dt2,
            T::zero(),
            T::one(),
            -dt,
            T::zero(),
            T::zero(),
            T::one(),
        );
        let b = SVector::<T, 3>::new(half * dt2, dt, T::zero());
        let qj = self.config.deck_jerk * self.config.deck_jerk;
        let qa = self.config.accel * self.config.accel;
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
        self.x = f * self.x + b * accel;
        self.p = f * self.p * f.transpose() + q;
        // Keep P exactly symmetric (rounding in f32).
        self.p = (self.p + self.p.transpose()) * half;
    }

    /// Sets the deck-jerk density q_j (> 0 and finite; otherwise nothing changes and
    /// `false` is returned): the caller may follow the deck it estimates.
    pub fn set_deck_jerk(&mut self, q_j: T) -> bool {
        if q_j.is_finite() && q_j > T::zero() {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> RelativeObserverConfig<f64> {
        RelativeObserverConfig {
            deck_jerk: 1.0,
            accel: 0.01,
            range_sigma: 0.005,
            latency: 0.0,
            gate: Some(25.0),
        }
    }

    #[test]
    fn tracks_a_sinusoidal_deck_with_a_biased_accelerometer() {
        // A hovering vehicle (a = 0 + bias 0.2) over a 0.5 m, 0.2 Hz deck, noiseless range:
        // ẏ converges to −ż_d; the bias goes into a_d. After 20 s the velocity error is
        // the filter's lag of the deck's jerk, A·ω³ = 0.98 m/s³, through its gains: a few
        // mm/s (the tolerance is σ_ẏ, which bounds it with margin).
        let mut o = RelativeObserver::new(cfg()).unwrap();
        let (a, w) = (0.5, 2.0 * core::f64::consts::PI * 0.2);
        let dt = 0.01;
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            let t = k as f64 * dt;
            let y = 2.0 - a * (w * t).sin();
            o.step(dt, 0.2, Some(y)).unwrap();
            if t > 20.0 {
                let s = o.state().unwrap();
                worst = worst.max((s.y_dot + a * w * (w * t).cos()).abs());
                assert!(s.sigma_y_dot < 0.05);
            }
        }
        assert!(worst < 0.05, "worst velocity error {worst}");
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
