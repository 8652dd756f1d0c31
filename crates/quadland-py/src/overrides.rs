//! The one override path: Python values become dotted-key patches `(key, toml::Value)` that
//! [`apply`] merges onto a serde configuration (a `LanderConfig`, a `Scenario`), exactly as
//! the CLI's `--set key=value` and scenario files do.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// One patch: a dotted key and its value; `None` clears an optional field.
pub(crate) type Patch = (String, Option<toml::Value>);

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_string())
}

/// A Python value as a TOML value (bool, int, float, str, lists/tuples and dicts of them,
/// numpy scalars); `None` is `None`.
fn value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Option<toml::Value>> {
    if v.is_none() {
        return Ok(None);
    }
    pythonize::depythonize::<toml::Value>(v)
        .or_else(|_| {
            // numpy scalars that are not float/int subclasses: through __index__/__float__.
            let py_num = if v.hasattr("__index__")? {
                v.call_method0("__index__")?
            } else {
                v.call_method0("__float__")?
            };
            pythonize::depythonize::<toml::Value>(&py_num).map_err(PyErr::from)
        })
        .map(Some)
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "`{key}`: a value must be bool, int, float, str or a list or dict of them (got {})",
                type_name(v)
            ))
        })
}

fn key_str(k: &Bound<'_, PyAny>, of: &str) -> PyResult<String> {
    k.cast::<PyString>()
        .map(|s| s.to_string())
        .map_err(|_| PyTypeError::new_err(format!("keys of `{of}` must be str")))
}

/// `{"dotted.key": value}` (the `overrides` argument of `simulate`) as patches.
pub(crate) fn from_flat(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Patch>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let d = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "`overrides` must be a dict {{\"dotted.key\": value}} (got {})",
            type_name(obj)
        ))
    })?;
    d.iter()
        .map(|(k, v)| {
            let key = key_str(&k, "overrides")?;
            let v = value(&key, &v)?;
            Ok((key, v))
        })
        .collect()
}

/// A nested dict (`{"arc": {"mass": 0.6}}`) as patches with dotted keys (`arc.mass`).
pub(crate) fn from_nested(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Patch>> {
    let d = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "a configuration must be a dict (got {})",
            type_name(obj)
        ))
    })?;
    let mut out = Vec::new();
    nested_into(d, "", &mut out)?;
    Ok(out)
}

fn nested_into(d: &Bound<'_, PyDict>, prefix: &str, out: &mut Vec<Patch>) -> PyResult<()> {
    for (k, v) in d.iter() {
        let key = format!("{prefix}{}", key_str(&k, prefix.trim_end_matches('.'))?);
        match v.cast::<PyDict>() {
            Ok(sub) => nested_into(sub, &format!("{key}."), out)?,
            Err(_) => out.push((key.clone(), value(&key, &v)?)),
        }
    }
    Ok(())
}

/// A patch that could not be applied, with the full dotted key.
pub(crate) enum OverrideError {
    /// The configuration has no such key.
    UnknownKey(String),
    /// The value does not have the key's type.
    WrongType { key: String, message: String },
}

impl From<OverrideError> for PyErr {
    fn from(e: OverrideError) -> Self {
        match e {
            OverrideError::UnknownKey(k) => PyValueError::new_err(format!("unknown key `{k}`")),
            OverrideError::WrongType { key, message } => {
                PyTypeError::new_err(format!("`{key}`: {message}"))
            }
        }
    }
}

/// Merges `patches` onto `base`.
///
/// Interim: replaced by `quadland_sim::overrides::apply` once branch `sim` provides it.
pub(crate) fn apply<C: Serialize + DeserializeOwned>(
    base: &C,
    patches: &[Patch],
) -> Result<C, OverrideError> {
    let wrong = |key: &str, e: &dyn std::fmt::Display| OverrideError::WrongType {
        key: key.to_string(),
        message: e.to_string(),
    };
    let mut tree = toml::Value::try_from(base).map_err(|e| wrong("", &e))?;
    for (key, v) in patches {
        let mut parts: Vec<&str> = key.split('.').collect();
        let last = parts.pop().unwrap_or_default();
        let mut node = &mut tree;
        for p in parts {
            node = node
                .get_mut(p)
                .filter(|n| n.is_table())
                .ok_or_else(|| OverrideError::UnknownKey(key.clone()))?;
        }
        let table = node
            .as_table_mut()
            .ok_or_else(|| OverrideError::UnknownKey(key.clone()))?;
        match v {
            Some(v) => {
                table.insert(last.to_string(), v.clone());
            }
            None => {
                table.remove(last);
            }
        }
        // Deserialise after each patch so that an error names the key that caused it.
        C::deserialize(tree.clone()).map_err(|e| {
            let m = e.to_string();
            if m.contains("unknown field") {
                OverrideError::UnknownKey(key.clone())
            } else {
                wrong(key, &m)
            }
        })?;
    }
    let out = C::deserialize(tree).map_err(|e| wrong("", &e))?;
    // serde ignores keys a struct does not have (unless it denies unknown fields): every
    // patched key must be found again in the result.
    let back = toml::Value::try_from(&out).map_err(|e| wrong("", &e))?;
    for (key, v) in patches {
        if v.is_some() && key.split('.').try_fold(&back, |n, p| n.get(p)).is_none() {
            return Err(OverrideError::UnknownKey(key.clone()));
        }
    }
    Ok(out)
}
