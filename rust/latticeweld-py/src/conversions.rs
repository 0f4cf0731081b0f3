//! Python values to core inputs, and core outputs (step info, metrics) to dicts and arrays,
//! all driven by the core's tables (`STEP_INFO`, `METRICS`).

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use core::env::metrics::{InfoShape, MetricKind};
use core::env::{tasks, ConfigValue, EnvConfig, EpisodeMetrics, StepInfo, METRICS, STEP_INFO};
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

/// One step's info as a dict, from the `STEP_INFO` table.
pub fn info_dict<'py>(py: Python<'py>, i: &StepInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for field in &STEP_INFO {
        let v = (field.get)(i);
        match field.shape {
            InfoShape::Float => d.set_item(field.name, v[0])?,
            InfoShape::Int => d.set_item(field.name, v[0] as i64)?,
            InfoShape::Point => d.set_item(field.name, (v[0], v[1]))?,
            InfoShape::Float3 => d.set_item(field.name, PyArray1::from_slice(py, &v))?,
            InfoShape::Action3 => {
                d.set_item(field.name, PyArray1::from_slice(py, &v.map(|x| x as f32)))?
            }
        }
    }
    Ok(d)
}

/// Per-env info arrays of a batch, from the `STEP_INFO` table: one value per env, or an
/// (n, width) array.
pub fn info_arrays<'py>(
    py: Python<'py>,
    infos: &[StepInfo],
    d: &Bound<'py, PyDict>,
) -> PyResult<()> {
    let n = infos.len();
    for field in &STEP_INFO {
        let width = field.shape.width();
        let values = infos
            .iter()
            .flat_map(|i| (field.get)(i).into_iter().take(width));
        let column = match field.shape {
            InfoShape::Int => column(py, values.map(|v| v as i64).collect(), n, width)?,
            InfoShape::Action3 => column(py, values.map(|v| v as f32).collect(), n, width)?,
            _ => column(py, values.collect::<Vec<f64>>(), n, width)?,
        };
        d.set_item(field.name, column)?;
    }
    Ok(())
}

/// `values` of n envs as a 1-D array (width 1) or an (n, width) array.
fn column<'py, T: numpy::Element>(
    py: Python<'py>,
    values: Vec<T>,
    n: usize,
    width: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, values);
    Ok(match width {
        1 => flat.into_any(),
        _ => flat.reshape([n, width])?.into_any(),
    })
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
