//! Python bindings for quadland (pyo3 + maturin), importable as `quadland`.
//!
//! A thin layer: every computation happens in `quadland-core` / `quadland-sim`.
#![allow(missing_docs)] // pyo3 macros generate undocumented items; docstrings live on the Python side.

/// The native module `quadland._quadland`.
#[pyo3::pymodule]
mod _quadland {
    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
