//! `rwiv._rwiv`: the pyo3 binding of rwiv-core.
//!
//! Thin by design: convert Python/numpy input to core types, call core with the
//! GIL released (`py.detach`), wrap the result in classes, numpy arrays and dicts.
//! Core errors become `ValueError` (bad input) or `RuntimeError` (integrator
//! failure) with the core's message. The Python package `rwiv` (python/rwiv)
//! re-exports the classes and wraps the results in documented dataclasses.

mod params;

use numpy::ndarray::Array2;
use numpy::{Complex64, IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{
    PyAttributeError, PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use rwiv_core::control::{self, ActiveDesign, PassiveDamper, design_active};
use rwiv_core::damper_curve::Coefficients;
use rwiv_core::modal::{ModeInfo, classify, decompose, decompose_state_space};
use rwiv_core::{
    AeroCoefficients, AeroData, CableRivuletModel, ControlCase, Device, OdeSystem, Params, Record,
    RivuletEquilibrium, RwivError, StateLayout, StateSpace, StudyConfig, check_record_size,
    simulate_with_stop, sweep_points,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use params::*;

/// Runs `work` on a helper thread without the GIL while this (the main) thread
/// checks for signals every 50 ms: Ctrl-C sets the stop flag that the core's
/// integrator polls, and the `KeyboardInterrupt` is raised as soon as the helper
/// has returned (within milliseconds for a simulation or a sweep).
fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    interruptible_with(py, work, || Ok(()))
}

/// [`interruptible`] that also calls `tick` on this (the main) thread, with the
/// GIL, at every poll: a progress report. An error from `tick` stops the work
/// like Ctrl-C and is raised.
fn interruptible_with<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
    tick: impl FnMut() -> PyResult<()>,
) -> PyResult<T> {
    let (signal, result) = interruptible_keeping(py, work, tick)?;
    match signal {
        Some(e) => Err(e),
        None => Ok(result),
    }
}

/// [`interruptible_with`] that keeps what the work returned after a signal
/// or a `tick` error stopped it (a sweep's finished points): the error, if
/// any, and the result.
fn interruptible_keeping<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
    mut tick: impl FnMut() -> PyResult<()>,
) -> PyResult<(Option<PyErr>, T)> {
    let stop = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let result = std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::channel::<()>();
        let stop = &stop;
        let handle = s.spawn(move || {
            let r = work(stop);
            let _ = tx.send(());
            r
        });
        let mut rx = rx;
        loop {
            // The receiver is moved in and back out: it is Send, not Sync.
            let (back, waited) = py.detach(move || {
                let w = rx.recv_timeout(std::time::Duration::from_millis(50));
                (rx, w)
            });
            rx = back;
            if !matches!(waited, Err(std::sync::mpsc::RecvTimeoutError::Timeout)) {
                break;
            }
            if signal.is_none() {
                if let Err(e) = py.check_signals().and_then(|_| tick()) {
                    stop.store(true, Ordering::Relaxed);
                    signal = Some(e);
                }
            }
        }
        if signal.is_none() {
            // The last report, once the work is done.
            if let Err(e) = tick() {
                signal = Some(e);
            }
        }
        handle.join()
    });
    let result = result.map_err(|_| PyRuntimeError::new_err("rwiv: the computation panicked"))?;
    Ok((signal, result))
}

/// Runs `work` (which cannot be cut short: an eigen-decomposition) on its own
/// thread while this thread checks for signals every 50 ms. On Ctrl-C the
/// `KeyboardInterrupt` is raised at once; the abandoned work finishes in the
/// background and its result is dropped.
fn detached<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (tx, rx) = std::sync::mpsc::channel::<T>();
    std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    let mut rx = rx;
    loop {
        let (back, got) = py.detach(move || {
            let g = rx.recv_timeout(std::time::Duration::from_millis(50));
            (rx, g)
        });
        rx = back;
        match got {
            Ok(v) => return Ok(v),
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err("rwiv: the computation panicked"));
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => py.check_signals()?,
        }
    }
}

/// `params.devices = [...]`: a list (or None: no devices) of device dicts.
fn devices_from(value: &Bound<'_, PyAny>) -> PyResult<Vec<rwiv_core::DeviceParams>> {
    if value.is_none() {
        return Ok(Vec::new());
    }
    let list = value.cast::<PyList>().map_err(|_| {
        PyTypeError::new_err("devices: expected a list of dicts, e.g. [{\"kind\": \"viscous\", \"position_m\": 3.0}]")
    })?;
    list.iter()
        .enumerate()
        .map(|(i, d)| device_from_dict(i, &d))
        .collect()
}

fn to_py_err(e: RwivError) -> PyErr {
    if matches!(
        e,
        RwivError::Model(rwiv_core::ModelError::RecordTooLarge { .. })
    ) {
        PyMemoryError::new_err(e.to_string())
    } else if e.is_interrupted() {
        PyKeyboardInterrupt::new_err(e.to_string())
    } else if e.is_input_error() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// Every parameter of a study (the paper's Table 1 by default) and the data
/// tables: sections of typed fields, checked by type on assignment and by range
/// (rwiv-core's validation) when used or on `validate()`.
#[pyclass(module = "rwiv._rwiv", name = "Params")]
struct PyParams {
    #[pyo3(get)]
    cable: Py<CableSection>,
    #[pyo3(get)]
    wind: Py<WindSection>,
    #[pyo3(get)]
    rivulet: Py<RivuletSection>,
    #[pyo3(get)]
    damper: Py<DamperSection>,
    #[pyo3(get)]
    control: Py<ControlSection>,
    #[pyo3(get)]
    initial: Py<InitialSection>,
    #[pyo3(get)]
    solver: Py<SolverSection>,
    #[pyo3(get)]
    simulation: Py<SimulationSection>,
    #[pyo3(get)]
    semiactive: Py<SemiactiveSection>,
    #[pyo3(get)]
    turbulence: Py<TurbulenceSection>,
    /// The `Cl, Cd` table: None (the shipped surrogate), a path, CSV text or a
    /// 2-D float array with columns `phi_deg, cl, cd`.
    #[pyo3(get)]
    aero: Option<Py<PyAny>>,
    /// The `theta0(U0)` table: None, a path, CSV text or columns `u0_mps, theta0_deg`.
    #[pyo3(get)]
    rivulet_equilibrium: Option<Py<PyAny>>,
    /// The devices of the `devices` case (`[[device]]`).
    devices: Vec<rwiv_core::DeviceParams>,
}

/// What `Params` pickles to: its TOML and its two tables.
type PickleState = (String, Option<Py<PyAny>>, Option<Py<PyAny>>);

const SECTIONS: [&str; 10] = [
    "cable",
    "wind",
    "rivulet",
    "damper",
    "control",
    "initial",
    "solver",
    "simulation",
    "semiactive",
    "turbulence",
];

impl PyParams {
    fn from_core(py: Python<'_>, p: Params) -> PyResult<Self> {
        Ok(PyParams {
            cable: Py::new(py, CableSection { inner: p.cable })?,
            wind: Py::new(py, WindSection { inner: p.wind })?,
            rivulet: Py::new(py, RivuletSection { inner: p.rivulet })?,
            damper: Py::new(py, DamperSection { inner: p.damper })?,
            control: Py::new(
                py,
                ControlSection {
                    inner: p.control.into(),
                },
            )?,
            initial: Py::new(py, InitialSection { inner: p.initial })?,
            solver: Py::new(py, SolverSection { inner: p.solver })?,
            simulation: Py::new(
                py,
                SimulationSection {
                    inner: p.simulation,
                },
            )?,
            semiactive: Py::new(
                py,
                SemiactiveSection {
                    inner: p.semiactive,
                },
            )?,
            turbulence: Py::new(
                py,
                TurbulenceSection {
                    inner: p.turbulence,
                },
            )?,
            aero: None,
            rivulet_equilibrium: None,
            devices: p.devices,
        })
    }

    /// The core parameters (not validated).
    fn core(&self, py: Python<'_>) -> Params {
        Params {
            cable: self.cable.borrow(py).inner.clone(),
            wind: self.wind.borrow(py).inner.clone(),
            rivulet: self.rivulet.borrow(py).inner.clone(),
            damper: self.damper.borrow(py).inner.clone(),
            control: self.control.borrow(py).inner.clone().into(),
            initial: self.initial.borrow(py).inner.clone(),
            solver: self.solver.borrow(py).inner.clone(),
            simulation: self.simulation.borrow(py).inner.clone(),
            semiactive: self.semiactive.borrow(py).inner.clone(),
            turbulence: self.turbulence.borrow(py).inner.clone(),
            devices: self.devices.clone(),
            // A tuned controller is given per call (`controller=`).
            tuned: None,
        }
    }

    /// The validated parameters and the tables.
    fn study(&self, py: Python<'_>) -> PyResult<(Params, AeroData)> {
        let p = self.core(py);
        p.validate().map_err(value_error)?;
        let data = parse_data(
            self.aero.as_ref().map(|a| a.bind(py)),
            self.rivulet_equilibrium.as_ref().map(|a| a.bind(py)),
        )?;
        Ok((p, data))
    }

    fn section_dict<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
        let s = self.core_section(py, name)?;
        s.call_method0("to_dict")?
            .cast_into::<PyDict>()
            .map_err(Into::into)
    }

    fn core_section<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        Ok(match name {
            "cable" => self.cable.bind(py).clone().into_any(),
            "wind" => self.wind.bind(py).clone().into_any(),
            "rivulet" => self.rivulet.bind(py).clone().into_any(),
            "damper" => self.damper.bind(py).clone().into_any(),
            "control" => self.control.bind(py).clone().into_any(),
            "initial" => self.initial.bind(py).clone().into_any(),
            "solver" => self.solver.bind(py).clone().into_any(),
            "simulation" => self.simulation.bind(py).clone().into_any(),
            "semiactive" => self.semiactive.bind(py).clone().into_any(),
            "turbulence" => self.turbulence.bind(py).clone().into_any(),
            other => {
                return Err(PyAttributeError::new_err(format!(
                    "Params has no section {other:?}; sections: {}",
                    SECTIONS.join(", ")
                )));
            }
        })
    }
}

