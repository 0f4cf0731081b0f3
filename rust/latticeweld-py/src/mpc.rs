//! `MpcPolicy`: the core's nonlinear MPC for a batch of envs, its settings table, its
//! observer as an `ObservationPredictor`, and the acceptable-weld tolerances and rule.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use core::env::weld::{self, WeldTolerance};
use core::env::ACT_DIM;
use core::mpc::predictor::BatchPredictor;
use core::mpc::ObservationPredictor;
use core::mpc::{BatchMpc, MpcSettings, MpcVariant, MPC_SETTINGS, RATE_FILTER_GAIN};
use latticeweld_core as core;

use crate::batch::PyBatchEnv;
use crate::conversions::{batch_args, config_from};
use crate::env::PyCoreEnv;
use crate::error::{guarded, IntoPy};

#[pyclass(name = "MpcPolicy", module = "latticeweld._core")]
pub struct PyMpcPolicy {
    policy: BatchMpc,
}

/// MPC settings from a dict of name → number; unknown names and bad values name themselves.
fn settings_from(settings: Option<&Bound<'_, PyDict>>) -> PyResult<MpcSettings> {
    let mut pairs = Vec::new();
    if let Some(d) = settings {
        for (k, v) in d.iter() {
            let name: String = k.extract()?;
            let value: f64 = v
                .extract()
                .map_err(|_| core::Error::invalid(&name, v.to_string(), "a number"))
                .py()?;
            pairs.push((name, value));
        }
    }
    MpcSettings::from_pairs(&pairs).py()
}

#[pymethods]
impl PyMpcPolicy {
    #[new]
    #[pyo3(signature = (variant, task, num_envs, num_threads=None, settings=None, **kwargs))]
    fn new(
        variant: &str,
        task: &str,
        num_envs: &Bound<'_, PyAny>,
        num_threads: Option<&Bound<'_, PyAny>>,
        settings: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (num_envs, threads) = batch_args(num_envs, num_threads)?;
        let cfg = config_from(task, kwargs)?;
        let variant = MpcVariant::parse(variant).py()?;
        let settings = settings_from(settings)?;
        Ok(Self {
            policy: BatchMpc::new(variant, settings, &cfg, num_envs, threads).py()?,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.policy.policies.len()
    }

    /// Every setting's value in effect.
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let s = &self.policy.policies[0].settings;
        for spec in &MPC_SETTINGS {
            d.set_item(spec.name, (spec.get)(s))?;
        }
        Ok(d)
    }

    /// Actions for a batch of observations (variant "mpc"); with `active`, only the envs it
    /// marks act (the others get 0 and keep their state).
    #[pyo3(signature = (obs, episode_start=None, active=None))]
    fn predict<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
        episode_start: Option<Vec<bool>>,
        active: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.policy.policies.len();
        let o = crate::conversions::f32_matrix("observation", &obs, n, self.policy.obs_dim())?;
        let out = PyArray2::<f32>::zeros(py, [n, ACT_DIM], false);
        {
            // SAFETY: freshly created, contiguous, unshared.
            let a = unsafe { out.as_slice_mut()? };
            let policy = &mut self.policy;
            let starts = episode_start.as_deref();
            let active = active.as_deref();
            py.detach(|| guarded(|| policy.predict(o, starts, active, a)))?;
        }
        Ok(out)
    }

