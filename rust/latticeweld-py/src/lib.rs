//! Thin PyO3 bindings over latticeweld-core: conversions, GIL release, and one place
//! where core errors and panics become Python exceptions.

use std::panic::{catch_unwind, AssertUnwindSafe};

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use core::batch::{default_threads, AutoresetMode, BatchEnv, BatchOut, BatchPolicy};
use core::control::{TurnDerivative, Variant};
use core::env::{
    AnalyticPolicy, ConfigValue, Env, EnvConfig, EpisodeMetrics, StepInfo, Task, ACT_DIM, OBS_DIM,
};
use core::geometry::{ray_readings, tip_geometry, Cell};
use core::paper::{simulate, Scenario, COLUMNS};
use core::params::FIELDS;
use core::plant::{check_dt, state_from_slice, torque_from_slice, Plant, State};
use latticeweld_core as core;

/// The one mapping from core errors to Python exceptions.
fn to_py(e: core::Error) -> PyErr {
    match e {
        core::Error::InvalidState(msg) => PyRuntimeError::new_err(msg),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Runs `f`, turning a Rust panic into a Python RuntimeError instead of unwinding into Python.
fn guarded<T>(f: impl FnOnce() -> core::Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(to_py),
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in latticeweld core: {msg}"
            )))
        }
    }
}

fn parse_variant(name: &str) -> PyResult<Variant> {
    match name {
        "paper" => Ok(Variant::Paper),
        "tuned" => Ok(Variant::Tuned),
        _ => Err(PyValueError::new_err(format!(
            "invalid variant = '{name}': valid values are 'paper', 'tuned'"
        ))),
    }
}

/// Flattens keyword arguments (nested dicts become `prefix.key`) into config pairs.
fn pairs_from_kwargs(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, ConfigValue)>> {
    let mut out = Vec::new();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            if let Ok(d) = v.cast::<PyDict>() {
                for (k2, v2) in d.iter() {
                    let sub: String = k2.extract()?;
                    out.push((format!("{key}.{sub}"), value(&format!("{key}.{sub}"), &v2)?));
                }
            } else {
                out.push((key.clone(), value(&key, &v)?));
            }
        }
    }
    Ok(out)
}

fn value(name: &str, v: &Bound<'_, PyAny>) -> PyResult<ConfigValue> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(ConfigValue::Str(s));
    }
    v.extract::<f64>().map(ConfigValue::Num).map_err(|_| {
        PyValueError::new_err(format!(
            "invalid {name} = {v}: expected a number or a string"
        ))
    })
}

fn config_from(task: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<EnvConfig> {
    let task = Task::parse(task).map_err(to_py)?;
    EnvConfig::from_pairs(task, &pairs_from_kwargs(kwargs)?).map_err(to_py)
}

/// Model parameters (Table 1 defaults, SI units). Immutable; `replace(**kw)` makes a copy.
#[pyclass(name = "RobotParams", module = "latticeweld._core", frozen)]
#[derive(Clone)]
struct PyRobotParams {
    inner: core::RobotParams,
}

fn params_with(
    mut p: core::RobotParams,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<core::RobotParams> {
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let name: String = k.extract()?;
            let value: f64 = v.extract().map_err(|_| {
                PyValueError::new_err(format!("invalid {name} = {v}: expected a number"))
            })?;
            p.set(&name, value).map_err(to_py)?;
        }
    }
    p.validate().map_err(to_py)?;
    Ok(p)
}

