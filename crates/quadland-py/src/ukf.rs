//! The estimation stage: `PlatformUkf`, its `Innovation`, the `MotionEstimate` of eq. (19)
//! and the platform part `PlatformState`.

use crate::conversions::{
    mat_out, scalar_or_1x1, state_matrix, state_vector, value_class, vec_out,
};
use crate::errors::{config_err, ukf_err};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyType;
use quadland_core as core_;

type Sigma = core_::SigmaConfig<f64>;

value_class! {
    /// The platform part (s, c, ω) of the UKF state: s = A·sin(ωt + φ) = z_d,
    /// c = A·cos(ωt + φ), ω in rad/s; and what follows from it (eq. 19): zd = s (m),
    /// zd_dot = c·ω (m/s), zd_ddot = −s·ω² (m/s²), amplitude A = √(s² + c²) (m), phase
    /// ψ = atan2(s, c) (rad, z_d = A·sin ψ), peak_acceleration A·ω² (m/s²) and peak_speed
    /// A·|ω| (m/s).
    ///
    /// PlatformState(s, c, omega). The generator checks that the values are finite when it
    /// uses them.
    PlatformState(PlatformState) { s: f64, c: f64, omega: f64 }
    computed { zd, zd_dot, zd_ddot, amplitude, phase, peak_acceleration, peak_speed }

    #[new]
    fn new(s: f64, c: f64, omega: f64) -> Self {
        Self { inner: core_::PlatformState::new(s, c, omega) }
    }
    /// The state predicted `tau` seconds ahead ((s, c) rotated by ω·τ).
    fn advanced(&self, tau: f64) -> Self {
        Self { inner: self.inner.advanced(tau) }
    }
}

value_class! {
    /// The result of a measurement update: residual y − ŷ (m), its variance S (m²), the
    /// normalised innovation squared NIS = residual²/S, and whether the gate accepted it.
    Innovation(ScalarInnovation) { residual: f64, variance: f64, nis: f64, accepted: bool }
}

value_class! {
    /// The relative-state observer's estimate (`quadland_core::RelativeObserver`, the
    /// terminal descent's): relative distance y (m), its rate y_dot (m/s), the deck's
    /// acceleration deck_accel (m/s², with any residual accelerometer error), the σ of
    /// y and y_dot, the whiteness test's gain jerk_gain (k ≥ 1 on q_j²), and the measured
    /// range-noise scale noise_scale (λ) of its covariance.
    RelativeState(RelativeState) {
        y: f64,
        y_dot: f64,
        deck_accel: f64,
        sigma_y: f64,
        sigma_y_dot: f64,
        jerk_gain: f64,
        noise_scale: f64,
    }
}

value_class! {
    /// The range latency measured in hover from the vehicle's dither: latency (L̂, s: how
    /// much later the range sees the vehicle's motion than the accelerometer), its σ (s)
    /// and the number of 6 s blocks averaged.
    LatencyEstimate(LatencyEstimate) {
        latency: f64,
        sigma: f64,
        blocks: u32,
    }
}

value_class! {
    /// The motion estimate of eq. (19), the fields of `quadland_core::MotionEstimate` (SI
    /// units): UAV height z and velocity z_dot, platform height zd, velocity zd_dot and
    /// acceleration zd_ddot, amplitude, phase and omega, the accelerometer bias accel_bias
    /// (m/s², the state's b), each with its standard deviation `sigma_*`, and the platform
    /// state (s, c, omega).
    MotionEstimate(MotionEstimate) {
        z: f64,
        z_dot: f64,
        zd: f64,
        zd_dot: f64,
        zd_ddot: f64,
        amplitude: f64,
        phase: f64,
        omega: f64,
        sigma_z: f64,
        sigma_z_dot: f64,
        sigma_zd: f64,
        sigma_zd_dot: f64,
        sigma_zd_ddot: f64,
        sigma_amplitude: f64,
        sigma_phase: f64,
        sigma_omega: f64,
        accel_bias: f64,
        sigma_accel_bias: f64,
        platform: PlatformState,
    }

    /// The estimated relative distance z − zd, m.
    #[getter]
    fn relative_distance(&self) -> f64 {
        self.inner.z - self.inner.zd
    }
    /// Every field as a dict (the platform as a nested dict).
    #[allow(clippy::wrong_self_convention)] // pyo3 methods take &self
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::conversions::to_py(py, &self.inner)
    }
}