#[pymethods]
impl PyParams {
    #[new]
    #[pyo3(signature = (*, aero=None, rivulet_equilibrium=None, **sections))]
    fn new(
        py: Python<'_>,
        aero: Option<Py<PyAny>>,
        rivulet_equilibrium: Option<Py<PyAny>>,
        sections: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut p = PyParams::from_core(py, Params::default())?;
        p.aero = aero;
        p.rivulet_equilibrium = rivulet_equilibrium;
        if let Some(s) = sections {
            for (name, fields) in s.iter() {
                let name: String = name.extract()?;
                if name == "devices" {
                    p.devices = devices_from(&fields)?;
                    continue;
                }
                let fields = fields.cast_into::<PyDict>().map_err(|_| {
                    PyTypeError::new_err(format!("`{name}`: expected a dict of fields"))
                })?;
                p.core_section(py, &name)?
                    .call_method1("update", (fields,))?;
            }
        }
        Ok(p)
    }

    /// Reads parameters from TOML text (the format of `rwiv --config`) and
    /// validates them; `source_name` labels errors, `base_dir` resolves relative
    /// `[data]` paths, which set the tables.
    #[staticmethod]
    #[pyo3(signature = (text, source_name="<string>", base_dir=None))]
    fn from_toml_text(
        py: Python<'_>,
        text: &str,
        source_name: &str,
        base_dir: Option<std::path::PathBuf>,
    ) -> PyResult<Self> {
        let cfg = StudyConfig::from_toml(text, source_name).map_err(value_error)?;
        let cfg = match base_dir {
            Some(b) => cfg.resolve_paths(&b),
            None => cfg,
        };
        cfg.params.validate().map_err(value_error)?;
        let mut p = PyParams::from_core(py, cfg.params)?;
        let path = |x: Option<std::path::PathBuf>| -> PyResult<Option<Py<PyAny>>> {
            x.map(|x| Ok(PyString::new(py, &x.to_string_lossy()).into_any().unbind()))
                .transpose()
        };
        p.aero = path(cfg.data.aero)?;
        p.rivulet_equilibrium = path(cfg.data.rivulet_equilibrium)?;
        Ok(p)
    }

    /// The parameters a dataset of `Simulation.to_xarray()` was made with: its
    /// `rwiv_config` attribute (the whole TOML config) and, where the run had
    /// the user's tables, their CSV text (`rwiv_aero_csv`,
    /// `rwiv_rivulet_equilibrium_csv`).
    #[staticmethod]
    fn from_dataset(py: Python<'_>, ds: &Bound<'_, PyAny>) -> PyResult<Self> {
        let attrs = ds.getattr("attrs").map_err(|_| {
            PyTypeError::new_err("Params.from_dataset: expected an xarray Dataset (with .attrs)")
        })?;
        let text: String = attrs
            .get_item("rwiv_config")
            .map_err(|_| {
                PyValueError::new_err(
                    "Params.from_dataset: the dataset has no `rwiv_config` attribute (it was not written by rwiv's Simulation.to_xarray)",
                )
            })?
            .extract()?;
        let mut p = Self::from_toml_text(py, &text, "the dataset's rwiv_config", None)?;
        let table = |key: &str| -> PyResult<Option<Py<PyAny>>> {
            match attrs.get_item(key) {
                Ok(v) => Ok(Some(
                    PyString::new(py, &v.extract::<String>()?)
                        .into_any()
                        .unbind(),
                )),
                Err(_) => Ok(None),
            }
        };
        p.aero = table("rwiv_aero_csv")?;
        p.rivulet_equilibrium = table("rwiv_rivulet_equilibrium_csv")?;
        Ok(p)
    }

    /// Reads a TOML config file (as `rwiv init` writes it) and validates it; a
    /// `[data]` table sets the tables (paths relative to the file).
    #[staticmethod]
    fn from_toml(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let text = read_small_file("config", &path)?;
        let base = path.parent().map(|b| b.to_path_buf());
        Self::from_toml_text(py, &text, &path.display().to_string(), base)
    }

    /// The parameters (not the tables) as TOML, readable by `from_toml` and
    /// `rwiv --config`; NaN and infinities are kept.
    fn to_toml(&self, py: Python<'_>) -> String {
        self.core(py).to_toml()
    }

    /// The parameters (not the tables) as nested dicts.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in SECTIONS {
            d.set_item(name, self.section_dict(py, name)?)?;
        }
        if !self.devices.is_empty() {
            d.set_item("devices", self.get_devices(py)?)?;
        }
        Ok(d)
    }

    /// The devices of the `devices` case, as a list of dicts (a copy: assign
    /// `params.devices = [...]` to change them), e.g.
    /// `[{"kind": "viscous", "position_m": 3.0, "coefficient": "optimal"}]`.
    #[getter(devices)]
    fn get_devices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let items = self
            .devices
            .iter()
            .map(|d| device_to_dict(py, d))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// Raises `ValueError` naming the first invalid field or table line.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        self.study(py).map(|_| ())
    }

    /// A deep copy (sections and tables).
    fn copy(&self, py: Python<'_>) -> PyResult<Self> {
        let mut p = PyParams::from_core(py, self.core(py))?;
        p.aero = self.aero.as_ref().map(|a| a.clone_ref(py));
        p.rivulet_equilibrium = self.rivulet_equilibrium.as_ref().map(|a| a.clone_ref(py));
        Ok(p)
    }

    fn __copy__(&self, py: Python<'_>) -> PyResult<Self> {
        self.copy(py)
    }

    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        self.copy(py)
    }

    fn __setattr__(&mut self, name: &str, value: Bound<'_, PyAny>) -> PyResult<()> {
        if name == "devices" {
            self.devices = devices_from(&value)?;
            return Ok(());
        }
        let table = (!value.is_none()).then(|| value.unbind());
        match name {
            "aero" => {
                self.aero = table;
                return Ok(());
            }
            "rivulet_equilibrium" => {
                self.rivulet_equilibrium = table;
                return Ok(());
            }
            _ => {}
        }
        Err(PyAttributeError::new_err(if SECTIONS.contains(&name) {
            format!("set fields of {name:?} one by one, e.g. params.{name}.<field> = value")
        } else {
            format!(
                "Params has no attribute {name:?}; sections: {}, tables: aero, rivulet_equilibrium; devices",
                SECTIONS.join(", ")
            )
        }))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, PickleState)> {
        let ctor = py.get_type::<PyParams>().getattr("_from_state")?;
        Ok((
            ctor,
            (
                self.to_toml(py),
                self.aero.as_ref().map(|a| a.clone_ref(py)),
                self.rivulet_equilibrium.as_ref().map(|a| a.clone_ref(py)),
            ),
        ))
    }

    #[staticmethod]
    fn _from_state(
        py: Python<'_>,
        toml_text: &str,
        aero: Option<Py<PyAny>>,
        rivulet_equilibrium: Option<Py<PyAny>>,
    ) -> PyResult<Self> {
        let cfg = StudyConfig::from_toml(toml_text, "pickle").map_err(value_error)?;
        let mut p = PyParams::from_core(py, cfg.params)?;
        p.aero = aero;
        p.rivulet_equilibrium = rivulet_equilibrium;
        Ok(p)
    }

    fn __eq__(&self, py: Python<'_>, other: &Self) -> PyResult<bool> {
        if self.core(py) != other.core(py) {
            return Ok(false);
        }
        let same = |a: &Option<Py<PyAny>>, b: &Option<Py<PyAny>>| -> PyResult<bool> {
            match (a, b) {
                (None, None) => Ok(true),
                (Some(a), Some(b)) => {
                    let np = py.import("numpy")?;
                    np.call_method1("array_equal", (a.bind(py), b.bind(py)))?
                        .extract::<bool>()
                }
                _ => Ok(false),
            }
        };
        Ok(same(&self.aero, &other.aero)?
            && same(&self.rivulet_equilibrium, &other.rivulet_equilibrium)?)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let p = self.core(py);
        let d = Params::default();
        let changed: Vec<&str> = [
            (p.cable != d.cable, "cable"),
            (p.wind != d.wind, "wind"),
            (p.rivulet != d.rivulet, "rivulet"),
            (p.damper != d.damper, "damper"),
            (p.control != d.control, "control"),
            (p.initial != d.initial, "initial"),
            (p.solver != d.solver, "solver"),
            (p.simulation != d.simulation, "simulation"),
        ]
        .into_iter()
        .filter_map(|(c, n)| c.then_some(n))
        .collect();
        if changed.is_empty() && p.devices.is_empty() {
            return Ok("Params(defaults)".to_owned());
        }
        let mut parts = changed
            .iter()
            .map(|n| Ok(format!("{n}={}", self.core_section(py, n)?.repr()?)))
            .collect::<PyResult<Vec<String>>>()?;
        if !p.devices.is_empty() {
            parts.push(format!("devices={}", self.get_devices(py)?.repr()?));
        }
        Ok(format!("Params({})", parts.join(", ")))
    }
}

/// A table as the user gave it.
enum TableInput {
    /// CSV text (a path is read here), with the name for messages.
    Csv(String, String),
    /// The columns of a 2-D float array (any memory layout).
    Columns(Vec<Vec<f64>>),
}

/// A table argument: `os.PathLike` is a path; a `str` with a line break is CSV
/// text (a table needs a header and two rows), any other `str` a path; else a
/// 2-D float array.
fn table_input(name: &str, obj: &Bound<'_, PyAny>, ncols: usize) -> PyResult<TableInput> {
    let py = obj.py();
    let pathlike = py.import("os")?.getattr("PathLike")?;
    let path: Option<std::path::PathBuf> = if obj.is_instance(&pathlike)? {
        Some(obj.extract()?)
    } else if let Ok(text) = obj.extract::<String>() {
        if text.contains('\n') {
            return Ok(TableInput::Csv(text, format!("{name} (CSV text)")));
        }
        Some(text.into())
    } else {
        None
    };
    if let Some(p) = path {
        let text = read_small_file(&format!("{name}: table"), &p)?;
        return Ok(TableInput::Csv(text, p.display().to_string()));
    }
    let arr: PyReadonlyArray2<f64> = obj.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected a path, CSV text or a 2-D float array with {ncols} columns"
        ))
    })?;
    let view = arr.as_array();
    if view.ncols() != ncols {
        return Err(PyValueError::new_err(format!(
            "{name}: the array has {} columns; expected {ncols}",
            view.ncols()
        )));
    }
    Ok(TableInput::Columns(
        (0..ncols)
            .map(|c| view.column(c).iter().copied().collect())
            .collect(),
    ))
}

