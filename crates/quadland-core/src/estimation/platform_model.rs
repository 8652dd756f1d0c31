//! The paper's 5-state motion model (eq. 18), extended by the accelerometer bias, as a
//! [`Model`], and [`PlatformUkf`], the motion-estimation module of §V.
//!
//! State x = [x1, …, x6] = [z, ż, s, c, ω, b] with s = A·sin(ωt + φ) = z_d,
//! c = A·cos(ωt + φ), b the accelerometer bias (m/s²); input v = measured vertical
//! acceleration of the UAV with gravity removed (m/s²), whose truth is v − b; measurement
//! y = x1 − x3 (relative distance, m).
//!
//! The continuous dynamics (18) are discretised **exactly** over dt, holding v constant:
//! x1 += x2·dt + ½·(v − b)·dt², x2 += (v − b)·dt, (x3, x4) rotated by the angle x5·dt
//! (x3' = cos·x3 + sin·x4, x4' = −sin·x3 + cos·x4), x5 and x6 unchanged. With b ≡ 0 this
//! is the paper's model.
//!
//! ## Observability of the bias
//! Only y = z − z_d is measured, and the accelerometer gives z̈ + b. A bias b makes the
//! doubly integrated accelerometer drift by ½bt² away from z; what y sees is the sum of
//! that drift and the deck. Nothing but the deck model separates the two: z_d is a
//! zero-mean narrow-band oscillation near ω (eq. 3), so y's content near ω is the deck and
//! its slow content (the ½bt² drift) is the vehicle. The bias is therefore observable
//! through the low-frequency part of y only, and learned no faster than the
//! accelerometer's own noise allows: on the low-frequency
//! part the filter is the (z, ż, b) triple integrator measured by y. The bias is the
//! drift of ż, and ż's own uncertainty is the accelerometer's random walk (density q_a):
//! the best estimate of the drift of a random walk observed for a time T has
//! σ_b(T) = q_a/√T, whatever the initial velocity; the range noise adds only the parabola
//! fit's 2·√(180/n)·σ_y/T² (n = T/dt samples), negligible after a second. So the bias is
//! learned with the time constant T(σ_b) = (q_a/σ_b)²: 1 s to 0.01 m/s² at the default
//! q_a = 0.01, 12.5 s (the hover window) to 0.003 m/s². The bias random walk q_b sets the
//! floor σ_b,∞ ≈ √(q_a·q_b) (10⁻³ m/s² at the defaults), where learning and wander
//! balance. The deck does not slow this down as long as ω is well inside y's spectrum
//! (≥ 3 resolution steps 2π/T from 0); a very long period (T_p ≳ T) competes with the
//! ½bt² parabola and both lose accuracy. While b is being learned, the absolute height
//! ẑ (and ẑ_d with it), not the relative
//! distance y, is the weak state.

use super::platform_ut;
use super::ukf::all_finite;
use crate::error::{ConfigError, InputError, check_fields, check_input, check_positive};
use crate::estimation::MotionEstimate;
use crate::estimation::PlatformState;
use crate::estimation::{Model, ScalarInnovation, SigmaConfig, Ukf, UkfError};
use crate::estimation::{PLATFORM_STATES, PlatformMatrix, PlatformVector};
use crate::scalar::{Real, lit};
use nalgebra::{SMatrix, SVector};

/// Eq. (18) with the accelerometer bias, exactly discretised (see the module docs).
/// Input: measured vertical acceleration, m/s².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlatformModel;

impl<T: Real> Model<T, PLATFORM_STATES, 1> for PlatformModel {
    type Input = T;

    fn propagate(&self, x: &PlatformVector<T>, a: &T, dt: T) -> PlatformVector<T> {
        let a = *a - x.b;
        let (sn, cs) = (x.a * dt).sincos();
        PlatformVector::<T>::new(
            x.x + x.y * dt + lit::<T>(0.5) * a * dt * dt,
            x.y + a * dt,
            cs * x.z + sn * x.w,
            -sn * x.z + cs * x.w,
            x.a,
            x.b,
        )
    }