macro_rules! params_getters {
    ($($field:ident),* $(,)?) => {
        #[pymethods]
        impl PyRobotParams {
            #[new]
            #[pyo3(signature = (**kwargs))]
            fn new(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Ok(Self { inner: params_with(core::RobotParams::default(), kwargs)? })
            }

            /// A copy with some fields replaced.
            #[pyo3(signature = (**kwargs))]
            fn replace(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Ok(Self { inner: params_with(self.inner.clone(), kwargs)? })
            }

            /// Field names, units and sources: [(name, unit, source)].
            #[staticmethod]
            fn fields() -> Vec<(&'static str, &'static str, &'static str)> {
                FIELDS.iter().map(|f| (f.0, f.1, f.3)).collect()
            }

            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                for f in FIELDS {
                    d.set_item(f.0, self.inner.get(f.0).map_err(to_py)?)?;
                }
                Ok(d)
            }

            fn __repr__(&self) -> String {
                let body: Vec<String> = FIELDS.iter().map(|f| format!("{}={}", f.0, self.inner.get(f.0).unwrap_or(f64::NAN))).collect();
                format!("RobotParams({})", body.join(", "))
            }

            fn __eq__(&self, other: &Self) -> bool {
                self.inner == other.inner
            }

            fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
                let cls = py.import("latticeweld._core")?.getattr("_params_from_dict")?;
                Ok((cls, PyTuple::new(py, [self.to_dict(py)?])?))
            }

            $(
                #[getter]
                fn $field(&self) -> f64 { self.inner.$field }
            )*
        }
    };
}

params_getters!(
    b,
    a,
    d,
    r_w,
    r_p,
    l_ts,
    l_s,
    m_c,
    m_w,
    i_c,
    i_m,
    i_w,
    j_slider,
    d_slider,
    l_torch,
    l_rear,
    l_prox,
    r_body,
    wheel_friction,
    slider_friction,
);

#[pyfunction]
fn _params_from_dict(d: &Bound<'_, PyDict>) -> PyResult<PyRobotParams> {
    Ok(PyRobotParams {
        inner: params_with(core::RobotParams::default(), Some(d))?,
    })
}

/// A rectangular lattice cell [x_min, x_max] × [y_min, y_max], m.
#[pyclass(name = "Cell", module = "latticeweld._core", frozen)]
#[derive(Clone)]
struct PyCell {
    inner: Cell,
}

#[pymethods]
impl PyCell {
    #[new]
    #[pyo3(signature = (x_min=0.0, x_max=1.0, y_min=-0.5, y_max=0.5))]
    fn new(x_min: f64, x_max: f64, y_min: f64, y_max: f64) -> PyResult<Self> {
        Ok(Self {
            inner: Cell::new(x_min, x_max, y_min, y_max).map_err(to_py)?,
        })
    }
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let c = &self.inner;
        (c.x_min, c.x_max, c.y_min, c.y_max)
    }
    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Cell(x_min={}, x_max={}, y_min={}, y_max={})",
            c.x_min, c.x_max, c.y_min, c.y_max
        )
    }
}

/// The bare plant: state [x_c, y_c, phi, th_r, th_l, dth_r, dth_l, x_ts, dx_ts] (SI).
#[pyclass(name = "Robot", module = "latticeweld._core")]
struct PyRobot {
    plant: Plant,
    state: State,
    cell: Cell,
}

#[pymethods]
impl PyRobot {
    #[new]
    #[pyo3(signature = (params=None, state=None, cell=None))]
    fn new(
        params: Option<PyRef<'_, PyRobotParams>>,
        state: Option<Vec<f64>>,
        cell: Option<PyRef<'_, PyCell>>,
    ) -> PyResult<Self> {
        let params = params.map(|p| p.inner.clone()).unwrap_or_default();
        let state = match state {
            Some(s) => state_from_slice(&s).map_err(to_py)?,
            None => [0.0; 9],
        };
        Ok(Self {
            plant: Plant::new(params).map_err(to_py)?,
            state,
            cell: cell
                .map(|c| c.inner)
                .unwrap_or(Cell::new(0.0, 1.0, -0.5, 0.5).expect("valid")),
        })
    }

