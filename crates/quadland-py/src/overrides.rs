//! The one override path: Python values become dotted-key patches `(key, toml::Value)` that
//! `quadland_sim::overrides::apply` merges onto a serde configuration (a `LanderConfig`, a
//! `Scenario`), exactly as the CLI's `--set key=value` and scenario files do.

use crate::conversions::type_name;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use quadland_sim::overrides::{self, OverrideError};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// One patch: a dotted key and its value; `None` clears an optional field.
pub(crate) type Patch = (String, Option<toml::Value>);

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

/// The simulator's override error as a Python exception: an unknown key is a `ValueError`,
/// a value of the wrong type a `TypeError`; the message names the full dotted key.
fn override_err(e: OverrideError) -> PyErr {
    match e {
        OverrideError::WrongType { .. } => PyTypeError::new_err(e.to_string()),
        OverrideError::UnknownKey { .. } => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// Merges `patches` onto `base` with `quadland_sim::overrides::apply` (the path of scenario
/// files and `--set`), then clears the optional fields patched with `None`. Bounds are the
/// caller's `validate()`.
pub(crate) fn apply<C: Serialize + DeserializeOwned>(base: &C, patches: &[Patch]) -> PyResult<C> {
    let values: Vec<(String, toml::Value)> = patches
        .iter()
        .filter_map(|(k, v)| v.clone().map(|v| (k.clone(), v)))
        .collect();
    let out = overrides::apply(base, &values).map_err(override_err)?;
    let cleared: Vec<&str> = patches
        .iter()
        .filter(|(_, v)| v.is_none())
        .map(|(k, _)| k.as_str())
        .collect();
    clear(out, &cleared)
}

/// Sets the optional fields `keys` to None. serde writes `None` as an absent key, which TOML
/// patches cannot express: the key is removed from the serialised configuration, which is
/// then read back. A key the configuration does not have, or one that is not optional (it
/// comes back with a value), is an error naming it.
fn clear<C: Serialize + DeserializeOwned>(cfg: C, keys: &[&str]) -> PyResult<C> {
    if keys.is_empty() {
        return Ok(cfg);
    }
    let unrepresentable = |e: &dyn std::fmt::Display| PyRuntimeError::new_err(e.to_string());
    let mut doc = toml::Value::try_from(&cfg).map_err(|e| unrepresentable(&e))?;
    for key in keys {
        // Is it a key at all? A probe value of any type gives UnknownKey only if not.
        if let Err(e @ OverrideError::UnknownKey { .. }) =
            overrides::apply(&cfg, &[(key.to_string(), toml::Value::Boolean(false))])
        {
            return Err(override_err(e));
        }
        let (parent, leaf) = key.rsplit_once('.').unwrap_or(("", key));
        let table = parent
            .split('.')
            .filter(|p| !p.is_empty())
            .try_fold(&mut doc, |node, p| node.get_mut(p))
            .and_then(|node| node.as_table_mut());
        if let Some(t) = table {
            t.remove(leaf);
        }
    }
    let out: C = doc.try_into().map_err(|e: toml::de::Error| {
        PyTypeError::new_err(format!(
            "None given for `{}`, which is not optional: {}",
            keys.join("`, `"),
            e.message()
        ))
    })?;
    let back = toml::Value::try_from(&out).map_err(|e| unrepresentable(&e))?;
    for key in keys {
        if key.split('.').try_fold(&back, |n, p| n.get(p)).is_some() {
            return Err(PyTypeError::new_err(format!(
                "`{key}` is not optional: it cannot be None"
            )));
        }
    }
    Ok(out)
}
