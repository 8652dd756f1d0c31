//! Bindings of `quadland-sim`: `simulate`, `sweep`, `scenarios`, `scenario_toml`,
//! `read_log`, `log_info` and the `SimResult` class.
//!
//! Every Rust run happens with the GIL released (`Python::detach`) and inside
//! `catch_unwind`, so a bug in the simulator surfaces as a `RuntimeError`, never as a
//! panic reaching Python.

use crate::conversions::to_py;
use crate::conversions::type_name;
use crate::errors::{run_detached, run_interruptible, scenario_err, sim_err};
use crate::overrides::{self, Patch};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyAttributeError, PyImportError, PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString};
use quadland_sim::{MODE_NAMES, PHASE_NAMES, Scenario};
use std::collections::BTreeMap;
use std::path::PathBuf;

// ---------------------------------------------------------------------------------------
// arguments
// ---------------------------------------------------------------------------------------

/// A non-negative int argument (not a bool), else `TypeError`/`ValueError` naming it.
fn u64_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    if obj.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "`{name}` must be an int, not bool"
        )));
    }
    let i = obj
        .call_method0("__index__")
        .map_err(|_| {
            PyTypeError::new_err(format!("`{name}` must be an int (got {})", type_name(obj)))
        })?
        .extract::<i128>()
        .map_err(|_| PyValueError::new_err(format!("`{name}` is out of range")))?;
    u64::try_from(i)
        .map_err(|_| PyValueError::new_err(format!("`{name}` must be in 0..=2**64-1 (got {i})")))
}

/// A `str` or `os.PathLike` argument as a path.
fn path_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<PathBuf> {
    let os = obj.py().import("os")?;
    let p = os.getattr("fspath")?.call1((obj,)).map_err(|_| {
        PyTypeError::new_err(format!(
            "`{name}` must be a str or os.PathLike (got {})",
            type_name(obj)
        ))
    })?;
    let s: String = p
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("`{name}` must be a str path, not bytes")))?;
    Ok(PathBuf::from(s))
}

/// The scenario argument: a built-in name, or a TOML file (a path ending in `.toml`, an
/// existing file, or any `os.PathLike`).
fn load_scenario(obj: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    let as_file = if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        let s: &str = &s;
        if s.ends_with(".toml") || std::path::Path::new(s).is_file() {
            Some(PathBuf::from(s))
        } else {
            return Scenario::builtin(s).map_err(|e| {
                PyValueError::new_err(format!(
                    "{e}; built-in scenarios: {}",
                    Scenario::builtin_names().join(", ")
                ))
            });
        }
    } else if obj.hasattr("__fspath__")? {
        Some(path_arg("scenario", obj)?)
    } else {
        return Err(PyTypeError::new_err(format!(
            "`scenario` must be a built-in scenario name or a path to a TOML file (got {})",
            type_name(obj)
        )));
    };
    let path = as_file.unwrap_or_default();
    let text = std::fs::read_to_string(&path).map_err(PyErr::from)?;
    Scenario::from_toml_str(&text)
        .map_err(|e| PyValueError::new_err(format!("scenario file {}: {e}", path.display())))
}

/// `scenario` with the patches applied (the same merge as the CLI's `--set`), validated.
fn with_overrides(sc: Scenario, patches: &[Patch]) -> PyResult<Scenario> {
    if patches.is_empty() {
        return Ok(sc);
    }
    let sc: Scenario = overrides::apply(&sc, patches)?;
    sc.validate().map_err(scenario_err)?;
    Ok(sc)
}

fn object_array<'py>(
    py: Python<'py>,
    items: Vec<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let arr = np.getattr("empty")?.call1((items.len(), "object"))?;
    for (i, x) in items.into_iter().enumerate() {
        arr.set_item(i, x)?;
    }
    Ok(arr)
}

fn name_map<'py>(py: Python<'py>, names: &[&str]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (i, n) in names.iter().enumerate() {
        d.set_item(i, *n)?;
    }
    Ok(d)
}

// ---------------------------------------------------------------------------------------
// SimResult
// ---------------------------------------------------------------------------------------

