//! The core's modes, phases, reasons and waiting reasons as Python enums.
//!
//! Each is a `(str, enum.Enum)` class built at import from every value of the core enum,
//! enumerated through its serde `Deserialize` ([`crate::variants`]), so a variant added in
//! the core (`Reason`, `Waiting`, `InfeasibleReason` are `#[non_exhaustive]`) is a member
//! with no edit here: the member values are the core's `as_str()` texts (so
//! `cmd.mode == "landing"` holds), the member names are the variants' names in UPPER_SNAKE
//! (`Reason.INFEASIBLE_PLATFORM_TOO_FAST`). `str()` and f-strings give the value.

use crate::conversions::FromCore;
use crate::variants::all_values;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};
use quadland_core::{Mode, ModeChange, Phase, Reason, Waiting};
use serde::de::DeserializeOwned;

/// `PlatformTooFast` → `PLATFORM_TOO_FAST`.
fn upper_snake(debug: &str) -> String {
    let mut out = String::new();
    let mut prev_lower = false;
    for ch in debug.chars() {
        match ch {
            '(' => {
                out.push('_');
                prev_lower = false;
            }
            ')' => {}
            c if c.is_ascii_uppercase() => {
                if prev_lower {
                    out.push('_');
                }
                out.push(c);
                prev_lower = false;
            }
            c => {
                out.push(c.to_ascii_uppercase());
                prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
            }
        }
    }
    out
}