    fn observe(&self, x: &PlatformVector<T>) -> SVector<T, 1> {
        SVector::<T, 1>::new(x.x - x.z)
    }

    fn check_input(&self, a: &T) -> Result<(), InputError> {
        check_input("accel", *a)
    }
}

/// Physically meaningful process-noise densities from which Q(dt) is built per step.
///
/// * `accel` — accelerometer white-noise density q_a, m/s²/√Hz. It drives (z, ż) as a
///   continuous white-noise acceleration: Q_zz = q_a²·[[dt³/3, dt²/2], [dt²/2, dt]].
/// * `platform` — platform process-noise density q_p on (s, c), m/√s (a random walk in
///   each, modelling slowly varying amplitude and phase): Q_ss = Q_cc = q_p²·dt. This is
///   exact for the rotating (s, c) because the rotation preserves an isotropic covariance.
///
///   **Real seas (the narrow-band deck).** Heave is the output of a lightly damped
///   resonator driven by white noise, ẍ + 2ζω_p ẋ + ω_p² x = w (the linear wave model):
///   a narrow-band process of variance m0 = (H_s/4)² and half-power bandwidth
///   Δω = 2ζω_p. Written as x = s, ẋ = ω c, its complex envelope (s + ic)·e^(−iω_p t) is
///   an Ornstein–Uhlenbeck process of rate Δω/2 and variance m0 per component, whose
///   increments over a horizon h ≪ 2/Δω have variance m0·Δω·h per component: the
///   rotating (s, c) with a random walk of density **q_p = √(m0·Δω)**, the damping (the
///   envelope's mean reversion) left out — conservative by the factor 1 + Δω·h/2 over the
///   landing horizon, and it keeps the paper's sinusoid (q_p → 0) as the special case. For
///   a spectrum narrower in its tails than the resonator's (JONSWAP), the increment
///   variance over the horizon H that matters, E|ΔZ_H|² = 4∫S(ω)(1 − cos((ω − ω_p)H)) dω,
///   gives q_p² = E|ΔZ_H|²/(2H) per component (see the `ukf_sea` test). The default
///   0.01 m/√s is the lab platform's (a 0.1 m sine whose amplitude and phase drift by a
///   few mm per second); for H_s = 0.6 m, T_p = 8 s, γ = 3.3 and H = 2 s the JONSWAP value
///   is 0.059 m/√s.
/// * `platform_bandwidth` — the deck as a narrow-band sea of relative half-power bandwidth
///   β = Δω/ω (dimensionless, ≥ 0): by the paragraph above its q_p² = m0·Δω, with the
///   heave variance m0 taken from the current amplitude (m0 = Â²/2, Â² = ŝ² + ĉ²) and Δω =
///   β·ω̂. This adds β·ω̂·Â²/2 to q_p² at every step, evaluated at the state mean: the
///   process noise scales with the sea (a 2 m sea gets the random walk its envelope needs,
///   a still deck none), so one setting serves every H_s. 0 (the default) keeps the fixed
///   q_p; JONSWAP's peak has β ≈ 0.1–0.2 (γ = 7…1), a swell-plus-wind-sea spectrum more.
/// * `omega` — ω random-walk density q_ω, rad/s/√s: Q_ωω = q_ω²·dt. The envelope above
///   already carries the sea's phase wander; ω is the mean frequency, which drifts with the
///   sea state (tens of minutes): the default 0.005 rad/s/√s lets it move 0.12 rad/s in
///   10 min.
/// * `accel_bias` — accelerometer-bias random-walk density q_b, m/s²/√s (the bias
///   instability of a MEMS part: its bias wanders by q_b·√t). Exactly integrated through
///   ż̇ = v − b: Q_bb = q_b²dt, Q_żb = −q_b²dt²/2, Q_zb = −q_b²dt³/6, and it adds
///   q_b²·[[dt⁵/20, dt⁴/8], [dt⁴/8, dt³/3]] to the (z, ż) block.
///
/// The ω–(s, c) coupling of the exact discretisation (of order q_ω²A²dt³) is neglected.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NoiseDensities<T> {
    /// q_a, m/s²/√Hz (≥ 0).
    pub accel: T,
    /// q_p, m/√s (≥ 0).
    pub platform: T,
    /// β = Δω/ω of the narrow-band deck (≥ 0; 0 = fixed q_p).
    pub platform_bandwidth: T,
    /// q_ω, rad/s/√s (≥ 0).
    pub omega: T,
    /// q_b, m/s²/√s (≥ 0). 0 holds the bias at its initial estimate.
    pub accel_bias: T,
}

