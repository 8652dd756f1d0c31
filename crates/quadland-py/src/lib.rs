//! Python bindings for quadland (pyo3 + maturin), importable as `quadland`.
//!
//! A thin layer: every computation happens in `quadland-core` / `quadland-sim`. This file
//! only converts arguments (numpy float64 arrays, floats, strings, dicts), checks them so
//! that bad input becomes a `ValueError`/`TypeError` naming the argument, and maps the
//! core's typed errors to Python exceptions. Nothing here unwraps user data.
#![allow(missing_docs)] // pyo3 macros generate undocumented items; docstrings live on the Python side.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyType};
use quadland_core as core_;
use quadland_core::SigmaConfig;
use quadland_core::{PlatformMatrix, PlatformVector};

mod sim;

pyo3::create_exception!(
    quadland,
    InfeasibleError,
    PyValueError,
    "The landing is infeasible for the given state/estimate (the message names the reason)."
);

// ---------------------------------------------------------------------------------------
// argument helpers
// ---------------------------------------------------------------------------------------

/// A finite float argument, else `ValueError` naming it.
fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!(
            "`{name}` must be finite (got {v})"
        )))
    }
}

/// Converts `obj` with `numpy.asarray(obj, dtype=float64)` and checks its shape and that every
/// element is finite. Returns the elements in row-major (C) order.
fn array_f64(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let arr = np
        .getattr("asarray")?
        .call((obj,), Some(&kwargs))
        .map_err(|e| PyTypeError::new_err(format!("`{name}` must be an array of floats: {e}")))?;
    let arr = arr
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| PyTypeError::new_err(format!("`{name}` must be a float64 array")))?;
    if arr.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "`{name}` must have shape {:?}, got {:?}",
            shape,
            arr.shape()
        )));
    }
    let ro = arr.readonly();
    let v: Vec<f64> = ro.as_array().iter().copied().collect();
    if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "`{name}` must be finite in every element (got {bad})"
        )));
    }
    Ok(v)
}

/// The state [z, ż, s, c, ω, b] of shape (6,), or the paper's (5,) with the bias b = 0.
fn vec5(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<PlatformVector<f64>> {
    let v = array_f64(obj, name, &[6]).or_else(|_| array_f64(obj, name, &[5]))?;
    Ok(PlatformVector::<f64>::from_fn(|i, _| {
        v.get(i).copied().unwrap_or(0.0)
    }))
}

/// A (6, 6) covariance, or the paper's (5, 5) with the bias known to 1e-12 m/s² (held at 0).
fn mat5(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<PlatformMatrix<f64>> {
    let (v, n) = match array_f64(obj, name, &[6, 6]) {
        Ok(v) => (v, 6),
        Err(_) => (array_f64(obj, name, &[5, 5])?, 5),
    };
    Ok(PlatformMatrix::<f64>::from_fn(|i, j| {
        if i < n && j < n {
            v.get(i * n + j).copied().unwrap_or(0.0)
        } else if i == j {
            1e-24
        } else {
            0.0
        }
    }))
}

/// R as a float or a (1, 1) array.
fn scalar_or_1x1(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        if obj.is_instance_of::<PyBool>() {
            return Err(PyTypeError::new_err(format!(
                "`{name}` must be a float or a (1, 1) array"
            )));
        }
        return finite(name, obj.extract::<f64>()?);
    }
    let v = array_f64(obj, name, &[1, 1]).or_else(|_| array_f64(obj, name, &[]))?;
    match v.first() {
        Some(x) => Ok(*x),
        None => Err(PyValueError::new_err(format!(
            "`{name}` must be a float or a (1, 1) array"
        ))),
    }
}

fn vec_out<'py>(py: Python<'py>, x: &PlatformVector<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, x.as_slice())
}

fn mat_out<'py>(py: Python<'py>, p: &PlatformMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let a = Array2::from_shape_fn((6, 6), |(i, j)| p.get((i, j)).copied().unwrap_or(f64::NAN));
    PyArray2::from_owned_array(py, a)
}

