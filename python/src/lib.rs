//! `granchain._native`: the compiled half of the `granchain` Python package.
//!
//! Every call goes through the same library functions as the command line (`run::simulate`,
//! `Config::set`, `study::advise::advise`, ...), so a Python result is the command line's
//! result bit for bit. The pure-Python layer (`python/granchain/__init__.py`) turns what is
//! returned here into result objects, and owns the exception classes raised from here.
//!
//! Long calls run on a worker thread with the GIL released; the calling thread waits for it,
//! re-acquiring the GIL every [`POLL`] to let Python handle signals (`check_signals`) and to
//! report progress. A Ctrl-C (Python's own SIGINT handler, never one of ours) asks the library
//! to stop through its interrupt flag, and the call raises `KeyboardInterrupt`. Panics are
//! caught and raised as `granchain.GranchainError`.

use granchain::config::Config;
use granchain::error::{ConfigErrors, InvalidValue, RunError};
use granchain::integrators::{self, MethodInfo, METHODS};
use granchain::progress::Progress;
use granchain::run::{RunOutput, INTERRUPTED};
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::Mutex;
use std::time::Duration;

/// How often a waiting call takes the GIL back to let Python see signals and to report
/// progress: short against the 0.2 s a Ctrl-C may take, long against the cost of taking it.
const POLL: Duration = Duration::from_millis(20);

// ------------------------------------------------------------------------------------------
// Errors: the classes live in granchain/errors.py so that they can have several bases
// (ConfigError is a ValueError) and attributes.

fn error(py: Python<'_>, class: &str, message: String) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let cls = py.import("granchain.errors")?.getattr(class)?;
        Ok(PyErr::from_value(cls.call1((message.clone(),))?))
    })();
    made.unwrap_or_else(|e| e)
}

fn set_attrs(err: &PyErr, py: Python<'_>, attrs: &[(&str, Py<PyAny>)]) {
    let v = err.value(py);
    for (k, x) in attrs {
        let _ = v.setattr(*k, x.bind(py));
    }
}

/// A bad config: `granchain.ConfigError` with the command line's message and every problem.
fn config_error(py: Python<'_>, message: String, problems: &[InvalidValue]) -> PyErr {
    let err = error(py, "ConfigError", message);
    let list = PyList::empty(py);
    for p in problems {
        let d = PyDict::new(py);
        let _ = d.set_item("key", &p.key);
        let _ = d.set_item("value", &p.value);
        let _ = d.set_item("allowed", &p.allowed);
        let _ = list.append(d);
    }
    set_attrs(&err, py, &[("problems", list.into_any().unbind())]);
    err
}

fn load_error(py: Python<'_>, e: granchain::config::LoadError) -> PyErr {
    let problems = match &e {
        granchain::config::LoadError::Invalid { errors, .. } => errors.0.clone(),
        _ => vec![],
    };
    config_error(py, e.to_string(), &problems)
}

fn resolve_error(py: Python<'_>, path: &str, e: &ConfigErrors) -> PyErr {
    config_error(py, format!("{path}: {e}"), &e.0)
}

fn keyboard_interrupt(message: String) -> PyErr {
    pyo3::exceptions::PyKeyboardInterrupt::new_err(message)
}

/// A failed run: `granchain.IntegrationError` with where, when and what.
fn run_error(py: Python<'_>, path: &str, e: RunError) -> PyErr {
    let none = || py.None();
    let num = |x: f64| PyFloat::new(py, x).into_any().unbind();
    let int = |x: u64| x.into_pyobject(py).unwrap().into_any().unbind();
    let text = |s: &str| PyString::new(py, s).into_any().unbind();
    let (kind, time, bead, quantity, step, contact) = match &e {
        RunError::Interrupted { time } => {
            return keyboard_interrupt(format!("interrupted at t = {time:.6e} s"))
        }
        RunError::NonFinite {
            quantity,
            bead,
            time,
            step,
        } => (
            "non_finite",
            num(*time),
            int(*bead as u64),
            text(quantity),
            int(*step),
            none(),
        ),
        RunError::Overlap {
            contact,
            time,
            step,
            ..
        } => (
            "overlap",
            num(*time),
            first_bead(contact).map_or_else(none, |b| int(b as u64)),
            text("overlap"),
            int(*step),
            text(contact),
        ),
        RunError::EnergyDrift { time, step, .. } => (
            "energy_drift",
            num(*time),
            none(),
            text("energy"),
            int(*step),
            none(),
        ),
        RunError::PeakNeverArrived { bead, time } => (
            "peak_never_arrived",
            num(*time),
            int(*bead as u64),
            text("velocity peak"),
            none(),
            none(),
        ),
        RunError::Solver { time, .. } => ("solver", num(*time), none(), none(), none(), none()),
        RunError::InvalidStop { .. } => ("invalid_stop", none(), none(), none(), none(), none()),
        RunError::TimeResolution { time, .. } => (
            "time_resolution",
            num(*time),
            none(),
            none(),
            none(),
            none(),
        ),
    };
    let err = error(py, "IntegrationError", format!("{path}: run failed: {e}"));
    set_attrs(
        &err,
        py,
        &[
            ("kind", text(kind)),
            ("time", time),
            ("bead", bead),
            ("quantity", quantity),
            ("step", step),
            ("contact", contact),
        ],
    );
    err
}

/// The first bead number named in a contact's description ("beads 12 and 13", "bead 1 and
/// the left wall").
fn first_bead(contact: &str) -> Option<usize> {
    contact
        .split(|c: char| !c.is_ascii_digit())
        .find(|s| !s.is_empty())
        .and_then(|s| s.parse().ok())
}

fn internal_error(py: Python<'_>, payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    error(
        py,
        "GranchainError",
        format!("internal error in granchain (please report it): {what}"),
    )
}

// ------------------------------------------------------------------------------------------
// Waiting for a call with the GIL released.

/// Progress of a call, written by the worker (any thread) and read by the waiting thread.
struct Tracker {
    total: AtomicU64,
    done: AtomicU64,
    /// A fraction set directly (single runs), as f64 bits; NaN when not set.
    fraction: AtomicU64,
}