    /// One RK4 step of `dt` seconds with torques [tau_r, tau_l, tau_s] held constant.
    #[pyo3(signature = (tau, dt=0.01))]
    fn step(&mut self, py: Python<'_>, tau: Vec<f64>, dt: f64) -> PyResult<()> {
        let tau = torque_from_slice(&tau).map_err(to_py)?;
        check_dt(dt).map_err(to_py)?;
        let (plant, mut x) = (&self.plant, self.state);
        let x = py.detach(|| {
            guarded(|| {
                plant.rk4_step(&mut x, &tau, dt);
                Ok(x)
            })
        })?;
        if x.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(
                "the step produced a non-finite state (numerical blow-up); state unchanged",
            ));
        }
        self.state = x;
        Ok(())
    }

    #[getter]
    fn get_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.state)
    }

    #[setter]
    fn set_state(&mut self, state: Vec<f64>) -> PyResult<()> {
        self.state = state_from_slice(&state).map_err(to_py)?;
        Ok(())
    }

    #[getter]
    fn params(&self) -> PyRobotParams {
        PyRobotParams {
            inner: self.plant.params.clone(),
        }
    }

    #[getter]
    fn cell(&self) -> PyCell {
        PyCell { inner: self.cell }
    }

    /// Noise-free sensor readings and tip geometry in the robot's cell (SI units).
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = &self.plant.params;
        let rays = ray_readings(p, &self.cell, &self.state);
        let geo = tip_geometry(p, &self.cell, &self.state);
        let eta = [self.state[5], self.state[6]];
        let d = PyDict::new(py);
        d.set_item("x_s", rays.x_s_raw.clamp(0.0, p.l_s))?;
        d.set_item("x_s_raw", rays.x_s_raw)?;
        d.set_item("rear", rays.rear_raw.clamp(0.0, p.l_rear))?;
        d.set_item("prox", rays.prox_raw.clamp(0.0, p.l_prox))?;
        d.set_item("theta_r", self.state[3])?;
        d.set_item("theta_l", self.state[4])?;
        d.set_item("dtheta_r", eta[0])?;
        d.set_item("dtheta_l", eta[1])?;
        d.set_item("x_ts", self.state[7])?;
        d.set_item("dx_ts", self.state[8])?;
        d.set_item("heading", self.state[2])?;
        d.set_item("tip", (geo.tip[0], geo.tip[1]))?;
        d.set_item("seam_error", geo.seam_error)?;
        d.set_item("weld_speed", geo.weld_speed)?;
        d.set_item("forward_speed", self.plant.forward_speed(eta))?;
        d.set_item("yaw_rate", self.plant.yaw_rate(eta))?;
        Ok(d)
    }

    /// Kinetic energy (6) plus the slider rotor's, J.
    fn kinetic_energy(&self) -> f64 {
        self.plant.kinetic_energy(&self.state)
    }

    /// Max |A(q) q̇| over constraints (2)–(4), m/s.
    fn constraint_residual(&self) -> f64 {
        self.plant.constraint_residual(&self.state)
    }

    /// Wheel torques of the computed-torque law (25) for wheel accelerations u_p.
    fn computed_torque(&self, u_p: Vec<f64>) -> PyResult<(f64, f64)> {
        if u_p.len() != 2 || u_p.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(
                "invalid u_p: expected 2 finite wheel accelerations [rad/s^2]",
            ));
        }
        let t = self.plant.computed_torque(
            self.state[2],
            [self.state[5], self.state[6]],
            [u_p[0], u_p[1]],
        );
        Ok((t[0], t[1]))
    }
}