/// `read_small_file` for the Python layer (distributed's tables read on the
/// client, a dataset's tables): one reader, one cap.
#[pyfunction]
fn read_input_file(what: &str, path: std::path::PathBuf) -> PyResult<String> {
    read_small_file(what, &path)
}

/// At most this many worker threads: 4 x the cores this process may use
/// (core's rule for `threads`; on a Dask worker, the worker's).
#[pyfunction]
fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |c| c.get())
}

/// A config or a table from disk, as the CLI reads them: a regular file (a
/// FIFO or a device is refused before its open could block) of at most
/// 16 MiB, UTF-8. A missing file is `FileNotFoundError`, the rest `ValueError`.
fn read_small_file(what: &str, path: &std::path::Path) -> PyResult<String> {
    use std::io::Read;
    const CAP: u64 = 16 << 20;
    let shown = path.display();
    let meta = std::fs::metadata(path).map_err(|e| {
        pyo3::exceptions::PyFileNotFoundError::new_err(format!("cannot read {what} `{shown}`: {e}"))
    })?;
    if !meta.is_file() {
        return Err(PyValueError::new_err(format!(
            "{what} `{shown}` is not a regular file (a folder, device, FIFO or socket)"
        )));
    }
    let mut text = String::new();
    let read = std::fs::File::open(path)
        .and_then(|f| f.take(CAP + 1).read_to_string(&mut text))
        .map_err(|e| PyValueError::new_err(format!("cannot read {what} `{shown}`: {e}")))?;
    if meta.len() > CAP || read as u64 > CAP {
        return Err(PyValueError::new_err(format!(
            "{what} `{shown}` is larger than the 16 MiB an input may be"
        )));
    }
    Ok(text)
}

fn parse_data(
    aero: Option<&Bound<'_, PyAny>>,
    equilibrium: Option<&Bound<'_, PyAny>>,
) -> PyResult<AeroData> {
    let coefficients = match aero.filter(|a| !a.is_none()) {
        None => AeroCoefficients::default_surrogate(),
        Some(obj) => match table_input("aero", obj, 3)? {
            TableInput::Csv(text, name) => {
                AeroCoefficients::from_csv(&name, &text).map_err(value_error)?
            }
            TableInput::Columns(c) => {
                AeroCoefficients::from_arrays(&c[0], &c[1], &c[2]).map_err(value_error)?
            }
        },
    };
    let equilibrium = match equilibrium.filter(|a| !a.is_none()) {
        None => RivuletEquilibrium::default_surrogate(),
        Some(obj) => match table_input("rivulet_equilibrium", obj, 2)? {
            TableInput::Csv(text, name) => {
                RivuletEquilibrium::from_csv(&name, &text).map_err(value_error)?
            }
            TableInput::Columns(c) => {
                RivuletEquilibrium::from_arrays(&c[0], &c[1]).map_err(value_error)?
            }
        },
    };
    Ok(AeroData {
        coefficients,
        equilibrium,
    })
}

fn parse_case(control: &str) -> PyResult<ControlCase> {
    control
        .parse::<ControlCase>()
        .map_err(PyValueError::new_err)
}

fn mat_to_py<'py>(py: Python<'py>, m: &rwiv_core::faer::Mat<f64>) -> Bound<'py, PyAny> {
    let (r, c) = (m.nrows(), m.ncols());
    Array2::from_shape_fn((r, c), |(i, j)| m[(i, j)])
        .into_pyarray(py)
        .into_any()
}

fn cmat_to_py<'py>(py: Python<'py>, m: &rwiv_core::faer::Mat<Complex64>) -> Bound<'py, PyAny> {
    let (r, c) = (m.nrows(), m.ncols());
    Array2::from_shape_fn((r, c), |(i, j)| m[(i, j)])
        .into_pyarray(py)
        .into_any()
}

fn modes_to_py<'py>(py: Python<'py>, modes: &[ModeInfo]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for m in modes {
        let d = PyDict::new(py);
        d.set_item("index", m.index)?;
        d.set_item("conjugate", m.conjugate)?;
        d.set_item("eigenvalue", Complex64::new(m.re, m.im))?;
        d.set_item("natural_frequency_rad_s", m.natural_frequency_rad_s)?;
        d.set_item("natural_frequency_hz", m.natural_frequency_hz)?;
        d.set_item("damping_ratio", m.damping_ratio)?;
        d.set_item("cable_participation", m.cable_participation)?;
        d.set_item("kind", format!("{:?}", m.kind).to_lowercase())?;
        d.set_item("cable_mode", m.cable_mode)?;
        d.set_item("mac", m.mac)?;
        list.append(d)?;
    }
    Ok(list)
}

/// A state vector from Python, checked against the layout.
fn state_arg(name: &str, z: &PyReadonlyArray1<'_, f64>, layout: StateLayout) -> PyResult<Vec<f64>> {
    state_arg_with(name, z, layout, 0)
}

/// A state vector with `extra` controller states after the plant's.
fn state_arg_with(
    name: &str,
    z: &PyReadonlyArray1<'_, f64>,
    layout: StateLayout,
    extra: usize,
) -> PyResult<Vec<f64>> {
    let view = z.as_array();
    if view.len() != layout.dim() + extra {
        let what = if extra > 0 {
            format!(
                "{} plant states plus {extra} controller states (observer estimate, actuator lag) = {}",
                layout.dim(),
                layout.dim() + extra
            )
        } else {
            layout.dim().to_string()
        };
        return Err(PyValueError::new_err(format!(
            "{name} has length {}; the state of this model ({} elements) has {what}",
            view.len(),
            layout.elements(),
        )));
    }
    Ok(view.iter().copied().collect())
}

fn labels(layout: StateLayout) -> Vec<String> {
    (0..layout.dim()).map(|i| layout.label(i)).collect()
}

/// The equivalent linear system (Eqs. 8-11) of one model: `A`, `b`, `f`, the
/// blocks `M`, `C`, `K`, and the state layout (so `rwiv.modal` can classify).
#[pyclass(module = "rwiv._rwiv", name = "LinearSystem", frozen)]
struct LinearSystem {
    ss: Arc<StateSpace>,
    /// The sensors' output equation (`None`: no sensors, the full state).
    outputs: Option<(control::OutputEquation, Vec<String>)>,
}

impl LinearSystem {
    fn plain(ss: StateSpace) -> Self {
        LinearSystem {
            ss: Arc::new(ss),
            outputs: None,
        }
    }
}

/// A `LinearSystem` as it pickles: the whole state space and the sensors'
/// output equation, exact: serde_json writes the shortest round-trip floats
/// and, with its `float_roundtrip` feature, reads them back to the bit.
#[derive(serde::Serialize)]
struct LinearStateRef<'a> {
    ss: &'a StateSpace,
    outputs: &'a Option<(control::OutputEquation, Vec<String>)>,
}

#[derive(serde::Deserialize)]
struct LinearState {
    ss: StateSpace,
    outputs: Option<(control::OutputEquation, Vec<String>)>,
}

