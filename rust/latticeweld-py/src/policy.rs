//! The analytic controllers as policies: one env's observations, or a batch.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use core::control::Variant;
use core::env::ACT_DIM;
use core::policy::{AnalyticPolicy, BatchPolicy};
use latticeweld_core as core;

use crate::conversions::{batch_args, config_from, f32_slice};
use crate::error::{guarded, IntoPy};

#[pyclass(name = "AnalyticPolicy", module = "latticeweld._core")]
#[derive(Clone)]
pub struct PyAnalyticPolicy {
    policy: AnalyticPolicy,
    obs_dim: usize,
}

#[pymethods]
impl PyAnalyticPolicy {
    #[new]
    #[pyo3(signature = (variant, task, **kwargs))]
    fn new(variant: &str, task: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let cfg = config_from(task, kwargs)?;
        Ok(Self {
            policy: AnalyticPolicy::new(Variant::parse(variant).py()?, &cfg).py()?,
            obs_dim: cfg.obs_dim(),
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
        let o = f32_slice("observation", &obs)?;
        let d = self.obs_dim;
        core::error::check_len("observation", o.len(), d, &format!("shape ({d},)")).py()?;
        core::policy::check_finite_obs(o).py()?;
        Ok(PyArray1::from_slice(py, &self.policy.act(o)))
    }

    /// The controller's phase after the last `act` (0 straight, 1 turning).
    #[getter]
    fn phase(&self) -> u8 {
        self.policy.controller.phase() as u8
    }
}

#[pyclass(name = "BatchPolicy", module = "latticeweld._core")]
pub struct PyBatchPolicy {
    policy: BatchPolicy,
}

#[pymethods]
impl PyBatchPolicy {
    #[new]
    #[pyo3(signature = (variant, task, num_envs, num_threads=None, **kwargs))]
    fn new(
        variant: &str,
        task: &str,
        num_envs: &Bound<'_, PyAny>,
        num_threads: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (num_envs, threads) = batch_args(num_envs, num_threads)?;
        let cfg = config_from(task, kwargs)?;
        Ok(Self {
            policy: BatchPolicy::new(Variant::parse(variant).py()?, &cfg, num_envs, threads)
                .py()?,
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
        let o = crate::conversions::f32_matrix("observation", &obs, n, self.policy.obs_dim())?;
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
