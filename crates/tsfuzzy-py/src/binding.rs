//! The PyO3 layer of `tsfuzzy._tsfuzzy`: argument and result conversion,
//! the GIL released during runs, comparisons and sweeps (a run re-takes it
//! every 4,096 steps to check for Ctrl-C and call the progress callback; a
//! comparison or sweep is not interrupted), errors as
//! `TsfuzzyError(ValueError)` with the CLI's message, a file that cannot be
//! read as `OSError`.

use crate::convert;
use crate::data::{self, Error};
use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;

// `tsfuzzy.TsfuzzyError`: the class's module is the package, where it is
// found again, so that the error pickles (multiprocessing, Dask)
create_exception!(
    tsfuzzy,
    TsfuzzyError,
    PyValueError,
    "An invalid scenario, sweep or argument; the message names the key, as the CLI's does."
);

/// The CLI's flags in a message as this API's arguments (`pass --resume`
/// is `resume=True` here).
fn in_python_words(message: String) -> String {
    if !message.contains("--") {
        return message;
    }
    message
        .replace("tsfuzzy sweep ... --resume", "sweep(..., resume=True)")
        .replace("--resume", "resume=True")
        .replace("--force", "force=True")
        .replace("or --out to", "or another out to")
        .replace("another --out", "another out")
        .replace("--out:", "out:")
        .replace("--threads:", "threads:")
}

fn py_err(e: Error) -> PyErr {
    let message = in_python_words(e.message);
    if e.interrupted {
        PyKeyboardInterrupt::new_err(message)
    } else if e.invalid {
        TsfuzzyError::new_err(message)
    } else {
        PyOSError::new_err(message)
    }
}

fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A path-like or a string as a string.
fn text_of(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(s);
    }
    let p: PathBuf = v.extract()?;
    Ok(p.display().to_string())
}

/// One closed-loop scenario (the TOML file's contents).
#[pyclass(module = "tsfuzzy._tsfuzzy", frozen)]
#[derive(Clone)]
pub struct Scenario {
    pub(crate) inner: tsfuzzy::Scenario,
}

#[pymethods]
impl Scenario {
    /// From a TOML file's path or TOML text.
    #[staticmethod]
    fn from_toml(path_or_text: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        // a path object is a path, whatever its name holds (`dir=1/s.toml`
        // was read as TOML text)
        if !path_or_text.is_instance_of::<pyo3::types::PyString>() {
            if let Ok(p) = path_or_text.extract::<PathBuf>() {
                return tsfuzzy::Scenario::from_path(&p)
                    .map(|inner| Scenario { inner })
                    .map_err(|e| py_err(e.into()));
            }
        }
        let s = text_of(path_or_text)?;
        data::scenario_from_toml(&s)
            .map(|inner| Scenario { inner })
            .map_err(py_err)
    }

    /// From a dict with the TOML file's keys (NumPy arrays and numbers
    /// are taken as lists and numbers).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        let v = convert::to_toml(d, "")?;
        data::scenario_from_value(v)
            .map(|inner| Scenario { inner })
            .map_err(py_err)
    }

    /// Pickling (multiprocessing, Dask, `copy.deepcopy`): the scenario as
    /// its TOML text, read back to an equal scenario.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let text = self.inner.to_toml().map_err(|e| py_err(Error::from(e)))?;
        let f = py
            .import("tsfuzzy._tsfuzzy")?
            .getattr("_scenario_from_toml_text")?;
        Ok((f, (text,)))
    }

    /// The built-in paper scenario.
    #[staticmethod]
    fn paper() -> Scenario {
        Scenario {
            inner: tsfuzzy::Scenario::paper(),
        }
    }

    /// The scenario as a dict (its defaults filled in, but those a run
    /// folder's scenario.toml leaves out: docs/format.md).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = data::scenario_to_json(&self.inner).map_err(py_err)?;
        json_loads(py, &text)
    }

    /// The scenario as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        self.inner.to_toml().map_err(|e| py_err(Error::from(e)))
    }

    /// A copy with dotted keys set: `replace(**{"controller.poles": [-4, -4,
    /// -4, -4], "plant.z0[0]": 0.5})`.
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Scenario> {
        let mut list = Vec::new();
        if let Some(c) = changes {
            for (k, v) in c.iter() {
                let key: String = k.extract()?;
                let value = convert::to_toml(&v, &key)?;
                list.push((key, value));
            }
        }
        data::replace(&self.inner, list)
            .map(|inner| Scenario { inner })
            .map_err(py_err)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner.name)
    }

    fn __eq__(&self, other: &Scenario) -> bool {
        self.inner == other.inner
    }

    /// A hash that equal scenarios share (dict keys, sets, `lru_cache`):
    /// of the TOML text, each `-0.0` read as `0.0` (the one way two equal
    /// scenarios write differently; a valid scenario holds no NaN).
    fn __hash__(&self) -> PyResult<u64> {
        use std::hash::{Hash, Hasher};
        let text = self.inner.to_toml().map_err(|e| py_err(Error::from(e)))?;
        let mut h = std::hash::DefaultHasher::new();
        text.replace("-0.0", "0.0").hash(&mut h);
        Ok(h.finish())
    }
}

