//! The reference stage: `TrajectoryGenerator` (§IV), its `Reference` and `Plan`.

use crate::conversions::{FromCore, value_class};
use crate::enums::{Member, phase_from_py};
use crate::errors::{config_err, gen_err};
use crate::ukf::PlatformState;
use pyo3::prelude::*;
use quadland_core as core_;

value_class! {
    /// A landing reference (z, z_dot, z_ddot) with its `Phase`.
    ///
    /// Reference(z, z_dot=0.0, z_ddot=0.0, phase=Phase.HOLD) builds one by hand (e.g. to
    /// drive an ArcController directly); `phase` is a Phase or its value ("hold", ...).
    Reference(Reference) { z: f64, z_dot: f64, z_ddot: f64, phase: Member }

    #[new]
    #[pyo3(signature = (z, z_dot = 0.0, z_ddot = 0.0, phase = None))]
    fn new(z: f64, z_dot: f64, z_ddot: f64, phase: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let hold = core_::Reference::hold(z);
        let phase = match phase {
            Some(p) => phase_from_py(p)?,
            None => hold.phase,
        };
        Ok(Self { inner: core_::Reference { z, z_dot, z_ddot, phase } })
    }
}

value_class! {
    /// The predicted landing from the current state, in seconds from now: the current
    /// phase, the time until Ω1 ends (`accel_end`), until Ω3 starts (`decel_start`) and
    /// until touchdown (`touchdown`).
    Plan(Plan) { phase: Member, accel_end: f64, decel_start: f64, touchdown: f64 }
}

/// The core's defaults for everything but the three limits.
fn defaults() -> core_::GeneratorConfig<f64> {
    core_::GeneratorConfig::new(f64::NAN, f64::NAN, f64::NAN)
}

/// The time-optimal landing reference of §IV.
///
/// TrajectoryGenerator(v_max, a_min, a_max, *, accel_margin, touchdown_tolerance,
/// max_touchdown_speed, decel_reserve): speed limit v_max (m/s), acceleration bounds
/// a_min < 0 < a_max (m/s², a_min > −g); the keywords (–, m, m/s, –) default to the
/// core's `GeneratorConfig::new`. decel_reserve in [0, 0.5) plans with
/// (1 − decel_reserve)·a_max and re-solves the final deceleration every step (the Lander
/// uses 0.2). Call start(z, z_dot, platform) once, then step(dt, platform) every period
/// with the platform estimate valid at the start of the step; step returns the reference
/// at the end of the step. Infeasible landings raise InfeasibleError.
#[pyclass(module = "quadland._quadland")]
pub struct TrajectoryGenerator {
    inner: core_::TrajectoryGenerator<f64>,
}

#[pymethods]
impl TrajectoryGenerator {
    #[new]
    #[pyo3(signature = (
        v_max, a_min, a_max, *,
        accel_margin = defaults().accel_margin,
        touchdown_tolerance = defaults().touchdown_tolerance,
        max_touchdown_speed = defaults().max_touchdown_speed,
        decel_reserve = defaults().decel_reserve
    ))]
    fn new(
        v_max: f64,
        a_min: f64,
        a_max: f64,
        accel_margin: f64,
        touchdown_tolerance: f64,
        max_touchdown_speed: f64,
        decel_reserve: f64,
    ) -> PyResult<Self> {
        let limits = core_::GeneratorConfig {
            accel_margin,
            touchdown_tolerance,
            max_touchdown_speed,
            decel_reserve,
            ..core_::GeneratorConfig::new(v_max, a_min, a_max)
        };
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
        let inner = self
            .inner
            .start(z, z_dot, &platform.inner)
            .map_err(gen_err)?;
        Ok(Reference { inner })
    }

    /// Advances the reference by `dt` (s), predicting the platform from `platform` (the
    /// estimate at the start of the step); returns the reference at the end of the step.
    fn step(&mut self, dt: f64, platform: PyRef<'_, PlatformState>) -> PyResult<Reference> {
        let inner = self.inner.step(dt, &platform.inner).map_err(gen_err)?;
        Ok(Reference { inner })
    }

    /// The predicted landing (phase, accel_end, decel_start, touchdown in seconds from now)
    /// from the current reference state and the platform estimate.
    fn plan(&self, platform: PyRef<'_, PlatformState>) -> PyResult<Plan> {
        let inner = self.inner.plan(&platform.inner).map_err(gen_err)?;
        Ok(Plan { inner })
    }

    /// The landing planned from (z, z_dot) with this generator's limits, without starting
    /// or changing it (the plan start() would follow): phase, accel_end, decel_start and
    /// touchdown in seconds from (z, z_dot). Raises ValueError for non-finite input or a
    /// start the limits cannot land from.
    fn plan_from(&self, z: f64, z_dot: f64, platform: PyRef<'_, PlatformState>) -> PyResult<Plan> {
        let inner = self
            .inner
            .plan_from(z, z_dot, &platform.inner)
            .map_err(gen_err)?;
        Ok(Plan { inner })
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

    /// The current Phase.
    #[getter]
    fn phase(&self, py: Python<'_>) -> PyResult<Member> {
        Member::from_core(py, self.inner.phase())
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
