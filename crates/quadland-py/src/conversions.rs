//! Conversions between Python objects and the core's types, and nothing else: numpy arrays
//! in and out, serde values to Python (`pythonize`), and the value classes that expose a
//! core struct's fields as read-only attributes ([`value_class!`]).
//!
//! Nothing here checks a value against a bound: the core validates, and its typed errors
//! become Python exceptions in [`crate::errors`].

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt};
use quadland_core::{PLATFORM_STATES, PlatformMatrix, PlatformVector};

/// Converts `obj` with `numpy.asarray(obj, dtype=float64)` and checks its shape. Returns the
/// elements in row-major (C) order.
pub(crate) fn array_f64(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let arr = py
        .import("numpy")?
        .getattr("asarray")?
        .call((obj,), Some(&kwargs))
        .map_err(|e| PyTypeError::new_err(format!("`{name}` must be an array of floats: {e}")))?;
    let arr = arr
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| PyTypeError::new_err(format!("`{name}` must be a float64 array")))?;
    if arr.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "`{name}` must have shape {shape:?}, got {:?}",
            arr.shape()
        )));
    }
    Ok(arr.readonly().as_array().iter().copied().collect())
}

/// A (6,) array as the UKF's state vector x = [z, ż, s, c, ω, b]. A (5,) array (the
/// paper's state without the bias) is refused with a message that says so: the filter is
/// 6-state and its sigma points depend on n, so a padded 5-state input would not be the
/// paper's 5-state filter.
pub(crate) fn state_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<PlatformVector<f64>> {
    let v = array_f64(obj, name, &[PLATFORM_STATES]).map_err(|e| state_hint(obj.py(), e))?;
    Ok(PlatformVector::<f64>::from_row_slice(&v))
}

/// A (6, 6) array as the UKF's covariance (row-major, indices as in [`state_vector`]).
pub(crate) fn state_matrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<PlatformMatrix<f64>> {
    let v = array_f64(obj, name, &[PLATFORM_STATES, PLATFORM_STATES])
        .map_err(|e| state_hint(obj.py(), e))?;
    Ok(PlatformMatrix::<f64>::from_row_slice(&v))
}

/// A shape error of a state argument, with the state's layout appended.
fn state_hint(py: Python<'_>, e: PyErr) -> PyErr {
    if e.is_instance_of::<PyValueError>(py) {
        PyValueError::new_err(format!(
            "{} (the state is x = [z, z_dot, s, c, omega, b], b the accelerometer bias in m/s^2)",
            e.value(py)
        ))
    } else {
        e
    }
}

/// A float (not a bool), a 0-d or a (1, 1) array.
pub(crate) fn scalar_or_1x1(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let wrong = || PyTypeError::new_err(format!("`{name}` must be a float or a (1, 1) array"));
    if obj.is_instance_of::<PyBool>() {
        return Err(wrong());
    }
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return obj.extract::<f64>();
    }
    let v = array_f64(obj, name, &[1, 1]).or_else(|_| array_f64(obj, name, &[]))?;
    v.first().copied().ok_or_else(wrong)
}

/// The UKF's state vector as a (6,) float64 array (a copy).
pub(crate) fn vec_out<'py>(py: Python<'py>, x: &PlatformVector<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, x.as_slice())
}

/// A 6×6 covariance as a (6, 6) float64 array (a copy).
pub(crate) fn mat_out<'py>(py: Python<'py>, p: &PlatformMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let a = Array2::from_shape_fn((PLATFORM_STATES, PLATFORM_STATES), |(i, j)| {
        p.get((i, j)).copied().unwrap_or(f64::NAN)
    });
    PyArray2::from_owned_array(py, a)
}

/// The name of `obj`'s type, for error messages.
pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_string())
}

/// Any serde value as Python objects (structs → dicts, `None` → None, NaN stays NaN).
pub(crate) fn to_py<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value).map_err(PyErr::from)
}

/// A core value as the Python object that stands for it (a float, a value class, an enum
/// member); implemented for every field type a [`value_class!`] exposes.
pub(crate) trait FromCore<C>: Sized {
    fn from_core(py: Python<'_>, c: C) -> PyResult<Self>;
}

impl FromCore<f64> for f64 {
    fn from_core(_: Python<'_>, c: f64) -> PyResult<Self> {
        Ok(c)
    }
}

impl FromCore<u32> for u32 {
    fn from_core(_: Python<'_>, c: u32) -> PyResult<Self> {
        Ok(c)
    }
}

impl FromCore<bool> for bool {
    fn from_core(_: Python<'_>, c: bool) -> PyResult<Self> {
        Ok(c)
    }
}

impl<C, W: FromCore<C>> FromCore<Option<C>> for Option<W> {
    fn from_core(py: Python<'_>, c: Option<C>) -> PyResult<Self> {
        c.map(|c| W::from_core(py, c)).transpose()
    }
}

/// `Name(field=repr, ...)` from the object's own attributes.
pub(crate) fn repr(obj: &Bound<'_, PyAny>, name: &str, fields: &[&str]) -> PyResult<String> {
    let parts = fields
        .iter()
        .map(|f| Ok(format!("{f}={}", obj.getattr(*f)?.repr()?)))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(format!("{name}({})", parts.join(", ")))
}

/// A frozen Python class around a core struct `quadland_core::$core<f64>`, with one read-only
/// attribute per listed field (converted by [`FromCore`]), optionally read-only attributes
/// for the core's `f64` accessor methods (`computed { zd, amplitude }`), `__repr__`, and
/// extra methods.
///
/// Every field of the core struct must be listed: a field added in the core fails to compile
/// here (`all_fields_exposed`) until the binding exposes it.
macro_rules! value_class {
    (
        $(#[$meta:meta])*
        $name:ident($core:ident) { $($field:ident: $ty:ty),* $(,)? }
        computed { $($computed:ident),* $(,)? }
        $($methods:tt)*
    ) => {
        $(#[$meta])*
        #[pyo3::pyclass(frozen, module = "quadland._quadland")]
        #[derive(Clone, Copy)]
        pub struct $name {
            pub(crate) inner: quadland_core::$core<f64>,
        }

        impl $crate::conversions::FromCore<quadland_core::$core<f64>> for $name {
            fn from_core(_: pyo3::Python<'_>, inner: quadland_core::$core<f64>) -> pyo3::PyResult<Self> {
                Ok(Self { inner })
            }
        }

        impl $name {
            #[allow(dead_code)]
            fn all_fields_exposed(c: quadland_core::$core<f64>) {
                let quadland_core::$core::<f64> { $($field: _),* } = c;
            }
        }

        #[pyo3::pymethods]
        impl $name {
            $(
                #[getter]
                fn $field(&self, py: pyo3::Python<'_>) -> pyo3::PyResult<$ty> {
                    <$ty as $crate::conversions::FromCore<_>>::from_core(py, self.inner.$field)
                }
            )*

            $(
                #[getter]
                fn $computed(&self) -> f64 {
                    self.inner.$computed()
                }
            )*

            fn __repr__(slf: &pyo3::Bound<'_, Self>) -> pyo3::PyResult<String> {
                $crate::conversions::repr(slf.as_any(), stringify!($name), &[$(stringify!($field)),*])
            }

            $($methods)*
        }
    };
    (
        $(#[$meta:meta])*
        $name:ident($core:ident) { $($field:ident: $ty:ty),* $(,)? }
        $($methods:tt)*
    ) => {
        $crate::conversions::value_class! {
            $(#[$meta])*
            $name($core) { $($field: $ty),* }
            computed {}
            $($methods)*
        }
    };
}

pub(crate) use value_class;