/// A run kept in memory: its columns, rows and summary.
#[pyclass(module = "tsfuzzy._tsfuzzy", frozen)]
pub struct RunOutput {
    run: data::Run,
}

#[pymethods]
impl RunOutput {
    /// The column names, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.run.sink.columns.clone()
    }

    /// The rows, flattened row-major (reshape to `(rows, len(columns))`).
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.run.sink.data)
    }

    /// The summary as JSON.
    fn summary_json(&self) -> String {
        self.run.summary_json()
    }

    /// The scenario as run.
    #[getter]
    fn scenario(&self) -> Scenario {
        Scenario {
            inner: self.run.scenario.clone(),
        }
    }

    /// The HTML report (`tsfuzzy report`'s), computed without the GIL.
    fn report_html(&self, py: Python<'_>) -> PyResult<String> {
        py.detach(|| self.run.report_html()).map_err(py_err)
    }

    /// Pickling (a `ProcessPoolExecutor`'s or Dask's results): the
    /// scenario, the columns, the rows as bytes and the summary exactly,
    /// read back to an equal run.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (Scenario, Vec<String>, Bound<'py, PyBytes>, String),
    )> {
        let (bytes, summary) = self.run.parts();
        let f = py
            .import("tsfuzzy._tsfuzzy")?
            .getattr("_run_output_from_parts")?;
        Ok((
            f,
            (
                self.scenario(),
                self.columns(),
                PyBytes::new(py, &bytes),
                summary,
            ),
        ))
    }
}

/// `Controller`'s unpickling: the controller of `scenario` with the
/// estimates `theta` and the weights `h` it had.
#[pyfunction]
fn _controller_from_state(
    scenario: &Scenario,
    dt: f64,
    theta: Vec<f64>,
    h: Vec<f64>,
) -> PyResult<Controller> {
    let mut c = Controller::new(scenario, Some(dt))?;
    if theta.len() != c.theta.len() || h.len() != c.h.len() {
        return Err(TsfuzzyError::new_err(format!(
            "a pickled Controller: {} estimates and {} weights, where its scenario has {} and {}",
            theta.len(),
            h.len(),
            c.theta.len(),
            c.h.len()
        )));
    }
    c.theta = theta;
    c.h = h;
    Ok(c)
}

/// `RunOutput`'s unpickling.
#[pyfunction]
fn _run_output_from_parts(
    scenario: &Scenario,
    columns: Vec<String>,
    rows: &[u8],
    summary: &str,
) -> PyResult<RunOutput> {
    data::Run::from_parts(scenario.inner.clone(), columns, rows, summary)
        .map(|run| RunOutput { run })
        .map_err(py_err)
}

/// Runs a scenario with the GIL released. `progress(done, total)` is called
/// every 4,096 steps; Ctrl-C stops the run within one such interval.
#[pyfunction]
#[pyo3(signature = (scenario, progress=None))]
fn run(py: Python<'_>, scenario: &Scenario, progress: Option<Py<PyAny>>) -> PyResult<RunOutput> {
    let sc = scenario.inner.clone();
    let mut failure: Option<PyErr> = None;
    let result = py.detach(|| {
        data::run(&sc, &mut |k, n| {
            Python::attach(|py| {
                if let Err(e) = py.check_signals() {
                    failure = Some(e);
                    return false;
                }
                if let Some(cb) = &progress {
                    if let Err(e) = cb.call1(py, (k, n)) {
                        failure = Some(e);
                        return false;
                    }
                }
                true
            })
        })
    });
    if let Some(e) = failure {
        return Err(e);
    }
    result.map(|run| RunOutput { run }).map_err(py_err)
}

/// The design check: `(report as JSON, report as text, valid)`.
#[pyfunction]
fn check(scenario: &Scenario) -> (String, String, bool) {
    data::check(&scenario.inner)
}

