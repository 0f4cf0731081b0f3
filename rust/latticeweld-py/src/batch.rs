//! `BatchEnv`: N envs stepped in one call across threads, writing into numpy arrays.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};

use core::batch::{AutoresetMode, BatchEnv, BatchOut};
use core::env::{EpisodeMetrics, Outcome, StepInfo, ACT_DIM};
use latticeweld_core as core;

use crate::conversions::{
    batch_args, config_from, config_pairs, f32_matrix, index_arg, info_arrays, metric_arrays,
    section_dicts,
};
use crate::env::{PyCoreEnv, PyEnvSpec};
use crate::error::{exclusive, guarded, shared, IntoPy};

#[pyclass(name = "BatchEnv", module = "latticeweld._core")]
pub struct PyBatchEnv {
    batch: BatchEnv,
    infos: Vec<StepInfo>,
    metrics: Vec<Option<EpisodeMetrics>>,
}

impl PyBatchEnv {
    pub fn envs(&self) -> &[core::env::Env] {
        &self.batch.envs
    }

    fn env(&self, i: &Bound<'_, PyAny>) -> PyResult<&core::env::Env> {
        let i = index_arg("env index", i, 0, self.batch.len() as u64 - 1)?;
        Ok(&self.batch.envs[i as usize])
    }
}

#[pymethods]
impl PyBatchEnv {
    #[new]
    #[pyo3(signature = (task, num_envs, num_threads=None, autoreset_mode="next_step", **kwargs))]
    fn new(
        task: &str,
        num_envs: &Bound<'_, PyAny>,
        num_threads: Option<&Bound<'_, PyAny>>,
        autoreset_mode: &str,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (num_envs, threads) = batch_args(num_envs, num_threads)?;
        let cfg = config_from(task, kwargs)?;
        let mode = AutoresetMode::parse(autoreset_mode).py()?;
        let batch = BatchEnv::new(cfg, num_envs, threads, mode).py()?;
        Ok(Self {
            infos: vec![StepInfo::default(); num_envs],
            metrics: vec![None; num_envs],
            batch,
        })
    }

    #[getter]
    fn env_spec(&self) -> PyEnvSpec {
        PyEnvSpec::of(self.batch.config())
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
    fn set_num_threads(slf: &Bound<'_, Self>, n: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = index_arg("num_threads", n, 1, 256)? as usize;
        exclusive(slf, "BatchEnv")?.batch.set_threads(n).py()
    }

    /// Changes options of the envs where `mask` is true (all when None) from their next
    /// reset on; ValueError, changing nothing, for an option fixed at construction.
    #[pyo3(signature = (mask=None, **kwargs))]
    fn set_options(
        slf: &Bound<'_, Self>,
        mask: Option<Vec<bool>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let pairs = config_pairs(kwargs)?;
        let mut this = exclusive(slf, "BatchEnv")?;
        guarded(|| this.batch.set_options(&pairs, mask.as_deref()))
    }

    /// Resets envs (all, or where `mask` is true); `seeds` gives one seed per env.
    #[pyo3(signature = (seeds=None, mask=None))]
    fn reset<'py>(
        slf: &Bound<'py, Self>,
        seeds: Option<Vec<u64>>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let py = slf.py();
        let mut this = exclusive(slf, "BatchEnv")?;
        let this = &mut *this;
        let (n, d) = (this.batch.len(), this.batch.obs_dim());
        let mut obs = vec![0f32; n * d];
        let (batch, infos) = (&mut this.batch, &mut this.infos);
        py.detach(|| guarded(|| batch.reset(seeds.as_deref(), mask.as_deref(), &mut obs, infos)))?;
        let info = PyDict::new(py);
        info_arrays(py, &this.infos, &info)?;
        Ok((PyArray1::from_vec(py, obs).reshape([n, d])?, info))
    }

