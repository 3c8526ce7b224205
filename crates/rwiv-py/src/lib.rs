//! `rwiv._rwiv`: the pyo3 binding of rwiv-core.
//!
//! Thin by design: convert Python/numpy input to core types, call core with the
//! GIL released (`py.detach`), wrap the result in numpy arrays and dicts. Core
//! errors become `ValueError` (bad input) or `RuntimeError` (integrator failure)
//! with the core's message. The Python package `rwiv` (python/rwiv) wraps these
//! functions in a documented API.

use numpy::ndarray::Array2;
use numpy::{Complex64, IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rwiv_core::control::{ActiveDesign, design_active};
use rwiv_core::modal::{ModeInfo, classify, decompose, elements_of_state_dim};
use rwiv_core::{
    AeroCoefficients, AeroData, CableRivuletModel, ControlCase, Controller, OdeSystem, Params,
    Record, RivuletEquilibrium, RwivError, simulate_with, sweep as core_sweep,
};

fn to_py_err(e: RwivError) -> PyErr {
    if e.is_input_error() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// Parameters arrive as TOML text (it keeps NaN and infinities, which core's
/// validation then names).
fn parse_params(text: &str) -> PyResult<Params> {
    let p: Params =
        toml::from_str(text).map_err(|e| PyValueError::new_err(format!("parameters: {e}")))?;
    p.validate()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(p)
}

/// A table as the user gave it.
enum TableInput {
    /// CSV text (the Python layer reads paths).
    Csv(String),
    /// The columns of a 2-D float array (any memory layout).
    Columns(Vec<Vec<f64>>),
}

fn table_input(name: &str, obj: &Bound<'_, PyAny>, ncols: usize) -> PyResult<TableInput> {
    if let Ok(text) = obj.extract::<String>() {
        return Ok(TableInput::Csv(text));
    }
    let arr: PyReadonlyArray2<f64> = obj.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected CSV text or a 2-D float array with {ncols} columns"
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

fn parse_data(
    aero: Option<&Bound<'_, PyAny>>,
    equilibrium: Option<&Bound<'_, PyAny>>,
) -> PyResult<AeroData> {
    let table_err = |e: rwiv_core::TableError| PyValueError::new_err(e.to_string());
    let coefficients = match aero {
        None => AeroCoefficients::default_surrogate(),
        Some(obj) => match table_input("aero", obj, 3)? {
            TableInput::Csv(text) => {
                AeroCoefficients::from_csv("aero table", &text).map_err(table_err)?
            }
            TableInput::Columns(c) => {
                AeroCoefficients::from_arrays(&c[0], &c[1], &c[2]).map_err(table_err)?
            }
        },
    };
    let equilibrium = match equilibrium {
        None => RivuletEquilibrium::default_surrogate(),
        Some(obj) => match table_input("rivulet_equilibrium", obj, 2)? {
            TableInput::Csv(text) => {
                RivuletEquilibrium::from_csv("rivulet equilibrium table", &text)
                    .map_err(table_err)?
            }
            TableInput::Columns(c) => {
                RivuletEquilibrium::from_arrays(&c[0], &c[1]).map_err(table_err)?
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
    let data: Vec<f64> = (0..r)
        .flat_map(|i| (0..c).map(move |j| m[(i, j)]))
        .collect();
    Array2::from_shape_vec((r, c), data)
        .expect("shape matches")
        .into_pyarray(py)
        .into_any()
}

fn cmat_to_py<'py>(py: Python<'py>, m: &rwiv_core::faer::Mat<Complex64>) -> Bound<'py, PyAny> {
    let (r, c) = (m.nrows(), m.ncols());
    let data: Vec<Complex64> = (0..r)
        .flat_map(|i| (0..c).map(move |j| m[(i, j)]))
        .collect();
    Array2::from_shape_vec((r, c), data)
        .expect("shape matches")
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

/// The defaults (the paper's Table 1) as JSON.
#[pyfunction]
fn default_params_json() -> String {
    serde_json::to_string(&Params::default()).expect("serialisable")
}

/// TOML text -> parameters as JSON (unknown keys and bad types are errors).
#[pyfunction]
fn params_from_toml(text: &str) -> PyResult<String> {
    let p: Params =
        toml::from_str(text).map_err(|e| PyValueError::new_err(format!("TOML parameters: {e}")))?;
    Ok(serde_json::to_string(&p).expect("serialisable"))
}

/// Validates parameters and tables; raises ValueError naming the field.
#[pyfunction]
#[pyo3(signature = (params_toml, aero=None, rivulet_equilibrium=None))]
fn validate(
    params_toml: &str,
    aero: Option<&Bound<'_, PyAny>>,
    rivulet_equilibrium: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    parse_params(params_toml)?;
    parse_data(aero, rivulet_equilibrium)?;
    Ok(())
}

/// One nonlinear simulation; returns a dict of numpy arrays and statistics.
#[pyfunction]
#[pyo3(signature = (params_toml, wind_speed, control="none", full=true, aero=None, rivulet_equilibrium=None))]
fn simulate<'py>(
    py: Python<'py>,
    params_toml: &str,
    wind_speed: f64,
    control: &str,
    full: bool,
    aero: Option<&Bound<'py, PyAny>>,
    rivulet_equilibrium: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = parse_params(params_toml)?;
    let data = parse_data(aero, rivulet_equilibrium)?;
    let case = parse_case(control)?;
    let record = if full { Record::Full } else { Record::Midspan };
    let (sim, nu, ne) = py
        .detach(|| -> Result<_, RwivError> {
            let model = CableRivuletModel::assemble(&params, &data, wind_speed)?;
            let controller = model.controller(case)?;
            let sim = simulate_with(&model, controller.as_deref(), record)?;
            Ok((sim, model.cable_dofs(), model.rivulet_dofs()))
        })
        .map_err(to_py_err)?;
    let d = PyDict::new(py);
    let summary = sim.summary();
    let s = PyDict::new(py);
    s.set_item("peak_midspan_m", summary.peak_midspan_m)?;
    s.set_item("steady_midspan_m", summary.steady_midspan_m)?;
    s.set_item("rms_midspan_m", summary.rms_midspan_m)?;
    s.set_item("peak_force_n", summary.peak_force_n)?;
    d.set_item("summary", s)?;
    let nt = sim.t.len();
    d.set_item("t", PyArray1::from_vec(py, sim.t))?;
    d.set_item("midspan", PyArray1::from_vec(py, sim.midspan))?;
    d.set_item("force", PyArray1::from_vec(py, sim.force))?;
    if let Some(u) = sim.displacement {
        d.set_item(
            "displacement",
            Array2::from_shape_vec((nt, nu), u)
                .expect("shape")
                .into_pyarray(py),
        )?;
    }
    if let Some(r) = sim.rivulet_angle {
        d.set_item(
            "rivulet_angle",
            Array2::from_shape_vec((nt, ne), r)
                .expect("shape")
                .into_pyarray(py),
        )?;
    }
    d.set_item("final_state", PyArray1::from_vec(py, sim.final_state))?;
    d.set_item("n_rhs", sim.stats.n_rhs)?;
    d.set_item("n_accepted", sim.stats.n_accepted)?;
    d.set_item("n_rejected", sim.stats.n_rejected)?;
    d.set_item("controller", sim.controller)?;
    Ok(d)
}

/// A sweep over wind speeds x cases, in parallel inside Rust (rayon).
#[pyfunction]
#[pyo3(signature = (params_toml, wind_speeds, cases, aero=None, rivulet_equilibrium=None))]
fn sweep<'py>(
    py: Python<'py>,
    params_toml: &str,
    wind_speeds: PyReadonlyArray1<'py, f64>,
    cases: Vec<String>,
    aero: Option<&Bound<'py, PyAny>>,
    rivulet_equilibrium: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = parse_params(params_toml)?;
    let data = parse_data(aero, rivulet_equilibrium)?;
    let speeds: Vec<f64> = wind_speeds.as_array().iter().copied().collect();
    let cases: Vec<ControlCase> = cases
        .iter()
        .map(|c| parse_case(c))
        .collect::<PyResult<_>>()?;
    let points = py
        .detach(|| core_sweep(&params, &data, &speeds, &cases, &|_| {}))
        .map_err(to_py_err)?;
    let nan = f64::NAN;
    let col = |f: &dyn Fn(&rwiv_core::ResponseSummary) -> f64| -> Vec<f64> {
        points
            .iter()
            .map(|p| p.result.as_ref().map_or(nan, f))
            .collect()
    };
    let d = PyDict::new(py);
    d.set_item(
        "wind_speed_mps",
        PyArray1::from_vec(py, points.iter().map(|p| p.wind_speed).collect()),
    )?;
    d.set_item(
        "case",
        points.iter().map(|p| p.case.name()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "peak_midspan_m",
        PyArray1::from_vec(py, col(&|s| s.peak_midspan_m)),
    )?;
    d.set_item(
        "steady_midspan_m",
        PyArray1::from_vec(py, col(&|s| s.steady_midspan_m)),
    )?;
    d.set_item(
        "rms_midspan_m",
        PyArray1::from_vec(py, col(&|s| s.rms_midspan_m)),
    )?;
    d.set_item(
        "peak_force_n",
        PyArray1::from_vec(py, col(&|s| s.peak_force_n)),
    )?;
    d.set_item(
        "n_rhs",
        PyArray1::from_vec(py, col(&|s| s.stats.n_rhs as f64)),
    )?;
    d.set_item(
        "n_accepted",
        PyArray1::from_vec(py, col(&|s| s.stats.n_accepted as f64)),
    )?;
    d.set_item(
        "n_rejected",
        PyArray1::from_vec(py, col(&|s| s.stats.n_rejected as f64)),
    )?;
    let status: Vec<String> = points
        .iter()
        .map(|p| match &p.result {
            Ok(_) => "ok".to_owned(),
            Err(e) => format!("error: {e}"),
        })
        .collect();
    d.set_item("status", status)?;
    Ok(d)
}

/// The equivalent linear system (Eqs. 8-11) at one wind speed.
#[pyfunction]
#[pyo3(signature = (params_toml, wind_speed, include_passive_damper=false, aero=None, rivulet_equilibrium=None))]
fn linearize<'py>(
    py: Python<'py>,
    params_toml: &str,
    wind_speed: f64,
    include_passive_damper: bool,
    aero: Option<&Bound<'py, PyAny>>,
    rivulet_equilibrium: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = parse_params(params_toml)?;
    let data = parse_data(aero, rivulet_equilibrium)?;
    let lin = py
        .detach(|| -> Result<_, RwivError> {
            let model = CableRivuletModel::assemble(&params, &data, wind_speed)?;
            rwiv_core::linearize(&model, include_passive_damper)
        })
        .map_err(to_py_err)?;
    let d = PyDict::new(py);
    d.set_item("A", mat_to_py(py, &lin.a))?;
    d.set_item("b", PyArray1::from_vec(py, lin.b))?;
    d.set_item("f", PyArray1::from_vec(py, lin.f))?;
    d.set_item("M", mat_to_py(py, &lin.m))?;
    d.set_item("C", mat_to_py(py, &lin.c))?;
    d.set_item("K", mat_to_py(py, &lin.k))?;
    d.set_item("aero_damping", mat_to_py(py, &lin.aero_damping))?;
    d.set_item("aero_stiffness", mat_to_py(py, &lin.aero_stiffness))?;
    d.set_item("rivulet_coupling", mat_to_py(py, &lin.rivulet_coupling))?;
    d.set_item("rivulet_damping", lin.rivulet_damping)?;
    d.set_item("mean_load", PyArray1::from_vec(py, lin.mean_load))?;
    d.set_item("static_state", PyArray1::from_vec(py, lin.static_state))?;
    d.set_item("actuator_node", lin.actuator.node + 1)?;
    d.set_item("actuator_distance_m", lin.actuator.distance_m)?;
    d.set_item("cable_dofs", lin.cable_dofs)?;
    d.set_item("rivulet_dofs", lin.rivulet_dofs)?;
    Ok(d)
}

/// Complex eigen-decomposition of a real square matrix (any memory layout), with
/// left eigenvectors scaled so that `left.T @ right = I`; modes classified when
/// the size is that of a cable-rivulet state (4N - 2).
#[pyfunction]
fn modal<'py>(py: Python<'py>, a: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyDict>> {
    let view = a.as_array();
    let (r, c) = view.dim();
    if r != c {
        return Err(PyValueError::new_err(format!(
            "A must be square; got {r} x {c}"
        )));
    }
    let mat = rwiv_core::faer::Mat::<f64>::from_fn(r, c, |i, j| view[[i, j]]);
    let (dec, modes) = py
        .detach(|| {
            decompose(mat.as_ref()).map(|dec| {
                let modes = elements_of_state_dim(r).map(|n| classify(&dec, n));
                (dec, modes)
            })
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item(
        "eigenvalues",
        PyArray1::from_vec(py, dec.eigenvalues.clone()),
    )?;
    d.set_item("right", cmat_to_py(py, &dec.right))?;
    d.set_item("left", cmat_to_py(py, &dec.left))?;
    match modes {
        Some(m) => d.set_item("modes", modes_to_py(py, &m)?)?,
        None => d.set_item("modes", py.None())?,
    }
    Ok(d)
}

fn design_to_py<'py>(py: Python<'py>, d: &ActiveDesign) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("gain", PyArray1::from_vec(py, d.placement.gain.clone()))?;
    out.set_item("gain_imag_ratio", d.placement.gain_imag_ratio)?;
    out.set_item(
        "targets",
        PyArray1::from_vec(py, d.placement.targets.clone()),
    )?;
    out.set_item("controlled_indices", d.placement.controlled.clone())?;
    out.set_item(
        "modal_gains",
        PyArray1::from_vec(py, d.placement.modal_gains.clone()),
    )?;
    out.set_item(
        "open_loop",
        PyArray1::from_vec(py, d.decomposition.eigenvalues.clone()),
    )?;
    out.set_item(
        "closed_loop",
        PyArray1::from_vec(py, d.closed_loop_eigenvalues.clone()),
    )?;
    out.set_item(
        "closed_loop_at_targets",
        PyArray1::from_vec(py, d.closed_loop_at_targets()),
    )?;
    out.set_item(
        "max_relative_shift_of_uncontrolled",
        d.max_relative_shift_of_uncontrolled(),
    )?;
    out.set_item("modes", modes_to_py(py, &d.open_loop)?)?;
    out.set_item("controlled", modes_to_py(py, &d.controlled_modes)?)?;
    out.set_item("already_damped", modes_to_py(py, &d.already_damped)?)?;
    out.set_item("A", mat_to_py(py, &d.state_space.a))?;
    out.set_item("b", PyArray1::from_vec(py, d.state_space.b.clone()))?;
    out.set_item("actuator_node", d.state_space.actuator.node + 1)?;
    out.set_item("description", d.controller.describe())?;
    Ok(out)
}

/// The active modal controller of `params.control` at one wind speed.
#[pyfunction]
#[pyo3(signature = (params_toml, wind_speed, aero=None, rivulet_equilibrium=None))]
fn design_modal_controller<'py>(
    py: Python<'py>,
    params_toml: &str,
    wind_speed: f64,
    aero: Option<&Bound<'py, PyAny>>,
    rivulet_equilibrium: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = parse_params(params_toml)?;
    let data = parse_data(aero, rivulet_equilibrium)?;
    let design = py
        .detach(|| -> Result<_, RwivError> {
            let model = CableRivuletModel::assemble(&params, &data, wind_speed)?;
            design_active(&model)
        })
        .map_err(to_py_err)?;
    design_to_py(py, &design)
}

/// The assembled nonlinear model at one wind speed, with its controller: the
/// right-hand side for any Python integrator.
#[pyclass(module = "rwiv._rwiv")]
struct Model {
    model: CableRivuletModel,
    controller: Option<Box<dyn Controller>>,
}

#[pymethods]
impl Model {
    #[new]
    #[pyo3(signature = (params_toml, wind_speed, control="none", aero=None, rivulet_equilibrium=None))]
    fn new(
        py: Python<'_>,
        params_toml: &str,
        wind_speed: f64,
        control: &str,
        aero: Option<&Bound<'_, PyAny>>,
        rivulet_equilibrium: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let params = parse_params(params_toml)?;
        let data = parse_data(aero, rivulet_equilibrium)?;
        let case = parse_case(control)?;
        py.detach(|| -> Result<_, RwivError> {
            let model = CableRivuletModel::assemble(&params, &data, wind_speed)?;
            let controller = model.controller(case)?;
            Ok(Model { model, controller })
        })
        .map_err(to_py_err)
    }

    /// `dz/dt` \[SI\] of the nonlinear system at time `t` \[s\] and state `z`.
    fn rhs<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        z: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.model.state_dim();
        let view = z.as_array();
        if view.len() != n {
            return Err(PyValueError::new_err(format!(
                "z has length {}; the state has {n}",
                view.len()
            )));
        }
        let zv: Vec<f64> = view.iter().copied().collect();
        let dz = py.detach(|| {
            let mut dz = vec![0.0; n];
            self.model
                .system(self.controller.as_deref())
                .rhs(t, &zv, &mut dz);
            dz
        });
        Ok(PyArray1::from_vec(py, dz))
    }

    /// The controller's force on the cable \[N\] at state `z` (0 without one).
    fn force(&self, t: f64, z: PyReadonlyArray1<'_, f64>) -> f64 {
        let zv: Vec<f64> = z.as_array().iter().copied().collect();
        self.controller.as_ref().map_or(0.0, |c| c.force(t, &zv))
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
    fn midspan(&self, z: PyReadonlyArray1<'_, f64>) -> f64 {
        let zv: Vec<f64> = z.as_array().iter().copied().collect();
        self.model.midspan_dynamic(&zv)
    }

    #[getter]
    fn state_dim(&self) -> usize {
        self.model.state_dim()
    }

    #[getter]
    fn cable_dofs(&self) -> usize {
        self.model.cable_dofs()
    }

    #[getter]
    fn rivulet_dofs(&self) -> usize {
        self.model.rivulet_dofs()
    }

    #[getter]
    fn wind_speed(&self) -> f64 {
        self.model.wind_speed()
    }
}

#[pymodule]
fn _rwiv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(default_params_json, m)?)?;
    m.add_function(wrap_pyfunction!(params_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(linearize, m)?)?;
    m.add_function(wrap_pyfunction!(modal, m)?)?;
    m.add_function(wrap_pyfunction!(design_modal_controller, m)?)?;
    m.add_class::<Model>()?;
    Ok(())
}
