//! The supervisor: `Lander`, its `LanderConfig`, the per-step `Command` and the
//! `Diagnostics` beside it (as in the core: `Lander::step` → `Command { thrust, mode,
//! change }`, the rest is `Lander::diagnostics()`).

use crate::arc::ArcOutput;
use crate::conversions::{FromCore, to_py, value_class};
use crate::enums::Member;
use crate::errors::lander_err;
use crate::generator::Reference;
use crate::overrides::{self, Patch};
use crate::ukf::{Innovation, LatencyEstimate, MotionEstimate, RelativeState};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use quadland_core as core_;

type Config = core_::LanderConfig<f64>;

/// The defaults with `patches` applied, validated by the core. A bound error names the
/// patched key it came from when the core names the field without its table
/// (`limits.v_max` for the core's `v_max`).
fn config_from_patches(patches: &[Patch]) -> PyResult<Config> {
    let cfg: Config = overrides::apply(&Config::default(), patches)?;
    cfg.validate().map_err(|e| {
        let key = patches
            .iter()
            .map(|(k, _)| k.as_str())
            .find(|k| *k == e.field || k.ends_with(&format!(".{}", e.field)));
        match key {
            Some(k) if k != e.field => PyValueError::new_err(format!("`{k}`: {e}")),
            _ => PyValueError::new_err(e.to_string()),
        }
    })?;
    Ok(cfg)
}

/// A LanderConfig, or a (partial, nested) dict merged onto the defaults.
fn config_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Config> {
    if let Ok(c) = obj.cast::<LanderConfig>() {
        return Ok(c.get().inner);
    }
    config_from_patches(&overrides::from_nested(obj)?)
}

/// The Lander's configuration (SI units), validated on construction.
///
/// LanderConfig(d=None): d is a (possibly partial, nested) dict merged onto the defaults,
/// e.g. {"arc": {"mass": 0.6}, "limits": {"v_max": 1.0}}: the same merge as a scenario's
/// `--set lander.arc.mass=0.6`. Unknown keys and values out of bounds raise ValueError,
/// values of the wrong type TypeError, naming the key. to_dict() returns every parameter;
/// common fields are readable as attributes.
#[pyclass(frozen, module = "quadland._quadland")]
#[derive(Clone)]
pub struct LanderConfig {
    inner: Config,
}

#[pymethods]
impl LanderConfig {
    #[new]
    #[pyo3(signature = (d = None))]
    fn new(d: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let inner = match d {
            None => Config::default(),
            Some(d) => config_from_py(d)?,
        };
        Ok(Self { inner })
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
        to_py(py, &self.inner)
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
        other
            .cast::<LanderConfig>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("LanderConfig({})", self.to_dict(py)?.repr()?))
    }
}

value_class! {
    /// What one Lander.step returns, what firmware acts on: the thrust (N), the Mode after
    /// the step, and change: None, or (from, to, reason) as (Mode, Mode, Reason) when the
    /// mode changed in this step. The rest of the step is `Lander.diagnostics()`.
    Command(Command) {
        thrust: f64,
        mode: Member,
        change: Option<(Member, Member, Member)>,
    }
}

value_class! {
    /// What the last Lander.step computed beside the Command: waiting (why a pending
    /// landing request has not started, a Waiting, or None), the reference tracked, the
    /// motion estimate (before the UKF runs: the hover observer's, without platform
    /// knowledge), estimator_ready, the innovation of this step's measurement (or None),
    /// nis_mean (the monitor window's mean NIS), the ARC internals `control` (or None
    /// when the ARC did not produce the thrust), the relative-state observer's
    /// estimate `relative` (a RelativeState, None before the first relative distance),
    /// range_latency (s, the latency the estimators date the range with: the configured
    /// one until the hover's measurement replaces it) and `latency` (that measurement, a
    /// LatencyEstimate, None before 24 s of hover dither).
    Diagnostics(Diagnostics) {
        waiting: Option<Member>,
        reference: Reference,
        estimate: MotionEstimate,
        estimator_ready: bool,
        innovation: Option<Innovation>,
        nis_mean: f64,
        control: Option<ArcOutput>,
        relative: Option<RelativeState>,
        range_latency: f64,
        latency: Option<LatencyEstimate>,
    }
}

/// The supervisor: UKF + generator + ARC with the modes hover → landing → touchdown → off
/// and abort (go-around).
///
/// Lander(config=None): config is a LanderConfig, a dict (see LanderConfig) or None for
/// the defaults. Call step(dt, accel, rel_distance=None) every control period and
/// request_landing() when a landing should start; diagnostics() tells what the last step
/// computed.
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
            None => Config::default(),
            Some(c) => config_from_py(c)?,
        };
        let inner = core_::Lander::new(cfg).map_err(lander_err)?;
        Ok(Self { inner })
    }

    /// One control period: `dt` (s) since the last call, vertical acceleration `accel`
    /// (m/s², gravity removed) and the relative distance `rel_distance` (m) if one arrived.
    /// Returns the Command. Bad input raises ValueError and changes nothing.
    #[pyo3(signature = (dt, accel, rel_distance = None))]
    fn step(&mut self, dt: f64, accel: f64, rel_distance: Option<f64>) -> PyResult<Command> {
        let inner = self
            .inner
            .step(dt, accel, rel_distance)
            .map_err(lander_err)?;
        Ok(Command { inner })
    }

    /// What the last step computed beside its Command (None before the first step).
    fn diagnostics(&self) -> Option<Diagnostics> {
        self.inner.diagnostics().map(|d| Diagnostics { inner: *d })
    }

    /// Asks for a landing; it starts once the estimate is consistent and a plan feasible.
    fn request_landing(&mut self) {
        self.inner.request_landing();
    }

    /// Withdraws a pending landing request.
    fn cancel_landing(&mut self) {
        self.inner.cancel_landing();
    }

    /// The current Mode.
    #[getter]
    fn mode(&self, py: Python<'_>) -> PyResult<Member> {
        Member::from_core(py, self.inner.mode())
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
        MotionEstimate {
            inner: self.inner.estimate(),
        }
    }
}