/// The result of `simulate()`: one float64 numpy array per signal, at the control rate.
///
/// Signals (see `signals`) are attributes (`r.z`, `r.u`) and items (`r["z"]`): t, z,
/// z_dot, zd, zd_dot, z_hat, z_dot_hat, zd_hat, zd_dot_hat, omega_hat, z_ref, z_ref_dot,
/// z_ref_ddot, u, theta_hat, w1, w2, nis, mode, phase, rel_distance, accel_meas (NaN
/// where a value does not exist, e.g. estimates before the UKF runs). `mode` and `phase`
/// hold integers; `mode_names` / `phase_names` map them to names. `summary` is a dict of
/// the numbers the run is judged by; `to_pandas()` returns a DataFrame.
#[pyclass(frozen, module = "quadland._quadland")]
pub struct SimResult {
    columns: Vec<(&'static str, Py<PyArray1<f64>>)>,
    summary: Py<PyDict>,
    scenario: String,
    seed: u64,
    len: usize,
}

impl SimResult {
    fn column(&self, py: Python<'_>, name: &str) -> Option<Py<PyArray1<f64>>> {
        self.columns
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, a)| a.clone_ref(py))
    }
}

#[pymethods]
impl SimResult {
    /// Names of the signals, in a fixed order.
    #[getter]
    fn signals(&self) -> Vec<&'static str> {
        self.columns.iter().map(|(n, _)| *n).collect()
    }

    /// The run's summary: landed, landing_time, planned_landing_time, trigger_time,
    /// touchdown_velocity, min_clearance, max_tracking_error, final_tracking_error,
    /// zd_error_rms, zd_error_max, attempts, aborts, abort_reasons, final_mode, sim_time,
    /// interrupted (a fresh copy on every access).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.summary.bind(py).copy()
    }

    /// `mode` column integer → mode name.
    #[getter]
    fn mode_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        name_map(py, &MODE_NAMES)
    }

    /// `phase` column integer → reference phase name.
    #[getter]
    fn phase_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        name_map(py, &PHASE_NAMES)
    }

    /// Name of the scenario that was run.
    #[getter]
    fn scenario(&self) -> &str {
        &self.scenario
    }

    /// Seed of the run.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The signals as a pandas DataFrame (one column per signal), plus the string
    /// columns `mode_name` and `phase_name`. Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "SimResult.to_pandas() needs pandas (pip install pandas): {e}"
            ))
        })?;
        let d = PyDict::new(py);
        for (n, a) in &self.columns {
            d.set_item(*n, a.bind(py))?;
        }
        let maps: [(&str, &[&str], &str); 2] = [
            ("mode", &MODE_NAMES, "mode_name"),
            ("phase", &PHASE_NAMES, "phase_name"),
        ];
        for (col, names, out) in maps {
            if let Some(a) = self.column(py, col) {
                let v: Vec<f64> = a.bind(py).to_vec()?;
                let items = v
                    .iter()
                    .map(|x| {
                        let i = *x as usize;
                        let s = if x.is_finite() && *x >= 0.0 {
                            names.get(i).copied().unwrap_or("?")
                        } else {
                            "?"
                        };
                        PyString::new(py, s).into_any()
                    })
                    .collect();
                d.set_item(out, object_array(py, items)?)?;
            }
        }
        pd.getattr("DataFrame")?.call1((d,))
    }

    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "no signal {name:?} (signals: {})",
                self.signals().join(", ")
            ))
        })
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyArray1<f64>>> {
        self.column(py, name).ok_or_else(|| {
            PyAttributeError::new_err(format!("'SimResult' object has no attribute {name:?}"))
        })
    }

    fn __contains__(&self, name: &str) -> bool {
        self.columns.iter().any(|(n, _)| *n == name)
    }

    fn __len__(&self) -> usize {
        self.len
    }

    fn __dir__(slf: &Bound<'_, Self>) -> PyResult<Vec<String>> {
        let mut names: Vec<String> = slf
            .get_type()
            .dir()?
            .iter()
            .filter_map(|x| x.extract::<String>().ok())
            .collect();
        names.extend(slf.get().columns.iter().map(|(n, _)| n.to_string()));
        Ok(names)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let s = self.summary.bind(py);
        let get = |k: &str| {
            s.get_item(k)
                .ok()
                .flatten()
                .and_then(|v| v.repr().ok().map(|r| r.to_string()))
                .unwrap_or_default()
        };
        format!(
            "SimResult(scenario={:?}, seed={}, samples={}, landed={}, landing_time={}, touchdown_velocity={})",
            self.scenario,
            self.seed,
            self.__len__(),
            get("landed"),
            get("landing_time"),
            get("touchdown_velocity")
        )
    }
}

