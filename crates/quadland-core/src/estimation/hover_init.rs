//! Starting the UKF from a window of hover data.
//!
//! The paper (§V) notes that the UKF converges "given a close initial state". This module
//! computes that state from a short window recorded while the UAV hovers (§VI-D's
//! estimation phase), without heap: [`HoverInitializer`] keeps the last `W` samples in a
//! fixed array.
//!
//! ## Method
//! Each sample k carries the relative distance y_k = z_k − z_d,k (or `None` when it was
//! missing) and the doubly integrated acceleration Δz_k (same exact zero-order-hold
//! integration as the filter: Δz += Δv·dt + ½a·dt², Δv += a·dt, at the control rate). Samples
//! are decimated into bins (see [`HoverInitializer::push_timed`]) and each keeps the real
//! time t_k at which its y was measured. With τ_k = t_k − t_now ≤ 0 (t_now: the last push)
//! and z(t) = z(t_now) − Δz_now + Δz(t) + (linear drift), eq. (3) with n = 1 gives
//!
//! r_k = y_k − Δz_k = c0 + c1·τ_k − ½·b·τ_k² − (x4·sin ωτ_k + x3·cos ωτ_k),
//!
//! where x3 = z_d and x4 = A cos(ωt + φ) at t_now (so that z_d(τ) =
//! x3 cos ωτ + x4 sin ωτ), c0 = x1 − Δz_now, c1 = x2 − Δv_now, and b = x6 the
//! accelerometer bias (Δz, integrated from the measured acceleration, carries ½·b·τ² more
//! than z does).
//!
//! 1. For ω on a grid over the band [2π f_min, 2π f_max] with step 2π/(4·span), the linear
//!    least-squares fit of r on [1, u, u², sin ωτ, cos ωτ] (u = τ/span; the parabola is
//!    the bias's ½·b·τ², see below) gives a residual sum of squares;
//!    the minimum is the periodogram peak (a Lomb–Scargle-like scan that tolerates
//!    missing samples).
//! 2. The minimum is refined by parabolic interpolation of the RSS over its two
//!    neighbours, then by a few Gauss–Newton steps on (c0, c1, x3, x4, ω) jointly (a step
//!    is kept only if it lowers the RSS).
//! 3. The peak must be clear: the F statistic of the sinusoid against the trend-only fit,
//!    F = ((RSS₀ − RSS)/2)/(RSS/(n − 5)), and the Wald statistic ½·[p q]·Cov_pq⁻¹·[p q]ᵀ
//!    with the covariance of step 4 (which includes the doubly integrated accelerometer
//!    noise: red noise that makes low-frequency "peaks" over a still deck) must both reach
//!    `min_f_stat`, and the peak must not sit on the band edge.
//! 4. x0 = [c0 + Δz_now, c1 + Δv_now, x3, x4, ω, b] (heights relative to the platform's mean
//!    height, as the sinusoid has zero mean), and P0 = `p0_inflation`² · σ̂²(JᵀJ)⁻¹, the
//!    Gauss–Newton covariance of the fit mapped to x, with σ̂² = RSS/(n − 5)·(1 + ρ)/(1 − ρ)
//!    where ρ ∈ [0, 0.99] is the lag-1 autocorrelation of the residuals (the AR(1)
//!    effective-sample-size correction for correlated residuals), plus the covariance the
//!    doubly integrated accelerometer noise gives the fit: r carries n(t), the double
//!    integral of white noise of density q_a from the window's start, with
//!    Cov(n(u), n(v)) = q_a²·m²(3M − m)/6 (m = min(u, v), M = max(u, v)); a red (∝ 1/ω⁴)
//!    error that dominates the range noise at long heave periods and that the AR(1)
//!    factor does not describe. Its effect on the linearised fit is the sandwich
//!    (JᵀJ)⁻¹ JᵀKJ (JᵀJ)⁻¹ with K_ij = Cov(n(u_i), n(u_j)), computed exactly in O(n)
//!    (K is an integral of rank-one terms, see the code). The inflation
//!    (default 3) covers what the white-residual model ignores (slow platform variation,
//!    correlated residuals). The accelerometer noise integrated into Δz over the window
//!    (span T) is added to the (z, ż) block as q_a²·[[T³/3, T²/2], [T²/2, T]]: without it
//!    the filter starts over-confident in z, ż and its NIS gate can lock out every
//!    measurement.

use crate::error::{ConfigError, InputError, check_input, check_positive, finite_at_least};
use crate::estimation::{PlatformMatrix, PlatformVector};
use crate::scalar::{Real, lit, to_f64};
use core::fmt;
use core::ops::AddAssign;
use nalgebra::{Cholesky, SMatrix, SVector};

/// Shortest bin of the hover window handed to the initializer, s (20 Hz).
pub const HOVER_INIT_DT: f64 = 0.05;
/// Capacity of the hover window, bins: 256 at 20 Hz = 12.8 s; longer windows use longer
/// bins ([`hover_bin_length`]), so the memory stays fixed.
pub const HOVER_INIT_CAPACITY: usize = 256;
/// Longest hover window, s: with bins of 60/256 = 0.23 s the Nyquist frequency is 2.1 Hz,
/// just above the default band's 2 Hz.
pub const HOVER_INIT_MAX_WINDOW: f64 = 60.0;

/// The bin length for a hover window of `window` seconds in [`HOVER_INIT_CAPACITY`] bins:
/// max(`HOVER_INIT_DT`, window/capacity) — decimation, so that a window long enough for
/// 15 s heave periods (e.g. 30 s = two periods) fits the same fixed memory. Bins are
/// never shorter than this (see [`HoverInitializer::push_timed`]), so the ring spans at
/// least `window`.
pub fn hover_bin_length<T: Real>(window: T) -> T {
    let min: T = lit(HOVER_INIT_DT);
    (window / T::from_count(HOVER_INIT_CAPACITY)).max(min)
}