impl<T: Real> NoiseDensities<T> {
    /// Checks every density is finite and ≥ 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_fields!(
            NonNegative("accel", self.accel),
            NonNegative("platform", self.platform),
            NonNegative("platform_bandwidth", self.platform_bandwidth),
            NonNegative("omega", self.omega),
            NonNegative("accel_bias", self.accel_bias),
        )
    }

    /// The densities at state `x`: q_p² raised by the narrow-band term β·|ω̂|·(ŝ² + ĉ²)/2
    /// (see the type docs); the others as they are.
    pub fn at(&self, x: &PlatformVector<T>) -> Self {
        if self.platform_bandwidth <= T::zero() {
            return *self;
        }
        let m0 = (x.z * x.z + x.w * x.w) * lit(0.5);
        let q2 = self.platform * self.platform + self.platform_bandwidth * x.a.abs() * m0;
        if !q2.is_finite() {
            return *self;
        }
        Self {
            platform: q2.sqrt(),
            ..*self
        }
    }

    /// The discrete process noise Q(dt) (see the type docs).
    #[allow(non_snake_case)]
    pub fn process_noise(&self, dt: T) -> PlatformMatrix<T> {
        let qa = self.accel * self.accel;
        let qp = self.platform * self.platform * dt;
        let dt2 = dt * dt;
        let mut Q = PlatformMatrix::<T>::zeros();
        Q.fixed_view_mut::<2, 2>(0, 0)
            .copy_from(&SMatrix::<T, 2, 2>::new(
                qa * dt2 * dt / lit(3.0),
                qa * dt2 / lit(2.0),
                qa * dt2 / lit(2.0),
                qa * dt,
            ));
        Q.fixed_view_mut::<3, 3>(2, 2)
            .copy_from(&SMatrix::<T, 3, 3>::from_diagonal(&SVector::<T, 3>::new(
                qp,
                qp,
                self.omega * self.omega * dt,
            )));
        let qb = self.accel_bias * self.accel_bias;
        if qb > T::zero() {
            let dt3 = dt2 * dt;
            let (zz, zv, vv) = (
                qb * dt3 * dt2 / lit(20.0),
                qb * dt2 * dt2 / lit(8.0),
                qb * dt3 / lit(3.0),
            );
            let (zb, vb) = (-qb * dt3 / lit(6.0), -qb * dt2 / lit(2.0));
            let mut add = |i: usize, j: usize, v: T| {
                if let Some(e) = Q.get_mut((i, j)) {
                    *e += v;
                }
                if i != j {
                    if let Some(e) = Q.get_mut((j, i)) {
                        *e += v;
                    }
                }
            };
            add(0, 0, zz);
            add(0, 1, zv);
            add(1, 1, vv);
            add(0, 5, zb);
            add(1, 5, vb);
            add(5, 5, qb * dt);
        }
        Q
    }
}

/// Where Q comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Noise<T> {
    /// A fixed Q (the one given to [`PlatformUkf::new`]), whatever dt is.
    Fixed,
    /// Q(dt) rebuilt from densities at every predict with the actual dt.
    Densities(NoiseDensities<T>),
}

