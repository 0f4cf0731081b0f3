//! The one mapping from core errors (and panics) to Python exceptions.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;

use latticeweld_core as core;

/// `InvalidState` becomes RuntimeError, every other core error ValueError.
pub fn to_py(e: core::Error) -> PyErr {
    match e {
        core::Error::InvalidState(msg) => PyRuntimeError::new_err(msg),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// Runs `f`, turning a Rust panic into a Python RuntimeError instead of unwinding into Python.
pub fn guarded<T>(f: impl FnOnce() -> core::Result<T>) -> pyo3::PyResult<T> {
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

/// A core result as a Python one.
pub trait IntoPy<T> {
    fn py(self) -> pyo3::PyResult<T>;
}

impl<T> IntoPy<T> for core::Result<T> {
    fn py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}