impl Tracker {
    fn new() -> Self {
        Tracker {
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            fraction: AtomicU64::new(f64::NAN.to_bits()),
        }
    }
    fn set(&self, f: f64) {
        self.fraction.store(f.to_bits(), Ordering::Relaxed);
    }
    fn fraction(&self) -> Option<f64> {
        let f = f64::from_bits(self.fraction.load(Ordering::Relaxed));
        if !f.is_nan() {
            return Some(f);
        }
        let total = self.total.load(Ordering::Relaxed);
        (total > 0).then(|| (self.done.load(Ordering::Relaxed) as f64 / total as f64).min(1.0))
    }
}

impl Progress for Tracker {
    fn start(&self, total: u64, _label: &str) {
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }
    fn advance(&self, units: u64) {
        self.done.fetch_add(units, Ordering::Relaxed);
    }
}

/// Run `work` on a worker thread with the GIL released, and wait: every [`POLL`] take the GIL,
/// let Python run its signal handlers (a Ctrl-C raises `KeyboardInterrupt` there) and call
/// `progress(fraction)`. If either raises, the library is asked to stop (its interrupt flag),
/// the worker is waited for, the flag is cleared and the exception is raised. A panic of the
/// worker becomes `granchain.GranchainError`.
fn wait_for<T: Send>(
    py: Python<'_>,
    progress: Option<&Py<PyAny>>,
    work: impl FnOnce(&Tracker) -> T + Send,
) -> PyResult<T> {
    let tracker = Tracker::new();
    let (joined, stopped) = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = channel::<()>();
            let tr = &tracker;
            let worker = s.spawn(move || {
                let r = catch_unwind(AssertUnwindSafe(|| work(tr)));
                let _ = tx.send(());
                r
            });
            let mut stopped: Option<PyErr> = None;
            let mut shown = f64::NAN;
            // Until the worker says it is done (or is gone), wake every POLL for signals.
            while let Err(RecvTimeoutError::Timeout) = rx.recv_timeout(POLL) {
                let f = tracker.fraction();
                let r = Python::attach(|py| -> PyResult<()> {
                    py.check_signals()?;
                    if let (Some(cb), Some(f)) = (progress, f) {
                        if f != shown {
                            cb.call1(py, (f,))?;
                        }
                    }
                    Ok(())
                });
                if let Some(f) = f {
                    shown = f;
                }
                if let Err(e) = r {
                    INTERRUPTED.store(true, Ordering::SeqCst);
                    stopped = Some(e);
                    break;
                }
            }
            let joined = worker.join().unwrap_or_else(Err);
            if stopped.is_some() {
                INTERRUPTED.store(false, Ordering::SeqCst);
            }
            (joined, stopped)
        })
    });
    if let Some(e) = stopped {
        return Err(e);
    }
    let out = joined.map_err(|p| internal_error(py, p))?;
    if let Some(cb) = progress {
        cb.call1(py, (1.0,))?;
    }
    Ok(out)
}

/// Run `f` with panics caught (calls short enough to keep the GIL).
fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| Err(internal_error(py, p)))
}

// ------------------------------------------------------------------------------------------
// Conversions.

fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

fn to_json<'py, S: serde::Serialize>(py: Python<'py>, v: &S) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| error(py, "GranchainError", format!("cannot serialise: {e}")))?;
    json_loads(py, &text)
}

/// A Python value as the TOML value `--set` would read from its text.
fn to_toml_value(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    // numpy scalars and arrays, lists, tuples.
    if let Ok(item) = v.call_method0("item") {
        if !item.is(v) && (item.is_instance_of::<PyFloat>() || item.is_instance_of::<PyInt>()) {
            return to_toml_value(&item);
        }
    }
    if let Ok(list) = v.call_method0("tolist") {
        if list.is_instance_of::<PyList>() {
            return to_toml_value(&list);
        }
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: PyResult<Vec<toml::Value>> = v.try_iter()?.map(|x| to_toml_value(&x?)).collect();
        return Ok(toml::Value::Array(items?));
    }
    Err(PyTypeError::new_err(format!(
        "a config value must be a bool, int, float, str or a list of them, not {}",
        v.get_type().name()?
    )))
}

fn from_toml_value<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => PyFloat::new(py, *x).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(from_toml_value(py, x)?)?;
            }
            l.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, from_toml_value(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn method_dict<'py>(py: Python<'py>, i: &MethodInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", i.name)?;
    d.set_item("order", i.order)?;
    d.set_item("symplectic", i.symplectic)?;
    d.set_item("reversible", i.time_reversible)?;
    d.set_item("adaptive", i.adaptive)?;
    d.set_item("implicit", i.implicit)?;
    // 0 in the registry means "varies" (`granchain methods` prints that word).
    if i.evals_per_step == 0 {
        d.set_item("evals_per_step", py.None())?;
    } else {
        d.set_item("evals_per_step", i.evals_per_step)?;
    }
    d.set_item("summary", i.summary)?;
    d.set_item("citation", i.citation)?;
    Ok(d)
}

// ------------------------------------------------------------------------------------------
// The API.

/// Every integration method, as `granchain methods` lists them: a list of dicts with
/// name, order, symplectic, reversible, adaptive, implicit, evals_per_step (None: varies),
/// summary, citation.
#[pyfunction]
fn methods(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let l = PyList::empty(py);
    for m in METHODS {
        l.append(method_dict(py, &m.info)?)?;
    }
    Ok(l)
}

/// The text `granchain methods` prints.
#[pyfunction]
fn methods_table() -> String {
    granchain::cli::methods_table()
}

/// A run configuration (the TOML of `granchain run`): the chain, initial velocities, method,
/// stop rule and observers.
#[pyclass(module = "granchain._native", name = "Config")]
#[derive(Clone)]
struct PyConfig {
    inner: Config,
    /// The source named in messages: the file path as given, or a name.
    source: String,
}

#[pymethods]
impl PyConfig {
    /// The paper chain (Huang et al., Acta Phys. Sin. 63, 154502, 2014): the declared defaults.
    #[staticmethod]
    #[pyo3(signature = (name = "default"))]
    fn default(name: &str) -> Self {
        PyConfig {
            inner: Config::default(),
            source: name.to_string(),
        }
    }

