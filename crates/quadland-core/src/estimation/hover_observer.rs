//! A low-bandwidth height observer: what the hover and the go-around fly on.
//!
//! The UKF (§V) converges only from a close initial state, so the supervisor first hovers
//! while it collects a window of data for [`crate::estimation::HoverInitializer`]. To hold
//! height during that window it needs ẑ, ẑ̇ without knowing the platform: this
//! **third-order complementary filter** integrates the accelerometer, estimates its bias b
//! and corrects with the relative distance y at a bandwidth ω_c well below the platform's
//! frequency:
//!
//! ```text
//! e = y − ẑ;   ẑ' = ẑ̇ + l1·e;   ẑ̇' = a − b̂ + l2·e;   b̂' = −l3·e
//! ```
//!
//! with the third-order Butterworth gains l1 = 2ω_c, l2 = 2ω_c², l3 = ω_c³ (error
//! polynomial s³ + 2ω_c s² + 2ω_c² s + ω_c³ = (s + ω_c)(s² + ω_c s + ω_c²)).
//!
//! **Rate invariance.** The filter is a linear time-invariant system in (ẑ, ẑ̇, b̂) driven
//! by (a, y); each step applies its **exact** zero-order-hold discretisation over the actual
//! dt (the matrix exponential of the augmented system, computed by scaling and squaring
//! and cached per dt). So the gains do not depend on dt, and for constant inputs the
//! discrete fixed point is the continuous one: with a constant bias b and a still vehicle
//! (a = b, y = y₀) the fixed point is b̂ = b, ẑ = y₀, ẑ̇ = 0 — **zero steady-state height
//! error at any rate** (the second-order filter it replaces held ẑ off by b/ω_c², and its
//! explicit-Euler steps made that offset depend on dt). A missing y propagates the
//! uncorrected kinematics exactly.
//!
//! The platform's motion, which is in y, reaches ẑ through (l1s² + l2s + l3)/(s³ + …):
//! ≈ 2ω_c/ω for ω ≫ ω_c (a 0.1 m, 0.3 Hz heave through ω_c = 0.3 rad/s moves ẑ by ≈ 3 cm),
//! and b̂ by ≈ A·ω_c³/ω² (1 mm/s² there).
//!
//! **Start-up: a bandwidth that steps down.** At ω_c the bias takes tens of seconds to
//! learn, and the height error a bias b makes on the way peaks near b/(2ω_c²): with
//! b = 0.3 m/s² and ω_c = 0.3 rad/s the hover held ẑ while the vehicle sank 1.7 m in the
//! first 8 s (at 10 Hz control, with range faults, to the deck). The error scales as
//! 1/ω², so the observer starts at 2^[`HOVER_OBSERVER_BOOST_STAGES`]·ω_c and halves its
//! bandwidth after [`HOVER_OBSERVER_STAGE_LENGTH`] time constants (1/ω) of each stage,
//! down to ω_c (with the defaults: 2.4, 1.2, 0.6 rad/s for 1.7, 3.3 and 6.7 s, then 0.3
//! from 11.7 s on, inside the 12.5 s hover window the UKF starts from). At each switch the
//! bias is learnt and ẑ = y, so the switch itself makes no transient. While boosted, more
//! of the heave reaches ẑ (the hold follows the deck more closely: it holds the measured
//! distance, which is what it is for). This is the gain schedule of a Kalman filter started
//! with a large bias variance, in four steps, so that each has its exact discretisation.
//!
//! **The bias stays a bias.** At a boosted bandwidth near or above the deck's frequency the
//! bias state follows the deck's acceleration, not the accelerometer's offset: y and a
//! disagree by the deck's motion, and a fast third-order loop attributes part of it to b.
//! Replaying a steep sea (H_s 1.8 m, T_p 4.8 s) through the filter gave b̂ from −1.6 to
//! +1.2 m/s² against a true −0.26, and the hold that flew on it swung the vehicle between
//! 0.2 and 6.5 m, into the deck. So b̂ is projected onto ±[`HOVER_OBSERVER_MAX_BIAS`] after
//! every step (the residual offset of a calibrated MEMS accelerometer is a few 0.1 m/s²).
//! Inside the bound the filter is the linear one above, and its fixed point is unchanged.

use crate::error::{InputError, check_dt, check_input};
use crate::scalar::{Real, lit};
use nalgebra::{SMatrix, SVector};

/// The exact discretisation of the observer over one dt: ξ' = Φ ξ + Γ [a, y].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Discrete<T: Real> {
    dt: T,
    stage: u8,
    phi: SMatrix<T, 3, 3>,
    gamma: SMatrix<T, 3, 2>,
}