    /// Steps all envs. Returns (obs, rewards, terminated, truncated, info, final_obs, was_reset);
    /// `info` holds per-step arrays and, under the `_metrics` mask, the episode metrics.
    /// On an input error nothing is stepped.
    fn step<'py>(
        slf: &Bound<'py, Self>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let mut this = exclusive(slf, "BatchEnv")?;
        let this = &mut *this;
        let (n, d) = (this.batch.len(), this.batch.obs_dim());
        let a = f32_matrix("actions", &actions, n, ACT_DIM)?;
        let obs = PyArray2::<f32>::zeros(py, [n, d], false);
        let final_obs = PyArray2::<f32>::zeros(py, [n, d], false);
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
            let (batch, infos, metrics) = (&mut this.batch, &mut this.infos, &mut this.metrics);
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
        let info = PyDict::new(py);
        info_arrays(py, &this.infos, &info)?;
        let mask: Vec<bool> = this.metrics.iter().map(|m| m.is_some()).collect();
        if mask.iter().any(|m| *m) {
            metric_arrays(py, &this.metrics, &info)?;
            let blowup: Vec<bool> = this
                .metrics
                .iter()
                .map(|m| m.is_some_and(|m| m.outcome == Outcome::NumericalBlowup))
                .collect();
            info.set_item("numerical_blowup", PyArray1::from_vec(py, blowup))?;
        }
        info.set_item("_metrics", PyArray1::from_vec(py, mask))?;
        PyTuple::new(
            py,
            [
                obs.into_any(),
                rewards.into_any(),
                terminated.into_any(),
                truncated.into_any(),
                info.into_any(),
                final_obs.into_any(),
                was_reset.into_any(),
            ],
        )
    }

    /// The true plant state of env i (for rendering and tests).
    fn env_state<'py>(
        &self,
        py: Python<'py>,
        i: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, &self.env(i)?.state))
    }

    /// A copy of env i as a CoreEnv (for rendering).
    /// Per-section metrics of env `i`'s current (or just finished) episode.
    fn section_metrics<'py>(
        &self,
        py: Python<'py>,
        i: &Bound<'py, PyAny>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        section_dicts(py, &self.env(i)?.section_metrics())
    }

    fn env_copy(slf: &Bound<'_, Self>, i: &Bound<'_, PyAny>) -> PyResult<PyCoreEnv> {
        Ok(PyCoreEnv {
            env: shared(slf, "BatchEnv")?.env(i)?.clone(),
        })
    }

    /// Record the bead of env i (for rendering).
    fn set_keep_bead(&mut self, i: &Bound<'_, PyAny>, on: bool) -> PyResult<()> {
        let i = index_arg("env index", i, 0, self.batch.len() as u64 - 1)? as usize;
        self.batch.envs[i].keep_bead = on;
        Ok(())
    }

    /// Snapshots of every env (for pickling the vector env).
    fn snapshots<'py>(slf: &Bound<'py, Self>) -> PyResult<Vec<Bound<'py, PyBytes>>> {
        let this = shared(slf, "BatchEnv")?;
        Ok(this
            .batch
            .envs
            .iter()
            .map(|e| PyBytes::new(slf.py(), &e.snapshot()))
            .collect())
    }

    /// Restores snapshots of every env; on error nothing changes.
    fn restore(slf: &Bound<'_, Self>, snapshots: Vec<Bound<'_, PyBytes>>) -> PyResult<()> {
        let mut this = exclusive(slf, "BatchEnv")?;
        let n = this.batch.len();
        if snapshots.len() != n {
            return Err(core::Error::shape(
                "snapshots",
                format!("{n} snapshots"),
                format!("{}", snapshots.len()),
            ))
            .py();
        }
        let mut envs = this.batch.envs.clone();
        for (e, s) in envs.iter_mut().zip(&snapshots) {
            e.restore(s.as_bytes()).py()?;
        }
        this.batch.envs = envs;
        Ok(())
    }
}