#[pymethods]
impl LinearSystem {
    /// Pickles (and copies) by value: `pickle`, `cloudpickle`, `copy.deepcopy`,
    /// a Dask worker.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let state = serde_json::to_string(&LinearStateRef {
            ss: &self.ss,
            outputs: &self.outputs,
        })
        .map_err(|e| PyValueError::new_err(format!("LinearSystem: cannot pickle: {e}")))?;
        Ok((
            py.get_type::<LinearSystem>().getattr("_from_state")?,
            (state,),
        ))
    }

    #[staticmethod]
    fn _from_state(state: &str) -> PyResult<Self> {
        let s: LinearState = serde_json::from_str(state)
            .map_err(|e| PyValueError::new_err(format!("LinearSystem: a bad pickle: {e}")))?;
        let (n, d) = (s.ss.layout.dim(), s.ss.layout.dofs());
        let square = |m: &rwiv_core::faer::Mat<f64>, k: usize| m.nrows() == k && m.ncols() == k;
        if !(square(&s.ss.a, n)
            && square(&s.ss.m, d)
            && square(&s.ss.c, d)
            && square(&s.ss.k, d)
            && s.ss.b.len() == n
            && s.ss.f.len() == n
            && s.ss.static_state.len() == n
            && s.ss.inputs.nrows() == n)
        {
            return Err(PyValueError::new_err(
                "LinearSystem: a bad pickle: the matrices do not fit its state layout",
            ));
        }
        Ok(LinearSystem {
            ss: Arc::new(s.ss),
            outputs: s.outputs,
        })
    }

    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        mat_to_py(py, &self.ss.a)
    }
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.ss.b)
    }
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.ss.f)
    }
    #[getter(M)]
    fn m<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        mat_to_py(py, &self.ss.m)
    }
    /// The damping matrix `C` of Eq. 10 (`M w'' + C w' + K w = ...`); not
    /// the output matrix of `abcd()`.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        mat_to_py(py, &self.ss.c)
    }
    /// Deprecated alias of `damping` (the name clashed with the output
    /// matrix `C` of `abcd()` and python-control).
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let warnings = py.import("warnings")?;
        warnings.call_method1(
            "warn",
            (
                "LinearSystem.C is the damping matrix of Eq. 10 and is deprecated: use LinearSystem.damping (abcd()[2] is the output matrix)",
                py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
                2,
            ),
        )?;
        Ok(mat_to_py(py, &self.ss.c))
    }
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        mat_to_py(py, &self.ss.k)
    }
    #[getter]
    fn aero_damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        mat_to_py(py, &self.ss.aero_damping)
    }
    #[getter]
    fn aero_stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        mat_to_py(py, &self.ss.aero_stiffness)
    }
    #[getter]
    fn rivulet_coupling<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        mat_to_py(py, &self.ss.rivulet_coupling)
    }
    #[getter]
    fn rivulet_damping(&self) -> f64 {
        self.ss.rivulet_damping
    }
    #[getter]
    fn mean_load<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.ss.mean_load)
    }
    #[getter]
    fn static_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.ss.static_state)
    }
    /// The actuator's free node, 1-based.
    #[getter]
    fn actuator_node(&self) -> usize {
        self.ss.actuator.node.number()
    }
    #[getter]
    fn actuator_distance_m(&self) -> f64 {
        self.ss.actuator.distance_m
    }
    #[getter]
    fn cable_dofs(&self) -> usize {
        self.ss.layout.cable_dofs()
    }
    #[getter]
    fn rivulet_dofs(&self) -> usize {
        self.ss.layout.rivulet_dofs()
    }
    /// The name of each state: `u1..`, `theta1..`, `u1'..`, `theta1'..` (1-based).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        labels(self.ss.layout)
    }
    #[getter]
    fn includes_passive_damper(&self) -> bool {
        !self.ss.dashpots.is_empty()
    }
    /// `(A, B, C, D)` for `control.ss(A, B, C, D)`: `B` the actuator's input
    /// column; `C`, `D` the sensors' output equation `y = C (z - z_s) + D f`
    /// (displacement, velocity or acceleration at each sensor's position),
    /// or `C = I`, `D = 0` (the full state) without sensors.
    fn abcd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let nz = self.ss.layout.dim();
        let b = rwiv_core::faer::Mat::<f64>::from_fn(nz, 1, |i, _| self.ss.b[i]);
        let (c, d) = match &self.outputs {
            Some((o, _)) => (
                o.c.clone(),
                rwiv_core::faer::Mat::<f64>::from_fn(o.d.len(), 1, |i, _| o.d[i]),
            ),
            None => (
                rwiv_core::faer::Mat::<f64>::identity(nz, nz),
                rwiv_core::faer::Mat::<f64>::zeros(nz, 1),
            ),
        };
        pyo3::types::PyTuple::new(
            py,
            [
                mat_to_py(py, &self.ss.a),
                mat_to_py(py, &b),
                mat_to_py(py, &c),
                mat_to_py(py, &d),
            ],
        )
    }
    /// The name of each output of `abcd()`: the sensors (`velocity@3 m`), or the
    /// state names without sensors.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        match &self.outputs {
            Some((_, names)) => names.clone(),
            None => labels(self.ss.layout),
        }
    }
    /// The name of the input of `abcd()`: `f`, the actuator's force \[N\].
    #[getter]
    fn input_names(&self) -> Vec<String> {
        vec!["f".to_owned()]
    }
    /// The system as python-control's `StateSpace` (`control.ss`), its
    /// states, input (`f`) and outputs named.
    fn to_control<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let ss = py.import("control")?.getattr("ss")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("states", self.state_names())?;
        kwargs.set_item("inputs", self.input_names())?;
        kwargs.set_item("outputs", self.output_names())?;
        ss.call(self.abcd(py)?, Some(&kwargs))
    }
    fn __repr__(&self) -> String {
        format!(
            "LinearSystem({} states, actuator at {})",
            self.ss.layout.dim(),
            self.ss.actuator.describe()
        )
    }
}

/// Complex eigen-decomposition of `A`: a `LinearSystem` (modes classified with
/// its layout) or any real square array (modes `None`).
#[pyfunction]
fn modal<'py>(py: Python<'py>, a: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let result = if let Ok(lin) = a.cast::<LinearSystem>() {
        let ss = Arc::clone(&lin.get().ss);
        detached(py, move || {
            decompose_state_space(&ss).and_then(|d| classify(&d).map(|m| (d, Some(m))))
        })?
    } else {
        let arr: PyReadonlyArray2<f64> = a.extract().map_err(|_| {
            PyTypeError::new_err("modal: expected a LinearSystem or a 2-D float array")
        })?;
        let view = arr.as_array();
        let (r, c) = view.dim();
        if r != c {
            return Err(PyValueError::new_err(format!(
                "A must be square; got {r} x {c}"
            )));
        }
        let mat = rwiv_core::faer::Mat::<f64>::from_fn(r, c, |i, j| view[[i, j]]);
        detached(py, move || decompose(mat.as_ref()).map(|d| (d, None)))?
    };
    let (dec, modes) = result.map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("eigenvalues", PyArray1::from_slice(py, &dec.eigenvalues))?;
    d.set_item("right", cmat_to_py(py, &dec.right))?;
    d.set_item("left", cmat_to_py(py, &dec.left))?;
    match modes {
        Some(m) => d.set_item("modes", modes_to_py(py, &m)?)?,
        None => d.set_item("modes", py.None())?,
    }
    Ok(d)
}

fn design_to_py<'py>(py: Python<'py>, d: &ActiveDesign) -> PyResult<Bound<'py, PyDict>> {
    let cl = d.verify_closed_loop().map_err(value_error)?;
    let out = PyDict::new(py);
    out.set_item("gain", PyArray1::from_slice(py, &d.placement.gain))?;
    out.set_item("gain_imag_ratio", d.placement.gain_imag_ratio)?;
    out.set_item("targets", PyArray1::from_slice(py, &d.placement.targets))?;
    out.set_item("controlled_indices", d.placement.controlled.clone())?;
    out.set_item(
        "modal_gains",
        PyArray1::from_slice(py, &d.placement.modal_gains),
    )?;
    out.set_item(
        "open_loop",
        PyArray1::from_slice(py, &d.decomposition.eigenvalues),
    )?;
    out.set_item("closed_loop", PyArray1::from_slice(py, &cl.eigenvalues))?;
    out.set_item(
        "closed_loop_at_targets",
        PyArray1::from_slice(py, &cl.at_targets),
    )?;
    out.set_item(
        "max_relative_shift_of_uncontrolled",
        cl.max_relative_shift_of_uncontrolled,
    )?;
    out.set_item("modes", modes_to_py(py, &d.open_loop)?)?;
    out.set_item("controlled", modes_to_py(py, &d.controlled_modes)?)?;
    out.set_item("already_damped", modes_to_py(py, &d.already_damped)?)?;
    out.set_item("linear_system", LinearSystem::plain(d.state_space.clone()))?;
    out.set_item("description", d.controller.describe())?;
    Ok(out)
}

fn poles_to_py<'py>(py: Python<'py>, v: &[Complex64]) -> Bound<'py, PyArray1<Complex64>> {
    PyArray1::from_slice(py, v)
}

/// Core's assessment as the dict `ControllerDesign._from` reads (the sigma
/// table only when `sigmas=` was given).
fn controller_design_to_py<'py>(
    py: Python<'py>,
    a: &control::Assessment,
    with_sigmas: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (d, closed) = (&a.design, &a.closed_loop);
    let robust = with_sigmas.then_some(&a.sigma_robustness[..]);
    let out = PyDict::new(py);
    out.set_item("method", d.method.name())?;
    out.set_item(
        "feedback",
        match d.feedback {
            rwiv_core::Feedback::State => "state",
            rwiv_core::Feedback::Observer => "observer",
        },
    )?;
    out.set_item("model", d.model.name())?;
    out.set_item("design_wind_speed", d.design_wind_speed)?;
    out.set_item("gain", PyArray1::from_slice(py, &d.gain))?;
    out.set_item("description", d.controller.description.clone())?;
    let p = |v: &[control::Pole]| -> Vec<Complex64> {
        v.iter().map(|z| Complex64::new(z.re, z.im)).collect()
    };
    out.set_item("regulator_poles", poles_to_py(py, &p(&a.regulator_poles)))?;
    out.set_item("observer_poles", poles_to_py(py, &p(&a.observer_poles)))?;
    out.set_item("targets", poles_to_py(py, &p(&a.targets)))?;
    out.set_item(
        "closed_loop_at_targets",
        poles_to_py(py, &p(&a.closed_loop_at_targets)),
    )?;
    out.set_item("closed_loop_unstable", a.closed_loop_unstable)?;
    out.set_item(
        "max_relative_shift_of_uncontrolled",
        a.modal_check
            .as_ref()
            .map(|c| c.max_relative_shift_of_uncontrolled),
    )?;
    let own = &a.own_closed_loop;
    let c = |v: &[[f64; 2]]| -> Vec<Complex64> {
        v.iter().map(|z| Complex64::new(z[0], z[1])).collect()
    };
    out.set_item("closed_loop", poles_to_py(py, &c(&own.eigenvalues)))?;
    out.set_item(
        "closed_loop_on_plant",
        poles_to_py(py, &c(&closed.eigenvalues)),
    )?;
    out.set_item("linear_system", LinearSystem::plain(d.state_space.clone()))?;
    out.set_item("lqr", d.lqr.as_ref().map(|l| lqr_to_py(py, l)).transpose()?)?;
    out.set_item(
        "kalman",
        d.kalman.as_ref().map(|k| kalman_to_py(py, k)).transpose()?,
    )?;
    out.set_item(
        "modal",
        d.modal.as_ref().map(|m| design_to_py(py, m)).transpose()?,
    )?;
    out.set_item(
        "sigma_robustness",
        robust.map(|rows| robustness_to_py(py, rows)).transpose()?,
    )?;
    Ok(out)
}

fn lqr_to_py<'py>(py: Python<'py>, l: &control::Lqr) -> PyResult<Bound<'py, PyDict>> {
    let q = PyDict::new(py);
    q.set_item("Q", mat_to_py(py, &l.q))?;
    q.set_item("R", l.r)?;
    q.set_item("X", mat_to_py(py, &l.riccati.x))?;
    q.set_item("relative_residual", l.riccati.relative_residual)?;
    q.set_item("iterations", l.riccati.iterations)?;
    Ok(q)
}