/// The motion-estimation UKF of §V on the model of eq. (18) extended by the accelerometer
/// bias: the 6-state x = [z, ż, s, c, ω, b], b in m/s² (the measured acceleration is
/// z̈ + b).
///
/// PlatformUkf(x0, P0, Q, R, *, alpha, beta, kappa, gate, latency)
///
/// x0: shape (6,); P0: (6, 6) symmetric positive definite; Q: (6, 6) process noise added
/// once per predict (whatever dt); R: relative-distance variance (m²) as a float or a
/// (1, 1) array. alpha, beta, kappa: Merwe sigma-point parameters (default: the core's
/// `SigmaConfig::default()`). gate: NIS gate for outlier rejection (default: the core's
/// `PlatformUkf::default_gate()`; None disables it). latency: the age of a range
/// measurement when it is fused, s (in [0, 0.05]; default 0). The model is discretised
/// exactly over dt with the measured acceleration held constant: z and ż integrate
/// (accel − b), (s, c) rotate by ω·dt, ω and b are constant; the measurement is y = z − z_d.
///
/// There is no 5-state mode: P0 must be positive definite, so b always has a variance and
/// is estimated, and the sigma-point weights depend on n; a (5,) x0 is refused.
#[pyclass(module = "quadland._quadland")]
pub struct PlatformUkf {
    inner: core_::PlatformUkf<f64>,
}