    /// Read a config file, with optional `KEY=VALUE` overrides as `--set` takes them.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = Vec::new()))]
    fn load(py: Python<'_>, path: PathBuf, overrides: Vec<String>) -> PyResult<Self> {
        guarded(py, || {
            let inner = Config::load(&path, &overrides).map_err(|e| load_error(py, e))?;
            Ok(PyConfig {
                inner,
                source: path.display().to_string(),
            })
        })
    }

    /// Parse TOML text (`name` is the source named in messages).
    #[staticmethod]
    #[pyo3(signature = (text, overrides = Vec::new(), name = "<string>"))]
    fn from_toml(py: Python<'_>, text: &str, overrides: Vec<String>, name: &str) -> PyResult<Self> {
        guarded(py, || {
            let inner = Config::from_toml(text, &overrides, name).map_err(|e| load_error(py, e))?;
            Ok(PyConfig {
                inner,
                source: name.to_string(),
            })
        })
    }

    /// Set one key as `--set KEY=VALUE` does (the value is written as TOML and read back by the
    /// same typed setter, with the same messages). Ranges are checked when the config is run
    /// (or by `check()`).
    fn set(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let text = to_toml_value(value)?.to_string();
        guarded(py, || {
            self.inner
                .set(key, &text)
                .map_err(|e| config_error(py, e.to_string(), std::slice::from_ref(&e)))
        })
    }

    /// Set one key from its value as TOML text, exactly as `--set KEY=TEXT`.
    fn set_text(&mut self, py: Python<'_>, key: &str, text: &str) -> PyResult<()> {
        guarded(py, || {
            self.inner
                .set(key, text)
                .map_err(|e| config_error(py, e.to_string(), std::slice::from_ref(&e)))
        })
    }

    /// The value of `SECTION.KEY` as written to config.toml (None for an optional key without
    /// a value, or a key the chain kind does not use). An unknown key raises KeyError.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let (sec, name) = key.split_once('.').unwrap_or((key, ""));
        if granchain::config::keys::find(sec, name).is_none() {
            let all = all_keys();
            let refs: Vec<&str> = all.iter().map(String::as_str).collect();
            let hint = granchain::suggest::closest(key, &refs)
                .map(|s| format!("; did you mean `{s}`?"))
                .unwrap_or_default();
            return Err(PyKeyError::new_err(format!("{key}: unknown key{hint}")));
        }
        let table = self.table(py)?;
        match table.get(sec).and_then(|s| s.get(name)) {
            Some(v) => from_toml_value(py, v),
            None => Ok(py.None().into_bound(py)),
        }
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, key)
    }

    fn __setitem__(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set(py, key, value)
    }

    fn __contains__(&self, key: &str) -> bool {
        let (sec, name) = key.split_once('.').unwrap_or((key, ""));
        granchain::config::keys::find(sec, name).is_some()
    }

    /// Every declared key, `SECTION.KEY`, in declaration order.
    #[staticmethod]
    fn keys() -> Vec<String> {
        all_keys()
    }

    /// The config as nested dicts {section: {key: value}} (what config.toml holds).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = self.table(py)?;
        from_toml_value(py, &toml::Value::Table(t))
    }

    /// The config as TOML, runnable as it is (what `granchain run` writes as config.toml).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// Check every value (ranges, bead numbers, the method name) as a run would; raises
    /// ConfigError listing every problem.
    fn check(&self, py: Python<'_>) -> PyResult<()> {
        guarded(py, || {
            self.inner
                .resolve()
                .map(|_| ())
                .map_err(|e| resolve_error(py, &self.source, &e))
        })
    }

    /// The source named in messages (the file path as given).
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    #[setter]
    fn set_source(&mut self, s: String) {
        self.source = s;
    }

    /// A copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<PyRef<PyConfig>>()
            .is_ok_and(|o| o.inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Config({:?}: {} chain of {} beads, method {}, dt {:e} s)",
            self.source,
            c.chain.kind.name(),
            c.chain.beads,
            c.integrator.method,
            c.integrator.dt
        )
    }

    fn __getstate__(&self) -> (String, String) {
        (self.inner.to_toml(), self.source.clone())
    }

    fn __setstate__(&mut self, py: Python<'_>, state: (String, String)) -> PyResult<()> {
        *self = Self::from_toml(py, &state.0, vec![], &state.1)?;
        Ok(())
    }

    fn __getnewargs__(&self) -> (String,) {
        (self.source.clone(),)
    }

    #[new]
    #[pyo3(signature = (name = "default"))]
    fn py_new(name: &str) -> Self {
        Self::default(name)
    }
}

impl PyConfig {
    fn table(&self, py: Python<'_>) -> PyResult<toml::Table> {
        toml::Table::try_from(&self.inner)
            .map_err(|e| error(py, "GranchainError", format!("cannot read the config: {e}")))
    }
}

fn all_keys() -> Vec<String> {
    granchain::config::KEYS.iter().map(|k| k.dotted()).collect()
}

