//! The paper's §4 runs and its claims table.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use core::control::{TurnDerivative, Variant};
use core::paper::{simulate, Scenario, COLUMNS};
use latticeweld_core as core;

use crate::error::{guarded, IntoPy};

/// Runs one of the paper's §4 simulations; returns {column: array} in SI units.
#[pyfunction]
#[pyo3(signature = (scenario, variant="paper", duration=None, dt=0.01, turn_derivative="implicit"))]
pub fn paper_simulation<'py>(
    py: Python<'py>,
    scenario: &str,
    variant: &str,
    duration: Option<f64>,
    dt: f64,
    turn_derivative: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = Scenario::parse(scenario).py()?;
    let variant = Variant::parse(variant).py()?;
    let turn_derivative = TurnDerivative::parse(turn_derivative).py()?;
    let duration = duration.unwrap_or(scenario.default_duration());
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
pub fn paper_claims(py: Python<'_>) -> PyResult<Vec<ClaimTuple>> {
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