/// `tsfuzzy compare` in memory: per variant `(name, laws, summary JSON)`,
/// the variants left out `(name, why)`, and `compare.csv`'s header.
#[pyfunction]
fn compare(py: Python<'_>, scenario: &Scenario) -> PyResult<data::Comparison> {
    let sc = scenario.inner.clone();
    py.detach(|| data::compare(&sc)).map_err(py_err)
}

/// Runs a sweep (shard `k` of `n`) into the folder `out`: `(header, rows
/// of cells)` of its `sweep.csv`. `sweep` is a path, TOML text, or (with
/// `json = True`) a JSON tree; `base` is relative to `base_dir`.
#[pyfunction]
#[pyo3(signature = (sweep, out, base_dir, json=false, shard=(0, 1), threads=None, resume=false, force=false))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    sweep: &Bound<'_, PyAny>,
    out: PathBuf,
    base_dir: PathBuf,
    json: bool,
    shard: (u64, u64),
    threads: Option<usize>,
    resume: bool,
    force: bool,
) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    let sw = if sweep.is_instance_of::<PyDict>() {
        data::sweep_of_value(&convert::to_toml(sweep, "")?, &base_dir)
    } else if json {
        let tree = json_loads(py, &text_of(sweep)?)?;
        data::sweep_of_value(&convert::to_toml(&tree, "")?, &base_dir)
    } else {
        data::sweep_of(&text_of(sweep)?, &base_dir)
    }
    .map_err(py_err)?;
    let opts = data::SweepRun {
        shard,
        threads,
        resume,
        force,
    };
    py.detach(|| data::sweep(&sw, &out, opts)).map_err(py_err)
}

/// `Scenario`'s unpickling: a scenario from its TOML text.
#[pyfunction]
fn _scenario_from_toml_text(text: &str) -> PyResult<Scenario> {
    tsfuzzy::Scenario::from_toml(text)
        .map(|inner| Scenario { inner })
        .map_err(|e| py_err(e.into()))
}

/// Merges sweep shard folders into `out` (`tsfuzzy sweep merge`); returns
/// the number of rows.
#[pyfunction]
#[pyo3(signature = (dirs, out, force=false))]
fn merge(py: Python<'_>, dirs: Vec<PathBuf>, out: PathBuf, force: bool) -> PyResult<u64> {
    py.detach(|| tsfuzzy_lab::sweep::merge(&dirs, &out, force))
        .map_err(|e| py_err(Error::from(e)))
}

/// A CSV table as `(header, rows of cells)`.
#[pyfunction]
fn read_table(path: PathBuf) -> PyResult<(Vec<String>, Vec<Vec<String>>)> {
    data::table(&path).map_err(py_err)
}

/// The scenario's discrete controller in `f64` (scheme §7, the shipped
/// one, as `control = "discrete"` runs it and the C API steps it):
/// `step(z)` returns `u` and advances the estimates over `dt`.
#[pyclass(module = "tsfuzzy._tsfuzzy")]
pub struct Controller {
    data: tsfuzzy::controller_data::ControllerData<f64>,
    integrator: tsfuzzy::core::discrete::Integrator,
    dt: f64,
    theta: Vec<f64>,
    h: Vec<f64>,
    scratch: Vec<f64>,
    /// The estimates and the weights before a step, to put back after a
    /// step that made them non-finite.
    backup: Vec<f64>,
    /// The scenario it was made from, for pickling.
    scenario: tsfuzzy::Scenario,
}