/// Runs one of the paper's §4 simulations; returns {column: array} in SI units.
#[pyfunction]
#[pyo3(signature = (scenario, variant="paper", duration=None, dt=0.01, turn_derivative="implicit"))]
fn paper_simulation<'py>(
    py: Python<'py>,
    scenario: &str,
    variant: &str,
    duration: Option<f64>,
    dt: f64,
    turn_derivative: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = match scenario {
        "straight" => Scenario::Straight,
        "turning" => Scenario::Turning,
        _ => {
            return Err(PyValueError::new_err(format!(
                "invalid scenario = '{scenario}': valid values are 'straight', 'turning'"
            )))
        }
    };
    let variant = parse_variant(variant)?;
    let turn_derivative = match turn_derivative {
        "implicit" => TurnDerivative::Implicit,
        "backward_difference" => TurnDerivative::BackwardDifference,
        _ => return Err(PyValueError::new_err(format!("invalid turn_derivative = '{turn_derivative}': valid values are 'implicit', 'backward_difference'"))),
    };
    let duration = duration.unwrap_or(match scenario {
        Scenario::Straight => 40.0,
        Scenario::Turning => 90.0,
    });
    if !(duration.is_finite() && duration > 0.0 && duration <= 3600.0) {
        return Err(PyValueError::new_err(format!(
            "invalid duration = {duration}: valid range is (0, 3600] s"
        )));
    }
    let run =
        py.detach(|| guarded(|| simulate(scenario, variant, turn_derivative, duration, dt)))?;
    let d = PyDict::new(py);
    for (j, name) in COLUMNS.iter().enumerate() {
        let col: Vec<f64> = run.rows.iter().map(|r| r[j]).collect();
        d.set_item(*name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

type ClaimTuple = (String, String, String, String, f64, f64);

/// The §4 claims table: [(key, claim, paper value, unit, ours with paper controller, ours tuned)].
#[pyfunction]
fn paper_claims(py: Python<'_>) -> PyResult<Vec<ClaimTuple>> {
    let rows = py.detach(|| guarded(core::paper::claims))?;
    Ok(rows
        .into_iter()
        .map(|r| {
            (
                r.key.into(),
                r.claim.into(),
                r.paper_value.into(),
                r.unit.into(),
                r.ours_paper,
                r.ours_tuned,
            )
        })
        .collect())
}

fn info_dict<'py>(py: Python<'py>, info: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("seam_error_mm", info.seam_error_mm)?;
    d.set_item("weld_speed_mm_s", info.weld_speed_mm_s)?;
    d.set_item("tip_position", (info.tip[0], info.tip[1]))?;
    d.set_item("phase", info.phase)?;
    d.set_item("progress_m", info.progress)?;
    Ok(d)
}

fn metrics_dict<'py>(py: Python<'py>, m: &EpisodeMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("completed", m.completed)?;
    d.set_item("seam_rms_mm", m.seam_rms_mm)?;
    d.set_item("seam_max_mm", m.seam_max_mm)?;
    d.set_item("speed_rmse_mm_s", m.speed_rmse_mm_s)?;
    d.set_item("speed_max_err_mm_s", m.speed_max_err_mm_s)?;
    d.set_item("duration_s", m.duration_s)?;
    d.set_item("energy_j", m.energy_j)?;
    d.set_item("constraint_violation_m_s", m.constraint_violation)?;
    d.set_item("episode_return", m.episode_return)?;
    d.set_item("steps", m.steps)?;
    d.set_item("termination_reason", m.outcome.name())?;
    Ok(d)
}

/// One env instance; the Gymnasium classes in `latticeweld.envs` wrap it.
#[pyclass(name = "CoreEnv", module = "latticeweld._core")]
#[derive(Clone)]
struct PyCoreEnv {
    env: Env,
}