fn config_err(e: core_::ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn ukf_err(what: &str, e: core_::UkfError) -> PyErr {
    PyValueError::new_err(format!("{what}: {e}"))
}

fn gen_err(e: core_::GeneratorError) -> PyErr {
    use core_::GeneratorError as G;
    match e {
        G::Infeasible { reason } => {
            InfeasibleError::new_err(format!("landing infeasible: {}", reason.as_str()))
        }
        G::NotActive => PyRuntimeError::new_err("generator not started: call start() first"),
        G::Input(e) => PyValueError::new_err(e.to_string()),
        G::Config(e) => PyValueError::new_err(e.to_string()),
    }
}

fn parse_phase(s: &str) -> PyResult<core_::Phase> {
    use core_::Phase as P;
    Ok(match s {
        "accelerate" => P::Accelerate,
        "coast" => P::Coast,
        "decelerate" => P::Decelerate,
        "landed" => P::Landed,
        "hold" => P::Hold,
        _ => {
            return Err(PyValueError::new_err(format!(
                "`phase` must be one of 'accelerate', 'coast', 'decelerate', 'landed', 'hold' (got {s:?})"
            )));
        }
    })
}

// ---------------------------------------------------------------------------------------
// value classes
// ---------------------------------------------------------------------------------------

/// The platform part (s, c, ω) of the UKF state: s = A·sin(ωt + φ) = z_d, c = A·cos(ωt + φ).
///
/// PlatformState(s, c, omega): all finite, SI units (m, m, rad/s).
#[pyclass(frozen, module = "quadland._quadland")]
#[derive(Clone, Copy)]
pub struct PlatformState {
    inner: core_::PlatformState<f64>,
}

#[pymethods]
impl PlatformState {
    #[new]
    fn new(s: f64, c: f64, omega: f64) -> PyResult<Self> {
        Ok(Self {
            inner: core_::PlatformState::new(
                finite("s", s)?,
                finite("c", c)?,
                finite("omega", omega)?,
            ),
        })
    }
    /// s = A·sin(ωt + φ), m.
    #[getter]
    fn s(&self) -> f64 {
        self.inner.s
    }
    /// c = A·cos(ωt + φ), m.
    #[getter]
    fn c(&self) -> f64 {
        self.inner.c
    }
    /// ω, rad/s.
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega
    }
    /// Platform height z_d = s, m.
    #[getter]
    fn zd(&self) -> f64 {
        self.inner.zd()
    }
    /// Platform velocity ż_d = c·ω, m/s.
    #[getter]
    fn zd_dot(&self) -> f64 {
        self.inner.zd_dot()
    }
    /// Platform acceleration z̈_d = −s·ω², m/s².
    #[getter]
    fn zd_ddot(&self) -> f64 {
        self.inner.zd_ddot()
    }
    /// Amplitude A = √(s² + c²), m.
    #[getter]
    fn amplitude(&self) -> f64 {
        self.inner.amplitude()
    }
    /// Phase ψ = atan2(s, c), rad (z_d = A·sin ψ).
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase()
    }
    /// Peak platform acceleration A·ω², m/s².
    #[getter]
    fn peak_acceleration(&self) -> f64 {
        self.inner.peak_acceleration()
    }
    /// Peak platform speed A·|ω|, m/s.
    #[getter]
    fn peak_speed(&self) -> f64 {
        self.inner.peak_speed()
    }
    /// The state predicted `tau` seconds ahead ((s, c) rotated by ω·τ).
    fn advanced(&self, tau: f64) -> PyResult<Self> {
        Ok(Self {
            inner: self.inner.advanced(finite("tau", tau)?),
        })
    }
    fn __repr__(&self) -> String {
        format!(
            "PlatformState(s={}, c={}, omega={})",
            self.inner.s, self.inner.c, self.inner.omega
        )
    }
}

/// The result of a measurement update: residual y − ŷ (m), its variance S (m²), the
/// normalised innovation squared NIS = residual²/S, and whether the gate accepted it.
#[pyclass(frozen, get_all, module = "quadland._quadland")]
#[derive(Clone)]
pub struct Innovation {
    /// Residual y − ŷ, m.
    residual: f64,
    /// Innovation variance S = P_yy + R, m².
    variance: f64,
    /// Normalised innovation squared residual²/S.
    nis: f64,
    /// False when the NIS gate rejected the measurement (state unchanged).
    accepted: bool,
}

impl From<core_::ScalarInnovation<f64>> for Innovation {
    fn from(i: core_::ScalarInnovation<f64>) -> Self {
        Self {
            residual: i.residual,
            variance: i.variance,
            nis: i.nis,
            accepted: i.accepted,
        }
    }
}

#[pymethods]
impl Innovation {
    fn __repr__(&self) -> String {
        format!(
            "Innovation(residual={}, variance={}, nis={}, accepted={})",
            self.residual,
            self.variance,
            self.nis,
            py_bool(self.accepted)
        )
    }
}

/// The motion estimate of eq. (19): UAV height z and velocity z_dot, platform height zd,
/// velocity zd_dot and acceleration zd_ddot, amplitude, phase and omega, each with a
/// standard deviation `sigma_*`, and the platform state (s, c, omega). SI units.
#[pyclass(frozen, get_all, module = "quadland._quadland")]
#[derive(Clone)]
pub struct MotionEstimate {
    /// UAV height ẑ, m.
    z: f64,
    /// UAV velocity, m/s.
    z_dot: f64,
    /// Platform height ẑ_d, m.
    zd: f64,
    /// Platform velocity, m/s.
    zd_dot: f64,
    /// Platform acceleration, m/s².
    zd_ddot: f64,
    /// Platform amplitude A, m.
    amplitude: f64,
    /// Platform phase ψ (z_d = A·sin ψ), rad.
    phase: f64,
    /// Platform angular frequency ω, rad/s.
    omega: f64,
    /// σ of z, m.
    sigma_z: f64,
    /// σ of z_dot, m/s.
    sigma_z_dot: f64,
    /// σ of zd, m.
    sigma_zd: f64,
    /// σ of zd_dot (linearised), m/s.
    sigma_zd_dot: f64,
    /// σ of zd_ddot (linearised), m/s².
    sigma_zd_ddot: f64,
    /// σ of amplitude (linearised), m.
    sigma_amplitude: f64,
    /// σ of phase (linearised), rad.
    sigma_phase: f64,
    /// σ of omega, rad/s.
    sigma_omega: f64,
    /// The platform state (s, c, omega).
    platform: PlatformState,
}

impl From<core_::MotionEstimate<f64>> for MotionEstimate {
    fn from(e: core_::MotionEstimate<f64>) -> Self {
        Self {
            z: e.z,
            z_dot: e.z_dot,
            zd: e.zd,
            zd_dot: e.zd_dot,
            zd_ddot: e.zd_ddot,
            amplitude: e.amplitude,
            phase: e.phase,
            omega: e.omega,
            sigma_z: e.sigma_z,
            sigma_z_dot: e.sigma_z_dot,
            sigma_zd: e.sigma_zd,
            sigma_zd_dot: e.sigma_zd_dot,
            sigma_zd_ddot: e.sigma_zd_ddot,
            sigma_amplitude: e.sigma_amplitude,
            sigma_phase: e.sigma_phase,
            sigma_omega: e.sigma_omega,
            platform: PlatformState { inner: e.platform },
        }
    }
}

