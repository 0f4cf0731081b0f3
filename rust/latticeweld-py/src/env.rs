//! `CoreEnv`: one env instance; the Gymnasium classes in `latticeweld.envs` wrap it.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyTuple};

use core::env::observation::obs_bounds;
use core::env::{check_action, Env, Outcome, ACT_DIM};
use latticeweld_core as core;

use crate::conversions::{
    config_from, config_pairs, f32_slice, info_dict, metrics_dict, section_dicts,
};
use crate::error::{exclusive, guarded, shared, IntoPy};
use crate::params::PyRobotParams;

#[pyclass(name = "CoreEnv", module = "latticeweld._core")]
#[derive(Clone)]
pub struct PyCoreEnv {
    pub env: Env,
}

/// What every env shell needs to build its spaces, read from the config (no probe env).
#[pyclass(name = "EnvSpec", module = "latticeweld._core", frozen)]
pub struct PyEnvSpec {
    config: core::env::EnvConfig,
}

impl PyEnvSpec {
    pub fn of(config: &core::env::EnvConfig) -> Self {
        Self {
            config: config.clone(),
        }
    }
}

#[pymethods]
impl PyEnvSpec {
    #[getter]
    fn obs_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_vec(py, obs_bounds(&self.config).0)
    }
    #[getter]
    fn obs_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_vec(py, obs_bounds(&self.config).1)
    }
    #[getter]
    fn obs_dim(&self) -> usize {
        self.config.obs_dim()
    }
    /// Observation = measurement / scale, per channel (SI units).
    #[getter]
    fn obs_scale<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = &self.config;
        PyArray1::from_vec(
            py,
            core::env::CHANNELS[..c.obs_dim()]
                .iter()
                .map(|ch| (ch.scale)(c))
                .collect(),
        )
    }
    /// Control period, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.config.control_dt
    }
    /// Time one step covers, s: the action period, or the control period when it is 0.
    #[getter]
    fn step_dt(&self) -> f64 {
        self.config.control_dt * self.config.control_steps_per_action() as f64
    }
    #[getter]
    fn max_episode_steps(&self) -> u32 {
        self.config.max_episode_steps
    }
    /// The task's core name, e.g. "corner_turn_v2".
    #[getter]
    fn task(&self) -> &'static str {
        self.config.task.name
    }
    /// The task's Gymnasium id.
    #[getter]
    fn env_id(&self) -> &'static str {
        self.config.task.id
    }
    /// Name and value of every option (name-valued options as their names).
    fn options<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for o in &core::env::OPTIONS {
            let v = (o.get)(&self.config);
            match o.valid {
                core::env::config::Valid::Name(names) => d.set_item(o.name, names[v as usize])?,
                _ => d.set_item(o.name, v)?,
            }
        }
        for (name, r) in &self.config.draws {
            d.set_item(format!("{name}_range"), (r.low, r.high))?;
        }
        Ok(d)
    }
}