fn with_method(
    c: &PyConfig,
    method: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyConfig {
    let mut c = c.clone();
    c.inner.integrator.override_with(method, dt, rtol, atol);
    c
}

/// Resolve with the command line's checks before a run (bead count, values, stability unless
/// forced, memory), with its messages.
fn resolve_for_run(
    py: Python<'_>,
    c: &PyConfig,
    force: bool,
) -> PyResult<granchain::config::Resolved> {
    let path = &c.source;
    let input = |m: String| config_error(py, format!("{path}: {m}"), &[]);
    granchain::preflight::check_beads(c.inner.chain.beads).map_err(|e| input(e.to_string()))?;
    let r = c.inner.resolve().map_err(|e| resolve_error(py, path, &e))?;
    if !force {
        granchain::preflight::check_stability(&r).map_err(|e| input(e.to_string()))?;
    }
    granchain::preflight::check_memory(&r).map_err(|e| input(e.to_string()))?;
    Ok(r)
}

/// A finished run, as the library returned it. The Python layer reads each part once; the
/// large arrays are handed to numpy without a copy.
#[pyclass(module = "granchain._native")]
struct NativeRun {
    out: Mutex<RunOutput>,
    config: Config,
    method: &'static MethodInfo,
    beads: usize,
    /// The absolute peak threshold of the run (m/s), to rebuild the peak table.
    peak_threshold: f64,
    /// The peak table as numpy columns, once handed out: the library's own table is then
    /// dropped (one copy of the peaks in memory, not two) and rebuilt from these columns,
    /// which are read-only, to write the result files.
    peak_columns: Mutex<Option<Py<PyDict>>>,
}

#[pymethods]
impl NativeRun {
    /// The peak table, one entry per bead: bead (1-based, int64), time, velocity, max_time,
    /// max_velocity, onset_time (s, m/s; NaN where a bead had no peak); read-only arrays.
    fn peaks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut cached = self.peak_columns.lock().unwrap();
        if let Some(d) = cached.as_ref() {
            return Ok(d.bind(py).clone());
        }
        let mut out = self.out.lock().unwrap();
        let n = out.peaks.beads().len();
        let mut cols: [Vec<f64>; 5] = std::array::from_fn(|_| Vec::with_capacity(n));
        let mut bead: Vec<i64> = Vec::with_capacity(n);
        for r in out.peaks.rows() {
            bead.push(r.bead as i64);
            cols[0].push(r.time);
            cols[1].push(r.velocity);
            cols[2].push(r.max_time);
            cols[3].push(r.max_velocity);
            cols[4].push(r.onset_time);
        }
        let d = PyDict::new(py);
        let read_only = |a: &Bound<'py, PyAny>| a.getattr("flags")?.setattr("writeable", false);
        let b = bead.into_pyarray(py).into_any();
        read_only(&b)?;
        d.set_item("bead", b)?;
        for (name, c) in PEAK_COLUMNS.into_iter().zip(cols) {
            let a = c.into_pyarray(py).into_any();
            read_only(&a)?;
            d.set_item(name, a)?;
        }
        out.peaks = granchain::observe::peaks::Peaks::new(0, self.peak_threshold);
        *cached = Some(d.clone().unbind());
        Ok(d)
    }

    /// The final state: (t, x, v, a), s, m, m/s, m/s^2. Moved to numpy (no copy): callable
    /// once.
    fn take_final_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let mut out = self.out.lock().unwrap();
        let s = &mut out.final_state;
        if s.x.len() != self.beads {
            return Err(error(
                py,
                "GranchainError",
                "the final state was taken already".into(),
            ));
        }
        let x = std::mem::replace(&mut s.x, granchain::layout::PerBead::zeros(0, 0)).into_vec();
        let v = std::mem::replace(&mut s.v, granchain::layout::PerBead::zeros(0, 0)).into_vec();
        let a = std::mem::replace(&mut s.a, granchain::layout::PerBead::zeros(0, 0)).into_vec();
        let t = s.t;
        PyTuple::new(
            py,
            [
                PyFloat::new(py, t).into_any(),
                x.into_pyarray(py).into_any(),
                v.into_pyarray(py).into_any(),
                a.into_pyarray(py).into_any(),
            ],
        )
    }

    /// The velocity series: (beads 1-based, t (n,), v (n, k)), or None.
    fn series<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        let out = self.out.lock().unwrap();
        let Some(s) = &out.series else {
            return Ok(None);
        };
        let k = s.beads.len();
        let n = s.time.len();
        let flat: Vec<f64> = s.velocity.iter().flatten().copied().collect();
        let v = flat.into_pyarray(py).reshape([n, k])?;
        let beads: Vec<i64> = s.beads.iter().map(|b| *b as i64 + 1).collect();
        Ok(Some(PyTuple::new(
            py,
            [
                beads.into_pyarray(py).into_any(),
                s.time.clone().into_pyarray(py).into_any(),
                v.into_any(),
            ],
        )?))
    }

    /// The snapshots: a list of dicts {trigger, bead (the trigger bead, 1-based, or None), time,
    /// x, v}.
    fn snapshots<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        use granchain::observe::profiles::Trigger;
        let out = self.out.lock().unwrap();
        let l = PyList::empty(py);
        for s in &out.profiles.snapshots {
            let d = PyDict::new(py);
            match s.trigger {
                Trigger::PeakAtBead(b) => {
                    d.set_item("trigger", "peak_at_bead")?;
                    d.set_item("bead", b)?;
                }
                Trigger::Time => {
                    d.set_item("trigger", "time")?;
                    d.set_item("bead", py.None())?;
                }
            }
            d.set_item("time", s.time)?;
            d.set_item("x", s.x.clone().into_pyarray(py))?;
            d.set_item("v", s.v.clone().into_pyarray(py))?;
            l.append(d)?;
        }
        Ok(l)
    }

    /// Contact histories: a list of dicts {contact (1-based), closings, releases, max_overlap,
    /// max_overlap_time}.
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = self.out.lock().unwrap();
        let l = PyList::empty(py);
        for h in &out.contacts.histories {
            let d = PyDict::new(py);
            d.set_item("contact", h.contact + 1)?;
            d.set_item("closings", h.closings.clone().into_pyarray(py))?;
            d.set_item("releases", h.releases.clone().into_pyarray(py))?;
            d.set_item("max_overlap", h.max_overlap)?;
            d.set_item("max_overlap_time", h.max_overlap_time)?;
            l.append(d)?;
        }
        Ok(l)
    }

    /// `stats` of summary.json: steps, rejected_steps, force_evaluations,
    /// jacobian_evaluations, lu_factorisations, wall_seconds, particle_steps_per_second.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_json(py, &self.out.lock().unwrap().stats)
    }

    /// Energy over the run (J): initial, final, max_relative_error.
    fn energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_json(py, &self.out.lock().unwrap().energy)
    }

    /// Momentum over the run (kg m/s): initial, final, max_relative_error.
    fn momentum<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_json(py, &self.out.lock().unwrap().momentum)
    }

    /// Why the run ended: "end_time" or "peak_passed_bead".
    fn stop_reason<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_json(py, &self.out.lock().unwrap().stop_reason)
    }

    /// End time of the run, s.
    fn end_time(&self) -> f64 {
        self.out.lock().unwrap().final_state.t
    }

    /// The text of summary.json.
    fn summary_json(&self, py: Python<'_>) -> PyResult<String> {
        self.with_whole_output(py, |out| {
            Ok(granchain::output::summary_json(
                &self.config,
                self.method,
                out,
            ))
        })
    }

    /// The config that ran (with the method overrides applied).
    fn config(&self) -> PyConfig {
        PyConfig {
            inner: self.config.clone(),
            source: "config.toml".into(),
        }
    }

    /// The method's registry entry.
    fn method<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        method_dict(py, self.method)
    }

    /// Write the files of `granchain run --out DIR` (each atomically, summary.json last);
    /// refuses a directory holding earlier results unless `overwrite`. Returns the names.
    #[pyo3(signature = (dir, overwrite = false))]
    fn save(&self, py: Python<'_>, dir: PathBuf, overwrite: bool) -> PyResult<Vec<String>> {
        if dir.join("summary.json").exists() && !overwrite {
            return Err(PyOSError::new_err(format!(
                "{}: holds the results of an earlier run; pass overwrite=True to replace them, or choose another directory",
                dir.display()
            )));
        }
        let (config, method) = (&self.config, self.method);
        self.with_whole_output(py, |out| {
            py.detach(|| granchain::output::write_run(&dir, config, method, out))
                .map_err(|e| {
                    PyOSError::new_err(format!("{}: cannot write results: {e}", dir.display()))
                })
        })
    }
}

