//! The core's modes, phases, reasons and waiting reasons as Python enums.
//!
//! Each is a `(str, enum.Enum)` class built at import from the core's variants: the member
//! values are the core's `as_str()` texts (so `cmd.mode == "landing"` holds), the member
//! names are the variants' names in UPPER_SNAKE (`Reason.INFEASIBLE_PLATFORM_TOO_FAST`).
//! `str()` and f-strings give the value.

use crate::conversions::FromCore;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyList, PyType};
use quadland_core::{
    HoverInitFailure, InfeasibleReason, Mode, ModeChange, NotConsistent, Phase, Reason, Waiting,
};

const MODES: [Mode; 5] = [
    Mode::Hover,
    Mode::Landing,
    Mode::Touchdown,
    Mode::Off,
    Mode::Abort,
];
const PHASES: [Phase; 6] = [
    Phase::Accelerate,
    Phase::Coast,
    Phase::Decelerate,
    Phase::Landed,
    Phase::Hold,
    Phase::Flare,
];
const INFEASIBLE: [InfeasibleReason; 6] = [
    InfeasibleReason::DecelerationTooLow,
    InfeasibleReason::PlatformTooFast,
    InfeasibleReason::BelowPlatform,
    InfeasibleReason::CannotStopAbovePlatform,
    InfeasibleReason::VelocityOutOfBounds,
    InfeasibleReason::NumericalFailure,
];
const NOT_CONSISTENT: [NotConsistent; 3] = [
    NotConsistent::HeightVarying,
    NotConsistent::PlatformUncertain,
    NotConsistent::FrequencyUncertain,
];

/// Fails to compile when the core adds a variant that the lists above do not hold.
#[allow(dead_code)]
fn every_variant_listed(
    m: Mode,
    p: Phase,
    r: Reason,
    w: Waiting,
    n: NotConsistent,
    i: InfeasibleReason,
) {
    match m {
        Mode::Hover | Mode::Landing | Mode::Touchdown | Mode::Off | Mode::Abort => {}
    }
    match p {
        Phase::Accelerate
        | Phase::Coast
        | Phase::Decelerate
        | Phase::Landed
        | Phase::Hold
        | Phase::Flare => {}
    }
    match r {
        Reason::LandingStarted
        | Reason::Contact
        | Reason::MotorsOff
        | Reason::NisInconsistent
        | Reason::MeasurementTimeout
        | Reason::Infeasible(_)
        | Reason::EstimatorFault
        | Reason::ClimbComplete => {}
        // `#[non_exhaustive]` in the core: a new variant reaches Python through `as_str`
        // (the enum's value) even before it is listed here.
        _ => {}
    }
    match w {
        Waiting::CollectingHoverData
        | Waiting::HoverFitFailed(_)
        | Waiting::NoMeasurements
        | Waiting::NotConsistent(_)
        | Waiting::Infeasible(_) => {}
        _ => {}
    }
    match n {
        NotConsistent::HeightVarying
        | NotConsistent::PlatformUncertain
        | NotConsistent::FrequencyUncertain => {}
    }
    match i {
        InfeasibleReason::DecelerationTooLow
        | InfeasibleReason::PlatformTooFast
        | InfeasibleReason::BelowPlatform
        | InfeasibleReason::CannotStopAbovePlatform
        | InfeasibleReason::VelocityOutOfBounds
        | InfeasibleReason::NumericalFailure => {}
        _ => {}
    }
}

/// `Infeasible(PlatformTooFast)` → `INFEASIBLE_PLATFORM_TOO_FAST`.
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

fn member<V: core::fmt::Debug>(v: V, value: &'static str) -> (String, &'static str) {
    (upper_snake(&format!("{v:?}")), value)
}

fn mode_members() -> Vec<(String, &'static str)> {
    MODES.iter().map(|m| member(m, m.as_str())).collect()
}

fn phase_members() -> Vec<(String, &'static str)> {
    PHASES.iter().map(|p| member(p, p.as_str())).collect()
}

fn reason_members() -> Vec<(String, &'static str)> {
    let mut v: Vec<_> = [
        Reason::LandingStarted,
        Reason::Contact,
        Reason::MotorsOff,
        Reason::NisInconsistent,
        Reason::MeasurementTimeout,
        Reason::EstimatorFault,
        Reason::ClimbComplete,
    ]
    .iter()
    .map(|r| member(r, r.as_str()))
    .collect();
    v.extend(
        INFEASIBLE
            .map(Reason::Infeasible)
            .map(|r| member(r, r.as_str())),
    );
    v
}

fn waiting_members() -> Vec<(String, &'static str)> {
    let mut v: Vec<_> = [Waiting::CollectingHoverData, Waiting::NoMeasurements]
        .iter()
        .map(|w| member(w, w.as_str()))
        .collect();
    // Every HoverFitFailed(_) has the same text: one member, named without the payload.
    let fit = Waiting::HoverFitFailed(HoverInitFailure::Singular);
    v.push(("HOVER_FIT_FAILED".to_string(), fit.as_str()));
    v.extend(
        NOT_CONSISTENT
            .map(Waiting::NotConsistent)
            .map(|w| member(w, w.as_str())),
    );
    v.extend(
        INFEASIBLE
            .map(Waiting::Infeasible)
            .map(|w| member(w, w.as_str())),
    );
    v
}

static MODE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static PHASE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static REASON: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static WAITING: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// The four enum classes, in module order: (name, doc, members, cell).
type EnumSpec = (
    &'static str,
    &'static str,
    fn() -> Vec<(String, &'static str)>,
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
        let kwargs = PyDict::new(py);
        kwargs.set_item("type", &str_type)?;
        kwargs.set_item("module", "quadland._quadland")?;
        let cls = enum_cls
            .call((name, PyList::new(py, members())?), Some(&kwargs))?
            .cast_into::<PyType>()?;
        cls.setattr("__doc__", doc)?;
        // str(member) and f"{member}" give the value, as for the plain strings before.
        cls.setattr("__str__", str_type.getattr("__str__")?)?;
        cls.setattr("__format__", str_type.getattr("__format__")?)?;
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
    Ok(cls.bind(py).call1((value,))?.unbind())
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
    PHASES.into_iter().find(|p| p.as_str() == s).ok_or_else(|| {
        let names: Vec<&str> = PHASES.iter().map(|p| p.as_str()).collect();
        pyo3::exceptions::PyValueError::new_err(format!(
            "`phase` must be one of {} (got {s:?})",
            names.join(", ")
        ))
    })
}