// ---------------------------------------------------------------------------------------
// functions
// ---------------------------------------------------------------------------------------

/// Runs one closed-loop simulation (sensors → Lander → plant) of `scenario`: a built-in
/// name (see `scenarios()`; None: the first, the default scenario) or a path to a TOML
/// scenario file (a str ending in `.toml`, an existing file, or an os.PathLike). `seed`
/// None takes the scenario's own `seed`, as the CLI does. `overrides` is a dict
/// {"dotted.key": value} applied like the CLI's `--set` (e.g. {"lander.limits.v_max": 1.0});
/// values may be bool, int, float, str or lists or dicts of them (None clears an optional
/// key). `log` is a path where an MCAP log of the run is written (None: no log), its
/// messages in `log_format` ("protobuf", the default, with Foxglove's 3-D scene topics;
/// or "json"). The run
/// releases the GIL. Ctrl-C raises `KeyboardInterrupt` within half a second; a log being
/// written is then finished first, so the file is a complete MCAP of the run so far.
///
/// Raises ValueError for an unknown scenario, an unknown override key or a value out of
/// its bound (the message names the key), TypeError for arguments of the wrong type,
/// OSError when a file cannot be read or written.
#[pyfunction]
#[pyo3(
    signature = (scenario = None, *, seed = None, log = None, overrides = None, log_format = "protobuf")
)]
pub fn simulate(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    log: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyAny>>,
    log_format: &str,
) -> PyResult<SimResult> {
    let log_options = quadland_sim::LogOptions {
        format: log_format.parse().map_err(|_| {
            pyo3::exceptions::PyValueError::new_err(format!(
                "log_format {log_format:?}: expected \"protobuf\" or \"json\""
            ))
        })?,
        ..quadland_sim::LogOptions::default()
    };
    let sc = match scenario {
        Some(s) if !s.is_none() => load_scenario(s)?,
        _ => Scenario::builtin(quadland_sim::scenario::DEFAULT_SCENARIO).map_err(scenario_err)?,
    };
    let sc = with_overrides(sc, &overrides::from_flat(overrides)?)?;
    // As the CLI: without a seed, the scenario's own.
    let seed = match seed {
        Some(s) if !s.is_none() => u64_arg("seed", s)?,
        _ => sc.seed,
    };
    let log = match log {
        Some(l) if !l.is_none() => Some(path_arg("log", l)?),
        _ => None,
    };
    let sc2 = sc.clone();
    let res = run_interruptible(py, "simulate", None, move |stop, _| {
        quadland_sim::simulate_logged(&sc2, seed, log.as_deref(), &log_options, Some(stop))
    })?;
    let columns = res
        .trace
        .columns()
        .into_iter()
        .map(|(n, v)| (n, PyArray1::from_slice(py, v).unbind()))
        .collect();
    Ok(SimResult {
        columns,
        summary: to_py(py, &res.summary)?.cast_into::<PyDict>()?.unbind(),
        scenario: sc.name,
        seed,
        len: res.trace.len(),
    })
}