const PEAK_COLUMNS: [&str; 5] = ["time", "velocity", "max_time", "max_velocity", "onset_time"];

impl NativeRun {
    /// Call `f` with the output as the library returned it: the peak table rebuilt from the
    /// columns handed out, and a final state of the right length (the result files read only
    /// its bead count and time; zeroed, never-touched pages), both dropped again after.
    fn with_whole_output<T>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&RunOutput) -> PyResult<T>,
    ) -> PyResult<T> {
        use granchain::output::PeakRow;
        let mut out = self.out.lock().unwrap();
        let cached = self.peak_columns.lock().unwrap();
        if let Some(d) = cached.as_ref() {
            let d = d.bind(py);
            let col = |name: &str| -> PyResult<Vec<f64>> {
                let a = d
                    .get_item(name)?
                    .ok_or_else(|| PyKeyError::new_err(name.to_string()))?;
                a.extract::<numpy::PyReadonlyArray1<f64>>()?
                    .as_slice()
                    .map(|s| s.to_vec())
                    .map_err(|e| PyTypeError::new_err(e.to_string()))
            };
            let c: Vec<Vec<f64>> = PEAK_COLUMNS
                .iter()
                .map(|n| col(n))
                .collect::<PyResult<_>>()?;
            let rows = (0..c[0].len()).map(|i| PeakRow {
                bead: i + 1,
                time: c[0][i],
                velocity: c[1][i],
                max_time: c[2][i],
                max_velocity: c[3][i],
                onset_time: c[4][i],
            });
            out.peaks = granchain::observe::peaks::Peaks::from_rows(self.peak_threshold, rows);
        }
        let taken = out.final_state.x.len() != self.beads;
        if taken {
            out.final_state.x = granchain::layout::PerBead::zeros(self.beads, 0);
        }
        let r = catch_unwind(AssertUnwindSafe(|| f(&out)))
            .unwrap_or_else(|p| Err(internal_error(py, p)));
        if taken {
            out.final_state.x = granchain::layout::PerBead::zeros(0, 0);
        }
        if cached.is_some() {
            out.peaks = granchain::observe::peaks::Peaks::new(0, self.peak_threshold);
        }
        r
    }
}

/// Run a config (the `granchain run` path: the same checks, the same driver). `progress` is
/// called with the fraction done, from the calling thread.
#[pyfunction]
#[pyo3(signature = (config, method = None, dt = None, rtol = None, atol = None, progress = None, force = false))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    config: &PyConfig,
    method: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    progress: Option<Py<PyAny>>,
    force: bool,
) -> PyResult<NativeRun> {
    let c = with_method(config, method, dt, rtol, atol);
    let r = guarded(py, || resolve_for_run(py, &c, force))?;
    let peak_threshold = r.observe.peak_threshold;
    let result = wait_for(py, progress.as_ref(), |t| {
        let tick = |f: f64| t.set(f);
        granchain::run::simulate(&r, Some(&tick))
    })?;
    drop(r);
    let out = result.map_err(|e| run_error(py, &c.source, e))?;
    let beads = out.final_state.x.len();
    let info = integrators::find(&c.inner.integrator.method)
        .map(|m| &m.info)
        .map_err(|e| config_error(py, e.to_string(), &[e]))?;
    Ok(NativeRun {
        out: Mutex::new(out),
        config: c.inner,
        method: info,
        beads,
        peak_threshold,
        peak_columns: Mutex::new(None),
    })
}

fn observable(py: Python<'_>, name: &str) -> PyResult<granchain::study::observables::Observable> {
    use granchain::study::observables::Observable;
    Observable::ALL
        .into_iter()
        .find(|o| o.name() == name)
        .ok_or_else(|| {
            let names: Vec<&str> = Observable::ALL.iter().map(|o| o.name()).collect();
            config_error(
                py,
                format!("observable = \"{name}\": allowed: {}", names.join(", ")),
                &[],
            )
        })
}

fn methods_list(
    py: Python<'_>,
    list: Option<Vec<String>>,
) -> PyResult<Vec<&'static integrators::MethodEntry>> {
    let joined = list.map(|l| l.join(","));
    granchain::study::methods_from(joined.as_deref())
        .map_err(|e| config_error(py, e.to_string(), std::slice::from_ref(&e)))
}