/// Accelerometer samples kept for latency compensation: 64, i.e. 64 ms at 1 kHz (more at
/// lower rates), enough for [`MAX_RANGE_LATENCY`] at any control rate up to 1 kHz.
pub const LATENCY_RING: usize = 64;
/// Largest range latency [`PlatformUkf::set_latency`] accepts, s.
pub const MAX_RANGE_LATENCY: f64 = 0.05;

/// Checks a range latency: finite and in [0, [`MAX_RANGE_LATENCY`]] s.
pub fn check_latency<T: Real>(field: &'static str, latency: T) -> Result<(), ConfigError> {
    // Both bounds finite: NaN and ±∞ fail the comparisons (no class test needed).
    if latency >= T::zero() && latency <= lit(MAX_RANGE_LATENCY) {
        Ok(())
    } else {
        Err(ConfigError::new(field, latency, "within [0, 0.05] s"))
    }
}

/// The last [`LATENCY_RING`] (accelerometer, dt) pairs, newest at `head − 1`.
#[derive(Debug, Clone, Copy)]
struct AccelRing<T> {
    buf: [(T, T); LATENCY_RING],
    head: usize,
    len: usize,
}

impl<T: Real> AccelRing<T> {
    fn new() -> Self {
        Self {
            buf: [(T::zero(), T::zero()); LATENCY_RING],
            head: 0,
            len: 0,
        }
    }

    fn push(&mut self, a: T, dt: T) {
        if let Some(slot) = self.buf.get_mut(self.head) {
            *slot = (a, dt);
            self.head = (self.head + 1) % LATENCY_RING;
            self.len = (self.len + 1).min(LATENCY_RING);
        }
    }

    /// Newest first.
    fn newest_first(&self) -> impl Iterator<Item = &(T, T)> + '_ {
        // head < LATENCY_RING always, so the split succeeds.
        let (a, b) = self
            .buf
            .split_at_checked(self.head)
            .unwrap_or((&self.buf, &[]));
        a.iter().rev().chain(b.iter().rev()).take(self.len)
    }

    /// D = ∫_{t−τ}^{t} (s − (t − τ))·a_m(s) ds over the measured accelerations (a sample
    /// older than the ring is taken equal to the oldest one held; none held: D = 0).
    fn delay_integral(&self, tau: T) -> T {
        let half: T = lit(0.5);
        let prim = |u: T| tau * u - half * u * u; // ∫ (τ − u) du
        let (mut back, mut d, mut last) = (T::zero(), T::zero(), T::zero());
        for &(a, dt) in self.newest_first() {
            if back >= tau {
                return d;
            }
            let end = (back + dt).min(tau);
            d += a * (prim(end) - prim(back));
            back += dt;
            last = a;
        }
        if back < tau {
            d += last * (prim(tau) - prim(back));
        }
        d
    }
}

/// The motion-estimation UKF of §V: [`Ukf`] over [`PlatformModel`] with a scalar
/// relative-distance measurement, optionally taken `latency` seconds before it is fused.
///
/// **Latency.** A range measurement that arrives at t was taken at t − τ. It is fused with
/// the measurement model of the state propagated back by τ: the deck part is the rotation
/// of (s, c) by −ωτ (exact for the model), the vehicle part is
/// z(t − τ) = z − ż·τ + D − b·τ²/2 with D = ∫_{t−τ}^{t}(s − t + τ)·a_m(s) ds from a fixed
/// ring of the last [`LATENCY_RING`] accelerometer samples (exact for the zero-order hold
/// the filter uses). The process noise over τ, which the back-propagation cannot know, is
/// added to R: q_a²τ³/3 (the vehicle's) + q_p²τ (the deck's) — 10⁻⁹ m² and 5·10⁻⁶ m² at
/// 50 ms and the defaults, against R = 10⁻⁴ m².
#[derive(Debug, Clone)]
pub struct PlatformUkf<T: Real> {
    ukf: Ukf<T, PlatformModel, PLATFORM_STATES, 1>,
    noise: Noise<T>,
    latency: T,
    ring: AccelRing<T>,
}