/// Monte Carlo: `n` randomized copies of `scenario` after `overrides` (as in `simulate`),
/// randomized as the CLI's `quadland sweep` does (`quadland_sim::sweep`); per-run seeds
/// derive from `seed` (None: 0), so the result does not depend on `threads`. Runs in
/// parallel in Rust (rayon; `threads` sets the size of a local pool, None: one per core)
/// with the GIL released. Returns one array per field of the simulator's sweep row
/// (`quadland_sim::SweepRow`), in run order, nested structs flattened in: `index`, `seed`,
/// the drawn inputs (`hs`, `tp`, `gamma` — NaN for a deck that is not a sea —,
/// `amplitude_scale`, `freq_scale`, `accel_bias`, `latency`, `dropout_prob`, `burst_prob`,
/// `burst_len`, `mass`, `rotor_radius`, `control_rate_hz`), the deck's significant motion
/// `sig_deck_speed` (m/s) and `sig_deck_accel` (m/s²), `envelope` ("inside",
/// "up_to_twice", "outside"), `outcome` ("soft", "firm", "hard", "declined", "aborted",
/// "unfinished", "non_finite"), `reason` ("" for a landing), then the summary's fields
/// (landed, landing_time, ..., final_mode, sim_time, ...). Floats are float64, counters
/// int64, `seed` uint64, flags bool, strings and lists object arrays.
///
/// `progress`, when given, is called from the calling thread with the number of finished
/// runs (at most every 50 ms, and once at the end). Ctrl-C raises `KeyboardInterrupt`
/// within half a second and returns nothing. `quadland.sweep` wraps this function with
/// `executor=` (chunks on any `concurrent.futures.Executor`) and `progress=True` (tqdm).
#[pyfunction]
#[pyo3(
    signature = (scenario, n, *, seed = None, threads = None, overrides = None, progress = None)
)]
pub fn sweep<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
    seed: Option<&Bound<'py, PyAny>>,
    threads: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyAny>>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = sweep_args(scenario, n, seed, threads, overrides)?;
    run_sweep(py, a.sc, 0, a.n, a.seed, a.threads, progress)
}

/// A campaign's arguments, checked as `sweep` checks them.
struct SweepArgs {
    sc: Scenario,
    n: usize,
    seed: u64,
    threads: Option<usize>,
}

fn sweep_args(
    scenario: &Bound<'_, PyAny>,
    n: &Bound<'_, PyAny>,
    seed: Option<&Bound<'_, PyAny>>,
    threads: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyAny>>,
) -> PyResult<SweepArgs> {
    let sc = with_overrides(load_scenario(scenario)?, &overrides::from_flat(overrides)?)?;
    let n = count_arg("n", n)?;
    let seed = match seed {
        Some(s) if !s.is_none() => u64_arg("seed", s)?,
        _ => 0,
    };
    let threads = threads_arg(threads)?;
    // What the sweep itself checks first, here too, so that a campaign handed to an
    // executor fails on the client, before anything is submitted.
    sc.validate().map_err(|e| sim_err(e.into()))?;
    sc.sweep.validate().map_err(sim_err)?;
    Ok(SweepArgs {
        sc,
        n,
        seed,
        threads,
    })
}

/// A run count: an int >= 1.
fn count_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let n = u64_arg(name, obj)?;
    if n == 0 {
        return Err(PyValueError::new_err(format!(
            "`{name}` must be >= 1 (got 0)"
        )));
    }
    usize::try_from(n).map_err(|_| PyValueError::new_err(format!("`{name}` is too large")))
}

/// `threads`: None (one per core) or an int in 1..=4096.
fn threads_arg(threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    match threads {
        Some(t) if !t.is_none() => {
            let t = u64_arg("threads", t)?;
            if t == 0 || t > 4096 {
                return Err(PyValueError::new_err(format!(
                    "`threads` must be in 1..=4096 or None (got {t})"
                )));
            }
            Ok(Some(t as usize))
        }
        _ => Ok(None),
    }
}

/// Runs `start..start + n` of the campaign, interruptible, as columns.
fn run_sweep<'py>(
    py: Python<'py>,
    sc: Scenario,
    start: usize,
    n: usize,
    seed: u64,
    threads: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let progress = progress.filter(|p| !p.is_none());
    if let Some(p) = progress {
        if !p.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "`progress` must be a callable or None (got {})",
                type_name(p)
            )));
        }
    }
    let end = start
        .checked_add(n)
        .ok_or_else(|| PyValueError::new_err("`start` + `n` is too large"))?;
    let rows = run_interruptible(py, "sweep", progress, move |stop, done| {
        let tick = || {
            done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        };
        quadland_sim::sweep_range(&sc, start..end, seed, threads, &tick, Some(stop))
    })?;
    rows_to_columns(py, &rows)
}