fn find_method(py: Python<'_>, name: &str) -> PyResult<&'static integrators::MethodEntry> {
    integrators::find(name).map_err(|e| config_error(py, e.to_string(), std::slice::from_ref(&e)))
}

/// `granchain advise CONFIG --tol TOL --json`: the same dict.
#[pyfunction]
#[pyo3(signature = (config, tol, observable = "arrival", budget = None, methods = None, reference = "rk4", pilot_max_evals = 3e5, progress = None))]
#[allow(clippy::too_many_arguments)]
fn advise<'py>(
    py: Python<'py>,
    config: &PyConfig,
    tol: f64,
    observable: &str,
    budget: Option<f64>,
    methods: Option<Vec<String>>,
    reference: &str,
    pilot_max_evals: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    use granchain::study::advise::{advise, AdviseOptions};
    let (r, opts) = guarded(py, || {
        let r = config
            .inner
            .resolve()
            .map_err(|e| resolve_error(py, &config.source, &e))?;
        let opts = AdviseOptions {
            tol,
            observable: self::observable(py, observable)?,
            budget,
            methods: methods_list(py, methods)?,
            reference: find_method(py, reference)?,
            pilot_max_evals,
        };
        Ok((r, opts))
    })?;
    let adv = wait_for(py, progress.as_ref(), |t| advise(&r, &opts, t))?;
    let adv = adv.map_err(|e| error(py, "GranchainError", format!("{}: {e}", config.source)))?;
    to_json(py, &adv)
}

/// `granchain study CONFIG`: the rows, reference, winners and report; files written to `out`
/// as the command line writes them when `out` is given.
#[pyfunction]
#[pyo3(signature = (config, out = None, title = None, methods = None, beads = Vec::new(), observable = "arrival", reference = "rk4", ref_tol = 3e-12, ref_start = None, ref_levels = 8, max_evals = 1e7, max_points = 24, dt_start = None, rtol_start = 1e-3, rtol_min = 1e-14, targets = vec![1e-4, 1e-6, 1e-8, 1e-10], repeat = 0, progress = None))]
#[allow(clippy::too_many_arguments)]
fn study<'py>(
    py: Python<'py>,
    config: &PyConfig,
    out: Option<PathBuf>,
    title: Option<String>,
    methods: Option<Vec<String>>,
    beads: Vec<usize>,
    observable: &str,
    reference: &str,
    ref_tol: f64,
    ref_start: Option<f64>,
    ref_levels: usize,
    max_evals: f64,
    max_points: usize,
    dt_start: Option<f64>,
    rtol_start: f64,
    rtol_min: f64,
    targets: Vec<f64>,
    repeat: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use granchain::study::{study, write, StudyOptions};
    let title = title.unwrap_or_else(|| {
        std::path::Path::new(&config.source)
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "study".into())
    });
    let (r, opts) = guarded(py, || {
        let r = config
            .inner
            .resolve()
            .map_err(|e| resolve_error(py, &config.source, &e))?;
        let opts = StudyOptions {
            methods: methods_list(py, methods)?,
            beads,
            observable: self::observable(py, observable)?,
            reference: find_method(py, reference)?,
            ref_tol,
            ref_start,
            ref_levels,
            max_evals,
            max_points,
            dt_start,
            rtol_start,
            rtol_min,
            targets,
            repeat,
        };
        Ok((r, opts))
    })?;
    let log = |_: &str| {};
    let res = wait_for(py, progress.as_ref(), |t| {
        let res = study(&r, &opts, &title, t, &log)?;
        let mut written = Vec::new();
        if let Some(dir) = &out {
            let fig = write::diagram(
                "work_precision",
                &title,
                &res.rows,
                &res.reference,
                opts.observable,
            );
            written = write::write_all(dir, &res.markdown, &res.rows, &res.reference, &fig)?;
        }
        Ok::<_, granchain::study::StudyError>((res, written))
    })?;
    let (res, written) =
        res.map_err(|e| error(py, "GranchainError", format!("{}: {e}", config.source)))?;
    let d = PyDict::new(py);
    d.set_item("rows", to_json(py, &res.rows)?)?;
    d.set_item("reference", to_json(py, &res.reference)?)?;
    let winners = PyList::empty(py);
    for w in &res.winners {
        let wd = PyDict::new(py);
        wd.set_item("target", w.target)?;
        match &w.best {
            Some(c) => {
                wd.set_item("method", c.method)?;
                let (knob, value) = match c.knob {
                    granchain::study::problem::Knob::Dt(x) => ("dt", x),
                    granchain::study::problem::Knob::Rtol(x) => ("rtol", x),
                };
                wd.set_item("knob", knob)?;
                wd.set_item("value", value)?;
                wd.set_item("evals", c.evals)?;
                wd.set_item("cpu_seconds", c.cpu)?;
            }
            None => wd.set_item("method", py.None())?,
        }
        wd.set_item("baseline_meets", w.baseline_meets)?;
        wd.set_item("baseline_error", w.baseline_error)?;
        wd.set_item("factor_evals", w.factor_evals)?;
        wd.set_item("factor_cpu", w.factor_cpu)?;
        winners.append(wd)?;
    }
    d.set_item("winners", winners)?;
    d.set_item("markdown", &res.markdown)?;
    d.set_item("seconds", res.seconds)?;
    d.set_item("written", written)?;
    Ok(d)
}

