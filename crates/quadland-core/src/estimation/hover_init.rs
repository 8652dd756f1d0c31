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
//! integration as the filter: Δz += Δv·dt + ½a·dt², Δv += a·dt). With τ_k = t_k − t_last ≤ 0
//! and z(t) = z(t_last) − Δz_last + Δz(t) + (linear drift), eq. (3) with n = 1 gives
//!
//! r_k = y_k − Δz_k = c0 + c1·τ_k − (x4·sin ωτ_k + x3·cos ωτ_k),
//!
//! where x3 = z_d and x4 = A cos(ωt + φ) at the last sample (so that z_d(τ) =
//! x3 cos ωτ + x4 sin ωτ), c0 = x1 − Δz_last and c1 = x2 − Δv_last.
//!
//! 1. For ω on a grid over the band [2π f_min, 2π f_max] with step 2π/(4·span), the linear
//!    least-squares fit of r on [1, τ, sin ωτ, cos ωτ] gives a residual sum of squares;
//!    the minimum is the periodogram peak (a Lomb–Scargle-like scan that tolerates
//!    missing samples).
//! 2. The minimum is refined by parabolic interpolation of the RSS over its two
//!    neighbours, then by a few Gauss–Newton steps on (c0, c1, x3, x4, ω) jointly (a step
//!    is kept only if it lowers the RSS).
//! 3. The peak must be clear: the F statistic of the sinusoid against the trend-only fit,
//!    F = ((RSS₀ − RSS)/2)/(RSS/(n − 4)), must reach `min_f_stat`, and the peak must not
//!    sit on the band edge.
//! 4. x0 = [c0 + Δz_last, c1 + Δv_last, x3, x4, ω] (heights relative to the platform's mean
//!    height, as the sinusoid has zero mean), and P0 = `p0_inflation`² · σ̂²(JᵀJ)⁻¹, the
//!    Gauss–Newton covariance of the fit mapped to x, with σ̂² = RSS/(n − 5)·(1 + ρ)/(1 − ρ)
//!    where ρ ∈ [0, 0.99] is the lag-1 autocorrelation of the residuals (the AR(1)
//!    effective-sample-size correction for correlated residuals). The inflation
//!    (default 3) covers what the white-residual model ignores (slow platform variation,
//!    correlated residuals). The accelerometer noise integrated into Δz over the window
//!    (span T) is added to the (z, ż) block as q_a²·[[T³/3, T²/2], [T²/2, T]]: without it
//!    the filter starts over-confident in z, ż and its NIS gate can lock out every
//!    measurement.

use crate::error::{ConfigError, InputError, check_input, check_positive};
use crate::estimation::{PlatformMatrix, PlatformVector};
use crate::scalar::{Real, lit, to_f64};
use core::fmt;
use core::ops::AddAssign;
use nalgebra::{Cholesky, SMatrix, SVector};

/// Sample period of the hover window handed to the initializer, s (20 Hz).
pub const HOVER_INIT_DT: f64 = 0.05;
/// Capacity of the hover window, samples: 256 at 20 Hz = 12.8 s.
pub const HOVER_INIT_CAPACITY: usize = 256;