    /// Actions from the true states of a `BatchEnv` or a `CoreEnv` (variant "mpc_oracle").
    #[pyo3(signature = (env, episode_start=None))]
    fn predict_true<'py>(
        &mut self,
        py: Python<'py>,
        env: &Bound<'py, PyAny>,
        episode_start: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.policy.policies.len();
        let out = PyArray2::<f32>::zeros(py, [n, ACT_DIM], false);
        // SAFETY: freshly created, contiguous, unshared.
        let a = unsafe { out.as_slice_mut()? };
        let policy = &mut self.policy;
        let starts = episode_start.as_deref();
        if let Ok(batch) = env.cast::<PyBatchEnv>() {
            let b = batch.borrow();
            let envs = b.envs();
            py.detach(|| guarded(|| policy.predict_true(envs, starts, a)))?;
        } else if let Ok(single) = env.cast::<PyCoreEnv>() {
            let e = single.borrow();
            let envs = std::slice::from_ref(&e.env);
            py.detach(|| guarded(|| policy.predict_true(envs, starts, a)))?;
        } else {
            return Err(core::Error::invalid(
                "env",
                env.get_type().name()?,
                "a latticeweld._core BatchEnv or CoreEnv",
            ))
            .py();
        }
        Ok(out)
    }

    /// Records the computed-torque actions actually applied to the last observations,
    /// shape (N, 3) (variant "mpc"): when another controller acted, the observer follows it.
    fn record_applied(&mut self, actions: PyReadonlyArray2<'_, f32>) -> PyResult<()> {
        let n = self.policy.policies.len();
        let a = crate::conversions::f32_matrix("actions", &actions, n, ACT_DIM)?;
        guarded(|| self.policy.record_applied(a))
    }

    /// Per env: solves, fallbacks, unconverged solves and iterations since the policy was
    /// made (arrays of N), and the wall time of every solve of every env (µs).
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let per = |f: fn(&core::mpc::MpcStats) -> u64| -> Vec<u64> {
            self.policy.policies.iter().map(|p| f(&p.stats)).collect()
        };
        let d = PyDict::new(py);
        d.set_item("solves", PyArray1::from_vec(py, per(|s| s.solves)))?;
        d.set_item("fallbacks", PyArray1::from_vec(py, per(|s| s.fallbacks)))?;
        d.set_item(
            "unconverged",
            PyArray1::from_vec(py, per(|s| s.unconverged)),
        )?;
        d.set_item("iterations", PyArray1::from_vec(py, per(|s| s.iterations)))?;
        d.set_item(
            "solve_us",
            PyArray1::from_vec(py, self.policy.stats().solve_us),
        )?;
        Ok(d)
    }
}

/// The MPC's observer for a batch of envs, as observations predicted to now (the wheel
/// speeds filtered, the measurement delay predicted over): what a policy that acts on
/// observations reads in place of the raw ones.
#[pyclass(name = "ObservationPredictor", module = "latticeweld._core")]
pub struct PyObservationPredictor {
    predictor: BatchPredictor,
}

impl PyObservationPredictor {
    /// `step` run on the batch's observations (checked to shape (N, obs_dim)) into a fresh
    /// (N, out_dim) array, outside the GIL.
    fn predicted<'py>(
        &mut self,
        py: Python<'py>,
        obs: &PyReadonlyArray2<'py, f32>,
        step: impl FnOnce(&mut BatchPredictor, &[f32], &mut [f32]) -> core::error::Result<()> + Send,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (n, d) = (self.predictor.predictors.len(), self.predictor.obs_dim());
        let o = crate::conversions::f32_matrix("observation", obs, n, d)?;
        let out = PyArray2::<f32>::zeros(py, [n, self.predictor.out_dim()], false);
        {
            // SAFETY: freshly created, contiguous, unshared.
            let a = unsafe { out.as_slice_mut()? };
            let predictor = &mut self.predictor;
            py.detach(|| guarded(|| step(predictor, o, a)))?;
        }
        Ok(out)
    }
}

#[pymethods]
impl PyObservationPredictor {
    #[new]
    /// `rate_gain`: the wheel-speed filter's gain per control step (default: the MPC's);
    /// `estimated_pose`: the pose sensors' channels from the observer's pose estimate;
    /// `vertex_steps`: one more column, the control steps at v_ref the estimated tip is short
    /// of the corner's vertex.
    #[pyo3(signature = (task, num_envs, rate_gain=None, estimated_pose=false, vertex_steps=false, **kwargs))]
    fn new(
        task: &str,
        num_envs: &Bound<'_, PyAny>,
        rate_gain: Option<f64>,
        estimated_pose: bool,
        vertex_steps: bool,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (num_envs, _) = batch_args(num_envs, None)?;
        let cfg = config_from(task, kwargs)?;
        let rate_gain = rate_gain.unwrap_or(RATE_FILTER_GAIN);
        let one = ObservationPredictor::new(&cfg, rate_gain)
            .py()?
            .with_estimated_pose(estimated_pose)
            .with_vertex_steps(vertex_steps);
        Ok(Self {
            predictor: BatchPredictor::new(one, num_envs).py()?,
        })
    }

