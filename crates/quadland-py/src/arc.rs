//! The control stage: `ArcController` (§III) and its per-step `ArcOutput`.

use crate::conversions::value_class;
use crate::errors::{config_err, input_err};
use crate::generator::Reference;
use pyo3::prelude::*;
use quadland_core as core_;

type Config = core_::ArcConfig<f64>;

value_class! {
    /// The ARC's internals of one step: thrust u (saturated) and u_unsaturated (N),
    /// tracking errors w1 (m), w2 (m/s), regressor phi_hat (m/s²), the θ̂ used (kg),
    /// whether u saturated, and the three terms u_a, u_s1, u_s2 (N) of eq. (6).
    ArcOutput(ArcOutput) {
        u: f64,
        u_unsaturated: f64,
        w1: f64,
        w2: f64,
        phi_hat: f64,
        theta_hat: f64,
        saturated: bool,
        u_a: f64,
        u_s1: f64,
        u_s2: f64,
    }
}

/// The adaptive robust tracking controller of §III (eqs. 5–11).
///
/// ArcController(mass, k_g_max, k1, k2, gamma, epsilon, u_min, u_max, theta_hat_init,
/// adapt, mass_uncertainty): SI units (kg, –, 1/s, N·s/m, kg·s²/m², W, N, N, kg, –, –);
/// each defaults to the core's `ArcConfig::default()` (a 0.5 kg vehicle). theta_hat_init
/// None means θ̂ starts at θ_max.
#[pyclass(module = "quadland._quadland")]
pub struct ArcController {
    inner: core_::ArcController<f64>,
    last: Option<ArcOutput>,
}

#[pymethods]
impl ArcController {
    #[new]
    #[pyo3(signature = (
        mass = Config::default().mass,
        k_g_max = Config::default().k_g_max,
        k1 = Config::default().k1,
        k2 = Config::default().k2,
        gamma = Config::default().gamma,
        epsilon = Config::default().epsilon,
        u_min = Config::default().u_min,
        u_max = Config::default().u_max,
        theta_hat_init = Config::default().theta_hat_init,
        adapt = Config::default().adapt,
        mass_uncertainty = Config::default().mass_uncertainty
    ))]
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
        mass_uncertainty: f64,
    ) -> PyResult<Self> {
        let config = Config {
            mass,
            k_g_max,
            k1,
            k2,
            gamma,
            epsilon,
            u_min,
            u_max,
            theta_hat_init,
            adapt,
            mass_uncertainty,
        };
        let inner = core_::ArcController::new(config).map_err(config_err)?;
        Ok(Self { inner, last: None })
    }

    /// One control period: the thrust (N) for the next `dt` seconds given the Reference
    /// and the estimated height `z_hat` (m) and velocity `z_hat_dot` (m/s). θ̂ adapts over
    /// dt. Bad input raises ValueError and changes nothing.
    fn step(
        &mut self,
        dt: f64,
        reference: PyRef<'_, Reference>,
        z_hat: f64,
        z_hat_dot: f64,
    ) -> PyResult<f64> {
        let out = self
            .inner
            .step(dt, &reference.inner, z_hat, z_hat_dot)
            .map_err(input_err)?;
        self.last = Some(ArcOutput { inner: out });
        Ok(out.u)
    }

    /// The current parameter estimate θ̂, kg.
    #[getter]
    fn theta_hat(&self) -> f64 {
        self.inner.theta_hat()
    }

    /// (θ_min, θ_max), kg: (mass/k_g_max, mass) widened by mass_uncertainty.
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
        self.last
    }

    /// Resets θ̂ to its initial value.
    fn reset(&mut self) {
        self.inner.reset();
        self.last = None;
    }
}