/// Configuration of [`HoverInitializer`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HoverInitConfig<T> {
    /// Sample period, s (> 0). Samples are assumed evenly spaced (a missing y is `None`).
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
                lit::<T>(self.min_samples as f64),
                ">= 8",
            ));
        }
        check_positive("min_f_stat", self.min_f_stat)?;
        if !(self.p0_inflation.is_finite() && self.p0_inflation >= T::one()) {
            return Err(ConfigError::new(
                "p0_inflation",
                self.p0_inflation,
                "finite and >= 1",
            ));
        }
        if self.max_grid < 3 {
            return Err(ConfigError::new(
                "max_grid",
                lit::<T>(self.max_grid as f64),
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
    /// x0 = [z, ż, s, c, ω] at the last sample.
    pub x0: PlatformVector<T>,
    /// P0 (symmetric positive definite).
    pub p0: PlatformMatrix<T>,
    /// RMS of the fit residuals, m (an estimate of the relative-distance noise).
    pub rms_residual: T,
    /// F statistic of the peak.
    pub f_stat: T,
    /// Valid samples used.
    pub samples: usize,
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
    k: u32,
    y: Option<T>,
    dz: T,
}

/// Accumulates up to `W` hover samples (a ring: the newest `W` are kept) and fits the
/// initial UKF state (see the module docs).
#[derive(Debug, Clone)]
pub struct HoverInitializer<T: Real, const W: usize> {
    cfg: HoverInitConfig<T>,
    buf: [Sample<T>; W],
    head: usize,
    len: usize,
    k: u32,
    dz: T,
    dv: T,
}

/// Linear fit of the centred residuals at one ω: (RSS, [c0, c1, p, q]) with
/// r ≈ c0 + c1 τ + p sin ωτ + q cos ωτ.
type LinFit<T> = (T, SVector<T, 4>);

impl<T: Real, const W: usize> HoverInitializer<T, W> {
    /// An empty initializer. Fails if the configuration is invalid or `W·dt < 1/f_min`
    /// (the window could never span one period of the lowest frequency).
    pub fn new(cfg: HoverInitConfig<T>) -> Result<Self, ConfigError> {
        cfg.validate()?;
        if lit::<T>(W as f64) * cfg.dt * cfg.f_min < T::one() {
            return Err(ConfigError::new(
                "f_min",
                cfg.f_min,
                ">= 1/(W dt), the window length",
            ));
        }
        let zero = Sample {
            k: 0,
            y: None,
            dz: T::zero(),
        };
        Ok(Self {
            cfg,
            buf: [zero; W],
            head: 0,
            len: 0,
            k: 0,
            dz: T::zero(),
            dv: T::zero(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &HoverInitConfig<T> {
        &self.cfg
    }

    /// Forgets every sample.
    pub fn reset(&mut self) {
        self.head = 0;
        self.len = 0;
        self.k = 0;
        self.dz = T::zero();
        self.dv = T::zero();
    }

    /// Samples held (with or without y).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when no sample is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds one sample period: `accel` (m/s², gravity removed) acted over the last dt, then
    /// `y` (relative distance, m, `None` if missing) was measured. Mirrors the filter's
    /// `predict(dt, accel)` then `update(y)`. Bad input is refused and nothing changes.
    pub fn push(&mut self, accel: T, y: Option<T>) -> Result<(), InputError> {
        check_input("accel", accel)?;
        if let Some(y) = y {
            check_input("rel_distance", y)?;
        }
        let dt = self.cfg.dt;
        self.dz += self.dv * dt + lit::<T>(0.5) * accel * dt * dt;
        self.dv += accel * dt;
        self.k = self.k.saturating_add(1);
        if let Some(slot) = self.buf.get_mut(self.head) {
            *slot = Sample {
                k: self.k,
                y,
                dz: self.dz,
            };
            self.head = if self.head + 1 >= W { 0 } else { self.head + 1 };
            self.len = (self.len + 1).min(W);
        }
        Ok(())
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

    /// (τ, y − Δz) of the samples with a measurement, oldest first.
    fn valid(&self) -> impl Iterator<Item = (T, T)> + '_ {
        let last = self.k;
        let dt = self.cfg.dt;
        self.chrono().filter_map(move |s| {
            s.y.map(|y| (-lit::<T>(last.saturating_sub(s.k) as f64) * dt, y - s.dz))
        })
    }

    /// Fits the initial state from the samples held (see the module docs).
    pub fn fit(&self) -> Result<HoverFit<T>, HoverInitError> {
        let cfg = &self.cfg;
        let (n, mean, tau_min) = self
            .valid()
            .fold((0usize, T::zero(), T::zero()), |(n, m, t), (tau, r)| {
                (n + 1, m + r, t.min(tau))
            });
        if n < cfg.min_samples {
            return Err(HoverInitError::TooFewSamples {
                have: n,
                need: cfg.min_samples,
            });
        }
        let mean = mean / lit::<T>(n as f64);
        let span = -tau_min;
        let need = T::one() / cfg.f_min;
        if span < need {
            return Err(HoverInitError::WindowTooShort {
                span: to_f64(span),
                need: to_f64(need),
            });
        }
        let data = || self.valid().map(move |(tau, r)| (tau, r - mean));

        // Trend-only fit (RSS₀).
        let rss0 = {
            let mut a = SMatrix::<T, 2, 2>::zeros();
            let mut b = SVector::<T, 2>::zeros();
            let mut rr = T::zero();
            for (tau, r) in data() {
                let phi = SVector::<T, 2>::new(T::one(), tau);
                a.ger(T::one(), &phi, &phi, T::one());
                b.axpy(r, &phi, T::one());
                rr += r * r;
            }
            let th = Cholesky::new(a).ok_or(HoverInitError::Singular)?.solve(&b);
            rr - b.dot(&th)
        };

        let lin = |omega: T| -> Option<LinFit<T>> {
            let mut a = SMatrix::<T, 4, 4>::zeros();
            let mut b = SVector::<T, 4>::zeros();
            let mut rr = T::zero();
            for (tau, r) in data() {
                let (s, c) = (omega * tau).sin_cos();
                let phi = SVector::<T, 4>::new(T::one(), tau, s, c);
                a.ger(T::one(), &phi, &phi, T::one());
                b.axpy(r, &phi, T::one());
                rr += r * r;
            }
            let th = Cholesky::new(a)?.solve(&b);
            let rss = rr - b.dot(&th);
            rss.is_finite().then_some((rss, th))
        };

        // 1. Coarse scan.
        let w_min = T::two_pi() * cfg.f_min;
        let w_max = T::two_pi() * cfg.f_max;
        let fine = T::two_pi() / (lit::<T>(4.0) * span);
        let count_f = ((w_max - w_min) / fine).ceil() + T::one();
        let count = if count_f >= lit::<T>(cfg.max_grid as f64) {
            cfg.max_grid
        } else {
            // count_f is a small positive integer here (< max_grid).
            to_f64(count_f) as usize
        }
        .max(3);
        let step = (w_max - w_min) / lit::<T>((count - 1) as f64);
        let grid = |i: usize| w_min + step * lit::<T>(i as f64);
        let mut best: Option<(usize, T)> = None;
        for i in 0..count {
            if let Some((rss, _)) = lin(grid(i)) {
                if best.is_none_or(|(_, b)| rss < b) {
                    best = Some((i, rss));
                }
            }
        }
        let (ib, rss_b) = best.ok_or(HoverInitError::Singular)?;
        if ib == 0 || ib + 1 >= count {
            return Err(HoverInitError::PeakAtBandEdge {
                frequency: to_f64(grid(ib) / T::two_pi()),
            });
        }

        // 2. Parabolic refinement, then Gauss–Newton.
        let rm = lin(grid(ib - 1)).ok_or(HoverInitError::Singular)?.0;
        let rp = lin(grid(ib + 1)).ok_or(HoverInitError::Singular)?.0;
        let den = rm - lit::<T>(2.0) * rss_b + rp;
        let half = lit::<T>(0.5);
        let delta = if den > T::zero() {
            (half * (rm - rp) / den).max(-half).min(half)
        } else {
            T::zero()
        };
        let mut omega = grid(ib) + delta * step;
        let (mut rss, th) = lin(omega).ok_or(HoverInitError::Singular)?;
        let mut theta = SVector::<T, 5>::new(th.x, th.y, th.z, th.w, omega);

        // Jacobian normal equations and residual sum at θ = (c0, c1, p, q, ω).
        let gn = |theta: &SVector<T, 5>| -> (SMatrix<T, 5, 5>, SVector<T, 5>, T) {
            let mut a = SMatrix::<T, 5, 5>::zeros();
            let mut b = SVector::<T, 5>::zeros();
            let mut rr = T::zero();
            for (tau, r) in data() {
                let (s, c) = (theta.a * tau).sin_cos();
                let e = r - (theta.x + theta.y * tau + theta.z * s + theta.w * c);
                let j =
                    SVector::<T, 5>::new(T::one(), tau, s, c, tau * (theta.z * c - theta.w * s));
                a.ger(T::one(), &j, &j, T::one());
                b.axpy(e, &j, T::one());
                rr += e * e;
            }
            (a, b, rr)
        };
        for _ in 0..5 {
            let (a, b, _) = gn(&theta);
            let Some(chol) = Cholesky::new(a) else { break };
            let cand = theta + chol.solve(&b);
            let (_, _, rss_c) = gn(&cand);
            if rss_c.is_finite() && rss_c < rss {
                theta = cand;
                rss = rss_c;
            } else {
                break;
            }
        }
        omega = theta.a;
        let (jtj, _, rss_final) = gn(&theta);
        rss = rss_final.max(T::zero());

        // 3. Significance.
        let nf = lit::<T>(n as f64);
        let f_stat = ((rss0 - rss) * half) / (rss / (nf - lit(4.0)));
        let f_ok = f_stat >= cfg.min_f_stat; // false for NaN; +Inf (noise-free data) passes
        if !f_ok {
            return Err(HoverInitError::NoClearPeak {
                f_stat: to_f64(f_stat),
            });
        }

        // 4. State and covariance at the last sample.
        let x0 = PlatformVector::<T>::new(
            theta.x + mean + self.dz,
            theta.y + self.dv,
            -theta.w,
            -theta.z,
            omega,
        );
        // Residuals are not white (integrated accelerometer noise, unmodelled motion):
        // scale σ̂² by the AR(1) variance-inflation factor (1 + ρ)/(1 − ρ) of their lag-1
        // autocorrelation ρ (clamped to [0, 0.99]), i.e. use the effective sample size.
        let (mut num, mut den2, mut prev) = (T::zero(), T::zero(), None);
        for (tau, r) in data() {
            let (s, c) = (theta.a * tau).sin_cos();
            let e = r - (theta.x + theta.y * tau + theta.z * s + theta.w * c);
            if let Some(p) = prev {
                num += e * p;
            }
            den2 += e * e;
            prev = Some(e);
        }
        let rho = if den2 > T::zero() {
            (num / den2).max(T::zero()).min(lit(0.99))
        } else {
            T::zero()
        };
        let sigma2 = rss / (nf - lit(5.0)) * (T::one() + rho) / (T::one() - rho);
        let cov = Cholesky::new(jtj)
            .ok_or(HoverInitError::Singular)?
            .inverse()
            * sigma2;
        // x = G θ + const with G = rows [e1, e2, −e4, −e3, e5].
        // (`new` takes the 25 entries row by row: no slice, no length check to panic.)
        let (o, z) = (T::one(), T::zero());
        #[rustfmt::skip]
        let g = PlatformMatrix::<T>::new(
            o, z, z, z, z,
            z, o, z, z, z,
            z, z, z, -o, z,
            z, z, -o, z, z,
            z, z, z, z, o,
        );
        let k2 = cfg.p0_inflation * cfg.p0_inflation;
        let mut p0 = g * cov * g.transpose() * k2;
        // Accelerometer noise integrated over the window (continuous white-noise
        // acceleration over the span, the (z, ż) block of NoiseDensities::process_noise).
        // An upper bound: the fitted trend removes part of it.
        let qa = cfg.accel_density * cfg.accel_density;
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
        Ok(HoverFit {
            x0,
            p0,
            rms_residual: (rss / nf).sqrt(),
            f_stat,
            samples: n,
        })
    }
}
