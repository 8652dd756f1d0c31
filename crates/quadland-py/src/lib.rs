//! Python bindings for quadland (pyo3 + maturin), importable as `quadland`.
//!
//! A thin layer, one module per stage of the core plus the simulator: [`ukf`] (estimation),
//! [`generator`] (reference), [`arc`] (control), [`lander`] (supervisor) and [`sim`]. Every
//! computation and every check happens in `quadland-core` / `quadland-sim`: the binding
//! converts (numpy arrays, serde values, [`enums`]), merges configuration patches through
//! the one override path ([`overrides`]) and maps the typed errors to Python exceptions
//! ([`errors`]). Defaults come from the core's `Default`s. Nothing here unwraps user data.
#![allow(missing_docs)] // pyo3 macros generate undocumented items; docstrings live on the Python side.

mod conversions;

mod arc;
mod enums;
mod errors;
mod generator;
mod lander;
mod overrides;
mod sim;
mod ukf;
mod variants;

/// The native module `quadland._quadland`.
#[pyo3::pymodule]
mod _quadland {
    use pyo3::prelude::*;

    #[pymodule_export]
    use super::arc::{ArcController, ArcOutput};
    #[pymodule_export]
    use super::generator::{Plan, Reference, TrajectoryGenerator};
    #[pymodule_export]
    use super::lander::{Command, Diagnostics, Lander, LanderConfig};
    #[pymodule_export]
    use super::sim::{
        _sweep_chunk, _sweep_plan, SimResult, log_info, read_log, scenario_toml, scenarios,
        simulate, sweep,
    };
    #[pymodule_export]
    use super::ukf::{
        Innovation, LatencyEstimate, MotionEstimate, PlatformState, PlatformUkf, RelativeState,
    };

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add(
            "InfeasibleError",
            m.py().get_type::<super::errors::InfeasibleError>(),
        )?;
        super::enums::register(m)
    }
}