/// Bandwidth doublings the observer starts with (module docs): it starts at 2^this·ω_c.
pub const HOVER_OBSERVER_BOOST_STAGES: u8 = 3;
/// Length of each start-up stage, in time constants 1/ω of its bandwidth ω.
pub const HOVER_OBSERVER_STAGE_LENGTH: f64 = 4.0;

/// The default of `LanderConfig::hover_max_bias`, m/s²: the largest accelerometer bias the
/// Lander's hover observer estimates (|b̂| is projected onto it after every step, see
/// [`HoverObserver::with_max_bias`]). A calibrated MEMS accelerometer's residual offset is
/// a few 0.1 m/s²; a bias state free to go further absorbs a steep deck's acceleration
/// instead (module docs, *The bias stays a bias*).
pub const HOVER_OBSERVER_MAX_BIAS: f64 = 0.5;

/// Third-order complementary filter on (y, a): the hover height and bias observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverObserver<T: Real> {
    z: T,
    z_dot: T,
    bias: T,
    omega_c: T,
    /// Start-up stage: the bandwidth is 2^stage·ω_c (0: ω_c itself).
    stage: u8,
    /// Time spent in the current stage, s.
    stage_time: T,
    initialized: bool,
    cache: Option<Discrete<T>>,
    /// The last relative distance and its age, s: held between samples (see `step`).
    held: Option<(T, T)>,
    /// |b̂| is projected onto this, m/s² (`None`: the linear filter, unbounded).
    max_bias: Option<T>,
}

/// How long a relative distance is held between samples, s: longer than any sample
/// interval of a working sensor (a 20 Hz sensor, plus bursts of dropouts), shorter than
/// the Lander's default `measurement_timeout` (0.5 s).
pub const HOVER_OBSERVER_HOLD: f64 = 0.4;