/// The members of the Python enum for the core enum `T`, from every value of `T`
/// ([`all_values`]): one member per distinct `as_str()` text, in declaration order, named
/// by the variant path in UPPER_SNAKE (`Reason::Infeasible(PlatformTooFast)` →
/// `INFEASIBLE_PLATFORM_TOO_FAST`). Values whose text does not depend on the payload
/// (every `Waiting::HoverFitFailed(_)`) make one member named by their common prefix
/// (`HOVER_FIT_FAILED`). Also returns the variants that could not be enumerated.
fn members<T: DeserializeOwned>(
    text: fn(&T) -> &'static str,
) -> (Vec<(String, &'static str)>, Vec<String>) {
    let (values, unlisted) = all_values::<T>();
    let mut groups: Vec<(&'static str, Vec<Vec<&'static str>>)> = Vec::new();
    for (path, v) in values {
        let t = text(&v);
        match groups.iter_mut().find(|(g, _)| *g == t) {
            Some((_, paths)) => paths.push(path),
            None => groups.push((t, vec![path])),
        }
    }
    let named = groups
        .into_iter()
        .map(|(t, paths)| {
            let first = paths.first().cloned().unwrap_or_default();
            let common = first
                .iter()
                .enumerate()
                .take_while(|(i, n)| paths.iter().all(|p| p.get(*i) == Some(*n)))
                .count();
            let path = match common {
                0 => first.as_slice(),
                n => first.get(..n).unwrap_or(first.as_slice()),
            };
            let name: Vec<String> = path.iter().map(|n| upper_snake(n)).collect();
            (name.join("_"), t)
        })
        .collect();
    (named, unlisted)
}

fn mode_members() -> (Vec<(String, &'static str)>, Vec<String>) {
    members::<Mode>(|m| m.as_str())
}

fn phase_members() -> (Vec<(String, &'static str)>, Vec<String>) {
    members::<Phase>(|p| p.as_str())
}

fn reason_members() -> (Vec<(String, &'static str)>, Vec<String>) {
    members::<Reason>(|r| r.as_str())
}

fn waiting_members() -> (Vec<(String, &'static str)>, Vec<String>) {
    members::<Waiting>(|w| w.as_str())
}

static MODE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static PHASE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static REASON: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static WAITING: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// The four enum classes, in module order: (name, doc, members, cell).
type EnumSpec = (
    &'static str,
    &'static str,
    fn() -> (Vec<(String, &'static str)>, Vec<String>),
    &'static PyOnceLock<Py<PyType>>,
);

const ENUMS: [EnumSpec; 4] = [
    (
        "Mode",
        "The Lander's mode (hover, landing, touchdown, off, abort).",
        mode_members,
        &MODE,
    ),
    (
        "Phase",
        "The phase of the landing reference (eq. 15), plus hold and flare.",
        phase_members,
        &PHASE,
    ),
    (
        "Reason",
        "Why the Lander's mode changed.",
        reason_members,
        &REASON,
    ),
    (
        "Waiting",
        "Why a landing request has not started yet.",
        waiting_members,
        &WAITING,
    ),
];

/// Builds the enum classes and adds them to the module `m`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let enum_cls = py.import("enum")?.getattr("Enum")?;
    let str_type = py.get_type::<pyo3::types::PyString>();
    for (name, doc, members, cell) in ENUMS {
        let (members, unlisted) = members();
        let kwargs = PyDict::new(py);
        kwargs.set_item("type", &str_type)?;
        kwargs.set_item("module", "quadland._quadland")?;
        let cls = enum_cls
            .call((name, PyList::new(py, members)?), Some(&kwargs))?
            .cast_into::<PyType>()?;
        cls.setattr("__doc__", doc)?;
        // str(member) and f"{member}" give the value, as for the plain strings before.
        cls.setattr("__str__", str_type.getattr("__str__")?)?;
        cls.setattr("__format__", str_type.getattr("__format__")?)?;
        // Core variants whose values cannot be enumerated (data that is not an enum); empty
        // for every enum today, and the tests check it stays so. Such a value still reaches
        // Python, as its plain `as_str()` text (see `lookup`).
        cls.setattr("_unlisted", PyTuple::new(py, unlisted)?)?;
        m.add(name, &cls)?;
        let _ = cell.set(py, cls.unbind());
    }
    Ok(())
}

/// The member of the enum in `cell` whose value is `value`.
fn lookup(py: Python<'_>, cell: &PyOnceLock<Py<PyType>>, value: &str) -> PyResult<Py<PyAny>> {
    let cls = cell.get(py).ok_or_else(|| {
        pyo3::exceptions::PyRuntimeError::new_err("quadland enums are not initialised")
    })?;
    match cls.bind(py).call1((value,)) {
        Ok(m) => Ok(m.unbind()),
        // Only a variant in `_unlisted` can miss; it is handed over as its text.
        Err(_) => Ok(pyo3::types::PyString::new(py, value).into_any().unbind()),
    }
}

/// A Python enum member standing for a core enum value.
pub(crate) struct Member(pub(crate) Py<PyAny>);

impl<'py> IntoPyObject<'py> for Member {
    type Target = PyAny;
    type Output = Bound<'py, PyAny>;
    type Error = std::convert::Infallible;
    fn into_pyobject(self, py: Python<'py>) -> Result<Self::Output, Self::Error> {
        Ok(self.0.into_bound(py))
    }
}

/// Each core enum maps to the member of its Python enum with the same `as_str()`.
macro_rules! member_from_core {
    ($($core:ty => $cell:ident),* $(,)?) => {$(
        impl FromCore<$core> for Member {
            fn from_core(py: Python<'_>, c: $core) -> PyResult<Self> {
                lookup(py, &$cell, c.as_str()).map(Member)
            }
        }
    )*};
}

member_from_core!(Mode => MODE, Phase => PHASE, Reason => REASON, Waiting => WAITING);

/// A mode change as the tuple (from, to, reason) of enum members.
impl FromCore<ModeChange> for (Member, Member, Member) {
    fn from_core(py: Python<'_>, c: ModeChange) -> PyResult<Self> {
        Ok((
            Member::from_core(py, c.from)?,
            Member::from_core(py, c.to)?,
            Member::from_core(py, c.reason)?,
        ))
    }
}

/// A phase given from Python (a `Phase` member or its value) as the core's phase.
pub(crate) fn phase_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Phase> {
    let s: String = obj.str()?.extract()?;
    let phases: Vec<Phase> = all_values::<Phase>()
        .0
        .into_iter()
        .map(|(_, p)| p)
        .collect();
    phases
        .iter()
        .copied()
        .find(|p| p.as_str() == s)
        .ok_or_else(|| {
            let names: Vec<&str> = phases.iter().map(|p| p.as_str()).collect();
            pyo3::exceptions::PyValueError::new_err(format!(
                "`phase` must be one of {} (got {s:?})",
                names.join(", ")
            ))
        })
}