#[pymethods]
impl PyCoreEnv {
    #[new]
    #[pyo3(signature = (task, **kwargs))]
    fn new(task: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self {
            env: Env::new(config_from(task, kwargs)?).map_err(to_py)?,
        })
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let (obs, info) = self.env.reset(seed);
        Ok((PyArray1::from_slice(py, &obs), info_dict(py, &info)?))
    }

    /// Returns (obs, reward, terminated, truncated, info). Invalid actions raise ValueError
    /// and leave the env unchanged.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let a = action.as_slice().map_err(|_| {
            PyValueError::new_err(
                "invalid action: expected a contiguous float32 array of shape (3,)",
            )
        })?;
        let a: [f32; ACT_DIM] = Env::check_action(a)
            .map(|_| [a[0], a[1], a[2]])
            .map_err(to_py)?;
        let env = &mut self.env;
        let r = py.detach(|| guarded(|| env.step(&a)))?;
        let info = info_dict(py, &r.info)?;
        if let Some(m) = &r.metrics {
            info.set_item("episode_metrics", metrics_dict(py, m)?)?;
            info.set_item("termination_reason", m.outcome.name())?;
            info.set_item(
                "numerical_blowup",
                m.outcome == core::env::Outcome::NumericalBlowup,
            )?;
        }
        let obs = PyArray1::from_slice(py, &r.obs);
        PyTuple::new(
            py,
            [
                obs.into_any(),
                r.reward.into_pyobject(py)?.into_any(),
                pyo3::types::PyBool::new(py, r.terminated)
                    .to_owned()
                    .into_any(),
                pyo3::types::PyBool::new(py, r.truncated)
                    .to_owned()
                    .into_any(),
                info.into_any(),
            ],
        )
    }

    /// The true plant state (for rendering and tests; not an observation).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.env.state)
    }

    /// Metrics of the current (or just finished) episode.
    fn episode_metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &self.env.episode_metrics())
    }

    #[getter]
    fn cell(&self) -> (f64, f64, f64, f64) {
        let c = self.env.cell();
        (c.x_min, c.x_max, c.y_min, c.y_max)
    }

    #[getter]
    fn seam_path(&self) -> Vec<(f64, f64)> {
        self.env
            .path()
            .points
            .iter()
            .map(|p| (p[0], p[1]))
            .collect()
    }

    #[getter]
    fn params(&self) -> PyRobotParams {
        PyRobotParams {
            inner: self.env.plant().params.clone(),
        }
    }

    #[getter]
    fn obs_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.env.config.obs_bounds().0)
    }

    #[getter]
    fn obs_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.env.config.obs_bounds().1)
    }

    #[getter]
    fn control_dt(&self) -> f64 {
        self.env.config.control_dt
    }

    #[getter]
    fn max_episode_steps(&self) -> u32 {
        self.env.config.max_episode_steps
    }

    /// Record the bead (tip positions while welding) for rendering.
    #[setter]
    fn set_keep_bead(&mut self, on: bool) {
        self.env.keep_bead = on;
    }

    #[getter]
    fn bead<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.env.bead.iter().flat_map(|p| [p[0], p[1]]).collect();
        let n = self.env.bead.len();
        PyArray1::from_vec(py, flat)
            .reshape([n, 2])
            .expect("shape matches")
    }

    fn snapshot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.env.snapshot())
    }

    fn restore(&mut self, snapshot: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let s = snapshot.as_slice().map_err(|_| {
            PyValueError::new_err("invalid snapshot: expected a contiguous float64 array")
        })?;
        self.env.restore(s).map_err(to_py)
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }
}

/// N envs stepped in one call across threads, writing into numpy arrays.
#[pyclass(name = "BatchEnv", module = "latticeweld._core")]
struct PyBatchEnv {
    batch: BatchEnv,
    infos: Vec<StepInfo>,
    metrics: Vec<Option<EpisodeMetrics>>,
}

fn info_arrays<'py>(py: Python<'py>, infos: &[StepInfo], d: &Bound<'py, PyDict>) -> PyResult<()> {
    let col = |f: &dyn Fn(&StepInfo) -> f64| {
        PyArray1::from_vec(py, infos.iter().map(f).collect::<Vec<f64>>())
    };
    d.set_item("seam_error_mm", col(&|i| i.seam_error_mm))?;
    d.set_item("weld_speed_mm_s", col(&|i| i.weld_speed_mm_s))?;
    let tips: Vec<f64> = infos.iter().flat_map(|i| [i.tip[0], i.tip[1]]).collect();
    d.set_item(
        "tip_position",
        PyArray1::from_vec(py, tips).reshape([infos.len(), 2])?,
    )?;
    d.set_item(
        "phase",
        PyArray1::from_vec(
            py,
            infos.iter().map(|i| i.phase as i64).collect::<Vec<i64>>(),
        ),
    )?;
    d.set_item("progress_m", col(&|i| i.progress))?;
    Ok(())
}