#[allow(non_snake_case)]
#[pymethods]
impl PlatformUkf {
    #[new]
    #[pyo3(signature = (
        x0, P0, Q, R, *,
        alpha = Sigma::default().alpha,
        beta = Sigma::default().beta,
        kappa = Sigma::default().kappa,
        gate = core_::PlatformUkf::<f64>::default_gate(),
        latency = 0.0
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        x0: &Bound<'_, PyAny>,
        P0: &Bound<'_, PyAny>,
        Q: &Bound<'_, PyAny>,
        R: &Bound<'_, PyAny>,
        alpha: f64,
        beta: f64,
        kappa: f64,
        gate: Option<f64>,
        latency: f64,
    ) -> PyResult<Self> {
        let inner = core_::PlatformUkf::new(
            state_vector(x0, "x0")?,
            state_matrix(P0, "P0")?,
            state_matrix(Q, "Q")?,
            scalar_or_1x1(R, "R")?,
            Sigma { alpha, beta, kappa },
            gate,
        )
        .and_then(|f| f.with_latency(latency))
        .map_err(config_err)?;
        Ok(Self { inner })
    }

    /// A filter whose Q(dt) is rebuilt at every predict from noise densities: `accel`
    /// (accelerometer, m/s²/√Hz), `platform` (random walk of s and c, m/√s), `omega`
    /// (random walk of ω, rad/s/√s) and `accel_bias` (random walk of b, m/s²/√s; default:
    /// the core's `EstimatorConfig::default()` value) and `platform_bandwidth` (β = Δω/ω of
    /// a narrow-band deck: q_p² grows by β·ω̂·Â²/2; default 0). R is the relative-distance
    /// variance, m². The other keywords as for the constructor.
    #[classmethod]
    #[pyo3(signature = (
        x0, P0, *, accel, platform, omega, R,
        accel_bias = core_::EstimatorConfig::<f64>::default().noise.accel_bias,
        platform_bandwidth = 0.0,
        alpha = Sigma::default().alpha,
        beta = Sigma::default().beta,
        kappa = Sigma::default().kappa,
        gate = core_::PlatformUkf::<f64>::default_gate(),
        latency = 0.0
    ))]
    #[allow(clippy::too_many_arguments)]
    fn from_noise_densities(
        _cls: &Bound<'_, PyType>,
        x0: &Bound<'_, PyAny>,
        P0: &Bound<'_, PyAny>,
        accel: f64,
        platform: f64,
        omega: f64,
        R: &Bound<'_, PyAny>,
        accel_bias: f64,
        platform_bandwidth: f64,
        alpha: f64,
        beta: f64,
        kappa: f64,
        gate: Option<f64>,
        latency: f64,
    ) -> PyResult<Self> {
        let inner = core_::PlatformUkf::from_noise_densities(
            state_vector(x0, "x0")?,
            state_matrix(P0, "P0")?,
            core_::NoiseDensities {
                accel,
                platform,
                platform_bandwidth,
                omega,
                accel_bias,
            },
            scalar_or_1x1(R, "R")?,
            Sigma { alpha, beta, kappa },
            gate,
        )
        .and_then(|f| f.with_latency(latency))
        .map_err(config_err)?;
        Ok(Self { inner })
    }

    /// Time update over `dt` seconds (finite, > 0) with the measured vertical acceleration
    /// `accel` (m/s², gravity removed). On error the state is unchanged.
    fn predict(&mut self, dt: f64, accel: f64) -> PyResult<()> {
        self.inner
            .predict(dt, accel)
            .map_err(|e| ukf_err("predict", e))
    }

    /// Measurement update with the relative distance y = z − z_d (m). Returns the
    /// Innovation; a measurement outside the gate is rejected (accepted=False) and leaves
    /// the state unchanged. On error the state is unchanged.
    fn update(&mut self, rel_distance: f64) -> PyResult<Innovation> {
        self.inner
            .update(rel_distance)
            .map(|inner| Innovation { inner })
            .map_err(|e| ukf_err("update (rel_distance)", e))
    }

    /// The motion estimate (eq. 19) with standard deviations.
    fn estimate(&self) -> MotionEstimate {
        MotionEstimate {
            inner: self.inner.estimate(),
        }
    }

    /// The platform part (s, c, ω) of the state.
    fn platform_state(&self) -> PlatformState {
        PlatformState {
            inner: self.inner.platform_state(),
        }
    }

    /// The state x = [z, ż, s, c, ω, b] as a float64 array of shape (6,) (a copy).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.x())
    }

    /// The covariance P as a float64 array of shape (6, 6) (a copy).
    #[getter]
    fn P<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, self.inner.P())
    }

    /// The measurement variance R, m².
    #[getter]
    fn R(&self) -> f64 {
        self.inner.R()
    }

    /// The range latency compensated, s (0: none).
    #[getter]
    fn latency(&self) -> f64 {
        self.inner.latency()
    }

    /// The platform predicted `horizon` seconds ahead (finite, ≥ 0) with the standard
    /// deviations of its height and velocity there: (PlatformState, sigma_zd m,
    /// sigma_zd_dot m/s) (the core's `PlatformUkf::predict_platform`).
    fn predict_platform(&self, horizon: f64) -> PyResult<(PlatformState, f64, f64)> {
        self.inner
            .predict_platform(horizon)
            .map(|(inner, sz, sv)| (PlatformState { inner }, sz, sv))
            .map_err(|e| ukf_err("predict_platform (horizon)", e))
    }

    /// The NIS gate (None: disabled).
    #[getter]
    fn gate(&self) -> Option<f64> {
        self.inner.inner().gate()
    }

    /// The Q used for a predict of `dt` seconds (fixed, or built from the densities).
    fn process_noise<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        core_::error::check_dt(dt).map_err(crate::errors::input_err)?;
        Ok(mat_out(py, &self.inner.process_noise(dt)))
    }

    /// Replaces (x, P): x shape (6,), P (6, 6) symmetric positive definite. On error the
    /// state is unchanged.
    fn set_state(&mut self, x: &Bound<'_, PyAny>, P: &Bound<'_, PyAny>) -> PyResult<()> {
        let x = state_vector(x, "x")?;
        let P = state_matrix(P, "P")?;
        self.inner
            .set_state(x, P)
            .map_err(|e| ukf_err("set_state (x, P)", e))
    }

    fn __repr__(&self) -> String {
        format!("PlatformUkf(x={:?})", self.inner.x().as_slice())
    }
}