fn kalman_to_py<'py>(py: Python<'py>, k: &control::Kalman) -> PyResult<Bound<'py, PyDict>> {
    let q = PyDict::new(py);
    q.set_item("L", mat_to_py(py, &k.gain))?;
    q.set_item("C", mat_to_py(py, &k.output.c))?;
    q.set_item("D", PyArray1::from_slice(py, &k.output.d))?;
    q.set_item("G", mat_to_py(py, &k.g))?;
    q.set_item("QN", mat_to_py(py, &k.qn))?;
    q.set_item("RN", mat_to_py(py, &k.rn))?;
    q.set_item("P", mat_to_py(py, &k.riccati.x))?;
    q.set_item("relative_residual", k.riccati.relative_residual)?;
    let sensors = PyList::empty(py);
    for sp in &k.sensors {
        let e = PyDict::new(py);
        e.set_item("quantity", sp.quantity.name())?;
        e.set_item("position_m", sp.point.distance_m)?;
        e.set_item("noise_std", sp.noise_std)?;
        sensors.append(e)?;
    }
    q.set_item("sensors", sensors)?;
    Ok(q)
}

fn robustness_to_py<'py>(
    py: Python<'py>,
    rows: &[control::RobustnessRow],
) -> PyResult<Bound<'py, PyDict>> {
    let sig: Vec<f64> = rows.iter().map(|r| r.at).collect();
    let cl: Vec<f64> = rows.iter().map(|r| r.max_real_part).collect();
    let ol: Vec<f64> = rows.iter().map(|r| r.open_loop_max_real_part).collect();
    let t = PyDict::new(py);
    t.set_item("sigma", PyArray1::from_vec(py, sig))?;
    t.set_item("closed_loop_max_real_part", PyArray1::from_vec(py, cl))?;
    t.set_item("open_loop_max_real_part", PyArray1::from_vec(py, ol))?;
    Ok(t)
}

fn summary_to_py<'py>(
    py: Python<'py>,
    summary: &rwiv_core::ResponseSummary,
) -> PyResult<Bound<'py, PyDict>> {
    let s = PyDict::new(py);
    s.set_item("peak_midspan_m", summary.peak_midspan_m)?;
    s.set_item("steady_midspan_m", summary.steady_midspan_m)?;
    s.set_item("rms_midspan_m", summary.rms_midspan_m)?;
    s.set_item("peak_force_n", summary.peak_force_n)?;
    s.set_item("rms_force_n", summary.rms_force_n)?;
    s.set_item("peak_demand_n", summary.peak_demand_n)?;
    s.set_item("saturated_fraction", summary.saturated_fraction)?;
    s.set_item("envelope_ratio", summary.envelope_ratio)?;
    s.set_item("method", summary.method.name())?;
    s.set_item("settled", summary.settled)?;
    s.set_item("unsettled_note", summary.unsettled_note())?;
    // A semi-active damper's energy and power (absent for the other devices).
    if let Some(e) = summary.dissipated_energy_j {
        s.set_item("dissipated_energy_j", e)?;
    }
    if let Some(p) = summary.mean_power_w {
        s.set_item("mean_power_w", p)?;
    }
    Ok(s)
}

fn simulation_to_py<'py>(
    py: Python<'py>,
    sim: rwiv_core::Simulation,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("summary", summary_to_py(py, &sim.summary())?)?;
    let (nt, layout) = (sim.t.len(), sim.layout);
    let matrix = |v: Vec<f64>, w: usize| {
        Array2::from_shape_vec((nt, w), v).map(|a| a.into_pyarray(py).into_any())
    };
    if !sim.more_forces.is_empty() {
        // Times x ports after the first, like the other records.
        let m = sim.more_forces.len();
        let flat: Vec<f64> = (0..nt)
            .flat_map(|i| sim.more_forces.iter().map(move |f| f[i]))
            .collect();
        d.set_item("more_forces", matrix(flat, m).map_err(value_error)?)?;
    }
    if let Some(u) = sim.displacement {
        d.set_item(
            "displacement",
            matrix(u, layout.cable_dofs()).map_err(value_error)?,
        )?;
    }
    if let Some(r) = sim.rivulet_angle {
        d.set_item(
            "rivulet_angle",
            matrix(r, layout.rivulet_dofs()).map_err(value_error)?,
        )?;
    }
    if let Some(v) = sim.velocity {
        d.set_item(
            "velocity",
            matrix(v, layout.cable_dofs()).map_err(value_error)?,
        )?;
    }
    if let Some(r) = sim.rivulet_rate {
        d.set_item(
            "rivulet_rate",
            matrix(r, layout.rivulet_dofs()).map_err(value_error)?,
        )?;
    }
    d.set_item("n_jacobians", sim.stats.n_jacobians)?;
    d.set_item("t", PyArray1::from_vec(py, sim.t))?;
    d.set_item("midspan", PyArray1::from_vec(py, sim.midspan))?;
    d.set_item("force", PyArray1::from_vec(py, sim.force))?;
    d.set_item("demand", PyArray1::from_vec(py, sim.demand))?;
    d.set_item("final_state", PyArray1::from_vec(py, sim.final_state))?;
    d.set_item("n_rhs", sim.stats.n_rhs)?;
    d.set_item("n_accepted", sim.stats.n_accepted)?;
    d.set_item("n_rejected", sim.stats.n_rejected)?;
    d.set_item("n_solves", sim.stats.n_solves)?;
    d.set_item("method", sim.method.name())?;
    d.set_item("controller", sim.controller)?;
    d.set_item("warnings", sim.warnings)?;
    let channels = PyDict::new(py);
    for (name, v) in sim.channels {
        channels.set_item(name, PyArray1::from_vec(py, v))?;
    }
    d.set_item("channels", channels)?;
    Ok(d)
}

/// A sweep over wind speeds x cases, in parallel inside Rust (rayon); the
/// columns of `rwiv sweep`'s CSV.
#[pyfunction]
#[pyo3(signature = (params, wind_speeds, cases, threads=None, progress=None, seeds=None, tuned=None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    params: &PyParams,
    wind_speeds: PyReadonlyArray1<'py, f64>,
    cases: Vec<String>,
    threads: Option<i64>,
    progress: Option<Bound<'py, PyAny>>,
    seeds: Option<Vec<u64>>,
    tuned: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let (params, data) = params.study(py)?;
    let params = with_tuned(params, tuned)?;
    let speeds: Vec<f64> = wind_speeds.as_array().iter().copied().collect();
    let cases: Vec<ControlCase> = cases
        .iter()
        .map(|c| parse_case(c))
        .collect::<PyResult<_>>()?;
    let pairs = rwiv_core::grid_points(&speeds, &cases).map_err(|e| to_py_err(e.into()))?;
    let pool = thread_pool(threads)?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = pairs.len() * seeds.as_ref().map_or(1, Vec::len);
    let run = |stop: &AtomicBool| {
        let on_done = |_: &rwiv_core::SweepPoint| {
            done.fetch_add(1, Ordering::Relaxed);
        };
        let go = || match &seeds {
            Some(seeds) => {
                rwiv_core::sweep_realisations(&params, &data, &pairs, seeds, &on_done, stop)
            }
            None => sweep_points(&params, &data, &pairs, &on_done, stop),
        };
        match &pool {
            Some(p) => p.install(go),
            None => go(),
        }
    };
    // `progress(done, total)` on the main thread whenever a point has finished.
    let tick = progress_tick(progress.as_ref(), &done, total);
    let (stopped, points) = interruptible_keeping(py, run, tick)?;
    let points = points.map_err(to_py_err)?;
    let interrupted = points
        .iter()
        .find(|p| p.result.as_ref().is_err_and(|e| e.is_interrupted()));
    let error = match (stopped, interrupted) {
        (Some(e), _) => e,
        (None, Some(p)) => PyKeyboardInterrupt::new_err(format!(
            "sweep interrupted at U0 = {} m/s, {}",
            p.wind_speed, p.case
        )),
        (None, None) => {
            let d = sweep_to_py(py, &points)?;
            d.set_item("warnings", rwiv_core::point_warnings(&points))?;
            if seeds.is_some() {
                d.set_item("statistics", stats_to_py(py, &points)?)?;
            }
            return Ok(d);
        }
    };
    Err(with_partial(py, error, &points)?)
}

/// The `tick` of [`interruptible_with`] that calls `progress(done, total)`
/// whenever the count `done` has moved (and once at the end), if there is a
/// callback.
fn progress_tick<'a, 'py>(
    progress: Option<&'a Bound<'py, PyAny>>,
    done: &'a std::sync::atomic::AtomicUsize,
    total: usize,
) -> impl FnMut() -> PyResult<()> {
    let mut reported = usize::MAX;
    move || {
        let now = done.load(Ordering::Relaxed);
        if let Some(cb) = progress {
            if now != reported {
                reported = now;
                cb.call1((now, total))?;
            }
        }
        Ok(())
    }
}

