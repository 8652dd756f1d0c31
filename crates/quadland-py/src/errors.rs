//! The core's and the simulator's typed errors as Python exceptions. The message is the Rust
//! error's text, which names the field and the bound; bad values are `ValueError`, values of
//! the wrong type `TypeError`, file errors `OSError`, a bug `RuntimeError`.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use quadland_core as core_;
use quadland_sim::{ScenarioError, SimError};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, mpsc};
use std::time::Duration;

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
/// A campaign run's error ([`SimError::Run`]) keeps the type of the error inside it, and
/// its message names the run.
pub(crate) fn sim_err(e: SimError) -> PyErr {
    fn runtime(e: &SimError) -> bool {
        match e {
            SimError::Run { source, .. } => runtime(source),
            SimError::Interrupted | SimError::Plot(_) => true,
            _ => false,
        }
    }
    match e {
        SimError::Io(io) => PyErr::from(io),
        SimError::Run { ref source, .. } if matches!(**source, SimError::Io(_)) => {
            PyOSError::new_err(e.to_string())
        }
        ref e if runtime(e) => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A scenario error (unknown scenario, bad TOML, a value out of its bound).
pub(crate) fn scenario_err(e: ScenarioError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The text of a caught panic.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// How often a long native call wakes up to check for signals (Ctrl-C) and report its
/// progress: well inside the half second a user waits for Ctrl-C to act.
const POLL: Duration = Duration::from_millis(50);

/// Runs `f(stop, done)` on a thread of its own without the GIL, while this (the calling)
/// thread checks for signals every [`POLL`] and calls `progress(done)` when `done` moved.
/// A pending signal whose handler raises (Ctrl-C: `KeyboardInterrupt`), or a `progress`
/// that raises, sets `stop`; `f` must then end promptly (the simulator checks `stop` at
/// every step), and its result is dropped in favour of that exception. A panic in `f`
/// becomes a `RuntimeError`.
pub(crate) fn run_interruptible<T: Send>(
    py: Python<'_>,
    what: &str,
    progress: Option<&Bound<'_, PyAny>>,
    f: impl FnOnce(&AtomicBool, &AtomicUsize) -> Result<T, SimError> + Send,
) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let mut raised: Option<PyErr> = None;
    let mut reported = 0usize;
    let outcome = std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        let rx = Mutex::new(rx); // shared with the GIL-free wait below, which needs Sync
        let (stop_ref, done_ref) = (&stop, &done);
        s.spawn(move || {
            let r =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(stop_ref, done_ref)));
            let _ = tx.send(r);
        });
        loop {
            let got = py.detach(|| {
                rx.lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner)
                    .recv_timeout(POLL)
            });
            match got {
                Ok(r) => break Some(r),
                Err(mpsc::RecvTimeoutError::Disconnected) => break None,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
            if raised.is_some() {
                continue; // stopping: wait for `f` to return
            }
            let step = py.check_signals().and_then(|()| match progress {
                Some(cb) => {
                    let d = done.load(Ordering::Relaxed);
                    if d != reported {
                        reported = d;
                        cb.call1((d,)).map(|_| ())
                    } else {
                        Ok(())
                    }
                }
                None => Ok(()),
            });
            if let Err(e) = step {
                stop.store(true, Ordering::Relaxed);
                raised = Some(e);
            }
        }
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let v = match outcome {
        Some(r) => from_caught(what, r)?,
        None => {
            return Err(internal(what, "the worker thread ended without a result"));
        }
    };
    if let Some(cb) = progress {
        let d = done.load(Ordering::Relaxed);
        if d != reported {
            cb.call1((d,))?;
        }
    }
    Ok(v)
}

/// A `RuntimeError` for a bug in `what`.
fn internal(what: &str, msg: &str) -> PyErr {
    PyRuntimeError::new_err(format!("internal error in {what} (please report): {msg}"))
}

/// The result of a native call run under `catch_unwind`: its value, its simulator error
/// as a Python exception, or its panic as a `RuntimeError`.
fn from_caught<T>(what: &str, r: std::thread::Result<Result<T, SimError>>) -> PyResult<T> {
    match r {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(sim_err(e)),
        Err(p) => Err(internal(what, &panic_text(p.as_ref()))),
    }
}

/// Runs `f` without the GIL; a panic becomes a `RuntimeError`.
pub(crate) fn run_detached<T: Send>(
    py: Python<'_>,
    what: &str,
    f: impl FnOnce() -> Result<T, SimError> + Send,
) -> PyResult<T> {
    let r = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
    from_caught(what, r)
}