/// `granchain validate`: the rows (case, method, value, reference, error, tolerance,
/// verdict), the summary and the reports written.
#[pyfunction]
#[pyo3(signature = (quick = false, method = None, case = None, cases = PathBuf::from("validation/cases"), references = PathBuf::from("validation/reference"), reports = Some(PathBuf::from("reports")), bless = false, progress = None))]
#[allow(clippy::too_many_arguments)]
fn validate<'py>(
    py: Python<'py>,
    quick: bool,
    method: Option<String>,
    case: Option<String>,
    cases: PathBuf,
    references: PathBuf,
    reports: Option<PathBuf>,
    bless: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use granchain::validation::{run_suite, write_reports, Options};
    let opts = Options {
        method,
        case,
        quick,
        bless,
        cases,
        references,
        reports: reports.clone().unwrap_or_default(),
        ..Options::default()
    };
    let res = wait_for(py, progress.as_ref(), |t| {
        let r = run_suite(&opts, t)?;
        // As the command line: no report for an interrupted suite.
        if INTERRUPTED.load(Ordering::SeqCst) || reports.is_none() {
            return Ok((r, vec![]));
        }
        let w = write_reports(&opts, &r)?;
        Ok::<_, granchain::validation::ValidationError>((r, w))
    })?;
    let (r, written) = res.map_err(|e| match e {
        granchain::validation::ValidationError::Write { .. } => {
            error(py, "GranchainError", e.to_string())
        }
        e => config_error(py, e.to_string(), &[]),
    })?;
    let d = PyDict::new(py);
    d.set_item("rows", to_json(py, &r.rows)?)?;
    d.set_item("passed", r.passed())?;
    d.set_item("summary", r.summary())?;
    d.set_item("table", granchain::validation::report::table(&r.rows))?;
    d.set_item("blessed", r.blessed.clone())?;
    d.set_item("wall_seconds", r.wall_seconds)?;
    d.set_item(
        "written",
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// `granchain reproduce PAPER`: claims with verdicts and the files written to `out`.
#[pyfunction]
#[pyo3(signature = (paper = "huang2014", out = None, method = None, dt = None, rtol = None, atol = None, jobs = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn reproduce<'py>(
    py: Python<'py>,
    paper: &str,
    out: Option<PathBuf>,
    method: Option<String>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    jobs: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use granchain::reproduce::{reproduce, ReproduceError, ReproduceOptions};
    let mut opts = ReproduceOptions::new(paper);
    if let Some(o) = out {
        opts.out = o;
    }
    opts.method = method;
    opts.dt = dt;
    opts.rtol = rtol;
    opts.atol = atol;
    opts.jobs = jobs;
    let res = wait_for(py, progress.as_ref(), |t| reproduce(&opts, t))?;
    let s = res.map_err(|e| match e {
        ReproduceError::Interrupted { .. } => keyboard_interrupt(e.to_string()),
        e if e.is_input() => config_error(py, e.to_string(), &[]),
        e => error(py, "GranchainError", e.to_string()),
    })?;
    let d = PyDict::new(py);
    d.set_item("claims", to_json(py, &s.claims)?)?;
    let verdicts = PyList::empty(py);
    for c in &s.claims {
        verdicts.append(c.verdict())?;
    }
    d.set_item("verdicts", verdicts)?;
    d.set_item("files", s.files.clone())?;
    d.set_item("out", s.out.display().to_string())?;
    d.set_item("wall_seconds", s.wall_seconds)?;
    d.set_item("text", s.to_string())?;
    Ok(d)
}

/// `granchain sweep run SPEC [--out DIR] [--jobs N] [--task LIST]` and, for a whole sweep,
/// `collect`: the outcome and the collected table (columns, rows as float64).
#[pyfunction]
#[pyo3(signature = (spec, out = None, jobs = None, tasks = None, progress = None))]
fn sweep<'py>(
    py: Python<'py>,
    spec: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    tasks: Option<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use granchain::sweep::{collect, exec, load_plan, out_dir};
    let input = |e: granchain::sweep::SweepError| config_error(py, e.to_string(), &[]);
    let (plan, dir, selection) = guarded(py, || {
        let plan = load_plan(&spec).map_err(input)?;
        let dir = out_dir(&plan, &spec, &out);
        let selection = tasks
            .as_deref()
            .map(|s| exec::parse_selection(s, plan.tasks.len()))
            .transpose()
            .map_err(input)?;
        Ok((plan, dir, selection))
    })?;
    let res = wait_for(py, progress.as_ref(), |t| {
        exec::run_tasks(&plan, &dir, selection.as_deref(), jobs, t)
    })?;
    let o = res.map_err(input)?;
    if o.interrupted {
        return Err(keyboard_interrupt(format!(
            "interrupted: {} task(s) not finished; run the same sweep again to continue (finished tasks are kept)",
            o.not_written.len()
        )));
    }
    if !o.not_written.is_empty() {
        let l: Vec<String> = o
            .not_written
            .iter()
            .map(|(t, e)| format!("task {t}: {e}"))
            .collect();
        return Err(error(py, "GranchainError", l.join("\n")));
    }
    let d = PyDict::new(py);
    d.set_item("dir", dir.display().to_string())?;
    d.set_item("selected", o.selected)?;
    d.set_item("ran", o.ran)?;
    d.set_item("skipped", o.skipped)?;
    d.set_item("run_failed", o.run_failed.clone())?;
    d.set_item("wall_seconds", o.wall_seconds)?;
    if selection.is_none() {
        let (c, paths) =
            collect::collect(&dir).map_err(|e| error(py, "GranchainError", e.to_string()))?;
        put_table(py, &d, &c)?;
        d.set_item(
            "written",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>(),
        )?;
    }
    Ok(d)
}