/// The pool of `threads` workers (core's rule: in [1, 4 x the cores]; a
/// negative count is named as a zero one is), or `None` for rayon's own.
fn thread_pool(threads: Option<i64>) -> PyResult<Option<rayon::ThreadPool>> {
    let Some(t) = threads else {
        return Ok(None);
    };
    let n = usize::try_from(t).unwrap_or(0);
    if let Err(mut e) = rwiv_core::check_threads("threads", n) {
        e.value = t.to_string();
        return Err(to_py_err(e.into()));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map(Some)
        .map_err(|e| PyRuntimeError::new_err(format!("threads = {n}: {e}")))
}

/// `error` carrying what finished as `partial` (every point: the ones not
/// run say `interrupted`), so that nothing computed is lost, and a note
/// saying so.
fn with_partial(py: Python<'_>, error: PyErr, points: &[rwiv_core::SweepPoint]) -> PyResult<PyErr> {
    let n = points
        .iter()
        .filter(|p| {
            p.result
                .as_ref()
                .map_or_else(|e| !e.is_interrupted(), |_| true)
        })
        .count();
    let value = error.value(py);
    value.setattr("partial", sweep_to_py(py, points)?)?;
    value.call_method1(
        "add_note",
        (format!(
            "rwiv.sweep: {n} of {} points had finished; they are in this exception's `partial` (a SweepResult; the others say `interrupted`)",
            points.len()
        ),),
    )?;
    Ok(error)
}

/// The settings of `params` that no case of `cases` uses (core's rule; the
/// Python layer turns each into a `UserWarning`).
#[pyfunction]
fn inert_settings(py: Python<'_>, params: &PyParams, cases: Vec<String>) -> PyResult<Vec<String>> {
    let p = params.core(py);
    let cases: Vec<ControlCase> = cases
        .iter()
        .map(|c| parse_case(c))
        .collect::<PyResult<_>>()?;
    Ok(control::inert_settings(&p, &cases))
}

/// The sweep's points as columns (NaN and -1 where a point has no result).
fn sweep_to_py<'py>(
    py: Python<'py>,
    points: &[rwiv_core::SweepPoint],
) -> PyResult<Bound<'py, PyDict>> {
    use rwiv_core::{Cell, ColumnKind};
    let records: Vec<rwiv_core::SweepRecord> =
        points.iter().map(rwiv_core::SweepRecord::of).collect();
    let d = PyDict::new(py);
    // Core's schema, column by column; a point that did not run holds its
    // kind's placeholder: NaN, -1, false, "".
    for (k, col) in rwiv_core::SWEEP_SCHEMA.iter().enumerate() {
        let cells = records.iter().map(|r| r.cells()[k].clone());
        match col.kind {
            ColumnKind::Float => {
                let v: Vec<f64> = cells
                    .map(|c| match c {
                        Cell::Float(x) => x.unwrap_or(f64::NAN),
                        _ => f64::NAN,
                    })
                    .collect();
                d.set_item(col.name, PyArray1::from_vec(py, v))?;
            }
            ColumnKind::Count => {
                let v: Vec<i64> = cells
                    .map(|c| match c {
                        Cell::Count(Some(n)) => i64::try_from(n).unwrap_or(i64::MAX),
                        _ => -1,
                    })
                    .collect();
                d.set_item(col.name, PyArray1::from_vec(py, v))?;
            }
            ColumnKind::Flag => {
                let v: Vec<bool> = cells.map(|c| matches!(c, Cell::Flag(Some(true)))).collect();
                d.set_item(col.name, PyArray1::from_vec(py, v))?;
            }
            ColumnKind::Text => {
                let v: Vec<String> = cells
                    .map(|c| match c {
                        Cell::Text(t) => t.to_owned(),
                        _ => String::new(),
                    })
                    .collect();
                d.set_item(col.name, v)?;
            }
        }
    }
    if points.iter().any(|p| p.seed.is_some()) {
        let seed: Vec<i64> = points
            .iter()
            .map(|p| p.seed.map_or(-1, |v| i64::try_from(v).unwrap_or(-1)))
            .collect();
        let above: Vec<f64> = points
            .iter()
            .map(|p| {
                p.above_fraction
                    .filter(|_| p.result.is_ok())
                    .unwrap_or(f64::NAN)
            })
            .collect();
        d.set_item("seed", PyArray1::from_vec(py, seed))?;
        d.set_item("above_fraction", PyArray1::from_vec(py, above))?;
    }
    Ok(d)
}

/// One figure of a realisation statistics row.
type StatOf = dyn Fn(&rwiv_core::RealisationStats) -> Option<f64>;

/// The statistics over the seeds of a realisation sweep, column by column
/// (`rwiv_core::STATS_COLUMNS`; NaN where no seed ran).
fn stats_to_py<'py>(
    py: Python<'py>,
    points: &[rwiv_core::SweepPoint],
) -> PyResult<Bound<'py, PyDict>> {
    let stats = rwiv_core::realisation_stats(points);
    let d = PyDict::new(py);
    let float = |f: &StatOf| {
        stats
            .iter()
            .map(|s| f(s).unwrap_or(f64::NAN))
            .collect::<Vec<_>>()
    };
    d.set_item(
        "wind_speed_mps",
        PyArray1::from_vec(py, float(&|s| Some(s.wind_speed_mps))),
    )?;
    d.set_item(
        "case",
        stats.iter().map(|s| s.case.clone()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "seeds",
        stats.iter().map(|s| s.seeds as i64).collect::<Vec<_>>(),
    )?;
    d.set_item("ok", stats.iter().map(|s| s.ok as i64).collect::<Vec<_>>())?;
    let columns: [(&str, &StatOf); 11] = [
        ("rms_mean_m", &|s| s.rms_mean_m),
        ("rms_spread_m", &|s| s.rms_spread_m),
        ("peak_mean_m", &|s| s.peak_mean_m),
        ("peak_spread_m", &|s| s.peak_spread_m),
        ("steady_mean_m", &|s| s.steady_mean_m),
        ("steady_spread_m", &|s| s.steady_spread_m),
        ("peak_factor_mean", &|s| s.peak_factor_mean),
        ("peak_factor_spread", &|s| s.peak_factor_spread),
        ("above_mean", &|s| s.above_mean),
        ("above_spread", &|s| s.above_spread),
        ("rms_force_mean_n", &|s| s.rms_force_mean_n),
    ];
    for (name, f) in columns {
        d.set_item(name, PyArray1::from_vec(py, float(f)))?;
    }
    d.set_item(
        "unsettled",
        stats.iter().map(|s| s.unsettled as i64).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "status",
        stats.iter().map(|s| s.status.clone()).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// The warning of a linear tool given a turbulent wind (core's text), or
/// None.
#[pyfunction]
fn linear_tools_note(py: Python<'_>, params: &PyParams) -> Option<String> {
    rwiv_core::turbulence::linear_tools_note(&params.core(py).turbulence)
}

/// The turbulent wind field of `params.turbulence` at mean speed
/// `wind_speed` for the realisation `seed` (default `turbulence.seed`):
/// `t` \[s\], `element_x` \[m\], `u` (`U0 + u`, samples x elements)
/// and `w` \[m/s\], `equilibrium_speed` \[m/s\] (the rivulet's), `dt`.
#[pyfunction]
#[pyo3(signature = (params, wind_speed, seed=None))]
fn wind_field<'py>(
    py: Python<'py>,
    params: &PyParams,
    wind_speed: f64,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (params, data) = params.study(py)?;
    if !params.turbulence.is_on() {
        return Err(PyValueError::new_err(
            "wind_field makes a turbulent field: set params.turbulence.intensity_u (or intensity_w) above 0",
        ));
    }
    if seed.is_some_and(|s| s > i64::MAX as u64) {
        return Err(PyValueError::new_err(format!(
            "seed = {}: must lie in [0, {}]",
            seed.unwrap_or(0),
            i64::MAX
        )));
    }
    let seed = seed.unwrap_or(params.turbulence.seed);
    let (field, x) = detached(py, move || -> Result<_, RwivError> {
        let model = CableRivuletModel::assemble(&params, &data, wind_speed)?;
        let x: Vec<f64> = (0..model.cable().elements)
            .map(|e| model.cable().element_midpoint(e))
            .collect();
        Ok((model.turbulent_field(seed)?, x))
    })?
    .map_err(to_py_err)?;
    let (n, ne) = (field.samples(), field.elements());
    let u = Array2::from_shape_fn((n, ne), |(k, e)| field.speed_row(k)[e]);
    let w = Array2::from_shape_fn((n, ne), |(k, e)| field.vertical_row(k)[e]);
    let d = PyDict::new(py);
    let t: Vec<f64> = (0..n).map(|k| k as f64 * field.dt()).collect();
    d.set_item("t", PyArray1::from_vec(py, t))?;
    d.set_item("element_x", PyArray1::from_vec(py, x))?;
    d.set_item("u", u.into_pyarray(py))?;
    d.set_item("w", w.into_pyarray(py))?;
    let eq: Vec<f64> = (0..n).map(|k| field.equilibrium_sample(k)).collect();
    d.set_item("equilibrium_speed", PyArray1::from_vec(py, eq))?;
    d.set_item("dt", field.dt())?;
    d.set_item("seed", seed)?;
    d.set_item("wind_speed", wind_speed)?;
    Ok(d)
}

/// A bridge's cables (`rwiv bridge`): the cables table's text (`name` for its
/// messages), the options as JSON (`BridgeOptions`' fields; missing ones take
/// their defaults) and, for a cluster's chunk, the ids to assess (`None`:
/// all; the whole table is checked either way). Returns JSON: `columns`
/// (name, text), `rows` (one a cable of `ids`, in table order: numbers or
/// null, words), `notes`, `assessments` (null for a cable that failed).
#[pyfunction]
#[pyo3(signature = (params, cables, name, options, ids=None, progress=None))]
fn bridge<'py>(
    py: Python<'py>,
    params: &PyParams,
    cables: &str,
    name: &str,
    options: &str,
    ids: Option<Vec<String>>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<String> {
    use rwiv_core::bridge::{
        BridgeCell, BridgeOptions, assess_bridge, bridge_columns, check_bridge, failed_cells,
        parse_cables,
    };
    use std::sync::atomic::AtomicUsize;
    let (params, data) = params.study(py)?;
    let table = parse_cables(name, cables).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let o: BridgeOptions = serde_json::from_str(options)
        .map_err(|e| PyValueError::new_err(format!("bridge options: {e}")))?;
    let all = &table.cables;
    if let Some(unknown) = ids
        .iter()
        .flatten()
        .find(|i| !all.iter().any(|c| &c.id == *i))
    {
        return Err(PyValueError::new_err(format!(
            "ids: `{unknown}` is not a cable of `{name}`"
        )));
    }
    let chosen: Vec<_> = all
        .iter()
        .filter(|c| ids.as_ref().is_none_or(|ids| ids.contains(&c.id)))
        .cloned()
        .collect();
    // The whole table is checked, whichever cables this call assesses.
    check_bridge(&params, &data, all, &o, name).map_err(to_py_err)?;
    let (done, total) = (AtomicUsize::new(0), chosen.len());
    let run = |stop: &AtomicBool| {
        let tick = |_: &rwiv_core::bridge::BridgeCable| {
            done.fetch_add(1, Ordering::Relaxed);
        };
        assess_bridge(&params, &data, &chosen, &o, name, &tick, stop)
    };
    // `progress(done, total)` on the main thread whenever a cable finishes.
    let tick = progress_tick(progress.as_ref(), &done, total);
    let results = interruptible_with(py, run, tick)?.map_err(to_py_err)?;
    if let Some(c) = chosen
        .iter()
        .zip(&results)
        .find(|(_, r)| r.as_ref().is_err_and(RwivError::is_interrupted))
    {
        return Err(PyKeyboardInterrupt::new_err(format!(
            "bridge interrupted at cable `{}`",
            c.0.id
        )));
    }
    let cell = |c: &BridgeCell| match c {
        BridgeCell::Number(v) => serde_json::json!(v),
        BridgeCell::Text(t) => serde_json::json!(t),
    };
    let rows: Vec<Vec<serde_json::Value>> = chosen
        .iter()
        .zip(&results)
        .map(|(c, r)| match r {
            Ok(a) => a.cells().iter().map(cell).collect(),
            Err(e) => failed_cells(c, o.modes, &format!("error: {e}"))
                .iter()
                .map(cell)
                .collect(),
        })
        .collect();
    let assessments: Vec<Option<&rwiv_core::bridge::CableAssessment>> =
        results.iter().map(|r| r.as_ref().ok()).collect();
    as_json(&serde_json::json!({
        "columns": bridge_columns(o.modes),
        "rows": rows,
        "notes": table.notes,
        "assessments": assessments,
    }))
}

/// The cables of a cables table as JSON (its rows, parsed and named by line).
#[pyfunction]
fn bridge_cables(cables: &str, name: &str) -> PyResult<String> {
    let table = rwiv_core::bridge::parse_cables(name, cables)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    as_json(&table.cables)
}

/// The default options of `rwiv bridge` as JSON.
#[pyfunction]
fn bridge_defaults() -> PyResult<String> {
    as_json(&rwiv_core::bridge::BridgeOptions::default())
}

/// The damping ratio of cable mode `mode` against the damper coefficient at the
/// damper of `params.damper`: the FE model (cable alone, or with the rivulet
/// and the wind at `wind_speed`), the exact taut string and Krenk's asymptote.
#[pyfunction]
#[pyo3(signature = (params, mode=1, coefficients=None, wind_speed=None))]
fn damper_curve<'py>(
    py: Python<'py>,
    params: &PyParams,
    mode: i64,
    coefficients: Option<PyReadonlyArray1<'py, f64>>,
    wind_speed: Option<f64>,
) -> PyResult<String> {
    let mode = whole_arg("mode", mode, 1)?;
    let (params, data) = params.study(py)?;
    let cs = match coefficients {
        Some(c) => Coefficients::Given(c.as_array().iter().copied().collect()),
        None => Coefficients::LogSpaced {
            from: None,
            to: None,
            points: 81,
        },
    };
    let curve = detached(py, move || {
        rwiv_core::damper_curve::damper_curve_study(&params, &data, mode, wind_speed, cs)
    })?
    .map_err(to_py_err)?;
    as_json(&curve)
}