#[pymethods]
impl MotionEstimate {
    /// The estimated relative distance z − zd, m.
    #[getter]
    fn relative_distance(&self) -> f64 {
        self.z - self.zd
    }
    fn __repr__(&self) -> String {
        format!(
            "MotionEstimate(z={}, z_dot={}, zd={}, zd_dot={}, zd_ddot={}, omega={})",
            self.z, self.z_dot, self.zd, self.zd_dot, self.zd_ddot, self.omega
        )
    }
}

/// A landing reference (z, z_dot, z_ddot) with its phase: 'accelerate', 'coast',
/// 'decelerate', 'landed' or 'hold'.
///
/// Reference(z, z_dot=0.0, z_ddot=0.0, phase='hold') builds one by hand (e.g. to drive
/// an ArcController directly).
#[pyclass(frozen, module = "quadland._quadland")]
#[derive(Clone, Copy)]
pub struct Reference {
    inner: core_::Reference<f64>,
}

#[pymethods]
impl Reference {
    #[new]
    #[pyo3(signature = (z, z_dot = 0.0, z_ddot = 0.0, phase = "hold"))]
    fn new(z: f64, z_dot: f64, z_ddot: f64, phase: &str) -> PyResult<Self> {
        Ok(Self {
            inner: core_::Reference {
                z: finite("z", z)?,
                z_dot: finite("z_dot", z_dot)?,
                z_ddot: finite("z_ddot", z_ddot)?,
                phase: parse_phase(phase)?,
            },
        })
    }
    /// Reference height z_r, m.
    #[getter]
    fn z(&self) -> f64 {
        self.inner.z
    }
    /// Reference velocity, m/s.
    #[getter]
    fn z_dot(&self) -> f64 {
        self.inner.z_dot
    }
    /// Reference acceleration, m/s².
    #[getter]
    fn z_ddot(&self) -> f64 {
        self.inner.z_ddot
    }
    /// The phase of eq. (15) as a string.
    #[getter]
    fn phase(&self) -> &'static str {
        self.inner.phase.as_str()
    }
    fn __repr__(&self) -> String {
        format!(
            "Reference(z={}, z_dot={}, z_ddot={}, phase={:?})",
            self.inner.z,
            self.inner.z_dot,
            self.inner.z_ddot,
            self.inner.phase.as_str()
        )
    }
}

/// The predicted landing from the current state, in seconds from now: the current phase,
/// the time until Ω1 ends (`accel_end`), until Ω3 starts (`decel_start`) and until
/// touchdown (`touchdown`).
#[pyclass(frozen, get_all, module = "quadland._quadland")]
#[derive(Clone)]
pub struct Plan {
    /// The phase the state is in now.
    phase: &'static str,
    /// Time until Ω1 (full downward acceleration) ends, s; 0 if not in Ω1.
    accel_end: f64,
    /// Time until Ω3 (full deceleration) starts, s; 0 if already in Ω3.
    decel_start: f64,
    /// Time until touchdown, s.
    touchdown: f64,
}

impl From<core_::Plan<f64>> for Plan {
    fn from(p: core_::Plan<f64>) -> Self {
        Self {
            phase: p.phase.as_str(),
            accel_end: p.accel_end,
            decel_start: p.decel_start,
            touchdown: p.touchdown,
        }
    }
}

#[pymethods]
impl Plan {
    fn __repr__(&self) -> String {
        format!(
            "Plan(phase={:?}, accel_end={}, decel_start={}, touchdown={})",
            self.phase, self.accel_end, self.decel_start, self.touchdown
        )
    }
}

/// The ARC's internals of one step: thrust u (saturated) and u_unsaturated (N), tracking
/// errors w1, w2, regressor phi_hat, the θ̂ used, whether u saturated, and the three terms
/// u_a, u_s1, u_s2 of eq. (6).
#[pyclass(frozen, get_all, module = "quadland._quadland")]
#[derive(Clone)]
pub struct ArcOutput {
    /// Thrust command (saturated), N.
    u: f64,
    /// Thrust before saturation, N.
    u_unsaturated: f64,
    /// Tracking error w1 = z − z_r, m.
    w1: f64,
    /// w2 = ẇ1 + k1·w1, m/s.
    w2: f64,
    /// Regressor φ̂ of eq. (9).
    phi_hat: f64,
    /// θ̂ used in this step, kg.
    theta_hat: f64,
    /// True when u hit a thrust limit.
    saturated: bool,
    /// Model-compensation term, N.
    u_a: f64,
    /// Stabilising feedback −k2·w2, N.
    u_s1: f64,
    /// Robust term, N.
    u_s2: f64,
}

impl From<core_::ArcOutput<f64>> for ArcOutput {
    fn from(o: core_::ArcOutput<f64>) -> Self {
        Self {
            u: o.u,
            u_unsaturated: o.u_unsaturated,
            w1: o.w1,
            w2: o.w2,
            phi_hat: o.phi_hat,
            theta_hat: o.theta_hat,
            saturated: o.saturated,
            u_a: o.u_a,
            u_s1: o.u_s1,
            u_s2: o.u_s2,
        }
    }
}