/// `granchain sweep collect DIR` without writing: the table of the results there.
#[pyfunction]
fn sweep_collect<'py>(py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let c = granchain::sweep::collect::gather(&dir)
        .map_err(|e| error(py, "GranchainError", e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("dir", dir.display().to_string())?;
    put_table(py, &d, &c)?;
    Ok(d)
}

/// `granchain sweep plan SPEC`: the tasks (and their config hashes) as text.
#[pyfunction]
fn sweep_plan(py: Python<'_>, spec: PathBuf) -> PyResult<String> {
    guarded(py, || {
        granchain::sweep::load_plan(&spec)
            .map(|p| p.table())
            .map_err(|e| config_error(py, e.to_string(), &[]))
    })
}

/// One target from Python: `(observable, find, tol)`, `find` as the command line's `--find`
/// (`"max"`, `"min"` or `"level=VALUE"`).
fn locate_targets(
    py: Python<'_>,
    targets: Vec<(String, String, f64)>,
) -> PyResult<Vec<granchain::sweep::locate::Target>> {
    targets
        .into_iter()
        .map(|(observable, find, tol)| {
            let find = granchain::sweep::locate_run::parse_find(&find)
                .map_err(|e| config_error(py, format!("target {observable}: {e}"), &[]))?;
            Ok(granchain::sweep::locate::Target {
                observable,
                find,
                tol,
            })
        })
        .collect()
}

/// The located points' total uncertainties (bracket plus numerical part), which
/// `locate.json` leaves to the reader to add.
fn uncertainties(o: &granchain::sweep::locate::Outcome) -> Vec<f64> {
    o.points.iter().map(|p| p.uncertainty()).collect()
}

/// `granchain sweep locate SPEC`: every round a sweep in `out/round-NNN` (resumable), the
/// located points in `out/locate.{csv,json}`. Returns `locate.json` as written (`report`),
/// with the directory, the tasks this call ran and found done, the total uncertainties and
/// the command line's table.
#[pyfunction]
#[pyo3(signature = (spec, out = None, axis = None, targets = Vec::new(), fine_check = true, jobs = None, slurm = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn sweep_locate<'py>(
    py: Python<'py>,
    spec: PathBuf,
    out: Option<PathBuf>,
    axis: Option<String>,
    targets: Vec<(String, String, f64)>,
    fine_check: bool,
    jobs: Option<usize>,
    slurm: Option<(Option<String>, Option<String>, usize)>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use granchain::sweep::locate_run::{self, LocateRunError};
    let (loaded, dir, options) = guarded(py, || {
        let loaded = granchain::sweep::spec::Spec::load(&spec)
            .map_err(|e| config_error(py, e.to_string(), &[]))?;
        let dir = locate_run::out_dir(&loaded, &spec, out);
        let options = locate_run::Options {
            axis,
            targets: locate_targets(py, targets)?,
            no_fine_check: !fine_check,
            jobs,
            slurm: slurm.map(
                |(partition, time, tasks_per_job)| granchain::sweep::slurm::Options {
                    partition,
                    time,
                    tasks_per_job,
                    ..Default::default()
                },
            ),
        };
        Ok((loaded, dir, options))
    })?;
    // SLURM's progress lines go to stderr, as on the command line.
    let res = wait_for(py, progress.as_ref(), |t| {
        locate_run::run(&loaded, &dir, &options, t, &|text: &str| eprint!("{text}"))
    })?;
    let r = res.map_err(|e| match e {
        LocateRunError::Interrupted { .. } => keyboard_interrupt(e.to_string()),
        e @ (LocateRunError::Input(_) | LocateRunError::Plan(_)) => {
            config_error(py, e.to_string(), &[])
        }
        e => error(py, "GranchainError", e.to_string()),
    })?;
    let json = std::fs::read_to_string(dir.join("locate.json")).map_err(|e| {
        error(
            py,
            "GranchainError",
            format!("{}: {e}", dir.join("locate.json").display()),
        )
    })?;
    let d = PyDict::new(py);
    d.set_item("dir", dir.display().to_string())?;
    d.set_item("report", json_loads(py, &json)?)?;
    d.set_item("uncertainty", uncertainties(&r.outcome))?;
    d.set_item("ran", r.ran)?;
    d.set_item("skipped", r.skipped)?;
    d.set_item("text", r.table())?;
    Ok(d)
}

/// The library locator (`sweep::locate::locate`) on a Python function: `evaluate(points,
/// fine)` returns, for each point of a round, one value per target. Runs with the GIL held
/// (it calls Python); an exception raised by `evaluate` (a Ctrl-C included) stops it and is
/// raised.
#[pyfunction]
#[pyo3(signature = (evaluate, grid, targets, fine_check = true, jump_slope_ratio = 10.0, max_rounds = 200))]
fn locate<'py>(
    py: Python<'py>,
    evaluate: Bound<'py, PyAny>,
    grid: Vec<f64>,
    targets: Vec<(String, String, f64)>,
    fine_check: bool,
    jump_slope_ratio: f64,
    max_rounds: usize,
) -> PyResult<Bound<'py, PyDict>> {
    use granchain::sweep::locate::{self as loc, LocateError};
    let mut o = loc::Options::new(grid, locate_targets(py, targets)?);
    o.fine_check = fine_check;
    o.jump_slope_ratio = jump_slope_ratio;
    o.max_rounds = max_rounds;
    let mut eval = |points: &[f64], fine: bool| -> PyResult<Vec<Vec<f64>>> {
        let rows = evaluate.call1((points.to_vec(), fine))?;
        rows.extract::<Vec<Vec<f64>>>()
    };
    let outcome = guarded(py, || {
        loc::locate(&o, &mut eval).map_err(|e| match e {
            LocateError::Evaluate(e) => e,
            e @ LocateError::Input(_) => config_error(py, e.to_string(), &[]),
            e => error(py, "GranchainError", e.to_string()),
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("outcome", to_json(py, &outcome)?)?;
    d.set_item("targets", to_json(py, &o.targets)?)?;
    d.set_item("grid", o.grid.clone())?;
    d.set_item("uncertainty", uncertainties(&outcome))?;
    Ok(d)
}

fn put_table(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    c: &granchain::sweep::collect::Collected,
) -> PyResult<()> {
    let rows = c.numbers.len();
    let cols = c.columns.len();
    let flat: Vec<f64> = c.numbers.iter().flatten().copied().collect();
    d.set_item("columns", c.columns.clone())?;
    d.set_item("table", flat.into_pyarray(py).reshape([rows, cols])?)?;
    d.set_item("text", c.text.clone())?;
    Ok(())
}

/// Panics on purpose inside the same guard every call uses (for the tests: a panic must
/// reach Python as granchain.GranchainError, never as a crash).
#[pyfunction]
#[pyo3(signature = (on_worker = true))]
fn _panic_for_test(py: Python<'_>, on_worker: bool) -> PyResult<()> {
    if on_worker {
        wait_for(py, None, |_| -> () { panic!("deliberate panic (test)") })
    } else {
        guarded(py, || panic!("deliberate panic (test)"))
    }
}

/// Whether the library's interrupt flag is set (for the tests: it must be clear after a
/// Ctrl-C has been handled).
#[pyfunction]
fn _interrupt_flag() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyConfig>()?;
    m.add_class::<NativeRun>()?;
    m.add_function(wrap_pyfunction!(methods, m)?)?;
    m.add_function(wrap_pyfunction!(methods_table, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(advise, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_collect, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_locate, m)?)?;
    m.add_function(wrap_pyfunction!(locate, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(_interrupt_flag, m)?)?;
    Ok(())
}