/// Configuration of [`HoverInitializer`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HoverInitConfig<T> {
    /// Nominal bin length, s (> 0): [`HoverInitializer::push_timed`] decimates control-rate
    /// samples into bins of about this length (each sample keeps its real time, so bins need
    /// not be even); [`HoverInitializer::push`] adds one bin of exactly this length.
    pub dt: T,
    /// Accelerometer white-noise density q_a, m/s²/√Hz (≥ 0), as in
    /// [`NoiseDensities::accel`](crate::estimation::NoiseDensities). Adds the
    /// uncertainty of integrating the accelerometer over the window to P0's (z, ż) block.
    pub accel_density: T,
    /// Lowest platform frequency searched, Hz (> 0). The window must span ≥ 1/f_min.
    pub f_min: T,
    /// Highest platform frequency searched, Hz (> f_min, below Nyquist 1/(2 dt)).
    pub f_max: T,
    /// Fewest valid y samples to attempt a fit (≥ 8).
    pub min_samples: usize,
    /// Smallest F statistic accepted as a clear peak (> 0). Default 25.
    pub min_f_stat: T,
    /// Factor on the fit's standard deviations in P0 (≥ 1). Default 3.
    pub p0_inflation: T,
    /// Most grid points in the coarse scan (≥ 3). Default 1024.
    pub max_grid: usize,
    /// Range latency, s (in [0, 0.05]; default 0): each y is dated `latency` before the
    /// push that delivers it, with Δz there extrapolated from the current Δz, Δv and
    /// acceleration (error of order ȧ·τ³, negligible at 50 ms).
    pub latency: T,
}

impl<T: Real> HoverInitConfig<T> {
    /// Defaults for sample period `dt` and accelerometer density `accel_density`:
    /// band 0.05–2 Hz, 100 samples, F ≥ 25, inflation 3, grid ≤ 1024.
    pub fn new(dt: T, accel_density: T) -> Self {
        Self {
            dt,
            accel_density,
            f_min: lit(0.05),
            f_max: lit(2.0),
            min_samples: 100,
            min_f_stat: lit(25.0),
            p0_inflation: lit(3.0),
            max_grid: 1024,
            latency: T::zero(),
        }
    }

    /// Checks every bound named on the fields.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_positive("dt", self.dt)?;
        crate::error::check_non_negative("accel_density", self.accel_density)?;
        check_positive("f_min", self.f_min)?;
        check_positive("f_max", self.f_max)?;
        if self.f_max <= self.f_min {
            return Err(ConfigError::new("f_max", self.f_max, "> f_min"));
        }
        if self.f_max * self.dt * lit(2.0) >= T::one() {
            return Err(ConfigError::new("f_max", self.f_max, "< Nyquist 1/(2 dt)"));
        }
        if self.min_samples < 8 {
            return Err(ConfigError::new(
                "min_samples",
                T::from_count(self.min_samples),
                ">= 8",
            ));
        }
        check_positive("min_f_stat", self.min_f_stat)?;
        if !(finite_at_least(self.p0_inflation, T::one())) {
            return Err(ConfigError::new(
                "p0_inflation",
                self.p0_inflation,
                "finite and >= 1",
            ));
        }
        crate::estimation::check_latency("latency", self.latency)?;
        if self.max_grid < 3 {
            return Err(ConfigError::new(
                "max_grid",
                T::from_count(self.max_grid),
                ">= 3",
            ));
        }
        Ok(())
    }
}

/// Why no initial state could be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HoverInitError {
    /// Fewer valid relative-distance samples than `min_samples`.
    TooFewSamples {
        /// Valid samples held.
        have: usize,
        /// `min_samples`.
        need: usize,
    },
    /// The samples span less than one period of `f_min`, s.
    WindowTooShort {
        /// Time spanned, s.
        span: f64,
        /// 1/f_min, s.
        need: f64,
    },
    /// The best sinusoid is not significant (F statistic below `min_f_stat`).
    NoClearPeak {
        /// The F statistic reached.
        f_stat: f64,
    },
    /// The best frequency is on the edge of the band (the true one may be outside it).
    PeakAtBandEdge {
        /// The edge frequency, Hz.
        frequency: f64,
    },
    /// A least-squares system was singular or the result not finite.
    Singular,
}

impl fmt::Display for HoverInitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewSamples { have, need } => {
                write!(f, "hover window has {have} valid samples, needs {need}")
            }
            Self::WindowTooShort { span, need } => {
                write!(
                    f,
                    "hover window spans {span} s, needs {need} s (one period of f_min)"
                )
            }
            Self::NoClearPeak { f_stat } => {
                write!(f, "no clear platform frequency (F statistic {f_stat})")
            }
            Self::PeakAtBandEdge { frequency } => {
                write!(f, "platform frequency peak at band edge {frequency} Hz")
            }
            Self::Singular => f.write_str("hover fit singular or not finite"),
        }
    }
}

impl core::error::Error for HoverInitError {}

/// The fitted initial state with its covariance and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoverFit<T: Real> {
    /// x0 = [z, ż, s, c, ω] at the time of the last push (t_now).
    pub x0: PlatformVector<T>,
    /// P0 (symmetric positive definite).
    pub p0: PlatformMatrix<T>,
    /// RMS of the fit residuals, m (an estimate of the relative-distance noise).
    pub rms_residual: T,
    /// F statistic of the peak.
    pub f_stat: T,
    /// Valid samples used.
    pub samples: usize,
    /// How long before the last push x0 is dated, s: 0 for [`HoverInitializer::fit`];
    /// for a [`FitJob`], the time since its start (the pushes made while it ran).
    pub age: T,
    /// The measured acceleration's double integral over `age`, from rest, m: the height
    /// x0 must be carried over that time with beside ż·age and the bias's −½·b·age².
    pub gap_dz: T,
    /// The measured acceleration's integral over `age`, m/s.
    pub gap_dv: T,
}

impl<T: Real> HoverFit<T> {
    /// Fitted platform frequency, Hz.
    pub fn frequency_hz(&self) -> T {
        self.x0.a / T::two_pi()
    }