#[pymethods]
impl PyBatchEnv {
    #[new]
    #[pyo3(signature = (task, num_envs, num_threads=None, autoreset_mode="next_step", **kwargs))]
    fn new(
        task: &str,
        num_envs: usize,
        num_threads: Option<usize>,
        autoreset_mode: &str,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let cfg = config_from(task, kwargs)?;
        let mode = AutoresetMode::parse(autoreset_mode).map_err(to_py)?;
        let batch = BatchEnv::new(
            cfg,
            num_envs,
            num_threads.unwrap_or_else(default_threads),
            mode,
        )
        .map_err(to_py)?;
        Ok(Self {
            infos: vec![StepInfo::default(); num_envs],
            metrics: vec![None; num_envs],
            batch,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    #[getter]
    fn num_threads(&self) -> usize {
        self.batch.threads()
    }

    #[setter]
    fn set_num_threads(&mut self, n: usize) -> PyResult<()> {
        self.batch.set_threads(n).map_err(to_py)
    }

    /// Resets envs (all, or where `mask` is true); `seeds` gives one seed per env.
    #[pyo3(signature = (seeds=None, mask=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Option<Vec<u64>>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let n = self.batch.len();
        let mut obs = vec![0f32; n * OBS_DIM];
        self.batch
            .reset(seeds.as_deref(), mask.as_deref(), &mut obs, &mut self.infos)
            .map_err(to_py)?;
        let d = PyDict::new(py);
        info_arrays(py, &self.infos, &d)?;
        Ok((PyArray1::from_vec(py, obs).reshape([n, OBS_DIM])?, d))
    }

    /// Steps all envs. Returns (obs, rewards, terminated, truncated, info, final_obs, was_reset);
    /// `info` holds per-step arrays and, under the `_metrics` mask, the episode metrics.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = self.batch.len();
        let shape = actions.shape();
        if shape != [n, ACT_DIM] {
            return Err(PyValueError::new_err(format!(
                "invalid actions: expected shape ({n}, 3), got {shape:?}"
            )));
        }
        let a = actions.as_slice().map_err(|_| {
            PyValueError::new_err("invalid actions: expected a C-contiguous float32 array")
        })?;
        let obs = PyArray2::<f32>::zeros(py, [n, OBS_DIM], false);
        let final_obs = PyArray2::<f32>::zeros(py, [n, OBS_DIM], false);
        let rewards = PyArray1::<f64>::zeros(py, n, false);
        let terminated = PyArray1::<bool>::zeros(py, n, false);
        let truncated = PyArray1::<bool>::zeros(py, n, false);
        let was_reset = PyArray1::<bool>::zeros(py, n, false);
        {
            // SAFETY: the arrays were created above, are contiguous and not shared yet.
            let (o, fo, r, te, tr, wr) = unsafe {
                (
                    obs.as_slice_mut()?,
                    final_obs.as_slice_mut()?,
                    rewards.as_slice_mut()?,
                    terminated.as_slice_mut()?,
                    truncated.as_slice_mut()?,
                    was_reset.as_slice_mut()?,
                )
            };
            let (batch, infos, metrics) = (&mut self.batch, &mut self.infos, &mut self.metrics);
            py.detach(|| {
                guarded(|| {
                    batch.step(
                        a,
                        BatchOut {
                            obs: o,
                            rewards: r,
                            terminated: te,
                            truncated: tr,
                            infos,
                            metrics,
                            final_obs: fo,
                            was_reset: wr,
                        },
                    )
                })
            })?;
        }
        let d = PyDict::new(py);
        info_arrays(py, &self.infos, &d)?;
        let mask: Vec<bool> = self.metrics.iter().map(|m| m.is_some()).collect();
        if mask.iter().any(|m| *m) {
            let get = |f: &dyn Fn(&EpisodeMetrics) -> f64| {
                PyArray1::from_vec(
                    py,
                    self.metrics
                        .iter()
                        .map(|m| m.as_ref().map(f).unwrap_or(0.0))
                        .collect::<Vec<f64>>(),
                )
            };
            d.set_item(
                "completed",
                PyArray1::from_vec(
                    py,
                    self.metrics
                        .iter()
                        .map(|m| m.is_some_and(|m| m.completed))
                        .collect::<Vec<bool>>(),
                ),
            )?;
            d.set_item("seam_rms_mm", get(&|m| m.seam_rms_mm))?;
            d.set_item("seam_max_mm", get(&|m| m.seam_max_mm))?;
            d.set_item("speed_rmse_mm_s", get(&|m| m.speed_rmse_mm_s))?;
            d.set_item("speed_max_err_mm_s", get(&|m| m.speed_max_err_mm_s))?;
            d.set_item("duration_s", get(&|m| m.duration_s))?;
            d.set_item("energy_j", get(&|m| m.energy_j))?;
            d.set_item("constraint_violation_m_s", get(&|m| m.constraint_violation))?;
            d.set_item("episode_return", get(&|m| m.episode_return))?;
            d.set_item(
                "termination_code",
                PyArray1::from_vec(
                    py,
                    self.metrics
                        .iter()
                        .map(|m| m.map(|m| m.outcome as i64).unwrap_or(0))
                        .collect::<Vec<i64>>(),
                ),
            )?;
            d.set_item(
                "numerical_blowup",
                PyArray1::from_vec(
                    py,
                    self.metrics
                        .iter()
                        .map(|m| {
                            m.is_some_and(|m| m.outcome == core::env::Outcome::NumericalBlowup)
                        })
                        .collect::<Vec<bool>>(),
                ),
            )?;
        }
        d.set_item("_metrics", PyArray1::from_vec(py, mask))?;
        PyTuple::new(
            py,
            [
                obs.into_any(),
                rewards.into_any(),
                terminated.into_any(),
                truncated.into_any(),
                d.into_any(),
                final_obs.into_any(),
                was_reset.into_any(),
            ],
        )
    }

    /// The true plant state of env i (for rendering and tests).
    fn env_state<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let env = self.batch.envs.get(i).ok_or_else(|| {
            PyValueError::new_err(format!(
                "invalid env index = {i}: valid range is [0, {})",
                self.batch.len()
            ))
        })?;
        Ok(PyArray1::from_slice(py, &env.state))
    }

