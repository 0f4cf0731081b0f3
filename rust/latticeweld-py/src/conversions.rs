//! Python values to core inputs, and core outputs (step info, metrics) to dicts and arrays,
//! all driven by the core's tables (`STEP_INFO`, `METRICS`).

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use core::env::metrics::MetricKind;
use core::env::{tasks, ConfigValue, EnvConfig, EpisodeMetrics, StepInfo, METRICS};
use core::Error;
use latticeweld_core as core;

use crate::error::IntoPy;

/// Keyword arguments to config pairs: nested dicts become `prefix.key`, a (low, high)
/// pair a range.
pub fn config_pairs(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, ConfigValue)>> {
    let mut out = Vec::new();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            if let Ok(d) = v.cast::<PyDict>() {
                for (k2, v2) in d.iter() {
                    let name = format!("{key}.{}", k2.extract::<String>()?);
                    out.push((name.clone(), config_value(&name, &v2)?));
                }
            } else {
                out.push((key.clone(), config_value(&key, &v)?));
            }
        }
    }
    Ok(out)
}

/// A Python value as an error message shows it: its repr and, where the type is the
/// problem, its type.
pub fn shown(v: &Bound<'_, PyAny>) -> String {
    let repr = v
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    let ty = v
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    format!("{repr} ({ty})")
}

fn config_value(name: &str, v: &Bound<'_, PyAny>) -> PyResult<ConfigValue> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(ConfigValue::Str(s));
    }
    // numpy arrays and scalars as the Python values they hold.
    let v = &match v.hasattr("tolist")? && !v.is_instance_of::<PyList>() {
        true => v.call_method0("tolist")?,
        false => v.clone(),
    };
    if v.is_instance_of::<PyTuple>() || v.is_instance_of::<PyList>() {
        let pair: Vec<f64> = v
            .extract()
            .map_err(|_| Error::invalid(name, shown(v), "a (low, high) pair of numbers"))
            .py()?;
        return match pair[..] {
            [lo, hi] => Ok(ConfigValue::Range(lo, hi)),
            _ => Err(Error::invalid(
                name,
                shown(v),
                "a (low, high) pair of numbers",
            ))
            .py(),
        };
    }
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(Error::invalid(
            name,
            shown(v),
            "a number (not a bool), a string or a (low, high) pair",
        ))
        .py();
    }
    v.extract::<f64>()
        .map(ConfigValue::Num)
        .map_err(|_| Error::invalid(name, shown(v), "a number, a string or a (low, high) pair"))
        .py()
}

/// A validated config of a task from keyword arguments.
pub fn config_from(task: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<EnvConfig> {
    let task = tasks::by_name(task).py()?;
    EnvConfig::from_pairs(task, &config_pairs(kwargs)?).py()
}

/// A contiguous float32 vector input, or a ValueError naming it.
pub fn f32_slice<'a>(name: &str, a: &'a PyReadonlyArray1<'_, f32>) -> PyResult<&'a [f32]> {
    a.as_slice()
        .map_err(|_| Error::invalid(name, "a non-contiguous array", "a contiguous float32 array"))
        .py()
}

/// A C-contiguous float32 (rows, cols) input, or a ValueError naming it.
pub fn f32_matrix<'a>(
    name: &str,
    a: &'a PyReadonlyArray2<'_, f32>,
    rows: usize,
    cols: usize,
) -> PyResult<&'a [f32]> {
    let shape = a.shape();
    if shape != [rows, cols] {
        return Err(Error::shape(
            name,
            format!("shape ({rows}, {cols})"),
            format!("shape {shape:?}"),
        ))
        .py();
    }
    a.as_slice()
        .map_err(|_| {
            Error::invalid(
                name,
                "a non-contiguous array",
                "a C-contiguous float32 array",
            )
        })
        .py()
}

/// One step's info as a dict, keys in `STEP_INFO` order.
pub fn info_dict<'py>(py: Python<'py>, i: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("seam_error_mm", i.seam_error_mm)?;
    d.set_item("weld_speed_mm_s", i.weld_speed_mm_s)?;
    d.set_item("tip_position", (i.tip[0], i.tip[1]))?;
    d.set_item("phase", i.phase as u8)?;
    d.set_item("progress_m", i.progress)?;
    d.set_item("p0_drift_mm", i.p0_drift_mm)?;
    d.set_item("torque", PyArray1::from_slice(py, &i.torque))?;
    d.set_item(
        "applied_action",
        PyArray1::from_slice(py, &i.applied_action),
    )?;
    debug_assert_eq!(d.len(), core::env::STEP_INFO.len());
    Ok(d)
}