/// The MR damper of `params.semiactive` alone under a sinusoidal stroke at
/// each constant command: the JSON of `rwiv device --json`.
#[pyfunction]
#[pyo3(signature = (params, amplitude_m=0.01, frequency_hz=None, commands_v=None, cycles=3, samples_per_cycle=400))]
fn device_test(
    py: Python<'_>,
    params: &PyParams,
    amplitude_m: f64,
    frequency_hz: Option<f64>,
    commands_v: Option<Vec<f64>>,
    cycles: i64,
    samples_per_cycle: i64,
) -> PyResult<String> {
    let p = params.core(py);
    let spec = rwiv_core::control::StrokeTestSpec {
        amplitude_m,
        frequency_hz,
        commands_v: commands_v.unwrap_or_default(),
        cycles: whole_arg("cycles", cycles, 1)?,
        samples_per_cycle: whole_arg("samples_per_cycle", samples_per_cycle, 8)?,
    };
    let test =
        detached(py, move || rwiv_core::control::device_test(&p, &spec))?.map_err(to_py_err)?;
    as_json(&test)
}

/// The stability diagram of `control` over `wind_speeds` (increasing): the
/// largest real part per speed, the tracked cable modes 1..=`modes`, and the
/// unstable bands with their edges.
#[pyfunction]
#[pyo3(signature = (params, wind_speeds, control="none", modes=5, tuned=None))]
fn stability<'py>(
    py: Python<'py>,
    params: &PyParams,
    wind_speeds: PyReadonlyArray1<'py, f64>,
    control: &str,
    modes: i64,
    tuned: Option<&str>,
) -> PyResult<String> {
    let modes = whole_arg("modes", modes, 1)?;
    let (params, data) = params.study(py)?;
    let params = with_tuned(params, tuned)?;
    let case = parse_case(control)?;
    let speeds: Vec<f64> = wind_speeds.as_array().iter().copied().collect();
    let d = detached(py, move || {
        rwiv_core::stability::stability_diagram(&params, &data, &speeds, case, modes)
    })?
    .map_err(to_py_err)?;
    as_json(&d)
}

/// A whole-number argument at least `at_least`: a negative one is a
/// `ValueError` naming it (pyo3's own conversion says only "can't convert
/// negative int to unsigned").
fn whole_arg(field: &str, v: i64, at_least: i64) -> PyResult<usize> {
    usize::try_from(v)
        .ok()
        .filter(|_| v >= at_least)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "`{field}` = {v}: must be a whole number >= {at_least}"
            ))
        })
}

/// `params` running the tuned controller `tuned` (the JSON `rwiv tune`
/// writes, or its `controller` object): its actuator position becomes the
/// actuator's unless one is set; validated.
fn with_tuned(mut params: Params, tuned: Option<&str>) -> PyResult<Params> {
    let Some(text) = tuned else {
        return Ok(params);
    };
    let c: rwiv_core::FixedOrderParams =
        match serde_json::from_str::<rwiv_core::tune::TunedController>(text) {
            Ok(t) => t.controller,
            // A bare controller object; if that fails too, the whole
            // document's error is the one to report.
            Err(whole) => serde_json::from_str(text).map_err(|_| {
                PyValueError::new_err(format!(
                    "controller: not a controller written by rwiv tune: {whole}"
                ))
            })?,
        };
    if params.control.actuator.position_m.is_none() {
        params.control.actuator.position_m = Some(c.actuator_position_m);
    }
    params.tuned = Some(c);
    params.validate().map_err(value_error)?;
    Ok(params)
}

/// A sensor string `QUANTITY@POSITION[:NOISE_STD]` (core's one syntax, the
/// CLI's `--sensor`) as the JSON of its dict.
#[pyfunction]
fn parse_sensor(text: &str) -> PyResult<String> {
    let s: rwiv_core::SensorParams = text.parse().map_err(PyValueError::new_err)?;
    as_json(&s)
}

/// Tunes a fixed-order controller over a plant set (`rwiv tune`):
/// `options` is the JSON of core's `TuneOptions`; returns the JSON `rwiv
/// tune` writes. `progress(iterations, budget)` on the calling thread;
/// Ctrl-C stops the tuning and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (params, options, threads=None, progress=None))]
fn tune<'py>(
    py: Python<'py>,
    params: &PyParams,
    options: &str,
    threads: Option<i64>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<String> {
    let (params, data) = params.study(py)?;
    let opts: rwiv_core::tune::TuneOptions = serde_json::from_str(options)
        .map_err(|e| PyValueError::new_err(format!("tune options: {e}")))?;
    let first = opts.wind_speeds.first().copied().unwrap_or(0.0);
    let model = CableRivuletModel::assemble(&params, &data, first).map_err(to_py_err)?;
    opts.validate(&model).map_err(value_error)?;
    let pool = thread_pool(threads)?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let starts = opts.random_starts + 2;
    let budget = 2 * opts.max_iterations * starts;
    let run = |stop: &AtomicBool| {
        let go = || {
            rwiv_core::tune::tune(&model, &opts, &mut |_| {
                done.fetch_add(1, Ordering::Relaxed);
                !stop.load(Ordering::Relaxed)
            })
        };
        match &pool {
            Some(p) => p.install(go),
            None => go(),
        }
    };
    let tick = progress_tick(progress.as_ref(), &done, budget);
    let (stopped, result) = interruptible_keeping(py, run, tick)?;
    if let Some(e) = stopped {
        return Err(e);
    }
    as_json(&result.map_err(to_py_err)?)
}

/// A core result as the JSON the CLI prints (`--json`): Python builds its
/// typed result from it, so both have the same keys by construction.
fn as_json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// The nonlinear model assembled once at one wind speed, with the controller of
/// one case: simulate it, linearise it, design for it, or evaluate its
/// right-hand side for any Python integrator.
#[pyclass(module = "rwiv._rwiv", name = "Model", frozen)]
struct Model {
    model: Arc<CableRivuletModel>,
    case: ControlCase,
    controller: Option<Box<dyn Device>>,
}

impl Model {
    fn controller_states(&self) -> usize {
        self.controller.as_ref().map_or(0, |c| c.states())
    }
}

#[pymethods]
impl Model {
    #[new]
    #[pyo3(signature = (params, wind_speed, control="none", tuned=None))]
    fn new(
        py: Python<'_>,
        params: &PyParams,
        wind_speed: f64,
        control: &str,
        tuned: Option<&str>,
    ) -> PyResult<Self> {
        let (params, data) = params.study(py)?;
        let params = with_tuned(params, tuned)?;
        let case = parse_case(control)?;
        detached(py, move || -> Result<_, RwivError> {
            // The linear tools use the model as assembled (the mean wind);
            // `simulate` puts it in the turbulent wind, if any.
            let model = CableRivuletModel::assemble(&params, &data, wind_speed)?;
            let controller = control::build(&model, case)?;
            Ok(Model {
                model: Arc::new(model),
                case,
                controller,
            })
        })?
        .map_err(to_py_err)
    }