    /// A copy of env i as a CoreEnv (for rendering).
    fn env_copy(&self, i: usize) -> PyResult<PyCoreEnv> {
        let env = self.batch.envs.get(i).ok_or_else(|| {
            PyValueError::new_err(format!(
                "invalid env index = {i}: valid range is [0, {})",
                self.batch.len()
            ))
        })?;
        Ok(PyCoreEnv { env: env.clone() })
    }

    /// Record the bead of env 0 (for rendering).
    fn set_keep_bead(&mut self, i: usize, on: bool) -> PyResult<()> {
        let n = self.batch.len();
        let env = self.batch.envs.get_mut(i).ok_or_else(|| {
            PyValueError::new_err(format!("invalid env index = {i}: valid range is [0, {n})"))
        })?;
        env.keep_bead = on;
        Ok(())
    }
}

/// The paper's (or the tuned) controller as a policy on one env's observations.
#[pyclass(name = "AnalyticPolicy", module = "latticeweld._core")]
#[derive(Clone)]
struct PyAnalyticPolicy {
    policy: AnalyticPolicy,
}

#[pymethods]
impl PyAnalyticPolicy {
    #[new]
    #[pyo3(signature = (variant, task, **kwargs))]
    fn new(variant: &str, task: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let cfg = config_from(task, kwargs)?;
        Ok(Self {
            policy: AnalyticPolicy::new(parse_variant(variant)?, &cfg).map_err(to_py)?,
        })
    }

    fn reset(&mut self) {
        self.policy.reset();
    }

    fn act<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let o = obs.as_slice().map_err(|_| {
            PyValueError::new_err("invalid observation: expected a contiguous float32 array")
        })?;
        if o.len() != OBS_DIM {
            return Err(PyValueError::new_err(format!(
                "invalid observation: expected shape ({OBS_DIM},), got ({},)",
                o.len()
            )));
        }
        Ok(PyArray1::from_slice(py, &self.policy.act(o)))
    }

    /// The last command's phase (0 straight, 1 turning) after `act`.
    #[getter]
    fn phase(&self) -> u8 {
        self.policy.controller.phase() as u8
    }
}