#[pymethods]
impl PyCoreEnv {
    #[new]
    #[pyo3(signature = (task, **kwargs))]
    fn new(task: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self {
            env: core::make_env(config_from(task, kwargs)?).py()?,
        })
    }

    #[getter]
    fn env_spec(&self) -> PyEnvSpec {
        PyEnvSpec::of(&self.env.config)
    }

    /// Changes options from the next reset on; only options that may change between
    /// episodes (ValueError, changing nothing, otherwise).
    #[pyo3(signature = (**kwargs))]
    fn set_options(slf: &Bound<'_, Self>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let pairs = config_pairs(kwargs)?;
        let mut this = exclusive(slf, "CoreEnv")?;
        guarded(|| this.env.set_options(&pairs))
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        slf: &Bound<'py, Self>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let py = slf.py();
        let mut this = exclusive(slf, "CoreEnv")?;
        let env = &mut this.env;
        let (obs, info) = py.detach(|| guarded(|| env.reset(seed)))?;
        Ok((
            PyArray1::from_slice(py, &obs[..this.env.obs_dim()]),
            info_dict(py, &info)?,
        ))
    }

    /// Returns (obs, reward, terminated, truncated, info). Invalid actions raise ValueError
    /// and leave the env unchanged.
    fn step<'py>(
        slf: &Bound<'py, Self>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let mut this = exclusive(slf, "CoreEnv")?;
        let a = f32_slice("action", &action)?;
        check_action(a).py()?;
        let a: [f32; ACT_DIM] = [a[0], a[1], a[2]];
        let env = &mut this.env;
        let r = py.detach(|| guarded(|| env.step(&a)))?;
        let info = info_dict(py, &r.info)?;
        if let Some(m) = &r.metrics {
            info.set_item("episode_metrics", metrics_dict(py, m)?)?;
            if this.env.config.task.kind.is_cell() {
                info.set_item(
                    "section_metrics",
                    section_dicts(py, &this.env.section_metrics())?,
                )?;
            }
            info.set_item("termination_reason", m.outcome.name())?;
            info.set_item("termination_code", m.outcome.code())?;
            info.set_item("numerical_blowup", m.outcome == Outcome::NumericalBlowup)?;
        }
        let obs = PyArray1::from_slice(py, &r.obs[..this.env.obs_dim()]);
        PyTuple::new(
            py,
            [
                obs.into_any(),
                r.reward.into_pyobject(py)?.into_any(),
                PyBool::new(py, r.terminated).to_owned().into_any(),
                PyBool::new(py, r.truncated).to_owned().into_any(),
                info.into_any(),
            ],
        )
    }

    /// The true plant state (for rendering and tests; not an observation).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.env.state)
    }

    /// Metrics of every section of the seam (straight runs and corners, in welding order)
    /// of the current (or just finished) episode.
    fn section_metrics<'py>(slf: &Bound<'py, Self>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        section_dicts(slf.py(), &shared(slf, "CoreEnv")?.env.section_metrics())
    }

    /// Metrics of the current (or just finished) episode.
    fn episode_metrics<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(slf.py(), &shared(slf, "CoreEnv")?.env.episode_metrics())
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
            .points()
            .iter()
            .map(|p| (p[0], p[1]))
            .collect()
    }

    /// The turning point (x, y) of corner tasks, m; None otherwise.
    #[getter]
    fn turning_point(&self) -> Option<(f64, f64)> {
        self.env.layout().turning_point.map(|p| (p[0], p[1]))
    }

    /// The plant's parameters this episode (differ from nominal under mismatch).
    #[getter]
    fn params(&self) -> PyRobotParams {
        PyRobotParams {
            inner: self.env.plant().params.clone(),
        }
    }

    /// Record the bead (tip positions while welding) for rendering.
    #[setter]
    fn set_keep_bead(&mut self, on: bool) {
        self.env.keep_bead = on;
    }

    /// The bead laid so far: one row (tip x, tip y, seam error) per welding substep, m.
    #[getter]
    fn bead<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self.env.bead.iter().flat_map(|p| *p).collect();
        PyArray1::from_vec(py, flat).reshape([self.env.bead.len(), 3])
    }

    /// The env's exact state as bytes (for pickling); `restore` takes it back.
    fn snapshot<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = shared(slf, "CoreEnv")?.env.snapshot();
        Ok(PyBytes::new(slf.py(), &bytes))
    }

    /// Restores a snapshot of an env with the same config; on error nothing changes.
    fn restore(slf: &Bound<'_, Self>, snapshot: &[u8]) -> PyResult<()> {
        exclusive(slf, "CoreEnv")?.env.restore(snapshot).py()
    }

    fn __copy__(slf: &Bound<'_, Self>) -> PyResult<Self> {
        Ok(shared(slf, "CoreEnv")?.clone())
    }

    fn __deepcopy__(slf: &Bound<'_, Self>, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(shared(slf, "CoreEnv")?.clone())
    }
}