    /// The model at `wind_speed` with the active controller designed on
    /// `design_params` at `design_wind_speed`, its gain row `gain` and observer
    /// gain `observer_gain` applied unchanged (not designed again).
    #[staticmethod]
    #[pyo3(signature = (params, wind_speed, design_params, design_wind_speed, gain, observer_gain=None))]
    fn applying(
        py: Python<'_>,
        params: &PyParams,
        wind_speed: f64,
        design_params: &PyParams,
        design_wind_speed: f64,
        gain: PyReadonlyArray1<'_, f64>,
        observer_gain: Option<PyReadonlyArray2<'_, f64>>,
    ) -> PyResult<Self> {
        let (params, data) = params.study(py)?;
        let (dparams, ddata) = design_params.study(py)?;
        let gain: Vec<f64> = gain.as_array().iter().copied().collect();
        let l = observer_gain.map(|a| {
            let v = a.as_array();
            rwiv_core::faer::Mat::<f64>::from_fn(v.nrows(), v.ncols(), |i, j| v[[i, j]])
        });
        detached(py, move || -> Result<_, RwivError> {
            let model = CableRivuletModel::assemble(&params, &data, wind_speed)?;
            let design_at = CableRivuletModel::assemble(&dparams, &ddata, design_wind_speed)?;
            let d = control::apply_design(&model, &design_at, &gain, l)?;
            let controller: Box<dyn Device> = Box::new(d.controller);
            Ok(Model {
                model: Arc::new(model),
                case: ControlCase::Active,
                controller: Some(controller),
            })
        })?
        .map_err(to_py_err)
    }

    /// Integrates the nonlinear model with this model's controller.
    #[pyo3(signature = (full=true))]
    fn simulate<'py>(&self, py: Python<'py>, full: bool) -> PyResult<Bound<'py, PyDict>> {
        let record = if full { Record::Full } else { Record::Midspan };
        let sim = interruptible(py, |stop| {
            check_record_size(&self.model, record)?;
            let seed = self.model.params().turbulence.seed;
            let windy = self.model.as_ref().clone().with_turbulence(seed)?;
            let mut sim = simulate_with_stop(&windy, self.controller.as_deref(), record, stop)?;
            sim.warnings
                .extend(windy.wind_field().and_then(|f| f.note()));
            Ok::<_, RwivError>(sim)
        })?
        .map_err(to_py_err)?;
        simulation_to_py(py, sim)
    }

    /// The equivalent linear system; with `include_passive_damper` the damper of
    /// `params.damper` enters `C`.
    #[pyo3(signature = (include_passive_damper=false, sensors=None))]
    fn linearize(
        &self,
        py: Python<'_>,
        include_passive_damper: bool,
        sensors: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<LinearSystem> {
        let model = Arc::clone(&self.model);
        let sensors: Vec<rwiv_core::SensorParams> = match sensors {
            Some(o) if !o.is_none() => Field::from_object("sensors", o)?,
            _ => model.params().control.sensors.clone(),
        };
        detached(py, move || -> Result<_, RwivError> {
            let damper = include_passive_damper
                .then(|| PassiveDamper::design(&model))
                .transpose()?;
            let dashpots: Vec<_> = damper.iter().map(|d| d.dashpot).collect();
            let ss = rwiv_core::linearize(&model, &dashpots)?;
            let outputs = if sensors.is_empty() {
                None
            } else {
                let placed = control::place_sensors(&model, &sensors)?;
                let names = placed
                    .iter()
                    .map(|p| format!("{}@{} m", p.quantity.name(), p.point.distance_m))
                    .collect();
                Some((control::output_equation(&ss, &placed), names))
            };
            Ok(LinearSystem {
                ss: Arc::new(ss),
                outputs,
            })
        })?
        .map_err(to_py_err)
    }

    /// The active controller of `params.control` for this model (modal, LQR or
    /// given gain; state or observer feedback), with its design matrices;
    /// `sigmas`: also its robustness over the plant's rivulet sigma.
    #[pyo3(signature = (sigmas=None))]
    fn design_controller<'py>(
        &self,
        py: Python<'py>,
        sigmas: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = Arc::clone(&self.model);
        let asked = sigmas.is_some();
        let assessment = detached(py, move || {
            control::assess(&model, sigmas.as_deref().unwrap_or_default(), &[])
        })?
        .map_err(to_py_err)?;
        controller_design_to_py(py, &assessment, asked)
    }

    /// The active modal controller of `params.control` for this model.
    fn design_modal_controller<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let model = Arc::clone(&self.model);
        let design = detached(py, move || design_active(&model))?.map_err(to_py_err)?;
        design_to_py(py, &design)
    }

    /// `dz/dt` \[SI\] of the nonlinear system at time `t` \[s\] and state `z`.
    fn rhs<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        z: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let zv = state_arg_with("z", &z, self.model.layout(), self.controller_states())?;
        let dz = py.detach(|| {
            let mut dz = vec![0.0; zv.len()];
            self.model
                .system(self.controller.as_deref())
                .rhs(t, &zv, &mut dz);
            dz
        });
        Ok(PyArray1::from_vec(py, dz))
    }

    /// The controller's force on the cable \[N\] at state `z` (0 without one;
    /// with several ports, the first port's: see `forces`).
    fn force(&self, t: f64, z: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
        Ok(self.forces(t, z)?.first().copied().unwrap_or(0.0))
    }

    /// The force on the cable at each of the devices' ports \[N\] at state `z`
    /// (empty without a device).
    fn forces(&self, t: f64, z: PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
        let zv = state_arg_with("z", &z, self.model.layout(), self.controller_states())?;
        let Some(d) = self.controller.as_ref() else {
            return Ok(Vec::new());
        };
        let mut out = vec![0.0; d.ports().len()];
        let (plant, own) = zv.split_at(self.model.layout().dim());
        d.forces(t, plant, own, &mut out);
        Ok(out)
    }

    /// The initial state of `params.initial`.
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.initial_state())
    }

    /// The static state `[u_s, 0, 0, 0]`.
    fn static_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.static_state())
    }

    /// Midspan displacement minus static \[m\] of a state.
    fn midspan(&self, z: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
        let zv = state_arg("z", &z, self.model.layout())?;
        Ok(self.model.midspan_dynamic(&zv))
    }

    #[getter]
    fn state_dim(&self) -> usize {
        self.model.layout().dim()
    }
    /// The controller's warnings (a stiff observer), known before a run.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.controller
            .as_ref()
            .map(|c| c.warnings())
            .unwrap_or_default()
    }

    /// The controller's own states (observer estimate, actuator lag) that
    /// `rhs` and `force` expect after the plant's.
    #[getter]
    fn controller_state_dim(&self) -> usize {
        self.controller_states()
    }
    #[getter]
    fn cable_dofs(&self) -> usize {
        self.model.layout().cable_dofs()
    }
    #[getter]
    fn rivulet_dofs(&self) -> usize {
        self.model.layout().rivulet_dofs()
    }
    /// The name of each state (`u1`, `theta1`, `u1'`, `theta1'`, 1-based).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        labels(self.model.layout())
    }
    #[getter]
    fn wind_speed(&self) -> f64 {
        self.model.wind_speed()
    }
    #[getter]
    fn control(&self) -> &'static str {
        self.case.name()
    }
    /// Free-node positions from the lower support \[m\].
    #[getter]
    fn node_x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = self.model.cable();
        let x: Vec<f64> = self
            .model
            .layout()
            .nodes()
            .map(|n| c.node_position(n))
            .collect();
        PyArray1::from_vec(py, x)
    }
    /// Element midpoints from the lower support \[m\] (the rivulet angles').
    #[getter]
    fn element_x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = self.model.cable();
        let x: Vec<f64> = (0..c.elements).map(|e| c.element_midpoint(e)).collect();
        PyArray1::from_vec(py, x)
    }
}

#[pymodule]
fn _rwiv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Load numpy's C API now: loading it lazily in the first call that returns
    // an array fails if a KeyboardInterrupt is pending at that moment.
    let _ = PyArray1::<f64>::zeros(m.py(), 0, false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SWEEP_COLUMNS", rwiv_core::SWEEP_COLUMNS.to_vec())?;
    // Every case a point can run, in report order (core's one list).
    let cases: Vec<&str> = ControlCase::EVERY.iter().map(|c| c.name()).collect();
    m.add("CONTROL_CASES", cases)?;
    // (name, kind, unit) of each column: kind float, count, flag or text.
    let schema: Vec<(&str, &str, &str)> = rwiv_core::SWEEP_SCHEMA
        .iter()
        .map(|c| {
            let kind = match c.kind {
                rwiv_core::ColumnKind::Float => "float",
                rwiv_core::ColumnKind::Count => "count",
                rwiv_core::ColumnKind::Flag => "flag",
                rwiv_core::ColumnKind::Text => "text",
            };
            (c.name, kind, c.unit)
        })
        .collect();
    m.add("SWEEP_SCHEMA", schema)?;
    m.add_class::<PyParams>()?;
    m.add_class::<CableSection>()?;
    m.add_class::<WindSection>()?;
    m.add_class::<RivuletSection>()?;
    m.add_class::<DamperSection>()?;
    m.add_class::<ControlSection>()?;
    m.add_class::<InitialSection>()?;
    m.add_class::<SolverSection>()?;
    m.add_class::<SimulationSection>()?;
    m.add_class::<SemiactiveSection>()?;
    m.add_class::<TurbulenceSection>()?;
    m.add_function(wrap_pyfunction!(device_test, m)?)?;
    m.add_class::<Model>()?;
    m.add_class::<LinearSystem>()?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(wind_field, m)?)?;
    m.add_function(wrap_pyfunction!(linear_tools_note, m)?)?;
    m.add_function(wrap_pyfunction!(inert_settings, m)?)?;
    m.add_function(wrap_pyfunction!(read_input_file, m)?)?;
    m.add_function(wrap_pyfunction!(max_threads, m)?)?;
    m.add_function(wrap_pyfunction!(modal, m)?)?;
    m.add_function(wrap_pyfunction!(damper_curve, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    m.add_function(wrap_pyfunction!(tune, m)?)?;
    m.add_function(wrap_pyfunction!(parse_sensor, m)?)?;
    m.add_function(wrap_pyfunction!(bridge, m)?)?;
    m.add_function(wrap_pyfunction!(bridge_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(bridge_cables, m)?)?;
    Ok(())
}