#[pymethods]
impl Controller {
    /// The controller of `scenario`; `dt` defaults to its
    /// `simulation.sample_period` (else its `step`).
    #[new]
    #[pyo3(signature = (scenario, dt=None))]
    fn new(scenario: &Scenario, dt: Option<f64>) -> PyResult<Controller> {
        let setup = tsfuzzy::Setup::new(&scenario.inner).map_err(|e| py_err(e.into()))?;
        let sim = &scenario.inner.simulation;
        // what this controller does not run is refused, not stepped with
        // another law: the comparison designs, tracking (it steps
        // regulation: u of a [reference] run differed by up to 35) and
        // f32 (it computes in f64)
        let refuse = |key: &str, what: &str| {
            Err(TsfuzzyError::new_err(format!(
                "{key}: the Controller {what}"
            )))
        };
        if setup.kind() != tsfuzzy::scenario::ControllerKind::AdaptiveFuzzy {
            return refuse(
                "controller.kind",
                "is the adaptive-fuzzy controller; the comparison designs run in tsfuzzy.run and compare only",
            );
        }
        if setup.reference().is_some() {
            return refuse(
                "reference",
                "steps the regulation law, and a [reference] (even a constant 0) makes the scenario tracking; run it with tsfuzzy.run, or step it with the C API's tsfuzzy_step_tracking",
            );
        }
        if sim.controller_precision == Some(tsfuzzy::scenario::Precision::F32) {
            return refuse(
                "simulation.controller_precision",
                "computes in f64; leave controller_precision out (or \"f64\"), or run the f32 controller with tsfuzzy.run",
            );
        }
        let dt = dt.or(sim.sample_period).unwrap_or(sim.step);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(TsfuzzyError::new_err(format!(
                "dt: must be finite and > 0, got {dt}"
            )));
        }
        let data = setup.controller_data().clone();
        let integrator = sim
            .estimator_integrator
            .map_or(tsfuzzy::core::discrete::Integrator::Euler, Into::into);
        let theta = data.theta0.clone();
        let r = data.gamma_b.len();
        let scratch = vec![0.0; integrator.scratch_len(theta.len(), r)];
        Ok(Controller {
            data,
            integrator,
            dt,
            backup: vec![0.0; theta.len() + r],
            theta,
            h: vec![0.0; r],
            scratch,
            scenario: scenario.inner.clone(),
        })
    }

    /// Pickling and `copy.deepcopy` (a controller sent to a worker, or a
    /// copy to try a what-if on): the scenario, `dt`, the estimates and
    /// the weights, read back to a controller whose next steps are this
    /// one's.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Scenario, f64, Vec<f64>, Vec<f64>))> {
        let f = py
            .import("tsfuzzy._tsfuzzy")?
            .getattr("_controller_from_state")?;
        Ok((
            f,
            (
                Scenario {
                    inner: self.scenario.clone(),
                },
                self.dt,
                self.theta.clone(),
                self.h.clone(),
            ),
        ))
    }

    /// One sample: `u_k` from the measured `z` (n values), then the
    /// estimates advanced over `dt`. As the C API's `tsfuzzy_step`: a `z`
    /// of another length or with a NaN or infinite value is refused, and a
    /// step that makes `u` or an estimate non-finite raises with the
    /// estimates (and weights) kept as they were before it.
    fn step(&mut self, z: &Bound<'_, PyAny>) -> PyResult<f64> {
        let n = self.data.n;
        // (PyO3's own words, "Can't extract str to Vec", name no argument;
        // an error other than a type's, an int too large for a float, is
        // Python's own)
        let type_of = |v: &Bound<'_, PyAny>| {
            v.get_type()
                .name()
                .map_or_else(|_| "another type".to_string(), |t| t.to_string())
        };
        let z: Vec<f64> = match z.extract() {
            Ok(z) => z,
            Err(e) if !e.is_instance_of::<PyTypeError>(z.py()) => return Err(e),
            Err(_) => {
                // a sequence with an element that is not a number: that one
                if !z.is_instance_of::<pyo3::types::PyString>() {
                    if let Ok(items) = z.try_iter() {
                        for (i, item) in items.enumerate() {
                            let item = item?;
                            if item.extract::<f64>().is_err() {
                                return Err(PyTypeError::new_err(format!(
                                    "z[{i}]: expected a number, got {}",
                                    type_of(&item)
                                )));
                            }
                        }
                    }
                }
                return Err(PyTypeError::new_err(format!(
                    "z: expected a sequence of {n} numbers (one per state), got {}",
                    type_of(z)
                )));
            }
        };
        if z.len() != n {
            return Err(TsfuzzyError::new_err(format!(
                "z: expected {n} values (one per state), got {}",
                z.len()
            )));
        }
        if let Some(i) = z.iter().position(|x| !x.is_finite()) {
            return Err(TsfuzzyError::new_err(format!(
                "z[{i}]: must be finite, got {}",
                z[i]
            )));
        }
        let ctrl = self
            .data
            .controller()
            .map_err(|e| TsfuzzyError::new_err(e.to_string()))?;
        let dc = tsfuzzy::core::discrete::DiscreteController::new(ctrl, self.integrator);
        let (keep_theta, keep_h) = self.backup.split_at_mut(self.theta.len());
        keep_theta.copy_from_slice(&self.theta);
        keep_h.copy_from_slice(&self.h);
        let out = dc
            .step(&z, self.dt, &mut self.theta, &mut self.h, &mut self.scratch)
            .map_err(|e| TsfuzzyError::new_err(format!("z: {e}")))?;
        if !(out.u.is_finite() && self.theta.iter().all(|x| x.is_finite())) {
            self.theta.copy_from_slice(keep_theta);
            self.h.copy_from_slice(keep_h);
            // which one, in the short number form (a finite u of 1e306
            // printed as 307 digits, under "non-finite")
            let what = if out.u.is_finite() {
                format!(
                    "an estimate non-finite (u was {})",
                    tsfuzzy::output::readable(out.u)
                )
            } else {
                format!("u {}", out.u)
            };
            return Err(TsfuzzyError::new_err(format!(
                "z: the step made {what}; the estimates are kept as before it"
            )));
        }
        Ok(out.u)
    }

    /// The estimates `[z_hat | a_hat | b_hat (| c_hat)]`.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.theta)
    }

    /// The sample period.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// The numbers a C caller puts into `TsfuzzyConfig` for the same
    /// controller (triangular partitions).
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = &self.data;
        let l = d.layout();
        let c = PyDict::new(py);
        c.set_item("n", d.n)?;
        c.set_item("premises", d.premises.clone())?;
        c.set_item("counts", d.counts.clone())?;
        c.set_item("peaks", d.peaks.clone())?;
        c.set_item("a_d", d.a_d.clone())?;
        c.set_item("p1", d.p1.clone())?;
        c.set_item("deadzone", (d.model.m, d.model.br, d.model.bl))?;
        c.set_item(
            "law",
            match d.law {
                tsfuzzy::core::Law::Paper => 0,
                _ => 1,
            },
        )?;
        c.set_item(
            "smooth_width",
            match d.inverse {
                tsfuzzy::core::Inverse::Exact => 0.0,
                tsfuzzy::core::Inverse::Smooth { width } => width,
            },
        )?;
        c.set_item("gamma_a", d.gamma_a.clone())?;
        c.set_item("gamma_b", d.gamma_b.clone())?;
        c.set_item("b_min", d.b_min.clone())?;
        c.set_item("adapt", d.adapt)?;
        c.set_item("zhat0", d.theta0[l.z_hat()].to_vec())?;
        c.set_item("a_hat0", d.theta0[l.a_hat()].to_vec())?;
        c.set_item("b_hat0", d.theta0[l.b_hat()].to_vec())?;
        c.set_item(
            "integrator",
            match self.integrator {
                tsfuzzy::core::discrete::Integrator::Euler => 0,
                _ => 1,
            },
        )?;
        // the robust laws and affine consequents as the C fields hold them
        // (0 / None for the paper's scheme: TSFUZZY_MODIFICATION_NONE 0,
        // _SIGMA 1, _E 2; a_hat_max 0 for none; NULL lists as None)
        use tsfuzzy::core::robust::Modification;
        let (modification, leakage) = match d.modification {
            Modification::None => (0, 0.0),
            Modification::Sigma(x) => (1, x),
            Modification::E(x) => (2, x),
        };
        c.set_item("modification", modification)?;
        c.set_item("leakage", leakage)?;
        c.set_item("adapt_deadzone", d.adapt_deadzone)?;
        c.set_item("a_hat_max", d.a_hat_max.unwrap_or(0.0))?;
        let list = |v: &[f64]| (!v.is_empty()).then(|| v.to_vec());
        c.set_item("b_hat_max", list(&d.b_hat_max))?;
        c.set_item("gamma_c", list(&d.gamma_c))?;
        c.set_item("c_hat0", list(&d.theta0[l.c_hat()]))?;
        // beyond the C configuration (triangles only there): the shapes of
        // the premises' sets and their widths and slopes
        let shapes: Vec<&str> = d
            .shapes
            .iter()
            .map(|s| match s {
                tsfuzzy::core::membership::Shape::Triangle => "triangle",
                tsfuzzy::core::membership::Shape::Trapezoid => "trapezoid",
                tsfuzzy::core::membership::Shape::Gaussian => "gaussian",
                tsfuzzy::core::membership::Shape::Bell => "bell",
            })
            .collect();
        c.set_item("shapes", shapes)?;
        c.set_item("widths", d.widths.clone())?;
        c.set_item("slopes", d.slopes.clone())?;
        Ok(c)
    }
}

/// The native module.
#[pymodule]
fn _tsfuzzy(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("TsfuzzyError", m.py().get_type::<TsfuzzyError>())?;
    m.add_class::<Scenario>()?;
    m.add_class::<RunOutput>()?;
    m.add_class::<Controller>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(read_table, m)?)?;
    m.add_function(wrap_pyfunction!(_scenario_from_toml_text, m)?)?;
    m.add_function(wrap_pyfunction!(_run_output_from_parts, m)?)?;
    m.add_function(wrap_pyfunction!(_controller_from_state, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