#[pymethods]
impl ArcOutput {
    fn __repr__(&self) -> String {
        format!(
            "ArcOutput(u={}, w1={}, w2={}, theta_hat={}, saturated={})",
            self.u,
            self.w1,
            self.w2,
            self.theta_hat,
            py_bool(self.saturated)
        )
    }
}

// ---------------------------------------------------------------------------------------
// PlatformUkf
// ---------------------------------------------------------------------------------------

/// The motion-estimation UKF of §V on the 5-state model x = [z, ż, s, c, ω] (eq. 18).
///
/// PlatformUkf(x0, P0, Q, R, *, alpha=1.0, beta=2.0, kappa=0.0, gate=16.0)
///
/// x0: shape (5,); P0: (5, 5) symmetric positive definite; Q: (5, 5) process noise added
/// once per predict (whatever dt); R: relative-distance variance (m²) as a float or a
/// (1, 1) array. alpha, beta, kappa: Merwe sigma-point parameters. gate: NIS gate for
/// outlier rejection (None disables it). The model is discretised exactly over dt with the
/// measured acceleration held constant; the measurement is y = z − z_d.
#[pyclass(module = "quadland._quadland")]
pub struct PlatformUkf {
    inner: core_::PlatformUkf<f64>,
}

fn sigma(alpha: f64, beta: f64, kappa: f64) -> PyResult<SigmaConfig<f64>> {
    Ok(SigmaConfig {
        alpha: finite("alpha", alpha)?,
        beta: finite("beta", beta)?,
        kappa: finite("kappa", kappa)?,
    })
}

fn gate_arg(gate: Option<f64>) -> PyResult<Option<f64>> {
    match gate {
        Some(g) if !(g.is_finite() && g > 0.0) => Err(PyValueError::new_err(format!(
            "`gate` must be finite and > 0, or None (got {g})"
        ))),
        g => Ok(g),
    }
}

#[allow(non_snake_case)]
#[pymethods]
impl PlatformUkf {
    #[new]
    #[pyo3(signature = (x0, P0, Q, R, *, alpha = 1.0, beta = 2.0, kappa = 0.0, gate = Some(16.0)), text_signature = "(x0, P0, Q, R, *, alpha=1.0, beta=2.0, kappa=0.0, gate=16.0)")]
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
    ) -> PyResult<Self> {
        let inner = core_::PlatformUkf::new(
            vec5(x0, "x0")?,
            mat5(P0, "P0")?,
            mat5(Q, "Q")?,
            scalar_or_1x1(R, "R")?,
            sigma(alpha, beta, kappa)?,
            gate_arg(gate)?,
        )
        .map_err(config_err)?;
        Ok(Self { inner })
    }

    /// A filter whose Q(dt) is rebuilt at every predict from noise densities: `accel`
    /// (accelerometer, m/s²/√Hz), `platform` (random walk of s and c, m/√s) and `omega`
    /// (random walk of ω, rad/s/√s). R is the relative-distance variance, m².
    #[classmethod]
    #[pyo3(signature = (x0, P0, *, accel, platform, omega, R, alpha = 1.0, beta = 2.0, kappa = 0.0, gate = Some(16.0)), text_signature = "(x0, P0, *, accel, platform, omega, R, alpha=1.0, beta=2.0, kappa=0.0, gate=16.0)")]
    #[allow(clippy::too_many_arguments)]
    fn from_noise_densities(
        _cls: &Bound<'_, PyType>,
        x0: &Bound<'_, PyAny>,
        P0: &Bound<'_, PyAny>,
        accel: f64,
        platform: f64,
        omega: f64,
        R: &Bound<'_, PyAny>,
        alpha: f64,
        beta: f64,
        kappa: f64,
        gate: Option<f64>,
    ) -> PyResult<Self> {
        let d = core_::NoiseDensities {
            accel: finite("accel", accel)?,
            platform: finite("platform", platform)?,
            omega: finite("omega", omega)?,
            accel_bias: 0.0,
        };
        let inner = core_::PlatformUkf::from_noise_densities(
            vec5(x0, "x0")?,
            mat5(P0, "P0")?,
            d,
            scalar_or_1x1(R, "R")?,
            sigma(alpha, beta, kappa)?,
            gate_arg(gate)?,
        )
        .map_err(config_err)?;
        Ok(Self { inner })
    }

    /// Time update over `dt` seconds (finite, > 0) with the measured vertical acceleration
    /// `accel` (m/s², gravity removed). On error the state is unchanged.
    fn predict(&mut self, dt: f64, accel: f64) -> PyResult<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "`dt` must be finite and > 0 (got {dt})"
            )));
        }
        finite("accel", accel)?;
        self.inner
            .predict(dt, accel)
            .map_err(|e| ukf_err("predict", e))
    }

    /// Measurement update with the relative distance y = z − z_d (m). Returns the
    /// Innovation; a measurement outside the gate is rejected (accepted=False) and leaves
    /// the state unchanged. On error the state is unchanged.
    fn update(&mut self, rel_distance: f64) -> PyResult<Innovation> {
        finite("rel_distance", rel_distance)?;
        self.inner
            .update(rel_distance)
            .map(Innovation::from)
            .map_err(|e| ukf_err("update", e))
    }

    /// The motion estimate (eq. 19) with standard deviations.
    fn estimate(&self) -> MotionEstimate {
        self.inner.estimate().into()
    }

    /// The platform part (s, c, ω) of the state.
    fn platform_state(&self) -> PlatformState {
        PlatformState {
            inner: self.inner.platform_state(),
        }
    }

    /// The state x = [z, ż, s, c, ω] as a float64 array of shape (5,) (a copy).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.x())
    }

    /// The covariance P as a float64 array of shape (5, 5) (a copy).
    #[getter]
    fn P<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, self.inner.P())
    }

    /// The measurement variance R, m².
    #[getter]
    fn R(&self) -> f64 {
        self.inner.R()
    }

    /// The NIS gate (None: disabled).
    #[getter]
    fn gate(&self) -> Option<f64> {
        self.inner.inner().gate()
    }

    /// The Q used for a predict of `dt` seconds (fixed, or built from the densities).
    fn process_noise<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "`dt` must be finite and > 0 (got {dt})"
            )));
        }
        Ok(mat_out(py, &self.inner.process_noise(dt)))
    }

    /// Replaces (x, P): x shape (5,), P (5, 5) symmetric positive definite. On error the
    /// state is unchanged.
    fn set_state(&mut self, x: &Bound<'_, PyAny>, P: &Bound<'_, PyAny>) -> PyResult<()> {
        let x = vec5(x, "x")?;
        let P = mat5(P, "P")?;
        self.inner
            .set_state(x, P)
            .map_err(|e| ukf_err("set_state (x, P)", e))
    }

    fn __repr__(&self) -> String {
        format!("PlatformUkf(x={:?})", self.inner.x().as_slice())
    }
}