#[allow(non_snake_case)]
impl<T: Real> PlatformUkf<T> {
    /// Test support (feature `fault-injection`): see [`Ukf::inject_covariance_fault`].
    #[cfg(feature = "fault-injection")]
    pub fn inject_covariance_fault(&mut self) {
        self.ukf.inject_covariance_fault();
    }

    /// A filter with a fixed process noise `Q` (used for every dt), measurement variance
    /// `R` (m², > 0), sigma parameters and NIS gate (see [`Ukf::new`] for the checks:
    /// x0 finite, P0 symmetric positive definite, α > 0, n + λ > 0).
    pub fn new(
        x0: PlatformVector<T>,
        P0: PlatformMatrix<T>,
        Q: PlatformMatrix<T>,
        R: T,
        params: SigmaConfig<T>,
        gate: Option<T>,
    ) -> Result<Self, ConfigError> {
        Self::build(x0, P0, Q, R, params, gate, Noise::Fixed)
    }

    /// The filter of [`PlatformUkf::new`] with `noise`, built once: each `Result` around
    /// the 1 KB filter (f32) it went through was a copy in the frame of the supervisor's
    /// UKF start, the deepest on the firmware's stack.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn build(
        x0: PlatformVector<T>,
        P0: PlatformMatrix<T>,
        Q: PlatformMatrix<T>,
        R: T,
        params: SigmaConfig<T>,
        gate: Option<T>,
        noise: Noise<T>,
    ) -> Result<Self, ConfigError> {
        check_positive("R", R)?;
        let ukf = Ukf::new(
            PlatformModel,
            x0,
            P0,
            Q,
            SMatrix::<T, 1, 1>::new(R),
            params,
            gate,
        )?;
        Ok(Self {
            ukf,
            noise,
            latency: T::zero(),
            ring: AccelRing::new(),
        })
    }

    /// A filter whose Q(dt) is rebuilt from `densities` at every [`PlatformUkf::predict`]
    /// with the actual dt (the simulator and firmware may vary dt). `R` is the relative-
    /// distance noise variance, m².
    pub fn from_noise_densities(
        x0: PlatformVector<T>,
        P0: PlatformMatrix<T>,
        densities: NoiseDensities<T>,
        R: T,
        params: SigmaConfig<T>,
        gate: Option<T>,
    ) -> Result<Self, ConfigError> {
        densities.validate()?;
        Self::build(
            x0,
            P0,
            PlatformMatrix::zeros(),
            R,
            params,
            gate,
            Noise::Densities(densities),
        )
    }

    /// The same filter fusing range measurements taken `latency` seconds before they are
    /// passed to [`PlatformUkf::update`] (see the type docs); 0 = none (the default).
    pub fn with_latency(mut self, latency: T) -> Result<Self, ConfigError> {
        self.set_latency(latency)?;
        Ok(self)
    }

    /// Sets the range latency, s (in [0, [`MAX_RANGE_LATENCY`]]); an error changes nothing.
    pub fn set_latency(&mut self, latency: T) -> Result<(), ConfigError> {
        check_latency("latency", latency)?;
        self.latency = latency;
        Ok(())
    }

    /// The range latency compensated, s.
    pub fn latency(&self) -> T {
        self.latency
    }

    /// The default NIS gate: 16 (a 4σ innovation for the scalar measurement; the χ²(1)
    /// tail beyond it has probability 6·10⁻⁵).
    pub fn default_gate() -> Option<T> {
        Some(lit(16.0))
    }

    /// Time update over `dt` (s, finite and > 0) with measured vertical acceleration
    /// `accel` (m/s², gravity removed).
    ///
    /// The unscented transform is done in the model's structure (`platform_ut`): the
    /// same sigma points and weights as [`Ukf::predict`], the same result to rounding.
    pub fn predict(&mut self, dt: T, accel: T) -> Result<(), UkfError> {
        crate::error::check_dt(dt)?;
        check_input("accel", accel)?;
        let q = match self.noise {
            Noise::Fixed => *self.ukf.Q(),
            Noise::Densities(d) => d.at(self.ukf.x()).process_noise(dt),
        };
        if !all_finite(&q) {
            return Err(UkfError::NonFinite);
        }
        let (mut x, mut p) = (PlatformVector::<T>::zeros(), PlatformMatrix::<T>::zeros());
        platform_ut::predict(
            self.ukf.x(),
            self.ukf.P(),
            &self.ukf.sigma_factor()?.data.0,
            self.ukf.weights(),
            accel,
            dt,
            &q,
            &mut x,
            &mut p,
        );
        self.ukf.commit(&x, &p)?;
        self.ring.push(accel, dt);
        Ok(())
    }

    /// Measurement update with the relative distance y = z − z_d (m), taken
    /// [`PlatformUkf::latency`] seconds ago (see the type docs).
    ///
    /// Done in the model's structure as [`PlatformUkf::predict`] is: without latency the
    /// range is linear in x and the update is the Kalman update the unscented transform
    /// reduces to; with latency the deck's back-rotation goes through the sigma points.
    pub fn update(&mut self, rel_distance: T) -> Result<ScalarInnovation<T>, UkfError> {
        if !rel_distance.is_finite() {
            return Err(InputError::NonFinite {
                name: "measurement",
            }
            .into());
        }
        let tau = self.latency;
        let (d, extra) = if tau > T::zero() {
            let extra = match self.noise {
                Noise::Densities(n) => {
                    let n = n.at(self.ukf.x());
                    n.accel * n.accel * tau * tau * tau / lit(3.0) + n.platform * n.platform * tau
                }
                Noise::Fixed => T::zero(),
            };
            (self.ring.delay_integral(tau), extra)
        } else {
            (T::zero(), T::zero())
        };
        if !extra.is_finite() {
            return Err(InputError::NonFinite {
                name: "measurement",
            }
            .into());
        }
        let (mut x, mut p) = (PlatformVector::<T>::zeros(), PlatformMatrix::<T>::zeros());
        let innovation = platform_ut::update(
            self.ukf.x(),
            self.ukf.P(),
            self.ukf.sigma_factor().ok().map(|l| &l.data.0),
            self.ukf.weights(),
            rel_distance,
            self.ukf.r_scalar() + extra,
            tau,
            d,
            self.ukf.gate(),
            &mut x,
            &mut p,
        )?;
        if innovation.accepted {
            self.ukf.commit(&x, &p)?;
        }
        Ok(innovation)
    }

    /// The state x = [z, ż, s, c, ω, b].
    pub fn x(&self) -> &PlatformVector<T> {
        self.ukf.x()
    }

    /// The covariance P.
    pub fn P(&self) -> &PlatformMatrix<T> {
        self.ukf.P()
    }

    /// The Q used for a step of `dt` from the current state (fixed, or built from the
    /// densities).
    pub fn process_noise(&self, dt: T) -> PlatformMatrix<T> {
        match self.noise {
            Noise::Fixed => *self.ukf.Q(),
            Noise::Densities(d) => d.at(self.ukf.x()).process_noise(dt),
        }
    }

    /// The noise densities, when the filter was built from them.
    pub fn noise_densities(&self) -> Option<NoiseDensities<T>> {
        match self.noise {
            Noise::Fixed => None,
            Noise::Densities(d) => Some(d),
        }
    }

    /// The measurement variance R, m².
    pub fn R(&self) -> T {
        self.ukf.r_scalar()
    }

    /// Eq. (19) with standard deviations.
    pub fn estimate(&self) -> MotionEstimate<T> {
        MotionEstimate::from_state(self.ukf.x(), self.ukf.P())
    }

    /// The platform part (x3, x4, x5).
    pub fn platform_state(&self) -> PlatformState<T> {
        let x = self.ukf.x();
        PlatformState::new(x.z, x.w, x.a)
    }

    /// The platform predicted `horizon` seconds ahead (≥ 0, finite) with the σ of its
    /// height and velocity there: (state, σ_zd, σ_żd). The state is the mean rotated by
    /// ω̂·horizon ([`PlatformState::advanced`], what the generator plans on). The σ are the
    /// unscented transform of the (s, c, ω) block of P through that rotation (so the phase
    /// error that grows as σ_ω·horizon is carried exactly), plus the process noise over the
    /// horizon: the (s, c) random walk adds q_p²·h to σ_zd² and ω̂²q_p²·h to σ_żd²; the ω
    /// random walk adds a phase variance q_ω²h³/3, i.e. ĉ'²·q_ω²h³/3 to σ_zd² and
    /// (ŝ'ω̂)²·q_ω²h³/3 + ĉ'²·q_ω²h to σ_żd² (first order, at the predicted ŝ', ĉ').
    /// With a fixed Q (no densities) only P's part is included.
    pub fn predict_platform(&self, horizon: T) -> Result<(PlatformState<T>, T, T), UkfError> {
        if !crate::error::finite_at_least(horizon, T::zero()) {
            return Err(UkfError::Input(InputError::NonFinite { name: "horizon" }));
        }
        let x = self.ukf.x();
        let p = self.ukf.P();
        let mean = self.platform_state().advanced(horizon);
        let x3 = SVector::<T, 3>::new(x.z, x.w, x.a);
        let p3 = p.fixed_view::<3, 3>(2, 2).into_owned();
        let w = SigmaConfig::<T>::default()
            .weights(3)
            .map_err(|_| UkfError::NonFinite)?;
        let pts = crate::estimation::SigmaPoints::merwe(&x3, &p3, &w)?;
        let out = pts.map(|v| {
            let st = PlatformState::new(v.x, v.y, v.z).advanced(horizon);
            SVector::<T, 2>::new(st.zd(), st.zd_dot())
        });
        let m = out.mean(&w);
        let c = out.covariance(&m, &w);
        let (mut vz, mut vv) = (c.m11.max(T::zero()), c.m22.max(T::zero()));
        if let Noise::Densities(d) = self.noise {
            let d = d.at(x);
            let h = horizon;
            let qp = d.platform * d.platform * h;
            let qphi = d.omega * d.omega * h * h * h / lit(3.0);
            let om = mean.omega;
            vz += qp + mean.c * mean.c * qphi;
            vv += om * om * qp
                + mean.s * mean.s * om * om * qphi
                + mean.c * mean.c * d.omega * d.omega * h;
        }
        let (sz, sv) = (vz.sqrt(), vv.sqrt());
        if !(sz.is_finite() && sv.is_finite() && mean.is_finite()) {
            return Err(UkfError::NonFinite);
        }
        Ok((mean, sz, sv))
    }

    /// Replaces (x, P) (see [`Ukf::set_state`]).
    pub fn set_state(
        &mut self,
        x: PlatformVector<T>,
        P: PlatformMatrix<T>,
    ) -> Result<(), UkfError> {
        self.ukf.set_state(x, P)
    }

    /// The underlying generic filter.
    pub fn inner(&self) -> &Ukf<T, PlatformModel, PLATFORM_STATES, 1> {
        &self.ukf
    }

    /// The underlying generic filter, mutably (gate, R, state).
    pub fn inner_mut(&mut self) -> &mut Ukf<T, PlatformModel, PLATFORM_STATES, 1> {
        &mut self.ukf
    }
}

impl<T: Real> From<&MotionEstimate<T>> for PlatformState<T> {
    fn from(e: &MotionEstimate<T>) -> Self {
        e.platform
    }
}