/// exp(m) by scaling and squaring with a 12-term Taylor series (‖m/2^s‖ ≤ ½: the series
/// is exact to far below f64 rounding there).
fn expm<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> SMatrix<T, N, N> {
    let norm = m.iter().fold(T::zero(), |a, v| a + v.abs());
    let mut s = 0u32;
    let mut scale = T::one();
    let half: T = lit(0.5);
    while norm * scale > half && s < 60 {
        scale *= half;
        s += 1;
    }
    let a = m * scale;
    let mut term = SMatrix::<T, N, N>::identity();
    let mut sum = term;
    for k in 1..=12 {
        term = term * a / lit::<T>(f64::from(k));
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

impl<T: Real> HoverObserver<T> {
    /// A new observer with bandwidth `omega_c` (rad/s); it initialises on the first y.
    pub fn new(omega_c: T) -> Self {
        Self {
            z: T::zero(),
            z_dot: T::zero(),
            bias: T::zero(),
            omega_c,
            stage: 0,
            stage_time: T::zero(),
            initialized: false,
            cache: None,
            held: None,
            max_bias: None,
        }
    }

    /// The same observer with its bias estimate projected onto ±`max_bias` after every
    /// step (module docs, *The bias stays a bias*); a `max_bias` that is not > 0 leaves it
    /// unbounded.
    pub fn with_max_bias(mut self, max_bias: T) -> Self {
        self.max_bias = (max_bias > T::zero()).then_some(max_bias);
        self
    }

    /// Height estimate ẑ, m.
    pub fn z(&self) -> T {
        self.z
    }

    /// Velocity estimate ẑ̇, m/s.
    pub fn z_dot(&self) -> T {
        self.z_dot
    }

    /// Accelerometer-bias estimate b̂, m/s² (measured = true + b).
    pub fn accel_bias(&self) -> T {
        self.bias
    }

    /// `true` once a relative distance has been seen.
    pub fn is_initialized(&self) -> bool {
        self.initialized
    }

    /// Restarts from (z, ż); the bias estimate is kept.
    pub fn reset_to(&mut self, z: T, z_dot: T) {
        self.z = z;
        self.z_dot = z_dot;
        self.initialized = true;
    }

    /// The bandwidth now, rad/s: 2^stage·ω_c.
    pub fn bandwidth(&self) -> T {
        self.omega_c * lit::<T>(f64::from(1u32 << self.stage))
    }

    /// The length of the current start-up stage, s (module docs).
    fn stage_length(&self) -> T {
        lit::<T>(HOVER_OBSERVER_STAGE_LENGTH) / self.bandwidth()
    }

    /// Advances the state over `h` (part or all of a step) at the current bandwidth, with
    /// the held y if there is one, else on the uncorrected kinematics.
    fn propagate(&mut self, h: T, accel: T) {
        match self.held {
            Some((y, _)) => {
                let xi = SVector::<T, 3>::new(self.z, self.z_dot, self.bias);
                let d = self.discrete(h);
                let n = d.phi * xi + d.gamma * SVector::<T, 2>::new(accel, y);
                if super::ukf::all_finite(&n) {
                    let bias = self.max_bias.map_or(n.z, |m| n.z.max(-m).min(m));
                    (self.z, self.z_dot, self.bias) = (n.x, n.y, bias);
                }
            }
            None => {
                let a = accel - self.bias;
                self.z += self.z_dot * h + lit::<T>(0.5) * a * h * h;
                self.z_dot += a * h;
            }
        }
    }

    /// The continuous system ξ' = A ξ + B [a, y] at the bandwidth `w` (see the module
    /// docs).
    fn continuous(w: T) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, 2>) {
        let two: T = lit(2.0);
        let (l1, l2, l3) = (two * w, two * w * w, w * w * w);
        let (o, z) = (T::one(), T::zero());
        #[rustfmt::skip]
        let a = SMatrix::<T, 3, 3>::new(
            -l1, o, z,
            -l2, z, -o,
            l3, z, z,
        );
        #[rustfmt::skip]
        let b = SMatrix::<T, 3, 2>::new(
            z, l1,
            o, l2,
            z, -l3,
        );
        (a, b)
    }

    /// The discretised system over `dt` at the current stage, from the cache when it
    /// holds that (dt, stage), else computed into it. (A reference: a copy of the cached
    /// matrices each step cost a `memcpy`.)
    fn discrete(&mut self, dt: T) -> &Discrete<T> {
        let (w, stage) = (self.bandwidth(), self.stage);
        if !self
            .cache
            .as_ref()
            .is_some_and(|d| d.dt == dt && d.stage == stage)
        {
            self.cache = None;
        }
        self.cache
            .get_or_insert_with(|| Self::discretise(w, stage, dt))
    }

    /// Φ = e^{A·dt}, Γ = ∫₀^dt e^{A·s} ds · B at the bandwidth `w` of `stage`, by the
    /// exponential of the augmented matrix.
    fn discretise(w: T, stage: u8, dt: T) -> Discrete<T> {
        let (a, b) = Self::continuous(w);
        let mut m = SMatrix::<T, 5, 5>::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(a * dt));
        m.fixed_view_mut::<3, 2>(0, 3).copy_from(&(b * dt));
        let e = expm(&m);
        Discrete {
            dt,
            stage,
            phi: e.fixed_view::<3, 3>(0, 0).into_owned(),
            gamma: e.fixed_view::<3, 2>(0, 3).into_owned(),
        }
    }

    /// One period: accelerometer `accel` (gravity removed), optional relative distance `y`.
    /// Bad input returns an error and changes nothing.
    pub fn step(&mut self, dt: T, accel: T, y: Option<T>) -> Result<(), InputError> {
        check_dt(dt)?;
        check_input("accel", accel)?;
        if let Some(y) = y {
            check_input("rel_distance", y)?;
        }
        if !self.initialized {
            match y {
                Some(y) => {
                    self.reset_to(y, T::zero());
                    self.stage = HOVER_OBSERVER_BOOST_STAGES;
                    self.stage_time = T::zero();
                }
                None => return Ok(()),
            }
        }
        // The filter is designed in continuous time, with y a continuous signal. A range
        // sensor slower than the control loop delivers y in some periods only; applying
        // the correction in those periods alone scales the gains by the sample ratio, and
        // for a third-order loop that is unstable once the ratio passes 3 (at 500 Hz
        // control and 50 Hz range, the gains fell to 1/10: the observer diverged). So the
        // last y is held (zero-order hold) between samples, for up to
        // `HOVER_OBSERVER_HOLD`; beyond that the kinematics run uncorrected.
        self.held = match (y, self.held) {
            (Some(y), _) => Some((y, T::zero())),
            (None, Some((y, age))) if age + dt <= lit(HOVER_OBSERVER_HOLD) => Some((y, age + dt)),
            (None, _) => None,
        };
        // A stage boundary inside the step splits it, so that the switch happens at the
        // same instant at every control rate (the rate invariance above).
        let mut left = dt;
        for _ in 0..=HOVER_OBSERVER_BOOST_STAGES {
            let span = if self.stage > 0 {
                (self.stage_length() - self.stage_time).max(T::zero())
            } else {
                left
            };
            let h = left.min(span);
            if h > T::zero() {
                self.propagate(h, accel);
            }
            left -= h;
            self.stage_time += h;
            if self.stage > 0 && self.stage_time >= self.stage_length() {
                self.stage -= 1;
                self.stage_time = T::zero();
            }
            if left <= T::zero() {
                break;
            }
        }
        Ok(())
    }
}