// ---------------------------------------------------------------------------------------
// TrajectoryGenerator
// ---------------------------------------------------------------------------------------

/// The time-optimal landing reference of §IV.
///
/// TrajectoryGenerator(v_max, a_min, a_max, *, accel_margin=1.2, touchdown_tolerance=1e-3,
/// max_touchdown_speed=0.1, decel_reserve=0.0): speed limit v_max (m/s), acceleration bounds
/// a_min < 0 < a_max (m/s², a_min > −g); decel_reserve in [0, 0.5) plans with
/// (1 − decel_reserve)·a_max and re-solves the final deceleration every step (the Lander
/// uses 0.2). Call start(z, z_dot, platform) once, then step(dt, platform) every
/// period with the platform estimate valid at the start of the step; step returns the
/// reference at the end of the step. Infeasible landings raise InfeasibleError.
#[pyclass(module = "quadland._quadland")]
pub struct TrajectoryGenerator {
    inner: core_::TrajectoryGenerator<f64>,
}

#[pymethods]
impl TrajectoryGenerator {
    #[new]
    #[pyo3(signature = (v_max, a_min, a_max, *, accel_margin = 1.2, touchdown_tolerance = 1e-3, max_touchdown_speed = 0.1, decel_reserve = 0.0))]
    fn new(
        v_max: f64,
        a_min: f64,
        a_max: f64,
        accel_margin: f64,
        touchdown_tolerance: f64,
        max_touchdown_speed: f64,
        decel_reserve: f64,
    ) -> PyResult<Self> {
        let mut limits = core_::GeneratorConfig::new(
            finite("v_max", v_max)?,
            finite("a_min", a_min)?,
            finite("a_max", a_max)?,
        );
        limits.accel_margin = finite("accel_margin", accel_margin)?;
        limits.touchdown_tolerance = finite("touchdown_tolerance", touchdown_tolerance)?;
        limits.max_touchdown_speed = finite("max_touchdown_speed", max_touchdown_speed)?;
        limits.decel_reserve = finite("decel_reserve", decel_reserve)?;
        let inner = core_::TrajectoryGenerator::new(limits).map_err(config_err)?;
        Ok(Self { inner })
    }

    /// Starts a landing from height `z` (m) and velocity `z_dot` (m/s) with the platform
    /// estimate `platform`; returns the reference at the start (initial-condition matching).
    fn start(
        &mut self,
        z: f64,
        z_dot: f64,
        platform: PyRef<'_, PlatformState>,
    ) -> PyResult<Reference> {
        let r = self
            .inner
            .start(finite("z", z)?, finite("z_dot", z_dot)?, &platform.inner)
            .map_err(gen_err)?;
        Ok(Reference { inner: r })
    }

    /// Advances the reference by `dt` (s), predicting the platform from `platform` (the
    /// estimate at the start of the step); returns the reference at the end of the step.
    fn step(&mut self, dt: f64, platform: PyRef<'_, PlatformState>) -> PyResult<Reference> {
        let r = self.inner.step(dt, &platform.inner).map_err(gen_err)?;
        Ok(Reference { inner: r })
    }

    /// The predicted landing (phase, accel_end, decel_start, touchdown in seconds from now)
    /// from the current reference state and the platform estimate.
    fn plan(&self, platform: PyRef<'_, PlatformState>) -> PyResult<Plan> {
        self.inner
            .plan(&platform.inner)
            .map(Plan::from)
            .map_err(gen_err)
    }

    /// Forgets the landing (start() must be called again).
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// True once the reference has touched down on the predicted platform.
    #[getter]
    fn landed(&self) -> bool {
        self.inner.landed()
    }

    /// True between start() and reset().
    #[getter]
    fn active(&self) -> bool {
        self.inner.is_active()
    }

    /// The current phase as a string.
    #[getter]
    fn phase(&self) -> &'static str {
        self.inner.phase().as_str()
    }

    /// The current reference.
    #[getter]
    fn reference(&self) -> Reference {
        Reference {
            inner: self.inner.reference(),
        }
    }

    /// Time since start(), s.
    #[getter]
    fn elapsed(&self) -> f64 {
        self.inner.elapsed()
    }

    /// The touchdown (time s, gap m, relative velocity m/s) once landed, else None.
    #[getter]
    fn touchdown(&self) -> Option<(f64, f64, f64)> {
        self.inner
            .touchdown()
            .map(|t| (t.time, t.gap, t.relative_velocity))
    }
}