/// Per-env info arrays of a batch, keys in `STEP_INFO` order.
pub fn info_arrays<'py>(
    py: Python<'py>,
    infos: &[StepInfo],
    d: &Bound<'py, PyDict>,
) -> PyResult<()> {
    let n = infos.len();
    let col = |f: &dyn Fn(&StepInfo) -> f64| {
        PyArray1::from_vec(py, infos.iter().map(f).collect::<Vec<f64>>())
    };
    d.set_item("seam_error_mm", col(&|i| i.seam_error_mm))?;
    d.set_item("weld_speed_mm_s", col(&|i| i.weld_speed_mm_s))?;
    let tips: Vec<f64> = infos.iter().flat_map(|i| i.tip).collect();
    d.set_item(
        "tip_position",
        PyArray1::from_vec(py, tips).reshape([n, 2])?,
    )?;
    d.set_item(
        "phase",
        PyArray1::from_vec(
            py,
            infos.iter().map(|i| i.phase as i64).collect::<Vec<i64>>(),
        ),
    )?;
    d.set_item("progress_m", col(&|i| i.progress))?;
    d.set_item("p0_drift_mm", col(&|i| i.p0_drift_mm))?;
    let torque: Vec<f64> = infos.iter().flat_map(|i| i.torque).collect();
    d.set_item("torque", PyArray1::from_vec(py, torque).reshape([n, 3])?)?;
    let applied: Vec<f32> = infos.iter().flat_map(|i| i.applied_action).collect();
    d.set_item(
        "applied_action",
        PyArray1::from_vec(py, applied).reshape([n, 3])?,
    )?;
    Ok(())
}

/// One episode's metrics as a dict from the `METRICS` table, plus `termination_reason`.
pub fn metrics_dict<'py>(py: Python<'py>, m: &EpisodeMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for spec in &METRICS {
        let v = (spec.get)(m);
        match spec.kind {
            MetricKind::Bool => d.set_item(spec.name, v != 0.0)?,
            MetricKind::Int => d.set_item(spec.name, v as i64)?,
            MetricKind::Float => d.set_item(spec.name, v)?,
        }
    }
    d.set_item("termination_reason", m.outcome.name())?;
    Ok(d)
}

/// Per-section metrics as a list of dicts ("section": "straight 1", ...), from the
/// `SECTION_METRICS` table.
pub fn section_dicts<'py>(
    py: Python<'py>,
    sections: &[core::env::metrics::SectionMetrics],
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    sections
        .iter()
        .map(|s| {
            let d = PyDict::new(py);
            d.set_item("section", format!("{} {}", s.kind, s.number))?;
            for (name, _, _, get) in &core::env::metrics::SECTION_METRICS {
                d.set_item(*name, get(s))?;
            }
            Ok(d)
        })
        .collect()
}

/// Metric arrays of a batch (zeros where no episode ended), from the `METRICS` table, and
/// `termination_code` among them.
pub fn metric_arrays<'py>(
    py: Python<'py>,
    metrics: &[Option<EpisodeMetrics>],
    d: &Bound<'py, PyDict>,
) -> PyResult<()> {
    for spec in &METRICS {
        let vals = metrics.iter().map(|m| m.as_ref().map_or(0.0, spec.get));
        match spec.kind {
            MetricKind::Bool => d.set_item(
                spec.name,
                PyArray1::from_vec(py, vals.map(|v| v != 0.0).collect::<Vec<bool>>()),
            )?,
            MetricKind::Int => d.set_item(
                spec.name,
                PyArray1::from_vec(py, vals.map(|v| v as i64).collect::<Vec<i64>>()),
            )?,
            MetricKind::Float => d.set_item(
                spec.name,
                PyArray1::from_vec(py, vals.collect::<Vec<f64>>()),
            )?,
        }
    }
    // No `termination_reason` strings here: the Python layer maps `termination_code` through
    // the outcome table, without N string objects per step.
    Ok(())
}

/// A non-negative integer argument, or a ValueError naming it and its range.
pub fn index_arg(name: &str, v: &Bound<'_, PyAny>, lo: u64, hi: u64) -> PyResult<u64> {
    let bad = || Error::invalid(name, shown(v), &format!("an int in [{lo}, {hi}]"));
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(bad()).py();
    }
    let i: i128 = v.extract().map_err(|_| bad()).py()?;
    if i < lo as i128 || i > hi as i128 {
        return Err(bad()).py();
    }
    Ok(i as u64)
}

/// `num_envs` and `num_threads` (None: the available cores) of a batch, checked.
pub fn batch_args(
    num_envs: &Bound<'_, PyAny>,
    num_threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<(usize, usize)> {
    let n = index_arg("num_envs", num_envs, 1, core::batch::MAX_ENVS as u64)? as usize;
    let threads = match num_threads {
        Some(t) if !t.is_none() => index_arg("num_threads", t, 1, 256)? as usize,
        _ => core::batch::default_threads(),
    };
    Ok((n, threads))
}