/// Analytic policies for N envs, evaluated in Rust across threads.
#[pyclass(name = "BatchPolicy", module = "latticeweld._core")]
struct PyBatchPolicy {
    policy: BatchPolicy,
}

#[pymethods]
impl PyBatchPolicy {
    #[new]
    #[pyo3(signature = (variant, task, num_envs, num_threads=None, **kwargs))]
    fn new(
        variant: &str,
        task: &str,
        num_envs: usize,
        num_threads: Option<usize>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let cfg = config_from(task, kwargs)?;
        Ok(Self {
            policy: BatchPolicy::new(
                parse_variant(variant)?,
                &cfg,
                num_envs,
                num_threads.unwrap_or_else(default_threads),
            )
            .map_err(to_py)?,
        })
    }

    #[pyo3(signature = (obs, episode_start=None))]
    fn predict<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
        episode_start: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.policy.policies.len();
        let o = obs.as_slice().map_err(|_| {
            PyValueError::new_err("invalid observation: expected a C-contiguous float32 array")
        })?;
        let out = PyArray2::<f32>::zeros(py, [n, ACT_DIM], false);
        {
            // SAFETY: freshly created, contiguous, unshared.
            let a = unsafe { out.as_slice_mut()? };
            let policy = &mut self.policy;
            let starts = episode_start.as_deref();
            py.detach(|| guarded(|| policy.predict(o, starts, a)))?;
        }
        Ok(out)
    }
}

/// Times the pure-Rust batch loop (no Python inside): `steps` batched steps, in seconds.
/// For benchmarks/vector_throughput.py.
#[pyfunction]
#[pyo3(signature = (task, num_envs, num_threads, steps, actions="random", seed=0, **kwargs))]
#[allow(clippy::too_many_arguments)]
fn _bench_rust_rollout(
    py: Python<'_>,
    task: &str,
    num_envs: usize,
    num_threads: usize,
    steps: usize,
    actions: &str,
    seed: u64,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    let cfg = config_from(task, kwargs)?;
    let actions = match actions {
        "random" => core::batch::BenchActions::Random,
        "paper" => core::batch::BenchActions::Paper,
        _ => {
            return Err(PyValueError::new_err(format!(
                "invalid actions = '{actions}': valid values are 'random', 'paper'"
            )))
        }
    };
    py.detach(|| {
        guarded(|| core::batch::bench_rollout(&cfg, num_envs, num_threads, steps, actions, seed))
    })
}

/// The machine's parallel ceiling on a pure arithmetic loop: (1-thread s, n-thread s).
#[pyfunction]
fn _bench_parallel_reference(py: Python<'_>, iterations: u64, num_threads: usize) -> (f64, f64) {
    py.detach(|| core::batch::bench_parallel_reference(iterations, num_threads))
}

/// Bytes of one env instance: its struct plus its heap (seam path), without the bead.
#[pyfunction]
fn _env_size_bytes(task: &str) -> PyResult<usize> {
    let env = Env::new(config_from(task, None)?).map_err(to_py)?;
    Ok(std::mem::size_of::<Env>() + env.path().points.capacity() * std::mem::size_of::<[f64; 2]>())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobotParams>()?;
    m.add_class::<PyCell>()?;
    m.add_class::<PyRobot>()?;
    m.add_class::<PyCoreEnv>()?;
    m.add_class::<PyBatchEnv>()?;
    m.add_class::<PyAnalyticPolicy>()?;
    m.add_class::<PyBatchPolicy>()?;
    m.add_function(wrap_pyfunction!(paper_simulation, m)?)?;
    m.add_function(wrap_pyfunction!(paper_claims, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_rust_rollout, m)?)?;
    m.add_function(wrap_pyfunction!(_env_size_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_parallel_reference, m)?)?;
    m.add_function(wrap_pyfunction!(_params_from_dict, m)?)?;
    m.add("OBS_NAMES", core::env::OBS_NAMES.to_vec())?;
    m.add("PAPER_COLUMNS", COLUMNS.to_vec())?;
    m.add("OBS_DIM", OBS_DIM)?;
    m.add("ACT_DIM", ACT_DIM)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