// ---------------------------------------------------------------------------------------
// ArcController
// ---------------------------------------------------------------------------------------

/// The adaptive robust tracking controller of §III (eqs. 5–11).
///
/// ArcController(mass=0.5, k_g_max=2.0, k1=4.0, k2=2.0, gamma=1.0, epsilon=0.5, u_min=0.0,
/// u_max=9.81 (2·0.5 kg·g), theta_hat_init=None, adapt=True): SI units (kg, 1/s, N·s/m,
/// kg·s²/m², W, N). theta_hat_init None means θ̂ starts at θ_max = mass.
#[pyclass(module = "quadland._quadland")]
pub struct ArcController {
    inner: core_::ArcController<f64>,
    last: Option<ArcOutput>,
}

#[pymethods]
impl ArcController {
    #[new]
    #[pyo3(signature = (mass = 0.5, k_g_max = 2.0, k1 = 4.0, k2 = 2.0, gamma = 1.0, epsilon = 0.5, u_min = 0.0, u_max = 9.81, theta_hat_init = None, adapt = true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mass: f64,
        k_g_max: f64,
        k1: f64,
        k2: f64,
        gamma: f64,
        epsilon: f64,
        u_min: f64,
        u_max: f64,
        theta_hat_init: Option<f64>,
        adapt: bool,
    ) -> PyResult<Self> {
        let params = core_::ArcConfig {
            mass: finite("mass", mass)?,
            k_g_max: finite("k_g_max", k_g_max)?,
            k1: finite("k1", k1)?,
            k2: finite("k2", k2)?,
            gamma: finite("gamma", gamma)?,
            epsilon: finite("epsilon", epsilon)?,
            u_min: finite("u_min", u_min)?,
            u_max: finite("u_max", u_max)?,
            theta_hat_init: match theta_hat_init {
                Some(t) => Some(finite("theta_hat_init", t)?),
                None => None,
            },
            adapt,
            mass_uncertainty: 0.0,
        };
        let inner = core_::ArcController::new(params).map_err(config_err)?;
        Ok(Self { inner, last: None })
    }

    /// One control period: the thrust (N) for the next `dt` seconds given the Reference
    /// and the estimated height `z` (m) and velocity `z_dot` (m/s). θ̂ adapts over dt.
    fn step(
        &mut self,
        dt: f64,
        reference: PyRef<'_, Reference>,
        z: f64,
        z_dot: f64,
    ) -> PyResult<f64> {
        finite("z", z)?;
        finite("z_dot", z_dot)?;
        let out = self
            .inner
            .step(dt, &reference.inner, z, z_dot)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        self.last = Some(out.into());
        Ok(out.u)
    }

    /// The current parameter estimate θ̂, kg.
    #[getter]
    fn theta_hat(&self) -> f64 {
        self.inner.theta_hat()
    }

    /// (θ_min, θ_max) = (mass/k_g_max, mass), kg.
    #[getter]
    fn theta_bounds(&self) -> (f64, f64) {
        self.inner.theta_bounds()
    }

    /// Whether θ̂ adapts (settable).
    #[getter]
    fn get_adapt(&self) -> bool {
        self.inner.adaptation()
    }

    #[setter]
    fn set_adapt(&mut self, on: bool) {
        self.inner.set_adaptation(on);
    }

    /// The internals (ArcOutput) of the last step, or None before the first.
    #[getter]
    fn last_output(&self) -> Option<ArcOutput> {
        self.last.clone()
    }

    /// Resets θ̂ to its initial value.
    fn reset(&mut self) {
        self.inner.reset();
        self.last = None;
    }
}

// ---------------------------------------------------------------------------------------
// LanderConfig  <->  dict
// ---------------------------------------------------------------------------------------

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        V::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        V::String(s) => PyString::new(py, s).into_any(),
        V::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x)?)?;
            }
            l.into_any()
        }
        V::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Merges the Python value `obj` onto the template `tmpl` (the default configuration's
/// JSON), checking keys and leaf types; `path` names the key in errors.
fn merge(
    tmpl: &serde_json::Value,
    obj: &Bound<'_, PyAny>,
    path: &str,
) -> PyResult<serde_json::Value> {
    use serde_json::Value as V;
    match tmpl {
        V::Object(m) => {
            let d = obj
                .cast::<PyDict>()
                .map_err(|_| PyTypeError::new_err(format!("`{path}` must be a dict")))?;
            let mut out = m.clone();
            for (k, v) in d.iter() {
                let k: String = k.extract().map_err(|_| {
                    PyTypeError::new_err(format!("keys of `{path}` must be strings"))
                })?;
                let sub = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let t = m.get(&k).ok_or_else(|| {
                    let known: Vec<&str> = m.keys().map(String::as_str).collect();
                    PyValueError::new_err(format!(
                        "unknown key `{sub}` (known: {})",
                        known.join(", ")
                    ))
                })?;
                out.insert(k, merge(t, &v, &sub)?);
            }
            Ok(V::Object(out))
        }
        V::Bool(_) => {
            if obj.is_instance_of::<PyBool>() {
                Ok(V::Bool(obj.extract()?))
            } else {
                Err(PyTypeError::new_err(format!("`{path}` must be a bool")))
            }
        }
        V::Number(n) if n.is_u64() && !n.is_f64() => {
            if obj.is_instance_of::<PyBool>() || !obj.is_instance_of::<PyInt>() {
                return Err(PyTypeError::new_err(format!("`{path}` must be an int")));
            }
            let u: u64 = obj.extract().map_err(|_| {
                PyValueError::new_err(format!("`{path}` must be a non-negative int"))
            })?;
            Ok(V::from(u))
        }
        // Numbers (f64) and Options (null in the default): a float, or None for an Option.
        V::Number(_) | V::Null => {
            if obj.is_none() {
                if tmpl.is_null() || OPTIONAL_KEYS.contains(&path) {
                    return Ok(V::Null);
                }
                return Err(PyTypeError::new_err(format!(
                    "`{path}` must be a float, not None"
                )));
            }
            if obj.is_instance_of::<PyBool>() {
                return Err(PyTypeError::new_err(format!("`{path}` must be a float")));
            }
            let x: f64 = obj
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("`{path}` must be a float")))?;
            serde_json::Number::from_f64(x)
                .map(V::Number)
                .ok_or_else(|| PyValueError::new_err(format!("`{path}` must be finite (got {x})")))
        }
        V::String(_) | V::Array(_) => Err(PyTypeError::new_err(format!(
            "`{path}`: unsupported configuration value"
        ))),
    }
}

