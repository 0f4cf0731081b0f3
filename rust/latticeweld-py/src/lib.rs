//! Thin PyO3 bindings over latticeweld-core, one file per concern as in tokenizers'
//! `bindings/python/src/`: error mapping (`error`), conversions, params, robot, env,
//! batch, policy, mpc, paper, bench. The data model (tasks, options, observation channels,
//! metrics, outcomes, info keys) is exported from the core's tables, so Python spells it
//! nowhere.

mod batch;
mod bench;
mod conversions;
mod env;
mod error;
mod mpc;
mod paper;
mod params;
mod policy;
mod robot;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use core::env::metrics::{InfoShape, MetricKind};
use core::env::{
    tasks::TASKS, ACT_DIM, BASE_OBS_DIM, CHANNELS, MAX_OBS_DIM, METRICS, OPTIONS, OUTCOMES,
    STEP_INFO,
};
use latticeweld_core as core;

fn dict<'py>(py: Python<'py>, items: &[(&str, Bound<'py, PyAny>)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(*k, v)?;
    }
    Ok(d)
}

/// The core's tables as lists of dicts (or tuples), for `latticeweld.spec`.
fn add_tables(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let tasks: Vec<_> = TASKS
        .iter()
        .map(|t| {
            dict(
                py,
                &[
                    ("name", t.name.into_pyobject(py)?.into_any()),
                    ("id", t.id.into_pyobject(py)?.into_any()),
                    ("kind", t.kind.name().into_pyobject(py)?.into_any()),
                    (
                        "max_episode_steps",
                        t.max_episode_steps.into_pyobject(py)?.into_any(),
                    ),
                    ("obs_dim", t.obs_dim.into_pyobject(py)?.into_any()),
                    (
                        "turning_point",
                        pyo3::types::PyBool::new(py, t.kind.has_turning_point())
                            .to_owned()
                            .into_any(),
                    ),
                    ("summary", t.summary.into_pyobject(py)?.into_any()),
                ],
            )
        })
        .collect::<PyResult<_>>()?;
    m.add("TASKS", tasks)?;
    let channels: Vec<(&str, &str, &str, &str, f32, f32)> = CHANNELS
        .iter()
        .map(|c| (c.name, c.meaning, c.unit, c.scale_doc, c.low, c.high))
        .collect();
    m.add("OBS_CHANNELS", channels)?;
    let kind = |k: MetricKind| match k {
        MetricKind::Bool => "bool",
        MetricKind::Int => "int",
        MetricKind::Float => "float",
    };
    let metrics: Vec<(&str, &str, &str, &str)> = METRICS
        .iter()
        .map(|s| (s.name, s.unit, kind(s.kind), s.doc))
        .collect();
    m.add("METRICS", metrics)?;
    let outcomes: Vec<(&str, &str)> = OUTCOMES.iter().map(|o| (o.1, o.2)).collect();
    m.add("OUTCOMES", outcomes)?;
    // The Python type of each entry of a single env's info, as the conversion builds it.
    let info_type = |s: InfoShape| match s {
        InfoShape::Float => "float",
        InfoShape::Int => "int",
        InfoShape::Point => "tuple[float, float]",
        InfoShape::Float3 => "npt.NDArray[np.float64]",
        InfoShape::Action3 => "npt.NDArray[np.float32]",
    };
    let step_info: Vec<(&str, &str, &str, &str)> = STEP_INFO
        .iter()
        .map(|f| (f.name, f.unit, f.doc, info_type(f.shape)))
        .collect();
    m.add("STEP_INFO", step_info)?;
    let options: Vec<(&str, &str, String, &str, bool, bool)> = OPTIONS
        .iter()
        .map(|o| {
            (
                o.name,
                o.unit,
                o.valid.to_string(),
                o.doc,
                o.drawable,
                o.fixed,
            )
        })
        .collect();
    m.add("OPTIONS", options)?;
    m.add("NOISE_CHANNELS", core::sensors::SensorNoise::NAMES.to_vec())?;
    // The closed sets of names the core parses.
    m.add("VARIANTS", core::control::Variant::NAMES.to_vec())?;
    m.add(
        "TURN_DERIVATIVES",
        core::control::TurnDerivative::NAMES.to_vec(),
    )?;
    m.add(
        "AUTORESET_MODES",
        core::batch::AutoresetMode::NAMES.to_vec(),
    )?;
    m.add("PAPER_SCENARIOS", core::paper::Scenario::NAMES.to_vec())?;
    m.add("BENCH_ACTIONS", core::bench::BenchActions::NAMES.to_vec())?;
    let sections: Vec<(&str, &str, &str)> = core::env::metrics::SECTION_METRICS
        .iter()
        .map(|(n, u, d, _)| (*n, *u, *d))
        .collect();
    m.add("SECTION_METRICS", sections)?;
    m.add("MPC_SETTINGS", mpc::settings_table())?;
    m.add("WELD_TOLERANCES", core::env::weld::TOLERANCES.to_vec())?;
    m.add("BASE_OBS_DIM", BASE_OBS_DIM)?;
    m.add("MAX_OBS_DIM", MAX_OBS_DIM)?;
    m.add("ACT_DIM", ACT_DIM)?;
    m.add(
        "VERTEX_STEPS_BOUND",
        core::mpc::predictor::VERTEX_STEPS_BOUND,
    )?;
    Ok(())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<params::PyRobotParams>()?;
    m.add_class::<params::PyCell>()?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<env::PyCoreEnv>()?;
    m.add_class::<env::PyEnvSpec>()?;
    m.add_class::<batch::PyBatchEnv>()?;
    m.add_class::<policy::PyAnalyticPolicy>()?;
    m.add_class::<policy::PyBatchPolicy>()?;
    m.add_class::<mpc::PyMpcPolicy>()?;
    m.add_class::<mpc::PyObservationPredictor>()?;
    m.add_function(wrap_pyfunction!(mpc::acceptable_weld, m)?)?;
    m.add_function(wrap_pyfunction!(mpc::apex_bound_mm, m)?)?;
    m.add_function(wrap_pyfunction!(mpc::weld_speed_channel, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_simulation, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_claims, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_bench_rust_rollout, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_bench_physics_only, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_env_size_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_bench_parallel_reference, m)?)?;
    m.add_function(wrap_pyfunction!(params::_params_from_dict, m)?)?;
    m.add("PAPER_COLUMNS", core::paper::COLUMNS.to_vec())?;
    add_tables(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