/// The campaign `sweep(scenario, n, seed=..., threads=..., overrides=...)` would run, checked
/// as it checks it, as plain data for an executor's workers: (the scenario's complete TOML
/// text after the overrides, n, seed). Used by `quadland.sweep(..., executor=...)`.
#[pyfunction]
#[pyo3(
    signature = (scenario, n, *, seed = None, threads = None, overrides = None)
)]
pub fn _sweep_plan(
    scenario: &Bound<'_, PyAny>,
    n: &Bound<'_, PyAny>,
    seed: Option<&Bound<'_, PyAny>>,
    threads: Option<&Bound<'_, PyAny>>,
    overrides: Option<&Bound<'_, PyAny>>,
) -> PyResult<(String, usize, u64)> {
    let a = sweep_args(scenario, n, seed, threads, overrides)?;
    let text = a.sc.to_toml_string().map_err(scenario_err)?;
    Ok((text, a.n, a.seed))
}

/// A worker's share of a campaign: runs `start..start + n` of the campaign of the scenario
/// given as TOML text (from `_sweep_plan`) and `seed`, on `threads` threads (None: one per
/// core), as the same columns as `sweep`. Its rows are those of `sweep` at those indices.
#[pyfunction]
#[pyo3(signature = (scenario_toml, start, n, seed, *, threads = None))]
pub fn _sweep_chunk<'py>(
    py: Python<'py>,
    scenario_toml: &str,
    start: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = Scenario::from_toml_str(scenario_toml)
        .map_err(|e| PyValueError::new_err(format!("scenario TOML: {e}")))?;
    let start = usize::try_from(u64_arg("start", start)?)
        .map_err(|_| PyValueError::new_err("`start` is too large"))?;
    let n = count_arg("n", n)?;
    let seed = u64_arg("seed", seed)?;
    let threads = threads_arg(threads)?;
    run_sweep(py, sc, start, n, seed, threads, None)
}

/// A serialised row as (name, value) leaves: nested structs (the summary, the inputs) are
/// flattened in by field name, as `parent.field` where a name is taken already.
fn flatten<'py>(
    d: &Bound<'py, PyDict>,
    prefix: &str,
    out: &mut Vec<(String, Bound<'py, PyAny>)>,
) -> PyResult<()> {
    for (k, v) in d.iter() {
        let k: String = k.extract()?;
        match v.cast::<PyDict>() {
            Ok(sub) => flatten(sub, &format!("{prefix}{k}."), out)?,
            Err(_) => {
                let name = if out.iter().any(|(n, _)| *n == k) {
                    format!("{prefix}{k}")
                } else {
                    k
                };
                out.push((name, v));
            }
        }
    }
    Ok(())
}

/// Sweep rows (serialised by serde, nested structs flattened in) as one numpy array per
/// field, typed by its values: bool, int64 (`seed`: uint64), float64, else object.
fn rows_to_columns<'py>(
    py: Python<'py>,
    rows: &[quadland_sim::SweepRow],
) -> PyResult<Bound<'py, PyDict>> {
    let mut cols: Vec<(String, Vec<Bound<'py, PyAny>>)> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let mut leaves = Vec::new();
        flatten(&to_py(py, r)?.cast_into::<PyDict>()?, "", &mut leaves)?;
        for (j, (k, v)) in leaves.into_iter().enumerate() {
            if i == 0 {
                cols.push((k, Vec::with_capacity(rows.len())));
            }
            if let Some((_, c)) = cols.get_mut(j) {
                c.push(v);
            }
        }
    }
    let np = py.import("numpy")?;
    let out = PyDict::new(py);
    for (name, values) in cols {
        let dtype = match values.first() {
            _ if name == "seed" => Some("uint64"),
            Some(v) if v.is_instance_of::<PyBool>() => Some("bool"),
            Some(v) if v.is_instance_of::<PyInt>() => Some("int64"),
            Some(v) if v.is_instance_of::<PyFloat>() => Some("float64"),
            _ => None,
        };
        let arr = match dtype {
            Some(t) => np.getattr("array")?.call1((PyList::new(py, values)?, t))?,
            None => object_array(py, values)?,
        };
        out.set_item(name, arr)?;
    }
    Ok(out)
}