    /// Fitted platform amplitude, m.
    pub fn amplitude(&self) -> T {
        (self.x0.z * self.x0.z + self.x0.w * self.x0.w).sqrt()
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Sample<T> {
    /// Time of the sample (of its y when it has one), s, on the initializer's clock.
    t: T,
    y: Option<T>,
    /// Δz and Δv at `t`.
    dz: T,
    dv: T,
}

impl<T: Real> Sample<T> {
    const ZERO: Self = Self {
        t: T::ZERO,
        y: None,
        dz: T::ZERO,
        dv: T::ZERO,
    };
}

/// Accumulates up to `W` hover samples (a ring: the newest `W` are kept) and fits the
/// initial UKF state (see the module docs).
#[derive(Debug, Clone)]
pub struct HoverInitializer<T: Real, const W: usize> {
    cfg: HoverInitConfig<T>,
    buf: [Sample<T>; W],
    head: usize,
    len: usize,
    /// The initializer's clock (time since the last reset, rebased when the ring wraps), s.
    t: T,
    dz: T,
    dv: T,
    /// Time accumulated in the open bin, s.
    bin_elapsed: T,
    /// The newest y of the open bin, with its time and Δz, Δv.
    bin_y: Option<Sample<T>>,
    /// No bin closes while a fit reads the ring ([`HoverInitializer::freeze`]).
    frozen: bool,
}

/// Linear fit of the centred residuals at one ω: (RSS, [c0, c1, c2, p, q]) with
/// r ≈ c0 + c1 u + c2 u² + p sin ωτ + q cos ωτ, u = τ/span.
type LinFit<T> = (T, SVector<T, 5>);

/// The normal equations Σ φφᵀ, Σ r·φ of the trend fit of r on φ = [1, u, u²]
/// (u = τ·`inv_span`) over `data` = (τ, r), and Σ r².
fn trend_normals<T: Real>(
    data: impl Iterator<Item = (T, T)>,
    inv_span: T,
) -> (SMatrix<T, 3, 3>, SVector<T, 3>, T) {
    let mut a = SMatrix::<T, 3, 3>::zeros();
    let mut b = SVector::<T, 3>::zeros();
    let mut rr = T::zero();
    for (tau, r) in data {
        let u = tau * inv_span;
        let phi = SVector::<T, 3>::new(T::one(), u, u * u);
        a.ger(T::one(), &phi, &phi, T::one());
        b.axpy(r, &phi, T::one());
        rr += r * r;
    }
    (a, b, rr)
}

/// The normal equations Σ φφᵀ, Σ r·φ of the fit of r on φ = [1, u, u², sin ωτ, cos ωτ]
/// (u = τ·`inv_span`) over `data` = (τ, r), given their [1, u, u²] block `a_trend` and
/// Σ r·[1, u, u²] `b_trend` over the same data (the trend fit's normal equations).
///
/// Those do not depend on ω, so only the 11 sums with sin or cos are formed here, each as a
/// rank-one update per sample would form it (`ger(1, φ, φ, 1)`: entry (i, j) gets φ_j·φ_i
/// added, in the order of the samples; `axpy(r, φ, 1)` likewise), so the result is the full
/// update's bit for bit (tested). The grid scan calls this once per frequency; it was 31 sums
/// a sample and most of a hover fit's cost (5.5 M instructions on the Cortex-M4F).
fn sinusoid_normals<T: Real>(
    data: impl Iterator<Item = (T, T)>,
    omega: T,
    inv_span: T,
    a_trend: &SMatrix<T, 3, 3>,
    b_trend: &SVector<T, 3>,
) -> (SMatrix<T, 5, 5>, SVector<T, 5>) {
    let zero = T::zero();
    let (mut s1, mut su, mut suu, mut ss) = (zero, zero, zero, zero);
    let (mut c1, mut cu, mut cuu, mut sc, mut cc) = (zero, zero, zero, zero, zero);
    let (mut rs, mut rc) = (zero, zero);
    for (tau, r) in data {
        let u = tau * inv_span;
        let uu = u * u;
        let (s, c) = (omega * tau).sincos();
        // φ_0 = 1: its products are exact.
        s1 = s + s1;
        su = u * s + su;
        suu = uu * s + suu;
        ss = s * s + ss;
        c1 = c + c1;
        cu = u * c + cu;
        cuu = uu * c + cuu;
        sc = s * c + sc;
        cc = c * c + cc;
        rs = r * s + rs;
        rc = r * c + rc;
    }
    let t = a_trend;
    #[rustfmt::skip]
    let a = SMatrix::<T, 5, 5>::new(
        t.m11, t.m12, t.m13, s1,  c1,
        t.m21, t.m22, t.m23, su,  cu,
        t.m31, t.m32, t.m33, suu, cuu,
        s1,    su,    suu,   ss,  sc,
        c1,    cu,    cuu,   sc,  cc,
    );
    (
        a,
        SVector::<T, 5>::new(b_trend.x, b_trend.y, b_trend.z, rs, rc),
    )
}

impl<T: Real, const W: usize> HoverInitializer<T, W> {
    /// The empty ring as one constant (all zero bytes): written by a `memset` in place.
    const EMPTY: [Sample<T>; W] = [Sample::ZERO; W];

    /// An empty initializer. Fails if the configuration is invalid or `W·dt < 1/f_min`
    /// (the window could never span one period of the lowest frequency).
    pub fn new(cfg: HoverInitConfig<T>) -> Result<Self, ConfigError> {
        Self::check(&cfg)?;
        Ok(Self::new_unchecked(cfg))
    }

    /// What [`Self::new`] checks.
    pub(crate) fn check(cfg: &HoverInitConfig<T>) -> Result<(), ConfigError> {
        cfg.validate()?;
        if T::from_count(W) * cfg.dt * cfg.f_min < T::one() {
            return Err(ConfigError::new(
                "f_min",
                cfg.f_min,
                ">= 1/(W dt), the window length",
            ));
        }
        Ok(())
    }

    /// [`Self::new`] with `cfg` already checked (infallible, so that it can be built in
    /// place).
    #[inline(always)]
    pub(crate) fn new_unchecked(cfg: HoverInitConfig<T>) -> Self {
        Self {
            cfg,
            buf: Self::EMPTY,
            head: 0,
            len: 0,
            t: T::zero(),
            dz: T::zero(),
            dv: T::zero(),
            bin_elapsed: T::zero(),
            bin_y: None,
            frozen: false,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &HoverInitConfig<T> {
        &self.cfg
    }

    /// Dates the samples held (and those to come) with a new range latency, s (in
    /// [0, 0.05]): each sample's time moves by the change δ and its Δz by −Δv·δ, the
    /// vehicle's motion over δ (its acceleration's part, ½a·δ² ≤ 1 mm at 5 m/s² and
    /// δ = 20 ms, is left out). A measured latency then refits the window it has, instead
    /// of waiting for a new one. An error changes nothing.
    pub fn set_latency(&mut self, latency: T) -> Result<(), ConfigError> {
        crate::estimation::check_latency("latency", latency)?;
        let d = latency - self.cfg.latency;
        let redate = |s: &mut Sample<T>| {
            s.t -= d;
            s.dz -= s.dv * d;
        };
        for s in self.buf.iter_mut() {
            redate(s);
        }
        if let Some(b) = self.bin_y.as_mut() {
            redate(b);
        }
        self.cfg.latency = latency;
        Ok(())
    }

    /// Forgets every sample.
    pub fn reset(&mut self) {
        self.head = 0;
        self.len = 0;
        self.t = T::zero();
        self.dz = T::zero();
        self.dv = T::zero();
        self.bin_elapsed = T::zero();
        self.bin_y = None;
        self.frozen = false;
    }

    /// Time spanned by the samples held, s (0 with fewer than two).
    pub fn span(&self) -> T {
        let mut it = self.chrono();
        match (it.next(), self.newest()) {
            (Some(a), Some(b)) => b.t - a.t,
            _ => T::zero(),
        }
    }

    fn newest(&self) -> Option<&Sample<T>> {
        let i = if self.head == 0 {
            W.checked_sub(1)?
        } else {
            self.head - 1
        };
        (self.len > 0).then(|| self.buf.get(i)).flatten()
    }

    /// Samples held (with or without y).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds one bin of exactly `cfg.dt`: `accel` (m/s², gravity removed) acted over it, then
    /// `y` (relative distance, m, `None` if missing) was measured. The same as
    /// [`HoverInitializer::push_timed`] with dt = `cfg.dt`. Bad input is refused and nothing
    /// changes.
    pub fn push(&mut self, accel: T, y: Option<T>) -> Result<(), InputError> {
        self.push_timed(self.cfg.dt, accel, y)
    }

    /// Adds one control period of length `dt` (s): `accel` (m/s², gravity removed) acted
    /// over it, then `y` (relative distance, m, `None` if missing) was measured. Mirrors the
    /// filter's `predict(dt, accel)` then `update(y)`.
    ///
    /// Δz, Δv are integrated exactly (zero-order hold) at the control rate, and the clock
    /// accumulates the real dt. A bin of nominal length `cfg.dt` closes at the tick nearest
    /// to its nominal end (when the time in it reaches `cfg.dt − dt/2`); the bin's sample is
    /// its newest y **at the time that y was measured** (with Δz there), so the fit uses
    /// the real sample times whatever the control rate (a bin of 0.06 s at dt = 0.02, or
    /// five f32 steps of 0.01 summing to 0.049999997, are no longer taken for 0.05 s).
    /// Bad input is refused and nothing changes.
    pub fn push_timed(&mut self, dt: T, accel: T, y: Option<T>) -> Result<(), InputError> {
        crate::error::check_dt(dt)?;
        check_input("accel", accel)?;
        if let Some(y) = y {
            check_input("rel_distance", y)?;
        }
        self.dz += self.dv * dt + lit::<T>(0.5) * accel * dt * dt;
        self.dv += accel * dt;
        self.t += dt;
        self.bin_elapsed += dt;
        if let Some(y) = y {
            let tau = self.cfg.latency;
            self.bin_y = Some(Sample {
                t: self.t - tau,
                y: Some(y),
                dz: self.dz - self.dv * tau + lit::<T>(0.5) * accel * tau * tau,
                dv: self.dv - accel * tau,
            });
        }
        // The first tick at or past the nominal length (to a rounding tolerance of dt/1000,
        // so that five f32 steps of 0.01 close a 0.05 s bin): bins are never shorter than
        // `cfg.dt`, so W bins always span at least W·`cfg.dt`.
        if self.frozen || self.bin_elapsed < self.cfg.dt - dt * lit(1e-3) {
            return Ok(());
        }
        let sample = self.bin_y.take().unwrap_or(Sample {
            t: self.t,
            y: None,
            dz: self.dz,
            dv: self.dv,
        });
        self.bin_elapsed = T::zero();
        if let Some(slot) = self.buf.get_mut(self.head) {
            *slot = sample;
            self.head = if self.head + 1 >= W { 0 } else { self.head + 1 };
            self.len = (self.len + 1).min(W);
            if self.head == 0 {
                self.rebase();
            }
        }
        Ok(())
    }

    /// Moves the origin of the clock and of Δz, Δv to the oldest sample (every W bins), so
    /// that t, Δz and Δv stay bounded however long the hover lasts (f32 keeps its
    /// resolution). The fit is unchanged: a constant and a linear trend are part of it.
    fn rebase(&mut self) {
        let Some(o) = self.chrono().next().copied() else {
            return;
        };
        let shift = |s: &mut Sample<T>| {
            s.dz -= o.dz + o.dv * (s.t - o.t);
            s.dv -= o.dv;
            s.t -= o.t;
        };
        for s in self.buf.iter_mut() {
            shift(s);
        }
        if let Some(b) = self.bin_y.as_mut() {
            shift(b);
        }
        self.dz -= o.dz + o.dv * (self.t - o.t);
        self.dv -= o.dv;
        self.t -= o.t;
    }

    /// The samples held, oldest first.
    fn chrono(&self) -> impl Iterator<Item = &Sample<T>> + '_ {
        let full = self.len >= W;
        // head < W always, so the split succeeds; when not full, entries 0..len are in order.
        let (a, b) = self
            .buf
            .split_at_checked(self.head)
            .unwrap_or((&self.buf, &[]));
        b.iter()
            .take(if full { W } else { 0 })
            .chain(a.iter().take(self.len))
    }

    /// (τ, y − Δz) of the samples with a measurement, oldest first; τ = t − `now` is the
    /// real time of the sample relative to `now` on the initializer's clock (the last
    /// [`HoverInitializer::push_timed`] when a fit starts). (Out of line on a firmware
    /// target: the iterator's construction, inlined at each of the fit's passes, cost more
    /// text than the call.)
    #[cfg_attr(feature = "small-code", inline(never))]
    fn valid_at(&self, now: T) -> impl Iterator<Item = (T, T)> + '_ {
        self.chrono()
            .filter_map(move |s| s.y.map(|y| (s.t - now, y - s.dz)))
    }

    /// Fits the initial state from the samples held (see the module docs): a [`FitJob`]
    /// run to its end at once. Its x0 is dated at the last push (`age` 0).
    pub fn fit(&self) -> Result<HoverFit<T>, HoverInitError> {
        let mut job = FitJob::new(self)?;
        loop {
            if let Some(done) = job.advance(self, usize::MAX) {
                return done;
            }
        }
    }

    /// Holds the samples a [`FitJob`] reads (`true`) or releases them (`false`). While
    /// frozen, [`HoverInitializer::push_timed`] goes on integrating Δz, Δv and dating the
    /// newest y, but closes no bin, so neither the ring nor its clock's origin changes
    /// under the fit; released, the open bin closes at the next push (one bin as long as
    /// the freeze, holding its newest y).
    pub fn freeze(&mut self, frozen: bool) {
        self.frozen = frozen;
    }

    /// `true` while [`HoverInitializer::freeze`] holds the samples.
    pub fn is_frozen(&self) -> bool {
        self.frozen
    }
}

/// What a fit's first two passes over the frozen window give, fixed for the rest of it:
/// the window's clock, Δz and Δv when the fit started, the sample count and mean, the
/// span, the trend fit's normal equations and the scan's grid.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Basis<T: Real> {
    now: T,
    dz: T,
    dv: T,
    n: usize,
    mean: T,
    tau_min: T,
    span: T,
    inv_span: T,
    a_trend: SMatrix<T, 3, 3>,
    b_trend: SVector<T, 3>,
    rr: T,
    rss0: T,
    w_min: T,
    step: T,
    count: usize,
}

/// The Gauss–Newton normal equations JᵀJ, Jᵀe and the residual sum Σe² at one θ.
type Normals<T> = (SMatrix<T, 6, 6>, SVector<T, 6>, T);

/// Where a [`FitJob`] is: each variant is a piece of work of one pass over the window.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage<T: Real> {
    /// The trend-only fit (RSS₀), whose normal equations every sinusoid fit shares.
    Trend,
    /// The coarse scan (step 1 of the module docs), at grid point `next`; the best so far.
    Scan {
        next: usize,
        best: Option<(usize, T)>,
    },
    /// The parabolic refinement (step 2) around grid point `ib`: the RSS at its lower
    /// and upper neighbours once formed.
    Refine {
        ib: usize,
        rss_b: T,
        rm: Option<T>,
        rp: Option<T>,
    },
    /// Gauss–Newton (step 2) at θ (RSS `rss`), `iter` steps taken; `at` = the normal
    /// equations at θ once formed.
    Newton {
        iter: u8,
        theta: SVector<T, 6>,
        rss: T,
        at: Option<Normals<T>>,
    },
    /// The residuals' lag-1 autocorrelation at the final θ (steps 3–4 begin).
    Autocorrelation {
        theta: SVector<T, 6>,
        at: Normals<T>,
    },
    /// The first pass of the integrated-accelerometer sandwich.
    Sandwich {
        theta: SVector<T, 6>,
        at: Normals<T>,
        rho: T,
    },
    /// Its second pass; `sums` = the first pass's (A, B) (`None` without accelerometer
    /// noise).
    SandwichSecond {
        theta: SVector<T, 6>,
        at: Normals<T>,
        rho: T,
        sums: Option<(SVector<T, 6>, SVector<T, 6>)>,
    },
    /// The covariance (`jkj` = the sandwich JᵀKJ), the significance tests and the state.
    Finish {
        theta: SVector<T, 6>,
        at: Normals<T>,
        rho: T,
        jkj: SMatrix<T, 6, 6>,
    },
}