    /// The prediction's columns: the observation's, then the features asked for.
    #[getter]
    fn out_dim(&self) -> usize {
        self.predictor.out_dim()
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.predictor.predictors.len()
    }

    /// The observations predicted to now, then the features asked for, shape (N, out_dim);
    /// an env flagged in `episode_start` starts afresh.
    #[pyo3(signature = (obs, episode_start=None))]
    fn predict<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
        episode_start: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let starts = episode_start.as_deref();
        self.predicted(py, &obs, |p, o, a| p.predict(o, starts, a))
    }

    /// A new episode's first observation for each env flagged in `rows` (shape (N,)): its
    /// predictor starts afresh on it; the other envs are untouched and their rows returned
    /// as given (then their features as last predicted). For a vector env that resets inside its step: the old episodes' last
    /// observations go through `predict`, the new episodes' first through this.
    fn restart<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f32>,
        rows: Vec<bool>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        self.predicted(py, &obs, |p, o, a| p.restart(o, &rows, a))
    }

    /// Records the computed-torque actions applied to the last observations, shape (N, 3).
    fn record(&mut self, actions: PyReadonlyArray2<'_, f32>) -> PyResult<()> {
        let n = self.predictor.predictors.len();
        let a = crate::conversions::f32_matrix("actions", &actions, n, ACT_DIM)?;
        guarded(|| self.predictor.record(a))
    }

    fn reset(&mut self) {
        self.predictor.reset();
    }
}

/// (name, default, valid range, meaning) of every MPC setting.
pub fn settings_table() -> Vec<(&'static str, f64, String, &'static str)> {
    let d = MpcSettings::default();
    MPC_SETTINGS
        .iter()
        .map(|s| {
            (
                s.name,
                (s.get)(&d),
                format!("{} {}", s.valid, s.unit),
                s.doc,
            )
        })
        .collect()
}

/// Whether an episode is an acceptable weld under the given tolerances (defaults: the
/// core's `WELD_TOLERANCES`).
#[pyfunction]
#[pyo3(signature = (completed, seam_max_settled_mm, speed_max_err_settled_mm_s, v_ref, seam_mm=None, speed_band=None))]
pub fn acceptable_weld(
    completed: bool,
    seam_max_settled_mm: f64,
    speed_max_err_settled_mm_s: f64,
    v_ref: f64,
    seam_mm: Option<f64>,
    speed_band: Option<f64>,
) -> PyResult<bool> {
    let d = weld::DEFAULT_TOLERANCE;
    let tol = WeldTolerance::new(
        seam_mm.unwrap_or(d.seam_mm),
        speed_band.unwrap_or(d.speed_band),
    )
    .py()?;
    if !(v_ref.is_finite() && v_ref > 0.0) {
        return Err(core::Error::invalid("v_ref", v_ref, "(0, inf) m/s")).py();
    }
    Ok(weld::acceptable(
        completed,
        seam_max_settled_mm,
        speed_max_err_settled_mm_s,
        v_ref,
        &tol,
    ))
}

/// The apex lower bound v_ref² / (8 a_max) of a task's config (its v_ref, slider limit and
/// nominal parameters, overridable by keyword), mm.
#[pyfunction]
#[pyo3(signature = (task, **kwargs))]
pub fn apex_bound_mm(task: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<f64> {
    let c = config_from(task, kwargs)?;
    Ok(weld::apex_bound(&c.nominal, c.tau_slider_max, c.v_ref) * 1e3)
}

/// The weld-speed channel (eq 20) recomputed from each row's own heading, wheel-speed and
/// slider channels, for a task's config (overridable by keyword).
#[pyfunction]
#[pyo3(signature = (task, obs, **kwargs))]
pub fn weld_speed_channel<'py>(
    py: Python<'py>,
    task: &str,
    obs: PyReadonlyArray2<'py, f32>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray1<f32>>> {
    let c = config_from(task, kwargs)?;
    let dim = c.obs_dim();
    let rows = obs.shape()[0];
    let o = crate::conversions::f32_matrix("obs", &obs, rows, dim)?;
    let out: Vec<f32> = o
        .chunks_exact(dim)
        .map(|row| core::env::observation::weld_speed_channel(&c, row))
        .collect();
    Ok(PyArray1::from_vec(py, out))
}
