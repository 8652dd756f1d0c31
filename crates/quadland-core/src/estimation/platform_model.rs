//! The paper's 5-state motion model (eq. 18) as a [`Model`], and [`PlatformUkf`], the
//! motion-estimation module of §V.
//!
//! State x = [x1, x2, x3, x4, x5] = [z, ż, s, c, ω] with s = A·sin(ωt + φ) = z_d,
//! c = A·cos(ωt + φ); input v = measured vertical acceleration of the UAV with gravity
//! removed (m/s²); measurement y = x1 − x3 (relative distance, m).
//!
//! The continuous dynamics (18) are discretised **exactly** over dt, holding v constant:
//! x1 += x2·dt + ½·v·dt², x2 += v·dt, (x3, x4) rotated by the angle x5·dt
//! (x3' = cos·x3 + sin·x4, x4' = −sin·x3 + cos·x4), x5 unchanged.

use crate::error::{ConfigError, InputError, check_input, check_non_negative, check_positive};
use crate::estimation::MotionEstimate;
use crate::estimation::PlatformState;
use crate::estimation::{Model, ScalarInnovation, SigmaConfig, Ukf, UkfError};
use crate::scalar::{Real, lit};
use nalgebra::{SMatrix, SVector};

/// The state x = [z, ż, s, c, ω] of eq. (18).
pub type PlatformVector<T> = SVector<T, 5>;
/// A 5 × 5 covariance of [`PlatformVector`].
pub type PlatformMatrix<T> = SMatrix<T, 5, 5>;

/// Eq. (18), exactly discretised (see the module docs). Input: vertical acceleration, m/s².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlatformModel;

impl<T: Real> Model<T, 5, 1> for PlatformModel {
    type Input = T;

    fn propagate(&self, x: &SVector<T, 5>, a: &T, dt: T) -> SVector<T, 5> {
        let a = *a;
        let (sn, cs) = (x.a * dt).sin_cos();
        SVector::<T, 5>::new(
            x.x + x.y * dt + lit::<T>(0.5) * a * dt * dt,
            x.y + a * dt,
            cs * x.z + sn * x.w,
            -sn * x.z + cs * x.w,
            x.a,
        )
    }

    fn observe(&self, x: &SVector<T, 5>) -> SVector<T, 1> {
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
/// * `omega` — ω random-walk density q_ω, rad/s/√s: Q_ωω = q_ω²·dt.
///
/// The ω–(s, c) coupling of the exact discretisation (of order q_ω²A²dt³) is neglected.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NoiseDensities<T> {
    /// q_a, m/s²/√Hz (≥ 0).
    pub accel: T,
    /// q_p, m/√s (≥ 0).
    pub platform: T,
    /// q_ω, rad/s/√s (≥ 0).
    pub omega: T,
}

impl<T: Real> NoiseDensities<T> {
    /// Checks every density is finite and ≥ 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_non_negative("accel", self.accel)?;
        check_non_negative("platform", self.platform)?;
        check_non_negative("omega", self.omega)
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

/// The motion-estimation UKF of §V: [`Ukf`] over [`PlatformModel`] with a scalar
/// relative-distance measurement.
#[derive(Debug, Clone)]
pub struct PlatformUkf<T: Real> {
    ukf: Ukf<T, PlatformModel, 5, 1>,
    noise: Noise<T>,
}

#[allow(non_snake_case)]
impl<T: Real> PlatformUkf<T> {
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
            noise: Noise::Fixed,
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
        let mut f = Self::new(x0, P0, PlatformMatrix::zeros(), R, params, gate)?;
        f.noise = Noise::Densities(densities);
        Ok(f)
    }

    /// The default NIS gate: 16 (a 4σ innovation for the scalar measurement; the χ²(1)
    /// tail beyond it has probability 6·10⁻⁵).
    pub fn default_gate() -> Option<T> {
        Some(lit(16.0))
    }

    /// Time update over `dt` (s, finite and > 0) with measured vertical acceleration
    /// `accel` (m/s², gravity removed).
    pub fn predict(&mut self, dt: T, accel: T) -> Result<(), UkfError> {
        match self.noise {
            Noise::Fixed => self.ukf.predict(dt, &accel),
            Noise::Densities(d) => {
                // Validate dt before building Q from it.
                crate::error::check_dt(dt)?;
                self.ukf
                    .predict_with_noise(dt, &accel, &d.process_noise(dt))
            }
        }
    }

    /// Measurement update with the relative distance y = z − z_d (m).
    pub fn update(&mut self, rel_distance: T) -> Result<ScalarInnovation<T>, UkfError> {
        self.ukf.update_scalar(rel_distance)
    }

    /// The state x = [z, ż, s, c, ω].
    pub fn x(&self) -> &PlatformVector<T> {
        self.ukf.x()
    }

    /// The covariance P.
    pub fn P(&self) -> &PlatformMatrix<T> {
        self.ukf.P()
    }

    /// The Q used for a step of `dt` (fixed, or built from the densities).
    pub fn process_noise(&self, dt: T) -> PlatformMatrix<T> {
        match self.noise {
            Noise::Fixed => *self.ukf.Q(),
            Noise::Densities(d) => d.process_noise(dt),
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

    /// Replaces (x, P) (see [`Ukf::set_state`]).
    pub fn set_state(
        &mut self,
        x: PlatformVector<T>,
        P: PlatformMatrix<T>,
    ) -> Result<(), UkfError> {
        self.ukf.set_state(x, P)
    }

    /// The underlying generic filter.
    pub fn inner(&self) -> &Ukf<T, PlatformModel, 5, 1> {
        &self.ukf
    }

    /// The underlying generic filter, mutably (gate, R, state).
    pub fn inner_mut(&mut self) -> &mut Ukf<T, PlatformModel, 5, 1> {
        &mut self.ukf
    }
}

impl<T: Real> From<&MotionEstimate<T>> for PlatformState<T> {
    fn from(e: &MotionEstimate<T>) -> Self {
        e.platform
    }
}