/// The `Option` fields of `LanderConfig` (None allowed even where the default is a number).
const OPTIONAL_KEYS: [&str; 2] = ["arc.theta_hat_init", "estimator.gate"];

fn py_bool(b: bool) -> &'static str {
    if b { "True" } else { "False" }
}

fn default_config_json() -> PyResult<serde_json::Value> {
    serde_json::to_value(core_::LanderConfig::<f64>::default())
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the default config: {e}")))
}

fn config_from_py(obj: &Bound<'_, PyAny>) -> PyResult<core_::LanderConfig<f64>> {
    if let Ok(c) = obj.cast::<LanderConfig>() {
        return Ok(c.get().inner);
    }
    let tmpl = default_config_json()?;
    let merged = merge(&tmpl, obj, "")?;
    let cfg: core_::LanderConfig<f64> = serde_json::from_value(merged)
        .map_err(|e| PyValueError::new_err(format!("invalid configuration: {e}")))?;
    cfg.validate().map_err(config_err)?;
    Ok(cfg)
}

/// The Lander's configuration (SI units), validated on construction.
///
/// LanderConfig(d=None): d is a (possibly partial, nested) dict merged onto the defaults,
/// e.g. {"arc": {"mass": 0.6}, "limits": {"v_max": 1.0}}. Unknown keys, wrong types or
/// values out of bounds raise ValueError/TypeError naming the key. to_dict() returns every
/// parameter; common fields are readable as attributes.
#[pyclass(frozen, module = "quadland._quadland")]
#[derive(Clone)]
pub struct LanderConfig {
    inner: core_::LanderConfig<f64>,
}

#[pymethods]
impl LanderConfig {
    #[new]
    #[pyo3(signature = (d = None))]
    fn new(d: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        match d {
            None => Ok(Self {
                inner: Default::default(),
            }),
            Some(d) => Ok(Self {
                inner: config_from_py(d)?,
            }),
        }
    }

    /// Builds a configuration from a (possibly partial, nested) dict merged onto the
    /// defaults; unknown keys or bad values raise ValueError/TypeError naming the key.
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, PyType>, d: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self {
            inner: config_from_py(d.as_any())?,
        })
    }

    /// Every parameter as a nested dict (SI units).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.inner)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the config: {e}")))?;
        json_to_py(py, &v)
    }

    /// Vehicle mass, kg (arc.mass).
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.arc.mass
    }
    /// Descent speed limit, m/s (limits.v_max).
    #[getter]
    fn v_max(&self) -> f64 {
        self.inner.limits.v_max
    }
    /// Downward acceleration bound (< 0), m/s² (limits.a_min).
    #[getter]
    fn a_min(&self) -> f64 {
        self.inner.limits.a_min
    }
    /// Deceleration bound (> 0), m/s² (limits.a_max).
    #[getter]
    fn a_max(&self) -> f64 {
        self.inner.limits.a_max
    }
    /// Upper thrust limit, N (arc.u_max).
    #[getter]
    fn u_max(&self) -> f64 {
        self.inner.arc.u_max
    }
    /// Relative-distance noise σ, m (estimator.range_sigma).
    #[getter]
    fn range_sigma(&self) -> f64 {
        self.inner.estimator.range_sigma
    }
    /// NIS gate or None (estimator.gate).
    #[getter]
    fn gate(&self) -> Option<f64> {
        self.inner.estimator.gate
    }
    /// Hover data collected before the UKF starts, s.
    #[getter]
    fn init_window(&self) -> f64 {
        self.inner.init_window
    }
    /// Go-around height above the platform's mean, m.
    #[getter]
    fn safe_height(&self) -> f64 {
        self.inner.safe_height
    }
    /// Landing attempts before a request is dropped.
    #[getter]
    fn max_attempts(&self) -> u8 {
        self.inner.max_attempts
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<LanderConfig>() {
            Ok(o) => o.get().inner == self.inner,
            Err(_) => false,
        }
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("LanderConfig({})", self.to_dict(py)?.repr()?))
    }
}

// ---------------------------------------------------------------------------------------
// Lander
// ---------------------------------------------------------------------------------------