/// The fit of [`HoverInitializer::fit`] done a few passes over the window at a time
/// ([`FitJob::advance`]), so that a control loop can spread it over its steps (the Lander
/// does with `LanderConfig::fit_passes_per_step` ≥ 1). A pass is one sum over the window's
/// samples: the trend fit, one frequency of the coarse scan (a sine, a cosine and 11 sums
/// a sample), one of the refinement's three fits, one Gauss–Newton normal-equation sum (a
/// 6×6 rank-one update a sample) or one of the covariance's three; the default window of
/// the Lander (12.5 s, 250 samples, 57 frequencies) takes about 70. On a Cortex-M4F a pass
/// is about 50 000–100 000 instructions; the whole fit in one step, 4.9 million (29 ms at
/// 168 MHz). The samples
/// must not change while it runs ([`HoverInitializer::freeze`]): the x0 it gives is dated
/// at the push before [`FitJob::new`], and the fit says how far that is behind the last
/// push ([`HoverFit::age`]). Run to its end on the same samples it gives
/// [`HoverInitializer::fit`]'s result bit for bit (the same operations in the same order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitJob<T: Real> {
    basis: Basis<T>,
    stage: Stage<T>,
}

/// r ≈ c0 + c1·u + c2·u² + p·sin ωτ + q·cos ωτ at θ = (c0, c1, c2, p, q, ω) and its
/// Jacobian in θ.
fn model<T: Real>(inv_span: T, theta: &SVector<T, 6>, tau: T) -> (T, SVector<T, 6>) {
    let u = tau * inv_span;
    let (s, c) = (theta.b * tau).sincos();
    let f = theta.x + theta.y * u + theta.z * u * u + theta.w * s + theta.a * c;
    let j = SVector::<T, 6>::new(T::one(), u, u * u, s, c, tau * (theta.w * c - theta.a * s));
    (f, j)
}