/// The names of the built-in scenarios (the first is the
/// default of `simulate()`).
#[pyfunction]
pub fn scenarios() -> Vec<&'static str> {
    let mut names = Scenario::builtin_names();
    let def = quadland_sim::scenario::DEFAULT_SCENARIO;
    if let Some(p) = names.iter().position(|n| *n == def) {
        let d = names.remove(p);
        names.insert(0, d);
    }
    names
}

/// The complete TOML text (every key, defaults filled in) of
/// a built-in scenario or a scenario file; a starting point for a file of your own.
/// Raises ValueError for an unknown scenario.
#[pyfunction]
pub fn scenario_toml(scenario: &Bound<'_, PyAny>) -> PyResult<String> {
    load_scenario(scenario)?
        .to_toml_string()
        .map_err(scenario_err)
}

/// One JSON column as a numpy array: numbers/nulls → float64 (null → NaN), bools → bool,
/// fixed-length number arrays → 2-D float64, anything else (strings) → object array.
fn column_to_py<'py>(py: Python<'py>, col: &[serde_json::Value]) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    if col.iter().all(|v| v.is_number() || v.is_null()) {
        let v: Vec<f64> = col.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect();
        return Ok(PyArray1::from_vec(py, v).into_any());
    }
    if col.iter().all(V::is_boolean) {
        let v: Vec<bool> = col.iter().map(|v| v.as_bool().unwrap_or(false)).collect();
        return Ok(PyArray1::from_vec(py, v).into_any());
    }
    let rows: Option<Vec<Vec<f64>>> = col
        .iter()
        .map(|v| {
            v.as_array().and_then(|a| {
                a.iter()
                    .map(|x| match x {
                        V::Null => Some(f64::NAN),
                        x => x.as_f64(),
                    })
                    .collect()
            })
        })
        .collect();
    if let Some(rows) = rows {
        if let Ok(a) = PyArray2::from_vec2(py, &rows) {
            return Ok(a.into_any());
        }
    }
    let items = col
        .iter()
        .map(|v| match v {
            V::String(s) => Ok(PyString::new(py, s).into_any()),
            v => to_py(py, v),
        })
        .collect::<PyResult<Vec<_>>>()?;
    object_array(py, items)
}

/// Reads a quadland MCAP log (as written by `simulate(log=...)` or the CLI): topic →
/// field → array, one element per message in file order. Numbers are float64 (JSON null,
/// i.e. NaN or a missing sample, → NaN), booleans bool, the 5-vectors `x` / `p_diag` of
/// /estimate are (n, 5) float64, strings (phase, mode, reason) object arrays of str.
/// Raises OSError when the file cannot be read, ValueError when it is not a finished
/// MCAP log of JSON messages.
#[pyfunction]
pub fn read_log<'py>(py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let path = path_arg("path", path)?;
    let cols = run_detached(py, "read_log", move || {
        let topics = quadland_sim::log::read_log(&path)?;
        Ok(quadland_sim::log::to_columns(&topics))
    })?;
    let out = PyDict::new(py);
    for (topic, fields) in &cols {
        let d = PyDict::new(py);
        for (field, col) in fields {
            d.set_item(field, column_to_py(py, col)?)?;
        }
        out.set_item(topic, d)?;
    }
    Ok(out)
}

/// The metadata and attachments of a quadland MCAP log:
/// {"metadata": {scenario, seed, version, controller, ...} (str → str),
/// "attachments": {name: bytes} (the scenario is "scenario.toml")}.
#[pyfunction]
pub fn log_info<'py>(py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let path = path_arg("path", path)?;
    let info = run_detached(py, "log_info", move || {
        quadland_sim::log::read_log_info(&path)
    })?;
    let out = PyDict::new(py);
    let meta: BTreeMap<&str, &str> = info
        .metadata
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    out.set_item("metadata", meta)?;
    let att = PyDict::new(py);
    for (k, v) in &info.attachments {
        att.set_item(k, PyBytes::new(py, v))?;
    }
    out.set_item("attachments", att)?;
    Ok(out)
}
