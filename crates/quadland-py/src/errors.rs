//! The core's and the simulator's typed errors as Python exceptions. The message is the Rust
//! error's text, which names the field and the bound; bad values are `ValueError`, values of
//! the wrong type `TypeError`, file errors `OSError`, a bug `RuntimeError`.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use quadland_core as core_;
use quadland_sim::{ScenarioError, SimError};

pyo3::create_exception!(
    quadland,
    InfeasibleError,
    PyValueError,
    "The landing is infeasible for the given state/estimate (the message names the reason)."
);

/// A configuration value outside its bound.
pub(crate) fn config_err(e: core_::ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Bad run-time input (dt ≤ 0, NaN, Inf).
pub(crate) fn input_err(e: core_::InputError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A UKF error in the call `what`.
pub(crate) fn ukf_err(what: &str, e: core_::UkfError) -> PyErr {
    PyValueError::new_err(format!("{what}: {e}"))
}

/// The Lander's construction or step error.
pub(crate) fn lander_err(e: core_::LanderError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Generator errors: infeasible → `InfeasibleError`, not started → `RuntimeError`.
pub(crate) fn gen_err(e: core_::GeneratorError) -> PyErr {
    use core_::GeneratorError as G;
    match e {
        G::Infeasible { .. } => InfeasibleError::new_err(e.to_string()),
        G::NotActive => PyRuntimeError::new_err("generator not started: call start() first"),
        G::Input(_) | G::Config(_) => PyValueError::new_err(e.to_string()),
    }
}

/// A simulator error (the message names the key and the bound for configuration errors).
pub(crate) fn sim_err(e: SimError) -> PyErr {
    match e {
        SimError::Io(io) => PyErr::from(io),
        SimError::Interrupted | SimError::Plot(_) => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A scenario error (unknown scenario, bad TOML, a value out of its bound).
pub(crate) fn scenario_err(e: ScenarioError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Runs `f` without the GIL; a panic becomes a `RuntimeError`.
pub(crate) fn run_detached<T: Send>(
    py: Python<'_>,
    what: &str,
    f: impl FnOnce() -> Result<T, SimError> + Send,
) -> PyResult<T> {
    let r = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
    match r {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(sim_err(e)),
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(PyRuntimeError::new_err(format!(
                "internal error in {what} (please report): {msg}"
            )))
        }
    }
}