impl<T: Real> FitJob<T> {
    /// Starts a fit of the samples `init` holds: the first pass (the count and mean of the
    /// samples with a measurement, the span). Fails as [`HoverInitializer::fit`] does when there are too few
    /// samples or they span too short a time.
    pub fn new<const W: usize>(init: &HoverInitializer<T, W>) -> Result<Self, HoverInitError> {
        let cfg = &init.cfg;
        let now = init.t;
        let (n, mean, tau_min) = init
            .valid_at(now)
            .fold((0usize, T::zero(), T::zero()), |(n, m, t), (tau, r)| {
                (n + 1, m + r, t.min(tau))
            });
        if n < cfg.min_samples {
            return Err(HoverInitError::TooFewSamples {
                have: n,
                need: cfg.min_samples,
            });
        }
        let mean = mean / T::from_count(n);
        let span = -tau_min;
        let need = T::one() / cfg.f_min;
        if span < need {
            return Err(HoverInitError::WindowTooShort {
                span: to_f64(span),
                need: to_f64(need),
            });
        }
        // The polynomial part in the scaled time u = τ/span ∈ [−1, 0] (conditioning, f32).
        let inv_span = T::one() / span;

        // The coarse scan's grid.
        let w_min = T::two_pi() * cfg.f_min;
        let w_max = T::two_pi() * cfg.f_max;
        let fine = T::two_pi() / (lit::<T>(4.0) * span);
        let count_f = ((w_max - w_min) / fine).ceil() + T::one();
        let count = if count_f >= T::from_count(cfg.max_grid) {
            cfg.max_grid
        } else {
            // count_f is a small positive integer here (< max_grid).
            count_f.to_count()
        }
        .max(3);
        let step = (w_max - w_min) / T::from_count(count - 1);
        Ok(Self {
            basis: Basis {
                now,
                dz: init.dz,
                dv: init.dv,
                n,
                mean,
                tau_min,
                span,
                inv_span,
                a_trend: SMatrix::zeros(),
                b_trend: SVector::zeros(),
                rr: T::zero(),
                rss0: T::zero(),
                w_min,
                step,
                count,
            },
            stage: Stage::Trend,
        })
    }

    /// Goes on for `passes` passes over the window (at least one; a pass is the trend
    /// fit, one frequency of the scan, one of the refinement's three fits, one
    /// Gauss–Newton normal-equation sum, or one of the covariance's three passes) and returns the result once the fit is done, `None`
    /// while it is not. `init` must hold the samples the job started on
    /// ([`HoverInitializer::freeze`]); x0 is dated at the job's start and
    /// [`HoverFit::age`] says how long before `init`'s last push that is.
    pub fn advance<const W: usize>(
        &mut self,
        init: &HoverInitializer<T, W>,
        passes: usize,
    ) -> Option<Result<HoverFit<T>, HoverInitError>> {
        let mut spent = 0;
        loop {
            // The last piece is called from here, not from `piece`: its frame and
            // `piece`'s are siblings (the firmware's stack).
            if let Stage::Finish {
                theta,
                at,
                rho,
                jkj,
            } = self.stage
            {
                return Some(self.finish(init, theta, at, rho, &jkj));
            }
            let (cost, done) = self.piece(init);
            if done.is_some() {
                return done;
            }
            spent += cost;
            if spent >= passes {
                return None;
            }
        }
    }