/// What one Lander.step returns: thrust (N), mode after the step, change (None or
/// (from, to, reason)), waiting (why a landing request has not started, or None),
/// the reference tracked, the motion estimate, estimator_ready, the innovation of this
/// step's measurement (or None), nis_mean and the ARC internals `control` (or None).
#[pyclass(frozen, get_all, module = "quadland._quadland")]
pub struct Command {
    /// Thrust command u, N.
    thrust: f64,
    /// Mode after the step: 'hover', 'landing', 'touchdown', 'off' or 'abort'.
    mode: &'static str,
    /// (from, to, reason) when the mode changed in this step, else None.
    change: Option<(&'static str, &'static str, &'static str)>,
    /// Why a pending landing request waits (hover only), else None.
    waiting: Option<&'static str>,
    /// The reference tracked in this step.
    reference: Reference,
    /// The motion estimate (before the UKF runs: hover observer, no platform knowledge).
    estimate: MotionEstimate,
    /// True once the UKF runs.
    estimator_ready: bool,
    /// This step's innovation if a distance arrived and the UKF runs, else None.
    innovation: Option<Innovation>,
    /// Mean NIS over the monitor window.
    nis_mean: f64,
    /// The ARC internals when the ARC produced the thrust, else None.
    control: Option<ArcOutput>,
}

#[pymethods]
impl Command {
    fn __repr__(&self) -> String {
        format!(
            "Command(thrust={}, mode={:?}, change={:?}, waiting={:?})",
            self.thrust, self.mode, self.change, self.waiting
        )
    }
}

/// The supervisor: UKF + generator + ARC with the modes hover → landing → touchdown → off
/// and abort (go-around).
///
/// Lander(config=None): config is a LanderConfig, a dict (see LanderConfig) or None for
/// the defaults. Call step(dt, accel, rel_distance=None) every control period and
/// request_landing() when a landing should start.
#[pyclass(module = "quadland._quadland")]
pub struct Lander {
    inner: core_::Lander<f64>,
}

#[pymethods]
impl Lander {
    #[new]
    #[pyo3(signature = (config = None))]
    fn new(config: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let cfg = match config {
            None => Default::default(),
            Some(c) => config_from_py(c)?,
        };
        let inner = core_::Lander::new(cfg).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { inner })
    }

    /// One control period: `dt` (s) since the last call, vertical acceleration `accel`
    /// (m/s², gravity removed) and the relative distance `rel_distance` (m) if one arrived.
    /// Returns the Command. Bad input raises ValueError and changes nothing.
    #[pyo3(signature = (dt, accel, rel_distance = None))]
    fn step(&mut self, dt: f64, accel: f64, rel_distance: Option<f64>) -> PyResult<Command> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "`dt` must be finite and > 0 (got {dt})"
            )));
        }
        finite("accel", accel)?;
        if let Some(y) = rel_distance {
            finite("rel_distance", y)?;
        }
        let c = self
            .inner
            .step(dt, accel, rel_distance)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let d = self
            .inner
            .diagnostics()
            .copied()
            .ok_or_else(|| PyValueError::new_err("no diagnostics after a step"))?;
        Ok(Command {
            thrust: c.thrust,
            mode: c.mode.as_str(),
            change: c
                .change
                .map(|ch| (ch.from.as_str(), ch.to.as_str(), ch.reason.as_str())),
            waiting: d.waiting.as_ref().map(|w| w.as_str()),
            reference: Reference { inner: d.reference },
            estimate: d.estimate.into(),
            estimator_ready: d.estimator_ready,
            innovation: d.innovation.map(Innovation::from),
            nis_mean: d.nis_mean,
            control: d.control.map(ArcOutput::from),
        })
    }

    /// Asks for a landing; it starts once the estimate is consistent and a plan feasible.
    fn request_landing(&mut self) {
        self.inner.request_landing();
    }

    /// Withdraws a pending landing request.
    fn cancel_landing(&mut self) {
        self.inner.cancel_landing();
    }

    /// The current mode: 'hover', 'landing', 'touchdown', 'off' or 'abort'.
    #[getter]
    fn mode(&self) -> &'static str {
        self.inner.mode().as_str()
    }

    /// The configuration (a LanderConfig copy).
    #[getter]
    fn config(&self) -> LanderConfig {
        LanderConfig {
            inner: *self.inner.config(),
        }
    }

    /// Time since construction (sum of the dt of accepted steps), s.
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// True once the UKF runs.
    #[getter]
    fn estimator_ready(&self) -> bool {
        self.inner.estimator_ready()
    }

    /// Landing attempts so far.
    #[getter]
    fn attempts(&self) -> u8 {
        self.inner.attempts()
    }

    /// True while a landing request is pending or being carried out.
    #[getter]
    fn landing_requested(&self) -> bool {
        self.inner.landing_requested()
    }

    /// The current motion estimate.
    fn estimate(&self) -> MotionEstimate {
        self.inner.estimate().into()
    }
}

/// The native module `quadland._quadland`.
#[pyo3::pymodule]
mod _quadland {
    use pyo3::prelude::*;

    #[pymodule_export]
    use super::{
        ArcController, ArcOutput, Command, Innovation, Lander, LanderConfig, MotionEstimate, Plan,
        PlatformState, PlatformUkf, Reference, TrajectoryGenerator,
    };

    #[pymodule_export]
    use super::sim::{SimResult, log_info, read_log, scenario_toml, scenarios, simulate, sweep};

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add(
            "InfeasibleError",
            m.py().get_type::<super::InfeasibleError>(),
        )?;
        Ok(())
    }
}