    /// (τ, r − mean) of the job's samples.
    fn data<'a, const W: usize>(
        &self,
        init: &'a HoverInitializer<T, W>,
    ) -> impl Iterator<Item = (T, T)> + 'a {
        let mean = self.basis.mean;
        init.valid_at(self.basis.now)
            .map(move |(tau, r)| (tau, r - mean))
    }

    fn grid(&self, i: usize) -> T {
        self.basis.w_min + self.basis.step * T::from_count(i)
    }

    /// The least-squares fit of r on φ = [1, u, u², sin ωτ, cos ωτ] at one ω
    /// (`sinusoid_normals`: the trend fit's sums are its ω-independent block).
    fn lin<const W: usize>(&self, init: &HoverInitializer<T, W>, omega: T) -> Option<LinFit<T>> {
        let b = &self.basis;
        let (a, v) = sinusoid_normals(self.data(init), omega, b.inv_span, &b.a_trend, &b.b_trend);
        let th = Cholesky::new(a)?.solve(&v);
        let rss = b.rr - v.dot(&th);
        rss.is_finite().then_some((rss, th))
    }

    /// Jacobian normal equations and residual sum at θ.
    fn gn<const W: usize>(
        &self,
        init: &HoverInitializer<T, W>,
        theta: &SVector<T, 6>,
    ) -> Normals<T> {
        let mut a = SMatrix::<T, 6, 6>::zeros();
        let mut b = SVector::<T, 6>::zeros();
        let mut rr = T::zero();
        for (tau, r) in self.data(init) {
            let (f, j) = model(self.basis.inv_span, theta, tau);
            let e = r - f;
            a.ger(T::one(), &j, &j, T::one());
            b.axpy(e, &j, T::one());
            rr += e * e;
        }
        (a, b, rr)
    }

    /// One piece of work: (its passes over the window, the result if the fit ended).
    #[inline(never)]
    fn piece<const W: usize>(
        &mut self,
        init: &HoverInitializer<T, W>,
    ) -> (usize, Option<Result<HoverFit<T>, HoverInitError>>) {
        let count = self.basis.count;
        match self.stage {
            // Trend-only fit (RSS₀): constant, velocity and bias parabola. Its normal
            // equations are also the ω-independent block of every sinusoid fit.
            Stage::Trend => {
                let b = &mut self.basis;
                let mean = b.mean;
                let data = init.valid_at(b.now).map(move |(tau, r)| (tau, r - mean));
                let (a_trend, b_trend, rr) = trend_normals(data, b.inv_span);
                let Some(chol) = Cholesky::new(a_trend) else {
                    return (1, Some(Err(HoverInitError::Singular)));
                };
                let th = chol.solve(&b_trend);
                (b.a_trend, b.b_trend, b.rr) = (a_trend, b_trend, rr);
                b.rss0 = rr - b_trend.dot(&th);
                self.stage = Stage::Scan {
                    next: 0,
                    best: None,
                };
                (1, None)
            }
            // 1. Coarse scan.
            Stage::Scan { next, best } if next < count => {
                let mut best = best;
                if let Some((rss, _)) = self.lin(init, self.grid(next)) {
                    if best.is_none_or(|(_, b)| rss < b) {
                        best = Some((next, rss));
                    }
                }
                self.stage = Stage::Scan {
                    next: next + 1,
                    best,
                };
                (1, None)
            }
            Stage::Scan { best, .. } => match best {
                None => (0, Some(Err(HoverInitError::Singular))),
                Some((ib, _)) if ib == 0 || ib + 1 >= count => (
                    0,
                    Some(Err(HoverInitError::PeakAtBandEdge {
                        frequency: to_f64(self.grid(ib) / T::two_pi()),
                    })),
                ),
                Some((ib, rss_b)) => {
                    self.stage = Stage::Refine {
                        ib,
                        rss_b,
                        rm: None,
                        rp: None,
                    };
                    (0, None)
                }
            },
            // 2. Parabolic refinement, then Gauss–Newton.
            Stage::Refine {
                ib,
                rss_b,
                rm: None,
                rp,
            } => {
                let Some((rm, _)) = self.lin(init, self.grid(ib - 1)) else {
                    return (1, Some(Err(HoverInitError::Singular)));
                };
                self.stage = Stage::Refine {
                    ib,
                    rss_b,
                    rm: Some(rm),
                    rp,
                };
                (1, None)
            }
            Stage::Refine {
                ib,
                rss_b,
                rm,
                rp: None,
            } => {
                let Some((rp, _)) = self.lin(init, self.grid(ib + 1)) else {
                    return (1, Some(Err(HoverInitError::Singular)));
                };
                self.stage = Stage::Refine {
                    ib,
                    rss_b,
                    rm,
                    rp: Some(rp),
                };
                (1, None)
            }
            Stage::Refine {
                ib,
                rss_b,
                rm: Some(rm),
                rp: Some(rp),
            } => {
                let den = rm - lit::<T>(2.0) * rss_b + rp;
                let half = lit::<T>(0.5);
                let delta = if den > T::zero() {
                    (half * (rm - rp) / den).max(-half).min(half)
                } else {
                    T::zero()
                };
                let omega = self.grid(ib) + delta * self.basis.step;
                let Some((rss, th)) = self.lin(init, omega) else {
                    return (1, Some(Err(HoverInitError::Singular)));
                };
                // θ = (c0, c1, c2, p, q, ω).
                self.stage = Stage::Newton {
                    iter: 0,
                    theta: SVector::<T, 6>::new(th.x, th.y, th.z, th.w, th.a, omega),
                    rss,
                    at: None,
                };
                (1, None)
            }
            Stage::Newton {
                theta,
                rss,
                at: None,
                iter,
            } => {
                self.stage = Stage::Newton {
                    iter,
                    theta,
                    rss,
                    at: Some(self.gn(init, &theta)),
                };
                (1, None)
            }
            // A step is kept only if it lowers the RSS; at most five. The normal equations
            // at the final θ are those formed last (at the θ kept).
            Stage::Newton {
                iter,
                theta,
                rss,
                at: Some(at),
            } => {
                let (a, b, _) = at;
                let Some(chol) = Cholesky::new(a) else {
                    self.end_newton(theta, at);
                    return (0, None);
                };
                let cand = theta + chol.solve(&b);
                let at_cand = self.gn(init, &cand);
                let rss_c = at_cand.2;
                self.stage = if rss_c.is_finite() && rss_c < rss {
                    if iter + 1 >= 5 {
                        Stage::Autocorrelation {
                            theta: cand,
                            at: at_cand,
                        }
                    } else {
                        Stage::Newton {
                            iter: iter + 1,
                            theta: cand,
                            rss: rss_c,
                            at: Some(at_cand),
                        }
                    }
                } else {
                    Stage::Autocorrelation { theta, at }
                };
                (1, None)
            }
            Stage::Autocorrelation { theta, at } => {
                let rho = self.autocorrelation(init, &theta);
                self.stage = Stage::Sandwich { theta, at, rho };
                (1, None)
            }
            Stage::Sandwich { theta, at, rho } => {
                let qa = init.cfg.accel_density * init.cfg.accel_density;
                let sums = (qa > T::zero()).then(|| self.sandwich_sums(init, &theta));
                self.stage = Stage::SandwichSecond {
                    theta,
                    at,
                    rho,
                    sums,
                };
                (1, None)
            }
            Stage::SandwichSecond {
                theta,
                at,
                rho,
                sums,
            } => {
                let jkj =
                    sums.map_or_else(SMatrix::zeros, |sums| self.sandwich(init, &theta, sums));
                self.stage = Stage::Finish {
                    theta,
                    at,
                    rho,
                    jkj,
                };
                (1, None)
            }
            // Done in `advance`.
            Stage::Finish { .. } => (0, None),
        }
    }

    /// Gauss–Newton ends at θ with its normal equations `at` (a singular system). Out of
    /// line: written in place, the compiler copied θ and `at` within `self.stage` through
    /// `memmove` (1.5 KB of a firmware's text for this one copy).
    #[inline(never)]
    fn end_newton(&mut self, theta: SVector<T, 6>, at: Normals<T>) {
        self.stage = Stage::Autocorrelation { theta, at };
    }

    /// The lag-1 autocorrelation ρ of the residuals at θ, clamped to [0, 0.99].
    ///
    /// Residuals are not white (integrated accelerometer noise, unmodelled motion): σ̂² is
    /// scaled by the AR(1) variance-inflation factor (1 + ρ)/(1 − ρ), i.e. the effective
    /// sample size is used.
    fn autocorrelation<const W: usize>(
        &self,
        init: &HoverInitializer<T, W>,
        theta: &SVector<T, 6>,
    ) -> T {
        let (mut num, mut den2, mut prev) = (T::zero(), T::zero(), None);
        for (tau, r) in self.data(init) {
            let e = r - model(self.basis.inv_span, theta, tau).0;
            if let Some(p) = prev {
                num += e * p;
            }
            den2 += e * e;
            prev = Some(e);
        }
        if den2 > T::zero() {
            (num / den2).max(T::zero()).min(lit(0.99))
        } else {
            T::zero()
        }
    }

    /// The sandwich's first pass: A = Σ J_i·(u_i − u_0), B = Σ J_i (see `finish`).
    fn sandwich_sums<const W: usize>(
        &self,
        init: &HoverInitializer<T, W>,
        theta: &SVector<T, 6>,
    ) -> (SVector<T, 6>, SVector<T, 6>) {
        let (mut a_sum, mut b_sum) = (SVector::<T, 6>::zeros(), SVector::<T, 6>::zeros());
        for (tau, _) in self.data(init) {
            let j = model(self.basis.inv_span, theta, tau).1;
            a_sum.axpy(tau - self.basis.tau_min, &j, T::one());
            b_sum += j;
        }
        (a_sum, b_sum)
    }

    /// The integrated-accelerometer sandwich JᵀKJ at θ from the first pass's `sums`
    /// (see the module docs): its second pass.
    ///
    /// JᵀKJ in O(n): K(u, v) = ∫₀^min(u,v) (u − s)(v − s) ds, so
    /// JᵀKJ = q_a² ∫ G(s) G(s)ᵀ ds with G(s) = Σ_{u_i > s} J_i·(u_i − s), linear in s
    /// between consecutive sample times: G = A − σB on each interval (σ from its start,
    /// A = Σ J_i(u_i − s₁), B = Σ J_i over the samples still ahead), integrated exactly.
    #[inline(never)]
    fn sandwich<const W: usize>(
        &self,
        init: &HoverInitializer<T, W>,
        theta: &SVector<T, 6>,
        sums: (SVector<T, 6>, SVector<T, 6>),
    ) -> SMatrix<T, 6, 6> {
        let (mut a_sum, mut b_sum) = sums;
        let tau_min = self.basis.tau_min;
        let half = lit::<T>(0.5);
        let mut jkj = SMatrix::<T, 6, 6>::zeros();
        let mut s1 = T::zero();
        let third: T = lit(1.0 / 3.0);
        for (tau, _) in self.data(init) {
            let u = tau - tau_min;
            let d = u - s1;
            if d > T::zero() {
                let a = a_sum - b_sum * s1;
                let ab = a * b_sum.transpose();
                jkj += a * a.transpose() * d - (ab + ab.transpose()) * (half * d * d)
                    + b_sum * b_sum.transpose() * (third * d * d * d);
            }
            let j = model(self.basis.inv_span, theta, tau).1;
            a_sum.axpy(-u, &j, T::one());
            b_sum -= j;
            s1 = u;
        }
        jkj * (init.cfg.accel_density * init.cfg.accel_density)
    }

    /// 3–4: the covariance, the significance tests and the state at the final θ, whose
    /// normal equations are `at`, with the residuals' autocorrelation `rho` and the
    /// sandwich `jkj` (no pass over the window).
    #[inline(never)]
    fn finish<const W: usize>(
        &self,
        init: &HoverInitializer<T, W>,
        theta: SVector<T, 6>,
        at: Normals<T>,
        rho: T,
        jkj: &SMatrix<T, 6, 6>,
    ) -> Result<HoverFit<T>, HoverInitError> {
        let cfg = &init.cfg;
        let Basis {
            n,
            mean,
            span,
            inv_span,
            rss0,
            ..
        } = self.basis;
        let half = lit::<T>(0.5);
        let omega = theta.b;
        let (jtj, _, rss_final) = at;
        let rss = rss_final.max(T::zero());

        // 4. State and covariance at the job's start. The bias: Δz carries ½·b·τ² more
        // than z does, so r's curvature is c2/span² = −b/2.
        let two: T = lit(2.0);
        let x0 = PlatformVector::<T>::new(
            theta.x + mean + self.basis.dz,
            theta.y * inv_span + self.basis.dv,
            -theta.a,
            -theta.w,
            omega,
            -two * theta.z * inv_span * inv_span,
        );
        let nf = T::from_count(n);
        let sigma2 = rss / (nf - lit(6.0)) * (T::one() + rho) / (T::one() - rho);
        let jtj_inv = Cholesky::new(jtj)
            .ok_or(HoverInitError::Singular)?
            .inverse();
        let qa = cfg.accel_density * cfg.accel_density;
        // With the integrated-accelerometer sandwich (`sandwich`); the sandwich's covariance
        // J⁻¹·K·J⁻¹ is also cov_h0's (below): formed once, the same products.
        let sandwich_cov = jtj_inv * jkj * jtj_inv;
        let cov = jtj_inv * sigma2 + sandwich_cov;

        // 3. Significance, twice: the classical F statistic of the sinusoid against the
        // trend-only fit, F = ((RSS₀ − RSS)/2)/(RSS/(n − 5)), which assumes white
        // residuals; and the Wald statistic ½·[p q] Cov_pq⁻¹ [p q]ᵀ with the covariance
        // under "no sinusoid" (white σ² plus the sandwich), which includes the doubly integrated accelerometer noise — red noise that
        // puts apparent "peaks" at low frequencies over a still deck. Both must reach
        // `min_f_stat` (the Wald form is ≈ F for white residuals); the smaller is reported.
        let f_classic = ((rss0 - rss) * half) / (rss / (nf - lit(5.0)));
        let pq = SVector::<T, 2>::new(theta.w, theta.a);
        // Under "no sinusoid" the residuals are range noise (white, σ² ≤ RSS/(n − 6)) plus
        // the integrated accelerometer noise: no AR(1) factor here (residual colour beyond
        // the accelerometer's is deck motion, i.e. signal).
        let cov_h0 = jtj_inv * (rss / (nf - lit(6.0))) + sandwich_cov;
        // (Element access by `get`, not `fixed_view`: no bounds assertion to prove away.)
        let el = |i: usize, j: usize| cov_h0.get((i, j)).copied().unwrap_or(T::zero());
        let cpq = SMatrix::<T, 2, 2>::new(el(3, 3), el(3, 4), el(4, 3), el(4, 4));
        let f_wald = Cholesky::new(cpq).map_or(f_classic, |ch| half * pq.dot(&ch.solve(&pq)));
        let f_stat = if f_wald < f_classic {
            f_wald
        } else {
            f_classic
        };
        let f_ok = f_stat >= cfg.min_f_stat; // false for NaN; +Inf (noise-free data) passes
        if !f_ok {
            return Err(HoverInitError::NoClearPeak {
                f_stat: to_f64(f_stat),
            });
        }

        // x = G θ + const (see x0 above).
        // (`new` takes the 36 entries row by row: no slice, no length check to panic.)
        let (o, z) = (T::one(), T::zero());
        let (is, bb) = (inv_span, -two * inv_span * inv_span);
        #[rustfmt::skip]
        let g = PlatformMatrix::<T>::new(
            o, z, z, z, z, z,
            z, is, z, z, z, z,
            z, z, z, z, -o, z,
            z, z, z, -o, z, z,
            z, z, z, z, z, o,
            z, z, bb, z, z, z,
        );
        let k2 = cfg.p0_inflation * cfg.p0_inflation;
        let mut p0 = g * cov * g.transpose() * k2;
        // Accelerometer noise integrated over the window (continuous white-noise
        // acceleration over the span, the (z, ż) block of NoiseDensities::process_noise):
        // the error of extrapolating the random walk to t_now. An upper bound: the fitted
        // trend removes part of it.
        let s2 = span * span;
        p0.fixed_view_mut::<2, 2>(0, 0)
            .add_assign(&SMatrix::<T, 2, 2>::new(
                qa * s2 * span / lit(3.0),
                qa * s2 * half,
                qa * s2 * half,
                qa * span,
            ));
        let p0 = (p0 + p0.transpose()) * half;
        let finite = x0.iter().chain(p0.iter()).all(|v| v.is_finite());
        if !finite || Cholesky::new(p0).is_none() {
            return Err(HoverInitError::Singular);
        }
        // How far the job's start is behind the last push, and what the accelerometer did
        // in between (no bin closed meanwhile, so no rebase moved the origin).
        let age = init.t - self.basis.now;
        let gap_dv = init.dv - self.basis.dv;
        Ok(HoverFit {
            x0,
            p0,
            rms_residual: (rss / nf).sqrt(),
            f_stat,
            samples: n,
            age,
            gap_dz: init.dz - self.basis.dz - self.basis.dv * age,
            gap_dv,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full normal equations by a rank-one update per sample, as the fit formed them
    /// before `sinusoid_normals`.
    fn full<T: Real>(data: &[(T, T)], omega: T, inv_span: T) -> (SMatrix<T, 5, 5>, SVector<T, 5>) {
        let mut a = SMatrix::<T, 5, 5>::zeros();
        let mut b = SVector::<T, 5>::zeros();
        for &(tau, r) in data {
            let u = tau * inv_span;
            let (s, c) = (omega * tau).sincos();
            let phi = SVector::<T, 5>::new(T::one(), u, u * u, s, c);
            a.ger(T::one(), &phi, &phi, T::one());
            b.axpy(r, &phi, T::one());
        }
        (a, b)
    }

    fn check<T: Real>(seed: u64) {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let span = 5.0 + 55.0 * next();
        let n = 100 + (next() * 156.0) as usize;
        let data: [(T, T); 256] = core::array::from_fn(|k| {
            let tau = -span * (1.0 - k as f64 / n as f64);
            (lit(tau), lit(0.3 * (next() - 0.5)))
        });
        let data = &data[..n];
        let inv_span = T::one() / lit(span);
        let (at, bt, _) = trend_normals(data.iter().copied(), inv_span);
        for k in 0..20 {
            let omega: T = lit(0.3 + 0.6 * k as f64);
            let (a, b) = sinusoid_normals(data.iter().copied(), omega, inv_span, &at, &bt);
            let (af, bf) = full(data, omega, inv_span);
            for (x, y) in a.iter().chain(b.iter()).zip(af.iter().chain(bf.iter())) {
                assert!(
                    x == y && x.is_sign_negative() == y.is_sign_negative(),
                    "seed {seed}, omega {k}: {a} {b} vs {af} {bf}"
                );
            }
        }
    }

    #[test]
    fn sinusoid_normals_are_the_full_rank_one_updates_bit_for_bit() {
        for seed in 1..40 {
            check::<f64>(seed);
            check::<f32>(seed);
        }
    }
}
